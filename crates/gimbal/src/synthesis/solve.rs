//! The LMI problems of the paper's eqs 39-45 (and the gain bound and stability options), built
//! with the LMI layer (`gimbal-lmi`) and solved with Clarabel.
//!
//! Unknowns: `Q1` (n x n), `Q2` (l x l), `L_j` (m x n, one per vertex; absent in analysis, where
//! `L_j = K_j X` with the given gains), `lambda1..3`, and in `min-c2` / analysis modes `s = c2^2`,
//! which enters (41) linearly. `X = R^{-1/2} Q1 R^{-1/2}` is a congruence of `Q1`.

use super::scaling::{Scaling, sqrt_spd};
use super::spec::{FtbSpec, Hinf, Mode, PoleRegion, Scheduling, SolverOptions, Stability};
use super::verify::{PlantVertex, inv_sqrt, pair_group, pair_name, relaxation_pairs};
use crate::error::{Error, Result};
use gimbal_lmi::{Expr, LmiError, Problem, Solution, SolverSettings, Var};
use nalgebra::DMatrix;

/// Relative tightening of the gain bound inside the LMI (see [`solve`]).
pub(crate) const GAIN_BOUND_TIGHTENING: f64 = 1e-6;

/// How c2 enters (41).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum C2 {
    /// The configured c2 (feasibility, max-margin).
    Fixed(f64),
    /// `s = c2^2` is an unknown and is minimised (min-c2, analysis).
    Minimised,
}

/// What to solve: everything except the FTB specification.
#[derive(Debug, Clone)]
pub struct LmiSetup<'a> {
    /// The polytope's vertices.
    pub vertices: &'a [PlantVertex],
    /// The FTB specification (its alpha is used; its c2 only with [`C2::Fixed`]).
    pub spec: &'a FtbSpec,
    /// How c2 enters.
    pub c2: C2,
    /// The relaxation.
    pub scheduling: Scheduling,
    /// Bound on `||K_j||_2` (synthesis only).
    pub gain_bound: Option<f64>,
    /// Stability option.
    pub stability: Option<Stability>,
    /// Given gains: analysis. `None`: synthesis.
    pub gains: Option<&'a [DMatrix<f64>]>,
    /// Maximise the margin (LMI Lab `feasp`) instead of a feasibility / minimisation solve.
    pub max_margin: bool,
    /// Solver settings.
    pub solver: SolverOptions,
    /// Solve in these scaled coordinates (`None`: as written). The vertices, spec, stability and
    /// gains above are always in the original units; [`solve`] scales them and maps back.
    pub scaling: Option<Scaling>,
    /// Pole region (damping cone, disk).
    pub pole_region: Option<PoleRegion>,
    /// Bounded real lemma (gamma an unknown, minimised, when `gamma` is `None`).
    pub hinf: Option<Hinf>,
}

/// A solved LMI problem (certified by the LMI layer's own eigenvalue check).
#[derive(Debug, Clone)]
pub struct LmiSolution {
    /// Q1.
    pub q1: DMatrix<f64>,
    /// Q2.
    pub q2: DMatrix<f64>,
    /// `L_j` as solved (synthesis) or `K_j X` (analysis).
    pub l: Vec<DMatrix<f64>>,
    /// `X = R^{-1/2} Q1 R^{-1/2}`.
    pub x: DMatrix<f64>,
    /// `K_j = L_j X^{-1}` (synthesis) or the given gains (analysis).
    pub gains: Vec<DMatrix<f64>>,
    /// lambda_1.
    pub lambda1: f64,
    /// lambda_2.
    pub lambda2: f64,
    /// lambda_3.
    pub lambda3: f64,
    /// The c2 of (41): the configured one, or `sqrt(s)`.
    pub c2: f64,
    /// Max-margin mode: LMI Lab's `tmin = -t*` of the solve (absolute units).
    pub layer_tmin: Option<f64>,
    /// The H-infinity bound gamma of the solve (given or minimised).
    pub gamma: Option<f64>,
    /// Whether the LMI layer's certificate passed.
    pub layer_certified: bool,
    /// Solver status.
    pub status: String,
    /// Iterations.
    pub iterations: u32,
    /// Wall time, s.
    pub time_s: f64,
}

