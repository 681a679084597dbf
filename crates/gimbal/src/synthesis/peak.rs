//! A peak guarantee for amplitude-bounded disturbances: an invariant ellipsoid of the closed loop
//! (the `*`-norm or peak-to-peak bound; S. Boyd et al., *Linear Matrix Inequalities in System and
//! Control Theory*, SIAM 1994, sec. 6.1.3; Abedor, Nagpal, Poolla 1996).
//!
//! For `x_dot = A x + G w` with `w'w <= 1`: if `Q > 0` and `alpha > 0` satisfy
//!
//! ```text
//! [ A Q + Q A' + alpha Q    G        ]
//! [ G'                      -alpha I ]  <= 0,
//! ```
//!
//! then `V = x' Q^-1 x` has `V_dot <= -alpha (V - w'w) <= -alpha (V - 1)`, so the ellipsoid
//! `V <= 1` is invariant, and from rest every output `z_k = c_k x` stays within
//! `sqrt(c_k Q c_k')` at all times. Per-channel amplitude bounds `|w_j| <= b_j` of `m` channels
//! enter as `G diag(b) sqrt(m)` (then `w~ = w / (b sqrt(m))` has `w~'w~ <= 1`).
//!
//! On a polytope with vertex gains `K_j` (the closed loop `sum_i sum_j p_i p_j (A_i + B_i K_j)`,
//! disturbance `sum_i p_i G_i`), the block `F_ij` with `A_i + B_i K_j` and `G_i` is imposed as
//! `F_ii <= 0` and `F_ij + F_ji <= 0` (the paper's relaxation), with one `Q`: the bound holds for
//! every scheduling trajectory in the box. `trace(C Q C')` is minimised for each `alpha` of a
//! grid; the best is refined by golden section. The result is re-checked in plain `f64`: every
//! block rebuilt from `Q`, its largest eigenvalue at most a rounding allowance, `Q > 0`;
//! [`PeakBound::certified`] is that check's verdict.

use crate::error::{Error, Result};
use crate::synthesis::verify::PlantVertex;
use gimbal_lmi::{Expr, Problem, SolverSettings};
use nalgebra::{DMatrix, SymmetricEigen};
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
    /// The alpha of the certificate, 1/s.
    pub alpha: f64,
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

/// The vertex pairs of the relaxation: `(i, j)` with the closed loop `A_i + B_i K_j` and `G_i`
/// scaled by the amplitude bounds.
struct Blocks {
    acl: Vec<Vec<DMatrix<f64>>>,
    g: Vec<DMatrix<f64>>,
}

fn blocks(vertices: &[PlantVertex], gains: &[DMatrix<f64>], amplitude: &[f64]) -> Blocks {
    let m = amplitude.len() as f64;
    let scale = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
        amplitude.len(),
        amplitude.iter().map(|b| b * m.sqrt()),
    ));
    Blocks {
        acl: vertices.iter().map(|v| gains.iter().map(|k| &v.a + &v.b * k).collect()).collect(),
        g: vertices.iter().map(|v| &v.g * &scale).collect(),
    }
}

