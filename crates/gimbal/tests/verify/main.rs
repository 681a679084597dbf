//! The batch runs: verification of a design (grid and Monte Carlo) and parameter sweeps, single and
//! sharded.

mod paper;
mod shards;
mod sweep_shards;
mod sweep_tradeoff;

#[path = "../common/scratch.rs"]
mod scratch;
pub use scratch::scratch;
