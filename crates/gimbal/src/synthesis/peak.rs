//! A peak guarantee for amplitude-bounded disturbances: an invariant ellipsoid of the closed loop
//! (the `*`-norm or peak-to-peak bound; S. Boyd et al., *Linear Matrix Inequalities in System and
//! Control Theory*, SIAM 1994, sec. 6.1.3; Abedor, Nagpal, Poolla 1996).
//!
//! For `x_dot = A x + G w` with per-channel bounds `|w_j| <= b_j`: if `Q > 0`, `alpha > 0` and
//! multipliers `mu_j >= 0` with `sum_j mu_j = alpha` satisfy (`G~ = G diag(b)`)
//!
//! ```text
//! [ A Q + Q A' + alpha Q    G~           ]
//! [ G~'                     -diag(mu)    ]  <= 0,
//! ```
//!
//! then `V = x' Q^-1 x` has `V_dot <= -alpha V + sum_j mu_j (w_j / b_j)^2 <= -alpha (V - 1)` (one
//! S-procedure multiplier per channel), so the ellipsoid `V <= 1` is invariant, and from rest the
//! output `z_k = c_k x` stays within `sqrt(c_k Q c_k')` at all times. Each output gets its own
//! ellipsoid (the smallest `c_k Q c_k'`, its own alpha and multipliers): one ellipsoid for both
//! errors would be a compromise between them.
//!
//! On a polytope with vertex gains `K_j` (the closed loop `sum_i sum_j p_i p_j (A_i + B_i K_j)`,
//! disturbance `sum_i p_i G_i`), the block `F_ij` with `A_i + B_i K_j` and `G_i` is imposed as
//! `F_ii <= 0` and `F_ij + F_ji <= 0` (the paper's relaxation), with one `Q`: the bound holds for
//! every scheduling trajectory in the box. For each output, `c_k Q c_k'` is minimised for each
//! `alpha` of a log grid, then by golden section.
//!
//! The LMIs are solved in a scaled state `x~ = D^-1 x`, `D` the square roots of the diagonal of
//! the loop's controllability Gramian rounded to powers of two (the integral states are ~1e-4
//! rad, the rates ~1e-2 rad/s: unscaled, the solver's margin `F <= -1e-7 I` is of the size of the
//! blocks themselves and the ellipsoid comes out ~40x too large). The congruence by `diag(D, I)`
//! is exact, so the scaled blocks are the original ones. The result is re-checked in plain `f64`:
//! every block rebuilt from `Q` and the multipliers, its largest eigenvalue below zero, `Q > 0`;
//! the bound uses the level `sum_j mu_j / alpha` the rebuilt blocks prove (1 up to the solver's
//! tolerance), never the solver's `sum mu <= alpha`. [`PeakBound::certified`] is that check's
//! verdict.

use crate::error::{Error, Result};
use crate::synthesis::verify::PlantVertex;
use gimbal_lmi::{Expr, Problem, SolverSettings};
use nalgebra::{DMatrix, DVector, SymmetricEigen};
use serde::{Deserialize, Serialize};

/// What the invariant-ellipsoid certificate proved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PeakBound {
    /// The certified bound on each output `|z_k(t)|` at all times, from rest (the outputs' units:
    /// rad/s for the LOS-rate errors).
    pub bound: Vec<f64>,
    /// The amplitude bound of each disturbance channel it assumes, `|w_j(t)| <= b_j` (N m).
    pub disturbance: Vec<f64>,
    /// For a design's budget: the LOS-rate error bound the budget's model residual assumed, rad/s
    /// (at least `bound`, so that the argument closes); empty otherwise.
    #[serde(default)]
    pub error_bound_assumed: Vec<f64>,
    /// The alpha of each output's certificate (one ellipsoid per output), 1/s.
    pub alpha: Vec<f64>,
    /// The S-procedure multipliers `mu_j` of each output's certificate, one per disturbance
    /// channel (`sum_j mu_j <= alpha`), 1/s.
    pub multipliers: Vec<Vec<f64>>,
    /// The largest eigenvalue of the re-checked blocks relative to their scale (negative or
    /// within the allowance: holds).
    pub margin: f64,
    /// The independent re-check passed.
    pub certified: bool,
    /// LMI solves made.
    pub solves: usize,
}

