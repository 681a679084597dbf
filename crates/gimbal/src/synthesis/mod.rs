//! Finite-time bounded (FTB) state-feedback synthesis for a polytopic LPV model (paper sec. 3,
//! eqs 35-48; ref. \[23\], Amato, Ariola, Dorato 2001).
//!
//! The theorem, its proof sketch and how each LMI maps to this code are in `docs/synthesis.md`.
//!
//! * [`spec`]: the FTB specification and the options (mode, scheduling, gain bound, stability).
//! * `verify`: the independent `f64` check of a certificate.
//! * `spectrum`: closed-loop eigenvalues at the vertices and on a grid of the box.

pub(crate) mod budget;
pub(crate) mod ftb;
pub mod loop_spec;
pub(crate) mod peak;
pub(crate) mod result;
pub(crate) mod sampled;
pub mod scaling;
pub mod solve;
pub mod spec;
pub(crate) mod spectrum;
pub(crate) mod text;
pub(crate) mod verify;

mod design;
mod objective;

pub(crate) use design::check_setup;
pub use design::design;
pub use ftb::{FtbDesign, LyapunovCertificate};
pub use objective::{Synthesis, max_gain_norm, plant_vertices, synthesize, synthesize_polytope};
pub use result::Design;
pub use spec::DesignSetup;
pub use text::design_report;
pub use verify::{PlantVertex, Verification};