/// The settings of the LMI layer for our options.
pub(crate) fn layer_settings(s: &SolverOptions) -> SolverSettings {
    SolverSettings {
        max_iter: s.max_iter,
        time_limit: s.time_limit_s.unwrap_or(f64::INFINITY),
        verbose: s.verbose,
        tol_gap_abs: s.tol,
        tol_gap_rel: s.tol,
        tol_feas: s.tol,
        feasibility_radius: s.radius,
        ..SolverSettings::default()
    }
}

struct Built {
    problem: Problem,
    q1: Var,
    q2: Var,
    l: Vec<Var>,
    lambda: [Var; 3],
    s: Option<Var>,
    t: Option<Var>,
    gamma: Option<Var>,
}

fn lmi_err(e: LmiError) -> Error {
    Error::Numerical(format!("building the LMI problem failed: {e}"))
}

/// `F > 0`: with the margin (`F >= margin I` strictly), or in max-margin mode `F >= t I`.
fn add_gt(
    p: &mut Problem,
    f: Expr,
    eps: f64,
    t: Option<Var>,
    name: String,
) -> std::result::Result<(), LmiError> {
    match t {
        None => {
            p.gt(f, eps)?.name(name);
        }
        Some(t) => {
            let n = f.rows();
            p.ge(f - Expr::identity_times(n, &Expr::from(t))?)?.name(name);
        }
    }
    Ok(())
}

/// `F < 0`: `F <= -margin I` strictly, or in max-margin mode `F <= -t I`.
fn add_lt(
    p: &mut Problem,
    f: Expr,
    eps: f64,
    t: Option<Var>,
    name: String,
) -> std::result::Result<(), LmiError> {
    add_gt(p, -f, eps, t, name)
}

