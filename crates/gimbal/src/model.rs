//! The full nonlinear rigid-body dynamics of a two-axis (yaw-pitch) gimbal on a moving base.
//!
//! Frames (paper sec. 2.1, eq 1): B is the base, A the outer (azimuth) gimbal, rotated about z_B by
//! `psi`, E the inner (elevation) gimbal, rotated about y_A by `theta`. The rotation matrices map
//! coordinates of the parent frame into the child frame, so (eqs 3-4)
//!
//! ```text
//! omega_A = R_z(psi) omega_B + [0, 0, psi_dot]'
//! omega_E = R_y(theta) omega_A + [0, theta_dot, 0]'
//! ```
//!
//! The equations of motion come from Newton-Euler for the two bodies, written in the joint
//! coordinates (psi, theta), which are the generalised coordinates. The rotation centres of the three
//! frames coincide and each gimbal is mass-balanced, so there are no gravity or base-translation
//! torques. With diagonal inertias J_E = diag(J_exx, J_eyy, J_ezz), J_A = diag(J_axx, J_ayy, J_azz):
//!
//! ```text
//! elevation (y component of E's Euler equation):
//!   J_eyy (omega_ay_dot + theta_ddot) = -(J_exx - J_ezz) w_ex w_ez + T_el - T_fric,el - K_c,el theta
//! azimuth (z component of A's Euler equation, with E's reaction torque -R_y' T_E):
//!   Jbar_az (r_dot + psi_ddot) = T_az - T_fric,az - K_c,az psi - (J_ayy - J_axx) w_ax w_ay
//!        - s c (J_ezz - J_exx) omega_ax_dot - theta_dot (s J_exx w_ez + c J_ezz w_ex)
//!        + s (J_ezz - J_eyy) w_ey w_ez - c (J_eyy - J_exx) w_ex w_ey
//!   Jbar_az = J_azz + s^2 J_exx + c^2 J_ezz,   s = sin theta, c = cos theta
//! ```
//!
//! The mass matrix is diag(Jbar_az, J_eyy): positive definite for every theta, so the model has no
//! singularity at theta = +-90 deg (unlike the paper's reduced form, which divides by cos theta).
//! The derivation is written out in `docs/model.md`.
//!
//! SI units throughout: rad, rad/s, rad/s^2, N m, kg m^2, N m s/rad, N m/rad.

use crate::error::{Error, Result};
use nalgebra::{SVector, Vector3};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Principal moments of inertia of one gimbal body about its own frame axes, kg m^2.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Inertia {
    /// Moment about the body x axis, kg m^2.
    pub xx: f64,
    /// Moment about the body y axis, kg m^2.
    pub yy: f64,
    /// Moment about the body z axis, kg m^2.
    pub zz: f64,
}

/// Friction and cable restraint of one joint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Joint {
    /// Viscous friction coefficient on the joint rate, N m s/rad (K_ef, K_af in the paper).
    pub viscous: f64,
    /// Coulomb friction torque level, N m (T_efric, T_afric).
    pub coulomb: f64,
    /// Cable restraint: a linear spring on the joint angle, N m/rad.
    pub cable: f64,
}

/// The physical parameters of a two-axis gimbal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GimbalParams {
    /// A name for reports.
    pub name: String,
    /// Inner (elevation, pitch) gimbal E with its payload: J_exx, J_eyy, J_ezz.
    pub inner: Inertia,
    /// Outer (azimuth, yaw) gimbal A: J_axx, J_ayy, J_azz.
    pub outer: Inertia,
    /// Elevation joint (between A and E, about y_A = y_E).
    pub elevation: Joint,
    /// Azimuth joint (between B and A, about z_B = z_A).
    pub azimuth: Joint,
}

