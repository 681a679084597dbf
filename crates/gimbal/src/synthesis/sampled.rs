//! A certificate for the loop as it runs: discrete-time Lyapunov LMIs on the one-step maps of the
//! sampled closed loop (zero-order-hold plant, the controller's state update, the delay line of
//! the computation delay) at the vertices of a polytope.
//!
//! Given the closed-loop one-step maps `Phi_i` (`x[k+1] = Phi_i x[k]`, e.g.
//! [`crate::metrics::frequency::LinearLoop::closed_loop_matrix`] at each vertex), find `P = P'`
//! with
//!
//! ```text
//! P >= I,    [ rho P        Phi_i' P ]  > 0   for every vertex i,
//!            [ P Phi_i      rho P    ]
//! ```
//!
//! which is, by a Schur complement, `Phi_i' P Phi_i < rho^2 P`. The block is affine in `Phi`, so
//! it holds for every convex combination of the vertices: `V(x) = x'Px` falls by at least `rho^2`
//! per sample for any sequence of maps in the polytope, however fast it switches (quadratic
//! stability, with a decay rate of `-ln(rho) / Ts` per second). `rho = 1` is stability.
//!
//! The maps of interior points are not exactly convex combinations of the vertices' maps
//! (`exp(A Ts)` is not affine in `A`); the difference is `O(Ts^2 |dA|)`, small at a 1 kHz rate
//! for the slow scheduled terms of the gimbal's model. The certificate is stated at the vertices.
//!
//! The LMIs are solved in balanced coordinates (a diagonal scaling of the state: rates, integrals
//! and torques differ by orders of magnitude), and re-checked independently in the original ones:
//! every condition rebuilt from `P` in plain `f64` and its smallest eigenvalue compared with a
//! rounding allowance. [`SampledCertificate::certified`] is the re-check's verdict, never the
//! solver's.

use crate::error::{Error, Result};
use gimbal_lmi::{Expr, LmiError, Problem, SolverSettings};
use nalgebra::{DMatrix, SymmetricEigen};
use serde::Serialize;

/// What the discrete-time certificate proved.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SampledCertificate {
    /// The contraction certified: `V(x[k+1]) < rho^2 V(x[k])` at every vertex.
    pub rho: f64,
    /// The largest spectral radius of the vertex maps (a lower bound on any `rho`).
    pub spectral_radius: f64,
    /// The decay rate `-ln(rho) / Ts`, 1/s (when the sample period is known).
    pub decay_rate: Option<f64>,
    /// Vertices checked.
    pub vertices: usize,
    /// State dimension of the loop (plant, controller, delay line).
    pub states: usize,
    /// The smallest eigenvalue of the re-checked conditions, relative to their scale
    /// (positive: every condition holds beyond rounding).
    pub margin: f64,
    /// The independent re-check passed.
    pub certified: bool,
    /// The Lyapunov matrix, original coordinates (row-major).
    #[serde(skip)]
    pub p: DMatrix<f64>,
}

/// A diagonal scaling `D` (Osborne balancing of `sum_i |Phi_i|`): `D^-1 Phi D` has rows and columns
/// of comparable size.
fn balance(phis: &[DMatrix<f64>]) -> Vec<f64> {
    let n = phis[0].nrows();
    let mut a = DMatrix::<f64>::zeros(n, n);
    for p in phis {
        a += p.abs();
    }
    let mut d = vec![1.0; n];
    for _ in 0..20 {
        for i in 0..n {
            let (mut r, mut c) = (0.0, 0.0);
            for j in (0..n).filter(|&j| j != i) {
                c += a[(j, i)] * d[i] / d[j];
                r += a[(i, j)] * d[j] / d[i];
            }
            if r > 0.0 && c > 0.0 {
                d[i] *= (r / c).sqrt();
            }
        }
    }
    d
}

fn lambda_min(m: &DMatrix<f64>) -> f64 {
    let s = (m + m.transpose()) * 0.5;
    SymmetricEigen::new(s).eigenvalues.iter().copied().fold(f64::INFINITY, f64::min)
}

/// The largest spectral radius of the maps.
pub(crate) fn spectral_radius(phis: &[DMatrix<f64>]) -> f64 {
    phis.iter()
        .map(|p| p.complex_eigenvalues().iter().map(|z| z.norm()).fold(0.0, f64::max))
        .fold(0.0, f64::max)
}

