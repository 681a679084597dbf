//! The polytopic LPV design model of the LOS stabilization loop (paper sec. 2.2, eqs 21-34).
//!
//! State, input and disturbance (SI units):
//!
//! ```text
//! x = [int omega_ey, omega_ey, int omega_ez, omega_ez]   (rad, rad/s, rad, rad/s)
//! u = [T_el, T_az]                                       (N m, motor torques)
//! w = [w_el, w_az]                                       (N m, see the form's G)
//! x_dot = A(omega_ax, omega_ay, theta) x + B(theta) u + G(theta) w
//! ```
//!
//! The scheduling parameters are the base rate projected on the outer gimbal's x and y axes,
//! `omega_ax = p cos psi + q sin psi`, `omega_ay = -p sin psi + q cos psi` (eqs 53-54), and the
//! elevation angle `theta`. Only rows 2 and 4 of A, B, G are non-zero apart from the two
//! integrator entries `A[(0, 1)] = A[(2, 3)] = 1`:
//!
//! ```text
//! A[(1,1)] = -K_ef / J_eyy
//! A[(1,3)] = -(J_exx - J_ezz) omega_ax / (J_eyy cos theta)
//! A[(3,1)] = g_y / Jbar_az,  g_y = omega_ax (J_azz + J_exx - cos^2 theta J_eyy) / cos theta   (eq 18)
//! A[(3,3)] = g_z / Jbar_az,  g_z = 2 tan theta (J_exx + J_azz) omega_ay - K_af                 (eq 19)
//! ```
//!
//! Two forms ([`LpvForm`]) share this A (the derivation confirms the paper's eq 23) and differ in
//! how the azimuth torque enters:
//!
//! * [`LpvForm::Paper`]: `B = G = J^-1` of eq 25, i.e. `B[(1,0)] = 1/J_eyy`, `B[(3,1)] = 1/Jbar_az`,
//!   exactly as printed.
//! * [`LpvForm::Derived`]: the true linearisation of the full model ([`crate::model`]) about
//!   `omega_ey = omega_ez = 0` with Coulomb friction off and viscous friction on:
//!   `B[(3,1)] = cos theta / Jbar_az`. The azimuth motor turns about z_A, which is tilted by theta
//!   from the LOS axis z_E, so only `cos theta` of its effect reaches omega_ez (the paper's own
//!   eq 16 carries this factor; eq 25 drops it). `G = B`: w is a pair of disturbance torques acting
//!   at the two joints exactly like the motors (Coulomb friction, the cable springs, whose torque
//!   depends on the joint angles that are not in x, and the equivalent joint torque of the base
//!   motion, see [`LpvModel::base_disturbance`]).
//!
//! A is affine in `omega_ax` and `omega_ay` for a fixed theta, so a box in those two parameters is
//! reproduced exactly by its four corners with multilinear weights. A is **not** affine in theta
//! (it holds `1/cos theta`, `tan theta` and `cos^2 theta` terms), so a polytope over a theta range
//! (eight corners) is an approximation that must be checked on a theta grid.
//!
//! The reduced equations divide by `cos theta` (eqs 14-15), so everything here refuses
//! `cos theta < MIN_COS_THETA` with an [`Error::Input`] naming `theta`. The full model has no such
//! singularity. The formulas are written out and compared in `docs/lpv.md`.

use crate::error::{Error, Result};
use crate::model::{GimbalParams, check_params};
use crate::paper;
use nalgebra::{Matrix2x4, Matrix4, Matrix4x2, Vector2, Vector3, Vector4};
use serde::{Deserialize, Serialize};

pub use crate::model::{MIN_COS_THETA, check_theta};

/// `(sin theta, cos theta)` where [`check_theta`] accepts theta, `None` elsewhere: the same rule
/// without building an error message (for per-step use).
#[inline]
pub(crate) fn theta_defined(theta: f64) -> Option<(f64, f64)> {
    let (s, c) = theta.sin_cos();
    (theta.is_finite() && c >= MIN_COS_THETA).then_some((s, c))
}

