//! Deterministic sharding of indexed work (sweep points, verification runs), the shard manifest,
//! fixed float formatting for CSV, parallel evaluation in index order with a progress bar, and the
//! merge of shard outputs into exactly the single-run output.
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
//! index, rows in increasing index order) and `manifest.json` ([`Manifest`]): the tool version,
//! the kind of run (`sweep`, `verify`), a hash of the resolved configuration, the shard id and the
//! total number of rows of every table. Floats are written by [`fmt_f64`] (Rust's shortest
//! round-trip representation, independent of locale and thread), so a row's text depends only on
//! its own computation.
//!
//! [`merge_shards`] reads the manifests of shard directories, refuses mixed kinds, versions,
//! configurations (hash) or shard counts, duplicate and missing shards, and rows that are missing,
//! duplicated or belong to another shard, and returns every table's rows ordered by global index.
//! Written with the single-run header and manifest (`1/1`), the merged CSV is byte for byte the CSV
//! of an unsharded run.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The name of the manifest file in every output directory.
pub(crate) const MANIFEST: &str = "manifest.json";

/// One shard of an indexed list: `index` in `1..=count` (1-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Shard {
    /// Which shard, 1-based.
    pub index: usize,
    /// How many shards in all.
    pub count: usize,
}

/// The largest shard count accepted (more shards than this would be mostly empty for the largest
/// allowed sweep).
pub(crate) const MAX_SHARDS: usize = 100_000;

