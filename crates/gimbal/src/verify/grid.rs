//! The dense grid check: the closed-loop FTB condition and the Hurwitz property at every point of a
//! grid of the scheduling box, not only at the vertices.
//!
//! At a point p the design model's own matrices `A(p)`, `B(theta)`, `G(theta)` are used (not the
//! polytope's blend, which is only an approximation where A is not affine, i.e. over a theta range)
//! and the gain is the scheduled `K(p) = sum_j p_j K_j`. With the certificate's own
//! `X = R^{-1/2} Q1 R^{-1/2}` and `Q2`, the condition that makes `V = x' X^{-1} x` grow no faster
//! than `alpha V + w' Q2^{-1} w` is
//!
//! ```text
//! Theta(p) = [ A_cl X + X A_cl' - alpha X    G Q2 ]  < 0,     A_cl = A(p) + B(theta) K(p)
//!            [ Q2 G'                         -Q2  ]
//! ```
//!
//! (the paper's eq 44 with `L = K X` evaluated at p). Its margin is `-lambda_max(Theta(p))`
//! (positive: holds). The point-independent conditions (39)-(41) are checked once, (41) with the
//! **claimed** c2, so a design that claims a smaller c2 than its certificate supports fails there.
//! If (39)-(41) hold and `Theta(p) < 0` on the whole box, FTB holds for the LPV model with any
//! time-varying p in the box (X is constant). The grid is a sample: the report gives its worst
//! point, not a proof between grid points.

use crate::error::Result;
use crate::lpv::SchedulingPoint;
use crate::synthesis::FtbDesign;
use nalgebra::{SMatrix, SymmetricEigen};

/// The grid density.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GridSettings {
    /// Points per side for omega_ax and omega_ay (a side of zero width gets one).
    pub per_side: usize,
    /// Points along a theta range (a fixed theta gets one).
    pub theta_points: usize,
}

impl Default for GridSettings {
    fn default() -> Self {
        GridSettings { per_side: 41, theta_points: 21 }
    }
}

fn levels(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if hi > lo && n > 1 {
        (0..n).map(|k| if k + 1 == n { hi } else { lo + (hi - lo) * k as f64 / (n - 1) as f64 }).collect()
    } else {
        vec![lo]
    }
}

/// The grid points in global-index order: omega_ax fastest, then omega_ay, then theta.
pub fn grid_points(target: &FtbDesign, s: &GridSettings) -> Vec<SchedulingPoint> {
    let [ax, ay, th] = target.polytope.bounds.sides();
    let (lx, ly, lt) =
        (levels(ax.0, ax.1, s.per_side), levels(ay.0, ay.1, s.per_side), levels(th.0, th.1, s.theta_points));
    let mut out = Vec::with_capacity(lx.len() * ly.len() * lt.len());
    for &theta in &lt {
        for &omega_ay in &ly {
            for &omega_ax in &lx {
                out.push(SchedulingPoint { omega_ax, omega_ay, theta });
            }
        }
    }
    out
}

/// The check at one grid point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridResult {
    /// The point.
    pub point: SchedulingPoint,
    /// `-lambda_max(Theta(p))`: positive when the FTB condition holds at p.
    pub lmi_margin: f64,
    /// The largest real part of the poles of `A_cl(p)`, 1/s.
    pub max_real: f64,
}

/// Checks one point.
pub fn check_point(target: &FtbDesign, pt: &SchedulingPoint) -> Result<GridResult> {
    let (a, b, g) = target.plant(pt)?;
    let k = target.gain(pt)?;
    let acl = a + b * k;
    let cert = target.lyapunov()?;
    let x = cert.x;
    let mut theta = SMatrix::<f64, 6, 6>::zeros();
    let top = acl * x + x * acl.transpose() - x * cert.alpha;
    let gq = g * cert.q2;
    theta.fixed_view_mut::<4, 4>(0, 0).copy_from(&top);
    theta.fixed_view_mut::<4, 2>(0, 4).copy_from(&gq);
    theta.fixed_view_mut::<2, 4>(4, 0).copy_from(&gq.transpose());
    theta.fixed_view_mut::<2, 2>(4, 4).copy_from(&(-cert.q2));
    let sym = (theta + theta.transpose()) * 0.5;
    let lmax = SymmetricEigen::new(sym).eigenvalues.max();
    let max_real = acl.complex_eigenvalues().iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    Ok(GridResult { point: *pt, lmi_margin: -lmax, max_real })
}

/// The grid part of a design's verdict: the check `gimbal verify` runs, at its default density.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridVerdict {
    /// Grid points checked.
    pub points: usize,
    /// Points where `Theta(p) < 0` fails.
    pub failures: usize,
    /// The worst point and its margin.
    pub worst: GridResult,
}

