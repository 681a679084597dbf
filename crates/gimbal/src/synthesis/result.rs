//! The design result: what a synthesis produced, as a serde type written to and read from the
//! design JSON that the other commands (`simulate`, `verify`, `reproduce`) load.
//!
//! Matrices are row-major nested lists. `config::design::read_design_json` refuses a file whose shapes, numbers
//! or certificate are wrong: it rebuilds the vertices from the file's own settings (gimbal
//! parameters, LPV form, box) and compares them with the stored ones, checks `L_j = K_j X`, and
//! re-runs the independent check ([`super::verify`]) of every condition. A tampered file is refused
//! with an error naming what does not hold.

use super::spec::{
    AlphaSearch, DecaySearch, FtbSpec, Hinf, Mode, PoleRegion, Scheduling, SolverOptions, Stability,
};
use super::spectrum::Spectra;
use super::verify::{CertificateValues, CheckInput, ConditionCheck, PlantVertex, recheck, x_from_q1};
use crate::error::{Error, Result};
use crate::lpv::{LpvForm, LpvModel, Polytope, SchedulingBox, ThetaRange};
use crate::model::GimbalParams;
use nalgebra::{DMatrix, Matrix2x4};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `format` tag of a design JSON.
pub(crate) const FORMAT: &str = "gimbal-design";
/// The version of the design JSON layout.
pub(crate) const VERSION: u32 = 1;

/// A row-major matrix as nested lists.
pub(crate) type Rows = Vec<Vec<f64>>;

/// Row-major nested lists of a matrix.
pub(crate) fn to_rows(m: &DMatrix<f64>) -> Rows {
    (0..m.nrows()).map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect()).collect()
}

/// The matrix of row-major nested lists, checked to be `rows x cols` and finite; `field` names it.
pub(crate) fn from_rows(
    field: &str,
    r: &Rows,
    rows: usize,
    cols: usize,
    file: Option<&Path>,
) -> Result<DMatrix<f64>> {
    if r.len() != rows || r.iter().any(|row| row.len() != cols) {
        let got: Vec<usize> = r.iter().map(Vec::len).collect();
        return Err(Error::input(
            file,
            field,
            format!("must be a {rows} x {cols} matrix (row-major lists), got rows of lengths {got:?}"),
        ));
    }
    let m = DMatrix::from_fn(rows, cols, |i, j| r[i][j]);
    if let Some(v) = m.iter().find(|v| !v.is_finite()) {
        return Err(Error::input(file, field, format!("every entry must be a finite number, got {v}")));
    }
    Ok(m)
}

/// The settings a design was made with (everything needed to rebuild its problem).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignSettings {
    /// c1.
    pub c1: f64,
    /// c2 as configured (in `min-c2` mode the ceiling of the search; the certified value is in the
    /// certificate).
    pub c2: f64,
    /// T, s.
    #[serde(rename = "T")]
    pub t: f64,
    /// d.
    pub d: f64,
    /// The alpha of the certificate, 1/s (in `min-c2` and `analysis` modes the one the line search
    /// found).
    pub alpha: f64,
    /// The cap `ln(c2^2/c1^2)/T` of the configured c2, 1/s.
    pub alpha_cap: f64,
    /// State weight R.
    #[serde(rename = "R")]
    pub r: Rows,
    /// Mode.
    pub mode: Mode,
    /// Scheduling rule.
    pub scheduling: Scheduling,
    /// Lowest elevation of the box, rad.
    pub theta_min: f64,
    /// Highest elevation of the box, rad (equal to `theta_min` for a fixed elevation).
    pub theta_max: f64,
    /// Half-width of the omega_ax range, rad/s.
    pub omega_ax0: f64,
    /// Half-width of the omega_ay range, rad/s.
    pub omega_ay0: f64,
    /// LPV form.
    pub form: LpvForm,
    /// How the gimbal was named (`paper` or a path).
    pub gimbal: String,
    /// The gimbal's parameters.
    pub gimbal_params: GimbalParams,
    /// Gain bound, N m s/rad.
    pub gain_bound: Option<f64>,
    /// Stability option.
    pub stability: Option<Stability>,
    /// The alpha line search (`min-c2`, `analysis`).
    pub alpha_search: Option<AlphaSearch>,
    /// Solver settings (the margin of the strict inequalities among them).
    pub solver: SolverOptions,
    /// The pole region asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pole_region: Option<PoleRegion>,
    /// The H-infinity condition asked for (`gamma` null: minimised; the certified bound is
    /// `certificate.gamma`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hinf: Option<Hinf>,
    /// The bisection of `max-decay` mode.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub decay_search: Option<DecaySearch>,
    /// The loop the design is made for (`[loop]`): it runs sampled at that rate with that delay.
    #[serde(default, rename = "loop", skip_serializing_if = "Option::is_none")]
    pub loop_spec: Option<super::loop_spec::LoopSpec>,
    /// Which settings are this project's choices rather than the paper's.
    pub notes: Vec<String>,
}

