//! The merge of shard outputs into exactly the single-run output.

use super::hash::sha256;
use super::manifest::{MANIFEST, Manifest, tool_id};
use super::split::Shard;
use super::table::Table;
use crate::error::{Error, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The result of [`merge_shards`]: the single-run manifest and every table, rows ordered by
/// global index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Merged {
    /// The manifest of the equivalent single run (shard `1/1`).
    pub manifest: Manifest,
    /// The tables, in the manifest's order.
    pub tables: Vec<Table>,
}

impl Merged {
    /// Writes the tables and the manifest (with the merged tables' checksums) into `dir` (which
    /// must exist).
    pub fn write(&self, dir: &Path) -> Result<()> {
        let tables: Vec<&Table> = self.tables.iter().collect();
        self.manifest.clone().write_with_tables(dir, &tables)
    }
}

fn merge_error(msg: String) -> Error {
    Error::input(None, "merge", msg)
}

/// Merges the outputs of shard directories into the single-run tables.
///
/// Every directory must hold a manifest of the same kind, tool version, configuration hash, shard
/// count and tables, every shard `1..=N` exactly once, and in every table exactly the rows of its
/// shard (`g mod N == I - 1`), with the same header. Any departure is an error that names the
/// directories and the shards or indices involved. A single `1/1` directory merges to itself.
pub fn merge_shards(dirs: &[PathBuf]) -> Result<Merged> {
    if dirs.is_empty() {
        return Err(merge_error("no shard directories given".into()));
    }
    let manifests: Vec<Manifest> = dirs.iter().map(|d| Manifest::read(d)).collect::<Result<_>>()?;
    let first = &manifests[0];
    let d0 = dirs[0].display();
    for (m, d) in manifests.iter().zip(dirs).skip(1) {
        let d = d.display();
        let same = |what: &str, a: &str, b: &str| -> Result<()> {
            if a == b {
                Ok(())
            } else {
                Err(merge_error(format!("{d} and {d0} are not shards of one run: {what} `{b}` vs `{a}`")))
            }
        };
        same("kind", &first.kind, &m.kind)?;
        same("tool", &first.tool, &m.tool)?;
        same(
            "configuration hash (different configuration, design, seed or run count)",
            &first.config_hash,
            &m.config_hash,
        )?;
        same("shard count", &first.shard.count.to_string(), &m.shard.count.to_string())?;
        if m.tables != first.tables || m.settings != first.settings {
            return Err(merge_error(format!(
                "{d} and {d0} are not shards of one run: their tables or settings differ"
            )));
        }
    }
    if first.tool != tool_id() {
        return Err(merge_error(format!(
            "the shards were written by `{}`, this is `{}`: merge with the same version",
            first.tool,
            tool_id()
        )));
    }
    let n = first.shard.count;
    let mut by_shard: BTreeMap<usize, usize> = BTreeMap::new();
    for (k, m) in manifests.iter().enumerate() {
        if let Some(prev) = by_shard.insert(m.shard.index, k) {
            return Err(merge_error(format!(
                "duplicate shard {}: both {} and {}",
                m.shard,
                dirs[prev].display(),
                dirs[k].display()
            )));
        }
    }
    let missing: Vec<String> =
        (1..=n).filter(|i| !by_shard.contains_key(i)).map(|i| format!("{i}/{n}")).collect();
    if !missing.is_empty() {
        return Err(merge_error(format!(
            "missing shard{} {} of {n} (got {} director{})",
            if missing.len() > 1 { "s" } else { "" },
            missing.join(", "),
            dirs.len(),
            if dirs.len() > 1 { "ies" } else { "y" }
        )));
    }

    let mut tables = Vec::with_capacity(first.tables.len());
    for info in &first.tables {
        let mut header: Option<String> = None;
        let mut rows: Vec<(usize, String)> = Vec::with_capacity(info.total);
        for (&i, &k) in &by_shard {
            let shard = manifests[k].shard;
            let path = dirs[k].join(&info.file);
            let t = Table::read(&path)?;
            match &header {
                None => header = Some(t.header.clone()),
                Some(h) if *h != t.header => {
                    return Err(merge_error(format!(
                        "{}: header differs from shard 1's (`{}` vs `{h}`)",
                        path.display(),
                        t.header
                    )));
                }
                Some(_) => {}
            }
            let expected = shard.indices(info.total);
            let got: Vec<usize> = t.rows.iter().map(|r| r.0).collect();
            if got != expected {
                return Err(merge_error(format!(
                    "{}: shard {i}/{n} must hold the rows {} of {} (g mod {n} == {}); {}",
                    path.display(),
                    expected.len(),
                    info.total,
                    i - 1,
                    describe_row_mismatch(&expected, &got)
                )));
            }
            let Some(expected_sum) = manifests[k].checksums.get(&info.file) else {
                return Err(merge_error(format!(
                    "{}: the manifest has no checksum for {}",
                    dirs[k].join(MANIFEST).display(),
                    info.file
                )));
            };
            let bytes = std::fs::read(&path).map_err(|source| Error::Io {
                path: path.clone(),
                action: "cannot read shard table",
                source,
            })?;
            let got_sum = sha256(&bytes);
            if got_sum != *expected_sum {
                return Err(merge_error(format!(
                    "{}: the file does not match the checksum in its manifest ({} expected, {got_sum} \
                     found): edited or damaged after shard {i}/{n} wrote it; rerun that shard",
                    path.display(),
                    crate::error::cut(expected_sum, 80),
                )));
            }
            rows.extend(t.rows);
        }
        rows.sort_by_key(|r| r.0);
        tables.push(Table { header: header.unwrap_or_default(), rows });
    }
    let mut manifest = first.clone();
    manifest.shard = Shard::WHOLE;
    Ok(Merged { manifest, tables })
}

fn describe_row_mismatch(expected: &[usize], got: &[usize]) -> String {
    use std::collections::BTreeSet;
    let e: BTreeSet<_> = expected.iter().collect();
    let mut seen = BTreeSet::new();
    let mut dup = Vec::new();
    for g in got {
        if !seen.insert(g) {
            dup.push(*g);
        }
    }
    let missing: Vec<_> = e.difference(&seen).map(|g| **g).collect();
    let foreign: Vec<_> = seen.difference(&e).map(|g| **g).collect();
    let list = |v: &[usize]| {
        let mut s: Vec<String> = v.iter().take(8).map(|g| g.to_string()).collect();
        if v.len() > 8 {
            s.push(format!("... ({} in all)", v.len()));
        }
        s.join(", ")
    };
    let mut parts = Vec::new();
    if !missing.is_empty() {
        parts.push(format!("missing rows {}", list(&missing)));
    }
    if !dup.is_empty() {
        parts.push(format!("duplicated rows {}", list(&dup)));
    }
    if !foreign.is_empty() {
        parts.push(format!("rows of other shards or out of range {}", list(&foreign)));
    }
    if parts.is_empty() {
        parts.push("rows out of order".into());
    }
    parts.join("; ")
}
