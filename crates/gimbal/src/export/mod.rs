//! Deployable controllers: a certified design (or the PI of eq 55) written out as a C99 module and
//! a `#![no_std]` Rust crate, with golden vectors from a sampled-data closed-loop run that prove the
//! exported code is the simulated controller.
//!
//! Pipeline position: after [`crate::control`] and [`crate::sim`] (the vectors are a closed-loop
//! run). [`export`] builds everything in memory and checks it (the design's certificate, the
//! sample rate against the closed-loop poles, the law against the simulator's controller, the f32
//! law against the f64 one); [`Export::write`] then writes the directory atomically. The law is in
//! `law`; the templates in `c` and `rust` are this project's own.
//!
//! Output directory `DIR`:
//!
//! ```text
//! DIR/c/gimbal_controller.h, DIR/c/gimbal_controller.c   C99, no dynamic memory, no <math.h>
//! DIR/rust/Cargo.toml, src/lib.rs, tests/vectors.rs,    #![no_std] crate, no alloc, no deps
//!          examples/bench.rs
//! DIR/vectors.csv                                       golden vectors, one row per sample
//! ```
//!
//! ```no_run
//! use gimbal::control::{ControllerKind, ControllerSpec};
//! use gimbal::export::{ExportOptions, Precision, export};
//! use gimbal::sim::paper_experiment;
//! let design = gimbal::config::design::read_design_json("design.json".as_ref())?;
//! let opts = ExportOptions {
//!     sample_rate_hz: 1000.0,
//!     precision: Precision::F64,
//!     controller: ControllerSpec::of(ControllerKind::Ftb),
//!     design_file: Some("design.json".into()),
//!     torque_max: Some([2.0, 2.0]),
//!     gyro_max: None,
//! };
//! let e = export(&design, &paper_experiment(gimbal::control::Channel::Pitch), &opts)?;
//! e.write("out/ctrl".as_ref())?;
//! # Ok::<(), gimbal::error::Error>(())
//! ```

mod c;
pub(crate) mod law;
mod rust;

pub use law::Precision;
pub(crate) use law::{
    DEFAULT_GYRO_MAX, ExportedController, LawKind, LawState, Limits, Real, SampledLaw, Side, Status,
    inputs_of,
};

use crate::control::{Against, ControllerKind, ControllerSpec, DesignUse, Law, Pi, PlantPolicy};
use crate::error::{Error, Result};
use crate::metrics::Metrics;
use crate::sim::{ControllerSample, Experiment, run_experiment, run_experiment_observed};
use crate::synthesis::Design;
use nalgebra::{DMatrix, Matrix2x4, Matrix4, Matrix4x2};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The sample rate must be at least this many times the fastest closed-loop pole's frequency
/// `max |lambda| / (2 pi)`: the usual floor for a sampled-data loop to stay close to the
/// continuous-time one the certificate is about (Franklin, Powell and Workman recommend 20-40 times
/// the bandwidth for smooth response; below about 2 the loop goes unstable).
pub(crate) const MIN_SAMPLES_PER_POLE: f64 = 10.0;

/// The f32 controller replaying the vectors stays within this fraction of the largest |torque|
/// of the f64 simulator's controller.
pub(crate) const F32_TORQUE_BOUND: f64 = 1.0e-4;

/// The closed loop run with the f32 controller: IAE, ISE and max |e| of both channels and the
/// largest x'Rx within this relative tolerance of the f64 run's.
pub(crate) const F32_METRICS_TOLERANCE: f64 = 1.0e-3;

/// What to export.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportOptions {
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Arithmetic of the exported code.
    pub precision: Precision,
    /// The controller ([`crate::control::ControllerSpec`]; no kind: `ftb`): its state feedback on
    /// the design, or a PI (its `kp`, `zero`, or matched to the design). Its `design` key, if any,
    /// must be the design exported.
    pub controller: ControllerSpec,
    /// The design's file: named in the generated files and in error messages.
    pub design_file: Option<PathBuf>,
    /// Torque limit per axis (T_el, T_az), N m; `None` = the design's (`budget.torque_max_nm`), or
    /// none if the design has none.
    pub torque_max: Option<[f64; 2]>,
    /// Gyro range, rad/s (a reading beyond it is a fault); `None` = `DEFAULT_GYRO_MAX`.
    pub gyro_max: Option<f64>,
}

/// Operation counts of one step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct OpCount {
    /// Multiplications.
    pub mul: usize,
    /// Additions and subtractions.
    pub add: usize,
    /// Divisions.
    pub div: usize,
    /// Comparisons (clamps).
    pub cmp: usize,
}

/// The sampled-data closed loop on the design model at one vertex.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VertexLoop {
    /// The largest |lambda| of the continuous closed loop A_j + B_j K_j, 1/s.
    pub fastest_pole: f64,
    /// The spectral radius of the sampled-data closed loop (ZOH plant, forward-Euler integrators).
    pub spectral_radius: f64,
}