impl GimbalParams {
    /// The gimbal of the paper's Table 1.
    ///
    /// Table 1 prints the Coulomb level in "kg m/rad/s"; it is read here as a torque, 0.75 N m, and the
    /// viscous coefficients (also "kg m/rad/s") as N m s/rad. See `docs/paper-errata.md`.
    pub fn paper() -> Self {
        let joint = Joint { viscous: 0.56, coulomb: 0.75, cable: 0.1 };
        GimbalParams {
            name: "paper".to_string(),
            inner: Inertia { xx: 0.05, yy: 0.325, zz: 0.2 },
            outer: Inertia { xx: 0.1, yy: 0.4, zz: 0.6 },
            elevation: joint,
            azimuth: joint,
        }
    }

    /// A hash of the physical parameters (not the name): `sha256:` and the first 16 hex digits of
    /// the SHA-256 of the 12 parameters' IEEE-754 bit patterns (inner, outer inertia; elevation,
    /// azimuth joint). Two gimbals with equal hashes are the same plant, whatever their names.
    pub fn param_hash(&self) -> String {
        use sha2::Digest;
        let mut h = sha2::Sha256::new();
        let Inertia { xx, yy, zz } = self.inner;
        let Inertia { xx: oxx, yy: oyy, zz: ozz } = self.outer;
        let (e, a) = (self.elevation, self.azimuth);
        for v in [xx, yy, zz, oxx, oyy, ozz, e.viscous, e.coulomb, e.cable, a.viscous, a.coulomb, a.cable] {
            h.update(v.to_bits().to_le_bytes());
        }
        let digest = h.finalize();
        let hex: String = digest.iter().take(8).map(|b| format!("{b:02x}")).collect();
        format!("sha256:{hex}")
    }

    /// Whether `other` has the same physical parameters (names may differ).
    pub(crate) fn same_plant(&self, other: &GimbalParams) -> bool {
        self.inner == other.inner
            && self.outer == other.outer
            && self.elevation == other.elevation
            && self.azimuth == other.azimuth
    }

    /// The physical parameters in which `other` differs, for a message: `inner.jyy 0.325 vs 0.33
    /// kg m^2` (the names of the gimbal files' fields; empty for the same plant), the first three
    /// and how many more.
    pub(crate) fn differences(&self, other: &GimbalParams) -> Vec<String> {
        let mut all = self.all_differences(other);
        if all.len() > 3 {
            let more = all.len() - 3;
            all.truncate(3);
            all.push(format!("{more} more"));
        }
        all
    }

    fn all_differences(&self, other: &GimbalParams) -> Vec<String> {
        let fmt = crate::float::fmt_f64;
        let mut out = Vec::new();
        for (part, a, b) in [("inner", self.inner, other.inner), ("outer", self.outer, other.outer)] {
            for (k, x, y) in [("jxx", a.xx, b.xx), ("jyy", a.yy, b.yy), ("jzz", a.zz, b.zz)] {
                if x != y {
                    out.push(format!("{part}.{k} {} vs {} kg m^2", fmt(x), fmt(y)));
                }
            }
        }
        for (part, a, b) in
            [("elevation", self.elevation, other.elevation), ("azimuth", self.azimuth, other.azimuth)]
        {
            for (k, x, y, unit) in [
                ("viscous", a.viscous, b.viscous, "N m s/rad"),
                ("coulomb", a.coulomb, b.coulomb, "N m"),
                ("cable", a.cable, b.cable, "N m/rad"),
            ] {
                if x != y {
                    out.push(format!("{part}.{k} {} vs {} {unit}", fmt(x), fmt(y)));
                }
            }
        }
        out
    }

    /// `NAME (sha256:...)`, for messages and outputs.
    pub fn identity(&self) -> String {
        format!("{} ({})", crate::error::cut(&self.name, crate::limits::MAX_NAME_CHARS), self.param_hash())
    }

    /// The azimuth axis' effective inertia Jbar_az = J_azz + sin^2(theta) J_exx + cos^2(theta) J_ezz,
    /// kg m^2.
    pub fn jbar_az(&self, theta: f64) -> f64 {
        let (s, c) = theta.sin_cos();
        self.jbar_az_sc(s, c)
    }

