//! Scaled coordinates for the LMI solve (conditioning).
//!
//! The LMIs are solved for the plant in scaled time, states and inputs, and the answer is mapped
//! back exactly and re-checked in the original (SI) units by `super::verify`:
//!
//! ```text
//! t = tau / w0,   x = S x~,   u = U u~,   w = sqrt(w0) w~,
//! A~ = S^-1 A S / w0,   B~ = S^-1 B U / w0,   G~ = S^-1 G / sqrt(w0),
//! alpha~ = alpha / w0,   T~ = w0 T,   R~ = S R S,   (c1, c2, d unchanged)
//! X = S X~ S,   Q1 = R^1/2 X R^1/2,   Q2 = Q2~,   lambda_k = lambda_k~,
//! L_j = U L~_j S,   K_j = U K~_j S^-1.
//! ```
//!
//! `w0` is the target bandwidth (rad/s), given as `solver.bandwidth`; without it `w0 = 1` and
//! `S = I`, so that only the torques are normalised (the default: see `docs/synthesis.md`, section
//! "Conditioning", for why time and state scaling is not the default). `S` is diagonal: a state whose derivative is another
//! state (an integral state, `x_i' = x_j`) is scaled by `1/w0`, the others by 1, so that integral
//! and rate states have comparable size in scaled time. `U` is diagonal, `U_jj = w0 / ||B[:, j]||`
//! (largest over the vertices): a unit scaled torque gives a unit scaled acceleration. The
//! disturbance scale `sqrt(w0)` keeps `int w'w dt = int w~'w~ dtau`, so `d` and `Q2` are the same in
//! both coordinates. `V = x' X^-1 x = x~' X~^-1 x~` and `x'Rx = x~'R~x~`; `Q1` and `Q1~` are
//! orthogonally similar, so (39)-(41) carry over with the same lambdas, and every Theta, Psi and
//! pole-region block is a congruence (times a positive factor) of its scaled counterpart.

use super::verify::PlantVertex;
use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// A diagonal change of coordinates (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Scaling {
    /// Target bandwidth, rad/s (time scale).
    pub w0: f64,
    /// State scales (diagonal of S).
    pub s: DVector<f64>,
    /// Input scales (diagonal of U), N m per scaled unit.
    pub u: DVector<f64>,
}

impl Scaling {
    /// The scaling for these vertices: torques normalised always, and with a bandwidth `w0`
    /// (rad/s) also time and the integral states (see the module docs). Without one, `w0 = 1` and
    /// `S = I`.
    pub fn new(vertices: &[PlantVertex], bandwidth: Option<f64>) -> Scaling {
        let a = &vertices[0].a;
        let n = a.nrows();
        let m = vertices[0].b.ncols();
        // An integral state: its row of A is a unit vector e_j (j != i) at every vertex.
        let integral = |i: usize| {
            vertices.iter().all(|v| {
                let row = v.a.row(i);
                let ones = row.iter().filter(|&&x| x == 1.0).count();
                let zeros = row.iter().filter(|&&x| x == 0.0).count();
                ones == 1 && zeros == n - 1 && row[i] == 0.0
            }) && vertices.iter().all(|v| v.b.row(i).iter().all(|&x| x == 0.0))
        };
        let w0 = bandwidth.unwrap_or(1.0);
        let s = DVector::from_fn(n, |i, _| if bandwidth.is_some() && integral(i) { 1.0 / w0 } else { 1.0 });
        let u = DVector::from_fn(m, |j, _| {
            let b = vertices.iter().map(|v| v.b.column(j).norm()).fold(0.0, f64::max);
            if b > 0.0 { w0 / b } else { 1.0 }
        });
        Scaling { w0, s, u }
    }

    fn sm(&self) -> DMatrix<f64> {
        DMatrix::from_diagonal(&self.s)
    }
    fn sinv(&self) -> DMatrix<f64> {
        DMatrix::from_diagonal(&self.s.map(|v| 1.0 / v))
    }
    fn um(&self) -> DMatrix<f64> {
        DMatrix::from_diagonal(&self.u)
    }
    fn uinv(&self) -> DMatrix<f64> {
        DMatrix::from_diagonal(&self.u.map(|v| 1.0 / v))
    }

    /// The vertices in scaled coordinates.
    pub(crate) fn vertices(&self, v: &[PlantVertex]) -> Vec<PlantVertex> {
        let (s, si, u) = (self.sm(), self.sinv(), self.um());
        v.iter()
            .map(|p| PlantVertex {
                a: &si * &p.a * &s / self.w0,
                b: &si * &p.b * &u / self.w0,
                g: &si * &p.g / self.w0.sqrt(),
            })
            .collect()
    }

    /// `R~ = S R S`.
    pub(crate) fn weight(&self, r: &DMatrix<f64>) -> DMatrix<f64> {
        let s = self.sm();
        &s * r * &s
    }

    /// Gains to scaled coordinates: `K~ = U^-1 K S`.
    pub(crate) fn gain_to_scaled(&self, k: &DMatrix<f64>) -> DMatrix<f64> {
        self.uinv() * k * self.sm()
    }

    /// Gains back: `K = U K~ S^-1`.
    pub(crate) fn gain_back(&self, k: &DMatrix<f64>) -> DMatrix<f64> {
        self.um() * k * self.sinv()
    }

    /// `X = S X~ S`.
    pub(crate) fn x_back(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        let s = self.sm();
        let x = &s * x * &s;
        (&x + x.transpose()) * 0.5
    }

    /// `S^-2`: the gain bound's `X >= mu I` reads `X~ >= mu S^-2` in scaled coordinates.
    pub(crate) fn s_inv_sq(&self) -> DMatrix<f64> {
        DMatrix::from_diagonal(&self.s.map(|v| 1.0 / (v * v)))
    }

    /// `U^-2`: the gain bound's `k^2 mu I` block reads `k^2 mu U^-2`.
    pub(crate) fn u_inv_sq(&self) -> DMatrix<f64> {
        DMatrix::from_diagonal(&self.u.map(|v| 1.0 / (v * v)))
    }
}

/// `R^{1/2}` of a symmetric positive definite matrix.
pub(crate) fn sqrt_spd(r: &DMatrix<f64>) -> DMatrix<f64> {
    let e = SymmetricEigen::new((r + r.transpose()) * 0.5);
    let d = DMatrix::from_diagonal(&e.eigenvalues.map(|v| v.max(0.0).sqrt()));
    let m = &e.eigenvectors * d * e.eigenvectors.transpose();
    (&m + m.transpose()) * 0.5
}