/// Everything measured while exporting, for the report.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportSummary {
    /// Rows of vectors.csv (samples).
    pub rows: usize,
    /// The experiment the vectors come from.
    pub experiment: String,
    /// Per-step operations.
    pub ops: OpCount,
    /// Controller state, bytes.
    pub state_bytes: usize,
    /// Constants, bytes.
    pub constant_bytes: usize,
    /// The design model's sampled-data closed loop at each vertex.
    pub vertices: Vec<VertexLoop>,
    /// The lowest sample rate the rule `MIN_SAMPLES_PER_POLE` allows, Hz.
    pub min_rate_hz: f64,
    /// f32 only: max |u_f32 - u_f64| over the vectors, N m, and max |u_f64|.
    pub f32_deviation: Option<(f64, f64)>,
    /// f32 only: the largest relative change of a closed-loop metric (f32 controller against f64).
    pub f32_metrics_change: Option<f64>,
    /// The torque limit (T_el, T_az), N m, and where it comes from.
    pub torque_limit: Option<TorqueLimit>,
    /// The gyro range, rad/s.
    pub gyro_max: f64,
    /// The largest torque per axis on the certificate's region x'Rx < c2^2 (the FTB design),
    /// c2 max_j sqrt(K_j,r R^-1 K_j,r'), N m; `None` for the PI.
    pub certified_torque: Option<[f64; 2]>,
    /// Rows of the vectors from the closed-loop run (the rest are the corner cases).
    pub run_rows: usize,
    /// Rows at which the torque was limited, the scheduling point clamped, a fault reported, a
    /// reset made.
    pub corners: CornerCount,
}

/// What the golden vectors exercise, in rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CornerCount {
    /// Rows with status saturated.
    pub saturated: usize,
    /// Rows whose scheduling point lies outside the box (clamped).
    pub clamped: usize,
    /// Rows with a fault status.
    pub faults: usize,
    /// Rows that reset the controller first.
    pub resets: usize,
}

/// A finished export, in memory.
#[derive(Debug, Clone, PartialEq)]
pub struct Export {
    /// The law the files implement.
    pub law: SampledLaw,
    /// The precision.
    pub precision: Precision,
    /// The files, relative to the output directory.
    pub files: Vec<(PathBuf, String)>,
    /// What was measured.
    pub summary: ExportSummary,
}

impl Export {
    /// Writes the files under `dir` (see [`crate::io::write_tree`]: a new directory appears whole or
    /// not at all).
    pub fn write(&self, dir: &Path) -> Result<()> {
        let files: Vec<(PathBuf, &[u8])> =
            self.files.iter().map(|(p, s)| (p.clone(), s.as_bytes())).collect();
        crate::io::write_tree(dir, &files)
    }
}

fn input(field: &str, why: String) -> Error {
    Error::input(None, field, why)
}

/// The PI of eq 55 as a gain on the design state [z_y, e_y, z_z, e_z] (its own state is -z, its
/// error -e: the same loop).
fn pi_gain(p: &Pi) -> Matrix2x4<f64> {
    let (kp, z) = (p.kp(), p.zero());
    Matrix2x4::new(-kp[0] * z[0], -kp[0], 0.0, 0.0, 0.0, 0.0, -kp[1] * z[1], -kp[1])
}

/// The sampled-data closed loop at one vertex: the plant held over Ts (ZOH), the controller's
/// integrators z_c advanced by forward Euler, u = K [z_c,y, e_y, z_c,z, e_z]. The plant's own
/// integral states are left out when A does not depend on them (they are then unobservable
/// integrators with eigenvalue 1 that the controller never reads).
fn vertex_loop(a: &Matrix4<f64>, b: &Matrix4x2<f64>, k: &Matrix2x4<f64>, ts: f64) -> VertexLoop {
    let acl = a + b * k;
    let fastest_pole = acl.complex_eigenvalues().iter().map(|z| z.norm()).fold(0.0, f64::max);
    let z_free = (0..4).all(|r| a[(r, 0)] == 0.0 && a[(r, 2)] == 0.0);
    let plant: Vec<usize> = if z_free { vec![1, 3] } else { vec![0, 1, 2, 3] };
    let np = plant.len();
    // [Phi Gamma; 0 I] = exp([A B; 0 0] Ts) on the plant states kept
    let mut m = DMatrix::<f64>::zeros(np + 2, np + 2);
    for (i, &r) in plant.iter().enumerate() {
        for (j, &c) in plant.iter().enumerate() {
            m[(i, j)] = a[(r, c)] * ts;
        }
        m[(i, np)] = b[(r, 0)] * ts;
        m[(i, np + 1)] = b[(r, 1)] * ts;
    }
    let e = m.exp();
    let phi = e.view((0, 0), (np, np)).into_owned();
    let gamma = e.view((0, np), (np, 2)).into_owned();
    let pos = |state: usize| plant.iter().position(|&r| r == state).expect("rate states are kept");
    // u = Ke x_plant + Kz z_c
    let mut ke = DMatrix::<f64>::zeros(2, np);
    for r in 0..2 {
        ke[(r, pos(1))] = k[(r, 1)];
        ke[(r, pos(3))] = k[(r, 3)];
    }
    let kz = DMatrix::from_row_slice(2, 2, &[k[(0, 0)], k[(0, 2)], k[(1, 0)], k[(1, 2)]]);
    let mut s = DMatrix::<f64>::zeros(np + 2, np + 2);
    s.view_mut((0, 0), (np, np)).copy_from(&(&phi + &gamma * &ke));
    s.view_mut((0, np), (np, 2)).copy_from(&(&gamma * &kz));
    s[(np, pos(1))] = ts;
    s[(np + 1, pos(3))] = ts;
    s[(np, np)] = 1.0;
    s[(np + 1, np + 1)] = 1.0;
    let spectral_radius = s.complex_eigenvalues().iter().map(|z| z.norm()).fold(0.0, f64::max);
    VertexLoop { fastest_pole, spectral_radius }
}

