//! Verification of a finite-time-boundedness design beyond the vertices and beyond one simulation:
//! seeded Monte-Carlo building blocks (random streams, disturbances of a given energy, initial
//! states on the ellipsoid), a dense grid check of the design's LMIs, and Monte-Carlo runs on the
//! nonlinear plant. See `docs/sweep-verify.md`.

pub(crate) mod disturbance;
pub mod grid;
pub mod monte_carlo;
pub(crate) mod plots;
pub mod run;
pub(crate) mod summary;

pub use disturbance::{DisturbanceKind, DisturbanceSettings, FrozenLoop, InitialSet, SampledDisturbance};
pub use monte_carlo::{McSettings, PlantSet, Prepared, RunResult};
pub use run::{VerifyOutput, VerifySettings, estimate, run_verify};
pub use summary::Summary;

use crate::lpv::{LpvForm, LpvModel, Scheduling, SchedulingBox};
use crate::model::GimbalParams;
use crate::synthesis::{FtbDesign, LyapunovCertificate};
use nalgebra::{Matrix2, Matrix4};

/// A quick verification target: the paper's published gains (eq 48) on the paper's box at theta =
/// 20 deg, claiming c1 = 1, c2 = 165, d = 1, R = I over `t` s, with a plain stand-in certificate
/// (X = Q1 = I/2, Q2 = I, alpha = 0.2) that proves nothing. It exercises the verification,
/// sharding and merging machinery in tests and examples without a solve.
pub fn eq48_plain_target(t: f64) -> FtbDesign {
    let model = LpvModel::new(GimbalParams::paper(), LpvForm::Paper);
    let polytope =
        model.polytope(&SchedulingBox::fixed_theta(0.5, 0.5, 20f64.to_radians())).expect("a valid box");
    FtbDesign {
        model,
        polytope,
        gains: crate::paper::eq48_gains(),
        scheduling: Scheduling::Exact,
        c1: 1.0,
        c2: 165.0,
        t,
        d: 1.0,
        r: Matrix4::identity(),
        certificate: Some(LyapunovCertificate {
            alpha: 0.2,
            q1: Matrix4::identity() * 0.5,
            x: Matrix4::identity() * 0.5,
            q2: Matrix2::identity(),
            lambdas: [0.1, 0.1, 2.0],
        }),
    }
}
