//! The fixed-step integrator of the full nonlinear model: one classical RK4 step with the base
//! motion and torques given at the step's start, middle and end, plus the physical-range guard.

use crate::model::{BaseSample, Gimbal, JointState, PSI, PSI_DOT, THETA, THETA_DOT, Torques};

/// The largest joint rate the simulation accepts, rad/s (about 95,000 rpm). Anything beyond is a
/// diverging integration or an unphysical input, not a gimbal.
pub const RATE_LIMIT: f64 = 1.0e4;

/// Everything outside the gimbal that drives it at one instant: base motion and motor torques.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Inputs {
    /// Base angular velocity and its derivative.
    pub base: BaseSample,
    /// Motor torques, N m.
    pub torques: Torques,
}

/// One classical fourth-order Runge-Kutta step of the full model from `x` over `dt` (s).
///
/// `start`, `mid` and `end` are the inputs at t, t + dt/2 and t + dt: the RK4 stages are evaluated
/// at exactly those times (stages 2 and 3 share the midpoint), so a driver evaluates each input
/// twice per step and hands the step's `end` on as the next step's `start`. A driver whose torques
/// come from a sampled controller holding its output over the step passes the same torques in all
/// three. Does not allocate.
#[inline]
pub fn rk4_step(
    gimbal: &Gimbal,
    x: &JointState,
    dt: f64,
    start: &Inputs,
    mid: &Inputs,
    end: &Inputs,
) -> JointState {
    let f = |x: &JointState, u: &Inputs| gimbal.derivative(x, &u.base, &u.torques);
    let h2 = 0.5 * dt;
    let k1 = f(x, start);
    let k2 = f(&(x + k1 * h2), mid);
    let k3 = f(&(x + k2 * h2), mid);
    let k4 = f(&(x + k3 * dt), end);
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0)
}

/// True if the state is finite and both joint rates are within [`RATE_LIMIT`].
#[inline]
pub fn state_in_range(x: &JointState) -> bool {
    // Written so that NaN fails every comparison.
    x[PSI].is_finite()
        && x[THETA].is_finite()
        && x[PSI_DOT].abs() <= RATE_LIMIT
        && x[THETA_DOT].abs() <= RATE_LIMIT
}

/// A state for a message: `psi = .. rad, theta = .. rad, psi_dot = .. rad/s, theta_dot = .. rad/s`.
pub fn describe_state(x: &JointState) -> String {
    format!(
        "psi = {:.6e} rad, theta = {:.6e} rad, psi_dot = {:.6e} rad/s, theta_dot = {:.6e} rad/s",
        x[PSI], x[THETA], x[PSI_DOT], x[THETA_DOT]
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Effects, GimbalParams, rk4_step as generic_rk4};
    use crate::sim::signal::{BaseMotion, Signal, Sine, TorqueProfile};

    /// The split-input step is the same arithmetic as the model's generic RK4 with a closure that
    /// evaluates the inputs at the stage times.
    #[test]
    fn matches_generic_rk4() {
        let g = Gimbal::new(GimbalParams::paper(), Effects::all());
        let sine = |a: f64, f: f64, ph: f64| Sine { amplitude: a, frequency_hz: f, phase: ph };
        let base = BaseMotion {
            p: Signal::sines(vec![sine(0.05, 3.0, 0.0)]),
            q: Signal::sines(vec![sine(0.05, 3.0, 1.5)]),
            r: Signal::sines(vec![sine(0.02, 1.0, 0.3)]),
        };
        let torque = TorqueProfile {
            elevation: Signal { constant: 0.1, sines: vec![sine(0.3, 2.0, 0.0)] },
            azimuth: Signal::constant(-0.2),
        };
        let at = |t: f64| Inputs { base: base.sample(t), torques: torque.at(t) };
        let mut f = |t: f64, x: &JointState| {
            let u = at(t);
            g.derivative(x, &u.base, &u.torques)
        };
        let (t, dt) = (0.37, 1e-3);
        let x = JointState::new(0.2, 0.3, 0.5, -0.4);
        let a = generic_rk4(&mut f, t, &x, dt);
        let b = rk4_step(&g, &x, dt, &at(t), &at(t + 0.5 * dt), &at(t + dt));
        assert_eq!(a, b);
    }

    #[test]
    fn range_guard() {
        assert!(state_in_range(&JointState::new(1e6, -3.0, RATE_LIMIT, -RATE_LIMIT)));
        assert!(!state_in_range(&JointState::new(0.0, 0.0, f64::NAN, 0.0)));
        assert!(!state_in_range(&JointState::new(f64::INFINITY, 0.0, 0.0, 0.0)));
        assert!(!state_in_range(&JointState::new(0.0, 0.0, 0.0, -2e4)));
    }
}