/// One value of the scheduling parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SchedulingPoint {
    /// Base rate projected on x_A, `p cos psi + q sin psi` (eq 53), rad/s.
    pub omega_ax: f64,
    /// Base rate projected on y_A, `-p sin psi + q cos psi` (eq 54), rad/s.
    pub omega_ay: f64,
    /// Elevation angle, rad.
    pub theta: f64,
}

impl SchedulingPoint {
    /// A point from its three coordinates.
    pub fn new(omega_ax: f64, omega_ay: f64, theta: f64) -> Self {
        SchedulingPoint { omega_ax, omega_ay, theta }
    }

    /// The coordinates in the order (omega_ax, omega_ay, theta), that of [`SchedulingBox::sides`].
    #[inline]
    pub(crate) fn coords(&self) -> [f64; 3] {
        [self.omega_ax, self.omega_ay, self.theta]
    }

    /// An [`Error::Input`] naming the first coordinate that is not finite.
    pub(crate) fn check_finite(&self) -> Result<()> {
        match self.coords().iter().position(|v| !v.is_finite()) {
            None => Ok(()),
            Some(k) => Err(Error::input(
                None,
                COORD_NAMES[k],
                format!("{} must be finite, got {}", COORD_NAMES[k], self.coords()[k]),
            )),
        }
    }

    /// The point seen by a gimbal at azimuth `psi` and elevation `theta` (rad) on a base turning at
    /// `omega_b = (p, q, r)` (rad/s), eqs 53-54.
    pub fn from_base(psi: f64, theta: f64, omega_b: &Vector3<f64>) -> Self {
        let (omega_ax, omega_ay) = crate::model::base_rate_projection(psi, omega_b);
        SchedulingPoint { omega_ax, omega_ay, theta }
    }
}

/// A closed range of elevation angles, rad; `min == max` is a fixed theta.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ThetaRange {
    /// Lowest theta, rad.
    pub min: f64,
    /// Highest theta, rad.
    pub max: f64,
}

impl ThetaRange {
    /// A fixed elevation angle.
    pub fn fixed(theta: f64) -> Self {
        ThetaRange { min: theta, max: theta }
    }

    /// Whether the range is a single angle.
    pub(crate) fn is_fixed(&self) -> bool {
        self.min == self.max
    }
}

/// The box of scheduling parameters a design must cover: `omega_ax` in `[-omega_ax0, omega_ax0]`,
/// `omega_ay` in `[-omega_ay0, omega_ay0]` (eqs 29-30) and theta in `theta`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SchedulingBox {
    /// Half-width of the omega_ax range, rad/s (>= 0; 0 fixes omega_ax = 0).
    pub omega_ax0: f64,
    /// Half-width of the omega_ay range, rad/s (>= 0; 0 fixes omega_ay = 0).
    pub omega_ay0: f64,
    /// The elevation angles covered, rad.
    pub theta: ThetaRange,
}

impl SchedulingBox {
    /// A box at one elevation angle: the paper's setting (four vertices).
    pub fn fixed_theta(omega_ax0: f64, omega_ay0: f64, theta: f64) -> Self {
        SchedulingBox { omega_ax0, omega_ay0, theta: ThetaRange::fixed(theta) }
    }

