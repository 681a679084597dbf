//! The synthesis objectives: one LMI solve for feasibility and max-margin, and the searches around
//! it (min-gamma, max-decay, the alpha line search of min-c2 and analysis), each solve checked
//! independently, with the explanations of an infeasible one.

use super::result::{self, AlphaPoint};
use super::solve::{C2, LmiSetup, LmiSolution, lmi_mode};
use super::spec::{FtbSpec, Mode, PoleRegion, Scheduling, SynthesisOptions};
use super::verify::{CertificateValues, CheckInput, PlantVertex, Verification};
use super::{scaling, solve, spec, verify};
use crate::error::{Error, Result};
use crate::format::sig_trim;
use crate::lpv::Polytope;
use nalgebra::DMatrix;
use std::time::Instant;

/// A certified synthesis (or analysis) result for a list of vertices.
#[derive(Debug, Clone)]
pub struct Synthesis {
    /// The solution of the final LMI problem.
    pub solution: LmiSolution,
    /// The independent check of it (always passed: otherwise the synthesis is an error).
    pub verification: Verification,
    /// The specification of the certificate: the alpha it holds for, and in `min-c2` / analysis
    /// mode the optimised c2.
    pub spec: FtbSpec,
    /// The alpha line search (min-c2, analysis).
    pub alpha_search: Option<Vec<AlphaPoint>>,
    /// LMI solves made.
    pub solves: usize,
    /// Wall time of all solves, s.
    pub solve_time_s: f64,
    /// The options the certificate holds for: the given ones, except that in `min-gamma` mode
    /// `hinf.gamma` is the deployed bound and in `max-decay` mode `stability.decay_rate` the
    /// deployed decay rate.
    pub options: SynthesisOptions,
    /// `min-gamma`: the smallest gamma found (the design is certified at `hinf.backoff` times it).
    pub gamma_min: Option<f64>,
    /// `max-decay`: the largest decay rate the bisection certified (the design is certified at
    /// `decay_search.backoff` times it).
    pub decay_rate_max: Option<f64>,
    /// `max-decay`: every point of the bisection.
    pub decay_search: Option<Vec<result::DecayPoint>>,
}

impl Synthesis {
    /// The result of a final solve after `solves` solves since `start`, without any search's record.
    fn of(
        solution: LmiSolution,
        verification: Verification,
        spec: FtbSpec,
        solves: usize,
        start: Instant,
        options: SynthesisOptions,
    ) -> Synthesis {
        Synthesis {
            solution,
            verification,
            spec,
            alpha_search: None,
            solves,
            solve_time_s: start.elapsed().as_secs_f64(),
            options,
            gamma_min: None,
            decay_rate_max: None,
            decay_search: None,
        }
    }
}

/// The largest `||K_j||_2`.
pub fn max_gain_norm(gains: &[DMatrix<f64>]) -> f64 {
    gains.iter().map(|k| k.clone().svd(false, false).singular_values.max()).fold(0.0, f64::max)
}

fn check_vertices(vertices: &[PlantVertex], spec: &FtbSpec) -> Result<()> {
    let first = vertices.first().ok_or_else(|| Error::input(None, "vertices", "no vertices"))?;
    let (n, m, l) = (first.a.nrows(), first.b.ncols(), first.g.ncols());
    for (i, v) in vertices.iter().enumerate() {
        if v.a.shape() != (n, n) || v.b.shape() != (n, m) || v.g.shape() != (n, l) {
            return Err(Error::input(
                None,
                format!("vertices[{i}]"),
                format!(
                    "shapes A {:?}, B {:?}, G {:?} differ from vertex 1's",
                    v.a.shape(),
                    v.b.shape(),
                    v.g.shape()
                ),
            ));
        }
        if v.a.iter().chain(v.b.iter()).chain(v.g.iter()).any(|x| !x.is_finite()) {
            return Err(Error::input(None, format!("vertices[{i}]"), "non-finite entry in A, B or G"));
        }
    }
    if spec.r.shape() != (n, n) {
        return Err(Error::input(
            None,
            "R",
            format!("is {:?}, the state has {n} components", spec.r.shape()),
        ));
    }
    Ok(())
}

