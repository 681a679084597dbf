//! Report toolkit: line plots and histograms to SVG, and self-contained HTML documents.
//!
//! Generic on purpose: nothing here knows about synthesis or control. Callers turn their results
//! into `plot::Figure`s, `html::Table`s and text, and `html::Report::write` puts them into one
//! HTML file that needs no network, no external stylesheet, script or font.

pub(crate) mod histogram;
pub(crate) mod html;
pub(crate) mod plot;
#[cfg(test)]
mod tests;

pub use crate::format::{DIGITS, fixed, num, percent, qty, sig, sig_trim};
pub(crate) use histogram::Histogram;
pub(crate) use html::{Cell, Report, Table, Text};
pub(crate) use plot::{Figure, Legend, PALETTE, Panel, Series};