/// Checks the sample rate against the closed-loop poles of the design model at every vertex.
fn check_rate(design: &Design, gains: &[Matrix2x4<f64>], rate: f64) -> Result<(Vec<VertexLoop>, f64)> {
    let poly = design.polytope()?;
    let ts = 1.0 / rate;
    let loops: Vec<VertexLoop> =
        poly.vertices.iter().zip(gains.iter().cycle()).map(|(v, k)| vertex_loop(&v.a, &v.b, k, ts)).collect();
    let (j, fastest) = loops
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.fastest_pole.total_cmp(&b.1.fastest_pole))
        .map(|(j, l)| (j, l.fastest_pole))
        .unwrap_or((0, 0.0));
    let min_rate = MIN_SAMPLES_PER_POLE * fastest / (2.0 * std::f64::consts::PI);
    let worst = loops.iter().map(|l| l.spectral_radius).fold(0.0, f64::max);
    if rate < min_rate || worst >= 1.0 {
        let rate = crate::float::fmt_f64(rate);
        return Err(input(
            "sample_rate_hz",
            format!(
                "{rate} Hz is too low for the closed-loop poles: the fastest pole of the design model's closed \
                 loop, |lambda| = {fastest:.4} 1/s at vertex {} ({:.4} Hz), needs at least {MIN_SAMPLES_PER_POLE} \
                 samples per its period, {min_rate:.4} Hz, for the sampled-data loop to behave like the \
                 certified continuous one; at {rate} Hz the sampled loop's spectral radius is {worst:.6}{}",
                j + 1,
                fastest / (2.0 * std::f64::consts::PI),
                if worst >= 1.0 { " (>= 1: unstable)" } else { "" }
            ),
        ));
    }
    Ok((loops, min_rate))
}