/// `F_ij` (and for `i != j`, `F_ij + F_ji`) rebuilt from `Q` in `f64`: the largest eigenvalue of
/// each relative to its scale.
fn recheck(b: &Blocks, q: &DMatrix<f64>, alpha: f64) -> f64 {
    let n = q.nrows();
    let l = b.g[0].ncols();
    let f = |i: usize, j: usize| {
        let a = &b.acl[i][j];
        let mut m = DMatrix::<f64>::zeros(n + l, n + l);
        m.view_mut((0, 0), (n, n)).copy_from(&(a * q + q * a.transpose() + q * alpha));
        m.view_mut((0, n), (n, l)).copy_from(&b.g[i]);
        m.view_mut((n, 0), (l, n)).copy_from(&b.g[i].transpose());
        m.view_mut((n, n), (l, l)).copy_from(&(DMatrix::<f64>::identity(l, l) * -alpha));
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

/// One solve at `alpha`: minimise `trace(C Q C')`. `None`: infeasible or failed.
fn solve_at(b: &Blocks, c: &DMatrix<f64>, alpha: f64) -> Option<DMatrix<f64>> {
    let n = b.acl[0][0].nrows();
    let l = b.g[0].ncols();
    let mut prob = Problem::new();
    let qv = prob.symmetric("Q", n);
    let qe: Expr = qv.into();
    prob.gt(qe.clone(), 1e-9).ok()?;
    let f = |i: usize, j: usize| -> Option<Expr> {
        let a = &b.acl[i][j];
        let aq = qe.try_left_mul(a).ok()?;
        let top = aq.try_add(&aq.transpose()).ok()?.try_add(&qe.scale(alpha)).ok()?;
        let g = Expr::constant(b.g[i].clone());
        let lo = Expr::constant(DMatrix::<f64>::identity(l, l) * -alpha);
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
    Some(sol.value(&qv))
}

/// The certified peak bound of the outputs `c` (p x n) of the closed loops of `vertices` with the
/// vertex gains `gains` (one per vertex, `u = K x`), for disturbances with `|w_j| <= amplitude[j]`
/// on the channels of `G`: `alpha` on a log grid of `grid` points over `[alpha_min, alpha_max]`,
/// then golden-section steps.
///
/// # Errors
/// [`Error::Input`] for inconsistent shapes or bounds; [`Error::Infeasible`] when no alpha gives a
/// certificate that passes the re-check.
pub(crate) fn peak_bound(
    vertices: &[PlantVertex],
    gains: &[DMatrix<f64>],
    c: &DMatrix<f64>,
    amplitude: &[f64],
    alpha_range: (f64, f64),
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
    let b = blocks(vertices, gains, amplitude);
    let mut solves = 0usize;
    let mut eval = |alpha: f64| -> Option<(f64, DMatrix<f64>, f64)> {
        solves += 1;
        let q = solve_at(&b, c, alpha)?;
        let margin = recheck(&b, &q, alpha);
        (margin < RECHECK_TOLERANCE).then(|| ((c * &q * c.transpose()).trace(), q, margin))
    };
    let grid = 7;
    let xs: Vec<f64> = (0..grid).map(|k| lo * (hi / lo).powf(k as f64 / (grid - 1) as f64)).collect();
    let mut best: Option<(f64, f64, DMatrix<f64>, f64)> = None;
    let mut values = Vec::new();
    for &a in &xs {
        let r = eval(a);
        values.push(r.as_ref().map_or(f64::INFINITY, |r| r.0));
        if let Some((t, q, m)) = r
            && best.as_ref().is_none_or(|bb| t < bb.0)
        {
            best = Some((t, a, q, m));
        }
    }
    let Some(k) =
        values.iter().enumerate().filter(|v| v.1.is_finite()).min_by(|a, b| a.1.total_cmp(b.1)).map(|v| v.0)
    else {
        return Err(Error::Infeasible(format!(
            "no invariant ellipsoid certified for alpha in [{lo}, {hi}] 1/s ({solves} solves)"
        )));
    };
    // golden section in log alpha around the best grid point
    let (mut a, mut bb) = (xs[k.saturating_sub(1)].ln(), xs[(k + 1).min(grid - 1)].ln());
    let g = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..6 {
        let (x1, x2) = (bb - g * (bb - a), a + g * (bb - a));
        let f1 = eval(x1.exp());
        let f2 = eval(x2.exp());
        let (v1, v2) =
            (f1.as_ref().map_or(f64::INFINITY, |r| r.0), f2.as_ref().map_or(f64::INFINITY, |r| r.0));
        for (r, x) in [(f1, x1), (f2, x2)] {
            if let Some((t, q, m)) = r
                && best.as_ref().is_none_or(|b| t < b.0)
            {
                best = Some((t, x.exp(), q, m));
            }
        }
        if v1 <= v2 {
            bb = x2;
        } else {
            a = x1;
        }
    }
    let (_, alpha, q, margin) = best.expect("a finite grid value has a certificate");
    let bound = (0..c.nrows())
        .map(|r| {
            let row = c.row(r);
            (row * &q * row.transpose())[(0, 0)].max(0.0).sqrt()
        })
        .collect();
    Ok(PeakBound {
        bound,
        disturbance: amplitude.to_vec(),
        error_bound_assumed: Vec::new(),
        alpha,
        margin,
        certified: true,
        solves,
    })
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
            assert!((p.alpha / a - 1.0).abs() < 0.1, "alpha {} against {a}", p.alpha);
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
