//! Histograms of samples (for Monte-Carlo verification: the distribution of a peak error, of
//! `max x'Rx` against `c2^2`, ...), drawn as [`plot::Bars`](super::plot::Bars).

use super::plot::{Bars, Panel, Range, Rgb};

/// Counts of samples in equal-width bins over `[lo, hi]` (the last bin includes `hi`).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Histogram {
    /// Lower edge of the first bin.
    pub lo: f64,
    /// Upper edge of the last bin.
    pub hi: f64,
    /// Count per bin.
    pub counts: Vec<u64>,
    /// Finite samples below `lo`.
    pub below: u64,
    /// Finite samples above `hi`.
    pub above: u64,
    /// Samples that were NaN or infinite (not counted anywhere else).
    pub non_finite: u64,
}

impl Histogram {
    /// `bins` equal bins over the range of the finite samples (a single value or no sample
    /// gives a unit-wide range around it).
    pub(crate) fn new(samples: &[f64], bins: usize) -> Self {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for &s in samples.iter().filter(|s| s.is_finite()) {
            lo = lo.min(s);
            hi = hi.max(s);
        }
        if !lo.is_finite() {
            (lo, hi) = (0.0, 1.0);
        } else if hi <= lo {
            (lo, hi) = (lo - 0.5, hi + 0.5);
        }
        Histogram::with_range(samples, bins, lo, hi)
    }

    /// `bins` equal bins over `[lo, hi]`; samples outside are counted in `below` / `above`.
    pub(crate) fn with_range(samples: &[f64], bins: usize, lo: f64, hi: f64) -> Self {
        let bins = bins.max(1);
        let (lo, hi) = if hi > lo { (lo, hi) } else { (lo - 0.5, lo + 0.5) };
        let mut h = Histogram { lo, hi, counts: vec![0; bins], below: 0, above: 0, non_finite: 0 };
        let width = (hi - lo) / bins as f64;
        for &s in samples {
            if !s.is_finite() {
                h.non_finite += 1;
            } else if s < lo {
                h.below += 1;
            } else if s > hi {
                h.above += 1;
            } else {
                let k = (((s - lo) / width).floor() as usize).min(bins - 1);
                h.counts[k] += 1;
            }
        }
        h
    }

    /// Bin edges, `counts.len() + 1` of them.
    pub(crate) fn edges(&self) -> Vec<f64> {
        let n = self.counts.len();
        (0..=n).map(|i| self.lo + (self.hi - self.lo) * i as f64 / n as f64).collect()
    }

    /// Total of the samples in the bins.
    #[cfg(test)]
    pub(crate) fn total(&self) -> u64 {
        self.counts.iter().sum()
    }

    /// The bars to draw, with a legend entry and colour.
    pub(crate) fn bars(&self, name: impl Into<String>, color: Rgb) -> Bars {
        Bars {
            name: name.into(),
            edges: self.edges(),
            counts: self.counts.iter().map(|&c| c as f64).collect(),
            color,
        }
    }

    /// A panel with these bars (y axis `count` from zero), plus notes on what lies outside the
    /// bins, for the figure caption.
    pub(crate) fn panel(
        &self,
        title: impl Into<String>,
        x_label: impl Into<String>,
        name: impl Into<String>,
        color: Rgb,
    ) -> (Panel, Vec<String>) {
        let panel = Panel::new(title, x_label, "count").bars(self.bars(name, color)).y_range(Range::FromZero);
        (panel, self.notes())
    }

    /// What the bars do not show: samples outside the range, non-finite samples.
    pub(crate) fn notes(&self) -> Vec<String> {
        let mut notes = Vec::new();
        if self.below + self.above > 0 {
            notes.push(format!(
                "{} sample(s) below and {} above the plotted range are not shown",
                self.below, self.above
            ));
        }
        if self.non_finite > 0 {
            notes.push(format!("{} non-finite sample(s) are not counted", self.non_finite));
        }
        notes
    }
}
