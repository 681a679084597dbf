//! The numbers the report's prose quotes, computed from the runs and the settings (the prose in
//! `report.rs` only formats them): ratios, means over the hold, nominal gains, the no-Coulomb
//! range, and the disturbance energy the friction alone can inject.

use super::paper_results::{Ctl, Exp, Role, T_EVAL, published};
use super::{Reproduction, Variant};
use crate::control::Channel;
use crate::model::GimbalParams;
use crate::sim::Experiment;

/// `a / b`, NaN unless `b > 0`.
pub(crate) fn ratio(a: f64, b: f64) -> f64 {
    if b > 0.0 { a / b } else { f64::NAN }
}

/// The mean of `e` over `t` in `[t0, t1]`.
pub(crate) fn mean_over(t: &[f64], e: &[f64], t0: f64, t1: f64) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for (ti, ei) in t.iter().zip(e) {
        if *ti >= t0 && *ti <= t1 {
            s += ei;
            n += 1;
        }
    }
    if n == 0 { f64::NAN } else { s / n as f64 }
}

/// The largest |v|.
pub(crate) fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// The mean of this design's vertex gains: the gain at the box centre with exact weights.
pub(crate) fn nominal(rep: &Reproduction) -> [[f64; 4]; 2] {
    nominal_of(&rep.design.gain_rows())
}

/// The mean of vertex gains.
pub(crate) fn nominal_of(gains: &[[[f64; 4]; 2]]) -> [[f64; 4]; 2] {
    let n = gains.len().max(1) as f64;
    let mut k = [[0.0; 4]; 2];
    for g in gains {
        for i in 0..2 {
            for j in 0..4 {
                k[i][j] += g[i][j] / n;
            }
        }
    }
    k
}

/// The range of (this project's max |e|) / (the paper's) over the no-Coulomb runs.
pub(crate) fn sensitivity_range(rep: &Reproduction) -> Option<(f64, f64)> {
    if !rep.study.runs.iter().any(|x| x.variant == Variant::NoCoulomb) {
        return None;
    }
    Some(max_ratio_range(&rep.errors_of(Variant::NoCoulomb)))
}

/// The first hold of the tracking command (where its rate is constant and non-zero), skipping
/// its first second of transient.
pub(crate) fn hold_window(x: &Experiment) -> (f64, f64) {
    let prof = match x.command.commanded_channel() {
        Some(Channel::Yaw) => &x.command.yaw,
        _ => &x.command.pitch,
    };
    let p = prof.points();
    for w in p.windows(2) {
        if w[0].1 == w[1].1 && w[0].1 != 0.0 && w[1].0 - w[0].0 > 1.5 {
            return (w[0].0 + 1.0, w[1].0);
        }
    }
    (2.0, 5.0)
}

/// The energy `int_0^T w'w dt` that the Coulomb friction alone injects when both joints slide for
/// the whole horizon `t` (s): `(T_c,el^2 + T_c,az^2) T`, N^2 m^2 s (the paper's design model takes the
/// motor torques as its w channels).
pub(crate) fn coulomb_energy_bound(p: &GimbalParams, t: f64) -> f64 {
    (p.elevation.coulomb.powi(2) + p.azimuth.coulomb.powi(2)) * t
}

/// A pair of numbers, one per experiment: (paper-pitch, paper-yaw).
pub(crate) type PerExp = (f64, f64);