/// The re-check's verdict threshold: every rebuilt block's largest eigenvalue must be below it
/// (relative to the block's scale). Zero: `F <= 0` is all the argument needs, and the solve asks for
/// `F <= -1e-7 I`, so a point that holds only up to the solver's tolerance is not certified.
pub(crate) const RECHECK_TOLERANCE: f64 = 0.0;

fn lambda_max(m: &DMatrix<f64>) -> f64 {
    let s = (m + m.transpose()) * 0.5;
    SymmetricEigen::new(s).eigenvalues.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// The vertex pairs of the relaxation, in the scaled state `x~ = D^-1 x`: `(i, j)` with the closed
/// loop `D^-1 (A_i + B_i K_j) D` and `D^-1 G_i diag(b)` (each channel at its amplitude bound).
struct Blocks {
    acl: Vec<Vec<DMatrix<f64>>>,
    g: Vec<DMatrix<f64>>,
}

/// The state scaling `D`: the square roots of the diagonal of the controllability Gramian of the
/// first vertex's loop (`A Q + Q A' + G G' = 0`, the states' own sizes under the disturbances),
/// rounded to powers of two so that `D^-1 M D` is exact in `f64`. All ones when that loop is not
/// stable or the Gramian is degenerate.
fn scaling(a: &DMatrix<f64>, g: &DMatrix<f64>) -> Vec<f64> {
    let n = a.nrows();
    let ones = vec![1.0; n];
    // (I (x) A + A (x) I) vec(Q) = -vec(G G'), column-major vec
    let mut k = DMatrix::<f64>::zeros(n * n, n * n);
    for i in 0..n {
        for j in 0..n {
            for l in 0..n {
                // row (i, j) of vec(Q) is index j*n + i: sum_l A_il Q_lj + Q_il A_jl
                k[(j * n + i, j * n + l)] += a[(i, l)];
                k[(j * n + i, l * n + i)] += a[(j, l)];
            }
        }
    }
    let ggt = g * g.transpose();
    let rhs = DVector::from_iterator(n * n, (0..n * n).map(|p| -ggt[(p % n, p / n)]));
    let Some(q) = k.lu().solve(&rhs) else { return ones };
    let d: Vec<f64> = (0..n).map(|i| q[i * n + i]).collect();
    let top = d.iter().copied().fold(0.0, f64::max);
    if !(top.is_finite() && top > 0.0) {
        return ones;
    }
    let pow2 = |v: f64| 2f64.powi(v.sqrt().log2().round() as i32);
    d.iter().map(|&v| pow2(if v > 1e-16 * top { v } else { top })).collect()
}

fn blocks(vertices: &[PlantVertex], gains: &[DMatrix<f64>], amplitude: &[f64], d: &[f64]) -> Blocks {
    let scale = |m: DMatrix<f64>| DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)] * d[j] / d[i]);
    let gs =
        |g: &DMatrix<f64>| DMatrix::from_fn(g.nrows(), g.ncols(), |i, j| g[(i, j)] * amplitude[j] / d[i]);
    Blocks {
        acl: vertices.iter().map(|v| gains.iter().map(|k| scale(&v.a + &v.b * k)).collect()).collect(),
        g: vertices.iter().map(|v| gs(&v.g)).collect(),
    }
}

/// `F_ij` (and for `i != j`, `F_ij + F_ji`) rebuilt from `Q` and the multipliers in `f64`, and
/// `Q > 0`: the largest eigenvalue of each relative to its scale.
fn recheck(b: &Blocks, q: &DMatrix<f64>, alpha: f64, mu: &[f64]) -> f64 {
    let n = q.nrows();
    let l = b.g[0].ncols();
    let f = |i: usize, j: usize| {
        let a = &b.acl[i][j];
        let mut m = DMatrix::<f64>::zeros(n + l, n + l);
        m.view_mut((0, 0), (n, n)).copy_from(&(a * q + q * a.transpose() + q * alpha));
        m.view_mut((0, n), (n, l)).copy_from(&b.g[i]);
        m.view_mut((n, 0), (l, n)).copy_from(&b.g[i].transpose());
        for (k, v) in mu.iter().enumerate() {
            m[(n + k, n + k)] = -v;
        }
        m
    };
    let nv = b.g.len();
    // -lambda_min(Q) = lambda_max(-Q), relative: negative for Q > 0
    let mut worst = lambda_max(&(-q)) / q.norm().max(f64::MIN_POSITIVE);
    for i in 0..nv {
        for j in i..nv {
            let m = if i == j { f(i, i) } else { f(i, j) + f(j, i) };
            let scale = m.norm().max(f64::MIN_POSITIVE);
            worst = worst.max(lambda_max(&m) / scale);
        }
    }
    worst
}

