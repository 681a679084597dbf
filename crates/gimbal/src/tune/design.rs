//! A design to a [`LoopSpec`]: the synthesis's knobs searched by the tool, each candidate measured
//! on the loop as it runs (`[loop]` in a design file; `ftb-tuned` of `gimbal reproduce`).
//!
//! The search, in the order it runs (docs/synthesis.md, section 16):
//!
//! 1. **LMI designs.** `max-decay` inside a disk `|lambda| <= r` and a damping cone (zeta 0.5),
//!    with `c1 = 1e-4` and `alpha = 0` (the FTB claim then costs the decay nothing), solved in
//!    time scaled by `r / 3`, for two disks: 0.7 and 0.85 of the crossover `w_c` the delay allows
//!    (`(d + 1/2) w_c Ts = 90 - PM - 14 deg`: the hold and the delay, an integrator plant, a PI zero
//!    a quarter of the crossover), capped by `max_crossover_hz`.
//! 2. **Per-axis trims.** One disk bounds both axes' poles, but the margins bind each axis at its
//!    own gain: each axis' row of the vertex gains is scaled (its loop gain) and its integral gain
//!    scaled again (its PI zero). For integral factors {0.8, 1, 1.25, 1.6} the largest row factor
//!    meeting the rule at every design point is found on the margins alone (a scan and a
//!    bisection); candidates are that edge and 0.9 of it, both axes at once (their IAE depend
//!    mostly on their own gains), each run on every experiment as the spec says (sampled, held,
//!    delayed). Each axis takes its best; the pair is checked again with both trimmed (the row
//!    factor lowered by 2 % steps until it meets the rule).
//! 3. **Certificates**, best total IAE first, until one passes: the FTB conditions (39)-(45) for
//!    the trimmed gains (`analysis` mode: smallest c2 over alpha in [0, 0.05], the independent
//!    re-check) and the discrete-time Lyapunov certificate of the sampled loop with the delay
//!    state at every vertex ([`crate::synthesis::sampled`]).
//!
//! The record ([`LoopSearch`]) lists every LMI design, every finalist with its margins, IAE, peak
//! torque and verdict, and the cost (solves, runs, margin checks, wall and CPU time).

use super::as_run;
use crate::control::{Controller, ScheduledStateFeedback};
use crate::error::{Error, Result};
use crate::lpv::{LpvForm, LpvModel, SchedulingPoint};
use crate::metrics::frequency::rule;
use crate::sim::{Experiment, run_experiment};
use crate::synthesis::loop_spec::{LoopCandidate, LoopSearch, LoopSpec};
use crate::synthesis::spec::{AlphaSearch, DesignSetup, Mode, PoleRegion, SynthesisOptions};
use crate::synthesis::{Design, FtbDesign};
use nalgebra::{DMatrix, Matrix2x4};
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::time::Instant;

/// The bound on the initial state of the searched designs: small, so that (39)-(41) leave the
/// decay and the disk all the room (the runs start at rest).
pub(crate) const SEARCH_C1: f64 = 1e-4;
/// The damping cone of the searched LMI designs.
pub(crate) const SEARCH_MIN_DAMPING: f64 = 0.5;
/// The disks tried, as fractions of the crossover the delay allows.
pub(crate) const SEARCH_DISKS: [f64; 2] = [0.7, 0.85];
/// The integral factors tried on each axis.
pub(crate) const SEARCH_INTEGRAL: [f64; 4] = [0.8, 1.0, 1.25, 1.6];
/// The fractions of the margin edge tried.
pub(crate) const SEARCH_EDGE: [f64; 2] = [1.0, 0.9];

/// The crossover a loop of `spec` allows, rad/s: `(d + 1/2) w Ts = 90 - PM - 14 deg` (zero-order
/// hold and delay on an integrator plant with a PI zero at a quarter of the crossover), capped by
/// `max_crossover_hz`.
pub(crate) fn crossover_allowed(spec: &LoopSpec) -> f64 {
    let phase = (90.0 - spec.phase_margin_deg - 14.0).max(5.0).to_radians();
    let w = phase / ((spec.computation_delay_samples as f64 + 0.5) * spec.period());
    match spec.max_crossover_hz {
        Some(f) => w.min(2.0 * std::f64::consts::PI * f),
        None => w,
    }
}

