//! The paper's reduced equations of motion as printed (sec. 2.1, eqs 10, 13, 16-20, 27-28), kept
//! apart from the full model ([`crate::model`]) so the two can be compared.
//!
//! The typos are **kept** on purpose; each is listed in `docs/paper-errata.md` and shown
//! numerically by a test in `tests/plant/errata.rs`:
//!
//! * eq 10 (and eq 27): the base-rate viscous term is `K_ef (q cos theta - p sin theta)`; the
//!   derivation gives `K_ef (q cos psi - p sin psi) = K_ef omega_ay`.
//! * eq 13: the theta_dot term is `(J_az omega_ez - sin theta J_ex omega_az) theta_dot`; the
//!   derivation gives `J_az omega_ex` in place of `J_az omega_ez`. Its friction is
//!   `cos theta [T_azMotor - T_af - K_af theta_dot]`, with theta_dot where psi_dot belongs (the same
//!   typo as eq 11's `T_af = K_af theta_dot + T_afric`).
//! * eq 16: `g_y omega_ax omega_ey`, with one omega_ax too many (g_y of eq 18 already holds it).
//! * eq 17: the viscous term `K_af cos theta (sin theta omega_ax + r)`; the derivation gives
//!   `K_af (sin theta omega_ax + cos theta r)`.
//! * eq 28: the azimuth entry `-cos theta T_efric` uses the elevation friction.
//!
//! Two readings had to be chosen where the paper is ambiguous, both documented in the errata:
//! the `T_af` inside eqs 13 and 16 is read as the nonlinear friction `T_afric` only (read with
//! eq 11's definition, which already holds the viscous part, the viscous friction would be counted
//! twice in eq 13, and once more than in g_z and T_obase in eq 16); and omega_ax_dot in eq 13 is
//! the derivative of eq 53, `cos psi p_dot + sin psi q_dot + psi_dot omega_ay`.
//!
//! Notation: the paper's `J_az, J_ex, ...` in eq 13 are `J_azz, J_exx, ...`. The nonlinear
//! friction torques `T_efric`, `T_afric` are inputs here (the paper treats them as exogenous); the
//! cable restraint of Table 1 appears in none of the paper's equations. Everything divides by
//! `cos theta` and refuses `cos theta < MIN_COS_THETA` with an error naming theta.

use crate::error::Result;
use crate::model::{BaseSample, GimbalParams, check_params, check_theta};
use nalgebra::Matrix2x4;

/// The published state-feedback gains of eq 48, `K1..K4` as printed (rows: elevation, azimuth
/// torque; columns: the design state `[int e_y, e_y, int e_z, e_z]`; N m/rad and N m s/rad), in
/// the vertex order A1 (-,-), A2 (+,-), A3 (-,+), A4 (+,+) of eqs 33-34.
#[rustfmt::skip]
pub(crate) const EQ48_GAINS: [[[f64; 4]; 2]; 4] = [
    [[-0.0396, -68.3903, -0.001, 0.0290], [-0.003, 0.0118, -0.0967, -132.5956]],
    [[-0.0396, -68.3903, 0.001, -0.0290], [0.003, -0.0118, -0.0967, -132.5956]],
    [[-0.0396, -28.8318, -0.001, 0.0290], [-0.003, 0.0118, -0.0967, -35.2223]],
    [[-0.0396, -28.8318, 0.001, -0.0290], [0.003, -0.0118, -0.0967, -35.2223]],
];

/// The published gains of eq 48 (`EQ48_GAINS`) as matrices.
pub fn eq48_gains() -> Vec<Matrix2x4<f64>> {
    EQ48_GAINS.iter().map(|k| Matrix2x4::from_fn(|i, j| k[i][j])).collect()
}

/// One result the paper publishes in sec. 4: an experiment's error on one channel with one of its
/// controllers (units as printed: IAE of the error in rad/s, so rad; ISE in rad^2/s; the maximum
/// quoted in the text in deg/s).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub(crate) struct Published {
    /// IAE, rad (error in rad/s); `None` where the paper prints none.
    pub iae: Option<f64>,
    /// ISE, rad^2/s; `None` where the paper prints none.
    pub ise: Option<f64>,
    /// The maximum |error| quoted in the text, deg/s.
    pub max_deg_s: f64,
    /// Where it comes from.
    pub source: &'static str,
}

const fn published(iae: Option<f64>, ise: Option<f64>, max_deg_s: f64, source: &'static str) -> Published {
    Published { iae, ise, max_deg_s, source }
}

