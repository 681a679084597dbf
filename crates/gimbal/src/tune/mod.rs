//! The yardstick: the best PI for a loop as it runs, found by simulation (`pi-best` in studies).
//!
//! Per axis, `kp` and the zero `z` of `kp (s + z) / s` that minimise that axis' IAE summed over
//! the given experiments (in the paper's study: its tracking and its coupling cell), subject to the
//! rule of a [`LoopSpec`]: phase and gain margins of the sampled loop with the zero-order hold and
//! the computation delay ([`crate::metrics::frequency::rule`], at every given design point), and
//! the peak torque of every run at most `torque_max_nm`. The PI runs in the simulations as the
//! spec says: sampled at `sample_rate_hz`, torque held, `computation_delay_samples` late.
//!
//! The search. For a zero `z`, the margins fall as `kp` rises past the crossover the delay allows,
//! so the feasible gains end at an edge `kp_max(z)`, found by a scan and a bisection on the margins
//! alone (no simulation). Candidates are `kp = f kp_max(z)`: a grid of 12 zeros from 5 to 400
//! rad/s times `f` in {1, 0.8, 0.6}, then golden-section steps in `log z` and in `f` around each
//! axis' best. Both axes are searched at once (one pair of gains per run: the axes' IAE depend
//! mostly on their own gains); the margins are checked again on the final pair, `kp` lowered by 2 %
//! steps on an axis that no longer meets them with the other axis at its final gains.
//! `tests/synthesis/pi_best.rs` compares the result with a dense `kp x z` grid.

pub(crate) mod design;

pub(crate) use design::design_to_loop;

use crate::control::compensation::{Compensated, Compensation};
use crate::control::{Pi, Sampling};
use crate::error::{Error, Result};
use crate::lpv::{LpvModel, SchedulingPoint};
use crate::metrics::frequency::LoopAnalysis;
use crate::metrics::frequency::rule;
use crate::sim::{Experiment, run_experiment};
use crate::synthesis::loop_spec::LoopSpec;
use serde::Serialize;
use std::time::Instant;

/// The name a tuned PI goes by.
pub(crate) const PI_BEST: &str = "pi-best";

/// What the closed-loop runs of one pair of PI gains measured.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PiTrial {
    /// Proportional gains (elevation, azimuth), N m s/rad.
    pub kp: [f64; 2],
    /// Zeros (elevation, azimuth), rad/s.
    pub zero: [f64; 2],
    /// IAE of each axis summed over the experiments, rad (infinite when a run failed).
    pub iae: [f64; 2],
    /// Peak |torque| of each axis over the experiments, N m.
    pub peak_torque: [f64; 2],
}

impl PiTrial {
    /// The objective of axis `i`: its IAE, infinite when the axis breaks the torque limit.
    fn cost(&self, i: usize, spec: &LoopSpec) -> f64 {
        if self.peak_torque[i] <= spec.torque_max_nm[i] { self.iae[i] } else { f64::INFINITY }
    }
}

/// The tuned PI and how it was found.
#[derive(Debug, Clone, Serialize)]
pub struct PiBest {
    /// Proportional gains (elevation, azimuth), N m s/rad.
    pub kp: [f64; 2],
    /// Zeros (elevation, azimuth), rad/s.
    pub zero: [f64; 2],
    /// The final pair's runs.
    pub trial: PiTrial,
    /// The design points the margins were checked at.
    pub points: Vec<SchedulingPoint>,
    /// The loop of the final pair at each design point, as the spec says it runs.
    pub analyses: Vec<LoopAnalysis>,
    /// The discrete-time certificate of the final pair's loop on the design points.
    pub certificate: crate::synthesis::sampled::SampledCertificate,
    /// The rule met.
    pub spec: LoopSpec,
    /// Closed-loop runs made (each experiment counts once).
    pub runs: usize,
    /// Frequency analyses made (margin checks).
    pub margin_checks: usize,
    /// Wall time, s.
    pub seconds: f64,
    /// Sum of the closed-loop runs' own times, s (what they would take one after another: the CPU
    /// time of the search, to within the margin checks).
    pub run_seconds: f64,
}

