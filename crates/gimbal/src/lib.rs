//! # gimbal: line-of-sight stabilization controllers for two-axis gimbals
//!
//! Design, verify and run the controllers of a pitch/yaw gimbal on a moving base, after Chen,
//! Chu, Sun, Guo and Zhang, *Two-axis gimbal platform controller design in finite time
//! application occasions: LMI approach*: the nonlinear gimbal, its polytopic LPV design model, a
//! finite-time-bounded (FTB) gain-scheduled state feedback from LMIs (solved by Clarabel and
//! **certified by an independent re-check of every condition**), and closed-loop runs measured
//! against the design's own FTB claim.
//!
//! ```
//! use gimbal::{Channel, DesignSetup, FtbDesign, GimbalParams, LpvForm, LpvModel};
//! use gimbal::{ScheduledStateFeedback, SchedulingBox, Timing, paper_experiment, run_experiment};
//!
//! // The paper's gimbal (Table 1) and its LPV model over |omega_ax|, |omega_ay| <= 0.5 rad/s at 20 deg.
//! let bounds = SchedulingBox::fixed_theta(0.5, 0.5, 20f64.to_radians());
//! let polytope = LpvModel::new(GimbalParams::paper(), LpvForm::Paper).polytope(&bounds)?;
//! assert_eq!(polytope.len(), 4);
//! // The FTB design of the LMIs (39)-(45): c1 = 1, c2 = 165, T = 13 s, d = 1, R = I.
//! let record = gimbal::synthesis::design(&DesignSetup { bounds, ..DesignSetup::paper() })?;
//! let design = FtbDesign::from_design(&record)?;
//! let ftb = ScheduledStateFeedback::from_design("ftb", &design)?;
//! // The paper's pitch experiment (2 s of it), judged against the design's own claim.
//! let mut exp = paper_experiment(Channel::Pitch);
//! exp.scenario.timing = Timing::new(2.0, 1e-4, 10)?;
//! exp.certificate = Some(design);
//! let m = run_experiment(&exp, &ftb)?.metrics;
//! let f = m.ftb.as_ref().expect("measured against the design");
//! println!("pitch IAE {:.4} rad, max x'Rx {:.3} against c2^2 = {}", m.pitch.iae, f.max_xrx, f.c2_sq);
//! assert!(f.max_xrx < f.c2_sq);
//! # Ok::<(), gimbal::Error>(())
//! ```
//!
//! The modules follow the pipeline, data flowing one way (`docs/architecture.md`):
//!
//! * [`model`]: the full nonlinear gimbal on a moving base ([`Gimbal`], [`GimbalParams`]);
//! * [`lpv`]: the polytopic design model ([`LpvModel`], [`Polytope`], [`SchedulingBox`]) and the
//!   scheduling rule ([`Scheduling`]);
//! * [`synthesis`]: what is asked ([`FtbSpec`], [`DesignSetup`]), the LMIs, their independent
//!   check, and the design ([`FtbDesign`]; [`Design`] is its record, the design JSON);
//! * [`control`]: controllers ([`Pi`], [`ScheduledStateFeedback`]), commands and hardware;
//! * [`sim`]: open- and closed-loop simulation ([`simulate`], [`run_experiment`]);
//! * [`metrics`]: the error integrals of eq 56 and the FTB quantities ([`Metrics`]);
//!
//! Around them: [`paper`] (the paper's published data and equations), [`config`] (files to
//! domain types: the edge, imported by no pipeline module), and the leaves [`error`], [`check`],
//! [`limits`], [`io`], [`float`], [`format`](mod@format), [`progress`] and [`rng`].
//!
//! On top, the applications (cargo feature `apps`, on by default; without it the crate is the
//! core and the designer's engine, as `crates/gimbal-wasm` builds it, with neither rayon, plotters
//! nor indicatif):
//!
//! * [`verify`]: grid and Monte-Carlo checks of a design;
//! * [`sweep`]: sweeps over design settings;
//! * `study`: a user's gimbal, experiments and controllers, run and analysed, with its report
//!   and `study::StudySummary`;
//! * [`reproduce`]: the paper's sec. 4 as one study;
//! * [`export`]: a design as C99 and `no_std` Rust code with golden vectors;
//! * [`shard`]: batch work split, merged and hashed;
//! * [`report`]: HTML notes and SVG figures; [`quicklook`]: the figure of one run.
//!
//! [`designer`] (the browser designer's engine, one JSON request in and one out) is in the core.
//! Controllers are built from one specification, [`control::ControllerSpec`] (every kind in
//! [`control::KINDS`]).
//!
//! SI units throughout (rad, rad/s, N m, kg m^2, s); configuration files accept degrees where
//! their field names say so (`*_deg`, `*_deg_s`).

#![warn(missing_docs)]
// Without the applications (the WebAssembly build), the parts of the core that only they use are
// unused: crate-private, they would warn.
#![cfg_attr(not(feature = "apps"), allow(dead_code, unused_imports))]

pub mod check;
pub mod config;
pub mod control;
pub mod designer;
pub mod error;
#[cfg(feature = "apps")]
pub mod export;
pub mod float;
pub mod format;
pub mod io;
pub mod limits;
pub mod lpv;
pub mod metrics;
pub mod model;
pub mod paper;
pub mod progress;
#[cfg(feature = "apps")]
pub mod quicklook;
#[cfg(feature = "apps")]
pub mod report;
#[cfg(feature = "apps")]
pub mod reproduce;
pub mod rng;
#[cfg(feature = "apps")]
pub mod shard;
pub mod sim;
#[cfg(feature = "apps")]
pub(crate) mod study;
#[cfg(feature = "apps")]
pub mod sweep;
pub mod synthesis;
pub mod tune;
#[cfg(feature = "apps")]
pub mod verify;

pub use control::{Channel, Pi, ScheduledStateFeedback};
pub use error::{Error, Result};
pub use lpv::{LpvForm, LpvModel, Polytope, Scheduling, SchedulingBox, SchedulingPoint};
pub use metrics::Metrics;
pub use model::{Effects, Gimbal, GimbalParams, JointState};
pub use sim::{Experiment, Scenario, Timing, paper_experiment, run_experiment, simulate};
pub use synthesis::spec::{DesignSetup, FtbSpec};
pub use synthesis::{Design, FtbDesign};