/// The vertex gains with each axis' row scaled by `gain[i]` and its integral gain by
/// `gain[i] integral[i]` (state `[int e_y, e_y, int e_z, e_z]`, rows elevation, azimuth).
fn trim(gains: &[Matrix2x4<f64>], gain: [f64; 2], integral: [f64; 2]) -> Vec<Matrix2x4<f64>> {
    gains
        .iter()
        .map(|k| {
            let mut k = *k;
            for i in 0..2 {
                for j in 0..4 {
                    k[(i, j)] *= gain[i];
                }
                k[(i, 2 * i)] *= integral[i];
            }
            k
        })
        .collect()
}

struct Search<'a> {
    setup: &'a DesignSetup,
    spec: &'a LoopSpec,
    model: LpvModel,
    points: Vec<SchedulingPoint>,
    experiments: Vec<Experiment>,
    runs: AtomicUsize,
    checks: AtomicUsize,
    solves: AtomicUsize,
    cpu_ns: AtomicU64,
}

/// One LMI design of the search.
struct Base {
    disk: f64,
    decay: f64,
    ftb: FtbDesign,
}

/// Per axis: whether it meets the rule at every design point, its smallest phase margin (deg)
/// and its smallest gain-margin magnitude (dB).
type Margins = [(bool, f64, f64); 2];

/// What the runs of one pair of trims measured.
#[derive(Clone, Copy)]
struct Trial {
    gain: [f64; 2],
    integral: [f64; 2],
    iae: [f64; 2],
    peak: [f64; 2],
}

