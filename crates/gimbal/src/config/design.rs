//! The design file: the FTB state-feedback design problem of the paper's sec. 3, as TOML.
//!
//! Every key is optional; a missing key takes the paper's setting (Table 1, eqs 48-52, sec. 3),
//! completed by our documented choices for the two values the paper does not state (theta and
//! alpha, see `docs/synthesis.md`). An empty file is therefore the paper's design problem, the
//! same as running `gimbal design` without `--config`. `examples/design-paper.toml` writes it out.
//!
//! ```toml
//! gimbal = "paper"          # built-in Table 1, or a path to a gimbal file (relative to this file)
//! form = "paper"            # LPV form: "paper" (eqs 23, 25 as printed) or "derived"
//! omega_ax0 = 0.5           # half-width of the omega_ax range, rad/s (eq 29)
//! omega_ay0 = 0.5           # half-width of the omega_ay range, rad/s (eq 30)
//! theta_deg = 20.0          # fixed elevation, deg; or theta_min_deg and theta_max_deg (8 vertices)
//! c1 = 1.0                  # x(0)' R x(0) <= c1^2
//! c2 = 165.0                # x(t)' R x(t) < c2^2 on [0, T]
//! T = 13.0                  # s
//! d = 1.0                   # int_0^T w'w dt <= d^2
//! alpha = 0.2               # 1/s
//! R = "identity"            # or a 4 x 4 list of lists, symmetric positive definite
//! mode = "feasibility"      # "feasibility" | "max-margin" | "min-c2" | "analysis" | "min-gamma" | "max-decay"
//! scheduling = "exact"      # "exact" (polytope weights) | "paper" (eqs 49-52)
//! gain_bound = 200.0        # optional: ||K_j||_2 <= gain_bound (N m s/rad)
//! gains = "paper"           # analysis mode only: "paper" (eq 48) or a list of 2 x 4 matrices
//!
//! [stability]               # optional: also certify a decay rate
//! decay_rate = 0.0          # 1/s
//!
//! [pole_region]             # optional (Chilali-Gahinet LMI regions, docs/synthesis.md sec. 13)
//! min_damping = 0.5         # every frozen closed-loop pole with damping >= 0.5
//! max_frequency = 300.0     # and |lambda| <= 300 rad/s
//! sample_rate_hz = 1000.0   # the controller's: max_frequency defaults to 2 pi f_s / 20
//!
//! [hinf]                    # optional: L2 gain from w (N m) to z (rad/s), bounded real lemma
//! gamma = 2.0               # the bound; mode = "min-gamma": absent, minimised
//! backoff = 1.1             # min-gamma: deploy at backoff * gamma_min
//! outputs = [1, 3]          # states in z (0-based): omega_ey, omega_ez
//!
//! [decay_search]            # mode = "max-decay": bisection on [stability] decay_rate (the floor)
//! max = 100.0               # 1/s; default: the disk radius, else 1000
//! backoff = 0.9             # deploy at backoff * sigma_max
//! rel_tol = 0.01
//!
//! [alpha_search]            # min-c2 and analysis modes
//! min = 0.0
//! max = 0.78                # default: 0.999 ln(c2^2/c1^2)/T
//! grid = 12
//! refine = 12
//!
//! [budget]                 # optional: derive d from physical bounds (then no `d`)
//! elevation_deg = [-2.0, 32.0]   # joint angles the runs stay within, deg
//! azimuth_deg = [-2.0, 32.0]
//! base_rate_deg_s = [3.0, 3.0, 3.0]  # amplitude bound of p, q, r
//! base_frequency_hz = 3.0        # highest base-motion frequency
//! command_rate_deg_s = [6.0, 6.0]    # |cmd_ey|, |cmd_ez|
//! command_accel_deg_s2 = [6.0, 6.0]
//! torque_max_nm = [2.0, 2.0]     # the motors' peak torques
//! coulomb_nm = [0.75, 0.75]      # default: the gimbal's
//! cable_nm_per_rad = [0.1, 0.1]  # default: the gimbal's
//!
//! [tolerance]              # optional: derive R and c2 = 1 (then no `R`, no `c2`; c1 default 0.01)
//! peak_error_deg_s = [20.0, 20.0]    # |e_y|, |e_z| guaranteed while x'Rx <= c2^2
//! integral_deg = [260.0, 260.0]      # bound on the error integrals; default peak x T
//!
//! [loop]                   # optional: the loop as it runs; the tool then searches the synthesis's
//! sample_rate_hz = 1000.0        # knobs (mode, c1, alpha, pole region) itself (docs/synthesis.md sec. 16)
//! computation_delay_samples = 1  # torque computed at sample k applied at k + 1
//! phase_margin_deg = 45.0        # on each axis, the sampled loop with the delay, every vertex
//! gain_margin_db = 6.0
//! torque_max_nm = [2.0, 2.0]     # peak motor torque in every run (and [budget]'s default)
//! max_crossover_hz = 80.0        # optional: a structural mode caps the bandwidth
//!
//! [solver]
//! margin = 1e-6             # strict inequalities F > 0 become F >= margin I
//! max_iter = 200
//! tol = 1e-8
//! time_limit_s = 10.0       # optional
//! radius = 1e4              # max-margin mode: ||unknowns||_2 <= radius
//! bandwidth = 20.0          # optional: also scale time by it, rad/s (docs/synthesis.md sec. 12)
//! verbose = false
//! ```