    /// Checks the box: finite non-negative half-widths, `theta.min <= theta.max`, both angles
    /// away from +-90 deg.
    pub(crate) fn validate(&self) -> Result<()> {
        for (field, v) in [("omega_ax0", self.omega_ax0), ("omega_ay0", self.omega_ay0)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::input(
                    None,
                    field,
                    format!("the half-width of the scheduling box must be finite and >= 0 rad/s, got {v}"),
                ));
            }
        }
        check_theta("theta.min", self.theta.min)?;
        check_theta("theta.max", self.theta.max)?;
        if self.theta.min > self.theta.max {
            return Err(Error::input(
                None,
                "theta",
                format!(
                    "theta.min = {} rad must not exceed theta.max = {} rad",
                    self.theta.min, self.theta.max
                ),
            ));
        }
        Ok(())
    }

    /// The `(low, high)` bounds of the three coordinates, in the order (omega_ax, omega_ay, theta).
    pub fn sides(&self) -> [(f64, f64); 3] {
        [
            (-self.omega_ax0, self.omega_ax0),
            (-self.omega_ay0, self.omega_ay0),
            (self.theta.min, self.theta.max),
        ]
    }

    /// The nearest point of the box (each coordinate clamped to its side).
    #[inline(always)]
    pub(crate) fn clamp(&self, pt: &SchedulingPoint) -> SchedulingPoint {
        let [ax, ay, th] = self.sides();
        SchedulingPoint {
            omega_ax: pt.omega_ax.clamp(ax.0, ax.1),
            omega_ay: pt.omega_ay.clamp(ay.0, ay.1),
            theta: pt.theta.clamp(th.0, th.1),
        }
    }
}

/// How the vertex weights `p_j` of `K(p) = sum_j p_j K_j` (eq 46) are computed from the scheduling
/// point. The rule is part of a design: it decides the relaxation of (42)-(43) the synthesis uses,
/// and the certificate covers only the rule it was made for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scheduling {
    /// The polytope's own convex (multilinear) weights ([`Polytope::convex_weights`]), the same ones
    /// that give `A(p) = sum_i p_i A_i`: the pairwise conditions `Theta_ii < 0`,
    /// `Theta_ij + Theta_ji < 0` (i < j) of eqs 42-43 suffice.
    #[default]
    Exact,
    /// The paper's weights of eqs 49-52 as printed ([`paper_weights`]), applied to K_1..K_4 in the
    /// printed order. They do not reproduce `A(p)` from the vertices, so the plant and the gain are
    /// blended with different weights; the certificate then needs `Theta_ij < 0` for every ordered
    /// pair (i, j). Only for the paper's 4-vertex box with `omega_ax0 + omega_ay0 <= 1` rad/s (where
    /// eqs 49-52 are non-negative).
    Paper,
}

impl Scheduling {
    /// The name used in files and on the command line (`exact`, `paper`).
    pub(crate) fn name(&self) -> &'static str {
        match self {
            Scheduling::Exact => "exact",
            Scheduling::Paper => "paper",
        }
    }
}

/// Which design model: the paper's as printed, or the one derived from the full model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LpvForm {
    /// Eq 23 with eqs 18-19, and `B = G = J^-1` of eq 25 (azimuth torque without `cos theta`).
    Paper,
    /// The linearisation of the full model: same A, `B = G` with `cos theta / Jbar_az` in the
    /// azimuth channel.
    Derived,
}

/// The LPV design model of one gimbal.
#[derive(Debug, Clone, PartialEq)]
pub struct LpvModel {
    /// Physical parameters (Coulomb levels and cable stiffnesses are not used: those torques
    /// belong to w).
    pub params: GimbalParams,
    /// Which form.
    pub form: LpvForm,
}

/// One corner of a polytope: the scheduling point and the model matrices there.
#[derive(Debug, Clone, PartialEq)]
pub struct Vertex {
    /// The corner of the scheduling box.
    pub point: SchedulingPoint,
    /// A at the corner.
    pub a: Matrix4<f64>,
    /// B at the corner's theta.
    pub b: Matrix4x2<f64>,
    /// G at the corner's theta.
    pub g: Matrix4x2<f64>,
}

/// A polytopic LPV model: the corners of a scheduling box.
///
/// Vertex order: omega_ax varies fastest, then omega_ay, then theta; each non-degenerate side
/// contributes its low end first. With a fixed theta and both half-widths positive this is the
/// paper's (eqs 33-34, index typo fixed): A1 (-omega_ax0, -omega_ay0), A2 (+, -), A3 (-, +),
/// A4 (+, +); with a theta range, vertices 5-8 repeat the pattern at `theta.max`. A side of zero
/// width contributes one level instead of two, so there are 1, 2, 4 or 8 vertices.
#[derive(Debug, Clone, PartialEq)]
pub struct Polytope {
    /// The corners, in the order above.
    pub vertices: Vec<Vertex>,
    /// The box the corners span.
    pub bounds: SchedulingBox,
    /// The form the matrices come from.
    pub form: LpvForm,
}

