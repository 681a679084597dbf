//! The CSV tables of shardable runs: first column `index`, rows in global-index order.

use crate::error::{Error, Result};
use std::path::Path;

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
    pub(crate) fn read(path: &Path) -> Result<Table> {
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
