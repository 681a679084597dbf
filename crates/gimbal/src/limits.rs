//! Resource limits: how much of the machine one run may ask for.
//!
//! Sizes an input file can ask for are bounded where they are read, each with its limit named in
//! the error: `config::MAX_INPUT_BYTES` (file size, 16 MiB), `config::sweep::MAX_POINTS` (sweep
//! points, 100,000), `sim::MAX_SINES` (sinusoids of a signal, 64), [`crate::sim::MAX_STEPS`] and
//! `sim::MAX_ROWS` (integration steps and CSV rows of one run; 10,000,000 rows),
//! [`MAX_NAME_CHARS`] (names), [`MAX_MATRIX_DIM`] (matrix rows and columns), [`SAMPLE_RATE_HZ`]
//! (controller sample rates).
//! Threads are capped here, at the available parallelism.

use crate::error::{Error, Result};

/// The longest name (a gimbal's, a sweep's) accepted, in characters.
pub const MAX_NAME_CHARS: usize = 200;

/// The largest matrix dimension an input may give (the design model has 4 states).
pub const MAX_MATRIX_DIM: usize = 16;

/// The controller sample rates accepted, in Hz (a flag's or a file's): from one sample in
/// 1000 s to 10 MHz, beyond which the integration step would shrink below what any run can afford.
pub const SAMPLE_RATE_HZ: (f64, f64) = (1e-3, 1e7);

/// The longest computation delay of a sampled controller, samples (the closed loop keeps the
/// delayed torques in a fixed array: no allocation per step).
pub const MAX_DELAY_SAMPLES: u32 = 8;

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
pub fn check_name(file: Option<&std::path::Path>, field: &str, name: &str) -> Result<()> {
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