/// Every number the report's summary and discussion state, computed from the runs, the designs
/// and the paper's published values; the prose in `report.rs` only formats and words them.
#[derive(Clone, Debug)]
pub(crate) struct Findings {
    /// FTB/PI coupling IAE of this project's design.
    pub ftb_coupling: PerExp,
    /// FTB/PI coupling IAE of the eq-48 gains.
    pub eq48_coupling: PerExp,
    /// FTB/PI tracking IAE of this project's design.
    pub ftb_tracking: PerExp,
    /// FTB/PI tracking IAE of the eq-48 gains.
    pub eq48_tracking: PerExp,
    /// The paper's FTB/PI coupling: IAE in the pitch experiment (the yaw one prints no FTB IAE)
    /// and the quoted maxima in the yaw experiment.
    pub paper_coupling: (f64, f64),
    /// The paper's FTB/PI tracking IAE.
    pub paper_tracking: PerExp,
    /// The eq-48 gain at the centre of its box (the mean of its vertex gains).
    pub k48: [[f64; 4]; 2],
    /// This project's design's gain at the centre of its box.
    pub k: [[f64; 4]; 2],
    /// The eq-48 rate gains over the PI's kp (pitch, yaw).
    pub eq48_over_pi: (f64, f64),
    /// Matched-PI / FTB coupling IAE.
    pub matched_over_ftb_coupling: PerExp,
    /// How many experiments the matched PI couples less than the FTB design in.
    pub matched_couples_less: usize,
    /// The range of (this project's max |e|) / (the paper's quoted) over the paper's two
    /// controllers, with Table 1 in full.
    pub magnitude_range: (f64, f64),
    /// The same without Coulomb friction, if those runs were made.
    pub no_coulomb_range: Option<(f64, f64)>,
    /// The Coulomb levels of the elevation and azimuth joints, N m.
    pub coulomb: [f64; 2],
    /// The friction's steady rate error under eq 48, T_c / |K_rate|, rad/s (pitch, yaw).
    pub eq48_friction_error: (f64, f64),
    /// The hold of the pitch experiment's command the means are taken over, s.
    pub hold: (f64, f64),
    /// |mean tracking error| over the hold, eq 48, rad/s.
    pub eq48_hold_error: PerExp,
    /// |mean tracking error| over the hold, this project's design, rad/s.
    pub ftb_hold_error: PerExp,
    /// Whether the eq-48 tracking IAE exceeds the PI's in the pitch experiment.
    pub eq48_tracks_worse: bool,
    /// The energy Coulomb friction alone can inject over the design's T, N^2 m^2 s.
    pub coulomb_energy: f64,
    /// The largest |omega_ax| and |omega_ay| of the FTB runs, rad/s.
    pub max_base_rates: (f64, f64),
    /// Scheduling evaluations clamped onto the box, of those checked, in the FTB runs.
    pub schedule: (u64, u64),
    /// The paper's PI pitch coupling IAE relative to its PI pitch tracking IAE, minus 1 (Table 3's
    /// likely copying error).
    pub table3_copy: f64,
    /// Mean |e| of Table 2's PI pitch IAE over the window, deg/s, and its quoted peak, deg/s.
    pub paper_mean_error: (f64, f64),
    /// The largest elevation angle of the pitch experiment's main runs, rad.
    pub max_theta: f64,
}

fn paper_iae(exp: Exp, role: Role, ctl: Ctl) -> f64 {
    published(exp, role, ctl).and_then(|p| p.iae).unwrap_or(f64::NAN)
}

fn paper_max(exp: Exp, role: Role, ctl: Ctl) -> f64 {
    published(exp, role, ctl).map(|p| p.max_deg_s).unwrap_or(f64::NAN)
}

/// The range of (this project's max |e|) / (the paper's quoted) for the paper's controllers.
fn max_ratio_range(get: &dyn Fn(Exp, Ctl, Role) -> Option<super::tables::Errors>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for exp in Exp::ALL {
        for role in Role::ALL {
            for ctl in [Ctl::Pi, Ctl::FtbEq48] {
                if let (Some(p), Some(x)) = (published(exp, role, ctl), get(exp, ctl, role)) {
                    let q = x.max_abs.to_degrees() / p.max_deg_s;
                    lo = lo.min(q);
                    hi = hi.max(q);
                }
            }
        }
    }
    (lo, hi)
}

