//! Design-space sweeps: synthesis, certificate and closed-loop figures over a grid or a list of
//! design settings. See `docs/sweep-verify.md`.

pub(crate) mod figures;
pub mod run;
pub mod summary;

pub use run::{SweepOutput, run_sweep};
pub use summary::SweepSummary;
