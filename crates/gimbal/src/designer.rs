//! The engine of the interactive designer (`gimbal designer`): what its page asks of the library,
//! one JSON request in, one JSON answer out, so that the same code runs natively (tests) and
//! compiled to WebAssembly (`crates/gimbal-wasm`, no threads, no files).
//!
//! Two requests ([`handle`]):
//!
//! * `{"op": "design", "toml": "<design TOML>"}`: the text is parsed and validated exactly as
//!   `gimbal design --config designer.toml` would ([`DESIGN_FILE`]), then synthesised. The answer
//!   ([`DesignAnswer`]) carries the verdict (`certified`, `infeasible`, `numerical`, `input`), the
//!   design JSON exactly as `gimbal design --out` writes it, and for a bad value the field and the
//!   CLI's message.
//! * `{"op": "experiment", "name": "paper-pitch" | "paper-yaw", "design_json": "<design JSON>"}`:
//!   the design (re-checked by [`parse_design_json`](crate::config::design::parse_design_json))
//!   and the paper's PI (eq 55) on the built-in experiment, the nonlinear plant with Table 1's
//!   friction, as `gimbal reproduce` runs them
//!   ([`ExperimentAnswer`]: IAE/ISE/peaks and the error signals every [`SERIES_EVERY_ROWS`] rows).
//!
//! Nothing here panics on any input; a panic would be a bug, and the page reports it as one.

use crate::config::design::parse_design;
use crate::control::{Against, Channel, ControllerKind, ControllerSpec};
use crate::error::Error;
use crate::metrics::{ErrorStats, FtbMetrics};
use crate::sim::{paper_experiment, run_experiment};
use crate::synthesis::{FtbDesign, design};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Instant;

/// The file name the page's settings are reported under, as if they were a design file given to
/// `gimbal design --config designer.toml`: the page's messages are then the CLI's, word for word.
pub const DESIGN_FILE: &str = "designer.toml";

/// The error signals are sent every this many recorded rows (rows are 1 ms apart in the built-in
/// experiments, so every 5 ms: 2601 points per signal over 13 s).
pub const SERIES_EVERY_ROWS: usize = 5;

/// A request from the page.
#[derive(Debug, Deserialize)]
#[serde(tag = "op", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Request {
    /// Synthesise a design from design-file text.
    Design {
        /// The design TOML.
        toml: String,
    },
    /// Run one built-in experiment with a design and the paper's PI.
    Experiment {
        /// `paper-pitch` or `paper-yaw`.
        name: String,
        /// The design JSON (as [`DesignAnswer::design_json`] gives it).
        design_json: String,
    },
}

/// A bad input: the field it belongs to (the design file's dotted key, e.g. `c2` or
/// `stability.decay_rate`, when one is known) and the CLI's message.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FieldError {
    /// The field's dotted key in the design file, if the error names one.
    pub field: Option<String>,
    /// The message `gimbal design --config designer.toml` prints after `error: `.
    pub message: String,
}

/// The answer to a design request.
#[derive(Debug, Clone, Serialize)]
pub struct DesignAnswer {
    /// `certified`, `infeasible` (no controller for these settings: exit 2), `numerical`
    /// (solver trouble: exit 3) or `input` (a bad value: exit 1).
    pub status: &'static str,
    /// One line for a person, beginning with the status in words ("certified: ...",
    /// "infeasible: ...", "not certified: ...", "invalid input: ...").
    pub verdict: String,
    /// The bad input, for `status = "input"`.
    pub error: Option<FieldError>,
    /// The design JSON as `gimbal design --out` writes it, for `status = "certified"`.
    pub design_json: Option<String>,
    /// The process exit code `gimbal design` would end with.
    pub exit_code: i32,
    /// Wall time of the request, ms.
    pub elapsed_ms: f64,
}