use super::{check, in_file, read_toml};
use crate::config::gimbal::load_gimbal;
use crate::error::{Error, Result};
use crate::lpv::{LpvForm, SchedulingBox, ThetaRange};
use crate::synthesis::Design;
use crate::synthesis::budget::{PhysicalBounds, Tolerance, derive_budget, guaranteed_peak};
use crate::synthesis::loop_spec::LoopSpec;
use crate::synthesis::spec::{
    AlphaSearch, DecaySearch, FtbSpec, Hinf, Mode, PAPER_ALPHA, PAPER_C1, PAPER_C2, PAPER_D, PAPER_OMEGA0,
    PAPER_T, PoleRegion, Scheduling, SolverOptions, Stability, SynthesisOptions, gain_to_dmatrix,
};

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `[budget]` table: physical bounds in the units people use (deg, deg/s, Hz, N m), turned
/// into [`PhysicalBounds`] (SI) by [`DesignFile::resolve`].
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct BudgetFile {
    /// Coulomb level per joint, N m (default: the gimbal's).
    pub coulomb_nm: Option<[f64; 2]>,
    /// Cable stiffness per joint, N m/rad (default: the gimbal's).
    pub cable_nm_per_rad: Option<[f64; 2]>,
    /// Elevation joint range of the runs, deg.
    pub elevation_deg: [f64; 2],
    /// Azimuth joint range of the runs, deg.
    pub azimuth_deg: [f64; 2],
    /// Amplitude bound of each base rate (p, q, r), deg/s.
    pub base_rate_deg_s: [f64; 3],
    /// The highest base-motion frequency, Hz.
    pub base_frequency_hz: f64,
    /// Bound on |cmd_ey|, |cmd_ez|, deg/s.
    pub command_rate_deg_s: [f64; 2],
    /// Bound on the commands' derivatives, deg/s^2.
    pub command_accel_deg_s2: [f64; 2],
    /// The motors' peak torques, N m (default: `[loop] torque_max_nm` when there is a `[loop]`).
    pub torque_max_nm: Option<[f64; 2]>,
}

/// The `[tolerance]` table (deg/s and deg), turned into [`Tolerance`] (SI).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ToleranceFile {
    /// Peak LOS-rate error per channel, deg/s.
    pub peak_error_deg_s: [f64; 2],
    /// Bound on the error integrals, deg (default: peak x T).
    pub integral_deg: Option<[f64; 2]>,
}

/// A design file as written (every key optional). The sections that are already in SI units
/// deserialize straight into the synthesis's own types (missing keys take their defaults); the
/// rest is checked and converted once, by [`DesignFile::resolve`]. Every key is also a row of
/// [`design_keys`], the one table the designer's fields come from (a test compares the two).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct DesignFile {
    /// `"paper"` or a path to a gimbal file.
    pub gimbal: Option<String>,
    /// LPV form.
    pub form: Option<LpvForm>,
    /// Half-width of the omega_ax range, rad/s.
    pub omega_ax0: Option<f64>,
    /// Half-width of the omega_ay range, rad/s.
    pub omega_ay0: Option<f64>,
    /// Fixed elevation, deg.
    pub theta_deg: Option<f64>,
    /// Lowest elevation of a range, deg.
    pub theta_min_deg: Option<f64>,
    /// Highest elevation of a range, deg.
    pub theta_max_deg: Option<f64>,
    /// c1.
    pub c1: Option<f64>,
    /// c2.
    pub c2: Option<f64>,
    /// T, s.
    #[serde(rename = "T")]
    pub t: Option<f64>,
    /// d.
    pub d: Option<f64>,
    /// alpha, 1/s.
    pub alpha: Option<f64>,
    /// `"identity"` or a list of rows.
    #[serde(rename = "R")]
    pub r: Option<toml::Value>,
    /// Mode.
    pub mode: Option<Mode>,
    /// Scheduling rule.
    pub scheduling: Option<Scheduling>,
    /// Gain bound, N m s/rad.
    pub gain_bound: Option<f64>,
    /// Stability option.
    pub stability: Option<Stability>,
    /// Alpha line search.
    pub alpha_search: Option<AlphaSearch>,
    /// Solver settings.
    pub solver: Option<SolverOptions>,
    /// Analysis gains: `"paper"` or a list of 2 x 4 matrices.
    pub gains: Option<toml::Value>,
    /// Pole region (damping, disk).
    pub pole_region: Option<PoleRegion>,
    /// H-infinity condition.
    pub hinf: Option<Hinf>,
    /// The bisection of `max-decay` mode.
    pub decay_search: Option<DecaySearch>,
    /// Physical bounds to derive d from.
    pub budget: Option<BudgetFile>,
    /// Peak-error tolerance to derive R and c2 from.
    pub tolerance: Option<ToleranceFile>,
    /// The loop as it runs (sample rate, delay, margins, torque): the design is searched for it.
    #[serde(rename = "loop")]
    pub loop_spec: Option<LoopSpec>,
}

/// How a design-file key is written (what kind of field the designer offers for it).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum KeyKind {
    /// A number.
    Number,
    /// A whole number.
    Integer,
    /// `true` or `false`.
    Bool,
    /// One of the names `options` (`[name, what it means]`).
    Choice {
        /// The names and a few words on each.
        options: Vec<[String; 2]>,
    },
    /// A list of `len` numbers (`None`: any length).
    List {
        /// The number of entries, if fixed.
        len: Option<usize>,
    },
    /// Text (a name or a path).
    Text,
    /// A keyword or a matrix as a list of rows (`R`, `gains`).
    Matrix,
}

/// One key of the design file: its dotted name (`stability.decay_rate`), where it belongs, its
/// unit and what an absent key means. [`design_keys`] lists them all.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignKey {
    /// The dotted key, as in the file (`c2`, `solver.margin`).
    pub key: &'static str,
    /// The group it is shown in (a section of the file, or a part of the problem).
    pub group: &'static str,
    /// The unit of its value (SI, or deg where people think in degrees); empty for none.
    pub unit: &'static str,
    /// How it is written.
    #[serde(flatten)]
    pub kind: KeyKind,
    /// What an absent key means, as the value's TOML text; `None`: not asked for, or derived
    /// (`help` says from what).
    pub default: Option<String>,
    /// One line on what it does.
    pub help: &'static str,
}