fn build(st: &LmiSetup) -> std::result::Result<Built, LmiError> {
    let v = st.vertices;
    let n = v[0].a.nrows();
    let m = v[0].b.ncols();
    let l_dim = v[0].g.ncols();
    let eps = st.solver.margin;
    let alpha = st.spec.alpha;
    let mut p = Problem::new();
    // Scaled coordinates: the unknown is X~ itself (well scaled there), and (39) is written
    // through the congruence Q1 = R^1/2 X R^1/2 as lambda1 R^-1 < X < R^-1.
    let direct_x = st.scaling.is_some();
    let q1 = p.symmetric(if direct_x { "X" } else { "Q1" }, n);
    let q2 = p.symmetric("Q2", l_dim);
    let l: Vec<Var> = if st.gains.is_none() {
        (0..v.len()).map(|j| p.full(format!("L{}", j + 1), m, n)).collect()
    } else {
        Vec::new()
    };
    let lambda = [p.scalar("lambda1"), p.scalar("lambda2"), p.scalar("lambda3")];
    // LMI Lab feasp: maximise t with every strict LMI as F >= t I, unknowns bounded by the radius.
    let t = st.max_margin.then(|| p.scalar("t"));
    let s = match st.c2 {
        C2::Minimised => Some(p.scalar("c2^2")),
        C2::Fixed(_) => None,
    };
    let r_half = inv_sqrt(&st.spec.r);
    let x = if direct_x { Expr::from(q1) } else { Expr::from(q1).congruence(&r_half)? };
    let q1e = Expr::from(q1);
    let q2e = Expr::from(q2);
    let lam: Vec<Expr> = lambda.iter().map(|&v| Expr::from(v)).collect();

    // (39) lambda1 I < Q1 < I.
    if direct_x {
        let r_inv = &r_half * &r_half;
        let r_inv = (&r_inv + r_inv.transpose()) * 0.5;
        let lr = &r_inv * Expr::identity_times(n, &lam[0])?;
        add_gt(&mut p, q1e.clone() - lr, eps, t, "(39) Q1 > lambda1 I".into())?;
        add_lt(&mut p, q1e - Expr::constant(r_inv), eps, t, "(39) Q1 < I".into())?;
    } else {
        add_gt(
            &mut p,
            q1e.clone() - Expr::identity_times(n, &lam[0])?,
            eps,
            t,
            "(39) Q1 > lambda1 I".into(),
        )?;
        add_lt(&mut p, q1e - Expr::identity(n), eps, t, "(39) Q1 < I".into())?;
    }
    // (40) lambda2 I < Q2 < lambda3 I.
    add_gt(
        &mut p,
        q2e.clone() - Expr::identity_times(l_dim, &lam[1])?,
        eps,
        t,
        "(40) Q2 > lambda2 I".into(),
    )?;
    add_lt(
        &mut p,
        q2e.clone() - Expr::identity_times(l_dim, &lam[2])?,
        eps,
        t,
        "(40) Q2 < lambda3 I".into(),
    )?;
    // (41).
    let e_at = (-alpha * st.spec.t).exp();
    let top = match (st.c2, s) {
        (C2::Fixed(c2), _) => Expr::scalar_constant(c2 * c2 * e_at),
        (C2::Minimised, Some(s)) => Expr::from(s).scale(e_at),
        _ => unreachable!(),
    };
    let c1 = Expr::scalar_constant(st.spec.c1);
    let d = Expr::scalar_constant(st.spec.d);
    let zero = Expr::zeros(1, 1);
    let m41 = Expr::block(&[&[&top, &c1, &d], &[&c1, &lam[0], &zero], &[&d, &zero, &lam[1]]])?;
    add_gt(&mut p, m41, eps, t, "(41) [c2^2 e^(-alpha T), c1, d; c1, lambda1, 0; d, 0, lambda2] > 0".into())?;

    // A_i X + B_i L_j (synthesis) or (A_i + B_i K_j) X (analysis).
    let ax_bl = |i: usize, j: usize| -> std::result::Result<Expr, LmiError> {
        match st.gains {
            None => Ok((&v[i].a * x.clone()).try_add(&(&v[i].b * Expr::from(l[j])))?),
            Some(k) => {
                let acl = &v[i].a + &v[i].b * &k[j];
                Ok(&acl * x.clone())
            }
        }
    };
    // Theta_ij of (44)-(45).
    let theta = |i: usize, j: usize| -> std::result::Result<Expr, LmiError> {
        let mm = ax_bl(i, j)?.sym() - x.clone().scale(alpha);
        let gq = &v[i].g * q2e.clone();
        let nq = -q2e.clone();
        Expr::sym_block(&[&[Some(&mm), Some(&gq)], &[None, Some(&nq)]])
    };
    for (i, j, sum) in relaxation_pairs(v.len(), st.scheduling) {
        let th = if sum { theta(i, j)?.try_add(&theta(j, i)?)? } else { theta(i, j)? };
        let group = pair_group(i, j);
        add_lt(&mut p, th, eps, t, format!("({group}) {}", pair_name("Theta", i, j, sum)))?;
    }
    // Stability: A_i X + B_i L_j + (.)' + 2 beta X < 0, relaxed the same way.
    if let Some(stab) = st.stability {
        let psi = |i: usize, j: usize| -> std::result::Result<Expr, LmiError> {
            Ok(ax_bl(i, j)?.sym() + x.clone().scale(2.0 * stab.decay_rate))
        };
        for (i, j, sum) in relaxation_pairs(v.len(), st.scheduling) {
            let ps = if sum { psi(i, j)?.try_add(&psi(j, i)?)? } else { psi(i, j)? };
            add_lt(&mut p, ps, eps, t, format!("(stability) {}", pair_name("Psi", i, j, sum)))?;
        }
    }
    // Pole regions (Chilali-Gahinet) and the bounded real lemma, on Phi_ij = A_i X + B_i L_j,
    // relaxed like Theta (each block is affine in Phi and X).
    let pairs = relaxation_pairs(v.len(), st.scheduling);
    let relaxed = |f: &dyn Fn(usize, usize) -> std::result::Result<Expr, LmiError>,
                   i: usize,
                   j: usize,
                   sum: bool|
     -> std::result::Result<Expr, LmiError> {
        if sum { f(i, j)?.try_add(&f(j, i)?) } else { f(i, j) }
    };
    // one relaxed LMI of a pole-region block per vertex pair, named `(pole region) D_ij` / `C_ij`
    let pole_region = |p: &mut Problem,
                       block: &dyn Fn(usize, usize) -> std::result::Result<Expr, LmiError>,
                       letter: &str|
     -> std::result::Result<(), LmiError> {
        for &(i, j, sum) in &pairs {
            add_lt(
                p,
                relaxed(block, i, j, sum)?,
                eps,
                t,
                format!("(pole region) {}", pair_name(letter, i, j, sum)),
            )?;
        }
        Ok(())
    };
    if let Some(r) = st.pole_region.and_then(|pr| pr.radius()) {
        let disk = |i: usize, j: usize| -> std::result::Result<Expr, LmiError> {
            let ph = ax_bl(i, j)?;
            let rx = x.clone().scale(-r);
            Expr::sym_block(&[&[Some(&rx), Some(&ph)], &[None, Some(&rx)]])
        };
        pole_region(&mut p, &disk, "D")?;
    }
    if let Some(z) = st.pole_region.and_then(|pr| pr.min_damping) {
        let (sn, cs) = ((1.0 - z * z).sqrt(), z);
        let cone = |i: usize, j: usize| -> std::result::Result<Expr, LmiError> {
            let ph = ax_bl(i, j)?;
            let he = ph.sym().scale(sn);
            let sk = ph.try_sub(&ph.transpose())?.scale(cs);
            Expr::sym_block(&[&[Some(&he), Some(&sk)], &[None, Some(&he)]])
        };
        pole_region(&mut p, &cone, "C")?;
    }
    let mut gamma_var = None;
    if let Some(h) = &st.hinf {
        let gam = match h.gamma {
            Some(g) => Expr::scalar_constant(g),
            None => {
                let g = p.scalar("gamma");
                gamma_var = Some(g);
                Expr::from(g)
            }
        };
        let mut c = h.c(n);
        if let Some(sc) = &st.scaling {
            c *= DMatrix::from_diagonal(&sc.s);
        }
        let ct = c.transpose();
        let pz = c.nrows();
        let brl = |i: usize, j: usize| -> std::result::Result<Expr, LmiError> {
            let he = ax_bl(i, j)?.sym();
            let g = Expr::constant(v[i].g.clone());
            let xc = x.clone().try_right_mul(&ct)?;
            let gi = -Expr::identity_times(l_dim, &gam)?;
            let go = -Expr::identity_times(pz, &gam)?;
            let zb = Expr::zeros(l_dim, pz);
            Expr::sym_block(&[
                &[Some(&he), Some(&g), Some(&xc)],
                &[None, Some(&gi), Some(&zb)],
                &[None, None, Some(&go)],
            ])
        };
        for &(i, j, sum) in &pairs {
            add_lt(
                &mut p,
                relaxed(&brl, i, j, sum)?,
                eps,
                t,
                format!("(hinf) {}", pair_name("H", i, j, sum)),
            )?;
        }
    }
    // Gain bound: X >= mu I and [X, L_j'; L_j, k^2 mu I] >= 0 give ||K_j||_2 <= k.
    if let (Some(k), None) = (st.gain_bound, st.gains) {
        let mu = p.scalar("mu");
        let mue = Expr::from(mu);
        // In scaled coordinates (X = S X~ S, L = U L~ S) the same two blocks read, after the
        // congruences diag(S^-1) and diag(S^-1, U^-1): X~ >= mu S^-2, [X~, L~'; L~, k^2 mu U^-2].
        let (xmin, kblk) = match &st.scaling {
            None => (Expr::identity_times(n, &mue)?, DMatrix::identity(m, m)),
            Some(sc) => (&sc.s_inv_sq() * Expr::identity_times(n, &mue)?, sc.u_inv_sq()),
        };
        p.ge(x.clone() - xmin)?.name("(gain bound) X >= mu I");
        // The blocks are non-strict, which the LMI layer certifies to a relative 1e-7: impose the
        // bound 1e-6 tighter so that ||K_j||_2 <= k holds with room in the independent check.
        let kt = k * (1.0 - GAIN_BOUND_TIGHTENING);
        let km = if st.scaling.is_none() {
            Expr::identity_times(m, &mue.scale(kt * kt))?
        } else {
            &kblk * Expr::identity_times(m, &mue.scale(kt * kt))?
        };
        for (j, lj) in l.iter().enumerate() {
            let le = Expr::from(*lj);
            let blk = Expr::sym_block(&[&[Some(&x), Some(&le.transpose())], &[None, Some(&km)]])?;
            p.ge(blk)?.name(format!("(gain bound) [X, L{j}'; L{j}, k^2 mu I] >= 0", j = j + 1));
        }
    }
    // min-c2 without a gain bound is degenerate (the infimum is approached with unbounded L_j):
    // keep it finite with LMI Lab's radius bound on the L_j unknowns.
    if st.gain_bound.is_none() && st.gains.is_none() && st.c2 == C2::Minimised {
        p.norm_bound(&l, st.solver.radius)?.name("(radius) ||L||_2 <= radius");
    }
    if let Some(t) = t {
        let mut all: Vec<Var> = vec![q1, q2];
        all.extend(l.iter().copied());
        all.extend(lambda.iter().copied());
        p.norm_bound(&all, st.solver.radius)?.name("(radius) ||unknowns||_2 <= radius");
        p.maximize(t)?;
    } else if let Some(s) = s {
        p.minimize(s)?;
    } else if let Some(g) = gamma_var {
        p.minimize(g)?;
    }
    Ok(Built { problem: p, q1, q2, l, lambda, s, t, gamma: gamma_var })
}

