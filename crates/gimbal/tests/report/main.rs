//! The report's building blocks: the HTML note and the SVG figures.

mod html;
mod plot;

#[path = "../common/scratch.rs"]
mod scratch;
pub use scratch::scratch;
