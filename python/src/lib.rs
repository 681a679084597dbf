//! `gimbal._native`: the gimbal library's verbs for the Python package (`python/gimbal`).
//!
//! Each function here is what one CLI subcommand does, without the printing: the same library
//! calls in the same order, so the same validation and the same messages. The Python layer turns
//! the plain values returned here (numbers, strings, little-endian f64 bytes, JSON text) into
//! numpy arrays, dicts and DataFrames.
//!
//! Long work runs on a worker thread with the GIL released; the calling thread waits in slices
//! of [`POLL`] and checks Python's signals between them, so Ctrl-C stops the work
//! ([`gimbal::progress::cancel`]) and raises `KeyboardInterrupt`. A panic on the worker is caught
//! and raised as `gimbal.InternalError`: nothing unwinds across the FFI boundary.

use gimbal::config::closed_loop::prepare_closed_loop;
use gimbal::config::scenario::{
    ScenarioFile, experiment_from, experiment_named, is_closed_loop, load_scenario,
};
use gimbal::config::scenario::{refuse_closed_loop_flags, with_dt_flag};
use gimbal::control::{ControllerKind, ControllerSpec, Sampling, ScheduledStateFeedback, Scheduling};
use gimbal::error::Error;
use gimbal::metrics::frequency::{LinearLoop, Options as FrequencyOptions, StateSpace};
use gimbal::model::GimbalParams;
use gimbal::synthesis::{Design, DesignSetup, FtbDesign};
use nalgebra::DMatrix;
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyKeyboardInterrupt};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyBytes, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::path::{Path, PathBuf};
use std::time::Duration;

create_exception!(
    _native,
    GimbalError,
    PyException,
    "An error of gimbal; `exit_code` is the CLI's exit code."
);
create_exception!(
    _native,
    InputError,
    GimbalError,
    "Bad input (the CLI's exit code 1): the message names the file, the field and the rule."
);
create_exception!(_native, Infeasible, GimbalError, "An infeasible design (the CLI's exit code 2).");
create_exception!(
    _native,
    NumericalError,
    GimbalError,
    "A numerical failure (the CLI's exit code 3): a diverging run, solver trouble, a failed certificate or verification."
);
create_exception!(
    _native,
    InternalError,
    GimbalError,
    "A bug in gimbal (a panic; the CLI's exit code 101): please report it with the inputs."
);

/// How long the waiting thread sleeps between two checks of Python's signals.
const POLL: Duration = Duration::from_millis(20);

/// The Python exception of a library error, with the CLI's message (without `error: `).
fn py_err(e: Error) -> PyErr {
    let msg = e.to_string();
    match e {
        Error::Input { .. } | Error::Parse { .. } | Error::Io { .. } => InputError::new_err(msg),
        Error::Infeasible(_) => Infeasible::new_err(msg),
        Error::Numerical(_) => NumericalError::new_err(msg),
        Error::Interrupted => PyKeyboardInterrupt::new_err(msg),
    }
}

/// A file-less input error about a value given as an argument, named by the CLI's flag (the CLI's
/// argument parser checks these values itself, with its own words).
fn as_flag(e: Error, flag: &str) -> Error {
    match e {
        Error::Input { file: None, reason, .. } => Error::input(None, flag, reason),
        other => other,
    }
}

/// A panic's message, as the CLI prints it.
fn panic_err(payload: Box<dyn std::any::Any + Send>) -> PyErr {
    let msg = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_default();
    let msg = gimbal::error::cut(msg.lines().next().unwrap_or(""), 600);
    InternalError::new_err(format!(
        "internal error: {msg} (a bug in gimbal: please report it with the input files)"
    ))
}