impl Search<'_> {
    fn time<T>(&self, f: impl FnOnce() -> T) -> T {
        let t0 = Instant::now();
        let out = f();
        self.cpu_ns.fetch_add(t0.elapsed().as_nanos() as u64, Ordering::Relaxed);
        out
    }

    fn controller(&self, base: &Base, gain: [f64; 2], integral: [f64; 2]) -> Result<ScheduledStateFeedback> {
        ScheduledStateFeedback::new(
            "candidate",
            trim(&base.ftb.gains, gain, integral),
            base.ftb.polytope.clone(),
            base.ftb.scheduling,
        )
    }

    /// The LMI design in the disk `disk`.
    fn lmi(&self, disk: f64) -> Result<Base> {
        let mut s = self.setup.clone();
        s.loop_spec = None;
        // d stays the budget's; the record of the budget (and its peak bound) is the final design's
        s.budget = None;
        s.spec.c1 = SEARCH_C1;
        s.spec.alpha = 0.0;
        let mut solver = s.options.solver;
        solver.bandwidth = Some(disk / 3.0);
        s.options = SynthesisOptions {
            mode: Mode::MaxDecay,
            scheduling: s.options.scheduling,
            pole_region: Some(PoleRegion {
                min_damping: Some(SEARCH_MIN_DAMPING),
                max_frequency: Some(disk),
                sample_rate_hz: None,
            }),
            solver,
            ..SynthesisOptions::default()
        };
        let d = self.time(|| crate::synthesis::design(&s))?;
        self.solves.fetch_add(d.solver.solves, Ordering::Relaxed);
        let decay = d.certificate.decay_rate_max.unwrap_or(0.0);
        Ok(Base { disk, decay, ftb: FtbDesign::from_design(&d)? })
    }

    /// Whether axis `i` of `k` meets the rule at every design point; with the smallest margins.
    fn margins(&self, k: &dyn Controller) -> Margins {
        let mut out = [(true, f64::INFINITY, f64::INFINITY); 2];
        for p in &self.points {
            self.checks.fetch_add(1, Ordering::Relaxed);
            let a = self.time(|| rule::analyse(&self.model, k, p, self.spec));
            for (i, o) in out.iter_mut().enumerate() {
                match &a {
                    Ok(a) => {
                        o.0 &= rule::axis_violation(a, i, self.spec).is_none();
                        o.1 = o.1.min(a.axes[i].phase_margin_deg.unwrap_or(f64::NEG_INFINITY));
                        o.2 = o.2.min(a.axes[i].gain_margin_db.map_or(f64::INFINITY, f64::abs));
                    }
                    Err(_) => o.0 = false,
                }
            }
        }
        out
    }

    /// The largest row factor of axis `i` meeting the rule (integral factor `z`, the other axis
    /// untrimmed): a log scan over [0.2, 5], then a bisection of the last feasible step.
    fn edge(&self, base: &Base, i: usize, z: f64) -> Option<f64> {
        let ok = |g: f64| {
            let (mut gain, mut integral) = ([1.0; 2], [1.0; 2]);
            gain[i] = g;
            integral[i] = z;
            self.controller(base, gain, integral).is_ok_and(|k| self.margins(&k)[i].0)
        };
        let scan: Vec<f64> = (0..=14).map(|k| 0.2 * 25f64.powf(k as f64 / 14.0)).collect();
        let oks: Vec<bool> = scan.iter().map(|&g| ok(g)).collect();
        let last = oks.iter().rposition(|&b| b)?;
        if last + 1 == scan.len() {
            return Some(scan[last]);
        }
        let (mut lo, mut hi) = (scan[last], scan[last + 1]);
        for _ in 0..10 {
            let m = (lo * hi).sqrt();
            if ok(m) {
                lo = m;
            } else {
                hi = m;
            }
        }
        Some(lo)
    }

    /// Runs every experiment with each pair of trims (in parallel).
    fn trials(&self, base: &Base, pairs: &[([f64; 2], [f64; 2])]) -> Vec<Trial> {
        let n = self.experiments.len();
        let jobs: Vec<usize> = (0..pairs.len() * n).collect();
        let out = super::par_map(&jobs, |j| {
            let (gain, integral) = pairs[j / n];
            self.time(|| {
                let k = self.controller(base, gain, integral).ok()?;
                let r = run_experiment(&self.experiments[j % n], &k).ok()?;
                Some((r.metrics.pitch.iae, r.metrics.yaw.iae, r.metrics.peak_torque))
            })
        });
        self.runs.fetch_add(jobs.len(), Ordering::Relaxed);
        pairs
            .iter()
            .zip(super::axis_totals(&out, n))
            .map(|(&(gain, integral), (iae, peak))| Trial { gain, integral, iae, peak })
            .collect()
    }

    /// The cost of axis `i`: its IAE, infinite over the torque limit.
    fn cost(&self, t: &Trial, i: usize) -> f64 {
        if t.peak[i] <= self.spec.torque_max_nm[i] { t.iae[i] } else { f64::INFINITY }
    }

    /// The best trim of one LMI design (step 2 of the module documentation), as a finalist.
    fn finalist(&self, base: &Base) -> Result<(Trial, Margins)> {
        let mut pairs = Vec::new();
        for &z in &SEARCH_INTEGRAL {
            let e = [0, 1].map(|i| self.edge(base, i, z));
            for &f in &SEARCH_EDGE {
                if let [Some(a), Some(b)] = e {
                    pairs.push(([f * a, f * b], [z, z]));
                }
            }
        }
        if pairs.is_empty() {
            return Err(Error::Infeasible(format!(
                "no trim of the LMI design in the disk {:.0} rad/s meets the margin rule",
                base.disk
            )));
        }
        let trials = self.trials(base, &pairs);
        let mut best = [(f64::INFINITY, 1.0, 1.0); 2];
        for t in &trials {
            for (i, b) in best.iter_mut().enumerate() {
                let c = self.cost(t, i);
                if c < b.0 {
                    *b = (c, t.gain[i], t.integral[i]);
                }
            }
        }
        if best.iter().any(|b| !b.0.is_finite()) {
            return Err(Error::Infeasible(format!(
                "every trim of the LMI design in the disk {:.0} rad/s exceeds the torque limit",
                base.disk
            )));
        }
        let integral = [best[0].2, best[1].2];
        let mut gain = [best[0].1, best[1].1];
        // both axes trimmed at once: lower the row factor of an axis that no longer meets the rule
        for _ in 0..40 {
            let m = self.margins(&self.controller(base, gain, integral)?);
            if m[0].0 && m[1].0 {
                let t = self.trials(base, &[(gain, integral)])[0];
                return Ok((t, m));
            }
            for i in 0..2 {
                if !m[i].0 {
                    gain[i] *= 0.98;
                }
            }
        }
        Err(Error::Infeasible(format!(
            "the trims of the LMI design in the disk {:.0} rad/s do not meet the margin rule together",
            base.disk
        )))
    }

    /// The certified design of a finalist: the FTB conditions for its gains (analysis mode), and
    /// the discrete-time certificate of its sampled loop.
    fn certify(&self, base: &Base, t: &Trial) -> Result<Design> {
        let gains = trim(&base.ftb.gains, t.gain, t.integral);
        let mut s = self.setup.clone();
        s.loop_spec = None;
        s.spec.c1 = SEARCH_C1;
        s.spec.alpha = 0.0;
        s.options = SynthesisOptions {
            mode: Mode::Analysis,
            scheduling: base.ftb.scheduling,
            gains: Some(
                gains.iter().map(crate::synthesis::spec::gain_to_dmatrix).collect::<Vec<DMatrix<f64>>>(),
            ),
            alpha_search: AlphaSearch { min: 0.0, max: Some(0.05), grid: 2, refine: 0 },
            solver: self.setup.options.solver,
            ..SynthesisOptions::default()
        };
        let d = self.time(|| crate::synthesis::design(&s))?;
        self.solves.fetch_add(d.solver.solves, Ordering::Relaxed);
        let k = self.controller(base, t.gain, t.integral)?;
        let c = self.time(|| rule::sampled_certificate(&self.model, &k, &self.points, self.spec))?;
        self.solves.fetch_add(17, Ordering::Relaxed);
        if !c.certified {
            return Err(Error::Infeasible("the sampled loop is not certified".into()));
        }
        Ok(d)
    }
}

