//! The numbers the report's prose quotes, computed from the runs and the settings (the prose in
//! `report.rs` only formats them): ratios, means over the hold, nominal gains, the no-Coulomb
//! range, and the disturbance energy the friction alone can inject.

use super::paper_results::{Ctl, Exp, Role, published};
use super::{Reproduction, Variant};
use crate::control::Channel;
use crate::model::GimbalParams;
use crate::sim::Experiment;

/// `a / b`, NaN unless `b > 0`.
pub fn ratio(a: f64, b: f64) -> f64 {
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
pub fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// The mean of this design's vertex gains: the gain at the box centre with exact weights.
pub fn nominal(rep: &Reproduction) -> [[f64; 4]; 2] {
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
    let get = rep.errors_of(Variant::NoCoulomb);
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
    Some((lo, hi))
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