/// Runs `work` on a worker thread with the GIL released, checking Python's signals every
/// [`POLL`]: on Ctrl-C the library's loops are cancelled, the worker is joined and the signal's
/// exception (`KeyboardInterrupt`) is raised. A panic becomes `InternalError`.
fn run_released<T: Send>(py: Python<'_>, work: impl FnOnce() -> gimbal::Result<T> + Send) -> PyResult<T> {
    use std::sync::{Condvar, Mutex};
    // set by the worker when it is done (a channel's receiver cannot be lent to `detach`: not Sync)
    let done = (Mutex::new(false), Condvar::new());
    let wait = |timeout: Duration| {
        let (lock, cv) = &done;
        let guard = lock.lock().unwrap_or_else(|e| e.into_inner());
        let (guard, _) = cv.wait_timeout_while(guard, timeout, |d| !*d).unwrap_or_else(|e| e.into_inner());
        *guard
    };
    std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(work));
            let (lock, cv) = &done;
            *lock.lock().unwrap_or_else(|e| e.into_inner()) = true;
            cv.notify_all();
            r
        });
        while !py.detach(|| wait(POLL)) {
            if let Err(signal) = py.check_signals() {
                gimbal::progress::cancel();
                let _ = py.detach(|| worker.join());
                gimbal::progress::reset_cancel();
                return Err(signal);
            }
        }
        match py.detach(|| worker.join()) {
            Ok(Ok(Ok(v))) => Ok(v),
            Ok(Ok(Err(e))) => Err(py_err(e)),
            Ok(Err(payload)) | Err(payload) => Err(panic_err(payload)),
        }
    })
}

/// A Python value as TOML (a dict given in place of a file): tables, arrays, strings, booleans,
/// integers, floats; numpy arrays and scalars through `tolist()`, paths through `os.fspath`, a
/// `Gimbal` through its reference (`paper` or its file).
fn to_toml(v: &Bound<'_, PyAny>, at: &str) -> PyResult<toml::Value> {
    let field = if at.is_empty() { "the top level".to_string() } else { format!("field `{at}`") };
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return match v.extract::<i64>() {
            Ok(i) => Ok(toml::Value::Integer(i)),
            Err(_) => Err(InputError::new_err(format!("{field}: the integer {v} does not fit in 64 bits"))),
        };
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if let Ok(g) = v.cast::<NativeGimbal>() {
        return match &g.get().reference {
            Some(r) => Ok(toml::Value::String(r.clone())),
            None => Err(InputError::new_err(format!(
                "{field}: a Gimbal made from keyword arguments has no file to name: save it with \
                 Gimbal.save(path) and give the path"
            ))),
        };
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, item) in d.iter() {
            let Ok(key) = k.extract::<String>() else {
                return Err(InputError::new_err(format!("{field}: the key {k} is not a string")));
            };
            let path = if at.is_empty() { key.clone() } else { format!("{at}.{key}") };
            if item.is_none() {
                continue; // None is "not given", as an absent key
            }
            t.insert(key, to_toml(&item, &path)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut a = Vec::new();
        for (i, item) in v.try_iter()?.enumerate() {
            a.push(to_toml(&item?, &format!("{at}[{i}]"))?);
        }
        return Ok(toml::Value::Array(a));
    }
    if v.hasattr("tolist")? {
        return to_toml(&v.call_method0("tolist")?, at);
    }
    if v.hasattr("__fspath__")? {
        return to_toml(&v.call_method0("__fspath__")?, at);
    }
    let ty = v.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into());
    Err(InputError::new_err(format!(
        "{field}: a value of type `{ty}` cannot be written in an input file (use numbers, strings, booleans, \
         lists and dicts)"
    )))
}

/// A dict as the TOML text of a file, and the name its messages give it.
fn dict_text(d: &Bound<'_, PyDict>) -> PyResult<String> {
    match to_toml(d.as_any(), "")? {
        toml::Value::Table(t) => toml::to_string(&t)
            .map_err(|e| InputError::new_err(format!("cannot write the dict as TOML: {e}"))),
        _ => unreachable!("a dict is a table"),
    }
}

