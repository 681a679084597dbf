//! Batch work split into shards and put back together: deterministic sharding of indexed work
//! (sweep points, verification runs), the shard manifest, the CSV tables, configuration and file
//! hashes, parallel evaluation in index order, and the merge of shard outputs into exactly the
//! single-run output. One concept a file:
//!
//! * `split`: [`Shard`], which global indices a shard owns;
//! * `table`: `Table`, a CSV table in global-index order;
//! * `manifest`: `Manifest` and `TableInfo`, `manifest.json`;
//! * `hash`: `config_hash`, `Fnv64` and `sha256`;
//! * `merge`: [`merge_shards`] and [`Merged`];
//! * `par`: [`par_map_indexed`], the parallel map (rayon) with a progress bar.
//!
//! # Shards
//!
//! `--shard I/N` is **1-based**: `I` in `1..=N` (Slurm's `--array=1-N` and GNU parallel's
//! `{1..N}` give it directly). Shard `I/N` owns the global indices `g` with `g mod N == I - 1`:
//! a stable split that needs nothing but the index, interleaves cheap and expensive points, and
//! never depends on the thread count. Without `--shard` a run is shard `1/1`.
//!
//! # Outputs and merge
//!
//! A run writes into its output directory one or more CSV tables (first column `index`, the global
//! index, rows in increasing index order) and `manifest.json` (`Manifest`): the tool version,
//! the kind of run (`sweep`, `verify`), a hash of the resolved configuration, the shard id and the
//! total number of rows of every table. Floats are written by `crate::float::fmt_f64` (Rust's shortest
//! round-trip representation, independent of locale and thread), so a row's text depends only on
//! its own computation.
//!
//! [`merge_shards`] reads the manifests of shard directories, refuses mixed kinds, versions,
//! configurations (hash) or shard counts, duplicate and missing shards, and rows that are missing,
//! duplicated or belong to another shard, and returns every table's rows ordered by global index.
//! Written with the single-run header and manifest (`1/1`), the merged CSV is byte for byte the CSV
//! of an unsharded run.

mod hash;
mod manifest;
mod merge;
mod par;
mod split;
mod table;

pub(crate) use hash::config_hash;
pub(crate) use manifest::MANIFEST;
pub(crate) use manifest::{Manifest, TableInfo};
pub use merge::{Merged, merge_shards};
pub use par::par_map_indexed;
pub use split::Shard;
pub(crate) use table::Table;
