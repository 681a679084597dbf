//! Helpers shared by the `plant_*` integration tests: the kinematic map from joint accelerations
//! to LOS rate derivatives, state construction from LOS rates, and a small deterministic RNG.
//!
//! Nothing here uses `gimbal::lpv` or `gimbal::paper`: these helpers are the independent side of
//! every comparison.

#![allow(dead_code)]

use gimbal::model::{
    BaseSample, Effects, Gimbal, GimbalParams, JointState, PSI, PSI_DOT, THETA, THETA_DOT, Torques,
    frame_rates,
};
use nalgebra::Vector3;

/// The paper's gimbal with the given effects.
pub fn paper_gimbal(effects: Effects) -> Gimbal {
    Gimbal::new(GimbalParams::paper(), effects)
}

/// Viscous friction on, everything else off: the linearisation's setting.
pub fn viscous_only() -> Effects {
    Effects { viscous: true, ..Effects::NONE }
}

/// `(omega_ey_dot, omega_ez_dot)` of the full model, rad/s^2, from its joint accelerations and the
/// derivative of eqs 3-4:
///
/// ```text
/// omega_ax_dot = cos psi p_dot + sin psi q_dot + psi_dot omega_ay
/// omega_ay_dot = -sin psi p_dot + cos psi q_dot - psi_dot omega_ax
/// omega_az_dot = r_dot + psi_ddot
/// omega_ey_dot = omega_ay_dot + theta_ddot
/// omega_ez_dot = sin theta omega_ax_dot + cos theta omega_az_dot + theta_dot omega_ex
/// ```
pub fn los_rates_dot(g: &Gimbal, x: &JointState, base: &BaseSample, u: &Torques) -> [f64; 2] {
    let ([psi_dd, theta_dd], _) = g.accelerations(x, base, u);
    let w = frame_rates(x, &base.omega);
    let (sp, cp) = x[PSI].sin_cos();
    let (st, ct) = x[THETA].sin_cos();
    let psi_dot = x[PSI_DOT];
    let wd = base.omega_dot;
    let w_ax_dot = cp * wd.x + sp * wd.y + psi_dot * w.omega_a.y;
    let w_ay_dot = -sp * wd.x + cp * wd.y - psi_dot * w.omega_a.x;
    let w_az_dot = wd.z + psi_dd;
    [w_ay_dot + theta_dd, st * w_ax_dot + ct * w_az_dot + x[THETA_DOT] * w.omega_e.x]
}

/// The base rate `(p, q, r)` that a gimbal at azimuth `psi` sees as `(omega_ax, omega_ay)`, with
/// yaw rate `r`: the inverse of eqs 53-54.
pub fn base_rate_for(psi: f64, omega_ax: f64, omega_ay: f64, r: f64) -> Vector3<f64> {
    let (sp, cp) = psi.sin_cos();
    Vector3::new(omega_ax * cp - omega_ay * sp, omega_ax * sp + omega_ay * cp, r)
}

/// The joint state with angles `(psi, theta)` whose LOS rates are `(omega_ey, omega_ez)` on a base
/// turning at `omega_b`: `theta_dot = omega_ey - omega_ay`,
/// `psi_dot = (omega_ez - sin theta omega_ax) / cos theta - r` (valid away from cos theta = 0).
pub fn state_from_los(
    psi: f64,
    theta: f64,
    omega_ey: f64,
    omega_ez: f64,
    omega_b: &Vector3<f64>,
) -> JointState {
    let (sp, cp) = psi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let w_ax = omega_b.x * cp + omega_b.y * sp;
    let w_ay = -omega_b.x * sp + omega_b.y * cp;
    JointState::new(psi, theta, (omega_ez - st * w_ax) / ct - omega_b.z, omega_ey - w_ay)
}

/// A small deterministic generator (SplitMix64) so the tests need no extra dependency.
pub struct Rng(u64);

impl Rng {
    /// A generator with the given seed.
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }

    /// A uniform number in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A uniform number in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// Relative comparison with an absolute floor: `|a - b| <= rel * max(|a|, |b|) + abs`.
pub fn close(a: f64, b: f64, rel: f64, abs: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()) + abs
}
