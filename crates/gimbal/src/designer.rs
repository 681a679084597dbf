//! The engine of the interactive designer (`gimbal designer`): what its page asks of the library,
//! one JSON request in, one JSON answer out, so that the same code runs natively (tests) and
//! compiled to WebAssembly (`crates/gimbal-wasm`, no threads, no files).
//!
//! Two requests ([`handle`]):
//!
//! * `{"op": "design", "toml": "<design TOML>"}`: the text is parsed and validated exactly as
//!   `gimbal design --config designer.toml` would (`DESIGN_FILE`), then synthesised. The answer
//!   (`DesignAnswer`) carries the verdict (`certified`, `infeasible`, `numerical`, `input`), the
//!   design JSON exactly as `gimbal design --out` writes it, and for a bad value the field and the
//!   CLI's message.
//! * `{"op": "experiment", "name": "paper-pitch" | "paper-yaw", "design_json": "<design JSON>"}`:
//!   the design (re-checked by [`parse_design_json`](crate::config::design::parse_design_json)),
//!   the paper's PI (eq 55) and the PI matched to the design's rate gains
//!   ([`crate::control::Pi::matched_to`]) on the built-in experiment, the nonlinear plant with Table 1's friction,
//!   as `gimbal reproduce` runs them (`ExperimentAnswer`: IAE/ISE/peaks, peak torques and the
//!   error signals every `SERIES_EVERY_ROWS` rows).
//! * `{"op": "loops", "design_json": "<design JSON>"}`: the same three controllers' loops at the
//!   centre of the design's box (`LoopsAnswer`: crossover, phase and gain margins of each axis,
//!   continuous and sampled at `LOOP_SAMPLE_RATE_HZ` without and with one sample of computation
//!   delay), and the peak errors the design's certificate guarantees.
//!
//! Nothing here panics on any input; a panic would be a bug, and the page reports it as one.

use crate::config::design::{design_keys, parse_design};
use crate::control::{Against, BuiltController, Channel, ControllerKind, ControllerSpec, Sampling};
use crate::error::Error;
use crate::lpv::{LpvForm, LpvModel, SchedulingPoint};
use crate::metrics::frequency::{LinearLoop, LoopAnalysis, Options as LoopOptions};
use crate::metrics::{ErrorStats, FtbMetrics};
use crate::model::GimbalParams;
use crate::sim::{paper_experiment, run_experiment};
use crate::synthesis::FtbDesign;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Instant;

/// The file name the page's settings are reported under, as if they were a design file given to
/// `gimbal design --config designer.toml`: the page's messages are then the CLI's, word for word.
pub(crate) const DESIGN_FILE: &str = "designer.toml";

/// The error signals are sent every this many recorded rows (rows are 1 ms apart in the built-in
/// experiments, so every 5 ms: 2601 points per signal over 13 s).
pub(crate) const SERIES_EVERY_ROWS: usize = 5;

/// A request from the page.
#[derive(Debug, Deserialize)]
#[serde(tag = "op", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Request {
    /// Synthesise a design from design-file text.
    Design {
        /// The design TOML.
        toml: String,
    },
    /// The loop margins of a design and the PIs.
    Loops {
        /// The design JSON.
        design_json: String,
    },
    /// Run one built-in experiment with a design and the PIs.
    Experiment {
        /// `paper-pitch` or `paper-yaw`.
        name: String,
        /// The design JSON (as `DesignAnswer::design_json` gives it).
        design_json: String,
    },
}

/// A bad input: the field it belongs to (the design file's dotted key, e.g. `c2` or
/// `stability.decay_rate`, when one is known) and the CLI's message.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct FieldError {
    /// The field's dotted key in the design file, if the error names one.
    pub field: Option<String>,
    /// The message `gimbal design --config designer.toml` prints after `error: `.
    pub message: String,
}