/// The level `sum_j max(mu_j, 0) / alpha` of the invariant set `x'Q^-1 x <= level` that the
/// re-checked blocks prove (`V_dot <= -alpha V + sum_j mu_j w~_j^2` with `|w~_j| <= 1`): 1 when the
/// multipliers use all of alpha, as the solve asks, and a little more when they exceed it by the
/// solver's tolerance, so the bound never rests on `sum mu <= alpha` holding exactly.
fn level(alpha: f64, mu: &[f64]) -> f64 {
    mu.iter().map(|m| m.max(0.0)).sum::<f64>() / alpha
}

/// One solve at `alpha`: minimise `c Q c'` (`c` one output row, scaled coordinates) over `Q` and
/// the multipliers. `None`: infeasible or failed.
fn solve_at(b: &Blocks, c: &DMatrix<f64>, alpha: f64) -> Option<(DMatrix<f64>, Vec<f64>)> {
    let n = b.acl[0][0].nrows();
    let l = b.g[0].ncols();
    let mut prob = Problem::new();
    let qv = prob.symmetric("Q", n);
    let qe: Expr = qv.into();
    prob.gt(qe.clone(), 1e-9).ok()?;
    let mus: Vec<_> = (0..l).map(|k| prob.scalar(format!("mu{k}"))).collect();
    let mut lo = Expr::zeros(l, l);
    let mut sum = Expr::scalar_constant(0.0);
    for (k, m) in mus.iter().enumerate() {
        let me: Expr = (*m).into();
        let mut e = DMatrix::<f64>::zeros(l, l);
        e[(k, k)] = -1.0;
        lo = lo.try_add(&Expr::constant(e).try_mul(&me).ok()?).ok()?;
        sum = sum.try_add(&me).ok()?;
        prob.nonneg(me).ok()?;
    }
    prob.nonneg(Expr::scalar_constant(alpha).try_sub(&sum).ok()?).ok()?;
    let f = |i: usize, j: usize| -> Option<Expr> {
        let a = &b.acl[i][j];
        let aq = qe.try_left_mul(a).ok()?;
        let top = aq.try_add(&aq.transpose()).ok()?.try_add(&qe.scale(alpha)).ok()?;
        let g = Expr::constant(b.g[i].clone());
        Expr::sym_block(&[&[Some(&top), Some(&g)], &[None, Some(&lo)]]).ok()
    };
    let nv = b.g.len();
    for i in 0..nv {
        for j in i..nv {
            let m = if i == j { f(i, i)? } else { f(i, j)?.try_add(&f(j, i)?).ok()? };
            prob.lt(m, 1e-7).ok()?;
        }
    }
    prob.minimize(qe.congruence(&c.transpose()).ok()?.trace()).ok()?;
    let sol = prob.solve(&SolverSettings::default()).ok()?;
    Some((sol.value(&qv), mus.iter().map(|m| sol.scalar(m)).collect()))
}

/// One output's certificate: `(bound, alpha, Q, multipliers, margin)`.
type Best = (f64, f64, DMatrix<f64>, Vec<f64>, f64);