/// One solve and its independent check. `c2_check` is the c2 (41) is verified with.
fn solve_and_verify(
    vertices: &[PlantVertex],
    spec: &FtbSpec,
    options: &SynthesisOptions,
    c2: C2,
    max_margin: bool,
) -> Result<(LmiSolution, Verification)> {
    let st = LmiSetup {
        vertices,
        spec,
        c2,
        scheduling: options.scheduling,
        gain_bound: options.gain_bound,
        stability: options.stability,
        gains: options.gains.as_deref(),
        max_margin,
        solver: options.solver,
        scaling: options.scaling_bandwidth().map(|w0| scaling::Scaling::new(vertices, w0)),
        pole_region: options.pole_region,
        hinf: options.hinf.clone(),
    };
    let sol = solve::solve(&st)?;
    let cert = CertificateValues {
        q1: sol.q1.clone(),
        q2: sol.q2.clone(),
        lambda1: sol.lambda1,
        lambda2: sol.lambda2,
        lambda3: sol.lambda3,
    };
    let v = verify::recheck(&CheckInput {
        vertices,
        spec,
        c2: sol.c2,
        scheduling: options.scheduling,
        gains: &sol.gains,
        cert: &cert,
        gain_bound: if options.mode == Mode::Analysis { None } else { options.gain_bound },
        stability: options.stability,
        pole_region: options.pole_region,
        hinf: options.hinf.as_ref().zip(sol.gamma),
    });
    if !v.passed {
        let failing: Vec<String> = v
            .checks
            .iter()
            .filter(|c| !c.passed)
            .map(|c| format!("{} (margin {:.3e}, needs > {:.1e})", c.name, c.margin, c.tolerance))
            .collect();
        return Err(Error::Numerical(format!(
            "the solver's point passed the LMI layer's certificate but not the independent check \
             rebuilt from K_j = L_j X^-1: {}. Try a larger solver.margin or a tighter solver.tol",
            failing.join(", ")
        )));
    }
    Ok((sol, v))
}

/// The hint for an infeasible feasibility / max-margin problem: what to change.
fn infeasible_hint(vertices: &[PlantVertex], spec: &FtbSpec, options: &SynthesisOptions) -> String {
    let cap = spec.alpha_cap();
    if spec.alpha >= cap {
        return format!(
            "alpha = {} is not below the cap ln(c2^2/c1^2)/T = {cap:.6}: (39) and (41) cannot hold \
             together; lower alpha below {cap:.4} or raise c2 above c1 e^(alpha T / 2) = {}",
            spec.alpha,
            sig_trim(spec.c1 * (spec.alpha * spec.t / 2.0).exp(), 6)
        );
    }
    let mut extra = String::new();
    if let (Some(k), Some(st)) = (options.gain_bound, options.stability)
        && st.decay_rate > 0.0
    {
        // With integral states a decay rate sigma forces cond(X) >~ sigma^2, and the gain-bound
        // LMI (X >= mu I, [X, L'; L, k^2 mu I] >= 0) bounds K X K' by k^2 lambda_min(X): the two
        // conflict well before ||K_j|| itself reaches k.
        extra = format!(
            " The decay rate {} 1/s and the gain bound {k} conflict: poles left of -sigma need \
             integral gains of about sigma^2 J and an X with condition number >~ sigma^2, and the \
             gain-bound LMI is conservative by that condition number; raise gain_bound or lower \
             decay_rate.",
            st.decay_rate
        );
    }
    let probe = SynthesisOptions { mode: Mode::MinC2, ..options.clone() };
    let hint = match solve_and_verify(vertices, spec, &probe, C2::Minimised, false) {
        Ok((sol, _)) => format!(
            "the smallest c2 certifiable at alpha = {} with these options is about {} (a min-c2 \
             solve): raise c2 above it, or change alpha (min-c2 mode searches it), d, the box or the \
             gain bound",
            spec.alpha,
            sig_trim(sol.c2, 6)
        ),
        Err(_) => format!(
            "no c2 is certifiable at alpha = {} with these options (a min-c2 solve is infeasible \
             too): change alpha, d, the box, the gain bound or the stability option",
            spec.alpha
        ),
    };
    hint + &extra
}

