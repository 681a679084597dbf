//! The one design type the rest of the library works with: [`FtbDesign`], the vertex gains on
//! their polytope with their scheduling rule, the finite-time-boundedness claim
//! `(c1, c2, T, R, d)` of eq 37, and the Lyapunov certificate that proves it (when there is one).
//!
//! Every consumer takes the FTB settings from the design it runs: the closed loop measures a run
//! against them ([`crate::sim::Experiment::certificate`]), `verify` checks them, the sweep and the
//! reproduction report them. [`FtbDesign::from_design`] reads them from a design record
//! ([`super::Design`], the design JSON); [`FtbDesign::paper_eq48`] is the paper's published design.

use super::result::Design;
use super::spec::{PAPER_C1, PAPER_C2, PAPER_D, PAPER_OMEGA0, PAPER_T, Scheduling};
use crate::error::{Error, Result};
use crate::lpv::{LpvForm, LpvModel, Polytope, SchedulingBox, SchedulingPoint, blend_gains};
use crate::model::GimbalParams;
use nalgebra::{Matrix2, Matrix2x4, Matrix4, Matrix4x2, SMatrix};

/// The Lyapunov certificate of eqs 39-45 with `X = R^{-1/2} Q1 R^{-1/2}`, `L_j = K_j X`.
#[derive(Debug, Clone, PartialEq)]
pub struct LyapunovCertificate {
    /// The growth rate alpha of (41), (45), 1/s.
    pub alpha: f64,
    /// `Q1` (4 x 4).
    pub q1: Matrix4<f64>,
    /// `X = R^{-1/2} Q1 R^{-1/2}`.
    pub x: Matrix4<f64>,
    /// `Q2` (2 x 2).
    pub q2: Matrix2<f64>,
    /// lambda_1, lambda_2, lambda_3 of (39)-(41).
    pub lambdas: [f64; 3],
}

/// A gain-scheduled FTB state-feedback design: `u = K(p) x`, `K(p) = sum_j p_j K_j` (eq 46) on a
/// design model's polytope, with the claim `x(0)'Rx(0) <= c1^2 => x'Rx < c2^2` on `[0, T]` for every
/// disturbance with `int w'w <= d^2` (eq 37).
#[derive(Debug, Clone, PartialEq)]
pub struct FtbDesign {
    /// The design model (its form fixes the torque channels of the disturbance w).
    pub model: LpvModel,
    /// The design polytope; its box is the scheduling box.
    pub polytope: Polytope,
    /// How the gain is scheduled (the certificate covers only this rule).
    pub scheduling: Scheduling,
    /// The vertex gains `K_j` (N m/rad, N m s/rad), in the polytope's vertex order.
    pub gains: Vec<Matrix2x4<f64>>,
    /// Bound on the initial state, `x(0)'Rx(0) <= c1^2`.
    pub c1: f64,
    /// The claimed bound `x'Rx < c2^2` on `[0, T]` (for a design record: the certified c2).
    pub c2: f64,
    /// The finite horizon T, s.
    pub t: f64,
    /// The disturbance budget, `int_0^T w'w dt <= d^2`.
    pub d: f64,
    /// The state weight R > 0.
    pub r: Matrix4<f64>,
    /// The certificate; `None` for a design published without one (eq 48).
    pub certificate: Option<LyapunovCertificate>,
}

fn fixed<const R: usize, const C: usize>(field: &str, rows: &[Vec<f64>]) -> Result<SMatrix<f64, R, C>> {
    if rows.len() != R || rows.iter().any(|r| r.len() != C) {
        return Err(Error::input(None, field, format!("must be a {R} x {C} matrix")));
    }
    Ok(SMatrix::<f64, R, C>::from_fn(|i, j| rows[i][j]))
}

impl FtbDesign {
    /// The scheduling box of the paper's design as this project reads it: |omega_ax|, |omega_ay|
    /// <= 0.5 rad/s (the 0.5 of the printed weights, eqs 49-52) at theta = 0 (the paper does not
    /// state its design elevation; 0 is the level gimbal, where the printed and derived input
    /// matrices agree).
    pub(crate) fn paper_box() -> SchedulingBox {
        SchedulingBox::fixed_theta(PAPER_OMEGA0, PAPER_OMEGA0, 0.0)
    }