    /// [`GimbalParams::jbar_az`] from `s = sin(theta)`, `c = cos(theta)` already computed.
    #[inline]
    pub(crate) fn jbar_az_sc(&self, s: f64, c: f64) -> f64 {
        self.outer.zz + s * s * self.inner.xx + c * c * self.inner.zz
    }
}

/// How Coulomb friction is modelled. A discontinuous sign function breaks fixed-step integration,
/// so the choice is explicit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "kebab-case", deny_unknown_fields)]
pub enum CoulombModel {
    /// T = T_c tanh(v / velocity_scale): smooth, with a named velocity scale in rad/s.
    Tanh {
        /// Joint rate at which the friction reaches tanh(1) = 76 % of its level, rad/s.
        velocity_scale: f64,
    },
    /// Karnopp stick-slip: inside |v| < velocity_window the joint sticks while the other torques
    /// stay below T_c (friction cancels them); outside it the friction is T_c sign(v).
    Karnopp {
        /// Half-width of the stick window, rad/s.
        velocity_window: f64,
    },
}

impl Default for CoulombModel {
    fn default() -> Self {
        CoulombModel::Tanh { velocity_scale: 1.0e-3 }
    }
}

/// Which dissipative and restoring terms are active. Each term can be switched off.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Effects {
    /// Viscous friction on both joints.
    pub viscous: bool,
    /// Coulomb friction on both joints.
    pub coulomb: bool,
    /// Cable restraint springs on both joints.
    pub cable: bool,
    /// The Coulomb friction model.
    pub coulomb_model: CoulombModel,
}

impl Effects {
    /// Everything off: the conservative rigid-body model.
    pub const NONE: Effects = Effects {
        viscous: false,
        coulomb: false,
        cable: false,
        coulomb_model: CoulombModel::Tanh { velocity_scale: 1.0e-3 },
    };

    /// Everything on, with the default smooth Coulomb model.
    pub fn all() -> Self {
        Effects { viscous: true, coulomb: true, cable: true, coulomb_model: CoulombModel::default() }
    }
}

/// Joint state of the gimbal: `[psi, theta, psi_dot, theta_dot]` in rad and rad/s.
pub type JointState = SVector<f64, 4>;

/// Index of psi in a [`JointState`].
pub const PSI: usize = 0;
/// Index of theta in a [`JointState`].
pub const THETA: usize = 1;
/// Index of psi_dot in a [`JointState`].
pub const PSI_DOT: usize = 2;
/// Index of theta_dot in a [`JointState`].
pub const THETA_DOT: usize = 3;

/// The base's angular motion at one instant, in base coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BaseSample {
    /// omega_B = (p, q, r), rad/s.
    pub omega: Vector3<f64>,
    /// d(omega_B)/dt, rad/s^2.
    pub omega_dot: Vector3<f64>,
}

/// Motor torques, N m.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Torques {
    /// Elevation motor torque T_elMotor (on E about y_E, reacting on A), N m.
    pub elevation: f64,
    /// Azimuth motor torque T_azMotor (on A about z_A, reacting on B), N m.
    pub azimuth: f64,
}

/// Angular velocities of the two gimbal frames, each in its own coordinates, rad/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameRates {
    /// omega_A = (omega_ax, omega_ay, omega_az) in A coordinates.
    pub omega_a: Vector3<f64>,
    /// omega_E = (omega_ex, omega_ey, omega_ez) in E coordinates: the payload rate gyros measure
    /// omega_ey and omega_ez.
    pub omega_e: Vector3<f64>,
}

/// The sines and cosines of the two joint angles: computed once per model evaluation and shared by
/// the frame rates, the equations of motion and the sensors (they are most of a step's cost).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct JointTrig {
    /// sin(psi).
    pub sin_psi: f64,
    /// cos(psi).
    pub cos_psi: f64,
    /// sin(theta).
    pub sin_theta: f64,
    /// cos(theta).
    pub cos_theta: f64,
}

