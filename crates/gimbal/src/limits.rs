//! Resource limits: how much of the machine one run may ask for.
//!
//! Sizes an input file can ask for are bounded where they are read, each with its limit named in
//! the error: `config::MAX_INPUT_BYTES` (file size, 16 MiB), `config::sweep::MAX_POINTS` (sweep
//! points, 100,000), `sim::MAX_SINES` (sinusoids of a signal, 64), [`crate::sim::MAX_STEPS`] and
//! `sim::MAX_ROWS` (integration steps and CSV rows of one run; 10,000,000 rows),
//! `MAX_NAME_CHARS` (names), [`MAX_MATRIX_DIM`] (matrix rows and columns), `SAMPLE_RATE_HZ`
//! (controller sample rates).
//! Threads are capped here, at the available parallelism.
//!
//! Products of sizes (grid points from `--grid` and `--theta-grid`, golden vectors from a sample
//! rate and a run's duration, the memory of runs on a small step on every thread) are checked
//! before any work by an [`Estimate`] of each command, against `MAX_MEMORY_BYTES` and the limits
//! here.

use crate::error::{Error, Result};

/// The longest name (a gimbal's, a sweep's) accepted, in characters.
pub(crate) const MAX_NAME_CHARS: usize = 200;

/// The largest matrix dimension an input may give (the design model has 4 states).
pub const MAX_MATRIX_DIM: usize = 16;

/// The controller sample rates accepted, in Hz (a flag's or a file's): from one sample in
/// 1000 s to 10 MHz, beyond which the integration step would shrink below what any run can afford.
pub(crate) const SAMPLE_RATE_HZ: (f64, f64) = (1e-3, 1e7);

/// The longest computation delay of a sampled controller, samples (the closed loop keeps the
/// delayed torques in a fixed array: no allocation per step).
pub(crate) const MAX_DELAY_SAMPLES: u32 = 8;

/// The threads this machine can run at once (1 if the system does not say).
pub fn available_threads() -> usize {
    std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
}

/// The worker threads for a `--threads` request: at least 1 (0 is refused, naming `flag`), at
/// most [`available_threads`]. Returns the count and, when the request was capped, a note saying so
/// for the user.
pub fn cap_threads(flag: &str, requested: usize) -> Result<(usize, Option<String>)> {
    if requested == 0 {
        return Err(Error::input(None, flag, "must be at least 1"));
    }
    let available = available_threads();
    if requested > available {
        Ok((
            available,
            Some(format!(
                "{flag} {requested} capped at {available}, the available parallelism of this machine"
            )),
        ))
    } else {
        Ok((requested, None))
    }
}

/// Refuses a name longer than [`MAX_NAME_CHARS`] characters (the value itself is not echoed).
pub(crate) fn check_name(file: Option<&std::path::Path>, field: &str, name: &str) -> Result<()> {
    let n = name.chars().count();
    if n > MAX_NAME_CHARS {
        return Err(Error::input(
            file,
            field,
            format!("is {n} characters long, more than the limit of {MAX_NAME_CHARS} (MAX_NAME_CHARS)"),
        ));
    }
    Ok(())
}

/// The memory one command may plan to use, bytes: the estimate of every command ([`Estimate`])
/// stays under it, so that its peak (the estimate's allowance for what it does not count, the
/// program itself, allocator slack) stays under 2 GB.
pub(crate) const MAX_MEMORY_BYTES: f64 = 1.5e9;

/// The most grid points of one `gimbal verify` grid check (`--grid` squared times `--theta-grid`):
/// about 10 s of CPU on one core at 5 us a point.
pub(crate) const MAX_GRID_POINTS: f64 = 2e6;

/// The most golden-vector rows of one `gimbal export` (samples of its closed-loop run): 200 MB of
/// vectors.csv.
pub(crate) const MAX_VECTOR_ROWS: f64 = 1e6;

/// One part of a command's resource estimate: how many of something the flags and files ask for,
/// their limit, and the memory each takes.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// What is counted, plural: `grid points`, `golden-vector rows`.
    pub what: String,
    /// The flags or fields whose product it is, with their values: `--grid 1001 x --grid 1001`.
    pub flags: String,
    /// How many.
    pub count: f64,
    /// The most allowed (`f64::INFINITY`: bounded by memory only).
    pub limit: f64,
    /// The name of the limit, for the message (`MAX_GRID_POINTS`).
    pub limit_name: &'static str,
    /// Bytes of memory each takes at the command's peak.
    pub bytes_each: f64,
    /// What fits instead, for the message: `--grid 308 fits`.
    pub fits: String,
}