impl Default for Shard {
    fn default() -> Self {
        Shard::WHOLE
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl std::str::FromStr for Shard {
    type Err = Error;
    fn from_str(s: &str) -> Result<Shard> {
        Shard::parse(s)
    }
}

impl Shard {
    /// The whole list: shard `1/1`.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// A shard, checked: `1 <= index <= count <= MAX_SHARDS`.
    pub fn new(index: usize, count: usize) -> Result<Shard> {
        if count == 0 || count > MAX_SHARDS {
            return Err(Error::input(
                None,
                "--shard",
                format!("the shard count N in I/N must be in 1..={MAX_SHARDS}, got {count}"),
            ));
        }
        if index == 0 || index > count {
            return Err(Error::input(
                None,
                "--shard",
                format!(
                    "shards are numbered 1..=N (1-based): the shard index I in I/N must be in 1..={count}, \
                     got {index}"
                ),
            ));
        }
        Ok(Shard { index, count })
    }

    /// Parses `I/N` (1-based, e.g. `3/8`; spaces around the numbers are allowed).
    pub fn parse(s: &str) -> Result<Shard> {
        let bad = || {
            Error::input(
                None,
                "--shard",
                format!("expected I/N with whole numbers 1 <= I <= N (1-based, e.g. 3/8), got `{s}`"),
            )
        };
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let parse = |t: &str| -> Result<usize> {
            let t = t.trim();
            if t.is_empty() || !t.bytes().all(|b| b.is_ascii_digit()) {
                return Err(bad());
            }
            t.parse::<usize>().map_err(|_| bad())
        };
        Shard::new(parse(i)?, parse(n)?)
    }

    /// Whether global index `g` belongs to this shard: `g mod count == index - 1`.
    pub fn owns(&self, g: usize) -> bool {
        g % self.count == self.index - 1
    }

    /// The global indices of this shard among `0..total`, in increasing order.
    pub fn indices(&self, total: usize) -> Vec<usize> {
        (self.index - 1..total).step_by(self.count).collect()
    }

    /// How many of `0..total` this shard owns.
    pub fn len_of(&self, total: usize) -> usize {
        if total < self.index { 0 } else { (total - self.index) / self.count + 1 }
    }

    /// Whether this is the whole list (`1/1`).
    pub(crate) fn is_whole(&self) -> bool {
        self.count == 1
    }
}

/// Formats a float for CSV and JSON summaries: Rust's shortest representation that reads back to
/// the same `f64` (`{}`), switching to exponent form (`{:e}`, also shortest round-trip) outside
/// `1e-5 <= |x| < 1e16` so that no field gets hundreds of digits. Non-finite values are written
/// `NaN`, `inf`, `-inf`. Independent of locale and thread.
pub fn fmt_f64(x: f64) -> String {
    let mut s = String::new();
    push_f64(&mut s, x);
    s
}

/// Appends [`fmt_f64`] of `x` to `out`.
#[inline]
pub(crate) fn push_f64(out: &mut String, x: f64) {
    crate::float::push(out, x, crate::float::TABLE);
}

/// Reads a float written by [`fmt_f64`].
pub(crate) fn parse_f64(s: &str) -> Option<f64> {
    match s {
        "NaN" => Some(f64::NAN),
        "inf" => Some(f64::INFINITY),
        "-inf" => Some(f64::NEG_INFINITY),
        _ => s.parse().ok(),
    }
}

/// A 64-bit FNV-1a hash, for telling configurations apart (not cryptographic: it detects mistakes,
/// not tampering).
#[derive(Debug, Clone, Copy)]
pub struct Fnv64(u64);

impl Default for Fnv64 {
    fn default() -> Self {
        Fnv64(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv64 {
    /// A fresh hasher.
    pub fn new() -> Self {
        Self::default()
    }

    /// Feeds bytes.
    pub fn update(&mut self, bytes: &[u8]) -> &mut Self {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
        self
    }

    /// Feeds a string followed by a separator byte (so `("ab","c")` and `("a","bc")` differ).
    pub fn field(&mut self, s: &str) -> &mut Self {
        self.update(s.as_bytes()).update(&[0x1f])
    }

    /// The hash as 16 hex digits.
    pub(crate) fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

/// The hash of a canonical configuration text, as written in manifests: `fnv1a64:` and 16 hex
/// digits. The text should be built from the *resolved* configuration with [`fmt_f64`] numbers.
pub(crate) fn config_hash(kind: &str, canonical: &str) -> String {
    let mut h = Fnv64::new();
    h.field(kind).field(env!("CARGO_PKG_VERSION")).field(canonical);
    format!("fnv1a64:{}", h.hex())
}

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
    /// [`config_hash`] of the resolved configuration.
    pub config_hash: String,
    /// Which shard this directory holds (`1/1` for a single run or a merge).
    pub shard: Shard,
    /// The tables, in a fixed order.
    pub tables: Vec<TableInfo>,
    /// Settings for a person (seed, runs, file names, ...); part of the configuration, so equal
    /// for all shards of one run. Keys sorted.
    pub settings: BTreeMap<String, String>,
    /// The checksum of every table file as written in this directory: file name to `sha256:` and
    /// 64 hex digits of the file's bytes (`sha256sum FILE` prints the same digits). [`merge_shards`]
    /// refuses a shard whose table does not match, naming the file.
    pub checksums: BTreeMap<String, String>,
}

/// `sha256:` and the 64 hex digits of the SHA-256 of `bytes`.
pub fn sha256(bytes: &[u8]) -> String {
    use sha2::Digest;
    let digest = sha2::Sha256::digest(bytes);
    let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
    format!("sha256:{hex}")
}

/// This build's tool string.
pub(crate) fn tool_id() -> String {
    format!("gimbal {}", env!("CARGO_PKG_VERSION"))
}

impl Manifest {
    /// A manifest for this build.
    pub fn new(kind: &str, config_hash: String, shard: Shard, tables: Vec<TableInfo>) -> Self {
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
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("a manifest serialises");
        s.push('\n');
        s
    }

    /// Writes `manifest.json` into `dir` atomically.
    pub fn write(&self, dir: &Path) -> Result<()> {
        crate::io::write_atomic(&dir.join(MANIFEST), self.to_json().as_bytes())
    }

    /// Writes the tables (in the manifest's order, under its file names) and then the manifest
    /// with their checksums into `dir` (which must exist).
    pub fn write_with_tables(&mut self, dir: &Path, tables: &[&Table]) -> Result<()> {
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
    pub fn read(dir: &Path) -> Result<Manifest> {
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

/// A CSV table being built: the header and rows in global-index order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Table {
    /// The header line (column names joined by commas, no newline); first column `index`.
    pub header: String,
    /// `(global index, row text without newline)`, increasing indices.
    pub rows: Vec<(usize, String)>,
}

impl Table {
    /// The CSV text: header, then rows, each line ending in `\n`.
    pub(crate) fn to_csv(&self) -> String {
        let mut s = String::with_capacity(
            self.header.len() + 1 + self.rows.iter().map(|r| r.1.len() + 1).sum::<usize>(),
        );
        s.push_str(&self.header);
        s.push('\n');
        for (_, r) in &self.rows {
            s.push_str(r);
            s.push('\n');
        }
        s
    }

    /// Writes the CSV atomically.
    pub fn write(&self, path: &Path) -> Result<()> {
        crate::io::write_atomic(path, self.to_csv().as_bytes())
    }

    /// Reads a CSV written by [`Table::write`]: the first field of every row must be its global
    /// index.
    pub fn read(path: &Path) -> Result<Table> {
        crate::io::note_input(path);
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            action: "cannot read shard table",
            source,
        })?;
        let mut lines = text.lines();
        let header = lines
            .next()
            .ok_or_else(|| Error::Parse { file: path.to_path_buf(), message: "empty CSV file".into() })?
            .to_string();
        if !header.starts_with("index,") && header != "index" {
            return Err(Error::Parse {
                file: path.to_path_buf(),
                message: format!("the first column must be `index`, header is `{header}`"),
            });
        }
        let mut rows = Vec::new();
        for (n, line) in lines.enumerate() {
            let first = line.split(',').next().unwrap_or("");
            let g: usize = first.parse().map_err(|_| Error::Parse {
                file: path.to_path_buf(),
                message: format!("line {}: the index field `{first}` is not a whole number", n + 2),
            })?;
            rows.push((g, line.to_string()));
        }
        Ok(Table { header, rows })
    }

    /// The fields of every row, split at commas (the tables hold no quoted fields).
    pub fn records(&self) -> impl Iterator<Item = (usize, Vec<&str>)> {
        self.rows.iter().map(|(g, r)| (*g, r.split(',').collect()))
    }

    /// The position of a column by name.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.split(',').position(|c| c == name)
    }
}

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

/// Evaluates `f` on every global index of `indices` in parallel (rayon, the current pool) and
/// returns the results in the order of `indices`, whatever the thread count. Shows a progress bar
/// on stderr when stderr is a terminal and `label` is given; prints nothing otherwise.
pub fn par_map_indexed<T, F>(indices: &[usize], label: Option<&str>, f: F) -> Vec<T>
where
    T: Send,
    F: Fn(usize) -> T + Sync + Send,
{
    use rayon::prelude::*;
    let bar = progress_bar(indices.len() as u64, label);
    let out = indices
        .par_iter()
        .map(|&g| {
            let r = f(g);
            if let Some(b) = &bar {
                b.inc(1);
            }
            r
        })
        .collect();
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    out
}

/// A progress bar on stderr if stderr is a terminal (and a label is given), else `None`.
pub(crate) fn progress_bar(len: u64, label: Option<&str>) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    let label = label?;
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(len);
    let style = indicatif::ProgressStyle::with_template(
        "{prefix} [{bar:40}] {pos}/{len} {elapsed_precise} eta {eta}",
    )
    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
    .progress_chars("=> ");
    bar.set_style(style);
    bar.set_prefix(label.to_string());
    Some(bar)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_shards() {
        assert_eq!(Shard::parse("3/8").unwrap(), Shard { index: 3, count: 8 });
        assert_eq!(Shard::parse(" 1 / 1 ").unwrap(), Shard::WHOLE);
        for bad in ["0/4", "5/4", "1/0", "a/b", "1", "1/2/3", "-1/4", "+1/4", "", "1.0/2"] {
            let e = Shard::parse(bad).unwrap_err().to_string();
            assert!(e.contains("--shard"), "{bad}: {e}");
        }
        assert!(Shard::parse("0/4").unwrap_err().to_string().contains("1-based"));
    }

    #[test]
    fn shards_partition_the_indices() {
        for n in 1..7 {
            for total in [0, 1, 5, 13] {
                let mut all: Vec<usize> =
                    (1..=n).flat_map(|i| Shard::new(i, n).unwrap().indices(total)).collect();
                for i in 1..=n {
                    let s = Shard::new(i, n).unwrap();
                    assert_eq!(s.len_of(total), s.indices(total).len());
                    assert!(s.indices(total).iter().all(|&g| s.owns(g)));
                }
                all.sort();
                assert_eq!(all, (0..total).collect::<Vec<_>>());
            }
        }
    }

    #[test]
    fn float_format_round_trips() {
        for x in
            [0.0, -0.0, 1.0, 165.0, 0.1, 1.0 / 3.0, 1e-7, 6.02e23, -2.5e-300, f64::MAX, f64::MIN_POSITIVE]
        {
            let s = fmt_f64(x);
            assert_eq!(parse_f64(&s).unwrap().to_bits(), x.to_bits(), "{x} -> {s}");
            assert!(s.len() < 30, "{s}");
        }
        assert_eq!(fmt_f64(165.0), "165");
        assert_eq!(fmt_f64(0.25), "0.25");
        assert_eq!(fmt_f64(1e-7), "1e-7");
        assert!(parse_f64(&fmt_f64(f64::NAN)).unwrap().is_nan());
    }

    #[test]
    fn hash_separates_fields() {
        assert_ne!(config_hash("a", "bc"), config_hash("ab", "c"));
        assert_eq!(config_hash("sweep", "x"), config_hash("sweep", "x"));
    }

    #[test]
    fn parallel_map_keeps_order() {
        let idx: Vec<usize> = (0..1000).rev().collect();
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let a = one.install(|| par_map_indexed(&idx, None, |g| g * g));
        let b = two.install(|| par_map_indexed(&idx, None, |g| g * g));
        assert_eq!(a, b);
        assert_eq!(a[0], 999 * 999);
    }
}
