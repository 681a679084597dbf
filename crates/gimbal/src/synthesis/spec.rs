//! What a design is asked to achieve, and how: the finite-time boundedness specification
//! `(c1, c2, T, R, d)` with the scalar `alpha` of the paper's eqs 37-45, and the synthesis options
//! (mode, scheduling rule, gain bound, stability option, solver settings).
//!
//! Every value is checked by `FtbSpec::validate` and `SynthesisOptions::validate`; the errors
//! name the field, the value and the rule, so the same checks serve the design file
//! (`config::design`) and programmatic use.

use crate::error::{Error, Result};
use crate::lpv::{LpvForm, LpvModel, SchedulingBox};
use crate::model::GimbalParams;
use nalgebra::{DMatrix, Matrix2x4, Matrix4, SymmetricEigen};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// The paper's FTB setting (sec. 3): `c1 = 1`, `c2 = 165`, `T = 13` s, `d = 1`, `R = I`.
pub(crate) const PAPER_C1: f64 = 1.0;
/// See [`PAPER_C1`].
pub(crate) const PAPER_C2: f64 = 165.0;
/// See [`PAPER_C1`], s.
pub(crate) const PAPER_T: f64 = 13.0;
/// See [`PAPER_C1`].
pub(crate) const PAPER_D: f64 = 1.0;
/// Half-widths of the scheduling box implied by the weights of eqs 49-52, rad/s.
pub(crate) const PAPER_OMEGA0: f64 = 0.5;
/// Our choice of the elevation angle the paper leaves unstated (see `docs/synthesis.md`): the
/// published `K1 != K3` needs `tan(theta) != 0`; 20 deg keeps every open-loop vertex damped.
pub(crate) const PAPER_THETA_DEG: f64 = 20.0;
/// Our choice of the `alpha` the paper leaves unstated (see `docs/synthesis.md`): about a quarter of
/// the cap `ln(c2^2/c1^2)/T = 0.7855`, which leaves a factor `e^{(cap - alpha) T} ~ 2000` of room in
/// (41).
pub(crate) const PAPER_ALPHA: f64 = 0.2;

/// The finite-time boundedness specification of eq 37 and the scalar alpha of eqs 41, 45:
/// `x(0)' R x(0) <= c1^2  =>  x(t)' R x(t) < c2^2` for all `t in [0, T]` and every disturbance with
/// `int_0^T w'w dt <= d^2`.
#[derive(Debug, Clone, PartialEq)]
pub struct FtbSpec {
    /// Bound on the initial state, `x(0)' R x(0) <= c1^2` (> 0).
    pub c1: f64,
    /// Bound on the state over `[0, T]` (> c1). In `min-c2` mode only the ceiling of the search.
    pub c2: f64,
    /// The finite time horizon T, s (> 0).
    pub t: f64,
    /// Disturbance energy bound, `int_0^T w'w dt <= d^2` (>= 0).
    pub d: f64,
    /// The growth rate alpha of the Lyapunov function, 1/s (>= 0). In `min-c2` mode the start of the
    /// line search is ignored and the best alpha is reported.
    pub alpha: f64,
    /// The state weight R (symmetric positive definite, n x n).
    pub r: DMatrix<f64>,
}

impl FtbSpec {
    /// The paper's setting with our alpha (`PAPER_ALPHA`, 0.2 1/s), `R = I` (4 x 4).
    pub fn paper() -> Self {
        FtbSpec {
            c1: PAPER_C1,
            c2: PAPER_C2,
            t: PAPER_T,
            d: PAPER_D,
            alpha: PAPER_ALPHA,
            r: DMatrix::identity(4, 4),
        }
    }

    /// The same specification with another alpha.
    pub(crate) fn with_alpha(&self, alpha: f64) -> Self {
        FtbSpec { alpha, ..self.clone() }
    }

    /// The largest alpha that (39) and (41) alone allow: `ln(c2^2 / c1^2) / T`. Since
    /// `lambda_1 < 1` by (39), (41) needs `c2^2 e^{-alpha T} > c1^2 / lambda_1 > c1^2`, so every
    /// feasible alpha is strictly below this cap (0.7855 1/s at the paper's setting).
    pub fn alpha_cap(&self) -> f64 {
        alpha_cap(self.c1, self.c2, self.t)
    }