fn check_rate(field: &str, v: f64) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::input(None, field, format!("must be a finite rate in rad/s, got {v}")))
    }
}

impl LpvModel {
    /// The model of `params` in the given form.
    pub fn new(params: GimbalParams, form: LpvForm) -> Self {
        LpvModel { params, form }
    }

    /// The system matrix at a scheduling point.
    pub fn a(&self, pt: &SchedulingPoint) -> Result<Matrix4<f64>> {
        check_params(&self.params)?;
        check_rate("omega_ax", pt.omega_ax)?;
        check_rate("omega_ay", pt.omega_ay)?;
        let (s, c) = check_theta("theta", pt.theta)?;
        Ok(self.a_sc(pt, s, c))
    }

    /// [`LpvModel::a`] without the checks: the parameters valid, the rates finite, and `(s, c)` the
    /// sine and cosine of an accepted `pt.theta` ([`theta_defined`]).
    #[inline]
    pub(crate) fn a_sc(&self, pt: &SchedulingPoint, s: f64, c: f64) -> Matrix4<f64> {
        let p = &self.params;
        let je = &p.inner;
        let jbar = p.jbar_az_sc(s, c);
        let (w_ax, w_ay) = (pt.omega_ax, pt.omega_ay);

        let mut a = Matrix4::zeros();
        a[(0, 1)] = 1.0;
        a[(2, 3)] = 1.0;
        match self.form {
            LpvForm::Paper => {
                // Eq 23 with g_y, g_z of eqs 18-19, as printed.
                a[(1, 1)] = -p.elevation.viscous / je.yy;
                a[(1, 3)] = -(je.xx - je.zz) / (je.yy * c) * w_ax;
                a[(3, 1)] = paper::g_y_sc(p, s, c, w_ax) / jbar;
                a[(3, 3)] = paper::g_z_sc(p, s, c, w_ay) / jbar;
            }
            LpvForm::Derived => {
                // Operating point omega_ey = omega_ez = 0 (docs/lpv.md): theta_dot = -omega_ay,
                // omega_az = -tan(theta) omega_ax, omega_ex = omega_ax / cos(theta).
                let w_ex0 = w_ax / c;
                let theta_dot0 = -w_ay;
                // Elevation: J_eyy omega_ey_dot = T_el - (J_exx - J_ezz) omega_ex omega_ez
                //   - K_e (omega_ey - omega_ay), with omega_ex = (omega_ax - s omega_ez) / c.
                a[(1, 1)] = -p.elevation.viscous / je.yy;
                a[(1, 3)] = -(je.xx - je.zz) * w_ex0 / je.yy;
                // Azimuth: omega_ez_dot = s omega_ax_dot + c omega_az_dot + theta_dot omega_ex, with
                // omega_ax_dot = psi_dot omega_ay, psi_dot = omega_az - r, and
                // Jbar omega_az_dot = N (the azimuth joint equation of model.rs).
                // d/d omega_ey: kinematic theta_dot omega_ex, and in N the gyroscopic reactions
                //   -theta_dot c J_ezz omega_ex - c (J_eyy - J_exx) omega_ex omega_ey.
                let dn_dy = -c * je.zz * w_ex0 - c * (je.yy - je.xx) * w_ex0;
                a[(3, 1)] = w_ex0 + c * dn_dy / jbar;
                // d/d omega_ez (d omega_az/d omega_ez = 1/c, d omega_ex/d omega_ez = -s/c):
                //   s omega_ax_dot -> s omega_ay / c;  theta_dot omega_ex -> -theta_dot s / c;
                //   in N: viscous -K_a / c, the omega_ax_dot reaction -s c (J_ezz - J_exx) omega_ay / c,
                //   and -theta_dot (s J_exx - c J_ezz s / c).
                let dn_dz = -p.azimuth.viscous / c
                    - s * c * (je.zz - je.xx) * w_ay / c
                    - theta_dot0 * (s * je.xx - s * je.zz);
                a[(3, 3)] = s * w_ay / c - theta_dot0 * s / c + c * dn_dz / jbar;
            }
        }
        a
    }