/// Runs the grid check of `gimbal verify` on `design` (default density: [`GridSettings`]).
pub(crate) fn grid_verdict(design: &crate::synthesis::result::Design) -> Result<GridVerdict> {
    use rayon::prelude::*;
    let target = FtbDesign::from_design(design)?;
    let points = grid_points(&target, &GridSettings::default());
    let results: Vec<GridResult> =
        points.par_iter().map(|p| check_point(&target, p)).collect::<Result<_>>()?;
    let failures = results.iter().filter(|r| r.lmi_margin.is_nan() || r.lmi_margin <= 0.0).count();
    let worst = results
        .iter()
        .copied()
        .min_by(|a, b| a.lmi_margin.total_cmp(&b.lmi_margin))
        .expect("a grid has at least one point");
    Ok(GridVerdict { points: results.len(), failures, worst })
}

/// One verdict: a design is certified only if the grid check `gimbal verify` runs passes too.
/// The vertex certificate and the grid can disagree only over a theta range (A(p) is not affine
/// in theta, so the polytope only approximates the model there); for a fixed theta this returns
/// `Ok(None)` without work. Over a theta range it runs `grid_verdict` and refuses a design whose
/// grid fails, as a numerical failure naming the count and the worst point.
pub fn confirm_certificate(design: &crate::synthesis::result::Design) -> Result<Option<GridVerdict>> {
    if design.settings.theta_min == design.settings.theta_max {
        return Ok(None);
    }
    let v = grid_verdict(design)?;
    if v.failures > 0 {
        let p = &v.worst.point;
        return Err(crate::error::Error::Numerical(format!(
            "not certified: the vertex LMIs hold, but the grid check of `gimbal verify` fails at {} of {} points \
             of the box (worst margin {:.4e} at omega_ax = {:.4}, omega_ay = {:.4} rad/s, theta = {:.4} deg): \
             over a theta range the 8-vertex polytope only approximates the model; narrow the theta range",
            v.failures,
            v.points,
            v.worst.lmi_margin,
            p.omega_ax,
            p.omega_ay,
            p.theta.to_degrees()
        )));
    }
    Ok(Some(v))
}

/// The point-independent conditions, each with its margin (`lambda_min` of the condition written
/// `F > 0`).
#[derive(Debug, Clone, PartialEq)]
pub struct FixedConditions {
    /// `(name, margin)` for (39) left and right, (40) left and right, (41) with the claimed c2.
    pub margins: Vec<(String, f64)>,
    /// The smallest c2 that (41) admits with the certificate's lambdas:
    /// `sqrt(e^{alpha T} (c1^2/lambda1 + d^2/lambda2))`.
    pub c2_certified: f64,
}

impl FixedConditions {
    /// Whether all margins are positive.
    pub fn passed(&self) -> bool {
        self.margins.iter().all(|(_, m)| *m > 0.0)
    }
}

fn min_eig(m: nalgebra::DMatrix<f64>) -> f64 {
    SymmetricEigen::new((&m + m.transpose()) * 0.5).eigenvalues.min()
}

fn dyn_of<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> nalgebra::DMatrix<f64> {
    nalgebra::DMatrix::from_fn(R, C, |i, j| m[(i, j)])
}

/// Checks (39)-(41) of the certificate against the claimed `(c1, c2, T, d, alpha)`.
pub fn fixed_conditions(t: &FtbDesign) -> Result<FixedConditions> {
    let c = t.lyapunov()?;
    let [l1, l2, l3] = c.lambdas;
    let i4 = nalgebra::Matrix4::<f64>::identity();
    let i2 = nalgebra::Matrix2::<f64>::identity();
    let m41 =
        nalgebra::Matrix3::new(t.c2 * t.c2 * (-c.alpha * t.t).exp(), t.c1, t.d, t.c1, l1, 0.0, t.d, 0.0, l2);
    let margins = vec![
        ("(39) Q1 > lambda1 I".to_string(), min_eig(dyn_of(&(c.q1 - i4 * l1)))),
        ("(39) Q1 < I".to_string(), min_eig(dyn_of(&(i4 - c.q1)))),
        ("(40) Q2 > lambda2 I".to_string(), min_eig(dyn_of(&(c.q2 - i2 * l2)))),
        ("(40) Q2 < lambda3 I".to_string(), min_eig(dyn_of(&(i2 * l3 - c.q2)))),
        ("(41) with the claimed c2".to_string(), min_eig(dyn_of(&m41))),
    ];
    let c2_certified = ((c.alpha * t.t).exp() * (t.c1 * t.c1 / l1 + t.d * t.d / l2)).sqrt();
    Ok(FixedConditions { margins, c2_certified })
}
