//! `gimbal`: the command line, a thin shell over the `gimbal` library.
//!
//! Each subcommand lives in its own module with an `Args` struct (clap derive) and a
//! `run(Args) -> gimbal::error::Result<()>`. To add one: write the module, add a variant to
//! [`Command`] and a line to [`Command::run`]. Errors are printed here, once, as `error: <message>`
//! and mapped to the library's exit codes.

mod closed_loop;
mod design;
mod designer;
mod export;
mod merge;
mod reproduce;
mod simulate;
mod study;
mod sweep;
mod verify;

use clap::{Parser, Subcommand};
use gimbal::error::exit;
use std::process::ExitCode;

const AFTER_HELP: &str = "\
Units are SI (s, rad, rad/s, N m, kg m^2); input fields ending in _deg or _deg_s are in degrees.

Exit codes: 0 success, 1 bad usage, input or output file, 2 infeasible design, 3 numerical failure.";

/// Design and verify line-of-sight stabilization controllers for two-axis gimbals.
#[derive(Parser)]
#[command(name = "gimbal", version, arg_required_else_help = true, after_help = AFTER_HELP)]
#[command(long_about = "Design and verify line-of-sight (LOS) stabilization controllers for two-axis \
    (azimuth-elevation) gimbals on a moving base, after Chen et al., \"Two-axis gimbal platform controller \
    design in finite time application occasions: LMI approach\".")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    Design(design::Args),
    Designer(designer::Args),
    Export(export::Args),
    Reproduce(reproduce::Args),
    Simulate(simulate::Args),
    Study(study::Args),
    Sweep(sweep::Args),
    Verify(verify::Args),
    Merge(merge::Args),
}

impl Command {
    fn run(self) -> gimbal::error::Result<()> {
        match self {
            Command::Design(args) => design::run(args),
            Command::Designer(args) => designer::run(args),
            Command::Export(args) => export::run(args),
            Command::Reproduce(args) => reproduce::run(args),
            Command::Simulate(args) => simulate::run(args),
            Command::Study(args) => study::run(args),
            Command::Sweep(args) => sweep::run(args),
            Command::Verify(args) => verify::run(args),
            Command::Merge(args) => merge::run(args),
        }
    }
}

fn main() -> ExitCode {
    install_panic_hook();
    install_signal_handler();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            // Help and version go to stdout and succeed; usage errors are input errors.
            return exit_code(if e.use_stderr() { exit::INPUT } else { exit::OK });
        }
    };
    match cli.command.run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            exit_code(e.exit_code())
        }
    }
}

/// `--threads`, capped at the available parallelism (with a note on stderr when capped).
fn threads(requested: Option<usize>) -> gimbal::error::Result<Option<usize>> {
    let Some(n) = requested else { return Ok(None) };
    let (n, note) = gimbal::limits::cap_threads("--threads", n)?;
    if let Some(note) = note {
        eprintln!("note: {note}");
    }
    Ok(Some(n))
}

/// Runs `work` on a pool of `threads` workers (from [`threads`]), or on rayon's global pool (all
/// cores) when `None`.
fn in_pool<T: Send>(
    threads: Option<usize>,
    work: impl FnOnce() -> gimbal::error::Result<T> + Send,
) -> gimbal::error::Result<T> {
    match threads {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| gimbal::error::Error::input(None, "--threads", e.to_string()))?
            .install(work),
        None => work(),
    }
}

/// A library error about a value the command line gave, its field named by its flag: `flags`
/// pairs the library's field (`sample_rate_hz`) with the flag (`--sample-rate-hz`). The library
/// speaks of fields and values; the command line of flags.
fn flag_named(e: gimbal::error::Error, flags: &[(&str, &str)]) -> gimbal::error::Error {
    use gimbal::error::Error;
    match e {
        Error::Input { file: None, field, reason } => match flags.iter().find(|(f, _)| *f == field) {
            Some((_, flag)) => Error::input(None, *flag, reason),
            None => Error::Input { file: None, field, reason },
        },
        other => other,
    }
}

/// `--controller`'s values: every kind of the library's one controller specification, with its
/// help.
fn controller_kinds() -> clap::builder::PossibleValuesParser {
    clap::builder::PossibleValuesParser::new(
        gimbal::control::KINDS.iter().map(|d| clap::builder::PossibleValue::new(d.name).help(d.about)),
    )
}

/// A `--controller` value (one of [`controller_kinds`]).
fn controller_kind(s: &str) -> gimbal::error::Result<gimbal::control::ControllerKind> {
    gimbal::control::ControllerKind::parse(s)
        .map_err(|e| gimbal::error::Error::input(None, "--controller", e))
}

fn exit_code(code: i32) -> ExitCode {
    ExitCode::from(u8::try_from(code).unwrap_or(1))
}

/// SIGINT (Ctrl-C) and SIGTERM (`kill`, a cluster's time limit) end the run cleanly: the temporary
/// files and staging directories are removed (`gimbal::io::remove_temporaries`, which lets an
/// output directory being moved into place finish first), the outputs stay as they were before
/// the run, and the exit code is 128 + the signal's number, as a shell reports it.
fn install_signal_handler() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else { return };
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            let removed = gimbal::io::remove_temporaries();
            let name = if signal == SIGINT { "SIGINT" } else { "SIGTERM" };
            eprintln!(
                "\nerror: interrupted by {name}: {removed} temporary output(s) removed; the outputs are as they were \
                 before the run"
            );
            std::process::exit(128 + signal);
        }
    });
}

/// A panic is a bug: say so in one line, without a backtrace.
fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| {
        let payload = info.payload();
        let msg = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        let at = info.location().map(|l| format!(" at {}:{}", l.file(), l.line())).unwrap_or_default();
        // a panic message can hold a whole value's Debug text (kilobytes): one short line still
        let msg = gimbal::error::cut(msg.lines().next().unwrap_or(""), 600);
        eprintln!(
            "error: internal error{at}: {msg} (a bug in gimbal: please report it with the input files)"
        );
    }));
}