    /// Checks every value: finite numbers, `c1 > 0`, `c2 > c1`, `T > 0`, `d >= 0`, `alpha >= 0`,
    /// and R square, symmetric (to 1e-12 relative) and positive definite. Errors name the field.
    pub(crate) fn validate(&self) -> Result<()> {
        let field = |f: &str, v: f64, ok: bool, rule: &str| -> Result<()> {
            if v.is_finite() && ok {
                Ok(())
            } else {
                Err(Error::input(None, f, format!("must be {rule}, got {}", crate::float::fmt_f64(v))))
            }
        };
        let (lo, hi) = LEVELS;
        field(
            "c1",
            self.c1,
            (lo..=hi).contains(&self.c1),
            &format!("a number > 0, in [{lo:e}, {hi:e}] (c1^2 enters the LMIs)"),
        )?;
        field(
            "c2",
            self.c2,
            self.c2 > self.c1 && self.c2 <= hi,
            &format!(
                "a number > c1 = {} and <= {hi:e} (c2^2 enters the LMIs and must be a finite number)",
                crate::float::fmt_f64(self.c1)
            ),
        )?;
        field(
            "T",
            self.t,
            (MIN_T..=MAX_T).contains(&self.t),
            &format!("a time in [{MIN_T:e}, {MAX_T:e}] s (a finite-time horizon of milliseconds to a day)"),
        )?;
        field(
            "d",
            self.d,
            (0.0..=hi).contains(&self.d),
            &format!("a number >= 0 and <= {hi:e} (d^2 enters the LMIs)"),
        )?;
        field("alpha", self.alpha, self.alpha >= 0.0, "a finite rate >= 0 1/s")?;
        check_weight("R", &self.r)?;
        Ok(())
    }
}

/// The range of the levels c1, c2 (and the bound of d) accepted: their squares enter the LMIs
/// and must stay finite, non-zero numbers (c2 = 1e200 squared is infinity).
pub const LEVELS: (f64, f64) = (1e-100, 1e100);

/// The shortest finite-time horizon T accepted, s: below it no gimbal loop moves at all, and the
/// cap ln(c2^2/c1^2)/T of alpha becomes astronomical (T = 1e-300 was "certified").
pub(crate) const MIN_T: f64 = 1e-3;
/// The longest T accepted, s (a day).
pub(crate) const MAX_T: f64 = 86_400.0;

/// `ln(c2^2 / c1^2) / T`, see [`FtbSpec::alpha_cap`].
pub(crate) fn alpha_cap(c1: f64, c2: f64, t: f64) -> f64 {
    (c2 * c2 / (c1 * c1)).ln() / t
}

/// Checks that `r` is a finite, square, symmetric positive definite matrix; `field` names it.
pub(crate) fn check_weight(field: &str, r: &DMatrix<f64>) -> Result<()> {
    if r.nrows() != r.ncols() || r.nrows() == 0 {
        return Err(Error::input(
            None,
            field,
            format!("must be a square matrix, got {} x {}", r.nrows(), r.ncols()),
        ));
    }
    if let Some(v) = r.iter().find(|v| !v.is_finite()) {
        return Err(Error::input(None, field, format!("every entry must be a finite number, got {v}")));
    }
    let scale = r.amax().max(f64::MIN_POSITIVE);
    let asym = (r - r.transpose()).amax();
    if asym > 1e-12 * scale {
        return Err(Error::input(
            None,
            field,
            format!("must be symmetric, but max |R - R'| = {asym:.3e} (largest entry {scale:.3e})"),
        ));
    }
    let sym = (r + r.transpose()) * 0.5;
    let eig = SymmetricEigen::new(sym).eigenvalues;
    let min = eig.min();
    if min.is_nan() || min <= 1e-12 * scale {
        return Err(Error::input(
            None,
            field,
            format!("must be positive definite, but its smallest eigenvalue is {min:.6e}"),
        ));
    }
    Ok(())
}