/// An error about a dict given in place of a file: the parser's line and column refer to the
/// TOML text made of it, not to anything the user wrote, so they are left out.
fn from_dict(e: Error) -> Error {
    match e {
        Error::Parse { file, message } => {
            let message = match message.strip_prefix("line ").and_then(|m| m.split_once(": ")) {
                Some((at, rest)) if at.contains(", column ") => rest.to_string(),
                _ => message,
            };
            Error::Parse { file, message }
        }
        other => other,
    }
}

/// A gimbal's parameters, and how a file names it.
#[pyclass(module = "gimbal._native", frozen)]
struct NativeGimbal {
    params: GimbalParams,
    /// `paper`, or the path of its file; `None` when made from keyword arguments.
    reference: Option<String>,
}

#[pymethods]
impl NativeGimbal {
    /// The paper's gimbal (Table 1).
    #[staticmethod]
    fn paper() -> Self {
        NativeGimbal { params: GimbalParams::paper(), reference: Some("paper".into()) }
    }

    /// A gimbal file, validated as the CLI does.
    #[staticmethod]
    fn from_toml(path: PathBuf) -> PyResult<Self> {
        let f: gimbal::config::gimbal::GimbalFile = gimbal::config::read_toml(&path).map_err(py_err)?;
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let params = f.validate(Some(&path), &stem).map_err(py_err)?;
        Ok(NativeGimbal { params, reference: Some(path.display().to_string()) })
    }

    /// A gimbal from the tables of a gimbal file (a dict); `label` names it in messages.
    #[staticmethod]
    fn from_dict(table: &Bound<'_, PyDict>, label: &str) -> PyResult<Self> {
        let text = dict_text(table)?;
        let file = Path::new(label);
        let f: gimbal::config::gimbal::GimbalFile =
            gimbal::config::parse_toml(&text, Some(file)).map_err(|e| py_err(from_dict(e)))?;
        let params = f.validate(Some(file), "custom").map_err(py_err)?;
        Ok(NativeGimbal { params, reference: None })
    }

    /// The parameters as JSON (SI units, as in a design JSON's `settings.gimbal_params`).
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.params).map_err(|e| InternalError::new_err(e.to_string()))
    }

    /// `paper` or the file's path; `None` for a gimbal made from keyword arguments.
    #[getter]
    fn reference(&self) -> Option<String> {
        self.reference.clone()
    }

    /// The name and parameter hash, as outputs name the gimbal.
    fn identity(&self) -> String {
        self.params.identity()
    }

    /// The hash of the parameters, as outputs record it.
    fn param_hash(&self) -> String {
        self.params.param_hash()
    }
}

/// A certified design (the design JSON's record).
#[pyclass(module = "gimbal._native", frozen)]
struct NativeDesign {
    record: Design,
    /// The design file it was read from, if any.
    source: Option<PathBuf>,
    /// What `gimbal design` prints, for a design made here.
    report: Option<String>,
}

/// A matrix as its shape and its entries row by row.
fn matrix(m: &DMatrix<f64>) -> (usize, usize, Vec<f64>) {
    let mut v = Vec::with_capacity(m.len());
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            v.push(m[(i, j)]);
        }
    }
    (m.nrows(), m.ncols(), v)
}

type Matrix = (usize, usize, Vec<f64>);
/// A state space `(A, B, C, D)`, or a vertex's `(A, B, G, C)`.
type Quad = (Matrix, Matrix, Matrix, Matrix);

fn state_space(s: &StateSpace) -> Quad {
    (matrix(&s.a), matrix(&s.b), matrix(&s.c), matrix(&s.d))
}

fn json<T: serde::Serialize>(v: &T) -> PyResult<String> {
    serde_json::to_string(v).map_err(|e| InternalError::new_err(e.to_string()))
}