/// A command's resource estimate, made before any work: every part within its limit, the memory of
/// all together within `MAX_MEMORY_BYTES`. The message of a refusal names the flags whose product
/// is too large and what fits.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Estimate {
    /// The parts.
    pub parts: Vec<Part>,
}

/// `x` rounded up to 3 significant digits (for a bound a person copies: `--dt >= 5.55e-6`).
pub(crate) fn round_up_3(x: f64) -> f64 {
    round_3(x, true)
}

fn round_3(x: f64, up: bool) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return x;
    }
    let e = x.log10().floor() as i32;
    let m = x / 10f64.powi(e - 2);
    let digits = if up { (m * (1.0 - 1e-12)).ceil() } else { (m * (1.0 + 1e-12)).floor() };
    // through text, so that the result is the double nearest the 3-digit decimal
    format!("{digits}e{}", e - 2).parse().unwrap_or(x)
}

/// A byte count for a person, 3 significant digits: `1.2 GB`, `3.2e6 GB`.
pub(crate) fn bytes_text(b: f64) -> String {
    let (v, unit) = if b >= 1e9 {
        (b / 1e9, "GB")
    } else if b >= 1e6 {
        (b / 1e6, "MB")
    } else {
        (b / 1e3, "kB")
    };
    format!("{} {unit}", crate::float::fmt_f64(round_up_3(v)))
}

fn count_text(n: f64) -> String {
    if n < 1e7 { format!("{n:.0}") } else { format!("{:e}", round_up_3(n)) }
}

impl Estimate {
    /// An empty estimate.
    pub(crate) fn new() -> Self {
        Self::default()
    }

    /// Adds a part.
    pub(crate) fn part(
        mut self,
        what: impl Into<String>,
        flags: impl Into<String>,
        count: f64,
        (limit, limit_name): (f64, &'static str),
        bytes_each: f64,
        fits: impl Into<String>,
    ) -> Self {
        self.parts.push(Part {
            what: what.into(),
            flags: flags.into(),
            count,
            limit,
            limit_name,
            bytes_each,
            fits: fits.into(),
        });
        self
    }

    /// The memory of every part together, bytes.
    pub(crate) fn bytes(&self) -> f64 {
        self.parts.iter().map(|p| p.count * p.bytes_each).sum()
    }

    /// Refuses a part over its limit, then a total over `MAX_MEMORY_BYTES` (naming the largest
    /// part's flags).
    pub fn check(&self) -> Result<()> {
        for p in &self.parts {
            if p.count.is_nan() || p.count > p.limit {
                return Err(Error::input(
                    None,
                    p.flags.clone(),
                    format!(
                        "together they ask for {} {}, more than the limit of {} ({}); {}",
                        count_text(p.count),
                        p.what,
                        count_text(p.limit),
                        p.limit_name,
                        p.fits
                    ),
                ));
            }
        }
        let total = self.bytes();
        if total.is_nan() || total > MAX_MEMORY_BYTES {
            let big = self
                .parts
                .iter()
                .max_by(|a, b| (a.count * a.bytes_each).total_cmp(&(b.count * b.bytes_each)))
                .expect("a total above zero has a part");
            let each: Vec<String> = self
                .parts
                .iter()
                .filter(|p| p.count * p.bytes_each >= 1e6)
                .map(|p| {
                    format!("{} {} ({})", count_text(p.count), p.what, bytes_text(p.count * p.bytes_each))
                })
                .collect();
            return Err(Error::input(
                None,
                big.flags.clone(),
                format!(
                    "the run would need about {} of memory ({}), more than the limit of {} (MAX_MEMORY_BYTES); {}",
                    bytes_text(total),
                    each.join(", "),
                    bytes_text(MAX_MEMORY_BYTES),
                    big.fits
                ),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threads_are_capped_and_zero_refused() {
        assert!(cap_threads("--threads", 0).is_err());
        assert_eq!(cap_threads("--threads", 1).unwrap(), (1, None));
        let (n, note) = cap_threads("--threads", 100_000).unwrap();
        assert_eq!(n, available_threads());
        assert!(note.unwrap().contains("capped at"));
    }
}
