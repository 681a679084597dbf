//! Performance measures of a closed-loop run: the error integrals of the paper's eq 56, the
//! finite-time-boundedness quantities (max x'Rx against c2^2, the disturbance energy against d^2),
//! and counters. All serialise with serde for reports.
//!
//! Integrals use the trapezoid rule over the samples they are given (the closed loop feeds every
//! integration step, not only the recorded rows). Units: errors in rad/s, IAE in rad, ISE in
//! rad^2/s, as in the paper's Tables 2-3 (whose values are consistent with rad/s and not deg/s:
//! see `docs/experiments.md`).

pub mod frequency;

use crate::control::Channel;
use serde::{Deserialize, Serialize};

/// IAE, ISE and peak of one error signal over the run (eq 56).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct ErrorStats {
    /// Integral of |e| dt, rad (for e in rad/s).
    pub iae: f64,
    /// Integral of e^2 dt, rad^2/s.
    pub ise: f64,
    /// max |e|, rad/s.
    pub max_abs: f64,
    /// When the peak occurred, s.
    pub max_abs_time: f64,
}

impl ErrorStats {
    /// The peak in deg/s.
    pub fn max_abs_deg_s(&self) -> f64 {
        self.max_abs.to_degrees()
    }

    /// The statistics of samples `e[i]` at times `t[i]` (trapezoid rule). Panics if the lengths
    /// differ.
    pub fn from_samples(t: &[f64], e: &[f64]) -> ErrorStats {
        assert_eq!(t.len(), e.len(), "one error sample per time");
        let mut acc = ErrorAccumulator::default();
        for (&ti, &ei) in t.iter().zip(e) {
            acc.push(ti, ei);
        }
        acc.finish()
    }
}

/// Builds [`ErrorStats`] one sample at a time, without allocation.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct ErrorAccumulator {
    last: Option<(f64, f64)>,
    stats: ErrorStats,
}

impl ErrorAccumulator {
    /// Adds the sample `e` at time `t` (times must not decrease).
    #[inline]
    pub(crate) fn push(&mut self, t: f64, e: f64) {
        if let Some((t0, e0)) = self.last {
            let h = t - t0;
            self.stats.iae += 0.5 * h * (e0.abs() + e.abs());
            self.stats.ise += 0.5 * h * (e0 * e0 + e * e);
        }
        if self.last.is_none() || e.abs() > self.stats.max_abs {
            self.stats.max_abs = e.abs();
            self.stats.max_abs_time = t;
        }
        self.last = Some((t, e));
    }

    /// The statistics so far.
    pub(crate) fn finish(&self) -> ErrorStats {
        self.stats
    }
}

/// Integral of v'v dt (trapezoid rule), one vector sample at a time.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct EnergyAccumulator {
    last: Option<(f64, f64)>,
    energy: f64,
}

impl EnergyAccumulator {
    /// Adds the sample with squared norm `v2` at time `t`.
    #[inline]
    pub(crate) fn push(&mut self, t: f64, v2: f64) {
        if let Some((t0, v0)) = self.last {
            self.energy += 0.5 * (t - t0) * (v0 + v2);
        }
        self.last = Some((t, v2));
    }

    /// Marks a gap: the next sample starts a new trapezoid instead of joining the last one.
    #[inline]
    pub(crate) fn gap(&mut self) {
        self.last = None;
    }

    /// The integral so far.
    pub(crate) fn finish(&self) -> f64 {
        self.energy
    }
}

/// The energy, integral of w'w dt in N^2 m^2 s, of what the design model lumps into its exogenous
/// input w (in the design model's torque channels, i.e. w such that its effect is `G w`), by
/// cause, against the budget d^2 of eq 35.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct DisturbanceEnergy {
    /// The base-motion torque alone (eq 27's T_obase, computed from the full model's physics at
    /// the design operating point).
    pub base: f64,
    /// Coulomb friction alone (eq 28).
    pub coulomb: f64,
    /// Cable restraint alone (in Table 1, in none of the paper's equations).
    pub cable: f64,
    /// The sum base + Coulomb + cable, as one signal (not the sum of the three energies).
    pub physical: f64,
    /// Everything the design model does not explain: `w` solving `x' = A(p) x + B u + G w`
    /// exactly along the run, with x the true tracking state. It also holds the command's own
    /// dynamics (see `docs/experiments.md`), the neglected D(x), and the model's linearisation
    /// and theta errors.
    pub residual: f64,
    /// The budget d^2 of the design.
    pub d2: f64,
    /// Steps at which the design model was not defined (|theta| too close to 90 deg, where the LPV
    /// equations divide by zero); they are left out of the energies above.
    pub undefined_steps: u64,
}

impl DisturbanceEnergy {
    /// Whether the run's disturbance is within the budget the certificate assumes (both the
    /// physical and the residual measure, and the design model defined all along).
    pub(crate) fn within_budget(&self) -> bool {
        self.undefined_steps == 0 && self.physical <= self.d2 && self.residual <= self.d2
    }
}

/// The finite-time-boundedness quantities of a run (eq 37).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct FtbMetrics {
    /// x(0)'R x(0), against c1^2.
    pub x0_rx0: f64,
    /// c1^2.
    pub c1_sq: f64,
    /// max over the run of x(t)'R x(t), with x the true tracking state
    /// `[int(omega_ey - cmd_ey), omega_ey - cmd_ey, int(omega_ez - cmd_ez), omega_ez - cmd_ez]`.
    pub max_xrx: f64,
    /// When the maximum occurred, s.
    pub max_xrx_time: f64,
    /// c2^2.
    pub c2_sq: f64,
    /// The disturbance energy against d^2.
    pub w_energy: DisturbanceEnergy,
}