/// Every key of the design file, in the order of the module documentation: the one schema of
/// the design settings, from which the designer's fields are generated. A new key (a new
/// objective's section, say) is a field of `DesignFile` (or of the section type it
/// deserializes into) and a row here; the test `design_keys_are_the_file_keys` compares the two.
pub fn design_keys() -> Vec<DesignKey> {
    use KeyKind::{Bool, Integer, List, Matrix, Number, Text};
    let n = |x: f64| Some(crate::float::fmt_f64(x));
    let choice = |opts: Vec<(&str, &str)>| KeyKind::Choice {
        options: opts.into_iter().map(|(a, b)| [a.to_string(), b.to_string()]).collect(),
    };
    let (alpha, solver, decay, hinf) =
        (AlphaSearch::default(), SolverOptions::default(), DecaySearch::default(), Hinf::default());
    let paper = DesignSetup::paper();
    let lp = LoopSpec::default();
    let k = |key, group, unit, kind, default, help| DesignKey { key, group, unit, kind, default, help };
    const MODEL: &str = "Gimbal and design model";
    const FTB: &str = "FTB specification (eq 37)";
    const BOX: &str = "Scheduling box (eqs 29-30)";
    const SYN: &str = "Synthesis";
    vec![
        k("gimbal", MODEL, "", Text, Some("\"paper\"".into()), "\"paper\" (Table 1) or a gimbal file's path"),
        k(
            "form",
            MODEL,
            "",
            choice(vec![
                ("paper", "eqs 23, 25 as printed"),
                ("derived", "linearised full model, cos theta in B"),
            ]),
            Some("\"paper\"".into()),
            "LPV design model",
        ),
        k("omega_ax0", BOX, "rad/s", Number, n(PAPER_OMEGA0), "|omega_ax| <= omega_ax0 (eq 29)"),
        k("omega_ay0", BOX, "rad/s", Number, n(PAPER_OMEGA0), "|omega_ay| <= omega_ay0 (eq 30)"),
        k(
            "theta_deg",
            BOX,
            "deg",
            Number,
            n(paper.bounds.theta.min.to_degrees()),
            "fixed design elevation (4 vertices); or theta_min_deg and theta_max_deg",
        ),
        k("theta_min_deg", BOX, "deg", Number, None, "lowest elevation of a range (8 vertices)"),
        k("theta_max_deg", BOX, "deg", Number, None, "highest elevation of a range"),
        k("c1", FTB, "", Number, n(PAPER_C1), "x(0)'Rx(0) <= c1^2 (0.01 with [tolerance])"),
        k("c2", FTB, "", Number, n(PAPER_C2), "x(t)'Rx(t) < c2^2 on [0, T] (1 with [tolerance])"),
        k("T", FTB, "s", Number, n(PAPER_T), "the finite horizon"),
        k("d", FTB, "", Number, n(PAPER_D), "int_0^T w'w dt <= d^2 (derived with [budget])"),
        k("alpha", FTB, "1/s", Number, n(PAPER_ALPHA), "growth rate of V, below ln(c2^2/c1^2)/T"),
        k(
            "R",
            FTB,
            "",
            Matrix,
            Some("\"identity\"".into()),
            "\"identity\" or a 4 x 4 list of rows, symmetric positive definite (derived with [tolerance])",
        ),
        k(
            "mode",
            SYN,
            "",
            choice(Mode::ALL.iter().map(|m| (m.name(), m.summary())).collect()),
            Some(format!("{:?}", Mode::Feasibility.name())),
            "what the synthesis computes",
        ),
        k(
            "scheduling",
            SYN,
            "",
            choice(vec![("exact", "the polytope's own weights"), ("paper", "the paper's eqs 49-52")]),
            Some("\"exact\"".into()),
            "how K(p) is scheduled",
        ),
        k("gain_bound", SYN, "N m s/rad", Number, None, "||K_j||_2 <= gain_bound; absent: none"),
        k("gains", SYN, "", Matrix, None, "analysis mode: \"paper\" (eq 48) or a list of 2 x 4 matrices"),
        k("stability.decay_rate", "Decay rate [stability]", "1/s", Number, None, "certified decay rate of V"),
        k(
            "pole_region.min_damping",
            "Pole region [pole_region]",
            "",
            Number,
            None,
            "every frozen pole's damping",
        ),
        k(
            "pole_region.max_frequency",
            "Pole region [pole_region]",
            "rad/s",
            Number,
            None,
            "|lambda| <= max_frequency",
        ),
        k(
            "pole_region.sample_rate_hz",
            "Pole region [pole_region]",
            "Hz",
            Number,
            None,
            "the controller's: max_frequency defaults to 2 pi f_s / 20",
        ),
        k(
            "hinf.gamma",
            "H-infinity [hinf]",
            "(rad/s)/(N m)",
            Number,
            None,
            "L2 gain bound w -> z; min-gamma: absent",
        ),
        k(
            "hinf.backoff",
            "H-infinity [hinf]",
            "",
            Number,
            n(hinf.backoff),
            "min-gamma: deploy at backoff x gamma_min",
        ),
        k(
            "hinf.outputs",
            "H-infinity [hinf]",
            "",
            List { len: None },
            Some(format!("{:?}", hinf.outputs)),
            "the states in z (0-based): 1, 3 are omega_ey, omega_ez",
        ),
        k(
            "decay_search.max",
            "Decay search [decay_search] (max-decay)",
            "1/s",
            Number,
            None,
            "top of the bisection; absent: the disk radius, else 1000",
        ),
        k(
            "decay_search.backoff",
            "Decay search [decay_search] (max-decay)",
            "",
            Number,
            n(decay.backoff),
            "deploy at backoff x sigma_max",
        ),
        k(
            "decay_search.rel_tol",
            "Decay search [decay_search] (max-decay)",
            "",
            Number,
            n(decay.rel_tol),
            "relative width where the bisection stops",
        ),
        k(
            "alpha_search.min",
            "Alpha search [alpha_search] (min-c2, analysis)",
            "1/s",
            Number,
            n(alpha.min),
            "lower end",
        ),
        k(
            "alpha_search.max",
            "Alpha search [alpha_search] (min-c2, analysis)",
            "1/s",
            Number,
            None,
            "upper end; absent: 0.999 ln(c2^2/c1^2)/T",
        ),
        k(
            "alpha_search.grid",
            "Alpha search [alpha_search] (min-c2, analysis)",
            "points",
            Integer,
            Some(alpha.grid.to_string()),
            "grid points (one solve each)",
        ),
        k(
            "alpha_search.refine",
            "Alpha search [alpha_search] (min-c2, analysis)",
            "steps",
            Integer,
            Some(alpha.refine.to_string()),
            "golden-section steps after the grid",
        ),
        k(
            "budget.elevation_deg",
            BUDGET,
            "deg",
            List { len: Some(2) },
            None,
            "elevation range of the runs [min, max]",
        ),
        k(
            "budget.azimuth_deg",
            BUDGET,
            "deg",
            List { len: Some(2) },
            None,
            "azimuth range of the runs [min, max]",
        ),
        k(
            "budget.base_rate_deg_s",
            BUDGET,
            "deg/s",
            List { len: Some(3) },
            None,
            "amplitude bound of p, q, r",
        ),
        k("budget.base_frequency_hz", BUDGET, "Hz", Number, None, "highest base-motion frequency"),
        k("budget.command_rate_deg_s", BUDGET, "deg/s", List { len: Some(2) }, None, "|cmd_ey|, |cmd_ez|"),
        k(
            "budget.command_accel_deg_s2",
            BUDGET,
            "deg/s^2",
            List { len: Some(2) },
            None,
            "|d cmd/dt| per channel",
        ),
        k(
            "budget.torque_max_nm",
            BUDGET,
            "N m",
            List { len: Some(2) },
            None,
            "the motors' peak torques; absent: loop.torque_max_nm",
        ),
        k(
            "budget.coulomb_nm",
            BUDGET,
            "N m",
            List { len: Some(2) },
            None,
            "Coulomb levels; absent: the gimbal's",
        ),
        k(
            "budget.cable_nm_per_rad",
            BUDGET,
            "N m/rad",
            List { len: Some(2) },
            None,
            "cable stiffnesses; absent: the gimbal's",
        ),
        k(
            "tolerance.peak_error_deg_s",
            TOLERANCE,
            "deg/s",
            List { len: Some(2) },
            None,
            "|e_y|, |e_z| guaranteed while x'Rx <= c2^2 (derives R, c2 = 1)",
        ),
        k(
            "tolerance.integral_deg",
            TOLERANCE,
            "deg",
            List { len: Some(2) },
            None,
            "bound on the error integrals; absent: peak x T",
        ),
        k(
            "loop.sample_rate_hz",
            LOOP,
            "Hz",
            Number,
            n(lp.sample_rate_hz),
            "controller sample rate (zero-order hold)",
        ),
        k(
            "loop.computation_delay_samples",
            LOOP,
            "samples",
            Integer,
            Some(lp.computation_delay_samples.to_string()),
            "torque computed at sample k applied at k + d",
        ),
        k(
            "loop.phase_margin_deg",
            LOOP,
            "deg",
            Number,
            n(lp.phase_margin_deg),
            "smallest phase margin per axis",
        ),
        k("loop.gain_margin_db", LOOP, "dB", Number, n(lp.gain_margin_db), "smallest gain margin per axis"),
        k(
            "loop.torque_max_nm",
            LOOP,
            "N m",
            List { len: Some(2) },
            Some(format!("[{}, {}]", n(lp.torque_max_nm[0]).unwrap(), n(lp.torque_max_nm[1]).unwrap())),
            "peak motor torque per axis in every run",
        ),
        k(
            "loop.max_crossover_hz",
            LOOP,
            "Hz",
            Number,
            None,
            "highest gain crossover (a structural mode); absent: none",
        ),
        k("solver.margin", SOLVER, "", Number, n(solver.margin), "strict F > 0 as F >= margin I"),
        k(
            "solver.max_iter",
            SOLVER,
            "",
            Integer,
            Some(solver.max_iter.to_string()),
            "interior-point iterations",
        ),
        k("solver.tol", SOLVER, "", Number, n(solver.tol), "feasibility and gap tolerance"),
        k("solver.time_limit_s", SOLVER, "s", Number, None, "per solve; absent: none"),
        k("solver.radius", SOLVER, "", Number, n(solver.radius), "max-margin: ||unknowns||_2 <= radius"),
        k(
            "solver.bandwidth",
            SOLVER,
            "rad/s",
            Number,
            None,
            "also scale time by it (docs/synthesis.md sec. 12)",
        ),
        k("solver.verbose", SOLVER, "", Bool, Some(solver.verbose.to_string()), "print the solver's log"),
    ]
}

