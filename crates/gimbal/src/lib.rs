//! gimbal: design and verification of line-of-sight stabilization controllers for two-axis gimbals.
//!
//! The modules follow the pipeline, data flowing one way:
//! [`model`] (nonlinear gimbal dynamics) -> [`lpv`] (polytopic design model) -> synthesis ->
//! control -> sim -> metrics -> report. SI units throughout (rad, rad/s, N m, kg m^2, s);
//! configuration files accept degrees where their field names say so (`*_deg`, `*_deg_s`).

pub mod check;
pub mod config;
pub mod control;
pub mod error;
pub mod format;
pub mod io;
pub mod lpv;
pub mod metrics;
pub mod model;
pub mod paper;
pub mod report;
pub mod reproduce;
pub mod rng;
pub mod shard;
pub mod sim;
pub mod sweep;
pub mod synthesis;
pub mod verify;