/// Synthesises (or, in analysis mode, analyses) an FTB state feedback for the vertices of a
/// polytope, any number N of them, and checks the result independently.
///
/// * `feasibility` / `max-margin`: one solve at `spec.alpha` with `spec.c2` in (41).
/// * `min-c2` / `analysis`: `c2^2` minimised at every alpha of the line search
///   ([`spec::AlphaSearch`], plus `spec.alpha` itself); the result is the alpha with the smallest
///   certified c2.
///
/// Errors: [`Error::Input`] for bad settings, [`Error::Infeasible`] (naming the constraints of
/// the infeasibility certificate and the setting to change), [`Error::Numerical`] when the solver
/// fails or its point does not pass the independent check.
pub fn synthesize(vertices: &[PlantVertex], spec: &FtbSpec, options: &SynthesisOptions) -> Result<Synthesis> {
    spec.validate()?;
    options.validate()?;
    check_vertices(vertices, spec)?;
    if let Some(g) = &options.gains {
        if g.len() != vertices.len() {
            return Err(Error::input(
                None,
                "gains",
                format!("{} gains for {} vertices", g.len(), vertices.len()),
            ));
        }
        let (m, n) = (vertices[0].b.ncols(), vertices[0].a.nrows());
        if let Some((j, _)) = g.iter().enumerate().find(|(_, k)| k.shape() != (m, n)) {
            return Err(Error::input(None, format!("gains[{j}]"), format!("must be {m} x {n}")));
        }
    }
    if let Some(h) = &options.hinf
        && let Some(&i) = h.outputs.iter().find(|&&i| i >= vertices[0].a.nrows())
    {
        return Err(Error::input(
            None,
            "hinf.outputs",
            format!("state {i} does not exist: the state has {} components (0-based)", vertices[0].a.nrows()),
        ));
    }
    if options.scheduling == Scheduling::Paper && vertices.len() != 4 {
        return Err(Error::input(None, "scheduling", "\"paper\" (eqs 49-52) needs exactly 4 vertices"));
    }
    let start = Instant::now();
    match options.mode {
        Mode::Feasibility | Mode::MaxMargin => {
            let (c2, mm) = lmi_mode(options.mode, spec.c2);
            let (solution, verification) = solve_or_explain(vertices, spec, options, c2, mm, "")?;
            Ok(Synthesis::of(solution, verification, spec.clone(), 1, start, options.clone()))
        }
        Mode::MinGamma => min_gamma(vertices, spec, options, start),
        Mode::MaxDecay => max_decay(vertices, spec, options, start),
        Mode::MinC2 | Mode::Analysis => line_search(vertices, spec, options, start),
    }
}

/// One solve and check; an infeasible verdict gets the hint of [`infeasible_hint`]. `what` names
/// the extra requirement in the message (empty for none).
fn solve_or_explain(
    vertices: &[PlantVertex],
    spec: &FtbSpec,
    options: &SynthesisOptions,
    c2: C2,
    mm: bool,
    what: &str,
) -> Result<(LmiSolution, Verification)> {
    match solve_and_verify(vertices, spec, options, c2, mm) {
        Err(Error::Infeasible(msg)) => {
            let probe = SynthesisOptions { mode: Mode::Feasibility, ..options.clone() };
            let hint = infeasible_hint(vertices, spec, &probe);
            let conflict = conflicting_requirements(vertices, spec, options, c2, mm);
            Err(Error::Infeasible(format!(
                "no FTB state feedback{what} with (c1, c2, T, d, alpha) = ({}, {}, {}, {}, {}): {msg}. \
                 {conflict}{hint}",
                spec.c1, spec.c2, spec.t, spec.d, spec.alpha
            )))
        }
        other => other,
    }
}