impl PiBest {
    /// The controller.
    pub fn pi(&self, name: &str) -> Result<Pi> {
        Pi::new(name, self.kp, self.zero)
    }

    /// What the search tried, in words.
    pub fn summary(&self) -> String {
        format!(
            "{} closed-loop runs and {} margin checks in {:.2} s ({:.2} s of runs): kp = {:.4} / {:.4} N m s/rad, \
             z = {:.4} / {:.4} rad/s",
            self.runs,
            self.margin_checks,
            self.seconds,
            self.run_seconds,
            self.kp[0],
            self.kp[1],
            self.zero[0],
            self.zero[1]
        )
    }
}

/// The experiments as the spec runs a controller: sampled, with the computation delay, measured
/// against no certificate.
pub fn as_run(experiments: &[Experiment], spec: &LoopSpec) -> Vec<Experiment> {
    experiments
        .iter()
        .map(|e| Experiment {
            sampling: Sampling::Sampled { rate_hz: spec.sample_rate_hz },
            computation_delay_samples: spec.computation_delay_samples,
            certificate: None,
            ..e.clone()
        })
        .collect()
}

struct Search<'a> {
    model: &'a LpvModel,
    points: &'a [SchedulingPoint],
    spec: &'a LoopSpec,
    experiments: Vec<Experiment>,
    runs: std::sync::atomic::AtomicUsize,
    checks: std::sync::atomic::AtomicUsize,
    run_ns: std::sync::atomic::AtomicU64,
    compensation: Option<&'a Compensation>,
}

/// The axis gains every margin edge is computed with on the other axis: the paper's PI.
const REFERENCE: (f64, f64) = (crate::control::PAPER_KP, crate::control::PAPER_ZERO);

impl Search<'_> {
    fn count(&self, c: &std::sync::atomic::AtomicUsize, n: usize) {
        c.fetch_add(n, std::sync::atomic::Ordering::Relaxed);
    }

    /// Whether axis `i` with `(kp, z)` meets the margin rule at every point, the other axis at
    /// `other`.
    fn axis_ok(&self, i: usize, kp: f64, z: f64, other: (f64, f64)) -> bool {
        let (mut k, mut zz) = ([other.0; 2], [other.1; 2]);
        k[i] = kp;
        zz[i] = z;
        let Ok(pi) = Pi::new(PI_BEST, k, zz) else { return false };
        self.points.iter().all(|p| {
            self.count(&self.checks, 1);
            rule::analyse(self.model, &pi, p, self.spec)
                .is_ok_and(|a| rule::axis_violation(&a, i, self.spec).is_none())
        })
    }

    /// The largest `kp` of axis `i` meeting the rule with zero `z`: a log scan from 0.1 to 1e5
    /// N m s/rad, then a bisection of the last feasible step. `None`: no feasible `kp`.
    fn kp_edge(&self, i: usize, z: f64) -> Option<f64> {
        let scan: Vec<f64> = (0..=30).map(|k| 0.1 * 10f64.powf(6.0 * k as f64 / 30.0)).collect();
        let ok: Vec<bool> = scan.iter().map(|&kp| self.axis_ok(i, kp, z, REFERENCE)).collect();
        let last = ok.iter().rposition(|&b| b)?;
        if last + 1 == scan.len() {
            return Some(scan[last]);
        }
        let (mut lo, mut hi) = (scan[last], scan[last + 1]);
        for _ in 0..14 {
            let m = (lo * hi).sqrt();
            if self.axis_ok(i, m, z, REFERENCE) {
                lo = m;
            } else {
                hi = m;
            }
        }
        Some(lo)
    }

    /// Runs every experiment with each pair of gains (in parallel), in order.
    fn trials(&self, pairs: &[([f64; 2], [f64; 2])]) -> Vec<PiTrial> {
        let n = self.experiments.len();
        let jobs: Vec<usize> = (0..pairs.len() * n).collect();
        let out = par_map(&jobs, |j| {
            let (kp, zero) = pairs[j / n];
            let t0 = Instant::now();
            let exp = &self.experiments[j % n];
            let r = Pi::new(PI_BEST, kp, zero).and_then(|pi| match self.compensation {
                None => run_experiment(exp, &pi),
                Some(c) => run_experiment(exp, &Compensated::new(std::sync::Arc::new(pi), c.clone())),
            });
            self.run_ns.fetch_add(t0.elapsed().as_nanos() as u64, std::sync::atomic::Ordering::Relaxed);
            r.ok().map(|r| (r.metrics.pitch.iae, r.metrics.yaw.iae, r.metrics.peak_torque))
        });
        self.count(&self.runs, jobs.len());
        pairs
            .iter()
            .zip(axis_totals(&out, n))
            .map(|(&(kp, zero), (iae, peak_torque))| PiTrial { kp, zero, iae, peak_torque })
            .collect()
    }
}