    /// The paper's published design: the gains of eq 48 ([`crate::paper::eq48_gains`]) on the
    /// paper's design model ([`LpvForm::Paper`]) over `FtbDesign::paper_box` with the exact
    /// weights, claiming the settings of sec. 3 (c1 = 1, c2 = 165, T = 13 s, d = 1; the paper prints
    /// no R, taken as the identity). The paper publishes no certificate.
    pub fn paper_eq48() -> Self {
        let model = LpvModel::new(GimbalParams::paper(), LpvForm::Paper);
        let polytope = model.polytope(&Self::paper_box()).expect("the paper's box is valid");
        FtbDesign {
            model,
            polytope,
            scheduling: Scheduling::Exact,
            gains: crate::paper::eq48_gains(),
            c1: PAPER_C1,
            c2: PAPER_C2,
            t: PAPER_T,
            d: PAPER_D,
            r: Matrix4::identity(),
            certificate: None,
        }
    }

    /// The design of a design record: its model, polytope (rebuilt from its settings), rule, gains,
    /// `(c1, T, d, R)`, the certificate's c2 (the certified one; in `min-c2` mode below the
    /// configured ceiling) and the certificate's matrices.
    pub fn from_design(d: &Design) -> Result<FtbDesign> {
        let s = &d.settings;
        let c = &d.certificate;
        let polytope = d.polytope()?;
        let gains = d.gain_matrices();
        if gains.len() != polytope.len() {
            return Err(Error::input(
                None,
                "gains",
                format!("{} gains for a polytope of {} vertices", gains.len(), polytope.len()),
            ));
        }
        Ok(FtbDesign {
            model: s.model(),
            polytope,
            scheduling: s.scheduling,
            gains,
            c1: s.c1,
            c2: c.c2,
            t: s.t,
            d: s.d,
            r: fixed::<4, 4>("settings.R", &s.r)?,
            certificate: Some(LyapunovCertificate {
                alpha: s.alpha,
                q1: fixed::<4, 4>("certificate.Q1", &c.q1)?,
                x: fixed::<4, 4>("certificate.X", &c.x)?,
                q2: fixed::<2, 2>("certificate.Q2", &c.q2)?,
                lambdas: [c.lambda1, c.lambda2, c.lambda3],
            }),
        })
    }

    /// The certificate, or an error saying the design has none.
    pub(crate) fn lyapunov(&self) -> Result<&LyapunovCertificate> {
        self.certificate.as_ref().ok_or_else(|| {
            Error::input(None, "certificate", "the design carries no certificate (Q1, Q2, lambdas) to check")
        })
    }

    /// The blending weights at a point (clamped onto the box first), in vertex order.
    pub(crate) fn weights(&self, pt: &SchedulingPoint) -> Result<crate::lpv::Weights> {
        self.polytope.scheduled_weights(self.scheduling, pt)
    }

    /// `K(p) = sum_j p_j K_j` at a point (clamped onto the box first).
    pub(crate) fn gain(&self, pt: &SchedulingPoint) -> Result<Matrix2x4<f64>> {
        let w = self.weights(pt)?;
        if w.len() != self.gains.len() {
            return Err(Error::Numerical(format!("{} weights for {} gains", w.len(), self.gains.len())));
        }
        Ok(blend_gains(&w, &self.gains))
    }

    /// The design model's `(A(p), B(theta), G(theta))` at a point.
    pub(crate) fn plant(
        &self,
        pt: &SchedulingPoint,
    ) -> Result<(Matrix4<f64>, Matrix4x2<f64>, Matrix4x2<f64>)> {
        Ok((self.model.a(pt)?, self.model.b(pt.theta)?, self.model.g(pt.theta)?))
    }

    /// A copy with every gain multiplied by `factor` (for deliberately broken designs).
    pub fn with_gains_scaled(&self, factor: f64) -> FtbDesign {
        FtbDesign { gains: self.gains.iter().map(|k| k * factor).collect(), ..self.clone() }
    }

    /// A copy that claims another c2 (for deliberately broken designs).
    pub fn with_claimed_c2(&self, c2: f64) -> FtbDesign {
        FtbDesign { c2, ..self.clone() }
    }
}