/// Which of the optional requirements conflict, found by dropping each in turn: the shares of a
/// Farkas certificate depend on how each block is scaled (a well-scaled block with large constants,
/// like (41), can carry most of the weight), while a deletion test names requirements that
/// provably cannot hold together with the rest. Empty when there are no optional requirements.
fn conflicting_requirements(
    vertices: &[PlantVertex],
    spec: &FtbSpec,
    options: &SynthesisOptions,
    c2: C2,
    mm: bool,
) -> String {
    let o = options;
    let mut drops: Vec<(&str, SynthesisOptions)> = Vec::new();
    if o.stability.is_some() {
        drops.push(("the decay rate ([stability])", SynthesisOptions { stability: None, ..o.clone() }));
    }
    if let Some(pr) = o.pole_region {
        if pr.radius().is_some() {
            let rest = PoleRegion { max_frequency: None, sample_rate_hz: None, ..pr };
            let rest = rest.min_damping.is_some().then_some(rest);
            drops.push(("the pole-region disk", SynthesisOptions { pole_region: rest, ..o.clone() }));
        }
        if pr.min_damping.is_some() {
            let rest = PoleRegion { min_damping: None, ..pr };
            let rest = rest.radius().is_some().then_some(rest);
            drops.push(("the damping cone", SynthesisOptions { pole_region: rest, ..o.clone() }));
        }
    }
    if o.hinf.as_ref().is_some_and(|h| h.gamma.is_some()) {
        drops.push(("the L2-gain bound", SynthesisOptions { hinf: None, ..o.clone() }));
    }
    if o.gain_bound.is_some() && o.mode != Mode::Analysis {
        drops.push(("the gain bound", SynthesisOptions { gain_bound: None, ..o.clone() }));
    }
    if drops.is_empty() {
        return String::new();
    }
    let names: Vec<&str> = drops.iter().map(|d| d.0).collect();
    let culprits: Vec<&str> = drops
        .iter()
        .filter(|(_, opt)| solve_and_verify(vertices, spec, opt, c2, mm).is_ok())
        .map(|d| d.0)
        .collect();
    if culprits.is_empty() {
        format!(
            "Dropping any one of {} alone does not make it feasible: the FTB specification (with what \
             remains) is the obstacle. ",
            names.join(", ")
        )
    } else {
        format!(
            "Requirements in conflict (a deletion test; the problem is feasible without any one of \
             them): {}, with the FTB specification{}. ",
            culprits.join(", "),
            if culprits.len() < names.len() { " and the other requirements" } else { "" }
        )
    }
}

/// `min-gamma`: minimise gamma, then re-solve at `backoff * gamma_min` (a feasibility solve:
/// its central point keeps margin in every condition and has smaller gains than the optimum).
fn min_gamma(
    vertices: &[PlantVertex],
    spec: &FtbSpec,
    options: &SynthesisOptions,
    start: Instant,
) -> Result<Synthesis> {
    let h = options.hinf.clone().unwrap_or_default();
    let c2 = C2::Fixed(spec.c2);
    let minimise =
        SynthesisOptions { hinf: Some(spec::Hinf { gamma: None, ..h.clone() }), ..options.clone() };
    let (sol_min, ver_min) =
        solve_or_explain(vertices, spec, &minimise, c2, false, " with an L2-gain bound")?;
    let gamma_min =
        sol_min.gamma.ok_or_else(|| Error::Numerical("min-gamma: the solve returned no gamma".into()))?;
    let deployed = SynthesisOptions {
        hinf: Some(spec::Hinf { gamma: Some(gamma_min * h.backoff), ..h.clone() }),
        ..options.clone()
    };
    let mut solves = 1;
    // At backoff = 1 the re-solve sits on the boundary: keep the minimiser's (checked) point.
    let (solution, verification, options) = if h.backoff > 1.0 {
        solves += 1;
        match solve_and_verify(vertices, spec, &deployed, c2, false) {
            Ok((s, v)) => (s, v, deployed),
            Err(Error::Infeasible(_) | Error::Numerical(_)) => {
                (sol_min, ver_min, minimise_as_certified(&minimise, gamma_min))
            }
            Err(e) => return Err(e),
        }
    } else {
        (sol_min, ver_min, minimise_as_certified(&minimise, gamma_min))
    };
    Ok(Synthesis {
        gamma_min: Some(gamma_min),
        ..Synthesis::of(solution, verification, spec.clone(), solves, start, options)
    })
}

fn minimise_as_certified(o: &SynthesisOptions, gamma: f64) -> SynthesisOptions {
    let h = o.hinf.clone().unwrap_or_default();
    SynthesisOptions { hinf: Some(spec::Hinf { gamma: Some(gamma), ..h }), ..o.clone() }
}