/// The outcome of one run for the tuners: (pitch IAE, yaw IAE, peak |torque| per axis); `None`
/// for a failed run.
pub(crate) type RunOutcome = Option<(f64, f64, [f64; 2])>;

/// Per candidate, from the outcomes of its `n` runs (candidate-major, the experiments in order):
/// each axis' IAE summed over the experiments (infinite when a run failed) and each axis' peak
/// |torque|.
pub(crate) fn axis_totals(out: &[RunOutcome], n: usize) -> Vec<([f64; 2], [f64; 2])> {
    out.chunks(n.max(1))
        .map(|runs| {
            let (mut iae, mut peak) = ([0.0f64; 2], [0.0f64; 2]);
            for r in runs {
                match r {
                    Some((a, b, pk)) => {
                        iae[0] += a;
                        iae[1] += b;
                        peak = [peak[0].max(pk[0]), peak[1].max(pk[1])];
                    }
                    None => iae = [f64::INFINITY; 2],
                }
            }
            (iae, peak)
        })
        .collect()
}

/// One axis' candidate: `log z` and the fraction `f` of the edge gain.
#[derive(Clone, Copy, Debug)]
struct Cand {
    log_z: f64,
    f: f64,
    edge: Option<f64>,
}

/// Finds the best PI (see the module documentation) for `experiments` (each run as `spec` says)
/// with margins checked at `points` on `model`.
///
/// # Errors
/// [`Error::Input`] for a bad spec or no experiments or points; [`Error::Infeasible`] when no
/// gains of some axis meet the rule.
pub fn tune_pi(
    model: &LpvModel,
    points: &[SchedulingPoint],
    experiments: &[Experiment],
    spec: &LoopSpec,
) -> Result<PiBest> {
    tune_pi_with(model, points, experiments, spec, None)
}