/// Builds the export of `design` (see the module documentation): checks, the golden vectors from
/// `experiment` run sampled at the export's rate with the simulator's controller, the generated
/// files.
///
/// # Errors
/// [`Error::Input`] for a design that is not certified or not exportable, a bad or too low sample
/// rate; [`Error::Numerical`] if the law does not reproduce the simulator's controller (a bug) or
/// the f32 law misses its stated bounds.
pub fn export(design: &Design, experiment: &Experiment, opts: &ExportOptions) -> Result<Export> {
    let rate = opts.sample_rate_hz;
    if !(rate.is_finite() && rate > 0.0) {
        return Err(input(
            "sample_rate_hz",
            format!("must be a finite rate > 0 Hz, got {}", crate::float::fmt_f64(rate)),
        ));
    }
    let file = opts.design_file.as_deref();
    estimate(experiment, rate)?.check()?;
    if !design.certificate.certified {
        return Err(Error::input(
            file,
            "certificate.certified",
            "the design is not certified: only a design whose certificate passed the independent check is \
             exported",
        ));
    }
    let b = design.settings.bounds();
    let box_empty = !(b.omega_ax0 >= 0.0 && b.omega_ay0 >= 0.0 && b.theta.min <= b.theta.max);
    if box_empty {
        return Err(Error::input(
            file,
            "settings",
            format!(
                "the scheduling box is empty (omega_ax0 = {}, omega_ay0 = {}, theta = [{}, {}]): nothing to \
                 schedule over",
                b.omega_ax0, b.omega_ay0, b.theta.min, b.theta.max
            ),
        ));
    }
    let ts = 1.0 / rate;
    let (torque_limit, limits) = limits_of(design, opts, file)?;
    let built = export_controller(design, experiment, opts)?;
    let reference = built.controller();
    let (law, gains): (SampledLaw, Vec<Matrix2x4<f64>>) = match &built.law {
        Law::StateFeedback(k) => (SampledLaw::scheduled(k, ts)?, k.gains().to_vec()),
        Law::Pi(p) => (SampledLaw::pi(p, ts), vec![pi_gain(p)]),
    };
    let law = law.with_limits(limits);
    let (vertices, min_rate_hz) = check_rate(design, &gains, rate)?;
    let certified_torque = match &built.law {
        Law::StateFeedback(_) => certified_torque(&crate::synthesis::FtbDesign::from_design(design)?),
        Law::Pi(_) => None,
    };

    // The golden run: the simulator's own controller, sampled at the export's rate, on motors
    // limited as the law is (the simulator's sampled controllers then integrate conditionally).
    let mut exp = experiment.clone();
    exp.sampling = crate::control::Sampling::Sampled { rate_hz: rate };
    exp.hardware.motor_limit = crate::control::MotorLimit {
        elevation: limits.torque_max.map(|m| m[0]),
        azimuth: limits.torque_max.map(|m| m[1]),
    };
    let mut samples: Vec<ControllerSample> = Vec::new();
    let run64 = run_experiment_observed(&exp, reference, &mut |s| samples.push(*s))?;
    let mut rows = replay(&law, opts.precision, &exp.hardware.motor_limit, &samples)?;
    let run_rows = rows.len();
    rows.extend(corner_rows(&law, opts.precision, reference, &exp.hardware.motor_limit, rows.len() as u64)?);
    let corners = count_corners(&law, &rows);

    let (mut f32_deviation, mut f32_metrics_change) = (None, None);
    if opts.precision == Precision::F32 {
        let dev =
            rows.iter().map(|r| (r.u[0] - r.sim[0]).abs().max((r.u[1] - r.sim[1]).abs())).fold(0.0, f64::max);
        let peak = rows.iter().map(|r| r.sim[0].abs().max(r.sim[1].abs())).fold(0.0, f64::max);
        if dev > F32_TORQUE_BOUND * peak {
            return Err(Error::Numerical(format!(
                "the f32 controller deviates from the f64 one by {dev:.3e} N m over the vectors, more than the \
                 bound {F32_TORQUE_BOUND} x {peak:.4} N m"
            )));
        }
        f32_deviation = Some((dev, peak));
        let c32 = ExportedController::new(reference.name(), law.clone(), Precision::F32);
        let run32 = run_experiment(&exp, &c32)?;
        let change = metrics_change(&run64.metrics, &run32.metrics);
        if change > F32_METRICS_TOLERANCE {
            return Err(Error::Numerical(format!(
                "the closed loop with the f32 controller changes a metric by {change:.3e} (relative), more than \
                 {F32_METRICS_TOLERANCE}"
            )));
        }
        f32_metrics_change = Some(change);
    }

    let ops = op_count(&law, opts.precision);
    let (state_bytes, constant_bytes) = sizes(&law, opts.precision);
    let summary = ExportSummary {
        rows: rows.len(),
        experiment: exp.scenario.name.clone(),
        ops,
        state_bytes,
        constant_bytes,
        vertices,
        min_rate_hz,
        f32_deviation,
        f32_metrics_change,
        torque_limit,
        gyro_max: limits.gyro_max,
        certified_torque,
        run_rows,
        corners,
    };
    let meta = Meta {
        source: file.map(|f| f.display().to_string()).unwrap_or_else(|| "(in memory)".into()),
        controller: reference.name().to_string(),
        rate_hz: rate,
        experiment: exp.scenario.name.clone(),
        version: env!("CARGO_PKG_VERSION"),
        gimbal: design.settings.gimbal.clone(),
    };
    let vectors = vectors_csv(&law, opts.precision, &rows);
    let mut files = vec![
        (PathBuf::from("c/gimbal_controller.h"), c::header(&law, opts.precision, &meta, &summary)),
        (PathBuf::from("c/gimbal_controller.c"), c::source(&law, opts.precision, &meta)),
        (PathBuf::from("vectors.csv"), vectors),
    ];
    files.extend(rust::crate_files(&law, opts.precision, &meta, &summary));
    Ok(Export { law, precision: opts.precision, files, summary })
}

