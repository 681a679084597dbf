//! Closed-loop spectra: at the vertices (`A_i + B_i K_i`) and on a grid of the scheduling box
//! (`A(p) + B(p) K(p)` with the model's own matrices at the grid point and the gain blended with the
//! design's scheduling weights).
//!
//! FTB is not stability: (43) only places the eigenvalues of every `A_i + B_i K_i` left of
//! `alpha / 2`, so a certified FTB design may have poles with a positive real part. The spectra
//! are therefore always computed and reported, with a warning for any pole with `Re >= 0`. Frozen
//! eigenvalues do not prove stability of the time-varying closed loop either; the stability option
//! ([`super::spec::Stability`]) does.

use super::spec::Scheduling;
use crate::error::{Error, Result};
use crate::lpv::{LpvModel, Polytope, SchedulingPoint, blend_gains};
use nalgebra::{DMatrix, Matrix4, Matrix4x2};
use serde::{Deserialize, Serialize};

/// Grid points per side of the scheduling box for [`closed_loop_spectra`].
pub(crate) const GRID_POINTS_PER_SIDE: usize = 11;

/// The closed-loop eigenvalues at one point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointSpectrum {
    /// omega_ax, rad/s.
    pub omega_ax: f64,
    /// omega_ay, rad/s.
    pub omega_ay: f64,
    /// theta, rad.
    pub theta: f64,
    /// Eigenvalues as `[re, im]`, sorted by decreasing real part, 1/s.
    pub eigenvalues: Vec<[f64; 2]>,
    /// The largest real part, 1/s.
    pub max_real: f64,
}

/// The closed-loop spectra of a design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Spectra {
    /// `A_i + B_i K_i` at each vertex, in vertex order.
    pub vertices: Vec<PointSpectrum>,
    /// Number of grid points of the box.
    pub grid_points: usize,
    /// The grid point with the largest real part of `A(p) + B(p) K(p)`.
    pub grid_worst: PointSpectrum,
    /// The largest real part over the vertices and the grid, 1/s.
    pub max_real: f64,
    /// Whether every computed eigenvalue has a negative real part.
    pub hurwitz: bool,
}

/// Eigenvalues of a 4 x 4 matrix, sorted by decreasing real part.
pub(crate) fn eigenvalues(m: &Matrix4<f64>) -> Vec<[f64; 2]> {
    let mut ev: Vec<[f64; 2]> = m.complex_eigenvalues().iter().map(|z| [z.re, z.im]).collect();
    ev.sort_by(|a, b| b[0].total_cmp(&a[0]).then(b[1].total_cmp(&a[1])));
    ev
}

fn point_spectrum(pt: &SchedulingPoint, acl: &Matrix4<f64>) -> PointSpectrum {
    let eigenvalues = eigenvalues(acl);
    let max_real = eigenvalues.iter().map(|e| e[0]).fold(f64::NEG_INFINITY, f64::max);
    PointSpectrum { omega_ax: pt.omega_ax, omega_ay: pt.omega_ay, theta: pt.theta, eigenvalues, max_real }
}

fn to_k(k: &DMatrix<f64>) -> Result<nalgebra::Matrix2x4<f64>> {
    if k.shape() != (2, 4) {
        return Err(Error::Numerical(format!("a gain is {} x {}, expected 2 x 4", k.nrows(), k.ncols())));
    }
    Ok(nalgebra::Matrix2x4::from_fn(|i, j| k[(i, j)]))
}

/// The closed-loop spectra at the vertices and on a grid of `GRID_POINTS_PER_SIDE` points per
/// non-degenerate side of the box (the model's own `A(p)`, `B(theta)` at each grid point).
pub(crate) fn closed_loop_spectra(
    model: &LpvModel,
    poly: &Polytope,
    gains: &[DMatrix<f64>],
    scheduling: Scheduling,
) -> Result<Spectra> {
    if gains.len() != poly.len() {
        return Err(Error::Numerical(format!("{} gains for {} vertices", gains.len(), poly.len())));
    }
    let ks = gains.iter().map(to_k).collect::<Result<Vec<_>>>()?;
    let mut vertices = Vec::with_capacity(poly.len());
    for (v, k) in poly.vertices.iter().zip(&ks) {
        let acl: Matrix4<f64> = v.a + v.b * k;
        vertices.push(point_spectrum(&v.point, &acl));
    }
    let sides = poly.bounds.sides();
    let levels: Vec<Vec<f64>> = sides
        .iter()
        .map(|&(lo, hi)| {
            if hi > lo {
                (0..GRID_POINTS_PER_SIDE)
                    .map(|k| lo + (hi - lo) * k as f64 / (GRID_POINTS_PER_SIDE - 1) as f64)
                    .collect()
            } else {
                vec![lo]
            }
        })
        .collect();
    let mut worst: Option<PointSpectrum> = None;
    let mut count = 0;
    for &theta in &levels[2] {
        let b: Matrix4x2<f64> = model.b(theta)?;
        for &omega_ay in &levels[1] {
            for &omega_ax in &levels[0] {
                let pt = SchedulingPoint { omega_ax, omega_ay, theta };
                let k = blend_gains(&poly.scheduled_weights(scheduling, &pt)?, &ks);
                let acl = model.a(&pt)? + b * k;
                let s = point_spectrum(&pt, &acl);
                count += 1;
                if worst.as_ref().is_none_or(|w| s.max_real > w.max_real) {
                    worst = Some(s);
                }
            }
        }
    }
    let grid_worst = worst.expect("the grid has at least one point");
    let max_real = vertices.iter().map(|v| v.max_real).fold(grid_worst.max_real, f64::max);
    Ok(Spectra { vertices, grid_points: count, grid_worst, hurwitz: max_real < 0.0, max_real })
}