/// The answer to a design request.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct DesignAnswer {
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
pub(crate) struct RunAnswer {
    /// `ftb` (the design), `pi` (the paper's PI, eq 55) or `pi-matched` (the PI matched to the
    /// design's rate gains).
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
pub(crate) struct ExperimentAnswer {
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
    /// The design's run, then the paper's PI's, then the matched PI's.
    pub runs: Vec<RunAnswer>,
    /// Wall time of the request, ms.
    pub elapsed_ms: f64,
}

/// Answers one request (see the module documentation); never fails: a request that cannot be
/// read is answered with `{"status": "error", "error": "bad request: ..."}`.
pub fn handle(request: &str) -> String {
    match parse_request(request) {
        Ok(r) => answer(&r),
        Err(e) => to_json(&serde_json::json!({ "status": "error", "error": e })).unwrap_or_default(),
    }
}

/// Reads a request; the error says what is wrong with it (`bad request: ...`).
pub fn parse_request(request: &str) -> std::result::Result<Request, String> {
    serde_json::from_str::<Request>(request).map_err(|e| format!("bad request: {e}"))
}

/// The answer to a request, as JSON.
pub fn answer(request: &Request) -> String {
    let answer = match request {
        Request::Design { toml } => to_json(&design_answer(toml)),
        Request::Experiment { name, design_json } => to_json(&experiment_answer(name, design_json)),
        Request::Loops { design_json } => to_json(&loops_answer(design_json)),
    };
    answer.unwrap_or_else(|e| {
        format!("{{\"status\":\"error\",\"error\":\"cannot serialise the answer: {e}\"}}")
    })
}

fn to_json<T: Serialize>(v: &T) -> Result<String, serde_json::Error> {
    serde_json::to_string(v)
}

/// Synthesises the design of `toml` (the text of a design file named [`DESIGN_FILE`]).
pub(crate) fn design_answer(toml: &str) -> DesignAnswer {
    let started = Instant::now();
    let file = Path::new(DESIGN_FILE);
    // with a [loop], the search of a design to the loop as it runs (closed-loop runs, a few s)
    let result = parse_design(toml, Some(file), None)
        .and_then(|setup| crate::tune::design_setup(&setup))
        .and_then(|d| {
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
            let to_loop = d.loop_search.as_ref().map(|s| {
                format!(
                    "designed to the loop as it runs ([loop]: {} Hz, {} sample(s) of delay, PM >= {} deg, GM >= {} dB; \
                     {} LMI designs, {} closed-loop runs; the sampled loop certified at every vertex); ",
                    crate::format::sig_trim(s.spec.sample_rate_hz, 6),
                    s.spec.computation_delay_samples,
                    s.spec.phase_margin_deg,
                    s.spec.gain_margin_db,
                    s.lmi_designs.len(),
                    s.runs
                )
            });
            if c.certified {
                a.verdict = to_loop.unwrap_or_default();
                a.verdict += &format!(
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
                Error::Interrupted => {
                    a.status = "interrupted";
                    a.verdict = e.to_string();
                }
            }
        }
    }
    a.elapsed_ms = started.elapsed().as_secs_f64() * 1e3;
    a
}

/// The dotted key defined on the line a TOML parse message points at (`line N, column M: ...`),
/// if that line holds `key = value` (under its `[table]` header, if any).
pub(crate) fn field_of_parse_error(toml: &str, message: &str) -> Option<String> {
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
pub(crate) fn experiment_answer(name: &str, design_json: &str) -> ExperimentAnswer {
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
    let plant = paper_experiment(channel).scenario.gimbal.params;
    for (ctl, built) in compared(&cert, &plant)? {
        let mut x = paper_experiment(channel);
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

/// The controllers the designer compares, built as every command builds them
/// ([`ControllerSpec`]): the design, the paper's PI (eq 55) and the PI matched to the design's
/// rate gains (the paper's PI only on the paper's gimbal), by their kinds' names.
fn compared(
    cert: &FtbDesign,
    plant: &GimbalParams,
) -> crate::error::Result<Vec<(&'static str, BuiltController)>> {
    let with = Against { design: Some((cert, "the design JSON")), ..Against::plant(plant) };
    // the paper's PI is for the paper's gimbal (its kp 18 fits no other)
    let paper = *plant == GimbalParams::paper();
    [ControllerKind::Ftb, ControllerKind::Pi, ControllerKind::PiMatched]
        .into_iter()
        .filter(|k| paper || *k != ControllerKind::Pi)
        .map(|kind| Ok((kind.name(), ControllerSpec::of(kind).build(kind.name(), &with)?)))
        .collect()
}

/// The sample rate the designer's sampled-loop margins assume, Hz (the design file does not say
/// how fast the controller runs).
pub(crate) const LOOP_SAMPLE_RATE_HZ: f64 = 1000.0;

/// The margins of one axis of one loop (`None`: no crossing).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub(crate) struct Margins {
    /// Where |L| crosses 1, Hz.
    pub crossover_hz: Option<f64>,
    /// Phase margin, deg.
    pub phase_margin_deg: Option<f64>,
    /// Gain margin, dB (`None`: the phase never reaches -180 deg).
    pub gain_margin_db: Option<f64>,
    /// Whether the closed loop is stable (margins of an unstable loop mean nothing).
    pub stable: bool,
}

impl Margins {
    fn of(a: &LoopAnalysis, axis: usize) -> Margins {
        let x = &a.axes[axis];
        Margins {
            crossover_hz: x.crossover_hz,
            phase_margin_deg: x.phase_margin_deg,
            gain_margin_db: x.gain_margin_db,
            stable: a.stable,
        }
    }
}

/// One controller's loops: per axis (elevation, azimuth) continuous, sampled, sampled with one
/// sample of computation delay.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct ControllerLoops {
    /// `ftb`, `pi` or `pi-matched`.
    pub controller: String,
    /// Continuous time, per axis.
    pub continuous: [Margins; 2],
    /// Sampled at [`LoopsAnswer::sample_rate_hz`] with zero-order hold, per axis.
    pub sampled: [Margins; 2],
    /// The same with one sample of computation delay, per axis.
    pub sampled_delay: [Margins; 2],
}

/// The answer to a loops request.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct LoopsAnswer {
    /// `ok` or `error`.
    pub status: &'static str,
    /// What went wrong, for `status = "error"`.
    pub error: Option<String>,
    /// The design point the loops are linearised at: the centre of the box (omega_ax, omega_ay
    /// rad/s, theta rad).
    pub point: [f64; 3],
    /// The sample rate of the sampled loops, Hz.
    pub sample_rate_hz: f64,
    /// The design's loops, the paper's PI's, the matched PI's.
    pub controllers: Vec<ControllerLoops>,
    /// The peak LOS-rate errors (|e_y|, |e_z|) the certificate guarantees while its hypotheses
    /// hold, deg/s.
    pub guaranteed_peak_deg_s: [f64; 2],
    /// Wall time of the request, ms.
    pub elapsed_ms: f64,
}

/// The loops of the design of `design_json` and of the two PIs (see [`LoopsAnswer`]).
pub(crate) fn loops_answer(design_json: &str) -> LoopsAnswer {
    let started = Instant::now();
    let mut a = LoopsAnswer {
        status: "ok",
        error: None,
        point: [0.0; 3],
        sample_rate_hz: LOOP_SAMPLE_RATE_HZ,
        controllers: Vec::new(),
        guaranteed_peak_deg_s: [f64::NAN; 2],
        elapsed_ms: 0.0,
    };
    if let Err(e) = loops(design_json, &mut a) {
        a.status = "error";
        a.error = Some(e.to_string());
        a.controllers.clear();
    }
    a.elapsed_ms = started.elapsed().as_secs_f64() * 1e3;
    a
}

fn loops(design_json: &str, a: &mut LoopsAnswer) -> crate::error::Result<()> {
    let d = crate::config::design::parse_design_json(design_json, Some(Path::new("design JSON")))?;
    let cert = FtbDesign::from_design(&d)?;
    // The plant of the loops is the derived (physical) model, as the studies' frequency view has it.
    let model = LpvModel::new(cert.model.params.clone(), LpvForm::Derived);
    let th = cert.polytope.bounds.theta;
    let pt = SchedulingPoint::new(0.0, 0.0, 0.5 * (th.min + th.max));
    a.point = [0.0, 0.0, pt.theta];
    let sampled = Sampling::Sampled { rate_hz: LOOP_SAMPLE_RATE_HZ };
    let opts = LoopOptions::default();
    let delayed = LoopOptions { delay_samples: 1, ..opts };
    for (name, built) in compared(&cert, &cert.model.params)? {
        let c = built.controller();
        let analyse = |sampling: Sampling, o: &LoopOptions| -> crate::error::Result<[Margins; 2]> {
            let an = LinearLoop::at_point(&model, c, &pt, sampling, o)?.analyse(&[], o)?;
            Ok([Margins::of(&an, 0), Margins::of(&an, 1)])
        };
        a.controllers.push(ControllerLoops {
            controller: name.to_string(),
            continuous: analyse(Sampling::Continuous, &opts)?,
            sampled: analyse(sampled, &opts)?,
            sampled_delay: analyse(sampled, &delayed)?,
        });
    }
    a.guaranteed_peak_deg_s = cert.guaranteed_peak().map(f64::to_degrees);
    Ok(())
}

/// The page's fields: every key of the design file ([`design_keys`], the one schema of the design
/// settings), as JSON for the page to build its form from.
pub fn fields_json() -> String {
    serde_json::to_string(&design_keys()).unwrap_or_else(|_| "[]".into())
}

/// The keys of a design file as the page's fields hold them: dotted keys (`stability.decay_rate`)
/// and their values as TOML text (strings without their quotes), for the page's presets.
pub fn preset_values(toml_text: &str, file: &Path) -> crate::error::Result<Vec<(String, String)>> {
    let table: toml::Table = crate::config::parse_toml(toml_text, Some(file))?;
    let mut out = Vec::new();
    flatten("", &table, &mut out);
    Ok(out)
}

fn flatten(prefix: &str, t: &toml::Table, out: &mut Vec<(String, String)>) {
    for (k, v) in t {
        let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        let text = match v {
            toml::Value::Table(sub) => {
                flatten(&key, sub, out);
                continue;
            }
            toml::Value::String(s) => s.clone(),
            toml::Value::Float(f) => format!("{f:?}"),
            other => other.to_string(),
        };
        out.push((key, text));
    }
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
        let cli = crate::synthesis::design(&DesignSetup::paper()).unwrap();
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

    /// A design file with a `[loop]` (issue #21): the designer searches the design as `gimbal
    /// design` does, the same gains.
    #[test]
    fn a_loop_design_file_is_searched_as_the_cli_does() {
        let toml = include_str!("../../../examples/design-spec.toml");
        let a = design_answer(toml);
        assert_eq!(a.status, "certified", "{}", a.verdict);
        assert!(a.verdict.starts_with("designed to the loop as it runs ([loop]: 1000 Hz"), "{}", a.verdict);
        let ours: serde_json::Value = serde_json::from_str(a.design_json.as_ref().unwrap()).unwrap();
        assert!(ours["loop_search"].is_object());
        let setup = crate::config::design::parse_design(toml, Some(Path::new(DESIGN_FILE)), None).unwrap();
        let cli = crate::tune::design_setup(&setup).unwrap();
        let cli: serde_json::Value = serde_json::from_str(&cli.to_json().unwrap()).unwrap();
        assert_eq!(ours["gains"], cli["gains"]);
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

    #[test]
    fn presets_are_field_values() {
        let text = "c2 = 120\nR = [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 2, 0], [0, 0, 0, 1]]\n[budget]\nelevation_deg = [-2.0, 32.0]\n";
        let v = preset_values(text, Path::new("p.toml")).unwrap();
        let keys = design_keys();
        for (k, _) in &v {
            assert!(keys.iter().any(|d| d.key == k), "{k}");
        }
        assert!(v.contains(&("budget.elevation_deg".into(), "[-2.0, 32.0]".into())), "{v:?}");
        let f: serde_json::Value = serde_json::from_str(&fields_json()).unwrap();
        assert_eq!(f.as_array().unwrap().len(), keys.len());
        assert_eq!(f[0]["key"], "gimbal");
    }

    #[test]
    fn loops_of_the_paper_design_and_the_pis() {
        let a = design_answer("");
        let l = loops_answer(a.design_json.as_ref().unwrap());
        assert_eq!(l.status, "ok", "{:?}", l.error);
        let names: Vec<&str> = l.controllers.iter().map(|c| c.controller.as_str()).collect();
        assert_eq!(names, ["ftb", "pi", "pi-matched"]);
        for c in &l.controllers {
            for axis in 0..2 {
                let (m0, m1) = (c.sampled[axis], c.sampled_delay[axis]);
                assert!(c.continuous[axis].crossover_hz.is_some(), "{c:?}");
                // a sample of delay costs phase at the crossover
                if let (Some(p0), Some(p1)) = (m0.phase_margin_deg, m1.phase_margin_deg) {
                    assert!(p1 < p0, "{}: {p1} >= {p0}", c.controller);
                }
            }
        }
        assert!(
            l.guaranteed_peak_deg_s.iter().all(|g| g.is_finite() && *g > 0.0),
            "{:?}",
            l.guaranteed_peak_deg_s
        );
        let bad = loops_answer("{}");
        assert_eq!(bad.status, "error");
    }
}