/// The design of `setup`'s `[loop]` specification (module documentation), tuned on `experiments`
/// (each run as the spec says: sampled, held, delayed) with margins at the vertices of the
/// design box on the derived LPV model. The record carries the loop (`settings.loop`) and the
/// search (`loop_search`).
///
/// # Errors
/// [`Error::Input`] without a `[loop]` or experiments; [`Error::Infeasible`] when no candidate
/// meets the rule and passes both certificates.
pub(crate) fn design_to_loop(setup: &DesignSetup, experiments: &[Experiment]) -> Result<Design> {
    let Some(spec) = setup.loop_spec else {
        return Err(Error::input(setup.source.as_deref(), "loop", "a design to a loop needs a [loop] table"));
    };
    spec.validate("loop")?;
    if experiments.is_empty() {
        return Err(Error::input(
            setup.source.as_deref(),
            "loop",
            "the search needs at least one experiment",
        ));
    }
    let started = Instant::now();
    let model = LpvModel::new(setup.params.clone(), LpvForm::Derived);
    let points = model.polytope(&setup.bounds)?.vertices.iter().map(|v| v.point).collect();
    let s = Search {
        setup,
        spec: &spec,
        model,
        points,
        experiments: as_run(experiments, &spec),
        runs: AtomicUsize::new(0),
        checks: AtomicUsize::new(0),
        solves: AtomicUsize::new(0),
        cpu_ns: AtomicU64::new(0),
    };
    let wc = crossover_allowed(&spec);
    let mut lmi_designs = Vec::new();
    let mut finalists: Vec<(Base, Trial, Margins)> = Vec::new();
    let mut last_err = None;
    for f in SEARCH_DISKS {
        let disk = f * wc;
        let r = s.lmi(disk).and_then(|b| s.finalist(&b).map(|(t, m)| (b, t, m)));
        match r {
            Ok((b, t, m)) => {
                lmi_designs.push((disk, format!("certified, decay rate {:.1} 1/s", b.decay)));
                finalists.push((b, t, m));
            }
            Err(e @ (Error::Infeasible(_) | Error::Numerical(_))) => {
                lmi_designs.push((disk, e.to_string()));
                last_err = Some(e);
            }
            Err(e) => return Err(e),
        }
    }
    let total = |t: &Trial| t.iae[0] + t.iae[1];
    finalists.sort_by(|a, b| total(&a.1).total_cmp(&total(&b.1)));
    let mut candidates = Vec::new();
    let mut chosen: Option<Design> = None;
    for (b, t, m) in &finalists {
        let verdict = if chosen.is_some() {
            "meets the rule; not needed (a better candidate is certified)".to_string()
        } else {
            match s.certify(b, t) {
                Ok(d) => {
                    chosen = Some(d);
                    "chosen: the lowest IAE meeting the rule, certified (FTB and sampled)".to_string()
                }
                Err(e @ (Error::Infeasible(_) | Error::Numerical(_))) => format!("not certified: {e}"),
                Err(e) => return Err(e),
            }
        };
        candidates.push(LoopCandidate {
            disk_rad_s: b.disk,
            decay_rate: b.decay,
            gain_scale: t.gain,
            integral_scale: t.integral,
            iae: t.iae,
            peak_torque: t.peak,
            phase_margin_deg: [m[0].1, m[1].1],
            gain_margin_db: [m[0].2, m[1].2],
            verdict,
        });
    }
    let Some(mut d) = chosen else {
        let why = last_err.map(|e| e.to_string()).unwrap_or_else(|| "no finalist was certified".into());
        return Err(Error::Infeasible(format!(
            "no design meets PM >= {} deg, GM >= {} dB at {} Hz with {} sample(s) of delay and {:?} N m: {why}",
            spec.phase_margin_deg,
            spec.gain_margin_db,
            spec.sample_rate_hz,
            spec.computation_delay_samples,
            spec.torque_max_nm
        )));
    };
    d.settings.loop_spec = Some(spec);
    d.loop_search = Some(LoopSearch {
        spec,
        lmi_designs,
        candidates,
        lmi_solves: s.solves.into_inner(),
        runs: s.runs.into_inner(),
        margin_checks: s.checks.into_inner(),
        seconds: started.elapsed().as_secs_f64(),
        work_s: s.cpu_ns.into_inner() as f64 * 1e-9,
        experiments: experiments.iter().map(|e| e.scenario.name.clone()).collect(),
    });
    Ok(d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_crossover_allowed_is_the_phase_left_by_hold_delay_and_zero() {
        // 1 kHz, one sample: (1 + 1/2) w 1e-3 = (90 - 45 - 14) deg
        let w = crossover_allowed(&LoopSpec::default());
        assert!((w - 31f64.to_radians() / 1.5e-3).abs() < 1e-9, "{w}");
        let capped = crossover_allowed(&LoopSpec { max_crossover_hz: Some(20.0), ..LoopSpec::default() });
        assert!((capped - 2.0 * std::f64::consts::PI * 20.0).abs() < 1e-9);
        let later = crossover_allowed(&LoopSpec { computation_delay_samples: 2, ..LoopSpec::default() });
        assert!((later / w - 1.5 / 2.5).abs() < 1e-12);
    }

    #[test]
    fn a_trim_scales_each_axis_row_and_its_integral_gain() {
        let k = Matrix2x4::new(-10.0, -1.0, 0.125, 0.25, 0.5, 0.25, -20.0, -2.0);
        let t = trim(&[k], [2.0, 3.0], [1.5, 0.5])[0];
        assert_eq!(t.row(0).iter().copied().collect::<Vec<_>>(), vec![-30.0, -2.0, 0.25, 0.5]);
        assert_eq!(t.row(1).iter().copied().collect::<Vec<_>>(), vec![1.5, 0.75, -30.0, -6.0]);
    }
}