const BUDGET: &str = "Disturbance budget [budget] (derives d)";
const TOLERANCE: &str = "Tolerance [tolerance] (derives R and c2)";
const SOLVER: &str = "Solver [solver]";
const LOOP: &str = "The loop as it runs [loop] (the tool searches the synthesis for it)";

pub use crate::synthesis::spec::DesignSetup;

/// Parses and checks a design JSON (see `crate::synthesis::result`); `file` is used in messages.
pub fn parse_design_json(text: &str, file: Option<&Path>) -> Result<Design> {
    let d: Design = super::parse_json(text, Some(file.unwrap_or(Path::new("design JSON"))))?;
    d.check(file)?;
    Ok(d)
}

/// Reads a design JSON and checks it (see [`parse_design_json`]). Reading goes through
/// `read_json`: binary or oversized files, syntax errors, wrong types and unknown keys are
/// reported with the line, column, the field's path and a suggestion.
pub fn read_design_json(path: &Path) -> Result<Design> {
    let d: Design = super::read_json(path)?;
    d.check(Some(path))?;
    Ok(d)
}

/// Reads, parses and validates a design file.
pub fn load_design(path: &Path) -> Result<DesignSetup> {
    let f: DesignFile = read_toml(path)?;
    let base = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    f.resolve(Some(path), Some(base))
}

/// Parses and validates design TOML text; `file` is used in messages, `base_dir` resolves a
/// relative gimbal path.
pub fn parse_design(text: &str, file: Option<&Path>, base_dir: Option<&Path>) -> Result<DesignSetup> {
    let f: DesignFile = super::parse_toml(text, file)?;
    f.resolve(file, base_dir)
}