impl FtbMetrics {
    /// Whether the state stayed within the bound of eq 37.
    pub fn state_within_c2(&self) -> bool {
        self.max_xrx <= self.c2_sq
    }

    /// Whether the run satisfies the certificate's hypotheses (x(0)'Rx(0) <= c1^2 and the
    /// disturbance energy <= d^2). When false, the certificate promises nothing for this run,
    /// whatever max x'Rx turned out to be.
    pub fn hypotheses_hold(&self) -> bool {
        self.x0_rx0 <= self.c1_sq && self.w_energy.within_budget()
    }
}

/// Everything measured in one closed-loop run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Error on the pitch channel, `e_y = cmd_ey - omega_ey` (true rate), over [0, T].
    pub pitch: ErrorStats,
    /// Error on the yaw channel, `e_z = cmd_ez - omega_ez`, over [0, T].
    pub yaw: ErrorStats,
    /// The channel carrying the command (its error is the tracking error, the other's the coupling
    /// error), if exactly one does.
    pub commanded: Option<Channel>,
    /// Finite-time-boundedness quantities, when the run has a design to check against.
    pub ftb: Option<FtbMetrics>,
    /// Controller evaluations whose scheduling point lay outside the design box (and was clamped),
    /// and all evaluations that were checked (recorded steps or samples).
    pub schedule_clamped: u64,
    /// Number of scheduling checks.
    pub schedule_checked: u64,
    /// Steps at which a motor was at its torque limit.
    pub saturated_steps: u64,
    /// Peak |motor torque| (elevation, azimuth), N m.
    pub peak_torque: [f64; 2],
    /// Length of the run, s.
    pub duration: f64,
}

/// A metrics file (`gimbal simulate --metrics`): which gimbal, controller, design and scenario
/// made the run, then the [`Metrics`] (flattened, so the metric keys stay at the top level).
#[derive(Debug, Clone, Serialize)]
pub struct MetricsRecord<'a> {
    /// The scenario or built-in experiment.
    pub scenario: &'a str,
    /// The plant's gimbal name.
    pub gimbal: &'a str,
    /// [`crate::model::GimbalParams::param_hash`] of the plant.
    pub gimbal_hash: String,
    /// The controller's name.
    pub controller: &'a str,
    /// Where the controller's gains came from: a design file, the paper's eq 48, or none (PI).
    pub design: &'a str,
    /// The gimbal the design was made for, when it is another than the plant (run under
    /// `--plant-mismatch allow`); `null` when the design's plant is the run's.
    pub plant_mismatch: Option<&'a str>,
    /// The metrics.
    #[serde(flatten)]
    pub metrics: &'a Metrics,
}

impl MetricsRecord<'_> {
    /// Pretty-printed JSON.
    pub fn to_json_pretty(&self) -> String {
        serde_json::to_string_pretty(self).expect("a metrics record serialises")
    }
}

impl Metrics {
    /// The metrics as pretty-printed JSON (SI units, as the field documentation says).
    pub fn to_json_pretty(&self) -> String {
        serde_json::to_string_pretty(self).expect("metrics are plain numbers and serialise")
    }

    /// The error statistics of one channel.
    pub(crate) fn channel(&self, c: Channel) -> &ErrorStats {
        match c {
            Channel::Pitch => &self.pitch,
            Channel::Yaw => &self.yaw,
        }
    }

    /// The tracking error (commanded channel), if one channel is commanded.
    pub fn tracking(&self) -> Option<&ErrorStats> {
        self.commanded.map(|c| self.channel(c))
    }

    /// The coupling error (the channel commanded to zero), if one channel is commanded.
    pub fn coupling(&self) -> Option<&ErrorStats> {
        self.commanded.map(|c| self.channel(c.other()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trapezoid_integrals_of_a_sine() {
        // e = A sin(w t) over whole periods: IAE = 2A/pi * T... per period 4A/w; ISE = A^2 T / 2
        let (a, w) = (0.01, 2.0 * std::f64::consts::PI * 3.0);
        let n = 130_001;
        let t: Vec<f64> = (0..n).map(|k| k as f64 * 1e-4).collect();
        let e: Vec<f64> = t.iter().map(|&t| a * (w * t).sin()).collect();
        let s = ErrorStats::from_samples(&t, &e);
        let periods = 13.0 * 3.0;
        assert!((s.iae - periods * 4.0 * a / w).abs() < 1e-7, "{}", s.iae);
        assert!((s.ise - a * a * 13.0 / 2.0).abs() < 1e-9, "{}", s.ise);
        assert!((s.max_abs - a).abs() < 1e-9);
        assert!((s.max_abs_deg_s() - a.to_degrees()).abs() < 1e-9);
    }

    #[test]
    fn energy_of_a_constant() {
        let mut acc = EnergyAccumulator::default();
        for k in 0..=1300 {
            acc.push(k as f64 * 0.01, 0.75 * 0.75);
        }
        assert!((acc.finish() - 0.75 * 0.75 * 13.0).abs() < 1e-9);
    }

    #[test]
    fn tracking_and_coupling_pick_the_channels() {
        let m = Metrics {
            pitch: ErrorStats { iae: 1.0, ..Default::default() },
            yaw: ErrorStats { iae: 2.0, ..Default::default() },
            commanded: Some(Channel::Yaw),
            ftb: None,
            schedule_clamped: 0,
            schedule_checked: 0,
            saturated_steps: 0,
            peak_torque: [0.0; 2],
            duration: 13.0,
        };
        assert_eq!(m.tracking().unwrap().iae, 2.0);
        assert_eq!(m.coupling().unwrap().iae, 1.0);
        let json = serde_json::to_string(&m).unwrap();
        let back: Metrics = serde_json::from_str(&json).unwrap();
        assert_eq!(back, m);
    }
}