/// The results of sec. 4 by (experiment, error, controller): Table 2 (tracking), Table 3 as read
/// (coupling; see `reproduce::paper_results` for the reading) and the maxima quoted in the text.
/// Experiments `paper-pitch`, `paper-yaw`; errors `tracking` (the commanded channel), `coupling`
/// (the other); controllers `pi` (eq 55) and `ftb` (the paper's FTB, i.e. its eq-48 gains).
pub(crate) const PUBLISHED: [(&str, &str, &str, Published); 8] = [
    ("paper-pitch", "tracking", "pi", published(Some(0.01881), Some(3.507e-5), 0.2, "Table 2; sec. 4 text")),
    ("paper-pitch", "tracking", "ftb", published(Some(0.01417), Some(2.304e-5), 0.2, "Table 2; sec. 4 text")),
    ("paper-yaw", "tracking", "pi", published(Some(0.02393), Some(5.9e-5), 0.3, "Table 2; sec. 4 text")),
    ("paper-yaw", "tracking", "ftb", published(Some(0.01086), Some(1.321e-5), 0.14, "Table 2; sec. 4 text")),
    (
        "paper-pitch",
        "coupling",
        "pi",
        published(Some(0.05914), Some(4.3e-4), 0.8, "Table 3 (as read); sec. 4 text"),
    ),
    (
        "paper-pitch",
        "coupling",
        "ftb",
        published(Some(0.0143), Some(2.524e-5), 0.2, "Table 3 (as read); sec. 4 text"),
    ),
    (
        "paper-yaw",
        "coupling",
        "pi",
        published(Some(0.01882), Some(3.371e-5), 0.14, "Table 3 (as read); sec. 4 text"),
    ),
    ("paper-yaw", "coupling", "ftb", published(None, None, 0.06, "sec. 4 text (Table 3 prints no value)")),
];

/// Length of the paper's evaluation window (eq 56), s.
pub(crate) const EVALUATION_WINDOW_S: f64 = 13.0;

/// The base motion of sec. 4 as printed (without time variable or units).
pub(crate) const BASE_MOTION_AS_PRINTED: &str = "p = q = r = 3 sin(6\u{3c0})";

/// The state of the reduced equations: joint angles and the two LOS rates.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReducedState {
    /// Azimuth angle psi, rad.
    pub psi: f64,
    /// Elevation angle theta, rad.
    pub theta: f64,
    /// LOS rate about y_E, rad/s.
    pub omega_ey: f64,
    /// LOS rate about z_E, rad/s.
    pub omega_ez: f64,
}

/// The torques of the reduced equations, N m.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PaperInputs {
    /// Elevation motor torque T_elMotor, N m.
    pub t_el_motor: f64,
    /// Azimuth motor torque T_azMotor, N m.
    pub t_az_motor: f64,
    /// Nonlinear (Coulomb) friction torque of the elevation joint T_efric, N m, opposing theta_dot
    /// (the equations subtract it).
    pub t_efric: f64,
    /// Nonlinear (Coulomb) friction torque of the azimuth joint T_afric, N m, opposing psi_dot.
    pub t_afric: f64,
}

/// The rates implied by a reduced state (eqs 3, 14, 15 and the text after eq 4), rad/s, and
/// omega_ax_dot, rad/s^2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReducedRates {
    /// `p cos psi + q sin psi` (eq 53).
    pub omega_ax: f64,
    /// `-p sin psi + q cos psi` (eq 54).
    pub omega_ay: f64,
    /// `(omega_ez - sin theta omega_ax) / cos theta` (eq 15).
    pub omega_az: f64,
    /// `(omega_ax - sin theta omega_ez) / cos theta` (eq 14).
    pub omega_ex: f64,
    /// `omega_ey - omega_ay`.
    pub theta_dot: f64,
    /// `omega_az - r`.
    pub psi_dot: f64,
    /// `cos psi p_dot + sin psi q_dot + psi_dot omega_ay`, rad/s^2 (derivative of eq 53).
    pub omega_ax_dot: f64,
}

/// The rates implied by `s` on a base moving as `base`.
pub fn reduced_rates(s: &ReducedState, base: &BaseSample) -> Result<ReducedRates> {
    let (st, ct) = check_theta("theta", s.theta)?;
    let (sp, cp) = s.psi.sin_cos();
    let (p, q, r) = (base.omega.x, base.omega.y, base.omega.z);
    let omega_ax = p * cp + q * sp;
    let omega_ay = -p * sp + q * cp;
    let omega_az = (s.omega_ez - st * omega_ax) / ct;
    let omega_ex = (omega_ax - st * s.omega_ez) / ct;
    let psi_dot = omega_az - r;
    Ok(ReducedRates {
        omega_ax,
        omega_ay,
        omega_az,
        omega_ex,
        theta_dot: s.omega_ey - omega_ay,
        psi_dot,
        omega_ax_dot: base.omega_dot.x * cp + base.omega_dot.y * sp + psi_dot * omega_ay,
    })
}