/// Solves one LMI problem. `Err` distinguishes infeasibility ([`Error::Infeasible`], naming the
/// constraints of the infeasibility certificate) from numerical trouble ([`Error::Numerical`]).
pub fn solve(st: &LmiSetup) -> Result<LmiSolution> {
    if st.vertices.is_empty() {
        return Err(Error::input(None, "vertices", "the polytope has no vertices"));
    }
    if let Some(sc) = &st.scaling {
        // Solve in scaled coordinates, then map the answer back (module docs of `scaling`).
        let vertices = sc.vertices(st.vertices);
        let spec = FtbSpec {
            alpha: st.spec.alpha / sc.w0,
            t: st.spec.t * sc.w0,
            r: sc.weight(&st.spec.r),
            ..st.spec.clone()
        };
        let stability = st.stability.map(|s| Stability { decay_rate: s.decay_rate / sc.w0 });
        // The disk radius is a frequency; gamma~ = gamma sqrt(w0) (module docs of `scaling`).
        let pole_region = st.pole_region.map(|pr| PoleRegion {
            max_frequency: pr.radius().map(|r| r / sc.w0),
            sample_rate_hz: None,
            ..pr
        });
        let hinf = st.hinf.clone().map(|h| Hinf { gamma: h.gamma.map(|g| g * sc.w0.sqrt()), ..h });
        let gains: Option<Vec<DMatrix<f64>>> =
            st.gains.map(|g| g.iter().map(|k| sc.gain_to_scaled(k)).collect());
        let scaled = LmiSetup {
            vertices: &vertices,
            spec: &spec,
            stability,
            gains: gains.as_deref(),
            pole_region,
            hinf,
            ..st.clone()
        };
        let sol = solve_unscaled(&scaled)?;
        let x = sc.x_back(&sol.x);
        let rh = sqrt_spd(&st.spec.r);
        let q1 = &rh * &x * &rh;
        let q1 = (&q1 + q1.transpose()) * 0.5;
        let x = super::verify::x_from_q1(&q1, &st.spec.r);
        let (l, gains) = match st.gains {
            None => {
                let gains: Vec<DMatrix<f64>> = sol.gains.iter().map(|k| sc.gain_back(k)).collect();
                (gains.iter().map(|k| k * &x).collect(), gains)
            }
            Some(k) => (k.iter().map(|kj| kj * &x).collect(), k.to_vec()),
        };
        let gamma = sol.gamma.map(|g| g / sc.w0.sqrt());
        return Ok(LmiSolution { q1, x, l, gains, gamma, ..sol });
    }
    solve_unscaled(st)
}