    /// The input matrix at elevation `theta`: columns (T_el, T_az), N m.
    pub fn b(&self, theta: f64) -> Result<Matrix4x2<f64>> {
        check_params(&self.params)?;
        let (s, c) = check_theta("theta", theta)?;
        Ok(self.b_sc(s, c))
    }

    /// [`LpvModel::b`] without the checks (see [`LpvModel::a_sc`]).
    #[inline]
    pub(crate) fn b_sc(&self, s: f64, c: f64) -> Matrix4x2<f64> {
        let jbar = self.params.jbar_az_sc(s, c);
        let mut b = Matrix4x2::zeros();
        b[(1, 0)] = 1.0 / self.params.inner.yy;
        b[(3, 1)] = match self.form {
            LpvForm::Paper => 1.0 / jbar,
            LpvForm::Derived => c / jbar,
        };
        b
    }

    /// The disturbance matrix at elevation `theta`: columns (w_el, w_az), N m. Equal to
    /// [`LpvModel::b`] in both forms (eq 31's `B = G`; in the derived form because w is made of
    /// joint torques).
    pub fn g(&self, theta: f64) -> Result<Matrix4x2<f64>> {
        self.b(theta)
    }

    /// The neglected quadratic terms D(x) of eq 24 (identical in both forms; the derivation
    /// confirms eq 24): `D[1] = (J_exx - J_ezz) tan(theta) x4^2 / J_eyy`,
    /// `D[3] = g_yz x2 x4 / Jbar_az`.
    pub fn d(&self, pt: &SchedulingPoint, x: &Vector4<f64>) -> Result<Vector4<f64>> {
        check_params(&self.params)?;
        let (s, c) = check_theta("theta", pt.theta)?;
        let p = &self.params;
        let je = &p.inner;
        Ok(Vector4::new(
            0.0,
            (je.xx - je.zz) * s / (je.yy * c) * x[3] * x[3],
            0.0,
            paper::g_yz(p, pt.theta)? * x[1] * x[3] / p.jbar_az(pt.theta),
        ))
    }

    /// The disturbance w (in this form's G channels, N m) that reproduces the full model's drift at
    /// the operating point: the rate derivatives at `omega_ey = omega_ez = 0` with no motor torque,
    /// no Coulomb friction and no cable, for a base turning at yaw rate `r` (rad/s) with
    /// `omega_ax_dot_base = cos(psi) p_dot + sin(psi) q_dot` (rad/s^2, the base-acceleration part of
    /// d omega_ax / dt; the other base accelerations do not enter).
    ///
    /// `G w` equals `f(0)`, so the full model obeys, exactly,
    /// `x_dot = A x + B u + G (w_base + w_joint) + D(x)` in the derived form, `w_joint` being the
    /// Coulomb and cable torques on the joints. The physics is the derived model's in both forms;
    /// the paper's own disturbance (eqs 17 and 27) is in [`crate::paper`].
    pub fn base_disturbance(
        &self,
        pt: &SchedulingPoint,
        r: f64,
        omega_ax_dot_base: f64,
    ) -> Result<Vector2<f64>> {
        check_params(&self.params)?;
        check_rate("omega_ax", pt.omega_ax)?;
        check_rate("omega_ay", pt.omega_ay)?;
        check_rate("r", r)?;
        check_rate("omega_ax_dot_base", omega_ax_dot_base)?;
        let (s, c) = check_theta("theta", pt.theta)?;
        Ok(self.base_disturbance_sc(pt, s, c, r, omega_ax_dot_base))
    }

