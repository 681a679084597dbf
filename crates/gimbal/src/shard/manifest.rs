//! `manifest.json`: what every output directory of a shardable run carries.

use super::hash::sha256;
use super::split::Shard;
use super::table::Table;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// The name of the manifest file in every output directory.
pub(crate) const MANIFEST: &str = "manifest.json";
/// One CSV table of a run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableInfo {
    /// File name inside the output directory, e.g. `points.csv`.
    pub file: String,
    /// Number of rows of the whole (unsharded) table: global indices `0..total`.
    pub total: usize,
}

/// What every output directory of a shardable run carries in `manifest.json`.
///
/// Deterministic (no timestamps, durations, host names, thread counts), so the manifest of a merge
/// equals the manifest of the single run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// `gimbal` and its version, e.g. `gimbal 0.1.0`.
    pub tool: String,
    /// The kind of run: `sweep` or `verify`.
    pub kind: String,
    /// `config_hash` of the resolved configuration.
    pub config_hash: String,
    /// Which shard this directory holds (`1/1` for a single run or a merge).
    pub shard: Shard,
    /// The tables, in a fixed order.
    pub tables: Vec<TableInfo>,
    /// Settings for a person (seed, runs, file names, ...); part of the configuration, so equal
    /// for all shards of one run. Keys sorted.
    pub settings: BTreeMap<String, String>,
    /// The checksum of every table file as written in this directory: file name to `sha256:` and
    /// 64 hex digits of the file's bytes (`sha256sum FILE` prints the same digits). [`merge_shards`](super::merge_shards)
    /// refuses a shard whose table does not match, naming the file.
    pub checksums: BTreeMap<String, String>,
}

/// This build's tool string.
pub(crate) fn tool_id() -> String {
    format!("gimbal {}", env!("CARGO_PKG_VERSION"))
}

impl Manifest {
    /// A manifest for this build.
    pub(crate) fn new(kind: &str, config_hash: String, shard: Shard, tables: Vec<TableInfo>) -> Self {
        Manifest {
            tool: tool_id(),
            kind: kind.into(),
            config_hash,
            shard,
            tables,
            settings: BTreeMap::new(),
            checksums: BTreeMap::new(),
        }
    }

    /// Pretty JSON with a trailing newline.
    pub(crate) fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("a manifest serialises");
        s.push('\n');
        s
    }

    /// Writes `manifest.json` into `dir` atomically.
    pub(crate) fn write(&self, dir: &Path) -> Result<()> {
        crate::io::write_atomic(&dir.join(MANIFEST), self.to_json().as_bytes())
    }

    /// Writes the tables (in the manifest's order, under its file names) and then the manifest
    /// with their checksums into `dir` (which must exist).
    pub(crate) fn write_with_tables(&mut self, dir: &Path, tables: &[&Table]) -> Result<()> {
        assert_eq!(tables.len(), self.tables.len(), "one table per TableInfo");
        self.checksums.clear();
        for (info, t) in self.tables.iter().zip(tables) {
            let csv = t.to_csv();
            crate::io::write_atomic(&dir.join(&info.file), csv.as_bytes())?;
            self.checksums.insert(info.file.clone(), sha256(csv.as_bytes()));
        }
        self.write(dir)
    }

    /// Reads `dir/manifest.json`.
    pub(crate) fn read(dir: &Path) -> Result<Manifest> {
        let path = dir.join(MANIFEST);
        crate::io::note_input(&path);
        let text = std::fs::read_to_string(&path).map_err(|source| Error::Io {
            path: path.clone(),
            action: "cannot read shard manifest (is this a sweep or verify output directory?)",
            source,
        })?;
        serde_json::from_str(&text)
            .map_err(|e| Error::Parse { file: path, message: format!("not a gimbal manifest: {e}") })
    }
}
