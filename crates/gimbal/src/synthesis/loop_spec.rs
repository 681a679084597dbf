//! The loop as it will run, in an engineer's terms: sample rate, computation delay, stability
//! margins, torque limit and an optional cap on the crossover (a structural mode).
//!
//! One type, [`LoopSpec`], read by every part that tunes or checks a controller for the loop as it
//! runs: the PI tuner ([`crate::tune`]), the margin rule ([`crate::metrics::frequency::rule`]) and
//! the sampled-data certificate (`crate::synthesis::sampled`). Data only: the checks against a
//! loop live in `metrics`.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Default sample rate of [`LoopSpec`], Hz: a common embedded LOS rate loop.
pub(crate) const DEFAULT_SAMPLE_RATE_HZ: f64 = 1000.0;
/// Default computation delay, samples: the torque computed from sample `k` goes out at `k + 1`.
pub(crate) const DEFAULT_DELAY_SAMPLES: u32 = 1;
/// Default phase margin, deg (the usual rule for a rate loop).
pub(crate) const DEFAULT_PHASE_MARGIN_DEG: f64 = 45.0;
/// Default gain margin, dB.
pub(crate) const DEFAULT_GAIN_MARGIN_DB: f64 = 6.0;
/// Default motor peak torque per axis, N m (the paper's gimbal: `examples/design-spec.toml`).
pub(crate) const DEFAULT_TORQUE_MAX_NM: [f64; 2] = [2.0, 2.0];

/// The loop as it runs and the rule a controller must meet on it (SI units, margins in deg / dB).
///
/// The margins are those of [`crate::metrics::frequency`] (loop-at-a-time, broken at the plant
/// input of each axis, the other loop closed) on the sampled loop with the zero-order hold and
/// the computation delay; the torque limit is the peak |torque| of each axis in the study's
/// simulations.
///
/// A design file's `[loop]` table deserializes straight into it (absent keys: the defaults).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LoopSpec {
    /// Controller sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Whole samples of computation delay (torque computed at `k` applied at `k + d`).
    pub computation_delay_samples: u32,
    /// Smallest phase margin, deg, on each axis.
    pub phase_margin_deg: f64,
    /// Smallest gain margin, dB, on each axis (the gain margin of smallest magnitude, so a lower
    /// gain margin of -4 dB fails a 6 dB rule too).
    pub gain_margin_db: f64,
    /// Motor peak torque (elevation, azimuth), N m.
    pub torque_max_nm: [f64; 2],
    /// Highest gain crossover allowed, Hz (a structural mode); `None`: no cap.
    pub max_crossover_hz: Option<f64>,
}

impl Default for LoopSpec {
    /// 1 kHz, one sample of delay, PM >= 45 deg, GM >= 6 dB, 2 N m per axis, no crossover cap.
    fn default() -> Self {
        LoopSpec {
            sample_rate_hz: DEFAULT_SAMPLE_RATE_HZ,
            computation_delay_samples: DEFAULT_DELAY_SAMPLES,
            phase_margin_deg: DEFAULT_PHASE_MARGIN_DEG,
            gain_margin_db: DEFAULT_GAIN_MARGIN_DB,
            torque_max_nm: DEFAULT_TORQUE_MAX_NM,
            max_crossover_hz: None,
        }
    }
}

impl LoopSpec {
    /// The sample period, s.
    pub(crate) fn period(&self) -> f64 {
        1.0 / self.sample_rate_hz
    }