    /// [`LpvModel::base_disturbance`] without the checks (see [`LpvModel::a_sc`]; `r` and
    /// `omega_ax_dot_base` finite).
    #[inline]
    pub(crate) fn base_disturbance_sc(
        &self,
        pt: &SchedulingPoint,
        s: f64,
        c: f64,
        r: f64,
        omega_ax_dot_base: f64,
    ) -> Vector2<f64> {
        let p = &self.params;
        let (je, ja) = (&p.inner, &p.outer);
        let jbar = p.jbar_az_sc(s, c);
        let (w_ax, w_ay) = (pt.omega_ax, pt.omega_ay);
        // Operating point omega_ey = omega_ez = 0.
        let theta_dot = -w_ay;
        let w_az = -s / c * w_ax;
        let w_ex = w_ax / c;
        let psi_dot = w_az - r;
        let w_ax_dot = omega_ax_dot_base + psi_dot * w_ay;
        // Elevation: J_eyy omega_ey_dot = -K_e theta_dot.
        let w_el = -p.elevation.viscous * theta_dot;
        // Azimuth joint equation N = Jbar (r_dot + psi_ddot) at the operating point (model.rs).
        let n = -p.azimuth.viscous * psi_dot
            - (ja.yy - ja.xx) * w_ax * w_ay
            - s * c * (je.zz - je.xx) * w_ax_dot
            - theta_dot * c * je.zz * w_ex;
        // omega_ez_dot = s omega_ax_dot + c omega_az_dot + theta_dot omega_ex (r_dot cancels).
        let wz_dot = s * w_ax_dot + c * n / jbar + theta_dot * w_ex;
        let w_az_torque = match self.form {
            LpvForm::Paper => jbar * wz_dot,
            LpvForm::Derived => jbar * wz_dot / c,
        };
        Vector2::new(w_el, w_az_torque)
    }

    /// The vertex at one scheduling point.
    pub(crate) fn vertex(&self, pt: &SchedulingPoint) -> Result<Vertex> {
        Ok(Vertex { point: *pt, a: self.a(pt)?, b: self.b(pt.theta)?, g: self.g(pt.theta)? })
    }

    /// The polytope spanned by the corners of `bounds` (see [`Polytope`] for the vertex order).
    pub fn polytope(&self, bounds: &SchedulingBox) -> Result<Polytope> {
        bounds.validate()?;
        check_params(&self.params)?;
        let levels = side_levels(bounds);
        let mut vertices = Vec::with_capacity(levels.iter().map(Vec::len).product());
        for &theta in &levels[2] {
            for &omega_ay in &levels[1] {
                for &omega_ax in &levels[0] {
                    vertices.push(self.vertex(&SchedulingPoint { omega_ax, omega_ay, theta })?);
                }
            }
        }
        Ok(Polytope { vertices, bounds: *bounds, form: self.form })
    }
}

/// The levels of each side: `[low, high]`, or `[low]` for a side of zero width.
fn side_levels(bounds: &SchedulingBox) -> [Vec<f64>; 3] {
    bounds.sides().map(|(lo, hi)| if hi > lo { vec![lo, hi] } else { vec![lo] })
}

/// The most vertices a polytope has: a box in three coordinates.
pub(crate) const MAX_VERTICES: usize = 8;

/// Vertex weights (one per vertex, in vertex order), held on the stack so that a scheduled
/// controller evaluates them without allocating. Read them as a slice (`&w[..]`, `w.iter()`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Weights {
    values: [f64; MAX_VERTICES],
    len: usize,
}

impl Weights {
    /// Weights from a slice of at most [`MAX_VERTICES`] values (the rest is dropped).
    pub(crate) fn from_slice(w: &[f64]) -> Self {
        let len = w.len().min(MAX_VERTICES);
        let mut values = [0.0; MAX_VERTICES];
        values[..len].copy_from_slice(&w[..len]);
        Weights { values, len }
    }
}

impl std::ops::Deref for Weights {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        &self.values[..self.len]
    }
}

