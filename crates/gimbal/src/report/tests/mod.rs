//! The report's building blocks, tested from inside the crate: the HTML note and the SVG figures
//! are the applications' internals, not library API.

mod html;
mod plot;