/// `max-decay`: bisection on the decay rate sigma between the floor `stability.decay_rate` (0 by
/// default) and the ceiling (`decay_search.max`, else the disk radius, else 1000 1/s), each point
/// one feasibility solve with every other condition; then the design is re-solved at
/// `backoff * sigma_max`. The feasible set shrinks as sigma grows (`He(Phi) + 2 sigma X < 0` with
/// `X > 0`), so the bisection is exact up to `rel_tol`; a point the solver fails on counts as not
/// certified (the search can only end lower, never with an unchecked design).
fn max_decay(
    vertices: &[PlantVertex],
    spec: &FtbSpec,
    options: &SynthesisOptions,
    start: Instant,
) -> Result<Synthesis> {
    let ds = options.decay_search;
    let floor = options.stability.map_or(0.0, |s| s.decay_rate);
    let ceiling =
        ds.max.or(options.pole_region.and_then(|p| p.radius())).unwrap_or(spec::DecaySearch::DEFAULT_MAX);
    let at = |sigma: f64| SynthesisOptions {
        mode: Mode::Feasibility,
        stability: Some(spec::Stability { decay_rate: sigma }),
        ..options.clone()
    };
    let c2 = C2::Fixed(spec.c2);
    let mut points: Vec<result::DecayPoint> = Vec::new();
    let mut solves = 0usize;
    let mut eval =
        |sigma: f64, points: &mut Vec<result::DecayPoint>| -> Result<Option<(LmiSolution, Verification)>> {
            solves += 1;
            let (res, verdict) = match solve_and_verify(vertices, spec, &at(sigma), c2, false) {
                Ok(x) => (Some(x), "certified"),
                Err(Error::Infeasible(_)) => (None, "infeasible"),
                Err(Error::Numerical(_)) => (None, "numerical failure"),
                Err(e) => return Err(e),
            };
            points.push(result::DecayPoint { decay_rate: sigma, verdict: verdict.into() });
            Ok(res)
        };
    let Some(mut best) = eval(floor, &mut points)? else {
        // The floor itself: the full verdict with its hint.
        let (c2, mm) = (C2::Fixed(spec.c2), false);
        solve_or_explain(vertices, spec, &at(floor), c2, mm, &format!(" with decay rate >= {floor} 1/s"))?;
        return Err(Error::Numerical(format!(
            "max-decay: the floor decay rate {floor} 1/s failed once and passed on a second solve"
        )));
    };
    let (mut lo, mut hi) = (floor, ceiling);
    if let Some(top) = eval(ceiling, &mut points)? {
        best = top;
        lo = ceiling;
    } else {
        while (hi - lo) > ds.rel_tol * hi {
            let mid = if lo <= 0.0 {
                hi / 4.0
            } else if hi / lo > 2.0 {
                (lo * hi).sqrt()
            } else {
                0.5 * (lo + hi)
            };
            match eval(mid, &mut points)? {
                Some(x) => {
                    best = x;
                    lo = mid;
                }
                None => hi = mid,
            }
        }
    }
    let sigma_max = lo;
    let deploy = (ds.backoff * sigma_max).max(floor);
    let (solution, verification, sigma) = if deploy < sigma_max {
        match eval(deploy, &mut points)? {
            Some((s, v)) => (s, v, deploy),
            None => (best.0, best.1, sigma_max),
        }
    } else {
        (best.0, best.1, sigma_max)
    };
    points.sort_by(|p, q| p.decay_rate.total_cmp(&q.decay_rate));
    let deployed =
        SynthesisOptions { stability: Some(spec::Stability { decay_rate: sigma }), ..options.clone() };
    Ok(Synthesis {
        decay_rate_max: Some(sigma_max),
        decay_search: Some(points),
        ..Synthesis::of(solution, verification, spec.clone(), solves, start, deployed)
    })
}