/// What the synthesis computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// The paper's: find any point satisfying (39)-(45), each strict inequality with the margin of
    /// [`SolverOptions::margin`].
    Feasibility,
    /// LMI Lab `feasp`-like: maximise the smallest eigenvalue margin `t` of all strict inequalities
    /// of (39)-(45) (every unknown bounded by [`SolverOptions::radius`] so the problem stays finite).
    MaxMargin,
    /// Ref. \[23\]'s optimisation: for fixed alpha minimise `c2^2` (linear in (41)), then a line search
    /// over alpha for the smallest certified c2. Needs a gain bound to be meaningful.
    MinC2,
    /// For given gains `K_j`: decide whether the closed loop satisfies the FTB conditions with only
    /// Q1, Q2 and the lambdas as unknowns, and find the smallest certified c2 for them.
    Analysis,
    /// Minimise the L2 gain gamma from w to z ([`Hinf`], bounded real lemma) subject to (39)-(45)
    /// and every other condition, then deploy the design re-solved at `hinf.backoff * gamma_min`.
    MinGamma,
    /// Maximise the certified decay rate sigma ([`Stability`]) by bisection subject to (39)-(45) and
    /// every other condition, then deploy the design re-solved at `decay_search.backoff *
    /// sigma_max`. Needs something that bounds the gains: `gain_bound`, `pole_region`'s disk or
    /// `decay_search.max`.
    MaxDecay,
}

impl Mode {
    /// Every mode, in the order files, menus and sweeps list them. A new mode goes here, in
    /// [`Mode::name`] and [`Mode::summary`] (a test checks this list against serde's).
    pub(crate) const ALL: [Mode; 6] =
        [Mode::Feasibility, Mode::MaxMargin, Mode::MinC2, Mode::Analysis, Mode::MinGamma, Mode::MaxDecay];

    /// The mode of a file name (`min-c2`), if there is one.
    pub(crate) fn from_name(name: &str) -> Option<Mode> {
        Mode::ALL.into_iter().find(|m| m.name() == name)
    }

    /// What the mode computes, in a few words (for menus).
    pub(crate) fn summary(&self) -> &'static str {
        match self {
            Mode::Feasibility => "any point of (39)-(45), the paper's",
            Mode::MaxMargin => "largest margin of every LMI, LMI Lab's feasp",
            Mode::MinC2 => "smallest c2 by a line search over alpha, ref. [23]",
            Mode::Analysis => "smallest certified c2 of given gains",
            Mode::MinGamma => "smallest H-infinity bound gamma, [hinf]",
            Mode::MaxDecay => "largest certified decay rate, by bisection",
        }
    }

    /// Whether its LMIs minimise c2 (with a line search over alpha) rather than hold the
    /// configured c2.
    pub(crate) fn minimises_c2(&self) -> bool {
        matches!(self, Mode::MinC2 | Mode::Analysis)
    }

    /// Whether its LMIs maximise the smallest margin of every strict inequality (LMI Lab's
    /// `feasp`) rather than find any feasible point.
    pub(crate) fn maximises_margin(&self) -> bool {
        matches!(self, Mode::MaxMargin)
    }

    /// The name used in files (`feasibility`, `max-margin`, `min-c2`, `analysis`, `min-gamma`,
    /// `max-decay`).
    pub(crate) fn name(&self) -> &'static str {
        match self {
            Mode::Feasibility => "feasibility",
            Mode::MaxMargin => "max-margin",
            Mode::MinC2 => "min-c2",
            Mode::Analysis => "analysis",
            Mode::MinGamma => "min-gamma",
            Mode::MaxDecay => "max-decay",
        }
    }
}

pub use crate::lpv::Scheduling;

/// The optional quadratic-stability / decay-rate condition: with the same X and L_j,
/// `A_i X + B_i L_j + (.)' + 2 beta X < 0` (relaxed like Theta), so that `V = x' X^-1 x` decays at
/// least like `e^{-2 beta t}` without disturbance, for any variation of the scheduling parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stability {
    /// The guaranteed decay rate beta, 1/s (>= 0; 0 is plain quadratic stability).
    pub decay_rate: f64,
}

