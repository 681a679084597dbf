//! Progress bars for long runs: on stderr, only when stderr is a terminal (indicatif).
//!
//! Batch jobs (verify, sweep, reproduce) pass a label to their parallel map. A single long loop
//! (a simulation's steps, a min-c2 search's solves) shows a bar only inside [`on_this_thread`]:
//! the command line turns it on around its one library call, and loops run from a batch job's
//! worker threads (a sweep's experiments and searches) stay quiet.

use std::cell::Cell;
use std::sync::atomic::{AtomicBool, Ordering};

/// The bar: indicatif's with the applications (feature `apps`), else one that is never shown.
#[cfg(feature = "apps")]
pub(crate) type ProgressBar = indicatif::ProgressBar;

/// Without the applications (feature `apps`) no bar is ever made: this type has no value.
#[cfg(not(feature = "apps"))]
pub(crate) enum ProgressBar {}

#[cfg(not(feature = "apps"))]
impl ProgressBar {
    pub(crate) fn inc(&self, _: u64) {}
    pub(crate) fn set_position(&self, _: u64) {}
    pub(crate) fn finish_and_clear(&self) {}
}

/// No terminal bars without the applications' indicatif.
#[cfg(not(feature = "apps"))]
pub(crate) fn bar(_len: u64, _label: Option<&str>) -> Option<ProgressBar> {
    None
}

/// A progress bar on stderr if stderr is a terminal (and a label is given), else `None`.
#[cfg(feature = "apps")]
pub(crate) fn bar(len: u64, label: Option<&str>) -> Option<indicatif::ProgressBar> {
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

thread_local! {
    static ON: Cell<bool> = const { Cell::new(false) };
}

/// Runs `f` with the progress bars of long loops on for what it runs on the calling thread.
pub fn on_this_thread<T>(f: impl FnOnce() -> T) -> T {
    struct Reset(bool);
    impl Drop for Reset {
        fn drop(&mut self) {
            ON.with(|on| on.set(self.0));
        }
    }
    let _reset = Reset(ON.with(|on| on.replace(true)));
    f()
}

/// A bar of `len` units for a loop of this thread, if [`on_this_thread`] turned them on and
/// stderr is a terminal.
pub(crate) fn here(len: u64, label: &str) -> Option<ProgressBar> {
    // dropped early (an error ends the loop), the bar clears its line
    #[cfg(feature = "apps")]
    let finish = |b: ProgressBar| b.with_finish(indicatif::ProgressFinish::AndClear);
    #[cfg(not(feature = "apps"))]
    let finish = |b: ProgressBar| b;
    if ON.with(Cell::get) { bar(len, Some(label)).map(finish) } else { None }
}

/// Steps between two updates of a simulation's bar (an update is a few atomic operations).
pub(crate) const STEP_CHUNK: u64 = 1 << 16;

/// Simulations shorter than this many steps (well under a second) show no bar.
pub(crate) const MIN_STEPS: u64 = 1 << 20;

/// The bar of a simulation of `steps` RK4 steps: see [`here`] and [`MIN_STEPS`].
pub(crate) fn steps(steps: u64, label: &str) -> Option<ProgressBar> {
    if steps < MIN_STEPS { None } else { here(steps, label) }
}

/// The check a simulation makes at step `k`: every [`STEP_CHUNK`] steps, a [`cancel`] request
/// ends it (`Err(Interrupted)`) and its bar moves to `k`.
#[inline]
pub(crate) fn at_step(k: u64, bar: &Option<ProgressBar>) -> crate::error::Result<()> {
    if k.is_multiple_of(STEP_CHUNK) {
        check_cancel()?;
        if let Some(b) = bar {
            b.set_position(k);
        }
    }
    Ok(())
}

/// A request to stop, seen by every long loop of the process (see [`cancel`]).
static CANCEL: AtomicBool = AtomicBool::new(false);

/// Asks the long loops running anywhere in the process (simulation steps, Monte-Carlo batches,
/// alpha-search solves) to stop at their next check with [`crate::Error::Interrupted`]. For a host
/// that runs gimbal on a worker thread and wants Ctrl-C to work (the Python package); the command
/// line leaves Ctrl-C to the operating system. Stays set until [`reset_cancel`].
pub fn cancel() {
    CANCEL.store(true, Ordering::Relaxed);
}

/// Clears a [`cancel`] request, once the interrupted work has returned.
pub fn reset_cancel() {
    CANCEL.store(false, Ordering::Relaxed);
}

/// `Err(Interrupted)` if [`cancel`] was called: the check of the long loops (one relaxed load; a
/// simulation makes it every [`STEP_CHUNK`] steps).
pub(crate) fn check_cancel() -> crate::error::Result<()> {
    if CANCEL.load(Ordering::Relaxed) { Err(crate::error::Error::Interrupted) } else { Ok(()) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn on_only_inside_and_on_this_thread() {
        assert!(!ON.with(Cell::get));
        on_this_thread(|| {
            assert!(ON.with(Cell::get));
            std::thread::scope(|s| s.spawn(|| assert!(!ON.with(Cell::get))).join().unwrap());
            on_this_thread(|| ());
            assert!(ON.with(Cell::get), "a nested scope leaves it on");
        });
        assert!(!ON.with(Cell::get));
        assert!(steps(1 << 30, "x").is_none(), "off outside");
        assert!(on_this_thread(|| steps(MIN_STEPS - 1, "x")).is_none(), "short runs show none");
    }
}