fn solve_unscaled(st: &LmiSetup) -> Result<LmiSolution> {
    let built = build(st).map_err(lmi_err)?;
    let settings = layer_settings(&st.solver);
    // The solver must never take the process down: a panic inside it is a numerical failure.
    let res = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| built.problem.solve(&settings)))
        .map_err(|payload| {
            let msg = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown panic".into());
            Error::Numerical(format!(
                "the interior-point solver failed internally ({msg}); the problem is probably badly \
             scaled or degenerate (min-c2 without a gain bound is): set gain_bound, or rescale"
            ))
        })?;
    let sol = match res {
        Ok(sol) => sol,
        Err(LmiError::Infeasible(report)) => {
            let involved: Vec<String> =
                report.involved(0.01).map(|b| format!("{} ({:.0}%)", b.name, 100.0 * b.share)).collect();
            let involved = if involved.is_empty() { "none identified".into() } else { involved.join(", ") };
            if !report.conclusive {
                // The certificate only excludes solutions of norm below `radius`: not a proof of
                // infeasibility, so not exit 2.
                return Err(Error::Numerical(format!(
                    "the solver reports the LMI problem infeasible (status {:?} after {} iterations), but \
                     its certificate is weak: it only proves that no solution has unknowns of norm < \
                     {:.3e}, so a solution with larger unknowns may exist. This is typical of badly scaled \
                     data (inertias far from 1e-2..1 kg m^2, e.g. g cm^2 values or a tiny gimbal): rescale, \
                     or set gain_bound. Constraints in the certificate (share): {involved}",
                    report.status, report.iterations, report.radius
                )));
            }
            return Err(Error::Infeasible(format!(
                "the LMI problem is infeasible (solver status {:?} after {} iterations; the independently \
                 checked certificate excludes every solution with unknowns of norm < {:.3e}); its weight by \
                 requirement: {}; constraints in the infeasibility certificate (share): {involved}",
                report.status,
                report.iterations,
                report.radius,
                requirements(report.blocks.iter().map(|b| (b.name.as_str(), b.share)))
            )));
        }
        Err(e @ (LmiError::NotCertified(_) | LmiError::Numerical(_))) => {
            return Err(Error::Numerical(e.to_string()));
        }
        Err(e) => return Err(Error::Numerical(format!("LMI solve failed: {e}"))),
    };
    if let Some(t) = built.t {
        let t = sol.scalar(&t);
        if t <= 0.0 {
            return Err(Error::Infeasible(format!(
                "max-margin solve: the largest margin is not positive (LMI Lab tmin = {:.3e} >= 0 with \
                 radius {}): the conditions (39)-(45) are not strictly feasible",
                -t, st.solver.radius
            )));
        }
    }
    extract(st, &built, &sol)
}