/// The controller of `opts` built on `design` for the plant of `experiment` (the one plant rule:
/// the golden vectors run the design on the gimbal it was made for).
fn export_controller(
    design: &Design,
    experiment: &Experiment,
    opts: &ExportOptions,
) -> Result<crate::control::BuiltController> {
    let file = opts.design_file.as_deref();
    let spec = &opts.controller;
    let kind = spec.kind.unwrap_or(ControllerKind::Ftb);
    // the export's rate is the one sample rate: a scenario's other rate would be silently dropped
    let scenario_rate = match experiment.sampling {
        crate::control::Sampling::Sampled { rate_hz } => Some(rate_hz),
        crate::control::Sampling::Continuous => spec.sample_rate_hz,
    };
    if let Some(r) = scenario_rate
        && r != opts.sample_rate_hz
    {
        return Err(input(
            "controller.sample_rate_hz",
            format!(
                "the scenario's controller is sampled at {} Hz, but the export is at --sample-rate-hz {} Hz: \
                 give one rate (remove sample_rate_hz from the scenario, or export at its rate)",
                crate::float::fmt_f64(r),
                crate::float::fmt_f64(opts.sample_rate_hz)
            ),
        ));
    }
    if kind.def().design == DesignUse::Eq48 {
        return Err(input(
            "controller.kind",
            format!(
                "`{}` has no certificate: the export writes the state feedback of the certified design given, or \
                 a PI",
                kind.name()
            ),
        ));
    }
    if spec.compensation.is_some() {
        return Err(input(
            "controller.compensation",
            "the export writes the feedback law only: the friction and base-motion feed-forward is not exported \
             (yet); remove the section to export the law without it"
                .to_string(),
        ));
    }
    if let (Some(named), Some(given)) = (&spec.design, file)
        && std::fs::canonicalize(named).ok() != std::fs::canonicalize(given).ok()
    {
        return Err(input(
            "controller.design",
            format!(
                "names {}, but the design exported is {}: the exported law is the given design's",
                named.display(),
                given.display()
            ),
        ));
    }
    let ftb = crate::synthesis::FtbDesign::from_design(design)?;
    let label = file.map(|f| f.display().to_string()).unwrap_or_else(|| "the design".into());
    let with = Against {
        design: Some((&ftb, &label)),
        mismatch: PlantPolicy::Refuse(
            "the golden vectors run the design on its own gimbal: give a scenario of it",
        ),
        ..Against::plant(&experiment.scenario.gimbal.params)
    };
    ControllerSpec { kind: Some(kind), design: None, ..spec.clone() }.build(kind.name(), &with)
}

/// Memory of one golden-vector row at the peak (the run's sample, the replayed row, its CSV text
/// and the file's copy), bytes; measured: docs/robustness.md, "Resource estimates".
const VECTOR_ROW_BYTES: f64 = 700.0;

/// The resource estimate of an export at `rate_hz` (see [`crate::limits::Estimate`]): one
/// golden-vector row per sample of the run, at most [`crate::limits::MAX_VECTOR_ROWS`].
pub(crate) fn estimate(experiment: &Experiment, rate_hz: f64) -> Result<crate::limits::Estimate> {
    let duration = experiment.scenario.timing.duration();
    let rows = (duration * rate_hz).ceil() + 1.0;
    let max = crate::limits::MAX_VECTOR_ROWS;
    let fits = ((max - 1.0) / duration).floor();
    Ok(crate::limits::Estimate::new().part(
        "golden-vector rows",
        format!(
            "--sample-rate-hz {} x the {} s of `{}`",
            crate::float::fmt_f64(rate_hz),
            crate::float::fmt_f64(duration),
            experiment.scenario.name
        ),
        rows,
        (max, "MAX_VECTOR_ROWS"),
        VECTOR_ROW_BYTES,
        format!(
            "--sample-rate-hz {} fits with this scenario, or a shorter scenario",
            crate::float::fmt_f64(fits)
        ),
    ))
}

/// Where the generated files say they come from.
pub(crate) struct Meta {
    pub source: String,
    pub controller: String,
    pub rate_hz: f64,
    pub experiment: String,
    pub version: &'static str,
    pub gimbal: String,
}

impl Meta {
    /// One line for the generated files' headers.
    pub(crate) fn provenance(&self) -> String {
        format!(
            "generated by gimbal {} `export` from design {} (gimbal {}), controller `{}`, {} Hz; golden \
             vectors from a sampled-data run of `{}`",
            self.version, self.source, self.gimbal, self.controller, self.rate_hz, self.experiment
        )
    }
}

/// One row of the golden vectors.
struct Row {
    k: u64,
    t: f64,
    /// The controller is reset (`gimbal_ctrl_init`) before this row's step.
    reset: bool,
    gyro: [f64; 2],
    cmd: [f64; 2],
    base: [f64; 3],
    /// The exported controller's output in its precision (widened, exact).
    u: [f64; 2],
    /// Its status.
    status: Status,
    /// The simulator's controller (f64), after the torque limit.
    sim: [f64; 2],
}

/// One step of the law in the export's precision on f64 inputs (rounded once), widened.
fn step_in(
    law: &SampledLaw,
    precision: Precision,
    s64: &mut LawState<f64>,
    s32: &mut LawState<f32>,
    (gyro, cmd, base): ([f64; 2], [f64; 2], [f64; 3]),
) -> ([f64; 2], Status) {
    match precision {
        Precision::F64 => law.step(s64, gyro, cmd, base),
        Precision::F32 => {
            let (u, st) = law.step(s32, gyro.map(f32::of), cmd.map(f32::of), base.map(f32::of));
            (u.map(f64::from), st)
        }
    }
}