/// The smallest certified `c Q c'` over alpha: a log grid of `grid` points on `[lo, hi]`, then
/// `steps` golden-section steps in `log alpha` around the best grid point (one new solve a step).
/// `None` when no alpha gives a certificate that passes the re-check.
fn line_search(
    b: &Blocks,
    c: &DMatrix<f64>,
    (lo, hi): (f64, f64),
    (grid, steps): (usize, usize),
    solves: &mut usize,
) -> Option<Best> {
    // the objective in units of c's own size (the LOS-rate errors' squares are ~1e-4)
    let cn = c / c.norm().max(f64::MIN_POSITIVE);
    let mut best: Option<Best> = None;
    let mut eval = |alpha: f64| -> f64 {
        *solves += 1;
        let Some((q, mu)) = solve_at(b, &cn, alpha) else { return f64::INFINITY };
        let margin = recheck(b, &q, alpha, &mu);
        if margin >= RECHECK_TOLERANCE {
            return f64::INFINITY;
        }
        let t = (c * &q * c.transpose())[(0, 0)] * level(alpha, &mu);
        if best.as_ref().is_none_or(|bb| t < bb.0) {
            best = Some((t, alpha, q, mu, margin));
        }
        t
    };
    let xs: Vec<f64> = (0..grid).map(|k| lo.ln() + (hi / lo).ln() * k as f64 / (grid - 1) as f64).collect();
    let values: Vec<f64> = xs.iter().map(|x| eval(x.exp())).collect();
    let k = values.iter().enumerate().filter(|v| v.1.is_finite()).min_by(|a, b| a.1.total_cmp(b.1))?.0;
    let (mut a, mut z) = (xs[k.saturating_sub(1)], xs[(k + 1).min(grid - 1)]);
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut x1, mut x2) = (z - g * (z - a), a + g * (z - a));
    let (mut f1, mut f2) = (eval(x1.exp()), eval(x2.exp()));
    for _ in 0..steps {
        if f1 <= f2 {
            z = x2;
            (x2, f2) = (x1, f1);
            x1 = z - g * (z - a);
            f1 = eval(x1.exp());
        } else {
            a = x1;
            (x1, f1) = (x2, f2);
            x2 = a + g * (z - a);
            f2 = eval(x2.exp());
        }
    }
    best.map(|(t, alpha, q, mu, m)| (t.max(0.0).sqrt(), alpha, q, mu, m))
}

/// Points of the alpha grid of [`peak_bound`], and golden-section steps after it (one solve each).
const SEARCH: (usize, usize) = (7, 8);
/// The same near a known alpha ([`peak_bound_near`]): a factor 2 either side.
const SEARCH_NEAR: (usize, usize) = (3, 5);

/// The certified peak bound of the outputs `c` (p x n) of the closed loops of `vertices` with the
/// vertex gains `gains` (one per vertex, `u = K x`), for disturbances with `|w_j| <= amplitude[j]`
/// on the channels of `G`: one invariant ellipsoid per output (the smallest `c_k Q c_k'`), each
/// with one S-procedure multiplier per channel, over alpha in `alpha_range` (a log grid, then
/// golden-section steps).
///
/// # Errors
/// [`Error::Input`] for inconsistent shapes or bounds; [`Error::Infeasible`] when for some output
/// no alpha gives a certificate that passes the re-check.
// The designs call `peak_bound_near`; this entry serves the closed-form tests.
#[cfg(test)]
pub(crate) fn peak_bound(
    vertices: &[PlantVertex],
    gains: &[DMatrix<f64>],
    c: &DMatrix<f64>,
    amplitude: &[f64],
    alpha_range: (f64, f64),
) -> Result<PeakBound> {
    peak_bound_near(vertices, gains, c, amplitude, alpha_range, None)
}