impl Findings {
    /// Computes every finding of a reproduction (every main run must be present).
    pub(crate) fn of(rep: &Reproduction) -> Findings {
        let get = rep.errors_of(Variant::Paper);
        let e = |exp, ctl, role| get(exp, ctl, role).expect("every main run is present");
        let per = |ctl: Ctl, over: Ctl, role: Role| {
            let q = |x: Exp| ratio(e(x, ctl, role).iae, e(x, over, role).iae);
            (q(Exp::Pitch), q(Exp::Yaw))
        };
        let k48 =
            nominal_of(&super::design::paper_gains().iter().map(super::design::rows).collect::<Vec<_>>());
        let k = nominal(rep);
        let p = &rep.experiment(Exp::Pitch).scenario.gimbal.params;
        let coulomb = [p.elevation.coulomb, p.azimuth.coulomb];
        let run = |exp, ctl| rep.run(exp, ctl, Variant::Paper).expect("main run");
        let hold = hold_window(rep.experiment(Exp::Pitch));
        let hold_error = |ctl: Ctl| {
            let m = |exp: Exp| {
                let tr = &run(exp, ctl).run.trajectory;
                let err = if exp == Exp::Pitch { &tr.e_y } else { &tr.e_z };
                mean_over(&tr.plant.t, err, hold.0, hold.1).abs()
            };
            (m(Exp::Pitch), m(Exp::Yaw))
        };
        let (fp, fy) = (run(Exp::Pitch, Ctl::Ftb), run(Exp::Yaw, Ctl::Ftb));
        let both = |f: &dyn Fn(&crate::sim::ClosedLoopRun) -> f64| f(&fp.run).max(f(&fy.run));
        let matched_over_ftb_coupling = per(Ctl::PiMatched, Ctl::Ftb, Role::Coupling);
        let pi_pitch = paper_iae(Exp::Pitch, Role::Tracking, Ctl::Pi);
        Findings {
            ftb_coupling: per(Ctl::Ftb, Ctl::Pi, Role::Coupling),
            eq48_coupling: per(Ctl::FtbEq48, Ctl::Pi, Role::Coupling),
            ftb_tracking: per(Ctl::Ftb, Ctl::Pi, Role::Tracking),
            eq48_tracking: per(Ctl::FtbEq48, Ctl::Pi, Role::Tracking),
            paper_coupling: (
                paper_iae(Exp::Pitch, Role::Coupling, Ctl::Ftb)
                    / paper_iae(Exp::Pitch, Role::Coupling, Ctl::Pi),
                paper_max(Exp::Yaw, Role::Coupling, Ctl::Ftb) / paper_max(Exp::Yaw, Role::Coupling, Ctl::Pi),
            ),
            paper_tracking: (
                paper_iae(Exp::Pitch, Role::Tracking, Ctl::Ftb) / pi_pitch,
                paper_iae(Exp::Yaw, Role::Tracking, Ctl::Ftb) / paper_iae(Exp::Yaw, Role::Tracking, Ctl::Pi),
            ),
            k48,
            k,
            eq48_over_pi: (k48[0][1].abs() / rep.pi.kp[0], k48[1][3].abs() / rep.pi.kp[1]),
            matched_over_ftb_coupling,
            matched_couples_less: [matched_over_ftb_coupling.0, matched_over_ftb_coupling.1]
                .iter()
                .filter(|q| **q < 1.0)
                .count(),
            magnitude_range: max_ratio_range(&get),
            no_coulomb_range: sensitivity_range(rep),
            coulomb,
            eq48_friction_error: (coulomb[0] / k48[0][1].abs(), coulomb[1] / k48[1][3].abs()),
            hold,
            eq48_hold_error: hold_error(Ctl::FtbEq48),
            ftb_hold_error: hold_error(Ctl::Ftb),
            eq48_tracks_worse: e(Exp::Pitch, Ctl::FtbEq48, Role::Tracking).iae
                > e(Exp::Pitch, Ctl::Pi, Role::Tracking).iae,
            coulomb_energy: coulomb_energy_bound(p, rep.design.ftb.t),
            max_base_rates: (
                both(&|r| max_abs(&r.trajectory.plant.w_ax)),
                both(&|r| max_abs(&r.trajectory.plant.w_ay)),
            ),
            schedule: (
                fp.run.metrics.schedule_clamped + fy.run.metrics.schedule_clamped,
                fp.run.metrics.schedule_checked + fy.run.metrics.schedule_checked,
            ),
            table3_copy: paper_iae(Exp::Yaw, Role::Coupling, Ctl::Pi) / pi_pitch - 1.0,
            paper_mean_error: (
                (pi_pitch / T_EVAL).to_degrees(),
                paper_max(Exp::Pitch, Role::Tracking, Ctl::Pi),
            ),
            max_theta: Ctl::ALL
                .iter()
                .filter_map(|&c| rep.run(Exp::Pitch, c, Variant::Paper))
                .map(|r| max_abs(&r.run.trajectory.plant.theta))
                .fold(0.0, f64::max),
        }
    }
}