fn matrix_from_value(
    file: Option<&Path>,
    field: &str,
    v: &toml::Value,
    rows: usize,
    cols: usize,
) -> Result<DMatrix<f64>> {
    let shape_err = || {
        Error::input(
            file,
            field,
            format!("must be a {rows} x {cols} matrix written as a list of {rows} rows of {cols} numbers"),
        )
    };
    let list = v.as_array().ok_or_else(shape_err)?;
    if list.len() != rows {
        return Err(Error::input(file, field, format!("has {} rows, expected {rows}", list.len())));
    }
    let mut m = DMatrix::zeros(rows, cols);
    for (i, row) in list.iter().enumerate() {
        let row = row.as_array().ok_or_else(shape_err)?;
        if row.len() != cols {
            return Err(Error::input(
                file,
                format!("{field}[{i}]"),
                format!("has {} entries, expected {cols}", row.len()),
            ));
        }
        for (j, x) in row.iter().enumerate() {
            let x = match x {
                toml::Value::Float(f) => *f,
                toml::Value::Integer(k) => *k as f64,
                other => {
                    return Err(Error::input(
                        file,
                        format!("{field}[{i}][{j}]"),
                        format!("must be a number, got {other}"),
                    ));
                }
            };
            m[(i, j)] = check::finite(file, &format!("{field}[{i}][{j}]"), x)?;
        }
    }
    Ok(m)
}