/// One controller's run of an experiment.
#[derive(Debug, Clone, Serialize)]
pub struct RunAnswer {
    /// `ftb` (the design) or `pi` (the paper's PI, eq 55).
    pub controller: String,
    /// Error statistics of the commanded channel (eq 56; rad/s, IAE in rad, ISE in rad^2/s).
    pub tracking: ErrorStats,
    /// Error statistics of the channel commanded to zero.
    pub coupling: ErrorStats,
    /// For the design: x'Rx and the disturbance energy against its own certificate.
    pub ftb: Option<FtbMetrics>,
    /// Whether the run satisfies the certificate's hypotheses (x(0)'Rx(0) <= c1^2 and
    /// int w'w <= d^2): when false the certificate promises nothing for this run.
    pub hypotheses_hold: Option<bool>,
    /// Whether max x'Rx stayed below c2^2.
    pub within_c2: Option<bool>,
    /// Peak |motor torque| (elevation, azimuth), N m.
    pub peak_torque: [f64; 2],
    /// Tracking error `cmd - omega` of the commanded channel, rad/s, at [`ExperimentAnswer::t`].
    pub tracking_error: Vec<f32>,
    /// Error of the channel commanded to zero, rad/s.
    pub coupling_error: Vec<f32>,
    /// Wall time of the run, ms.
    pub elapsed_ms: f64,
}

/// The answer to an experiment request.
#[derive(Debug, Clone, Serialize)]
pub struct ExperimentAnswer {
    /// `ok` or `error`.
    pub status: &'static str,
    /// The experiment's name.
    pub name: String,
    /// The commanded channel (`pitch` or `yaw`).
    pub commanded: String,
    /// What went wrong, for `status = "error"`.
    pub error: Option<String>,
    /// Sample times of the signals, s.
    pub t: Vec<f32>,
    /// The command on the commanded channel, rad/s.
    pub command: Vec<f32>,
    /// The design's run, then the PI's.
    pub runs: Vec<RunAnswer>,
    /// Wall time of the request, ms.
    pub elapsed_ms: f64,
}

/// Answers one request (see the module documentation); never fails: a request that cannot be
/// read is answered with `{"status": "error", "error": ...}`.
pub fn handle(request: &str) -> String {
    let answer = match serde_json::from_str::<Request>(request) {
        Ok(Request::Design { toml }) => to_json(&design_answer(&toml)),
        Ok(Request::Experiment { name, design_json }) => to_json(&experiment_answer(&name, &design_json)),
        Err(e) => to_json(&serde_json::json!({ "status": "error", "error": format!("bad request: {e}") })),
    };
    answer.unwrap_or_else(|e| {
        format!("{{\"status\":\"error\",\"error\":\"cannot serialise the answer: {e}\"}}")
    })
}

fn to_json<T: Serialize>(v: &T) -> Result<String, serde_json::Error> {
    serde_json::to_string(v)
}

/// Synthesises the design of `toml` (the text of a design file named [`DESIGN_FILE`]).
pub fn design_answer(toml: &str) -> DesignAnswer {
    let started = Instant::now();
    let file = Path::new(DESIGN_FILE);
    let result = parse_design(toml, Some(file), None).and_then(|setup| design(&setup)).and_then(|d| {
        let json = d.to_json()?;
        Ok((d, json))
    });
    let mut a = DesignAnswer {
        status: "certified",
        verdict: String::new(),
        error: None,
        design_json: None,
        exit_code: 0,
        elapsed_ms: 0.0,
    };
    match result {
        Ok((d, json)) => {
            let c = &d.certificate;
            if c.certified {
                a.verdict = format!(
                    "certified: all {} conditions of (39)-(45) hold in the independent re-check (smallest margin \
                     {:.3e}); x(t)'Rx(t) < {}^2 on [0, {} s] for x(0)'Rx(0) <= {}^2 and int w'w <= {}^2",
                    c.conditions.len(),
                    c.min_margin,
                    crate::format::sig_trim(c.c2, 6),
                    d.settings.t,
                    d.settings.c1,
                    d.settings.d
                );
            } else {
                // The synthesis refuses an uncertified answer; kept so that the page never claims one.
                a.status = "numerical";
                a.exit_code = crate::error::exit::NUMERICAL;
                a.verdict = "not certified: the independent re-check failed".into();
            }
            a.design_json = Some(json);
        }
        Err(e) => {
            a.exit_code = e.exit_code();
            match &e {
                Error::Infeasible(_) => {
                    a.status = "infeasible";
                    a.verdict = e.to_string();
                }
                Error::Numerical(m) => {
                    a.status = "numerical";
                    a.verdict = format!("not certified: numerical failure: {m}");
                }
                Error::Input { field, .. } => {
                    a.status = "input";
                    a.verdict = format!("invalid input: {e}");
                    a.error = Some(FieldError { field: Some(field.clone()), message: e.to_string() });
                }
                Error::Parse { message, .. } => {
                    a.status = "input";
                    a.verdict = format!("invalid input: {e}");
                    a.error = Some(FieldError {
                        field: field_of_parse_error(toml, message),
                        message: e.to_string(),
                    });
                }
                Error::Io { .. } => {
                    a.status = "input";
                    a.verdict = format!("invalid input: {e}");
                    a.error = Some(FieldError { field: None, message: e.to_string() });
                }
            }
        }
    }
    a.elapsed_ms = started.elapsed().as_secs_f64() * 1e3;
    a
}

