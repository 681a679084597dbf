//! Report toolkit: line plots and histograms to SVG, and self-contained HTML documents.
//!
//! Generic on purpose: nothing here knows about synthesis or control. Callers turn their results
//! into [`plot::Figure`]s, [`html::Table`]s and text, and [`html::Report::write`] puts them into one
//! HTML file that needs no network, no external stylesheet, script or font.

pub mod histogram;
pub mod html;
pub mod plot;

pub use crate::format::{DIGITS, fixed, num, percent, qty, sig, sig_trim};
pub use histogram::Histogram;
pub use html::{Block, Cell, Mark, NoteKind, Report, Table, Text};
pub use plot::{Dash, Figure, Legend, PALETTE, Panel, Range, Rgb, Series, Style, Svg};