/// The independent re-check of `P` for contraction `rho` on `phis` (the certificate calls it in
/// balanced coordinates): the smallest of
/// `lambda_min(P)` and `lambda_min(rho^2 P - Phi_i' P Phi_i)`, each relative to its scale
/// (`||P||`, `rho^2 ||P|| + ||Phi_i||^2 ||P||`). Positive beyond `1e-12` means certified.
pub(crate) fn recheck(phis: &[DMatrix<f64>], p: &DMatrix<f64>, rho: f64) -> f64 {
    let np = p.norm();
    let mut worst = lambda_min(p) / np;
    for f in phis {
        let m = p * (rho * rho) - f.transpose() * p * f;
        let scale = np * (rho * rho + f.norm().powi(2));
        worst = worst.min(lambda_min(&m) / scale);
    }
    worst
}

/// The rounding allowance of [`recheck`]: a relative `1e-12` (about 4500 machine epsilons).
pub(crate) const RECHECK_TOLERANCE: f64 = 1e-12;

/// `D^-1 Phi D` for a diagonal `D` given by its entries.
fn scaled(phi: &DMatrix<f64>, d: &[f64]) -> DMatrix<f64> {
    DMatrix::from_fn(phi.nrows(), phi.ncols(), |i, j| phi[(i, j)] * d[j] / d[i])
}

/// Solves the LMIs for the (balanced) maps `phis`: `P >= I`, each block above `1e-7 I`.
fn solve_at(phis: &[DMatrix<f64>], rho: f64) -> std::result::Result<DMatrix<f64>, LmiError> {
    let n = phis[0].nrows();
    let mut prob = Problem::new();
    let pv = prob.symmetric("P", n);
    prob.ge2(pv, Expr::identity(n))?.name("P >= I");
    for (i, f) in phis.iter().enumerate() {
        let pe: Expr = pv.into();
        let rp = pe.scale(rho);
        let pf = pe.try_right_mul(f)?;
        let blk = Expr::sym_block(&[&[Some(&rp), Some(&pf.transpose())], &[None, Some(&rp)]])?;
        prob.gt(blk, 1e-7)?.name(format!("vertex {}: [rho P, Phi' P; P Phi, rho P] > 0", i + 1));
    }
    let sol = prob.solve(&SolverSettings::default())?;
    Ok(sol.value(&pv))
}

/// Certifies the maps `phis` (all square, of one size) with contraction `rho` (`0 < rho <= 1`;
/// `rho = 1` is stability). `ts`: the sample period, s, for the decay rate.
///
/// # Errors
/// [`Error::Input`] for no maps or maps of different sizes; [`Error::Infeasible`] when the LMIs
/// have no solution or the solution fails the re-check.
pub(crate) fn certify(phis: &[DMatrix<f64>], rho: f64, ts: Option<f64>) -> Result<SampledCertificate> {
    let Some(first) = phis.first() else {
        return Err(Error::input(None, "sampled certificate", "needs at least one vertex"));
    };
    let n = first.nrows();
    if phis.iter().any(|p| p.nrows() != n || p.ncols() != n) || n == 0 {
        return Err(Error::input(
            None,
            "sampled certificate",
            "every vertex map must be square, of one size",
        ));
    }
    if phis.iter().any(|p| p.iter().any(|v| !v.is_finite())) {
        return Err(Error::Numerical("a vertex map of the sampled loop is not finite".into()));
    }
    if !(rho > 0.0 && rho <= 1.0) {
        return Err(Error::input(None, "rho", format!("must be in (0, 1], got {rho}")));
    }
    // solved and re-checked in balanced coordinates x~ = D^-1 x (a congruence: the conditions
    // are equivalent, and their scale is that of the loop, not of its units)
    let d = balance(phis);
    let balanced: Vec<DMatrix<f64>> = phis.iter().map(|f| scaled(f, &d)).collect();
    let pt = solve_at(&balanced, rho).map_err(|e| {
        Error::Infeasible(format!("no quadratic Lyapunov function of the sampled loop with rho = {rho}: {e}"))
    })?;
    let margin = recheck(&balanced, &pt, rho);
    // V = x~' P~ x~ = x' D^-1 P~ D^-1 x
    let p = DMatrix::from_fn(n, n, |i, j| pt[(i, j)] / (d[i] * d[j]));
    let certified = margin > RECHECK_TOLERANCE;
    if !certified {
        return Err(Error::Infeasible(format!(
            "the sampled loop's Lyapunov matrix for rho = {rho} fails the independent re-check (margin {margin:.3e})"
        )));
    }
    Ok(SampledCertificate {
        rho,
        spectral_radius: spectral_radius(phis),
        decay_rate: ts.map(|t| -rho.ln() / t),
        vertices: phis.len(),
        states: n,
        margin,
        certified,
        p,
    })
}