/// An LMI pole region after Chilali and Gahinet (IEEE TAC 41(3), 1996), imposed with the same `X`
/// and `L_j` as the FTB conditions and relaxed over the polytope like Theta: every frozen
/// closed-loop pole has damping `>= min_damping` (a conic sector of half-angle `acos(min_damping)`
/// about the negative real axis) and modulus `<= max_frequency` (a disk centred at 0). The decay
/// rate (half-plane) is [`Stability`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoleRegion {
    /// Smallest damping ratio zeta of every pole, in (0, 1).
    #[serde(default)]
    pub min_damping: Option<f64>,
    /// Largest |lambda|, rad/s. `None` with a `sample_rate_hz`: `PoleRegion::SAMPLES_PER_RAD`
    /// below the sample rate, `2 pi f_s / 20`.
    #[serde(default)]
    pub max_frequency: Option<f64>,
    /// The controller's sample rate, Hz: sets the default disk (see `max_frequency`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_rate_hz: Option<f64>,
}

impl PoleRegion {
    /// The default disk radius is the sampling rate in rad/s divided by this: a sampled loop wants
    /// its poles 10-20x below the sample rate (ZOH phase lag `omega T_s / 2` stays below ~9 deg at
    /// the disk's edge).
    pub(crate) const SAMPLES_PER_RAD: f64 = 20.0;

    /// The disk radius imposed, rad/s: `max_frequency`, or from `sample_rate_hz`.
    pub(crate) fn radius(&self) -> Option<f64> {
        self.max_frequency
            .or(self.sample_rate_hz.map(|f| 2.0 * std::f64::consts::PI * f / Self::SAMPLES_PER_RAD))
    }
}

/// The bisection of `max-decay` mode over the decay rate sigma.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DecaySearch {
    /// Upper end of the search, 1/s. `None`: the disk radius if there is one, else 1000 1/s.
    #[serde(default)]
    pub max: Option<f64>,
    /// The deployed design is re-solved at `backoff * sigma_max` (in (0, 1]): margin in every
    /// condition and smaller gains than at the optimum.
    pub backoff: f64,
    /// The bisection stops when `(hi - lo) / hi` is below this.
    pub rel_tol: f64,
}

impl Default for DecaySearch {
    fn default() -> Self {
        DecaySearch { max: None, backoff: 0.9, rel_tol: 0.01 }
    }
}

impl DecaySearch {
    /// The search ceiling when none is configured, 1/s.
    pub(crate) const DEFAULT_MAX: f64 = 1000.0;
}

/// The H-infinity (bounded real lemma) condition: the L2 gain from w to `z = C x`, C selecting the
/// states `outputs` (by default the LOS-rate errors omega_ey, omega_ez), is below gamma:
/// `[He(A_i X + B_i L_j), G_i, X C'; G_i', -gamma I, 0; C X, 0, -gamma I] < 0`, relaxed like Theta.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Hinf {
    /// The bound gamma, (rad/s) per N m for z the LOS-rate errors and w the disturbance torques.
    /// Required except in `min-gamma` mode, where it is the result: the minimum times `backoff`.
    pub gamma: Option<f64>,
    /// `min-gamma` mode: the deployed design is re-solved at `backoff * gamma_min` (>= 1), a
    /// feasibility solve whose central point keeps margin in every condition.
    pub backoff: f64,
    /// The state indices that make up z (0-based).
    pub outputs: Vec<usize>,
}

impl Default for Hinf {
    /// `min-gamma`'s default: z the LOS-rate errors, back-off 1.1.
    fn default() -> Self {
        Hinf { gamma: None, backoff: Self::BACKOFF, outputs: Self::RATE_ERRORS.to_vec() }
    }
}

impl Hinf {
    /// The LOS-rate errors of the gimbal's state `[int omega_ey, omega_ey, int omega_ez, omega_ez]`.
    pub const RATE_ERRORS: [usize; 2] = [1, 3];
    /// The default back-off from the minimum gamma.
    pub(crate) const BACKOFF: f64 = 1.1;