/// Eq 18 as printed: `g_y = (J_azz + sin^2 theta J_exx) omega_ax / cos theta
/// + cos theta (J_exx - J_eyy) omega_ax`, kg m^2/s.
pub fn g_y(params: &GimbalParams, theta: f64, omega_ax: f64) -> Result<f64> {
    let (s, c) = check_theta("theta", theta)?;
    Ok(g_y_sc(params, s, c, omega_ax))
}

/// [`g_y`] from `s = sin theta`, `c = cos theta` of a theta already checked.
#[inline]
pub(crate) fn g_y_sc(params: &GimbalParams, s: f64, c: f64, omega_ax: f64) -> f64 {
    let (je, ja) = (&params.inner, &params.outer);
    (ja.zz + s * s * je.xx) / c * omega_ax + c * (je.xx - je.yy) * omega_ax
}

/// Eq 19 as printed: `g_z = 2 tan theta (J_exx + J_azz) omega_ay - K_af`, N m s/rad.
pub fn g_z(params: &GimbalParams, theta: f64, omega_ay: f64) -> Result<f64> {
    let (s, c) = check_theta("theta", theta)?;
    Ok(g_z_sc(params, s, c, omega_ay))
}

/// [`g_z`] from `s = sin theta`, `c = cos theta` of a theta already checked.
#[inline]
pub(crate) fn g_z_sc(params: &GimbalParams, s: f64, c: f64, omega_ay: f64) -> f64 {
    2.0 * s / c * (params.inner.xx + params.outer.zz) * omega_ay - params.azimuth.viscous
}

/// Eq 20 as printed: `g_yz = -(J_azz + J_exx) tan theta + (J_ezz - J_exx) sin theta cos theta`,
/// kg m^2.
pub fn g_yz(params: &GimbalParams, theta: f64) -> Result<f64> {
    let (s, c) = check_theta("theta", theta)?;
    let (je, ja) = (&params.inner, &params.outer);
    Ok(-(ja.zz + je.xx) * s / c + (je.zz - je.xx) * s * c)
}

/// Eq 17 as printed, the azimuth disturbance torque from base motion T_obase, N m:
///
/// ```text
/// (cos psi p_dot + sin psi q_dot - omega_ay r)(J_azz + J_exx) sin theta
///   - J_azz omega_ax omega_ay (1 + sin^2 theta) / cos theta - 2 J_exx omega_ax omega_ay sin^2 theta / cos theta
///   - (J_ayy - J_axx) omega_ax omega_ay cos theta + K_af cos theta (sin theta omega_ax + r)
/// ```
pub fn t_obase(params: &GimbalParams, s: &ReducedState, base: &BaseSample) -> Result<f64> {
    check_params(params)?;
    let (st, ct) = check_theta("theta", s.theta)?;
    let rates = reduced_rates(s, base)?;
    let (je, ja) = (&params.inner, &params.outer);
    let (sp, cp) = s.psi.sin_cos();
    let (w_ax, w_ay, r) = (rates.omega_ax, rates.omega_ay, base.omega.z);
    let k_af = params.azimuth.viscous;
    Ok((cp * base.omega_dot.x + sp * base.omega_dot.y - w_ay * r) * (ja.zz + je.xx) * st
        - ja.zz * w_ax * w_ay * (1.0 + st * st) / ct
        - 2.0 * je.xx * w_ax * w_ay * st * st / ct
        - (ja.yy - ja.xx) * w_ax * w_ay * ct
        + k_af * ct * (st * w_ax + r))
}

/// Eq 10 as printed, solved for omega_ey_dot (rad/s^2):
///
/// ```text
/// J_eyy omega_ey_dot + K_ef omega_ey + omega_ez (omega_ax - sin theta omega_ez)/cos theta (J_exx - J_ezz)
///   = T_elMotor - T_efric + K_ef (q cos theta - p sin theta)
/// ```
///
/// (the last term has theta where psi belongs).
pub fn eq10_omega_ey_dot(
    params: &GimbalParams,
    s: &ReducedState,
    base: &BaseSample,
    inputs: &PaperInputs,
) -> Result<f64> {
    check_params(params)?;
    let (st, ct) = check_theta("theta", s.theta)?;
    let rates = reduced_rates(s, base)?;
    let je = &params.inner;
    let k_ef = params.elevation.viscous;
    let (p, q) = (base.omega.x, base.omega.y);
    let rhs = inputs.t_el_motor - inputs.t_efric + k_ef * (q * ct - p * st);
    let lhs_rest = k_ef * s.omega_ey + s.omega_ez * (rates.omega_ax - st * s.omega_ez) / ct * (je.xx - je.zz);
    Ok((rhs - lhs_rest) / je.yy)
}

