//! The plant: the nonlinear model against first principles (energy, inertial frames), the paper's
//! equations and errata, and the LPV design model.

mod support;

mod energy;
mod errata;
mod inertial;
mod lpv;
mod paper;
