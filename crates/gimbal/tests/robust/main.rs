//! Property tests: random gimbals, designs, files and runs give a result or a clear error, never a
//! panic or a silent NaN.

mod support;

mod closed_loop;
mod design;
mod design_json;
mod lpv;
mod parse;
mod sim;

#[path = "../common/scratch.rs"]
mod scratch;
pub use scratch::scratch;