    /// `C`, p x n.
    pub(crate) fn c(&self, n: usize) -> DMatrix<f64> {
        let mut c = DMatrix::zeros(self.outputs.len(), n);
        for (r, &i) in self.outputs.iter().enumerate() {
            c[(r, i)] = 1.0;
        }
        c
    }
}

/// The most grid points of an alpha line search (one LMI solve each).
pub(crate) const MAX_ALPHA_GRID: usize = 1000;
/// The most golden-section steps of an alpha line search.
pub(crate) const MAX_ALPHA_REFINE: usize = 100;

/// The alpha line search of `min-c2` and `analysis` modes: a grid on `[min, max]` followed by a
/// golden-section refinement around the best grid point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AlphaSearch {
    /// Lower end, 1/s (>= 0).
    pub min: f64,
    /// Upper end, 1/s; `None`: 0.999 times the cap `ln(c2^2/c1^2)/T` of the configured c2.
    pub max: Option<f64>,
    /// Number of grid points (>= 2).
    pub grid: usize,
    /// Golden-section steps after the grid (0 keeps the grid's best).
    pub refine: usize,
}

impl Default for AlphaSearch {
    fn default() -> Self {
        AlphaSearch { min: 0.0, max: None, grid: 12, refine: 12 }
    }
}

/// Solver settings passed to the LMI layer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverOptions {
    /// The margin that turns each strict inequality `F > 0` of (39)-(45) into `F >= margin * I`.
    pub margin: f64,
    /// Interior-point iteration limit.
    pub max_iter: u32,
    /// Feasibility and duality-gap tolerance of the interior-point solver.
    pub tol: f64,
    /// Time limit per solve, s (`None`: unlimited).
    pub time_limit_s: Option<f64>,
    /// `max-margin` mode: bound `||x||_2 <= radius` on the vector of all scalar unknowns (LMI Lab's
    /// feasibility radius).
    pub radius: f64,
    /// Print the solver's iteration log.
    pub verbose: bool,
    /// The time scale of the scaled coordinates the LMIs are solved in, rad/s
    /// ([`super::scaling`]). `None`: see [`SynthesisOptions::scaling_bandwidth`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bandwidth: Option<f64>,
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            margin: 1e-6,
            max_iter: 200,
            tol: 1e-8,
            time_limit_s: None,
            radius: 1e4,
            verbose: false,
            bandwidth: None,
        }
    }
}

/// How to synthesise: the mode and everything that is not the FTB specification itself.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthesisOptions {
    /// What to compute.
    pub mode: Mode,
    /// How K(p) is scheduled (decides the relaxation).
    pub scheduling: Scheduling,
    /// Bound on the spectral norm of every vertex gain, `||K_j||_2 <= gain_bound`, in SI units of
    /// the state (N m/rad on the angle columns, N m s/rad on the rate columns; the rate gains
    /// dominate). `None`: unbounded (a warning in `min-c2` mode).
    pub gain_bound: Option<f64>,
    /// The optional stability / decay-rate condition.
    pub stability: Option<Stability>,
    /// The alpha line search (`min-c2` and `analysis` modes).
    pub alpha_search: AlphaSearch,
    /// `analysis` mode: the gains to analyse, one 2 x 4 (m x n) matrix per vertex.
    pub gains: Option<Vec<DMatrix<f64>>>,
    /// Solver settings.
    pub solver: SolverOptions,
    /// The optional pole region (damping, disk).
    pub pole_region: Option<PoleRegion>,
    /// The optional H-infinity condition (`min-gamma` mode: the default one when `None`).
    pub hinf: Option<Hinf>,
    /// The bisection of `max-decay` mode.
    pub decay_search: DecaySearch,
}

impl Default for SynthesisOptions {
    fn default() -> Self {
        SynthesisOptions {
            mode: Mode::Feasibility,
            scheduling: Scheduling::Exact,
            gain_bound: None,
            stability: None,
            alpha_search: AlphaSearch::default(),
            gains: None,
            solver: SolverOptions::default(),
            pole_region: None,
            hinf: None,
            decay_search: DecaySearch::default(),
        }
    }
}