/// The smallest certified contraction: stability (`rho = 1 - 1e-9`) first, then a bisection of
/// `rho` between the largest spectral radius and that (`steps` halvings).
///
/// # Errors
/// As [`certify`] when even stability cannot be certified.
pub(crate) fn best_contraction(
    phis: &[DMatrix<f64>],
    ts: Option<f64>,
    steps: usize,
) -> Result<SampledCertificate> {
    let hi = 1.0 - 1e-9;
    let mut best = certify(phis, hi, ts)?;
    let mut lo = spectral_radius(phis).min(hi);
    let mut hi = hi;
    for _ in 0..steps {
        let m = 0.5 * (lo + hi);
        match certify(phis, m, ts) {
            Ok(c) => {
                hi = m;
                best = c;
            }
            Err(_) => lo = m,
        }
    }
    Ok(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rate loop `J w_dot = u` sampled at `Ts` with a proportional gain `k` and one sample of
    /// computation delay: `w[k+1] = w[k] + (Ts/J) q[k]`, `q[k+1] = -k w[k]`. The characteristic
    /// polynomial is `z^2 - z + a`, `a = k Ts / J`: stable exactly for `0 < a < 1` (Jury), with
    /// `|z| = sqrt(a)` for `a > 1/4`. So the gain limit is `k = J / Ts`.
    fn delayed_rate_loop(a: f64) -> DMatrix<f64> {
        let (j, ts) = (0.325, 1e-3);
        let k = a * j / ts;
        DMatrix::from_row_slice(2, 2, &[1.0, ts / j, -k, 0.0])
    }

    #[test]
    fn the_gain_limit_of_a_delayed_sampled_rate_loop_is_j_over_ts() {
        for a in [0.3, 0.9, 0.99] {
            let c = certify(&[delayed_rate_loop(a)], 1.0 - 1e-9, Some(1e-3)).unwrap();
            assert!(c.certified && c.margin > RECHECK_TOLERANCE, "a = {a}");
        }
        for a in [1.01, 1.2] {
            assert!(certify(&[delayed_rate_loop(a)], 1.0 - 1e-9, None).is_err(), "a = {a}");
        }
        // the best contraction of one map is its spectral radius sqrt(a)
        let c = best_contraction(&[delayed_rate_loop(0.64)], Some(1e-3), 20).unwrap();
        assert!((c.rho - 0.8).abs() < 1e-3, "{}", c.rho);
        assert!((c.spectral_radius - 0.8).abs() < 1e-9);
        assert!((c.decay_rate.unwrap() - (-(c.rho.ln()) / 1e-3)).abs() < 1e-9);
    }

    /// Two vertices, both stable: a common P exists (for these; near the limit, a = 0.5 and 0.95,
    /// none does: stability under switching is more than stability of each); with one vertex
    /// beyond the limit none can.
    #[test]
    fn a_polytope_of_maps_is_certified_only_when_every_vertex_is_stable() {
        let c = certify(&[delayed_rate_loop(0.3), delayed_rate_loop(0.6)], 1.0 - 1e-9, None).unwrap();
        assert_eq!((c.vertices, c.states), (2, 2));
        assert!(certify(&[delayed_rate_loop(0.5), delayed_rate_loop(1.05)], 1.0 - 1e-9, None).is_err());
        // the re-check is independent: a wrong P fails it
        assert!(recheck(&[delayed_rate_loop(0.9)], &DMatrix::identity(2, 2), 1.0) < 0.0);
    }
}