fn mismatch(k: u64, t: f64, u: [f64; 2], sim: [f64; 2]) -> Error {
    Error::Numerical(format!(
        "internal check failed: the exported law gives {u:?} N m at sample {k} (t = {t} s), the simulator's \
         controller {sim:?} N m"
    ))
}

fn same_bits(a: [f64; 2], b: [f64; 2]) -> bool {
    a[0].to_bits() == b[0].to_bits() && a[1].to_bits() == b[1].to_bits()
}

/// Replays the run's samples through the law; in f64 every output must be the simulator's (after
/// the motor limit), bit for bit.
fn replay(
    law: &SampledLaw,
    precision: Precision,
    motor: &crate::control::MotorLimit,
    samples: &[ControllerSample],
) -> Result<Vec<Row>> {
    let (mut s64, mut s32) = (LawState::<f64>::default(), LawState::<f32>::default());
    let mut rows = Vec::with_capacity(samples.len());
    for s in samples {
        let (gyro, cmd, base) = inputs_of(&s.measurement, &s.command);
        let lim = motor.apply(s.torque);
        let sim = [lim.elevation, lim.azimuth];
        let (u, status) = step_in(law, precision, &mut s64, &mut s32, (gyro, cmd, base));
        if precision == Precision::F64 && !same_bits(u, sim) {
            return Err(mismatch(s.k, s.t, u, sim));
        }
        rows.push(Row { k: s.k, t: s.t, reset: false, gyro, cmd, base, u, status, sim });
    }
    Ok(rows)
}

/// One corner row's inputs: reset first, gyro, cmd, base.
type CornerInput = (bool, [f64; 2], [f64; 2], [f64; 3]);

/// A torque limit (T_el, T_az), N m, and where it comes from.
type TorqueLimit = ([f64; 2], String);

/// The inputs of the corner cases after the closed-loop run: (reset first, gyro, cmd, base).
/// A reset, the scheduling point swept to twice the box on every scheduled side (the clamp), an
/// error large enough to saturate either way and back (the anti-windup), one-sample faults (1e6
/// rad/s, NaN, -inf, beyond the range, at the range, a NaN command and scheduling input) each
/// followed by good samples (the recovery), and a reset in the middle of a run.
fn corner_inputs(law: &SampledLaw) -> Vec<CornerInput> {
    let sides = match &law.kind {
        LawKind::Scheduled { sides, .. } => *sides,
        LawKind::Pi { .. } => [Side { lo: -0.5, hi: 0.5, width: 1.0 }; 3],
    };
    let mid = |i: usize| 0.5 * (sides[i].lo + sides[i].hi);
    let centre = [mid(0), mid(1), mid(2)];
    let g = law.limits.gyro_max;
    let mut v = Vec::new();
    // the clamp: from 2x below to 2x above each side (omega_ay and theta the other way round)
    for i in 0..200 {
        let f = -2.0 + 4.0 * i as f64 / 199.0;
        let at = |s: usize, f: f64| {
            let half = 0.5 * (sides[s].hi - sides[s].lo).max(0.5);
            mid(s) + f * half
        };
        v.push((i == 0, [0.01, -0.01], [0.0, 0.0], [at(0, f), at(1, -f), at(2, -f)]));
    }
    // saturation both ways, then back inside
    for i in 0..250 {
        let e = if i < 100 {
            0.2
        } else if i < 200 {
            -0.2
        } else {
            0.001
        };
        v.push((false, [e, -e], [0.0, 0.0], centre));
    }
    // one-sample faults, each followed by good samples
    let good = |v: &mut Vec<_>, n: usize| {
        for i in 0..n {
            v.push((false, [0.005 + 1e-4 * i as f64, -0.003], [0.001, 0.0], centre));
        }
    };
    good(&mut v, 20);
    for bad in [
        ([1e6, 0.0], [0.0, 0.0], centre),
        ([f64::NAN, 0.0], [0.0, 0.0], centre),
        ([0.0, f64::NEG_INFINITY], [0.0, 0.0], centre),
        ([1.5 * g, 0.0], [0.0, 0.0], centre),
        ([g, -g], [0.0, 0.0], centre),
        ([0.005, -0.003], [f64::NAN, 0.0], centre),
        ([0.005, -0.003], [0.0, 0.0], [centre[0], f64::INFINITY, centre[2]]),
    ] {
        v.push((false, bad.0, bad.1, bad.2));
        good(&mut v, 20);
    }
    // a reset in the middle of a run
    v.push((true, [0.02, 0.01], [0.0, 0.0], centre));
    good(&mut v, 50);
    v
}