impl SynthesisOptions {
    /// Whether the LMIs are solved in scaled coordinates ([`super::scaling`]), and with which
    /// bandwidth: `None` solves them as written (the paper's FTB problem alone, so that its
    /// solution stays the one documented in `docs/synthesis.md`); `Some(None)` normalises the
    /// torques only (the default whenever a decay rate is asked for); `Some(Some(w0))` also scales
    /// time by `w0` and the integral states by `1/w0` (`solver.bandwidth`).
    pub fn scaling_bandwidth(&self) -> Option<Option<f64>> {
        if let Some(w) = self.solver.bandwidth {
            return Some(Some(w));
        }
        (self.stability.is_some()
            || self.pole_region.is_some()
            || self.hinf.is_some()
            || matches!(self.mode, Mode::MinGamma | Mode::MaxDecay))
        .then_some(None)
    }

    /// Checks every value (the field names are those of the design file).
    pub(crate) fn validate(&self) -> Result<()> {
        if let Some(k) = self.gain_bound
            && !(k.is_finite() && k > 0.0)
        {
            return Err(Error::input(None, "gain_bound", format!("must be a finite number > 0, got {k}")));
        }
        if let Some(s) = self.stability
            && !(s.decay_rate.is_finite() && s.decay_rate >= 0.0)
        {
            return Err(Error::input(
                None,
                "stability.decay_rate",
                format!("must be a finite rate >= 0 1/s, got {}", s.decay_rate),
            ));
        }
        if let Some(pr) = self.pole_region {
            if let Some(z) = pr.min_damping
                && !(z.is_finite() && z > 0.0 && z < 1.0)
            {
                return Err(Error::input(
                    None,
                    "pole_region.min_damping",
                    format!("must be a damping ratio in (0, 1), got {z}"),
                ));
            }
            if let Some(w) = pr.max_frequency
                && !(w.is_finite() && w > 0.0)
            {
                return Err(Error::input(
                    None,
                    "pole_region.max_frequency",
                    format!("must be a finite frequency > 0 rad/s, got {w}"),
                ));
            }
            if let Some(f) = pr.sample_rate_hz
                && !(f.is_finite() && f > 0.0)
            {
                return Err(Error::input(
                    None,
                    "pole_region.sample_rate_hz",
                    format!("must be a finite rate > 0 Hz, got {f}"),
                ));
            }
            if pr.min_damping.is_none() && pr.radius().is_none() {
                return Err(Error::input(
                    None,
                    "pole_region",
                    "asks for nothing: give min_damping, max_frequency or sample_rate_hz",
                ));
            }
        }
        if let Some(h) = &self.hinf {
            if let Some(g) = h.gamma
                && !(g.is_finite() && g > 0.0)
            {
                return Err(Error::input(
                    None,
                    "hinf.gamma",
                    format!("must be a finite number > 0, got {g}"),
                ));
            }
            if !(h.backoff.is_finite() && h.backoff >= 1.0) {
                return Err(Error::input(
                    None,
                    "hinf.backoff",
                    format!("must be a finite factor >= 1, got {}", h.backoff),
                ));
            }
            if h.outputs.is_empty() {
                return Err(Error::input(None, "hinf.outputs", "must name at least one state"));
            }
            match (self.mode, h.gamma) {
                (Mode::MinGamma, Some(g)) => {
                    return Err(Error::input(
                        None,
                        "hinf.gamma",
                        format!(
                            "is the result in min-gamma mode, not a setting (got {g}); remove it, or use \
                             mode = \"feasibility\" to impose it"
                        ),
                    ));
                }
                (m, None) if m != Mode::MinGamma => {
                    return Err(Error::input(
                        None,
                        "hinf.gamma",
                        format!(
                            "is missing: {} mode imposes a given bound; give hinf.gamma, or use mode = \
                             \"min-gamma\" to minimise it",
                            m.name()
                        ),
                    ));
                }
                _ => {}
            }
        }
        let ds = &self.decay_search;
        if let Some(m) = ds.max
            && !(m.is_finite() && m > 0.0)
        {
            return Err(Error::input(
                None,
                "decay_search.max",
                format!("must be a finite rate > 0 1/s, got {m}"),
            ));
        }
        if !(ds.backoff.is_finite() && ds.backoff > 0.0 && ds.backoff <= 1.0) {
            return Err(Error::input(
                None,
                "decay_search.backoff",
                format!("must be a factor in (0, 1], got {}", ds.backoff),
            ));
        }
        if !(ds.rel_tol.is_finite() && ds.rel_tol >= 1e-6 && ds.rel_tol < 1.0) {
            return Err(Error::input(
                None,
                "decay_search.rel_tol",
                format!("must be in [1e-6, 1), got {}", ds.rel_tol),
            ));
        }
        if self.mode == Mode::MaxDecay {
            if let (Some(m), Some(s)) = (ds.max, self.stability)
                && m <= s.decay_rate
            {
                return Err(Error::input(
                    None,
                    "decay_search.max",
                    format!(
                        "must be above stability.decay_rate = {} (the floor of the search), got {m}",
                        s.decay_rate
                    ),
                ));
            }
            if self.gain_bound.is_none()
                && self.pole_region.and_then(|p| p.radius()).is_none()
                && ds.max.is_none()
            {
                return Err(Error::input(
                    None,
                    "mode",
                    "max-decay needs something that bounds the gains (else any decay rate is certifiable with \
                     gains that grow without limit): set gain_bound, a pole_region disk (max_frequency or \
                     sample_rate_hz), or decay_search.max",
                ));
            }
        }
        let a = &self.alpha_search;
        if !(a.min.is_finite() && a.min >= 0.0) {
            return Err(Error::input(
                None,
                "alpha_search.min",
                format!("must be finite and >= 0, got {}", a.min),
            ));
        }
        if let Some(max) = a.max
            && !(max.is_finite() && max > a.min)
        {
            return Err(Error::input(
                None,
                "alpha_search.max",
                format!("must be finite and > alpha_search.min = {}, got {max}", a.min),
            ));
        }
        if a.grid < 2 {
            return Err(Error::input(None, "alpha_search.grid", format!("must be >= 2, got {}", a.grid)));
        }
        // Each grid point and refinement step is one LMI solve: a typo like grid = 1000000 would
        // run for days.
        if a.grid > MAX_ALPHA_GRID {
            return Err(Error::input(
                None,
                "alpha_search.grid",
                format!("must be <= {MAX_ALPHA_GRID} (one LMI solve per point), got {}", a.grid),
            ));
        }
        if a.refine > MAX_ALPHA_REFINE {
            return Err(Error::input(
                None,
                "alpha_search.refine",
                format!(
                    "must be <= {MAX_ALPHA_REFINE} (golden-section steps; 60 already narrow the interval by \
                     1e-12), got {}",
                    a.refine
                ),
            ));
        }
        let s = &self.solver;
        if !(s.margin.is_finite() && s.margin > 0.0) {
            return Err(Error::input(
                None,
                "solver.margin",
                format!("must be a finite number > 0, got {}", s.margin),
            ));
        }
        if !(s.tol.is_finite() && s.tol > 0.0 && s.tol < 1e-2) {
            return Err(Error::input(None, "solver.tol", format!("must be in (0, 1e-2), got {}", s.tol)));
        }
        if s.max_iter == 0 {
            return Err(Error::input(None, "solver.max_iter", "must be >= 1, got 0"));
        }
        if let Some(tl) = s.time_limit_s
            && (tl.is_nan() || tl <= 0.0)
        {
            return Err(Error::input(None, "solver.time_limit_s", format!("must be > 0 s, got {tl}")));
        }
        if let Some(w) = s.bandwidth
            && !(w.is_finite() && w > 0.0)
        {
            return Err(Error::input(
                None,
                "solver.bandwidth",
                format!("must be a finite rate > 0 rad/s, got {w}"),
            ));
        }
        if !(s.radius.is_finite() && s.radius > 0.0) {
            return Err(Error::input(
                None,
                "solver.radius",
                format!("must be a finite number > 0, got {}", s.radius),
            ));
        }
        match (self.mode, &self.gains) {
            (Mode::Analysis, None) => {
                return Err(Error::input(None, "gains", "analysis mode needs the gains to analyse"));
            }
            (Mode::Analysis, Some(g)) => {
                for (j, k) in g.iter().enumerate() {
                    if let Some(v) = k.iter().find(|v| !v.is_finite()) {
                        return Err(Error::input(
                            None,
                            format!("gains[{j}]"),
                            format!("every entry must be a finite number, got {v}"),
                        ));
                    }
                }
            }
            (_, Some(_)) => {
                return Err(Error::input(
                    None,
                    "gains",
                    format!("gains are only used in analysis mode, not in {} mode", self.mode.name()),
                ));
            }
            _ => {}
        }
        Ok(())
    }
}