impl JointTrig {
    /// The sines and cosines of the joint angles of `x`.
    #[inline]
    pub(crate) fn of(x: &JointState) -> Self {
        let (sin_psi, cos_psi) = x[PSI].sin_cos();
        let (sin_theta, cos_theta) = x[THETA].sin_cos();
        JointTrig { sin_psi, cos_psi, sin_theta, cos_theta }
    }
}

/// The projections of the base rate onto the outer gimbal's x and y axes (eqs 53-54), rad/s:
/// `(omega_ax, omega_ay) = (p cos psi + q sin psi, -p sin psi + q cos psi)`. These are the
/// scheduling parameters of the LPV model.
pub fn base_rate_projection(psi: f64, omega_b: &Vector3<f64>) -> (f64, f64) {
    let (sp, cp) = psi.sin_cos();
    base_rate_projection_sc(sp, cp, omega_b)
}

/// [`base_rate_projection`] from `sp = sin(psi)`, `cp = cos(psi)` already computed.
#[inline]
pub(crate) fn base_rate_projection_sc(sp: f64, cp: f64, omega_b: &Vector3<f64>) -> (f64, f64) {
    (omega_b.x * cp + omega_b.y * sp, -omega_b.x * sp + omega_b.y * cp)
}

/// Frame angular velocities from the joint state and base rate (eqs 3-4).
pub fn frame_rates(x: &JointState, omega_b: &Vector3<f64>) -> FrameRates {
    frame_rates_with(x, &JointTrig::of(x), omega_b)
}

/// [`frame_rates`] with the joint angles' sines and cosines already computed.
#[inline]
pub(crate) fn frame_rates_with(x: &JointState, trig: &JointTrig, omega_b: &Vector3<f64>) -> FrameRates {
    let (w_ax, w_ay) = base_rate_projection_sc(trig.sin_psi, trig.cos_psi, omega_b);
    let w_az = omega_b.z + x[PSI_DOT];
    let (st, ct) = (trig.sin_theta, trig.cos_theta);
    FrameRates {
        omega_a: Vector3::new(w_ax, w_ay, w_az),
        omega_e: Vector3::new(ct * w_ax - st * w_az, w_ay + x[THETA_DOT], st * w_ax + ct * w_az),
    }
}

/// The nonlinear gimbal: parameters plus the active effects.
#[derive(Debug, Clone, PartialEq)]
pub struct Gimbal {
    /// Physical parameters.
    pub params: GimbalParams,
    /// Which friction and restraint terms are active.
    pub effects: Effects,
}

/// The joint torques other than the motors', N m, split by cause: what a disturbance budget (the
/// design model's w) is made of.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointLosses {
    /// Viscous friction torque on (elevation, azimuth), N m (opposing the joint rate).
    pub viscous: [f64; 2],
    /// Coulomb friction torque on (elevation, azimuth), N m.
    pub coulomb: [f64; 2],
    /// Cable restraint torque on (elevation, azimuth), N m.
    pub cable: [f64; 2],
}

impl Gimbal {
    /// A gimbal with the given parameters and effects.
    pub fn new(params: GimbalParams, effects: Effects) -> Self {
        Gimbal { params, effects }
    }

    /// Joint accelerations (psi_ddot, theta_ddot) in rad/s^2, and the friction and restraint
    /// torques that acted.
    #[inline]
    pub fn accelerations(&self, x: &JointState, base: &BaseSample, u: &Torques) -> ([f64; 2], JointLosses) {
        self.accelerations_with(x, &JointTrig::of(x), base, u)
    }