/// [`peak_bound`], with each output's alpha searched within a factor 2 of `near[k]` (inside
/// `alpha_range`) when given: for a loop whose amplitudes changed a little (the budget's fixed
/// point), fewer solves.
pub(crate) fn peak_bound_near(
    vertices: &[PlantVertex],
    gains: &[DMatrix<f64>],
    c: &DMatrix<f64>,
    amplitude: &[f64],
    alpha_range: (f64, f64),
    near: Option<&[f64]>,
) -> Result<PeakBound> {
    let Some(v0) = vertices.first() else {
        return Err(Error::input(None, "peak bound", "needs at least one vertex"));
    };
    if gains.len() != vertices.len() || amplitude.len() != v0.g.ncols() || c.ncols() != v0.a.nrows() {
        return Err(Error::input(
            None,
            "peak bound",
            "one gain per vertex, one amplitude per disturbance channel, C with one column per state",
        ));
    }
    if amplitude.iter().any(|b| !(b.is_finite() && *b >= 0.0)) {
        return Err(Error::input(None, "peak bound", "the amplitude bounds must be finite and >= 0"));
    }
    let (lo, hi) = alpha_range;
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return Err(Error::input(None, "peak bound", "alpha range must satisfy 0 < min < max"));
    }
    let g0 = DMatrix::from_fn(v0.g.nrows(), v0.g.ncols(), |i, j| v0.g[(i, j)] * amplitude[j]);
    let d = scaling(&(&v0.a + &v0.b * &gains[0]), &g0);
    let b = blocks(vertices, gains, amplitude, &d);
    let mut solves = 0usize;
    let mut out = PeakBound {
        bound: Vec::new(),
        disturbance: amplitude.to_vec(),
        error_bound_assumed: Vec::new(),
        alpha: Vec::new(),
        multipliers: Vec::new(),
        margin: f64::NEG_INFINITY,
        certified: true,
        solves: 0,
    };
    for r in 0..c.nrows() {
        // the output in the scaled state: z = c x = (c D) x~
        let cr = DMatrix::from_fn(1, c.ncols(), |_, j| c[(r, j)] * d[j]);
        let (range, search) = match near.and_then(|n| n.get(r)) {
            Some(&a) if a > lo && a < hi => (((a / 2.0).max(lo), (a * 2.0).min(hi)), SEARCH_NEAR),
            _ => ((lo, hi), SEARCH),
        };
        let Some((bound, alpha, _, mu, margin)) = line_search(&b, &cr, range, search, &mut solves) else {
            return Err(Error::Infeasible(format!(
                "no invariant ellipsoid certified for output {} with alpha in [{}, {}] 1/s ({solves} solves)",
                r + 1,
                range.0,
                range.1
            )));
        };
        out.bound.push(bound);
        out.alpha.push(alpha);
        out.multipliers.push(mu);
        out.margin = out.margin.max(margin);
    }
    out.solves = solves;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `x_dot = -a x + w`, `|w| <= b`: the peak of `|x|` from rest is `b / a` (a constant `w = b`
    /// reaches it), and the invariant ellipsoid attains it at `alpha = a`
    /// (`q >= 1 / (alpha (2a - alpha))` times `b^2`, smallest at `alpha = a`).
    #[test]
    fn a_first_order_system_with_a_bounded_input_has_the_bound_b_over_a() {
        for (a, b) in [(2.0, 1.0), (50.0, 0.3), (0.5, 4.0)] {
            let v = PlantVertex {
                a: DMatrix::from_element(1, 1, -a),
                b: DMatrix::zeros(1, 1),
                g: DMatrix::from_element(1, 1, 1.0),
            };
            let c = DMatrix::from_element(1, 1, 1.0);
            let p = peak_bound(&[v], &[DMatrix::zeros(1, 1)], &c, &[b], (a / 100.0, a * 1.9)).unwrap();
            let exact = b / a;
            assert!(p.certified);
            assert!(p.bound[0] >= exact * (1.0 - 1e-6), "a {a}: {} below the true peak {exact}", p.bound[0]);
            assert!(p.bound[0] <= exact * 1.01, "a {a}: {} against {exact}", p.bound[0]);
            assert!((p.alpha[0] / a - 1.0).abs() < 0.1, "alpha {} against {a}", p.alpha[0]);
        }
    }

    /// A feedback gain enters through `A + B K`: `x_dot = u + w`, `u = -k x`, is the system above
    /// with `a = k`; an unstable loop has no invariant ellipsoid.
    #[test]
    fn the_gain_closes_the_loop_and_an_unstable_loop_is_refused() {
        let v = PlantVertex {
            a: DMatrix::zeros(1, 1),
            b: DMatrix::from_element(1, 1, 1.0),
            g: DMatrix::from_element(1, 1, 1.0),
        };
        let c = DMatrix::from_element(1, 1, 1.0);
        let p = peak_bound(
            std::slice::from_ref(&v),
            &[DMatrix::from_element(1, 1, -4.0)],
            &c,
            &[2.0],
            (0.04, 7.6),
        )
        .unwrap();
        assert!((p.bound[0] - 0.5).abs() < 0.005, "{}", p.bound[0]);
        assert!(peak_bound(&[v], &[DMatrix::from_element(1, 1, 1.0)], &c, &[2.0], (0.01, 10.0)).is_err());
    }
}