/// Eq 13 as printed, solved for omega_ez_dot (rad/s^2):
///
/// ```text
/// Jbar_az omega_ez_dot = sin theta (J_az + J_ex) omega_ax_dot + (J_az omega_ez - sin theta J_ex omega_az) theta_dot
///   - cos theta [omega_ax omega_ay (J_ay - J_ax) - sin theta omega_ey omega_ez J_ez + omega_ey omega_ax J_ey
///                - cos theta omega_ex omega_ey J_ex]
///   + cos theta [T_azMotor - T_af - K_af theta_dot]
/// ```
///
/// with `T_af` read as `T_afric` (see the module documentation), omega_ex and omega_az from
/// eqs 14-15 and omega_ax_dot from eq 53.
pub fn eq13_omega_ez_dot(
    params: &GimbalParams,
    s: &ReducedState,
    base: &BaseSample,
    inputs: &PaperInputs,
) -> Result<f64> {
    check_params(params)?;
    let (st, ct) = check_theta("theta", s.theta)?;
    let w = reduced_rates(s, base)?;
    let (je, ja) = (&params.inner, &params.outer);
    let (wy, wz) = (s.omega_ey, s.omega_ez);
    let k_af = params.azimuth.viscous;
    let jbar = params.jbar_az(s.theta);
    let rhs = st * (ja.zz + je.xx) * w.omega_ax_dot + (ja.zz * wz - st * je.xx * w.omega_az) * w.theta_dot
        - ct * (w.omega_ax * w.omega_ay * (ja.yy - ja.xx) - st * wy * wz * je.zz + wy * w.omega_ax * je.yy
            - ct * w.omega_ex * wy * je.xx)
        + ct * (inputs.t_az_motor - inputs.t_afric - k_af * w.theta_dot);
    Ok(rhs / jbar)
}

/// Eq 16 as printed, solved for omega_ez_dot (rad/s^2):
///
/// ```text
/// Jbar_az omega_ez_dot = g_z omega_ez + g_y omega_ax omega_ey + g_yz omega_ey omega_ez + T_obase
///   + cos theta [T_azMotor - T_af]
/// ```
///
/// with g_y, g_z, g_yz, T_obase of eqs 17-20 as printed and `T_af` read as `T_afric`.
pub fn eq16_omega_ez_dot(
    params: &GimbalParams,
    s: &ReducedState,
    base: &BaseSample,
    inputs: &PaperInputs,
) -> Result<f64> {
    check_params(params)?;
    let (_, ct) = check_theta("theta", s.theta)?;
    let w = reduced_rates(s, base)?;
    let (wy, wz) = (s.omega_ey, s.omega_ez);
    let rhs = g_z(params, s.theta, w.omega_ay)? * wz
        + g_y(params, s.theta, w.omega_ax)? * w.omega_ax * wy
        + g_yz(params, s.theta)? * wy * wz
        + t_obase(params, s, base)?
        + ct * (inputs.t_az_motor - inputs.t_afric);
    Ok(rhs / params.jbar_az(s.theta))
}

/// Eq 27 as printed, the base-motion disturbance in the two torque rows,
/// `[K_ef (q cos theta - p sin theta), T_obase]`, N m.
pub fn eq27_t_obase(params: &GimbalParams, s: &ReducedState, base: &BaseSample) -> Result<[f64; 2]> {
    check_params(params)?;
    let (st, ct) = check_theta("theta", s.theta)?;
    let k_ef = params.elevation.viscous;
    Ok([k_ef * (base.omega.y * ct - base.omega.x * st), t_obase(params, s, base)?])
}

/// Eq 28 as printed, the nonlinear friction in the two torque rows, `[-T_efric, -cos theta T_efric]`,
/// N m (the azimuth row uses the elevation friction).
pub fn eq28_t_nonlinear(theta: f64, inputs: &PaperInputs) -> Result<[f64; 2]> {
    let (_, ct) = check_theta("theta", theta)?;
    Ok([-inputs.t_efric, -ct * inputs.t_efric])
}