    /// [`Gimbal::accelerations`] with the joint angles' sines and cosines already computed.
    #[inline]
    pub(crate) fn accelerations_with(
        &self,
        x: &JointState,
        trig: &JointTrig,
        base: &BaseSample,
        u: &Torques,
    ) -> ([f64; 2], JointLosses) {
        let jp = &self.params;
        let (je, ja) = (&jp.inner, &jp.outer);
        let (sp, cp) = (trig.sin_psi, trig.cos_psi);
        let (st, ct) = (trig.sin_theta, trig.cos_theta);
        let (psi_dot, theta_dot) = (x[PSI_DOT], x[THETA_DOT]);
        let (p, q, r) = (base.omega.x, base.omega.y, base.omega.z);
        let (p_dot, q_dot, r_dot) = (base.omega_dot.x, base.omega_dot.y, base.omega_dot.z);

        let w_ax = p * cp + q * sp;
        let w_ay = -p * sp + q * cp;
        let w_az = r + psi_dot;
        let w_ax_dot = p_dot * cp + q_dot * sp + psi_dot * w_ay;
        let w_ay_dot = -p_dot * sp + q_dot * cp - psi_dot * w_ax;
        let w_ex = ct * w_ax - st * w_az;
        let w_ey = w_ay + theta_dot;
        let w_ez = st * w_ax + ct * w_az;

        let mut losses = JointLosses::default();
        if self.effects.viscous {
            losses.viscous = [-jp.elevation.viscous * theta_dot, -jp.azimuth.viscous * psi_dot];
        }
        if self.effects.cable {
            losses.cable = [-jp.elevation.cable * x[THETA], -jp.azimuth.cable * x[PSI]];
        }

        // Each joint's equation is M_jj * (joint acceleration) = tau_free + tau_coulomb, with a diagonal
        // mass matrix, so stick-slip can be decided joint by joint.
        let tau_el_free = u.elevation - (je.xx - je.zz) * w_ex * w_ez - je.yy * w_ay_dot
            + losses.viscous[0]
            + losses.cable[0];
        let jbar = jp.jbar_az_sc(st, ct);
        let tau_az_free = u.azimuth
            - (ja.yy - ja.xx) * w_ax * w_ay
            - st * ct * (je.zz - je.xx) * w_ax_dot
            - theta_dot * (st * je.xx * w_ez + ct * je.zz * w_ex)
            + st * (je.zz - je.yy) * w_ey * w_ez
            - ct * (je.yy - je.xx) * w_ex * w_ey
            - jbar * r_dot
            + losses.viscous[1]
            + losses.cable[1];

        if self.effects.coulomb {
            losses.coulomb = [
                coulomb_torque(self.effects.coulomb_model, jp.elevation.coulomb, theta_dot, tau_el_free),
                coulomb_torque(self.effects.coulomb_model, jp.azimuth.coulomb, psi_dot, tau_az_free),
            ];
        }
        let psi_ddot = (tau_az_free + losses.coulomb[1]) / jbar;
        let theta_ddot = (tau_el_free + losses.coulomb[0]) / je.yy;
        ([psi_ddot, theta_ddot], losses)
    }

    /// The state derivative d/dt [psi, theta, psi_dot, theta_dot].
    #[inline]
    pub fn derivative(&self, x: &JointState, base: &BaseSample, u: &Torques) -> JointState {
        let ([psi_ddot, theta_ddot], _) = self.accelerations(x, base, u);
        JointState::new(x[PSI_DOT], x[THETA_DOT], psi_ddot, theta_ddot)
    }

    /// Kinetic energy of the two gimbal bodies, J: 1/2 omega_A' J_A omega_A + 1/2 omega_E' J_E omega_E.
    pub fn kinetic_energy(&self, x: &JointState, omega_b: &Vector3<f64>) -> f64 {
        let w = frame_rates(x, omega_b);
        let (ja, je) = (&self.params.outer, &self.params.inner);
        let (a, e) = (w.omega_a, w.omega_e);
        0.5 * (ja.xx * a.x * a.x + ja.yy * a.y * a.y + ja.zz * a.z * a.z)
            + 0.5 * (je.xx * e.x * e.x + je.yy * e.y * e.y + je.zz * e.z * e.z)
    }
}