/// The corner rows: the law on [`corner_inputs`], rows numbered from `k0`; in f64 each good row
/// checked against the simulator's controller (sampled, after the motor limit, with its
/// anti-windup; at psi = 0, where eqs 53-54 give the base rates unchanged), each faulty row
/// against the documented policy (zero torque, state held).
fn corner_rows(
    law: &SampledLaw,
    precision: Precision,
    reference: &dyn crate::control::Controller,
    motor: &crate::control::MotorLimit,
    k0: u64,
) -> Result<Vec<Row>> {
    use crate::control::{ControllerState, Measurement, RateCommand};
    let (mut s64, mut s32) = (LawState::<f64>::default(), LawState::<f32>::default());
    // the run's final state is not needed: the corners start with a reset
    let mut xc = ControllerState::zeros();
    let mut rows = vec![];
    for (i, (reset, gyro, cmd, base)) in corner_inputs(law).into_iter().enumerate() {
        let k = k0 + i as u64;
        let t = k as f64 * law.ts;
        if reset {
            s64 = LawState::default();
            s32 = LawState::default();
            xc = ControllerState::zeros();
        }
        let (u, status) = step_in(law, precision, &mut s64, &mut s32, (gyro, cmd, base));
        let sim = if law.check(gyro, cmd, base).is_fault() {
            [0.0; 2]
        } else {
            let m = Measurement {
                omega_ey: gyro[0],
                omega_ez: gyro[1],
                base_omega: nalgebra::Vector3::new(base[0], base[1], 0.0),
                psi: 0.0,
                theta: base[2],
            };
            let c = RateCommand { omega_ey: cmd[0], omega_ez: cmd[1] };
            let (raw, next) = reference.sample(&xc, &m, &c, law.ts, motor);
            xc = next;
            let lim = motor.apply(raw);
            [lim.elevation, lim.azimuth]
        };
        if precision == Precision::F64
            && (!same_bits(u, sim)
                || s64.z[0].to_bits() != xc[0].to_bits()
                || s64.z[1].to_bits() != xc[2].to_bits())
        {
            return Err(mismatch(k, t, u, sim));
        }
        rows.push(Row { k, t, reset, gyro, cmd, base, u, status, sim });
    }
    Ok(rows)
}

/// What the rows exercise.
fn count_corners(law: &SampledLaw, rows: &[Row]) -> CornerCount {
    let clamped = |b: &[f64; 3]| match &law.kind {
        LawKind::Scheduled { sides, .. } => {
            sides.iter().zip(b).any(|(s, v)| s.scheduled() && v.is_finite() && (*v < s.lo || *v > s.hi))
        }
        LawKind::Pi { .. } => false,
    };
    CornerCount {
        saturated: rows.iter().filter(|r| r.status == Status::Saturated).count(),
        clamped: rows.iter().filter(|r| clamped(&r.base)).count(),
        faults: rows.iter().filter(|r| r.status.is_fault()).count(),
        resets: rows.iter().filter(|r| r.reset).count(),
    }
}

/// The torque limit and gyro range of an export: `--torque-max` (opts), else the design's
/// `budget.torque_max_nm` (the motors' peak torques), else none.
fn limits_of(
    design: &Design,
    opts: &ExportOptions,
    file: Option<&Path>,
) -> Result<(Option<TorqueLimit>, Limits)> {
    let torque = match (opts.torque_max, &design.budget) {
        (Some(t), _) => {
            if let Some(v) = t.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
                return Err(input(
                    "--torque-max",
                    format!("every entry must be a finite torque > 0 N m, got {v}"),
                ));
            }
            Some((t, "--torque-max".to_string()))
        }
        (None, Some(b)) => {
            let t = b.bounds.torque_max;
            if let Some(v) = t.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
                return Err(Error::input(
                    file,
                    "budget.bounds.torque_max",
                    format!(
                        "the design's torque limit must be > 0 N m on both axes to be exported, got {v}; give \
                         --torque-max"
                    ),
                ));
            }
            Some((t, "the design's budget.torque_max_nm".to_string()))
        }
        (None, None) => None,
    };
    let gyro_max = opts.gyro_max.unwrap_or(DEFAULT_GYRO_MAX);
    if !(gyro_max.is_finite() && gyro_max > 0.0) {
        return Err(input(
            "--gyro-range-deg-s",
            format!("must be a finite rate > 0 deg/s, got {}", gyro_max.to_degrees()),
        ));
    }
    Ok((torque.clone(), Limits { torque_max: torque.map(|t| t.0), gyro_max }))
}

/// The largest torque of each axis on the FTB certificate's region {x : x'Rx < c2^2}: the law is
/// a convex combination of the vertex gains, so |K(p)_r x| <= max_j |K_j,r x| <= c2 max_j
/// sqrt(K_j,r R^-1 K_j,r'), N m. `None` if R is not invertible.
fn certified_torque(d: &crate::synthesis::FtbDesign) -> Option<[f64; 2]> {
    let r_inv = d.r.try_inverse()?;
    let mut out = [0.0f64; 2];
    for k in &d.gains {
        for (r, o) in out.iter_mut().enumerate() {
            let row = k.row(r);
            *o = o.max(d.c2 * (row * r_inv * row.transpose())[0].max(0.0).sqrt());
        }
    }
    Some(out)
}