impl NativeDesign {
    fn vertex(&self, j: usize) -> PyResult<gimbal::lpv::Vertex> {
        let p = self.record.polytope().map_err(py_err)?;
        let n = p.vertices.len();
        p.vertices.get(j).cloned().ok_or_else(|| {
            InputError::new_err(format!("vertex {j} does not exist: the design has {n} vertices (0..{n})"))
        })
    }

    /// The continuous-time loop of the design's controller at vertex `j`, with the default options.
    fn linear_loop(&self, j: usize) -> PyResult<(LinearLoop, FrequencyOptions)> {
        let v = self.vertex(j)?;
        let ftb = FtbDesign::from_design(&self.record).map_err(py_err)?;
        let controller = ScheduledStateFeedback::from_design("ftb", &ftb).map_err(py_err)?;
        let opts = FrequencyOptions::default();
        let model = self.record.settings.model();
        let lp = LinearLoop::at_point(&model, &controller, &v.point, Sampling::Continuous, &opts)
            .map_err(py_err)?;
        Ok((lp, opts))
    }
}

#[pymethods]
impl NativeDesign {
    /// Reads a design JSON as `gimbal simulate --design` does (its certificate re-checked).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        let record = gimbal::config::design::read_design_json(&path).map_err(py_err)?;
        Ok(NativeDesign { record, source: Some(path), report: None })
    }

    /// Parses design JSON text (its certificate re-checked).
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let record = gimbal::config::design::parse_design_json(text, None).map_err(py_err)?;
        Ok(NativeDesign { record, source: None, report: None })
    }

    /// The design JSON, as `gimbal design --out` writes it.
    fn to_json(&self) -> PyResult<String> {
        self.record.to_json().map_err(py_err)
    }

    /// What `gimbal design` prints (for a design made by `design`).
    #[getter]
    fn report(&self) -> Option<String> {
        self.report.clone()
    }

    /// The design file it was read from.
    #[getter]
    fn source(&self) -> Option<PathBuf> {
        self.source.clone()
    }

    /// The vertex gains K_j (2 x 4 each), row by row, vertex after vertex.
    fn gains(&self) -> (usize, Vec<f64>) {
        let flat = self.record.gains.iter().flat_map(|k| k.iter().flatten().copied()).collect();
        (self.record.gains.len(), flat)
    }

    /// The vertices (JSON).
    fn vertices_json(&self) -> PyResult<String> {
        json(&self.record.vertices)
    }

    /// The certificate (JSON).
    fn certificate_json(&self) -> PyResult<String> {
        json(&self.record.certificate)
    }

    /// The settings (JSON).
    fn settings_json(&self) -> PyResult<String> {
        json(&self.record.settings)
    }

    /// The design model at vertex `j`: `x' = A x + B u + G w`, `z = C x` with `C` the rate
    /// errors omega_ey, omega_ez (states 1 and 3), or the H-infinity outputs of the design.
    fn vertex_state_space(&self, j: usize) -> PyResult<Quad> {
        let v = self.vertex(j)?;
        let outputs = match &self.record.settings.hinf {
            Some(h) => h.outputs.clone(),
            None => gimbal::synthesis::spec::Hinf::RATE_ERRORS.to_vec(),
        };
        let mut c = DMatrix::zeros(outputs.len(), 4);
        for (r, &i) in outputs.iter().enumerate() {
            c[(r, i)] = 1.0;
        }
        let dm = |m: &[f64], rows: usize, cols: usize| DMatrix::from_column_slice(rows, cols, m);
        Ok((
            matrix(&dm(v.a.as_slice(), 4, 4)),
            matrix(&dm(v.b.as_slice(), 4, 2)),
            matrix(&dm(v.g.as_slice(), 4, 2)),
            matrix(&c),
        ))
    }

    /// The linear rate loop of the design's controller at vertex `j` (as `gimbal study`'s frequency
    /// view builds it: plant from the torques to the LOS rates, controller from the rates to the
    /// torques, `u = K y`), and that view's analysis of it (JSON).
    fn vertex_loop(&self, j: usize) -> PyResult<(Quad, Quad, String)> {
        let (lp, opts) = self.linear_loop(j)?;
        let analysis = lp.analyse(&[], &opts).map_err(py_err)?;
        Ok((state_space(&lp.plant), state_space(&lp.controller), json(&analysis)?))
    }

    /// The loop gains `L_i` of both axes at each frequency (Hz) of `f_hz`, as gimbal evaluates
    /// them: `[re, im]` of pitch, then of yaw; NaN at a pole.
    fn vertex_loop_response(&self, j: usize, f_hz: Vec<f64>) -> PyResult<Vec<[f64; 4]>> {
        let (lp, _) = self.linear_loop(j)?;
        Ok(f_hz
            .iter()
            .map(|&f| match lp.response(f) {
                Some([p, y]) => [p.l.re, p.l.im, y.l.re, y.l.im],
                None => [f64::NAN; 4],
            })
            .collect())
    }
}

