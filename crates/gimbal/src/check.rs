//! Validation helpers shared by every input, in files or from Rust. Each returns an
//! [`Error::Input`] naming the field, the value and the rule. A leaf: it depends on [`crate::error`]
//! only, so every module can use it.

use crate::error::{Error, Result};
use nalgebra::DMatrix;
use std::path::Path;

/// A number for a message: shortest round-trip text, exponent form outside 1e-5..1e16 (so that
/// 1e308 is not printed with 300 digits).
fn num(v: f64) -> String {
    crate::float::fmt_f64(v)
}

/// The value must be a finite number.
pub fn finite(file: Option<&Path>, field: &str, v: f64) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::input(file, field, format!("must be a finite number, got {}", num(v))))
    }
}

/// The value must be finite and > 0.
pub fn positive(file: Option<&Path>, field: &str, v: f64) -> Result<f64> {
    finite(file, field, v)?;
    if v > 0.0 { Ok(v) } else { Err(Error::input(file, field, format!("must be > 0, got {}", num(v)))) }
}

/// The value must be finite and >= 0.
pub(crate) fn non_negative(file: Option<&Path>, field: &str, v: f64) -> Result<f64> {
    finite(file, field, v)?;
    if v >= 0.0 { Ok(v) } else { Err(Error::input(file, field, format!("must be >= 0, got {}", num(v)))) }
}

/// Every entry must be finite; the error names the entry, `field[i]`.
pub fn finite_vec(file: Option<&Path>, field: &str, v: &[f64]) -> Result<()> {
    for (i, &x) in v.iter().enumerate() {
        finite(file, &format!("{field}[{i}]"), x)?;
    }
    Ok(())
}

/// The value must be finite and in the closed range `[lo, hi]`.
pub fn in_range(file: Option<&Path>, field: &str, v: f64, lo: f64, hi: f64) -> Result<f64> {
    finite(file, field, v)?;
    if (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(Error::input(file, field, format!("must be in [{}, {}], got {}", num(lo), num(hi), num(v))))
    }
}

/// The list must have at most `max` entries.
pub fn at_most_len<T>(file: Option<&Path>, field: &str, v: &[T], max: usize) -> Result<()> {
    if v.len() <= max {
        Ok(())
    } else {
        Err(Error::input(file, field, format!("has {} entries, at most {max} are allowed", v.len())))
    }
}

/// The matrix must be square, finite, symmetric (to a relative 1e-9) and positive definite;
/// the error names the offending entry or the smallest eigenvalue.
pub fn symmetric_positive_definite(file: Option<&Path>, field: &str, m: &DMatrix<f64>) -> Result<()> {
    let (r, c) = m.shape();
    if r != c || r == 0 {
        return Err(Error::input(file, field, format!("must be a non-empty square matrix, got {r} x {c}")));
    }
    for i in 0..r {
        for j in 0..c {
            finite(file, &format!("{field}[{i}][{j}]"), m[(i, j)])?;
        }
    }
    let scale = m.amax().max(f64::MIN_POSITIVE);
    for i in 0..r {
        for j in (i + 1)..c {
            let (a, b) = (m[(i, j)], m[(j, i)]);
            if (a - b).abs() > 1e-9 * scale {
                return Err(Error::input(
                    file,
                    field,
                    format!("must be symmetric: {field}[{i}][{j}] = {a} but {field}[{j}][{i}] = {b}"),
                ));
            }
        }
    }
    let sym = (m + m.transpose()) * 0.5;
    let eig = sym.symmetric_eigenvalues();
    let min = eig.min();
    // An eigenvalue this small relative to the largest is zero to rounding.
    let max = eig.amax();
    if min.is_nan() || min <= 1e-12 * max {
        return Err(Error::input(
            file,
            field,
            format!(
                "must be positive definite: its smallest eigenvalue is {min:.6e} (largest {max:.6e}); \
                 every eigenvalue must be > 0"
            ),
        ));
    }
    Ok(())
}

/// The closest of `candidates` to a mistyped `word`, if one is close enough to be a likely typo
/// (case, `-` for `_`, a letter or two wrong, missing or doubled).
pub(crate) fn closest<'a>(word: &str, candidates: &[&'a str]) -> Option<&'a str> {
    let norm = |s: &str| s.to_lowercase().replace('-', "_");
    let w = norm(word);
    let mut best: Option<(f64, usize, &'a str)> = None;
    for &c in candidates {
        let n = norm(c);
        if n == w {
            return Some(c);
        }
        let jw = strsim::jaro_winkler(&w, &n);
        let lev = strsim::damerau_levenshtein(&w, &n);
        // Short names score low on Jaro-Winkler for a single slip, so accept one edit for them.
        let close = jw >= 0.8 || (lev <= 1 && n.chars().count() >= 2);
        if !close {
            continue;
        }
        let better = match best {
            None => true,
            Some((bjw, blev, _)) => jw > bjw || (jw == bjw && lev < blev),
        };
        if better {
            best = Some((jw, lev, c));
        }
    }
    best.map(|(_, _, c)| c)
}