/// Coulomb friction torque on a joint with rate `v` (rad/s), level `level` (N m), given the sum
/// `tau_other` of all other torques on that joint (used by the stick-slip model).
pub(crate) fn coulomb_torque(model: CoulombModel, level: f64, v: f64, tau_other: f64) -> f64 {
    match model {
        CoulombModel::Tanh { velocity_scale } => -level * (v / velocity_scale).tanh(),
        CoulombModel::Karnopp { velocity_window } => {
            if v.abs() < velocity_window {
                // Sticking: friction holds the joint up to its level.
                -tau_other.clamp(-level, level)
            } else {
                -level * v.signum()
            }
        }
    }
}

/// One classical fourth-order Runge-Kutta step of `x_dot = f(t, x)`, without allocation.
#[inline]
pub fn rk4_step<const N: usize, F>(f: &mut F, t: f64, x: &SVector<f64, N>, dt: f64) -> SVector<f64, N>
where
    F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
{
    let [y] = rk4_step_lanes(&mut |_, t, x: &SVector<f64, N>| f(t, x), t, &[*x], dt);
    y
}

/// [`rk4_step`] of `L` independent systems in lockstep: `f(l, t, x)` is lane `l`'s derivative.
/// Each stage is evaluated for every lane before the next stage starts, so that the lanes'
/// independent dependency chains overlap in the processor. Every lane's arithmetic is exactly
/// [`rk4_step`]'s, so each lane's result is bit-identical to a step of that system alone.
#[inline]
pub(crate) fn rk4_step_lanes<const N: usize, const L: usize, F>(
    f: &mut F,
    t: f64,
    x: &[SVector<f64, N>; L],
    dt: f64,
) -> [SVector<f64, N>; L]
where
    F: FnMut(usize, f64, &SVector<f64, N>) -> SVector<f64, N>,
{
    let k1: [SVector<f64, N>; L] = std::array::from_fn(|l| f(l, t, &x[l]));
    rk4_step_lanes_from(f, t, x, &k1, dt)
}

/// [`rk4_step_lanes`] with the first stage's derivatives `k1 = f(l, t, x[l])` already computed
/// (by a caller that evaluates more than the derivative at the step start).
#[inline]
pub(crate) fn rk4_step_lanes_from<const N: usize, const L: usize, F>(
    f: &mut F,
    t: f64,
    x: &[SVector<f64, N>; L],
    k1: &[SVector<f64, N>; L],
    dt: f64,
) -> [SVector<f64, N>; L]
where
    F: FnMut(usize, f64, &SVector<f64, N>) -> SVector<f64, N>,
{
    let h2 = 0.5 * dt;
    let k2: [SVector<f64, N>; L] = std::array::from_fn(|l| f(l, t + h2, &(x[l] + k1[l] * h2)));
    let k3: [SVector<f64, N>; L] = std::array::from_fn(|l| f(l, t + h2, &(x[l] + k2[l] * h2)));
    let k4: [SVector<f64, N>; L] = std::array::from_fn(|l| f(l, t + dt, &(x[l] + k3[l] * dt)));
    std::array::from_fn(|l| x[l] + (k1[l] + k2[l] * 2.0 + k3[l] * 2.0 + k4[l]) * (dt / 6.0))
}

// Validation of what the reduced and LPV equations (paper.rs, lpv.rs) need of the model: they
// divide by cos theta and by the inertias.

/// The smallest `cos theta` the reduced and LPV equations accept: `|theta| <= acos(1e-3)`, about
/// 89.94 deg. Beyond it the `1/cos theta` entries exceed 1000 times their theta = 0 size.
pub const MIN_COS_THETA: f64 = 1.0e-3;