impl DesignSettings {
    /// The scheduling box.
    pub(crate) fn bounds(&self) -> SchedulingBox {
        SchedulingBox {
            omega_ax0: self.omega_ax0,
            omega_ay0: self.omega_ay0,
            theta: ThetaRange { min: self.theta_min, max: self.theta_max },
        }
    }

    /// The LPV model.
    pub fn model(&self) -> LpvModel {
        LpvModel::new(self.gimbal_params.clone(), self.form)
    }
}

/// One vertex as stored.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VertexJson {
    /// rad/s.
    pub omega_ax: f64,
    /// rad/s.
    pub omega_ay: f64,
    /// rad.
    pub theta: f64,
    /// A (4 x 4).
    #[serde(rename = "A")]
    pub a: Rows,
    /// B (4 x 2).
    #[serde(rename = "B")]
    pub b: Rows,
    /// G (4 x 2).
    #[serde(rename = "G")]
    pub g: Rows,
}

/// The certificate as stored.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CertificateJson {
    /// Q1 (4 x 4).
    #[serde(rename = "Q1")]
    pub q1: Rows,
    /// Q2 (2 x 2).
    #[serde(rename = "Q2")]
    pub q2: Rows,
    /// `L_j = K_j X` (2 x 4 each, one per vertex; in analysis mode computed from the given gains).
    #[serde(rename = "L")]
    pub l: Vec<Rows>,
    /// `X = R^{-1/2} Q1 R^{-1/2}` (4 x 4), for convenience.
    #[serde(rename = "X")]
    pub x: Rows,
    /// lambda_1.
    pub lambda1: f64,
    /// lambda_2.
    pub lambda2: f64,
    /// lambda_3 (unused by (41)).
    pub lambda3: f64,
    /// The c2 that (41) holds with (the configured one, or the optimised one in `min-c2` and
    /// `analysis` modes).
    pub c2: f64,
    /// The smallest c2 (41) admits with these lambdas.
    pub c2_lmi: f64,
    /// The bound the Lyapunov certificate proves directly (never above `c2`).
    pub c2_lyapunov: f64,
    /// The smallest eigenvalue margin over the FTB conditions (39)-(43).
    pub min_margin: f64,
    /// Every condition with its margin, from the independent check.
    pub conditions: Vec<ConditionCheck>,
    /// Whether the LMI layer's own eigenvalue certificate passed.
    pub lmi_layer_certified: bool,
    /// Whether the independent check passed (a design is only written when it did).
    pub certified: bool,
    /// The certified L2-gain bound from w to z (`settings.hinf`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma: Option<f64>,
    /// `min-gamma` mode: the minimum gamma (`gamma` is `hinf.backoff` times it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma_min: Option<f64>,
    /// `max-decay` mode: the largest decay rate the bisection certified, 1/s (the certified
    /// `pole_region.decay_rate` is `decay_search.backoff` times it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub decay_rate_max: Option<f64>,
    /// The pole region as certified (absent fields null): frozen poles with `Re <= -decay_rate`,
    /// damping `>= min_damping`, `|lambda| <= max_frequency`, for every point of the polytope.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pole_region: Option<PoleRegionClaim>,
}

