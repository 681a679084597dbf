//! Errors for people: every error names what went wrong, where, and why, and maps to an exit code.
//!
//! Exit codes (documented in the README): 0 success, 1 usage or input error (including I/O),
//! 2 infeasible design, 3 numerical failure; 130 for work interrupted on request.

use std::path::PathBuf;

/// Process exit codes of the `gimbal` command line.
pub mod exit {
    /// Success.
    pub const OK: i32 = 0;
    /// Bad usage, bad input file, or an output that cannot be written.
    pub const INPUT: i32 = 1;
    /// The design problem is infeasible (no certified controller exists for the settings).
    pub const INFEASIBLE: i32 = 2;
    /// A numerical failure: solver trouble, a simulation that diverged, a failed certificate.
    pub const NUMERICAL: i32 = 3;
    /// The work was interrupted (`crate::progress::cancel`; 128 + SIGINT, the shell's convention).
    pub(crate) const INTERRUPTED: i32 = 130;
}

/// Every error the library reports.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A value in an input file (or built-in configuration) breaks a rule.
    #[error("{}", describe_input(.file, .field, .reason))]
    Input {
        /// The file the value came from (`None` for built-in or programmatic input).
        file: Option<PathBuf>,
        /// Dotted path of the field, e.g. `inner.jxx` or `base.p[0].frequency_hz`.
        field: String,
        /// What is wrong, for a person: the value and the rule it breaks.
        reason: String,
    },
    /// A file that could not be parsed at all (syntax, type, unknown key), with TOML/JSON's own
    /// location message.
    #[error("{}: {}", cut(&.file.display().to_string(), MAX_PATH_CHARS), cut(.message, MAX_MESSAGE_CHARS))]
    Parse {
        /// The file.
        file: PathBuf,
        /// The parser's message, including line and column where known.
        message: String,
    },
    /// Reading or writing a file failed.
    #[error("{}: {action}: {source}", cut(&.path.display().to_string(), MAX_PATH_CHARS))]
    Io {
        /// The path involved.
        path: PathBuf,
        /// What was being done, e.g. "cannot create output file".
        action: &'static str,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The design problem has no solution at the requested settings.
    #[error("infeasible: {}", cut(.0, MAX_REPORT_CHARS))]
    Infeasible(String),
    /// A numerical failure (solver status, diverging simulation, certificate that does not pass).
    #[error("numerical failure: {}", cut(.0, MAX_REPORT_CHARS))]
    Numerical(String),
    /// The work was stopped on request ([`crate::progress::cancel`], e.g. Ctrl-C in Python) before
    /// it finished; nothing it would have written is written.
    #[error("interrupted")]
    Interrupted,
}

/// The longest field name or path quoted in a message, in characters.
pub(crate) const MAX_PATH_CHARS: usize = 200;
/// The longest reason or message quoted in full, in characters; longer ones (a 1000x1000 matrix,
/// a megabyte-long name) are cut, saying how much was left out.
pub(crate) const MAX_MESSAGE_CHARS: usize = 600;
/// The longest infeasibility or numerical-failure report printed in full, in characters (these
/// are written by gimbal, not echoed from input, and name every constraint involved).
pub(crate) const MAX_REPORT_CHARS: usize = 4000;

/// `s` cut to at most `max` characters (on a character boundary), saying how much was left out.
pub fn cut(s: &str, max: usize) -> std::borrow::Cow<'_, str> {
    match s.char_indices().nth(max) {
        None => std::borrow::Cow::Borrowed(s),
        Some((at, _)) => {
            let rest = s[at..].chars().count();
            std::borrow::Cow::Owned(format!("{}... ({rest} more characters)", &s[..at]))
        }
    }
}

/// `FILE: field `F`: reason`; for a command-line flag (a field starting with `--` and no file),
/// `--flag: reason`; for a value given from Rust (no file), `field `F`: reason`.
fn describe_input(file: &Option<PathBuf>, field: &str, reason: &str) -> String {
    let field = cut(field, MAX_PATH_CHARS);
    let reason = cut(reason, MAX_MESSAGE_CHARS);
    match file {
        None if field.starts_with("--") => format!("{field}: {reason}"),
        Some(p) => format!("{}: field `{field}`: {reason}", cut(&p.display().to_string(), MAX_PATH_CHARS)),
        None => format!("field `{field}`: {reason}"),
    }
}

impl Error {
    /// Shorthand for an [`Error::Input`].
    pub fn input(
        file: Option<&std::path::Path>,
        field: impl Into<String>,
        reason: impl Into<String>,
    ) -> Self {
        Error::Input { file: file.map(|p| p.to_path_buf()), field: field.into(), reason: reason.into() }
    }

    /// The process exit code for this error (see [`exit`]).
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Input { .. } | Error::Parse { .. } | Error::Io { .. } => exit::INPUT,
            Error::Infeasible(_) => exit::INFEASIBLE,
            Error::Numerical(_) => exit::NUMERICAL,
            Error::Interrupted => exit::INTERRUPTED,
        }
    }
}

/// The library's result type.
pub type Result<T> = std::result::Result<T, Error>;