impl From<[f64; 4]> for Weights {
    fn from(w: [f64; 4]) -> Self {
        Weights::from_slice(&w)
    }
}

impl PartialEq<Vec<f64>> for Weights {
    fn eq(&self, other: &Vec<f64>) -> bool {
        **self == other[..]
    }
}

/// Points this close outside the box (relative to the side's size, at least 1 rad/s or 1 rad) are
/// taken as on its boundary, to absorb rounding in the projections of eqs 53-54.
const BOX_TOLERANCE: f64 = 1.0e-12;

/// Whether `v` lies outside `[lo, hi]` beyond the rounding tolerance.
#[inline]
fn outside(v: f64, lo: f64, hi: f64) -> bool {
    let tol = BOX_TOLERANCE * (hi - lo).abs().max(lo.abs()).max(hi.abs()).max(1.0);
    v < lo - tol || v > hi + tol
}

/// The interpolation factors of one side of the box: `([1 - l, l], 2)` with `l` the position of
/// `v` along `[lo, hi]` (clamped to `[0, 1]`), or `([1, 0], 1)` for a side of zero width.
#[inline]
fn side_factors(v: f64, lo: f64, hi: f64) -> ([f64; 2], usize) {
    if hi > lo {
        let l = ((v - lo) / (hi - lo)).clamp(0.0, 1.0);
        ([1.0 - l, l], 2)
    } else {
        ([1.0, 0.0], 1)
    }
}

const COORD_NAMES: [&str; 3] = ["omega_ax", "omega_ay", "theta"];
const COORD_UNITS: [&str; 3] = ["rad/s", "rad/s", "rad"];

impl Polytope {
    /// The number of vertices.
    pub fn len(&self) -> usize {
        self.vertices.len()
    }