/// Checks that theta is finite and away from +-90 deg; returns `(sin theta, cos theta)`.
///
/// `field` names the value in the error (e.g. `theta`, `theta.max`).
pub fn check_theta(field: &str, theta: f64) -> Result<(f64, f64)> {
    if !theta.is_finite() {
        return Err(Error::input(None, field, format!("theta must be a finite angle in rad, got {theta}")));
    }
    let (s, c) = theta.sin_cos();
    if c < MIN_COS_THETA {
        return Err(Error::input(
            None,
            field,
            format!(
                "theta = {theta:.6} rad ({:.4} deg) is too close to +-90 deg (or beyond): cos(theta) = \
                 {c:.3e} < {MIN_COS_THETA:e}. The reduced and LPV equations divide by cos(theta) \
                 (paper eqs 14-15); only the full model (model.rs) is valid there",
                theta.to_degrees()
            ),
        ));
    }
    Ok((s, c))
}

fn positive(field: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(Error::input(None, field, format!("must be finite and > 0, got {v}")))
    }
}

fn non_negative(field: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(Error::input(None, field, format!("must be finite and >= 0, got {v}")))
    }
}

/// Checks the parameters the LPV and reduced equations use.
pub(crate) fn check_params(p: &GimbalParams) -> Result<()> {
    positive("inner.jxx", p.inner.xx)?;
    positive("inner.jyy", p.inner.yy)?;
    positive("inner.jzz", p.inner.zz)?;
    positive("outer.jxx", p.outer.xx)?;
    positive("outer.jyy", p.outer.yy)?;
    positive("outer.jzz", p.outer.zz)?;
    non_negative("elevation.viscous", p.elevation.viscous)?;
    non_negative("azimuth.viscous", p.azimuth.viscous)?;
    Ok(())
}

/// An elevation angle in degrees for the reduced and LPV equations: finite and strictly
/// inside (-90, 90) deg, no closer to +-90 deg than those equations accept
/// (`cos theta >= MIN_COS_THETA`, |theta| <= 89.94 deg). Returns the value unchanged
/// (degrees).
pub(crate) fn angle_deg_below_90(file: Option<&Path>, field: &str, deg: f64) -> Result<f64> {
    crate::check::finite(file, field, deg)?;
    let limit = MIN_COS_THETA.acos().to_degrees();
    if deg.abs() <= limit && deg.to_radians().cos() >= MIN_COS_THETA {
        Ok(deg)
    } else {
        Err(Error::input(
            file,
            field,
            format!(
                "must satisfy |theta| < 90 deg (at most {limit:.2} deg: the design model divides by \
                 cos theta), got {deg} deg"
            ),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn still() -> BaseSample {
        BaseSample::default()
    }

    #[test]
    fn energy_is_conserved_without_losses() {
        let g = Gimbal::new(GimbalParams::paper(), Effects::NONE);
        let mut x = JointState::new(0.1, 30f64.to_radians(), 0.8, -0.6);
        let e0 = g.kinetic_energy(&x, &Vector3::zeros());
        let dt = 1e-4;
        let mut f = |_t: f64, x: &JointState| g.derivative(x, &still(), &Torques::default());
        for k in 0..100_000 {
            x = rk4_step(&mut f, k as f64 * dt, &x, dt);
        }
        let e1 = g.kinetic_energy(&x, &Vector3::zeros());
        assert!(((e1 - e0) / e0).abs() < 1e-8, "energy drift {e0} -> {e1}");
    }

    #[test]
    fn single_axis_limits() {
        let g = Gimbal::new(GimbalParams::paper(), Effects::NONE);
        let x = JointState::zeros();
        let t = 0.3;
        let ([psi_dd, _], _) = g.accelerations(&x, &still(), &Torques { elevation: 0.0, azimuth: t });
        assert!((psi_dd - t / (0.6 + 0.2)).abs() < 1e-14);
        let ([_, th_dd], _) = g.accelerations(&x, &still(), &Torques { elevation: t, azimuth: 0.0 });
        assert!((th_dd - t / 0.325).abs() < 1e-14);
    }
}