    /// Checks every field (`prefix` names the section in messages, e.g. `loop`).
    ///
    /// # Errors
    /// [`Error::Input`] naming the field and the rule.
    pub(crate) fn validate(&self, prefix: &str) -> Result<()> {
        let field = |f: &str| if prefix.is_empty() { f.to_string() } else { format!("{prefix}.{f}") };
        let (lo, hi) = crate::limits::SAMPLE_RATE_HZ;
        crate::check::in_range(None, &field("sample_rate_hz"), self.sample_rate_hz, lo, hi)?;
        if self.computation_delay_samples > crate::limits::MAX_DELAY_SAMPLES {
            return Err(Error::input(
                None,
                field("computation_delay_samples"),
                format!(
                    "must be at most {}, got {}",
                    crate::limits::MAX_DELAY_SAMPLES,
                    self.computation_delay_samples
                ),
            ));
        }
        crate::check::in_range(None, &field("phase_margin_deg"), self.phase_margin_deg, 0.0, 90.0)?;
        crate::check::in_range(None, &field("gain_margin_db"), self.gain_margin_db, 0.0, 40.0)?;
        for (i, axis) in ["elevation", "azimuth"].iter().enumerate() {
            crate::check::positive(None, &field(&format!("torque_max_nm.{axis}")), self.torque_max_nm[i])?;
        }
        if let Some(f) = self.max_crossover_hz {
            crate::check::in_range(None, &field("max_crossover_hz"), f, 0.0, 0.5 * self.sample_rate_hz)?;
        }
        Ok(())
    }
}

/// One candidate of the search for a design to a [`LoopSpec`] (`tune::design_to_loop`): an LMI
/// design and the per-axis trim of its gains, with what its runs and its loop measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoopCandidate {
    /// The LMI design it trims: `max-decay` in the disk `|lambda| <= disk_rad_s` and the damping
    /// cone, `c1 = 1e-4`, `alpha = 0`.
    pub disk_rad_s: f64,
    /// The certified decay rate of that LMI design, 1/s.
    pub decay_rate: f64,
    /// The factor on each axis' row of the vertex gains (elevation, azimuth): its loop gain.
    pub gain_scale: [f64; 2],
    /// The extra factor on each axis' integral gain (elevation, azimuth): its PI zero.
    pub integral_scale: [f64; 2],
    /// IAE of each axis summed over the experiments, rad (infinite: a run failed).
    pub iae: [f64; 2],
    /// Peak |torque| of each axis over the experiments, N m.
    pub peak_torque: [f64; 2],
    /// The smallest phase margin over the design points, deg (elevation, azimuth).
    pub phase_margin_deg: [f64; 2],
    /// The smallest gain margin magnitude over the design points, dB (elevation, azimuth).
    pub gain_margin_db: [f64; 2],
    /// The verdict: `chosen`, `certified`, or why not (the rule, the torque, a certificate).
    pub verdict: String,
}

/// What the search for a design to a [`LoopSpec`] tried, and what it cost.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoopSearch {
    /// The rule the design meets.
    pub spec: LoopSpec,
    /// The LMI designs tried: disk radius (rad/s) and the verdict of each.
    pub lmi_designs: Vec<(f64, String)>,
    /// The finalists (one per LMI design that solved), best first; one of them is `chosen`.
    pub candidates: Vec<LoopCandidate>,
    /// LMI solves made (synthesis and the certificates).
    pub lmi_solves: usize,
    /// Closed-loop runs made (each experiment counts once).
    pub runs: usize,
    /// Frequency analyses made (margin checks).
    pub margin_checks: usize,
    /// Wall time of the search, s.
    pub seconds: f64,
    /// The search's work: its parts' own wall times summed (solves, runs, margin checks, run in
    /// parallel where they can), s; on an otherwise idle machine, its CPU time.
    pub work_s: f64,
    /// The experiments the IAE was summed over.
    pub experiments: Vec<String>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_shipped_rule_and_bad_fields_are_named() {
        let s = LoopSpec::default();
        assert_eq!((s.sample_rate_hz, s.computation_delay_samples), (1000.0, 1));
        assert_eq!((s.phase_margin_deg, s.gain_margin_db, s.torque_max_nm), (45.0, 6.0, [2.0, 2.0]));
        s.validate("loop").unwrap();
        let e = LoopSpec { phase_margin_deg: 120.0, ..s }.validate("loop").unwrap_err().to_string();
        assert!(e.contains("loop.phase_margin_deg"), "{e}");
        let e = LoopSpec { torque_max_nm: [2.0, 0.0], ..s }.validate("").unwrap_err().to_string();
        assert!(e.contains("torque_max_nm.azimuth"), "{e}");
        let e = LoopSpec { max_crossover_hz: Some(800.0), ..s }.validate("loop").unwrap_err().to_string();
        assert!(e.contains("max_crossover_hz"), "{e}");
    }
}