fn extract(st: &LmiSetup, b: &Built, sol: &Solution) -> Result<LmiSolution> {
    let sym = |m: DMatrix<f64>| (&m + m.transpose()) * 0.5;
    let (q1, x) = if st.scaling.is_some() {
        let x = sym(sol.value(&b.q1));
        let rh = sqrt_spd(&st.spec.r);
        (sym(&rh * &x * &rh), x)
    } else {
        let q1 = sym(sol.value(&b.q1));
        let x = super::verify::x_from_q1(&q1, &st.spec.r);
        (q1, x)
    };
    let q2 = sym(sol.value(&b.q2));
    let (l, gains) = match st.gains {
        None => {
            let l: Vec<DMatrix<f64>> = b.l.iter().map(|v| sol.value(v)).collect();
            let chol = x.clone().cholesky().ok_or_else(|| {
                Error::Numerical("the solver's X = R^-1/2 Q1 R^-1/2 is not positive definite".into())
            })?;
            // K_j = L_j X^{-1}: solve X K_j' = L_j'.
            let gains = l.iter().map(|lj| chol.solve(&lj.transpose()).transpose()).collect();
            (l, gains)
        }
        Some(k) => (k.iter().map(|kj| kj * &x).collect(), k.to_vec()),
    };
    let c2 = match (st.c2, b.s) {
        (C2::Fixed(c2), _) => c2,
        (C2::Minimised, Some(s)) => sol.scalar(&s).sqrt(),
        _ => unreachable!(),
    };
    Ok(LmiSolution {
        q1,
        q2,
        l,
        x,
        gains,
        lambda1: sol.scalar(&b.lambda[0]),
        lambda2: sol.scalar(&b.lambda[1]),
        lambda3: sol.scalar(&b.lambda[2]),
        c2,
        layer_tmin: b.t.map(|t| -sol.scalar(&t)),
        gamma: match (&st.hinf, b.gamma) {
            (_, Some(g)) => Some(sol.scalar(&g)),
            (Some(h), None) => h.gamma,
            (None, None) => None,
        },
        layer_certified: sol.is_feasible(),
        status: format!("{:?}", sol.status),
        iterations: sol.iterations,
        time_s: sol.total_time,
    })
}