/// Converts a fixed-size gain to the dynamic form used by the synthesis.
pub fn gain_to_dmatrix(k: &Matrix2x4<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(2, 4, |i, j| k[(i, j)])
}

/// Converts a fixed-size 4 x 4 weight to the dynamic form used by the synthesis.
pub fn weight_to_dmatrix(r: &Matrix4<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(4, 4, |i, j| r[(i, j)])
}

/// A design problem, resolved and validated: everything [`super::design`] needs. Built from a design
/// file by `config::design`, or in Rust from [`DesignSetup::paper`] with the fields changed.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignSetup {
    /// How the gimbal was named: `"paper"` or the path as written in the file.
    pub gimbal_ref: String,
    /// The gimbal's parameters.
    pub params: GimbalParams,
    /// LPV form.
    pub form: LpvForm,
    /// The scheduling box.
    pub bounds: SchedulingBox,
    /// The FTB specification.
    pub spec: FtbSpec,
    /// Mode and options.
    pub options: SynthesisOptions,
    /// Whether the analysis gains are the paper's published ones (eq 48).
    pub gains_are_paper: bool,
    /// The disturbance budget `d` was derived from (`[budget]`), if any.
    pub budget: Option<super::budget::DisturbanceBudget>,
    /// The peak-error tolerance `R` and `c2` were derived from (`[tolerance]`), if any.
    pub tolerance: Option<super::budget::Tolerance>,
    /// The design file, if any.
    pub source: Option<PathBuf>,
    /// The loop the design is made for (`[loop]`): the search of `tune::design_to_loop` chooses
    /// the synthesis's knobs for it.
    pub loop_spec: Option<super::loop_spec::LoopSpec>,
}