/// [`tune_pi`] with a compensation in every simulation (`pi-best` with `compensation`: the best PI
/// *with* that feed-forward). The margins are the PI's own, as without: the feed-forward is outside
/// the loop they are of ([`crate::control::compensation`]).
pub fn tune_pi_with(
    model: &LpvModel,
    points: &[SchedulingPoint],
    experiments: &[Experiment],
    spec: &LoopSpec,
    compensation: Option<&Compensation>,
) -> Result<PiBest> {
    spec.validate("loop")?;
    if experiments.is_empty() || points.is_empty() {
        return Err(Error::input(None, "pi-best", "needs at least one experiment and one design point"));
    }
    let started = Instant::now();
    let s = Search {
        model,
        points,
        spec,
        experiments: as_run(experiments, spec),
        runs: Default::default(),
        checks: Default::default(),
        run_ns: Default::default(),
        compensation,
    };
    let (z_lo, z_hi, nz) = (5f64, 400f64, 12usize);
    let zs: Vec<f64> = (0..nz).map(|k| z_lo.ln() + (z_hi / z_lo).ln() * k as f64 / (nz - 1) as f64).collect();
    let edges: Vec<[Option<f64>; 2]> = zs.iter().map(|&lz| [0, 1].map(|i| s.kp_edge(i, lz.exp()))).collect();
    let kp_of = |c: &Cand| c.edge.map(|e| c.f * e);
    // the pair of gains of two axis candidates (an axis without a feasible kp gets a placeholder
    // whose cost is set infinite)
    let pair = |c: [Cand; 2]| -> ([f64; 2], [f64; 2]) {
        ([0, 1].map(|i| kp_of(&c[i]).unwrap_or(REFERENCE.0)), [0, 1].map(|i| c[i].log_z.exp()))
    };
    let cost = |t: &PiTrial, c: &[Cand; 2], i: usize| {
        if c[i].edge.is_none() { f64::INFINITY } else { t.cost(i, spec) }
    };
    let mut best: [(f64, Cand); 2] = [(f64::INFINITY, Cand { log_z: 0.0, f: 1.0, edge: None }); 2];
    let consider = |t: &PiTrial, c: &[Cand; 2], best: &mut [(f64, Cand); 2]| {
        for i in 0..2 {
            let v = cost(t, c, i);
            if v < best[i].0 {
                best[i] = (v, c[i]);
            }
        }
    };
    // 1. the grid
    let fracs = [1.0, 0.8, 0.6];
    let mut grid: Vec<[Cand; 2]> = Vec::new();
    for (k, &lz) in zs.iter().enumerate() {
        for &f in &fracs {
            grid.push([0, 1].map(|i| Cand { log_z: lz, f, edge: edges[k][i] }));
        }
    }
    let pairs: Vec<_> = grid.iter().map(|c| pair(*c)).collect();
    for (t, c) in s.trials(&pairs).iter().zip(&grid) {
        consider(t, c, &mut best);
    }
    for (i, axis) in ["elevation", "azimuth"].iter().enumerate() {
        if !best[i].0.is_finite() {
            return Err(Error::Infeasible(format!(
                "pi-best: no PI gains of the {axis} axis meet PM >= {} deg, GM >= {} dB at {} Hz with {} \
                 sample(s) of delay and a peak torque of at most {} N m (zeros {z_lo}-{z_hi} rad/s tried)",
                spec.phase_margin_deg,
                spec.gain_margin_db,
                spec.sample_rate_hz,
                spec.computation_delay_samples,
                spec.torque_max_nm[i]
            )));
        }
    }
    // 2. golden-section steps, both axes at once: first in log z at the best fraction, then in f
    let step = (z_hi / z_lo).ln() / (nz - 1) as f64;
    let edge_at = |i: usize, lz: f64| s.kp_edge(i, lz.exp());
    let golden = |lo: [f64; 2], hi: [f64; 2], iters: usize, in_z: bool, best: &mut [(f64, Cand); 2]| {
        let g = (5f64.sqrt() - 1.0) / 2.0;
        let base = [best[0].1, best[1].1];
        let cand = |x: [f64; 2]| -> [Cand; 2] {
            [0, 1].map(|i| {
                if in_z {
                    Cand { log_z: x[i], f: base[i].f, edge: edge_at(i, x[i]) }
                } else {
                    Cand { f: x[i], ..base[i] }
                }
            })
        };
        let (mut a, mut b) = (lo, hi);
        let mut c = [0, 1].map(|i| b[i] - g * (b[i] - a[i]));
        let mut d = [0, 1].map(|i| a[i] + g * (b[i] - a[i]));
        let eval = |x: [f64; 2], best: &mut [(f64, Cand); 2]| -> [f64; 2] {
            let cs = cand(x);
            let t = s.trials(&[pair(cs)])[0];
            consider(&t, &cs, best);
            [0, 1].map(|i| cost(&t, &cs, i))
        };
        let (mut fc, mut fd) = (eval(c, best), eval(d, best));
        for _ in 0..iters {
            let mut x = [0.0; 2];
            let mut left = [false; 2];
            for i in 0..2 {
                if fc[i] < fd[i] {
                    b[i] = d[i];
                    d[i] = c[i];
                    fd[i] = fc[i];
                    c[i] = b[i] - g * (b[i] - a[i]);
                    x[i] = c[i];
                    left[i] = true;
                } else {
                    a[i] = c[i];
                    c[i] = d[i];
                    fc[i] = fd[i];
                    d[i] = a[i] + g * (b[i] - a[i]);
                    x[i] = d[i];
                }
            }
            let fx = eval(x, best);
            for i in 0..2 {
                if left[i] {
                    fc[i] = fx[i];
                } else {
                    fd[i] = fx[i];
                }
            }
        }
    };
    let lz = [best[0].1.log_z, best[1].1.log_z];
    golden([lz[0] - step, lz[1] - step], [lz[0] + step, lz[1] + step], 6, true, &mut best);
    let f = [best[0].1.f, best[1].1.f];
    golden(
        [(f[0] - 0.25).max(0.2), (f[1] - 0.25).max(0.2)],
        [(f[0] + 0.1).min(1.0), (f[1] + 0.1).min(1.0)],
        5,
        false,
        &mut best,
    );
    // 3. the final pair, margins checked with both axes at their final gains
    let mut kp = [0, 1].map(|i| kp_of(&best[i].1).expect("a finite cost has an edge"));
    let zero = [0, 1].map(|i| best[i].1.log_z.exp());
    for i in 0..2 {
        let j = 1 - i;
        let mut tries = 0;
        while !s.axis_ok(i, kp[i], zero[i], (kp[j], zero[j])) {
            tries += 1;
            if tries > 40 {
                return Err(Error::Infeasible(format!(
                    "pi-best: the {} axis does not meet the margin rule with the other axis at its tuned gains",
                    ["elevation", "azimuth"][i]
                )));
            }
            kp[i] *= 0.98;
        }
    }
    let trial = s.trials(&[(kp, zero)])[0];
    let pi = Pi::new(PI_BEST, kp, zero)?;
    let analyses = points.iter().map(|p| rule::analyse(model, &pi, p, spec)).collect::<Result<Vec<_>>>()?;
    s.count(&s.checks, points.len());
    let certificate = rule::sampled_certificate(model, &pi, points, spec)?;
    Ok(PiBest {
        points: points.to_vec(),
        certificate,
        kp,
        zero,
        trial,
        analyses,
        spec: *spec,
        runs: s.runs.into_inner(),
        margin_checks: s.checks.into_inner(),
        seconds: started.elapsed().as_secs_f64(),
        run_seconds: s.run_ns.into_inner() as f64 * 1e-9,
    })
}