/// The dotted key defined on the line a TOML parse message points at (`line N, column M: ...`),
/// if that line holds `key = value` (under its `[table]` header, if any).
pub fn field_of_parse_error(toml: &str, message: &str) -> Option<String> {
    let rest = message.strip_prefix("line ")?;
    let line: usize = rest.split(|c: char| !c.is_ascii_digit()).next()?.parse().ok()?;
    let mut table: Option<String> = None;
    for (i, text) in toml.lines().enumerate() {
        let text = text.trim();
        if let Some(h) = text.strip_prefix('[').and_then(|h| h.strip_suffix(']')) {
            table = Some(h.trim().to_string());
        }
        if i + 1 == line {
            let (key, _) = text.split_once('=')?;
            let key = key.trim().trim_matches('"');
            if key.is_empty() {
                return None;
            }
            return Some(match &table {
                Some(t) => format!("{t}.{key}"),
                None => key.to_string(),
            });
        }
    }
    None
}

/// Runs the built-in experiment `name` with the design of `design_json` and the paper's PI.
pub fn experiment_answer(name: &str, design_json: &str) -> ExperimentAnswer {
    let started = Instant::now();
    let mut a = ExperimentAnswer {
        status: "ok",
        name: name.to_string(),
        commanded: String::new(),
        error: None,
        t: Vec::new(),
        command: Vec::new(),
        runs: Vec::new(),
        elapsed_ms: 0.0,
    };
    if let Err(e) = run_both(name, design_json, &mut a) {
        a.status = "error";
        a.error = Some(e.to_string());
        a.runs.clear();
    }
    a.elapsed_ms = started.elapsed().as_secs_f64() * 1e3;
    a
}

fn run_both(name: &str, design_json: &str, a: &mut ExperimentAnswer) -> crate::error::Result<()> {
    let channel = match name {
        "paper-pitch" => Channel::Pitch,
        "paper-yaw" => Channel::Yaw,
        other => {
            return Err(Error::input(
                None,
                "experiment",
                format!("`{other}` is not one of the designer's experiments (paper-pitch, paper-yaw)"),
            ));
        }
    };
    a.commanded = channel.as_str().to_string();
    let d = crate::config::design::parse_design_json(design_json, Some(Path::new("design JSON")))?;
    // The run is judged against this design's own certificate, as `gimbal reproduce` does.
    let cert = FtbDesign::from_design(&d)?;
    let pick = |v: &[f64]| v.iter().step_by(SERIES_EVERY_ROWS).map(|&x| x as f32).collect::<Vec<f32>>();
    for kind in [ControllerKind::Ftb, ControllerKind::Pi] {
        let mut x = paper_experiment(channel);
        let with =
            Against { design: Some((&cert, "the design JSON")), ..Against::plant(&x.scenario.gimbal.params) };
        let built = ControllerSpec::of(kind).build(kind.name(), &with)?;
        let ctl = kind.name();
        x.certificate = built.state_feedback().map(|(_, d)| d.clone());
        let t0 = Instant::now();
        let run = run_experiment(&x, built.controller())?;
        let elapsed_ms = t0.elapsed().as_secs_f64() * 1e3;
        let tr = &run.trajectory;
        let (e_track, e_couple, cmd) = match channel {
            Channel::Pitch => (&tr.e_y, &tr.e_z, &tr.cmd_y),
            Channel::Yaw => (&tr.e_z, &tr.e_y, &tr.cmd_z),
        };
        if a.t.is_empty() {
            a.t = pick(&tr.plant.t);
            a.command = pick(cmd);
        }
        let m = &run.metrics;
        a.runs.push(RunAnswer {
            controller: ctl.to_string(),
            tracking: m.tracking().copied().unwrap_or_default(),
            coupling: m.coupling().copied().unwrap_or_default(),
            ftb: m.ftb,
            hypotheses_hold: m.ftb.map(|f| f.hypotheses_hold()),
            within_c2: m.ftb.map(|f| f.state_within_c2()),
            peak_torque: m.peak_torque,
            tracking_error: pick(e_track),
            coupling_error: pick(e_couple),
            elapsed_ms,
        });
    }
    Ok(())
}