impl DesignSetup {
    /// The paper's design problem (the built-in default): Table 1, the paper's LPV form,
    /// `omega_ax0 = omega_ay0 = 0.5` rad/s, theta = 20 deg, `c1 = 1`, `c2 = 165`, `T = 13`,
    /// `d = 1`, `alpha = 0.2`, `R = I`, feasibility mode, exact scheduling.
    pub fn paper() -> Self {
        DesignSetup {
            gimbal_ref: "paper".into(),
            params: GimbalParams::paper(),
            form: LpvForm::Paper,
            bounds: SchedulingBox::fixed_theta(PAPER_OMEGA0, PAPER_OMEGA0, PAPER_THETA_DEG.to_radians()),
            spec: FtbSpec::paper(),
            options: SynthesisOptions::default(),
            gains_are_paper: false,
            budget: None,
            tolerance: None,
            source: None,
            loop_spec: None,
        }
    }

    /// The setup, checked as a whole: every value ([`FtbSpec::validate`],
    /// [`SynthesisOptions::validate`], the box) and the combinations those cannot see (the paper's
    /// scheduling rule needs its 4-vertex box, analysis gains come one per vertex). The design file
    /// ends with it (`config::design`); a setup built in Rust may call it to fail early.
    pub(crate) fn validated(self) -> Result<Self> {
        super::check_setup(&self.bounds, &self.spec, &self.options)?;
        Ok(self)
    }

    /// The LPV model of the setup.
    pub fn model(&self) -> LpvModel {
        LpvModel::new(self.params.clone(), self.form)
    }
}