/// The pole region a certificate proves for every frozen closed-loop pole `lambda` of the
/// polytope (absent parts null): `Re lambda <= -decay_rate`, damping `>= min_damping`,
/// `|lambda| <= max_frequency`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoleRegionClaim {
    /// 1/s.
    pub decay_rate: Option<f64>,
    /// Damping ratio.
    pub min_damping: Option<f64>,
    /// rad/s.
    pub max_frequency: Option<f64>,
}

impl PoleRegionClaim {
    /// The claim of these options (`None` when they ask for no region).
    pub(crate) fn of(stability: Option<Stability>, region: Option<PoleRegion>) -> Option<Self> {
        (stability.is_some() || region.is_some()).then(|| PoleRegionClaim {
            decay_rate: stability.map(|s| s.decay_rate),
            min_damping: region.and_then(|p| p.min_damping),
            max_frequency: region.and_then(|p| p.radius()),
        })
    }
}

/// One point of the `max-decay` bisection.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DecayPoint {
    /// The decay rate tried, 1/s.
    pub decay_rate: f64,
    /// `certified`, `infeasible` or `numerical failure`.
    pub verdict: String,
}

/// The solver's report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverReport {
    /// The status of the final solve.
    pub status: String,
    /// Interior-point iterations of the final solve.
    pub iterations: u32,
    /// Wall time of all solves, s.
    pub solve_time_s: f64,
    /// Number of LMI solves (more than one with a line search).
    pub solves: usize,
}

/// One point of an alpha line search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AlphaPoint {
    /// alpha, 1/s.
    pub alpha: f64,
    /// The smallest certified c2 at this alpha (`None`: infeasible or not certified).
    pub c2: Option<f64>,
    /// The largest `||K_j||_2` of the design at this alpha (`None` in analysis mode or infeasible).
    pub gain_norm: Option<f64>,
}

/// The published gains beside the design's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperComparison {
    /// The gains of eq 48.
    pub paper_gains: Vec<Rows>,
    /// `||K_j - K_j^paper||_F / ||K_j^paper||_F` per vertex.
    pub relative_difference: Vec<f64>,
}

/// A finished, certified design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Design {
    /// Always `FORMAT` (`"gimbal-design"`).
    pub format: String,
    /// Always `VERSION`.
    pub version: u32,
    /// The settings.
    pub settings: DesignSettings,
    /// The vertices of the polytope, in the order of [`crate::lpv::Polytope`].
    pub vertices: Vec<VertexJson>,
    /// The vertex gains `K_j` (2 x 4 each), `u = K(p) x`, `K(p) = sum_j p_j K_j`.
    pub gains: Vec<Rows>,
    /// The certificate.
    pub certificate: CertificateJson,
    /// LMI Lab's `tmin` (negative: strictly feasible): minus the smallest margin of all checked LMIs.
    pub tmin: f64,
    /// The solver's report.
    pub solver: SolverReport,
    /// Closed-loop spectra.
    pub spectra: Spectra,
    /// The alpha line search, if one was run.
    pub alpha_search: Option<Vec<AlphaPoint>>,
    /// The `max-decay` bisection, if one was run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub decay_search: Option<Vec<DecayPoint>>,
    /// The comparison with eq 48 (for the paper's 4-vertex box).
    pub paper_comparison: Option<PaperComparison>,
    /// Warnings for a person (unstable poles, no gain bound in `min-c2`, ...).
    pub warnings: Vec<String>,
    /// How `d^2` was made up, for a design with a `[budget]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub budget: Option<super::budget::DisturbanceBudget>,
    /// The peak-error specification, for a design with a `[tolerance]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<ToleranceReport>,
    /// The search that made a design to a `[loop]` specification: what it tried, what it cost.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub loop_search: Option<super::loop_spec::LoopSearch>,
    /// For a design with a `[budget]`: the invariant-ellipsoid bound on `|e_y|`, `|e_z|` for the
    /// budget's amplitude bounds (`synthesis::peak`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_bound: Option<super::peak::PeakBound>,
}