    /// Whether there are no vertices (never, for a polytope built by [`LpvModel::polytope`]).
    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty()
    }

    /// The convex weights of a point of the box: non-negative, summing to one, in vertex order.
    ///
    /// They are multilinear (products of the 1-D interpolation factors of each non-degenerate
    /// side), so `sum_j w_j point_j = pt`, and, for a fixed theta, `sum_j w_j A_j = A(pt)`
    /// exactly because A is affine in (omega_ax, omega_ay). For a theta range the theta factor is
    /// linear interpolation between `theta.min` and `theta.max`, and the weighted A is an
    /// approximation of A(pt) (exact at the two theta levels).
    ///
    /// A point outside the box (beyond a rounding tolerance of 1e-12 of the side's size), or off a
    /// side of zero width, is an [`Error::Input`] naming the coordinate; see
    /// [`Polytope::convex_weights_clamped`] for the projecting variant.
    pub fn convex_weights(&self, pt: &SchedulingPoint) -> Result<Weights> {
        self.weights(pt, false)
    }

    /// Like [`Polytope::convex_weights`], but a point outside the box is first projected onto it
    /// (each coordinate clamped to its side), so the weights are those of the nearest point of the
    /// box. Only non-finite coordinates are an error. A controller scheduled this way is no longer
    /// covered by the design's certificate while the point is outside.
    pub fn convex_weights_clamped(&self, pt: &SchedulingPoint) -> Result<Weights> {
        self.weights(pt, true)
    }

    fn weights(&self, pt: &SchedulingPoint, clamp: bool) -> Result<Weights> {
        pt.check_finite()?;
        let coords = pt.coords();
        let sides = self.bounds.sides();
        for k in 0..3 {
            let v = coords[k];
            let (lo, hi) = sides[k];
            if !clamp && outside(v, lo, hi) {
                return Err(Error::input(
                    None,
                    COORD_NAMES[k],
                    format!(
                        "{} = {v} {} is outside the scheduling box [{lo}, {hi}] {} (use \
                         convex_weights_clamped to project onto the box)",
                        COORD_NAMES[k], COORD_UNITS[k], COORD_UNITS[k]
                    ),
                ));
            }
        }
        let w = self.multilinear_weights(pt);
        debug_assert_eq!(w.len, self.vertices.len());
        Ok(w)
    }

    /// The multilinear weights of a point with finite coordinates, a point outside the box taken
    /// at the nearest point of it: [`Polytope::convex_weights_clamped`] without its checks, for
    /// the per-stage use of a scheduled controller (no `Result`, no branch to an error message).
    #[inline]
    pub(crate) fn multilinear_weights(&self, pt: &SchedulingPoint) -> Weights {
        let (v, sides) = (pt.coords(), self.bounds.sides());
        let [fx, fy, ft]: [([f64; 2], usize); 3] =
            std::array::from_fn(|k| side_factors(v[k], sides[k].0, sides[k].1));
        let mut w = Weights::default();
        for t in &ft.0[..ft.1] {
            for y in &fy.0[..fy.1] {
                for x in &fx.0[..fx.1] {
                    w.values[w.len] = x * y * t;
                    w.len += 1;
                }
            }
        }
        w
    }

    /// The vertex weights of `rule` at a point clamped onto the box first ([`SchedulingBox::clamp`]),
    /// in vertex order. Only non-finite coordinates are an error.
    pub(crate) fn scheduled_weights(&self, rule: Scheduling, pt: &SchedulingPoint) -> Result<Weights> {
        match rule {
            Scheduling::Exact => self.convex_weights_clamped(pt),
            Scheduling::Paper => {
                let c = self.bounds.clamp(pt);
                Ok(paper_weights(c.omega_ax, c.omega_ay).into())
            }
        }
    }

    /// The weighted sums `(sum w_j A_j, sum w_j B_j, sum w_j G_j)`; `weights` must have one entry
    /// per vertex.
    pub fn blend(&self, weights: &[f64]) -> Result<(Matrix4<f64>, Matrix4x2<f64>, Matrix4x2<f64>)> {
        if weights.len() != self.vertices.len() {
            return Err(Error::input(
                None,
                "weights",
                format!("{} weights for a polytope of {} vertices", weights.len(), self.vertices.len()),
            ));
        }
        let mut a = Matrix4::zeros();
        let mut b = Matrix4x2::zeros();
        let mut g = Matrix4x2::zeros();
        for (w, v) in weights.iter().zip(&self.vertices) {
            a += v.a * *w;
            b += v.b * *w;
            g += v.g * *w;
        }
        Ok((a, b, g))
    }
}

/// `K(p) = sum_j p_j K_j` (eq 46): the vertex gains blended with the weights `p` (one per gain, in
/// vertex order). The one blending of gains; [`Polytope::blend`] blends the plant.
pub(crate) fn blend_gains(p: &[f64], gains: &[Matrix2x4<f64>]) -> Matrix2x4<f64> {
    let mut k = Matrix2x4::zeros();
    for (pj, kj) in p.iter().zip(gains) {
        k += kj * *pj;
    }
    k
}

/// The paper's scheduling weights, eqs 49-52 exactly as printed, `[p1, p2, p3, p4]`, for
/// `omega_ax`, `omega_ay` in rad/s.
///
/// They sum to one and are non-negative where `|omega_ax| + |omega_ay| <= 1`, but they are
/// additive, not multilinear, and assume `omega_ax0 = omega_ay0 = 0.5` rad/s: with the vertex
/// labels of eqs 33-34 their weighted vertex sum is the point `(omega_ay / 2, omega_ax / 2)`, not
/// `(omega_ax, omega_ay)` (see `docs/lpv.md`). Use [`Polytope::convex_weights`] instead.
pub fn paper_weights(omega_ax: f64, omega_ay: f64) -> [f64; 4] {
    [
        ((0.5 - omega_ax) + (0.5 - omega_ay)) / 4.0,
        ((0.5 - omega_ax) + (0.5 + omega_ay)) / 4.0,
        ((0.5 + omega_ax) + (0.5 - omega_ay)) / 4.0,
        ((0.5 + omega_ax) + (0.5 + omega_ay)) / 4.0,
    ]
}