fn metrics_change(a: &Metrics, b: &Metrics) -> f64 {
    let mut pairs = vec![];
    for (x, y) in [(&a.pitch, &b.pitch), (&a.yaw, &b.yaw)] {
        pairs.extend([(x.iae, y.iae), (x.ise, y.ise), (x.max_abs, y.max_abs)]);
    }
    if let (Some(x), Some(y)) = (&a.ftb, &b.ftb) {
        pairs.push((x.max_xrx, y.max_xrx));
    }
    pairs.iter().map(|(x, y)| (x - y).abs() / x.abs().max(f64::MIN_POSITIVE)).fold(0.0, f64::max)
}

/// The vectors' columns: the sample, whether the controller is reset first, the inputs, then the
/// exported controller's torques and status (which the generated code must reproduce exactly),
/// then (f32) the simulator's f64 torques.
fn vectors_csv(law: &SampledLaw, precision: Precision, rows: &[Row]) -> String {
    let theta = law.schedules_theta();
    let mut s = String::with_capacity(rows.len() * 230);
    s.push_str("k,t,reset,gyro_y,gyro_z,cmd_y,cmd_z,base_ax,base_ay");
    if theta {
        s.push_str(",theta");
    }
    s.push_str(",torque_el,torque_az,status");
    if precision == Precision::F32 {
        s.push_str(",sim_el,sim_az");
    }
    s.push('\n');
    for r in rows {
        let _ = write!(
            s,
            "{},{},{},{},{},{},{},{},{}",
            r.k,
            r.t,
            u8::from(r.reset),
            r.gyro[0],
            r.gyro[1],
            r.cmd[0],
            r.cmd[1],
            r.base[0],
            r.base[1]
        );
        if theta {
            let _ = write!(s, ",{}", r.base[2]);
        }
        let _ = write!(s, ",{},{},{}", r.u[0], r.u[1], r.status.code());
        if precision == Precision::F32 {
            let _ = write!(s, ",{},{}", r.sim[0], r.sim[1]);
        }
        s.push('\n');
    }
    s
}

/// The scheduled sides of a law (omega_ax, omega_ay, theta order) with their index.
pub(crate) fn scheduled_sides(sides: &[Side; 3]) -> Vec<(usize, Side)> {
    sides.iter().copied().enumerate().filter(|(_, s)| s.scheduled()).collect()
}

/// Operations per step of the generated code (a normal sample: the input checks, the law, the
/// limit and the integrators; `cmp` counts every comparison, the checks' included).
pub(crate) fn op_count(law: &SampledLaw, precision: Precision) -> OpCount {
    let limited = law.limits.torque_max.is_some();
    // the checks: 4 for the gyro range, 2 per other input
    let checks = 4 + 2 * (2 + law.base_len());
    // per axis with a limit: the push product, 4 comparisons for the status and the anti-windup,
    // 2 for the clamp (negations not counted)
    let (lim_mul, lim_cmp) = if limited { (2, 12) } else { (0, 0) };
    // the integrator: one addition, or Kahan's four in f32
    let int_add = if precision == Precision::F32 { 8 } else { 2 };
    match &law.kind {
        LawKind::Scheduled { gains, sides } => {
            let n = gains.len();
            let s = scheduled_sides(sides).len();
            OpCount {
                // weights (products of s factors), blend, output, integrator update
                mul: n * s.saturating_sub(1) + 8 * n + 8 + 2 + lim_mul,
                // errors, (v - lo) and (1 - l) per side, blend, output, update
                add: 2 + 2 * s + 8 * n + 6 + int_add,
                div: s,
                cmp: 4 * s + checks + lim_cmp,
            }
        }
        LawKind::Pi { .. } => OpCount { mul: 6 + lim_mul, add: 4 + int_add, div: 0, cmp: checks + lim_cmp },
    }
}

/// (state, constants) in bytes.
pub(crate) fn sizes(law: &SampledLaw, precision: Precision) -> (usize, usize) {
    let w = match precision {
        Precision::F64 => 8,
        Precision::F32 => 4,
    };
    // Ts, the gyro range and the largest finite value; the torque limits
    let common = 3 + if law.limits.torque_max.is_some() { 2 } else { 0 };
    let constants = match &law.kind {
        LawKind::Scheduled { gains, sides } => 8 * gains.len() + 3 * scheduled_sides(sides).len(),
        LawKind::Pi { .. } => 4,
    } + common;
    // z, and in f32 its compensation
    let state = if precision == Precision::F32 { 4 } else { 2 };
    (state * w, constants * w)
}

/// A floating-point literal that parses back to `v` exactly in C and Rust (shortest round trip).
pub(crate) fn literal(v: f64, precision: Precision) -> String {
    match precision {
        Precision::F64 => format!("{v:?}"),
        Precision::F32 => format!("{:?}", v as f32),
    }
}