impl DesignFile {
    /// Validates every value once and builds the design problem.
    pub(crate) fn resolve(&self, file: Option<&Path>, base_dir: Option<&Path>) -> Result<DesignSetup> {
        let paper = DesignSetup::paper();
        if let Some(lp) = &self.loop_spec {
            lp.validate("loop").map_err(|e| in_file(e, file))?;
            for (given, key) in [
                (self.mode.is_some(), "mode"),
                (self.c1.is_some(), "c1"),
                (self.alpha.is_some(), "alpha"),
                (self.gain_bound.is_some(), "gain_bound"),
                (self.gains.is_some(), "gains"),
                (self.stability.is_some(), "stability"),
                (self.alpha_search.is_some(), "alpha_search"),
                (self.pole_region.is_some(), "pole_region"),
                (self.hinf.is_some(), "hinf"),
                (self.decay_search.is_some(), "decay_search"),
            ] {
                if given {
                    return Err(Error::input(
                        file,
                        key,
                        "is chosen by the search of a design to a [loop] specification (docs/synthesis.md \
                         sec. 16): remove it, or remove [loop] to set the synthesis by hand",
                    ));
                }
            }
        }
        let gimbal_ref = self.gimbal.clone().unwrap_or_else(|| "paper".into());
        let params = load_gimbal(&gimbal_ref, base_dir)?;
        let form = self.form.unwrap_or(LpvForm::Paper);

        let omega_ax0 = check::non_negative(file, "omega_ax0", self.omega_ax0.unwrap_or(PAPER_OMEGA0))?;
        let omega_ay0 = check::non_negative(file, "omega_ay0", self.omega_ay0.unwrap_or(PAPER_OMEGA0))?;
        // Also refuses 89.94 < |theta| < 90 deg by this field's name (the LPV model's limit), which
        // would otherwise surface later as `theta.min`.
        let angle = |field: &str, deg: f64| -> Result<f64> {
            Ok(crate::model::angle_deg_below_90(file, field, deg)?.to_radians())
        };
        let theta = match (self.theta_deg, self.theta_min_deg, self.theta_max_deg) {
            (Some(_), Some(_), _) | (Some(_), _, Some(_)) => {
                return Err(Error::input(
                    file,
                    "theta_deg",
                    "give either theta_deg (a fixed elevation) or theta_min_deg and theta_max_deg \
                     (a range), not both",
                ));
            }
            (Some(t), None, None) => ThetaRange::fixed(angle("theta_deg", t)?),
            (None, Some(lo), Some(hi)) => {
                let (lo_r, hi_r) = (angle("theta_min_deg", lo)?, angle("theta_max_deg", hi)?);
                if lo > hi {
                    return Err(Error::input(
                        file,
                        "theta_max_deg",
                        format!("must be >= theta_min_deg = {lo}, got {hi}"),
                    ));
                }
                ThetaRange { min: lo_r, max: hi_r }
            }
            (None, Some(_), None) => {
                return Err(Error::input(
                    file,
                    "theta_max_deg",
                    "missing: theta_min_deg needs theta_max_deg",
                ));
            }
            (None, None, Some(_)) => {
                return Err(Error::input(
                    file,
                    "theta_min_deg",
                    "missing: theta_max_deg needs theta_min_deg",
                ));
            }
            (None, None, None) => paper.bounds.theta,
        };
        let bounds = SchedulingBox { omega_ax0, omega_ay0, theta };
        bounds.validate().map_err(|e| in_file(e, file))?;

        let r = match &self.r {
            None => DMatrix::identity(4, 4),
            Some(toml::Value::String(s)) if s == "identity" => DMatrix::identity(4, 4),
            Some(toml::Value::String(s)) => {
                return Err(Error::input(
                    file,
                    "R",
                    format!("must be \"identity\" or a 4 x 4 list of rows, got \"{s}\""),
                ));
            }
            Some(v) => matrix_from_value(file, "R", v, 4, 4)?,
        };
        let t = self.t.unwrap_or(PAPER_T);
        let tolerance = match &self.tolerance {
            None => None,
            Some(tf) => {
                for (given, key) in [(self.c2.is_some(), "c2"), (self.r.is_some(), "R")] {
                    if given {
                        return Err(Error::input(
                            file,
                            key,
                            "is derived from [tolerance] (R = diag(1/I^2, 1/E^2, ...), c2 = 1): give one or \
                             the other, not both",
                        ));
                    }
                }
                let rad = |v: [f64; 2]| [v[0].to_radians(), v[1].to_radians()];
                let peak = rad(tf.peak_error_deg_s);
                let tol = Tolerance {
                    peak_error: peak,
                    integral: tf.integral_deg.map(rad).unwrap_or([peak[0] * t, peak[1] * t]),
                };
                tol.validate().map_err(|e| in_file(e, file))?;
                Some(tol)
            }
        };
        let (c2, r, c1_default) = match &tolerance {
            Some(tol) => (Tolerance::C2, tol.weight(), 0.01),
            None => (self.c2.unwrap_or(PAPER_C2), r, PAPER_C1),
        };
        let mut spec = FtbSpec {
            c1: self.c1.unwrap_or(c1_default),
            c2,
            t,
            d: self.d.unwrap_or(PAPER_D),
            alpha: self.alpha.unwrap_or(PAPER_ALPHA),
            r,
        };
        spec.validate().map_err(|e| in_file(e, file))?;
        let budget = match &self.budget {
            None => None,
            Some(bf) => {
                if self.d.is_some() {
                    return Err(Error::input(
                        file,
                        "d",
                        "is derived from [budget] (d^2 = T (b_el^2 + b_az^2)): give one or the other, not both",
                    ));
                }
                let rad = |v: [f64; 2]| [v[0].to_radians(), v[1].to_radians()];
                let b3 = bf.base_rate_deg_s;
                let torque_max = match (bf.torque_max_nm, &self.loop_spec) {
                    (Some(t), Some(lp)) if t != lp.torque_max_nm => {
                        return Err(Error::input(
                            file,
                            "budget.torque_max_nm",
                            format!(
                                "is {t:?} N m, but loop.torque_max_nm is {:?}: one motor, one limit (give it \
                                 once, in [loop])",
                                lp.torque_max_nm
                            ),
                        ));
                    }
                    (Some(t), _) => t,
                    (None, Some(lp)) => lp.torque_max_nm,
                    (None, None) => {
                        return Err(Error::input(
                            file,
                            "budget.torque_max_nm",
                            "is missing: the motors' peak torques bound the model residual (or give [loop] \
                             torque_max_nm)",
                        ));
                    }
                };
                let pb = PhysicalBounds {
                    coulomb: bf.coulomb_nm.unwrap_or([params.elevation.coulomb, params.azimuth.coulomb]),
                    cable: bf.cable_nm_per_rad.unwrap_or([params.elevation.cable, params.azimuth.cable]),
                    elevation: rad(bf.elevation_deg),
                    azimuth: rad(bf.azimuth_deg),
                    base_rate: [b3[0].to_radians(), b3[1].to_radians(), b3[2].to_radians()],
                    base_frequency: bf.base_frequency_hz,
                    command_rate: rad(bf.command_rate_deg_s),
                    command_accel: rad(bf.command_accel_deg_s2),
                    torque_max,
                };
                let error_bound = match &tolerance {
                    Some(tol) => tol.peak_error,
                    None => guaranteed_peak(&spec.r, spec.c2),
                };
                let model = crate::lpv::LpvModel::new(params.clone(), form);
                let b =
                    derive_budget(&model, &bounds, &pb, spec.t, error_bound).map_err(|e| in_file(e, file))?;
                spec.d = b.d;
                Some(b)
            }
        };

        let mut gains_are_paper = false;
        let gains = match &self.gains {
            None => None,
            Some(toml::Value::String(s)) if s == "paper" => {
                gains_are_paper = true;
                Some(crate::paper::eq48_gains().iter().map(gain_to_dmatrix).collect())
            }
            Some(toml::Value::String(s)) => {
                return Err(Error::input(
                    file,
                    "gains",
                    format!("must be \"paper\" (eq 48) or a list of 2 x 4 matrices, got \"{s}\""),
                ));
            }
            Some(toml::Value::Array(list)) => {
                let mut out = Vec::with_capacity(list.len());
                for (j, k) in list.iter().enumerate() {
                    out.push(matrix_from_value(file, &format!("gains[{j}]"), k, 2, 4)?);
                }
                Some(out)
            }
            Some(other) => {
                return Err(Error::input(
                    file,
                    "gains",
                    format!("must be \"paper\" or a list of 2 x 4 matrices, got {other}"),
                ));
            }
        };
        let options = SynthesisOptions {
            mode: self.mode.unwrap_or(Mode::Feasibility),
            scheduling: self.scheduling.unwrap_or(Scheduling::Exact),
            gain_bound: self.gain_bound,
            stability: self.stability,
            alpha_search: self.alpha_search.unwrap_or_default(),
            gains,
            solver: self.solver.unwrap_or_default(),
            pole_region: self.pole_region,
            hinf: self.hinf.clone(),
            decay_search: self.decay_search.unwrap_or_default(),
        };
        let setup = DesignSetup {
            gimbal_ref,
            params,
            form,
            bounds,
            spec,
            options,
            gains_are_paper,
            budget,
            tolerance,
            source: file.map(Path::to_path_buf),
            loop_spec: self.loop_spec,
        };
        setup.validated().map_err(|e| in_file(e, file))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<DesignSetup> {
        parse_design(text, Some(Path::new("d.toml")), None)
    }

    #[test]
    fn empty_file_is_the_paper_setting() {
        let s = parse("").unwrap();
        let p = DesignSetup::paper();
        assert_eq!(s.spec, p.spec);
        assert_eq!(s.bounds, p.bounds);
        assert_eq!(s.options, p.options);
        assert_eq!(s.params, p.params);
        assert_eq!(s.form, LpvForm::Paper);
    }

    #[test]
    fn full_file_parses() {
        let s = parse(
            r#"
            gimbal = "paper"
            form = "derived"
            omega_ax0 = 0.3
            omega_ay0 = 0.4
            theta_min_deg = -10
            theta_max_deg = 30.0
            c1 = 1
            c2 = 20.0
            T = 5.0
            d = 0.5
            alpha = 0.1
            R = [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 2, 0], [0, 0, 0, 1]]
            mode = "min-c2"
            gain_bound = 50.0
            [stability]
            decay_rate = 0.05
            [alpha_search]
            min = 0.0
            max = 0.5
            grid = 5
            refine = 3
            [solver]
            margin = 1e-7
            max_iter = 100
            tol = 1e-9
            time_limit_s = 5.0
            radius = 1e3
            verbose = false
        "#,
        )
        .unwrap();
        assert_eq!(s.form, LpvForm::Derived);
        assert_eq!(s.options.mode, Mode::MinC2);
        assert_eq!(s.spec.r[(0, 0)], 2.0);
        assert!((s.bounds.theta.min + 10f64.to_radians()).abs() < 1e-15);
        assert_eq!(s.options.stability, Some(Stability { decay_rate: 0.05 }));
        assert_eq!(s.options.alpha_search.max, Some(0.5));
    }

