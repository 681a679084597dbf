//! The margin rule of a [`LoopSpec`] on a loop as it runs: the sampled loop (zero-order hold) with
//! the computation delay, analysed by [`LinearLoop`] at each design point.

use super::{LinearLoop, LoopAnalysis, Options};
use crate::control::{Controller, Sampling};
use crate::error::Result;
use crate::lpv::{LpvModel, SchedulingPoint};
use crate::synthesis::loop_spec::LoopSpec;

/// The frequency options of the loop `spec` describes: its computation delay, a grid of 60
/// points a decade (margins are refined by bisection, so the grid only has to find the crossings).
pub fn options(spec: &LoopSpec) -> Options {
    Options { delay_samples: spec.computation_delay_samples, points_per_decade: 60, ..Options::default() }
}

/// The loop of `controller` at `point` as `spec` says it runs, analysed.
pub fn analyse(
    model: &LpvModel,
    controller: &dyn Controller,
    point: &SchedulingPoint,
    spec: &LoopSpec,
) -> Result<LoopAnalysis> {
    let o = options(spec);
    let sampling = Sampling::Sampled { rate_hz: spec.sample_rate_hz };
    LinearLoop::at_point(model, controller, point, sampling, &o)?.analyse(&[], &o)
}

/// Why axis `axis` (0 pitch, 1 yaw) of `a` fails the rule of `spec`, or `None` if it meets it:
/// a stable loop, a phase margin of at least `phase_margin_deg`, every gain margin at least
/// `gain_margin_db` in magnitude (an infinite one passes), the crossover below
/// `max_crossover_hz` when there is one.
pub fn axis_violation(a: &LoopAnalysis, axis: usize, spec: &LoopSpec) -> Option<String> {
    if !a.stable {
        return Some("the closed loop is unstable".into());
    }
    let l = &a.axes[axis];
    match l.phase_margin_deg {
        None => return Some("no gain crossover".into()),
        Some(pm) if pm < spec.phase_margin_deg => {
            return Some(format!("phase margin {pm:.2} deg < {} deg", spec.phase_margin_deg));
        }
        _ => {}
    }
    if let Some(gm) = l.gain_margin_db
        && gm.abs() < spec.gain_margin_db
    {
        return Some(format!("gain margin {gm:.2} dB, magnitude < {} dB", spec.gain_margin_db));
    }
    if let (Some(cap), Some(fc)) = (spec.max_crossover_hz, l.crossover_hz)
        && fc > cap
    {
        return Some(format!("crossover {fc:.2} Hz > {cap} Hz"));
    }
    None
}

/// Whether both axes of `a` meet the rule of `spec`.
pub fn meets(a: &LoopAnalysis, spec: &LoopSpec) -> bool {
    (0..2).all(|i| axis_violation(a, i, spec).is_none())
}

/// The discrete-time certificate ([`crate::synthesis::sampled`]) of `controller`'s loop as `spec`
/// says it runs, on the zero-order-hold maps at `points` (with the delay line): the smallest
/// certified contraction per sample.
///
/// # Errors
/// As [`crate::synthesis::sampled::certify`]: [`crate::error::Error::Infeasible`] when not even
/// stability is certified.
pub(crate) fn sampled_certificate(
    model: &LpvModel,
    controller: &dyn Controller,
    points: &[SchedulingPoint],
    spec: &LoopSpec,
) -> Result<crate::synthesis::sampled::SampledCertificate> {
    let o = options(spec);
    let sampling = Sampling::Sampled { rate_hz: spec.sample_rate_hz };
    let phis = points
        .iter()
        .map(|p| LinearLoop::at_point(model, controller, p, sampling, &o).map(|l| l.closed_loop_matrix()))
        .collect::<Result<Vec<_>>>()?;
    crate::synthesis::sampled::best_contraction(&phis, Some(spec.period()), 16)
}