/// The keys of a design file as the page's fields hold them: dotted keys (`stability.decay_rate`)
/// and their values as text, for the page's presets. Values equal to what an absent key means
/// (`gimbal = "paper"`, `R = "identity"`, `solver.verbose = false`) are left out: the page offers
/// no field for them.
pub fn preset_values(toml_text: &str, file: &Path) -> crate::error::Result<Vec<(String, String)>> {
    let table: toml::Table = crate::config::parse_toml(toml_text, Some(file))?;
    let mut out = Vec::new();
    flatten("", &table, &mut out, file)?;
    out.retain(|(k, v)| {
        !matches!(
            (k.as_str(), v.as_str()),
            ("gimbal", "paper") | ("R", "identity") | ("solver.verbose", "false")
        )
    });
    Ok(out)
}

fn flatten(
    prefix: &str,
    t: &toml::Table,
    out: &mut Vec<(String, String)>,
    file: &Path,
) -> crate::error::Result<()> {
    for (k, v) in t {
        let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        let text = match v {
            toml::Value::Table(sub) => {
                flatten(&key, sub, out, file)?;
                continue;
            }
            toml::Value::String(s) => s.clone(),
            toml::Value::Integer(i) => i.to_string(),
            toml::Value::Float(f) => format!("{f:?}"),
            toml::Value::Boolean(b) => b.to_string(),
            other => {
                return Err(Error::input(
                    Some(file),
                    key,
                    format!("cannot be offered as a field of the designer: {other}"),
                ));
            }
        };
        out.push((key, text));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::design::DesignSetup;

    #[test]
    fn empty_toml_is_the_paper_design_as_the_cli_writes_it() {
        let a = design_answer("");
        assert_eq!(a.status, "certified", "{}", a.verdict);
        assert!(a.verdict.starts_with("certified"));
        let ours: serde_json::Value = serde_json::from_str(a.design_json.as_ref().unwrap()).unwrap();
        let cli = design(&DesignSetup::paper()).unwrap();
        let cli: serde_json::Value = serde_json::from_str(&cli.to_json().unwrap()).unwrap();
        assert_eq!(ours["gains"], cli["gains"]);
        assert_eq!(ours["settings"], cli["settings"]);
    }

    #[test]
    fn bad_values_name_their_field_with_the_cli_message() {
        let a = design_answer("c1 = 2.0\nc2 = 1.5\n");
        assert_eq!(a.status, "input");
        assert_eq!(a.exit_code, 1);
        let e = a.error.unwrap();
        assert_eq!(e.field.as_deref(), Some("c2"));
        assert!(e.message.starts_with("designer.toml: field `c2`:"), "{}", e.message);
        // A value that is not a number at all: the TOML layer's message, mapped to its line's key.
        let a = design_answer("c1 = 1.0\nc2 = \"<img src=x onerror=alert(1)>\"\n");
        let e = a.error.unwrap();
        assert_eq!(e.field.as_deref(), Some("c2"), "{}", e.message);
        assert!(e.message.starts_with("designer.toml: line 2"), "{}", e.message);
        let a = design_answer("[stability]\ndecay_rate = \"x\"\n");
        assert_eq!(a.error.unwrap().field.as_deref(), Some("stability.decay_rate"));
    }

    #[test]
    fn infeasible_settings_say_so() {
        let a = design_answer("c2 = 1.5\n");
        assert_eq!(a.status, "infeasible", "{}", a.verdict);
        assert!(a.verdict.starts_with("infeasible"), "{}", a.verdict);
        assert_eq!(a.exit_code, 2);
    }

    #[test]
    fn requests_are_answered_never_panicked_on() {
        for bad in
            ["", "{", "{\"op\":\"nope\"}", "{\"op\":\"experiment\",\"name\":\"x\",\"design_json\":\"{}\"}"]
        {
            let v: serde_json::Value = serde_json::from_str(&handle(bad)).unwrap();
            assert_eq!(v["status"], "error", "{bad}: {v}");
        }
        let a = experiment_answer("paper-pitch", "{\"format\": 1}");
        assert_eq!(a.status, "error");
        assert!(a.error.unwrap().contains("design JSON"));
    }
}