    fn err(text: &str) -> String {
        parse(text).unwrap_err().to_string()
    }

    #[test]
    fn bad_values_name_field_value_and_rule() {
        let e = err("c1 = 0.0");
        assert!(e.contains("d.toml") && e.contains("`c1`") && e.contains("> 0"), "{e}");
        let e = err("c1 = 2.0\nc2 = 1.5");
        assert!(e.contains("`c2`") && e.contains("1.5") && e.contains("> c1"), "{e}");
        let e = err("T = -1.0");
        assert!(e.contains("`T`") && e.contains("-1"), "{e}");
        let e = err("d = -0.1");
        assert!(e.contains("`d`"), "{e}");
        let e = err("alpha = -0.1");
        assert!(e.contains("`alpha`") && e.contains(">= 0"), "{e}");
        let e = err("alpha = nan");
        assert!(e.contains("`alpha`") && e.contains("NaN"), "{e}");
        let e = err("theta_deg = 90.0");
        assert!(e.contains("`theta_deg`") && e.contains("90"), "{e}");
        let e = err("omega_ax0 = -0.5");
        assert!(e.contains("`omega_ax0`"), "{e}");
        let e = err("R = [[1, 2, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]");
        assert!(e.contains("`R`") && e.contains("symmetric"), "{e}");
        let e = err("R = [[1, 0, 0, 0], [0, -1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]");
        assert!(e.contains("`R`") && e.contains("positive definite"), "{e}");
        let e = err("R = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]");
        assert!(e.contains("`R`") && e.contains("3 rows"), "{e}");
        let e = err("R = \"eye\"");
        assert!(e.contains("`R`") && e.contains("identity"), "{e}");
        let e = err("theta_deg = 10.0\ntheta_min_deg = 0.0");
        assert!(e.contains("not both"), "{e}");
        let e = err("theta_min_deg = 20.0\ntheta_max_deg = 10.0");
        assert!(e.contains("theta_max_deg"), "{e}");
        let e = err("gain_bound = 0.0");
        assert!(e.contains("`gain_bound`"), "{e}");
        let e = err("mode = \"analysis\"");
        assert!(e.contains("`gains`"), "{e}");
        let e = err("gains = \"paper\"");
        assert!(e.contains("only used in analysis"), "{e}");
        let e = err("scheduling = \"paper\"\nomega_ax0 = 0.8");
        assert!(e.contains("scheduling"), "{e}");
    }

    #[test]
    fn unknown_keys_and_variants_are_refused() {
        let e = err("c3 = 1.0");
        assert!(e.contains("c3") && e.contains("line 1"), "{e}");
        let e = err("mode = \"fast\"");
        assert!(e.contains("fast") && e.contains("feasibility"), "{e}");
        let e = err("[solver]\nmargn = 1e-6");
        assert!(e.contains("margn"), "{e}");
    }

    const BUDGET: &str = "[budget]\nelevation_deg = [-2.0, 32.0]\nazimuth_deg = [-2.0, 32.0]\n\
        base_rate_deg_s = [3.0, 3.0, 3.0]\nbase_frequency_hz = 3.0\ncommand_rate_deg_s = [6.0, 6.0]\n\
        command_accel_deg_s2 = [6.0, 6.0]\ntorque_max_nm = [2.0, 2.0]\n";

    #[test]
    fn budget_and_tolerance_derive_d_r_and_c2() {
        let s = parse(&format!("{BUDGET}[tolerance]\npeak_error_deg_s = [40.0, 20.0]\n")).unwrap();
        let b = s.budget.as_ref().unwrap();
        assert_eq!(s.spec.d, b.d);
        assert!(
            (b.d2
                - b.terms.iter().map(|t| t.peak[0]).sum::<f64>().powi(2) * 13.0
                - b.terms.iter().map(|t| t.peak[1]).sum::<f64>().powi(2) * 13.0)
                .abs()
                < 1e-9 * b.d2
        );
        assert_eq!(b.bounds.coulomb, [0.75, 0.75], "defaults to the gimbal's Coulomb levels");
        assert_eq!((s.spec.c2, s.spec.c1), (1.0, 0.01));
        let g = crate::synthesis::budget::guaranteed_peak(&s.spec.r, s.spec.c2);
        assert!((g[0].to_degrees() - 40.0).abs() < 1e-9 && (g[1].to_degrees() - 20.0).abs() < 1e-9, "{g:?}");
        assert_eq!(b.error_bound, s.tolerance.unwrap().peak_error);
        // a larger error bound can only raise the model's share
        let s2 = parse(&format!("{BUDGET}[tolerance]\npeak_error_deg_s = [80.0, 40.0]\n")).unwrap();
        assert!(s2.spec.d > s.spec.d);
    }