/// The requirement a constraint of [`build`] belongs to, by the tag its name starts with.
fn requirement(name: &str) -> &'static str {
    let tag = name.split(')').next().unwrap_or("").trim_start_matches('(');
    match tag {
        "39" | "40" | "41" | "42" | "43" => "the FTB specification (39)-(45) (c1, c2, T, d, alpha)",
        "stability" => "the decay rate ([stability])",
        "pole region" if name.contains(" D_") => "the pole-region disk (max_frequency)",
        "pole region" => "the damping cone (min_damping)",
        "hinf" => "the L2-gain bound ([hinf] gamma)",
        "gain bound" => "the gain bound (gain_bound)",
        "torque bound" => "the peak-torque bound (torque_bound)",
        "radius" => "the bound on the unknowns (solver.radius)",
        _ => "other",
    }
}

/// The requirements of an infeasibility certificate with their shares, largest first (those of
/// at least 1 %): which of the user's requirements conflict.
pub(crate) fn requirements<'a>(blocks: impl Iterator<Item = (&'a str, f64)>) -> String {
    let mut by: Vec<(&'static str, f64)> = Vec::new();
    for (name, share) in blocks {
        let r = requirement(name);
        match by.iter_mut().find(|(n, _)| *n == r) {
            Some(e) => e.1 += share,
            None => by.push((r, share)),
        }
    }
    by.sort_by(|a, b| b.1.total_cmp(&a.1));
    let parts: Vec<String> =
        by.iter().filter(|(_, s)| *s >= 0.01).map(|(n, s)| format!("{n} {:.0}%", 100.0 * s)).collect();
    if parts.is_empty() { "none identified".into() } else { parts.join(", ") }
}

/// Which LMI mode a synthesis mode uses: `(c2, max_margin)`.
pub(crate) fn lmi_mode(mode: Mode, c2: f64) -> (C2, bool) {
    (if mode.minimises_c2() { C2::Minimised } else { C2::Fixed(c2) }, mode.maximises_margin())
}