/// The design problem of a spec: `None` or `{}` the paper's setting (as `gimbal design` without
/// `--config`), a dict the keys of a design file, anything else the path of a design file.
fn design_setup(spec: Option<&Bound<'_, PyAny>>) -> PyResult<DesignSetup> {
    let Some(spec) = spec.filter(|s| !s.is_none()) else { return Ok(DesignSetup::paper()) };
    if let Ok(d) = spec.cast::<PyDict>() {
        if d.is_empty() {
            return Ok(DesignSetup::paper());
        }
        let text = dict_text(d)?;
        return gimbal::config::design::parse_design(
            &text,
            Some(Path::new("design spec")),
            Some(Path::new(".")),
        )
        .map_err(|e| py_err(from_dict(e)));
    }
    let path: PathBuf = spec.extract()?;
    gimbal::config::design::load_design(&path).map_err(py_err)
}

/// `gimbal design [--config FILE]`: the synthesis, its certificate and, over a theta range, the
/// grid check; the design and the printed report.
#[pyfunction]
#[pyo3(signature = (spec=None))]
fn design(py: Python<'_>, spec: Option<&Bound<'_, PyAny>>) -> PyResult<NativeDesign> {
    let setup = design_setup(spec)?;
    let (record, report) = run_released(py, || {
        let d = gimbal::synthesis::design(&setup)?;
        let grid = gimbal::verify::grid::confirm_certificate(&d)?;
        d.to_json()?;
        let mut text = gimbal::synthesis::design_report(&setup, &d);
        if let Some(g) = grid {
            text += &format!(
                "grid check (as `gimbal verify`): Theta(p) < 0 holds at all {} points of the box (worst margin {:.4e})\n",
                g.points, g.worst.lmi_margin
            );
        }
        Ok((d, text))
    })?;
    Ok(NativeDesign { record, source: None, report: Some(report) })
}

/// A finished run: column names, the columns (f64 little-endian, column after column), the
/// metrics record (JSON, closed loop only) and a description.
type SimOut = (Vec<String>, usize, Py<PyBytes>, Option<String>, String);