fn line_search(
    vertices: &[PlantVertex],
    spec: &FtbSpec,
    options: &SynthesisOptions,
    start: Instant,
) -> Result<Synthesis> {
    let search = options.alpha_search;
    let hi = search.max.unwrap_or(0.999 * spec.alpha_cap());
    let lo = search.min;
    if hi <= lo {
        return Err(Error::input(
            None,
            "alpha_search.max",
            format!(
                "the search interval [{lo}, {hi}] is empty (the cap of the configured c2 is {:.6})",
                spec.alpha_cap()
            ),
        ));
    }
    let mut solves = 0usize;
    // the grid, the given alpha and the refinement (a point solved twice is not counted)
    let bar = crate::progress::here((search.grid + 1 + search.refine) as u64, "alpha search");
    let mut points: Vec<AlphaPoint> = Vec::new();
    let mut best: Option<(f64, LmiSolution, Verification)> = None;
    let mut last_err: Option<Error> = None;
    let mut eval = |alpha: f64,
                    solves: &mut usize,
                    points: &mut Vec<AlphaPoint>,
                    best: &mut Option<(f64, LmiSolution, Verification)>|
     -> Result<f64> {
        if let Some(p) = points.iter().find(|p| p.alpha == alpha) {
            return Ok(p.c2.unwrap_or(f64::INFINITY));
        }
        crate::progress::check_cancel()?;
        *solves += 1;
        if let Some(b) = &bar {
            b.inc(1);
        }
        let s = spec.with_alpha(alpha);
        match solve_and_verify(vertices, &s, options, C2::Minimised, false) {
            Ok((sol, ver)) => {
                let c2 = sol.c2;
                let gain_norm = (options.mode == Mode::MinC2).then(|| max_gain_norm(&sol.gains));
                points.push(AlphaPoint { alpha, c2: Some(c2), gain_norm });
                if best.as_ref().is_none_or(|b| c2 < b.1.c2) {
                    *best = Some((alpha, sol, ver));
                }
                Ok(c2)
            }
            Err(e @ (Error::Infeasible(_) | Error::Numerical(_))) => {
                points.push(AlphaPoint { alpha, c2: None, gain_norm: None });
                last_err = Some(e);
                Ok(f64::INFINITY)
            }
            Err(e) => Err(e),
        }
    };
    let grid: Vec<f64> =
        (0..search.grid).map(|k| lo + (hi - lo) * k as f64 / (search.grid - 1) as f64).collect();
    let mut values = Vec::with_capacity(grid.len());
    for &a in &grid {
        values.push(eval(a, &mut solves, &mut points, &mut best)?);
    }
    if spec.alpha >= lo && spec.alpha <= hi {
        eval(spec.alpha, &mut solves, &mut points, &mut best)?;
    }
    // Golden-section refinement around the best grid point.
    let k = values.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1)).map(|(k, _)| k).unwrap_or(0);
    if values[k].is_finite() && search.refine > 0 {
        let (mut a, mut b) = (grid[k.saturating_sub(1)], grid[(k + 1).min(grid.len() - 1)]);
        let g = (5f64.sqrt() - 1.0) / 2.0;
        let mut x1 = b - g * (b - a);
        let mut x2 = a + g * (b - a);
        let mut f1 = eval(x1, &mut solves, &mut points, &mut best)?;
        let mut f2 = eval(x2, &mut solves, &mut points, &mut best)?;
        for _ in 2..search.refine.max(2) {
            if f1 <= f2 {
                b = x2;
                x2 = x1;
                f2 = f1;
                x1 = b - g * (b - a);
                f1 = eval(x1, &mut solves, &mut points, &mut best)?;
            } else {
                a = x1;
                x1 = x2;
                f1 = f2;
                x2 = a + g * (b - a);
                f2 = eval(x2, &mut solves, &mut points, &mut best)?;
            }
        }
    }
    points.sort_by(|p, q| p.alpha.total_cmp(&q.alpha));
    let Some((alpha, solution, verification)) = best else {
        let what = if options.mode == Mode::Analysis {
            "the given gains do not satisfy the FTB conditions (39)-(45)"
        } else {
            "no FTB state feedback exists"
        };
        let detail = last_err.map(|e| e.to_string()).unwrap_or_default();
        return Err(Error::Infeasible(format!(
            "{what} for any alpha in [{lo}, {hi:.6}] ({solves} solves; last: {detail}). Change d, the box, \
             the gain bound or the stability option"
        )));
    };
    let mut s = spec.with_alpha(alpha);
    s.c2 = solution.c2;
    Ok(Synthesis {
        alpha_search: Some(points),
        ..Synthesis::of(solution, verification, s, solves, start, options.clone())
    })
}

/// [`synthesize`] for the vertices of an LPV polytope.
pub fn synthesize_polytope(poly: &Polytope, spec: &FtbSpec, options: &SynthesisOptions) -> Result<Synthesis> {
    synthesize(&plant_vertices(poly), spec, options)
}

/// The polytope's vertices as [`PlantVertex`]es.
pub fn plant_vertices(poly: &Polytope) -> Vec<PlantVertex> {
    poly.vertices.iter().map(PlantVertex::from_vertex).collect()
}
