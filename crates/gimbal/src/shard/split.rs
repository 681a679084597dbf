//! Which global indices a shard owns: `--shard I/N`, 1-based, `g mod N == I - 1`.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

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
                "shard",
                format!("the shard count N in I/N must be in 1..={MAX_SHARDS}, got {count}"),
            ));
        }
        if index == 0 || index > count {
            return Err(Error::input(
                None,
                "shard",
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
                "shard",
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
    pub(crate) fn indices(&self, total: usize) -> Vec<usize> {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_shards() {
        assert_eq!(Shard::parse("3/8").unwrap(), Shard { index: 3, count: 8 });
        assert_eq!(Shard::parse(" 1 / 1 ").unwrap(), Shard::WHOLE);
        for bad in ["0/4", "5/4", "1/0", "a/b", "1", "1/2/3", "-1/4", "+1/4", "", "1.0/2"] {
            let e = Shard::parse(bad).unwrap_err().to_string();
            assert!(e.contains("field `shard`"), "{bad}: {e}");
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
}