/// The peak-error tolerance of a design and what its certificate guarantees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ToleranceReport {
    /// The tolerance asked for, `(|e_y|, |e_z|)`, deg/s.
    pub peak_error_deg_s: [f64; 2],
    /// The bound on the error integrals asked for, deg.
    pub integral_deg: [f64; 2],
    /// What the certificate guarantees: `c2 sqrt((R^-1)_22)`, `c2 sqrt((R^-1)_44)` with the certified
    /// c2, deg/s (at most the tolerance).
    pub guaranteed_peak_deg_s: [f64; 2],
}

impl Design {
    /// The gains as 2 x 4 matrices.
    pub fn gain_matrices(&self) -> Vec<Matrix2x4<f64>> {
        self.gains.iter().map(|k| Matrix2x4::from_fn(|i, j| k[i][j])).collect()
    }

    /// The polytope the design was made for, rebuilt from its settings.
    pub fn polytope(&self) -> Result<Polytope> {
        self.settings.model().polytope(&self.settings.bounds())
    }

    /// Serialises to pretty JSON.
    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string_pretty(self)
            .map_err(|e| Error::Numerical(format!("cannot serialise the design: {e}")))
    }

    /// The checks of a design JSON on a parsed design (see the module docs; the file is read by
    /// `config::design::read_design_json`).
    pub(crate) fn check(&self, file: Option<&Path>) -> Result<()> {
        let bad = |field: &str, reason: String| Error::input(file, field, reason);
        if self.format != FORMAT || self.version != VERSION {
            return Err(bad(
                "format",
                format!(
                    "expected format \"{FORMAT}\" version {VERSION}, got \"{}\" version {}",
                    self.format, self.version
                ),
            ));
        }
        let s = &self.settings;
        let spec = FtbSpec {
            c1: s.c1,
            c2: s.c2,
            t: s.t,
            d: s.d,
            alpha: s.alpha,
            r: from_rows("settings.R", &s.r, 4, 4, file)?,
        };
        spec.validate().map_err(|e| prefix(e, file, "settings."))?;
        let poly = self.polytope().map_err(|e| prefix(e, file, "settings."))?;
        if self.vertices.len() != poly.len() {
            return Err(bad(
                "vertices",
                format!("{} vertices stored, but the settings' box has {}", self.vertices.len(), poly.len()),
            ));
        }
        let mut plant = Vec::with_capacity(poly.len());
        for (i, (vj, v)) in self.vertices.iter().zip(&poly.vertices).enumerate() {
            let a = from_rows(&format!("vertices[{i}].A"), &vj.a, 4, 4, file)?;
            let b = from_rows(&format!("vertices[{i}].B"), &vj.b, 4, 2, file)?;
            let g = from_rows(&format!("vertices[{i}].G"), &vj.g, 4, 2, file)?;
            let pv = PlantVertex::from_vertex(v);
            let close = |x: &DMatrix<f64>, y: &DMatrix<f64>| (x - y).amax() <= 1e-9 * y.amax().max(1.0);
            let pt_ok =
                [(vj.omega_ax, v.point.omega_ax), (vj.omega_ay, v.point.omega_ay), (vj.theta, v.point.theta)]
                    .iter()
                    .all(|(p, q)| (p - q).abs() <= 1e-12 * q.abs().max(1.0));
            if !(pt_ok && close(&a, &pv.a) && close(&b, &pv.b) && close(&g, &pv.g)) {
                return Err(bad(
                    &format!("vertices[{i}]"),
                    "does not match the vertex rebuilt from the file's own settings (gimbal, form, \
                     box): the file was modified or is inconsistent"
                        .into(),
                ));
            }
            plant.push(PlantVertex { a, b, g });
        }
        if self.gains.len() != poly.len() {
            return Err(bad("gains", format!("{} gains for {} vertices", self.gains.len(), poly.len())));
        }
        let gains: Vec<DMatrix<f64>> = self
            .gains
            .iter()
            .enumerate()
            .map(|(j, k)| from_rows(&format!("gains[{j}]"), k, 2, 4, file))
            .collect::<Result<_>>()?;
        let c = &self.certificate;
        let cert = CertificateValues {
            q1: from_rows("certificate.Q1", &c.q1, 4, 4, file)?,
            q2: from_rows("certificate.Q2", &c.q2, 2, 2, file)?,
            lambda1: c.lambda1,
            lambda2: c.lambda2,
            lambda3: c.lambda3,
        };
        for (f, v) in [("lambda1", c.lambda1), ("lambda2", c.lambda2), ("lambda3", c.lambda3), ("c2", c.c2)] {
            if !v.is_finite() {
                return Err(bad(&format!("certificate.{f}"), format!("must be a finite number, got {v}")));
            }
        }
        let sym = |m: &DMatrix<f64>| (m - m.transpose()).amax() <= 1e-12 * m.amax().max(f64::MIN_POSITIVE);
        if !sym(&cert.q1) || !sym(&cert.q2) {
            return Err(bad("certificate", "Q1 and Q2 must be symmetric".into()));
        }
        if c.l.len() != poly.len() {
            return Err(bad("certificate.L", format!("{} matrices for {} vertices", c.l.len(), poly.len())));
        }
        let x = x_from_q1(&cert.q1, &spec.r);
        for (j, (lj, kj)) in c.l.iter().zip(&gains).enumerate() {
            let l = from_rows(&format!("certificate.L[{j}]"), lj, 2, 4, file)?;
            let kx = kj * &x;
            if (&l - &kx).amax() > 1e-8 * kx.amax().max(l.amax()).max(f64::MIN_POSITIVE) {
                return Err(bad(
                    &format!("certificate.L[{j}]"),
                    format!("is not K_{} X (X = R^-1/2 Q1 R^-1/2): gains and certificate disagree", j + 1),
                ));
            }
        }
        let fixed_c2 = matches!(s.mode, Mode::Feasibility | Mode::MaxMargin);
        if c.c2.is_nan() || c.c2 <= s.c1 || (fixed_c2 && c.c2 != s.c2) {
            return Err(bad("certificate.c2", format!("{} is not a valid c2 for these settings", c.c2)));
        }
        // The claims of the certificate, checked against what the settings asked for, are what
        // is re-verified: in max-decay mode the decay rate is the result, in min-gamma mode gamma.
        let asked = PoleRegionClaim::of(s.stability, s.pole_region);
        let claim = c.pole_region;
        let claim_ok = match (s.mode, asked, claim) {
            (Mode::MaxDecay, _, Some(cl)) => {
                let floor = s.stability.map_or(0.0, |st| st.decay_rate);
                let region = asked.map(|a| (a.min_damping, a.max_frequency)).unwrap_or((None, None));
                cl.decay_rate.is_some_and(|r| r.is_finite() && r >= floor)
                    && (cl.min_damping, cl.max_frequency) == region
            }
            (Mode::MaxDecay, _, None) => false,
            (_, a, cl) => a == cl,
        };
        if !claim_ok {
            return Err(bad(
                "certificate.pole_region",
                format!(
                    "{claim:?} is not what the settings ask for (stability {:?}, pole_region {:?}, mode {})",
                    s.stability,
                    s.pole_region,
                    s.mode.name()
                ),
            ));
        }
        let hinf = match (s.mode, &s.hinf) {
            (Mode::MinGamma, h) => Some(h.clone().unwrap_or_default()),
            (_, h) => h.clone(),
        };
        let gamma = match (&hinf, c.gamma) {
            (Some(h), Some(g)) if g.is_finite() && g > 0.0 && h.gamma.is_none_or(|hg| hg == g) => Some(g),
            (None, None) => None,
            _ => {
                return Err(bad(
                    "certificate.gamma",
                    format!(
                        "{:?} does not match settings.hinf {:?} in {} mode",
                        c.gamma,
                        s.hinf,
                        s.mode.name()
                    ),
                ));
            }
        };
        let v = recheck(&CheckInput {
            vertices: &plant,
            spec: &spec,
            c2: c.c2,
            scheduling: s.scheduling,
            gains: &gains,
            cert: &cert,
            gain_bound: if s.mode == Mode::Analysis { None } else { s.gain_bound },
            stability: claim.and_then(|cl| cl.decay_rate).map(|decay_rate| Stability { decay_rate }),
            pole_region: claim.filter(|cl| cl.min_damping.is_some() || cl.max_frequency.is_some()).map(
                |cl| PoleRegion {
                    min_damping: cl.min_damping,
                    max_frequency: cl.max_frequency,
                    sample_rate_hz: None,
                },
            ),
            hinf: hinf.as_ref().zip(gamma),
        });
        if !v.passed {
            let failing: Vec<String> = v
                .checks
                .iter()
                .filter(|c| !c.passed)
                .map(|c| format!("{} (margin {:.3e})", c.name, c.margin))
                .collect();
            return Err(bad(
                "certificate",
                format!(
                    "does not verify against the file's own vertices and gains: {} fail{}; the file \
                     was modified or is not a certified design",
                    failing.join(", "),
                    if failing.len() == 1 { "s" } else { "" }
                ),
            ));
        }
        self.check_claims(&v, &spec.r, &poly, &gains, file)
    }

    /// Every number of the certificate the tool prints or copies (the c2 bounds, the margins,
    /// tmin, the spectra, the guaranteed peaks, the comparison with eq 48), recomputed from the
    /// file's matrices: an edited claim is refused, naming it and both values.
    fn check_claims(
        &self,
        v: &super::verify::Verification,
        r: &DMatrix<f64>,
        poly: &Polytope,
        gains: &[DMatrix<f64>],
        file: Option<&Path>,
    ) -> Result<()> {
        let differs = |field: &str, stored: f64, derived: f64| -> Result<()> {
            // the same arithmetic on the same numbers (JSON keeps every bit): only rounding apart
            let tol = 1e-7 * stored.abs().max(derived.abs()) + 1e-12;
            if (stored - derived).abs() <= tol {
                Ok(())
            } else {
                Err(Error::input(
                    file,
                    field,
                    format!(
                        "is {}, but the file's own matrices give {}: the claim was edited or is not this \
                         design's",
                        crate::float::fmt_f64(stored),
                        crate::float::fmt_f64(derived)
                    ),
                ))
            }
        };
        let c = &self.certificate;
        differs("certificate.c2_lmi", c.c2_lmi, v.c2_lmi)?;
        differs("certificate.c2_lyapunov", c.c2_lyapunov, v.c2_lyapunov)?;
        differs("certificate.min_margin", c.min_margin, v.min_margin)?;
        differs("tmin", self.tmin, v.tmin)?;
        if !c.certified {
            return Err(Error::input(
                file,
                "certificate.certified",
                "is false: the file says the design is not certified, though the independent check passes (the claim was edited)",
            ));
        }
        if c.conditions.len() != v.checks.len() {
            return Err(Error::input(
                file,
                "certificate.conditions",
                format!(
                    "lists {} conditions, the independent check has {}",
                    c.conditions.len(),
                    v.checks.len()
                ),
            ));
        }
        for (i, (a, b)) in c.conditions.iter().zip(&v.checks).enumerate() {
            if a.name != b.name || a.group != b.group || a.passed != b.passed {
                return Err(Error::input(
                    file,
                    format!("certificate.conditions[{i}]"),
                    format!(
                        "is `{}` ({}), the independent check's is `{}` ({})",
                        a.name,
                        if a.passed { "passed" } else { "failed" },
                        b.name,
                        if b.passed { "passed" } else { "failed" }
                    ),
                ));
            }
            differs(&format!("certificate.conditions[{i}].margin"), a.margin, b.margin)?;
            differs(&format!("certificate.conditions[{i}].tolerance"), a.tolerance, b.tolerance)?;
        }
        let spectra = super::spectrum::closed_loop_spectra(
            &self.settings.model(),
            poly,
            gains,
            self.settings.scheduling,
        )?;
        let s = &self.spectra;
        differs("spectra.max_real", s.max_real, spectra.max_real)?;
        differs("spectra.grid_worst.max_real", s.grid_worst.max_real, spectra.grid_worst.max_real)?;
        if s.hurwitz != spectra.hurwitz
            || s.grid_points != spectra.grid_points
            || s.vertices.len() != spectra.vertices.len()
        {
            return Err(Error::input(
                file,
                "spectra",
                "does not match the spectra of the file's own gains and vertices",
            ));
        }
        for (j, (a, b)) in s.vertices.iter().zip(&spectra.vertices).enumerate() {
            differs(&format!("spectra.vertices[{j}].max_real"), a.max_real, b.max_real)?;
            if a.eigenvalues.len() != b.eigenvalues.len() {
                return Err(Error::input(
                    file,
                    format!("spectra.vertices[{j}].eigenvalues"),
                    "has the wrong length",
                ));
            }
            for (k, (x, y)) in a.eigenvalues.iter().zip(&b.eigenvalues).enumerate() {
                for (part, (p, q)) in ["re", "im"].iter().zip(x.iter().zip(y)) {
                    differs(&format!("spectra.vertices[{j}].eigenvalues[{k}] ({part})"), *p, *q)?;
                }
            }
        }
        if let Some(t) = &self.tolerance {
            let g = super::budget::guaranteed_peak(r, c.c2);
            for (i, axis) in ["e_y", "e_z"].iter().enumerate() {
                differs(
                    &format!("tolerance.guaranteed_peak_deg_s ({axis})"),
                    t.guaranteed_peak_deg_s[i],
                    g[i].to_degrees(),
                )?;
            }
        }
        if let Some(pc) = &self.paper_comparison {
            let paper: Vec<DMatrix<f64>> =
                crate::paper::eq48_gains().iter().map(super::spec::gain_to_dmatrix).collect();
            if pc.paper_gains.len() != paper.len()
                || pc.relative_difference.len() != gains.len().min(paper.len())
            {
                return Err(Error::input(
                    file,
                    "paper_comparison",
                    "does not have one entry per vertex of eq 48",
                ));
            }
            for (j, (stored, p)) in pc.paper_gains.iter().zip(&paper).enumerate() {
                let m = from_rows(&format!("paper_comparison.paper_gains[{j}]"), stored, 2, 4, file)?;
                if m != *p {
                    return Err(Error::input(
                        file,
                        format!("paper_comparison.paper_gains[{j}]"),
                        "is not the paper's eq-48 gain",
                    ));
                }
                differs(
                    &format!("paper_comparison.relative_difference[{j}]"),
                    pc.relative_difference[j],
                    (&gains[j] - p).norm() / p.norm(),
                )?;
            }
        }
        Ok(())
    }
}

fn prefix(e: Error, file: Option<&Path>, p: &str) -> Error {
    match e {
        Error::Input { field, reason, .. } => {
            Error::Input { file: file.map(Path::to_path_buf), field: format!("{p}{field}"), reason }
        }
        other => other,
    }
}