/// `gimbal simulate`: an open-loop scenario, or a closed-loop experiment with a controller. The
/// arguments are the CLI's flags; `design` is a `Design` or the path of a design JSON.
#[pyfunction]
#[pyo3(signature = (scenario, controller=None, design=None, weights=None, sample_rate_hz=None, plant_mismatch=None, dt=None))]
#[allow(clippy::too_many_arguments)]
fn simulate(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    controller: Option<&str>,
    design: Option<&Bound<'_, PyAny>>,
    weights: Option<&str>,
    sample_rate_hz: Option<f64>,
    plant_mismatch: Option<&str>,
    dt: Option<f64>,
) -> PyResult<SimOut> {
    let design = design.filter(|d| !d.is_none());
    let (design_path, in_memory) = match design {
        None => (None, None),
        Some(d) => match d.cast::<NativeDesign>() {
            Ok(nd) => {
                let nd = nd.get();
                let label = nd
                    .source
                    .as_ref()
                    .map(|p| p.display().to_string())
                    .unwrap_or_else(|| "design (Python)".into());
                (None, Some((FtbDesign::from_design(&nd.record).map_err(py_err)?, label)))
            }
            Err(_) => (Some(d.extract::<PathBuf>()?), None),
        },
    };
    let kind = controller
        .map(|c| ControllerKind::parse(c).map_err(|e| InputError::new_err(format!("--controller: {e}"))))
        .transpose()?;
    let weights = match weights {
        None => None,
        Some("exact") => Some(Scheduling::Exact),
        Some("paper") => Some(Scheduling::Paper),
        Some(w) => {
            return Err(InputError::new_err(format!("--weights: must be `exact` or `paper`, got `{w}`")));
        }
    };
    let allow_mismatch = match plant_mismatch {
        None | Some("refuse") => false,
        Some("allow") => true,
        Some(p) => {
            return Err(InputError::new_err(format!(
                "--plant-mismatch: must be `refuse` or `allow`, got `{p}`"
            )));
        }
    };
    let flags =
        ControllerSpec { kind, design: design_path, weights, sample_rate_hz, ..ControllerSpec::default() };
    // The scenario: a dict (the keys of a scenario file), a built-in experiment or a file.
    let closed: Option<(gimbal::sim::Experiment, ControllerSpec)>;
    let mut open = None;
    let scenario_label: PathBuf;
    if let Ok(d) = scenario.cast::<PyDict>() {
        scenario_label = PathBuf::from("scenario (dict)");
        let text = dict_text(d)?;
        let f: ScenarioFile =
            gimbal::config::parse_toml(&text, Some(&scenario_label)).map_err(|e| py_err(from_dict(e)))?;
        if kind.is_some() || is_closed_loop(&f) {
            closed = Some(experiment_from(&f, Some(&scenario_label), "scenario").map_err(py_err)?);
        } else {
            closed = None;
            open = Some(f.validate(Some(&scenario_label), "scenario").map_err(py_err)?);
        }
    } else {
        scenario_label = scenario.extract()?;
        closed = experiment_named(&scenario_label, kind.is_some()).map_err(py_err)?;
        if closed.is_none() {
            open = Some(load_scenario(&scenario_label).map_err(py_err)?);
        }
    }
    let given = [
        ("--design", design.is_some()),
        ("--weights", weights.is_some()),
        ("--sample-rate-hz", sample_rate_hz.is_some()),
        ("--plant-mismatch", plant_mismatch.is_some()),
    ];
    let (names, cols, record, about): (Vec<&str>, Vec<Vec<f64>>, Option<String>, String) =
        match (closed, open) {
            (Some((mut exp, request)), _) => {
                exp.scenario.timing = with_dt_flag(exp.scenario.timing, dt).map_err(py_err)?;
                let (exp, built) =
                    prepare_closed_loop(exp, &request, &flags, allow_mismatch, in_memory).map_err(py_err)?;
                let run = run_released(py, || gimbal::sim::run_experiment(&exp, built.built.controller()))?;
                let plant = &exp.scenario.gimbal.params;
                let record = built.metrics_record(&run, plant).to_json_pretty();
                let about = format!(
                    "{} closed loop with `{}` (design: {}), {}",
                    run.experiment,
                    run.controller,
                    built.design,
                    exp.scenario.describe_plant()
                );
                let cols = run.trajectory.columns().iter().map(|c| c.to_vec()).collect();
                (gimbal::sim::CLOSED_LOOP_COLUMNS.to_vec(), cols, Some(record), about)
            }
            (None, Some(mut scenario)) => {
                scenario.timing = with_dt_flag(scenario.timing, dt).map_err(py_err)?;
                refuse_closed_loop_flags(&scenario_label, &given).map_err(py_err)?;
                let traj = run_released(py, || gimbal::sim::simulate(&scenario))?;
                let about = format!("{} (open loop), {}", scenario.name, scenario.describe_plant());
                let cols = traj.columns().iter().map(|c| c.to_vec()).collect();
                (gimbal::sim::COLUMNS.to_vec(), cols, None, about)
            }
            (None, None) => unreachable!("a scenario is open- or closed-loop"),
        };
    // The time column as the CSV writes it (12 significant digits), so both hold the same numbers.
    let rows = cols.first().map_or(0, Vec::len);
    let mut bytes = Vec::with_capacity(rows * cols.len() * 8);
    for (i, c) in cols.iter().enumerate() {
        for &v in c {
            let v = if i == 0 { gimbal::float::round_significant(v) } else { v };
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    let names = names.iter().map(|s| s.to_string()).collect();
    Ok((names, rows, PyBytes::new(py, &bytes).unbind(), record, about))
}

/// `gimbal study --config FILE --out DIR`: the files written.
#[pyfunction]
#[pyo3(signature = (config, out, threads=None, dt=None, csv_every=None))]
fn study(
    py: Python<'_>,
    config: PathBuf,
    out: PathBuf,
    threads: Option<usize>,
    dt: Option<f64>,
    csv_every: Option<u64>,
) -> PyResult<Vec<PathBuf>> {
    let setup = gimbal::config::study::load_study(&config).map_err(py_err)?;
    gimbal::io::check_output_dir(&out).map_err(py_err)?;
    let mut opts = gimbal::reproduce::Options::default();
    if let Some(n) = threads {
        opts.threads = gimbal::limits::cap_threads("--threads", n).map_err(py_err)?.0;
    }
    opts.csv_dir = Some(out.clone());
    opts.dt = dt;
    opts.csv_every = csv_every;
    run_released(py, || gimbal::reproduce::run(&setup, &opts)?.write(&out, true))
}

/// `gimbal verify --design ... --out DIR`: the summary (JSON) and, when the verdict is fail, the
/// CLI's message.
#[pyfunction]
#[pyo3(signature = (design, out, runs, seed, dt, grid, theta_grid, plant, initial, kinds, scale_gains=None, claim_c2=None))]
#[allow(clippy::too_many_arguments)]
fn verify(
    py: Python<'_>,
    design: &NativeDesign,
    out: PathBuf,
    runs: usize,
    seed: u64,
    dt: f64,
    grid: usize,
    theta_grid: usize,
    plant: &str,
    initial: &str,
    kinds: Vec<String>,
    scale_gains: Option<f64>,
    claim_c2: Option<f64>,
) -> PyResult<(String, Option<String>)> {
    use gimbal::verify::{InitialSet, PlantSet, VerifySettings};
    let plant = match plant {
        "covered" => PlantSet::Covered,
        "full" => PlantSet::Full,
        p => return Err(InputError::new_err(format!("--plant: must be `covered` or `full`, got `{p}`"))),
    };
    let initial = match initial {
        "surface" => InitialSet::Surface,
        "ball" => InitialSet::Ball,
        i => return Err(InputError::new_err(format!("--initial: must be `surface` or `ball`, got `{i}`"))),
    };
    let settings =
        VerifySettings::checked(runs, seed, dt, grid, theta_grid, plant, initial, &kinds).map_err(py_err)?;
    gimbal::io::check_output_dir(&out).map_err(py_err)?;
    let mut target = FtbDesign::from_design(&design.record).map_err(py_err)?;
    if let Some(f) = scale_gains {
        gimbal::config::check::finite(None, "--scale-gains", f).map_err(py_err)?;
        target = target.with_gains_scaled(f);
    }
    if let Some(c2) = claim_c2 {
        gimbal::config::check::positive(None, "--claim-c2", c2).map_err(py_err)?;
        target = target.with_claimed_c2(c2);
    }
    let summary = run_released(py, || {
        let output = gimbal::verify::run_verify(&target, &settings, gimbal::shard::Shard::WHOLE, &out, None)?;
        Ok(output.summary.expect("a whole run has a summary"))
    })?;
    let failed = summary.verdict().err().map(|e| e.to_string());
    Ok((json(&summary)?, failed))
}

/// `gimbal export --design ... --sample-rate-hz HZ --out DIR`: what was measured (JSON).
#[pyfunction]
#[pyo3(signature = (design, sample_rate_hz, out, precision, controller, scenario, torque_max, gyro_range_deg_s))]
#[allow(clippy::too_many_arguments)]
fn export(
    py: Python<'_>,
    design: &NativeDesign,
    sample_rate_hz: f64,
    out: PathBuf,
    precision: &str,
    controller: &str,
    scenario: PathBuf,
    torque_max: Option<Vec<f64>>,
    gyro_range_deg_s: f64,
) -> PyResult<String> {
    use gimbal::export::{ExportOptions, Precision};
    gimbal::io::check_output_tree(&out).map_err(py_err)?;
    let Some((experiment, file_spec)) = experiment_named(&scenario, true).map_err(py_err)? else {
        unreachable!("a required experiment is given or refused")
    };
    // as `gimbal export`: the kind given overrides the scenario's [controller]; no sample rate there
    let kind =
        ControllerKind::parse(controller).map_err(|e| InputError::new_err(format!("--controller: {e}")))?;
    let opts = ExportOptions {
        sample_rate_hz,
        precision: Precision::parse(precision).map_err(|e| py_err(as_flag(e, "--precision")))?,
        controller: ControllerSpec { sample_rate_hz: None, ..file_spec.as_kind(kind) },
        design_file: design.source.clone(),
        // as `--torque-max NM[,NM]`: one value for both axes or (T_el, T_az)
        torque_max: match torque_max.as_deref() {
            None => None,
            Some([t]) => Some([*t, *t]),
            Some([el, az]) => Some([*el, *az]),
            Some(v) => {
                return Err(InputError::new_err(format!(
                    "torque_max: give one value for both axes or two (T_el, T_az), N m; got {} values",
                    v.len()
                )));
            }
        },
        gyro_max: Some(gyro_range_deg_s.to_radians()),
    };
    let record = &design.record;
    let s = run_released(py, || {
        let e = gimbal::export::export(record, &experiment, &opts)?;
        e.write(&out)?;
        Ok(e.summary)
    })?;
    let v = serde_json::json!({
        "rows": s.rows,
        "experiment": s.experiment,
        "ops": { "mul": s.ops.mul, "add": s.ops.add, "div": s.ops.div, "cmp": s.ops.cmp },
        "state_bytes": s.state_bytes,
        "constant_bytes": s.constant_bytes,
        "spectral_radius": s.vertices.iter().map(|v| v.spectral_radius).collect::<Vec<_>>(),
        "min_rate_hz": s.min_rate_hz,
        "f32_deviation": s.f32_deviation,
        "f32_metrics_change": s.f32_metrics_change,
    });
    Ok(v.to_string())
}

/// Panics on the worker thread, for the test that a panic reaches Python as `InternalError`.
#[pyfunction]
fn _panic_on_worker(py: Python<'_>) -> PyResult<()> {
    run_released(py, || -> gimbal::Result<()> { panic!("a deliberate panic (python/tests)") })
}

/// The library's version.
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("GimbalError", py.get_type::<GimbalError>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("Infeasible", py.get_type::<Infeasible>())?;
    m.add("NumericalError", py.get_type::<NumericalError>())?;
    m.add("InternalError", py.get_type::<InternalError>())?;
    m.add_class::<NativeGimbal>()?;
    m.add_class::<NativeDesign>()?;
    m.add_function(wrap_pyfunction!(design, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(study, m)?)?;
    m.add_function(wrap_pyfunction!(verify, m)?)?;
    m.add_function(wrap_pyfunction!(export, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_on_worker, m)?)?;
    Ok(())
}
