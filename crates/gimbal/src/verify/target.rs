//! What is verified: a scheduled state feedback on an LPV design model, with the FTB claim and the
//! certificate that is supposed to prove it.

use crate::error::{Error, Result};
use crate::lpv::{LpvModel, Polytope, SchedulingPoint, Weights, paper_weights};
use nalgebra::{Matrix2, Matrix2x4, Matrix4, Matrix4x2};

/// How the gain is blended from the vertex gains.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Blend {
    /// The polytope's own multilinear weights ([`Polytope::convex_weights_clamped`]).
    Exact,
    /// The paper's eqs 49-52 ([`paper_weights`]).
    Paper,
}

/// A design under verification.
#[derive(Debug, Clone)]
pub struct Target {
    /// The design model.
    pub model: LpvModel,
    /// The design polytope (its box is the scheduling box).
    pub polytope: Polytope,
    /// The vertex gains `K_j`.
    pub gains: Vec<Matrix2x4<f64>>,
    /// The blending rule.
    pub blend: Blend,
    /// `x(0)'Rx(0) <= c1^2`.
    pub c1: f64,
    /// The claimed bound `x'Rx < c2^2` on `[0, T]`.
    pub c2: f64,
    /// T, s.
    pub t: f64,
    /// The disturbance budget d.
    pub d: f64,
    /// alpha of the certificate, 1/s.
    pub alpha: f64,
    /// R.
    pub r: Matrix4<f64>,
    /// The certificate's `Q1`.
    pub q1: Matrix4<f64>,
    /// `X = R^{-1/2} Q1 R^{-1/2}`.
    pub x: Matrix4<f64>,
    /// The certificate's `Q2`.
    pub q2: Matrix2<f64>,
    /// lambda_1, lambda_2, lambda_3.
    pub lambdas: [f64; 3],
}

impl Target {
    /// The blending weights at a point (clamped onto the box for the exact rule).
    pub fn weights(&self, pt: &SchedulingPoint) -> Result<Weights> {
        match self.blend {
            Blend::Exact => self.polytope.convex_weights_clamped(pt),
            Blend::Paper => Ok(paper_weights(pt.omega_ax, pt.omega_ay).into()),
        }
    }

    /// `K(p) = sum_j p_j K_j`.
    pub fn gain(&self, pt: &SchedulingPoint) -> Result<Matrix2x4<f64>> {
        let w = self.weights(pt)?;
        if w.len() != self.gains.len() {
            return Err(Error::Numerical(format!("{} weights for {} gains", w.len(), self.gains.len())));
        }
        Ok(w.iter().zip(&self.gains).fold(Matrix2x4::zeros(), |k, (wj, kj)| k + kj * *wj))
    }

    /// The design model's `(A(p), B(theta), G(theta))` at a point.
    pub fn plant(&self, pt: &SchedulingPoint) -> Result<(Matrix4<f64>, Matrix4x2<f64>, Matrix4x2<f64>)> {
        Ok((self.model.a(pt)?, self.model.b(pt.theta)?, self.model.g(pt.theta)?))
    }

    /// A copy with every gain multiplied by `factor` (for deliberately broken designs).
    pub fn with_gains_scaled(&self, factor: f64) -> Target {
        Target { gains: self.gains.iter().map(|k| k * factor).collect(), ..self.clone() }
    }

    /// A copy that claims another c2 (for deliberately broken designs).
    pub fn with_claimed_c2(&self, c2: f64) -> Target {
        Target { c2, ..self.clone() }
    }
}