/// `f` on every index of `jobs`, in order: in parallel with the `apps` feature (rayon, through
/// [`crate::shard::par_map_indexed`]); one after the other without it (the designer's WebAssembly
/// module, which has one thread).
pub(crate) fn par_map<T: Send>(jobs: &[usize], f: impl Fn(usize) -> T + Sync + Send) -> Vec<T> {
    #[cfg(feature = "apps")]
    {
        crate::shard::par_map_indexed(jobs, None, f)
    }
    #[cfg(not(feature = "apps"))]
    {
        jobs.iter().map(|&j| f(j)).collect()
    }
}

/// The experiments a design to a loop is tuned on outside a study (`gimbal design`): the paper's
/// two (sec. 4: the 6 deg/s trapezoid on one channel, base motion 3 deg/s at 3 Hz on all three
/// axes, 13 s), run on the design's gimbal with every effect.
pub(crate) fn default_experiments(setup: &crate::synthesis::DesignSetup) -> Vec<Experiment> {
    [crate::control::Channel::Pitch, crate::control::Channel::Yaw]
        .map(|c| {
            let mut e = crate::sim::paper_experiment(c);
            e.scenario.gimbal = crate::model::Gimbal::new(setup.params.clone(), e.scenario.gimbal.effects);
            e
        })
        .to_vec()
}

/// The design of a design problem as `gimbal design` makes it: with a `[loop]`, the search of
/// `design_to_loop` on `default_experiments`; else the synthesis ([`crate::synthesis::design`]).
pub fn design_setup(setup: &crate::synthesis::DesignSetup) -> Result<crate::synthesis::Design> {
    if setup.loop_spec.is_some() {
        design_to_loop(setup, &default_experiments(setup))
    } else {
        crate::synthesis::design(setup)
    }
}