    #[test]
    fn budget_and_tolerance_conflicts_are_named() {
        let e = err(&format!("d = 2.0\n{BUDGET}"));
        assert!(e.contains("`d`") && e.contains("[budget]"), "{e}");
        let e = err("c2 = 3.0\n[tolerance]\npeak_error_deg_s = [1.0, 1.0]");
        assert!(e.contains("`c2`") && e.contains("[tolerance]"), "{e}");
        let e = err("[tolerance]\npeak_error_deg_s = [0.0, 1.0]");
        assert!(e.contains("tolerance.peak_error_deg_s"), "{e}");
        let e = err(&BUDGET.replace("base_frequency_hz = 3.0", "base_frequency_hz = -3.0"));
        assert!(e.contains("budget.base_frequency_hz"), "{e}");
        let e = err(&BUDGET.replace("[-2.0, 32.0]\nazimuth", "[40.0, 32.0]\nazimuth"));
        assert!(e.contains("budget.elevation_deg"), "{e}");
        // Values are echoed in the file's unit (degrees), not the radians they are held in.
        assert!(e.contains("got [40, 32]"), "{e}");
        let e = err("[tolerance]\npeak_error_deg_s = [-1.5, 1.0]");
        assert!(e.contains("got -1.5"), "{e}");
        let e = err("[budget]\nelevation_deg = [0.0, 1.0]");
        assert!(e.contains("azimuth_deg"), "{e}");
    }

    #[test]
    fn the_loop_table_is_the_loop_spec_and_owns_the_synthesis_knobs() {
        let s = parse(&format!(
            "[loop]\nphase_margin_deg = 50.0\n{}",
            BUDGET.replace("torque_max_nm = [2.0, 2.0]\n", "")
        ))
        .unwrap();
        let lp = s.loop_spec.unwrap();
        assert_eq!(lp, LoopSpec { phase_margin_deg: 50.0, ..LoopSpec::default() });
        assert_eq!(s.budget.unwrap().bounds.torque_max, [2.0, 2.0], "the budget takes the loop's torque");
        let e = err("mode = \"min-c2\"\n[loop]\n");
        assert!(e.contains("`mode`") && e.contains("[loop]"), "{e}");
        let e = err("c1 = 0.1\n[loop]\n");
        assert!(e.contains("`c1`"), "{e}");
        let e = err("[loop]\nphase_margin_deg = 95.0\n");
        assert!(e.contains("loop.phase_margin_deg"), "{e}");
        let e = err("[loop]\nsample_rate = 1000.0\n");
        assert!(e.contains("sample_rate"), "{e}");
        let e = err(&format!("[loop]\ntorque_max_nm = [1.0, 1.0]\n{BUDGET}"));
        assert!(e.contains("budget.torque_max_nm") && e.contains("loop.torque_max_nm"), "{e}");
        let e = err(&BUDGET.replace("torque_max_nm = [2.0, 2.0]\n", ""));
        assert!(e.contains("budget.torque_max_nm") && e.contains("missing"), "{e}");
        // the synthesis alone refuses it: it needs the runs of the search
        let e = crate::synthesis::design(&parse("[loop]\n").unwrap()).unwrap_err().to_string();
        assert!(e.contains("`loop`") && e.contains("searched"), "{e}");
    }

    #[test]
    fn analysis_gains() {
        let s = parse("mode = \"analysis\"\ngains = \"paper\"").unwrap();
        assert!(s.gains_are_paper);
        assert_eq!(s.options.gains.as_ref().unwrap().len(), 4);
        let e = err("mode = \"analysis\"\ngains = [[[1, 2, 3, 4], [1, 2, 3]]]");
        assert!(e.contains("gains[0][1]"), "{e}");
    }

    /// The names serde's message lists after "expected" (the fields of a table, or the variants of
    /// a name) when `text` holds an unknown one.
    fn serde_expected(text: &str) -> Vec<String> {
        let e = toml::from_str::<DesignFile>(text).unwrap_err().message().to_string();
        let rest = &e[e.find("expected").unwrap_or_else(|| panic!("{text}: {e}"))..];
        rest.split('`').skip(1).step_by(2).map(String::from).collect()
    }

    #[test]
    fn design_keys_are_the_file_keys() {
        let keys = design_keys();
        let table: std::collections::BTreeSet<String> = keys.iter().map(|k| k.key.to_string()).collect();
        assert_eq!(table.len(), keys.len(), "a key listed twice");
        let mut file = std::collections::BTreeSet::new();
        for top in serde_expected("zzz_unknown = 1\n") {
            if table.iter().any(|k| k.starts_with(&format!("{top}."))) {
                for sub in serde_expected(&format!("[{top}]\nzzz_unknown = 1\n")) {
                    file.insert(format!("{top}.{sub}"));
                }
            } else {
                file.insert(top);
            }
        }
        assert_eq!(file, table, "the design file's keys (serde) against design_keys()");
        // The menus offer exactly the names the file accepts.
        for k in &keys {
            if let KeyKind::Choice { options } = &k.kind {
                let names: Vec<&str> = options.iter().map(|o| o[0].as_str()).collect();
                assert_eq!(serde_expected(&format!("{} = \"zzz\"\n", k.key)), names, "{}", k.key);
            }
        }
    }

    #[test]
    fn design_key_defaults_are_what_absent_keys_mean() {
        let keys = design_keys();
        let default_of = |key: &str| keys.iter().find(|k| k.key == key).unwrap().default.clone();
        let mut text = String::new();
        let mut section = "";
        for k in &keys {
            let (sec, name) = k.key.split_once('.').unwrap_or(("", k.key));
            if !["", "alpha_search", "solver", "decay_search"].contains(&sec) {
                continue;
            }
            let Some(d) = &k.default else { continue };
            if sec != section {
                text.push_str(&format!("[{sec}]\n"));
                section = sec;
            }
            text.push_str(&format!("{name} = {d}\n"));
        }
        let all = parse(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        let none = parse("").unwrap();
        assert_eq!(
            (&all.spec, &all.bounds, &all.options, &all.params),
            (&none.spec, &none.bounds, &none.options, &none.params),
            "{text}"
        );
        let hinf = format!(
            "mode = \"min-gamma\"\n[hinf]\nbackoff = {}\noutputs = {}\n",
            default_of("hinf.backoff").unwrap(),
            default_of("hinf.outputs").unwrap()
        );
        assert_eq!(parse(&hinf).unwrap().options, parse("mode = \"min-gamma\"\n[hinf]\n").unwrap().options);
    }
}
