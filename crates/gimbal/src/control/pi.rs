//! The PI rate compensator of the paper's eq 55, one per axis.

use super::{Controller, ControllerState, Gain, Measurement, RateCommand, ScheduledStateFeedback};
use crate::error::{Error, Result};
use crate::model::Torques;

/// A decoupled PI rate controller, `G_c(s) = kp (s + z) / s` on each axis, acting on the rate error
/// `e = cmd - measured`:
///
/// ```text
/// T_el = kp_el (e_y + z_el * integral(e_y)),   e_y = cmd_ey - omega_ey (payload gyro)
/// T_az = kp_az (e_z + z_az * integral(e_z)),   e_z = cmd_ez - omega_ez
/// ```
///
/// Internal state: `xc[0] = integral(e_y)` in rad, `xc[2] = integral(e_z)` in rad (the same slots
/// as the integrator states of [`ScheduledStateFeedback`]); `xc[1]` and `xc[3]` stay zero.
#[derive(Debug, Clone, PartialEq)]
pub struct Pi {
    name: String,
    /// Proportional gains (elevation, azimuth), N m s/rad.
    kp: [f64; 2],
    /// Zeros (elevation, azimuth), rad/s.
    zero: [f64; 2],
}

/// The zero of the paper's PI, eq 55, rad/s.
pub const PAPER_ZERO: f64 = 25.0;
/// The proportional gain of the paper's PI, eq 55, N m s/rad.
pub const PAPER_KP: f64 = 18.0;

impl Pi {
    /// A PI with the given proportional gains (elevation, azimuth) in N m s/rad and zeros in rad/s.
    /// Gains must be positive and finite, zeros non-negative and finite.
    pub fn new(name: impl Into<String>, kp: [f64; 2], zero: [f64; 2]) -> Result<Self> {
        for (i, axis) in ["elevation", "azimuth"].iter().enumerate() {
            if !(kp[i].is_finite() && kp[i] > 0.0) {
                return Err(Error::input(
                    None,
                    format!("pi.kp.{axis}"),
                    format!("must be > 0, got {}", kp[i]),
                ));
            }
            if !(zero[i].is_finite() && zero[i] >= 0.0) {
                return Err(Error::input(
                    None,
                    format!("pi.zero.{axis}"),
                    format!("must be >= 0, got {}", zero[i]),
                ));
            }
        }
        Ok(Pi { name: name.into(), kp, zero })
    }

    /// The paper's compensator, eq 55: `G_c(s) = 18 (s + 25) / s` on both axes.
    pub fn paper() -> Self {
        Pi { name: "pi".to_string(), kp: [PAPER_KP; 2], zero: [PAPER_ZERO; 2] }
    }

    /// A PI retuned to the bandwidth of a state-feedback design with (nominal) gain `k`.
    ///
    /// Rule: on each axis the proportional gain equals the magnitude of the design's rate gain,
    /// `kp_el = |K(1,2)|` (pitch torque per pitch rate) and `kp_az = |K(2,4)|` (yaw torque per yaw
    /// rate), and the zero stays at the paper's 25 rad/s. On the rigid-body plant `J s` both loops
    /// then have a crossover near `kp / J` (well above the zero for the paper's gimbal), so the two
    /// controllers are compared at about the same bandwidth, which the paper's comparison is not.
    pub(crate) fn matched(k: &Gain) -> Result<Self> {
        Pi::new("pi-matched", [k[(0, 1)].abs(), k[(1, 3)].abs()], [PAPER_ZERO; 2])
    }

    /// `Pi::matched` to a scheduled design's gain at the centre of its scheduling box
    /// ([`ScheduledStateFeedback::nominal_gain`]).
    pub fn matched_to(design: &ScheduledStateFeedback) -> Result<Self> {
        Pi::matched(&design.nominal_gain())
    }

    /// Proportional gains (elevation, azimuth), N m s/rad.
    pub fn kp(&self) -> [f64; 2] {
        self.kp
    }

    /// Zeros (elevation, azimuth), rad/s.
    pub fn zero(&self) -> [f64; 2] {
        self.zero
    }

    fn errors(m: &Measurement, cmd: &RateCommand) -> (f64, f64) {
        (cmd.omega_ey - m.omega_ey, cmd.omega_ez - m.omega_ez)
    }
}

impl Controller for Pi {
    fn name(&self) -> &str {
        &self.name
    }

    #[inline]
    fn output(&self, xc: &ControllerState, m: &Measurement, cmd: &RateCommand) -> Torques {
        let (ey, ez) = Pi::errors(m, cmd);
        Torques {
            elevation: self.kp[0] * (ey + self.zero[0] * xc[0]),
            azimuth: self.kp[1] * (ez + self.zero[1] * xc[2]),
        }
    }

    #[inline]
    fn state_derivative(&self, _xc: &ControllerState, m: &Measurement, cmd: &RateCommand) -> ControllerState {
        let (ey, ez) = Pi::errors(m, cmd);
        ControllerState::new(ey, 0.0, ez, 0.0)
    }

    /// The output and a forward-Euler step, with conditional integration against `limit`
    /// (du/dz = kp zero on each axis).
    #[inline]
    fn sample(
        &self,
        xc: &ControllerState,
        m: &Measurement,
        cmd: &RateCommand,
        ts: f64,
        limit: &super::MotorLimit,
    ) -> (Torques, ControllerState) {
        self.sample_offset(xc, m, cmd, ts, limit, None)
    }

    /// The same with a feed-forward `offset` in the torque the anti-windup sees.
    #[inline]
    fn sample_with(
        &self,
        xc: &ControllerState,
        m: &Measurement,
        cmd: &RateCommand,
        ts: f64,
        limit: &super::MotorLimit,
        offset: &Torques,
    ) -> (Torques, ControllerState) {
        self.sample_offset(xc, m, cmd, ts, limit, Some(offset))
    }
}

impl Pi {
    /// [`Controller::sample`], with `offset` added to the torque before the anti-windup (none: the
    /// torque as it always was, bit for bit).
    #[inline]
    fn sample_offset(
        &self,
        xc: &ControllerState,
        m: &Measurement,
        cmd: &RateCommand,
        ts: f64,
        limit: &super::MotorLimit,
        offset: Option<&Torques>,
    ) -> (Torques, ControllerState) {
        let mut u = self.output(xc, m, cmd);
        if let Some(o) = offset {
            u = Torques { elevation: u.elevation + o.elevation, azimuth: u.azimuth + o.azimuth };
        }
        let (ey, ez) = Pi::errors(m, cmd);
        let mut next = xc + self.state_derivative(xc, m, cmd) * ts;
        let slope = [self.kp[0] * self.zero[0], self.kp[1] * self.zero[1]];
        limit.hold_integrators(&mut next, xc, &u, slope, [ey, ez]);
        (u, next)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::sampled_update;
    use crate::model::rk4_step;

    /// The controller alone, driven by a unit step of the rate error, has the step response of
    /// kp (s + z)/s: u(t) = kp (1 + z t).
    #[test]
    fn step_response_is_kp_one_plus_zt() {
        let pi = Pi::new("t", [18.0, 7.0], [25.0, 3.0]).unwrap();
        let m = Measurement::default();
        let cmd = RateCommand { omega_ey: 1.0, omega_ez: -2.0 };
        let dt = 1e-3;
        let mut xc = pi.initial_state();
        let mut f = |_t: f64, x: &ControllerState| pi.state_derivative(x, &m, &cmd);
        for k in 0..=1000 {
            let t = k as f64 * dt;
            let u = pi.output(&xc, &m, &cmd);
            assert!((u.elevation - 18.0 * (1.0 + 25.0 * t)).abs() < 1e-9, "t={t} u={u:?}");
            assert!((u.azimuth - 7.0 * -2.0 * (1.0 + 3.0 * t)).abs() < 1e-9, "t={t} u={u:?}");
            xc = rk4_step(&mut f, t, &xc, dt);
        }
    }

    /// The frequency response of the recorded input-output pair: for e = sin(w t) the steady
    /// output is |G(jw)| sin(w t + arg G(jw)) with G(jw) = kp (1 - j z / w), plus the constant from
    /// the integrator's initial condition.
    #[test]
    fn sinusoidal_response_matches_transfer_function() {
        let pi = Pi::paper();
        let w: f64 = 10.0;
        // integral of sin from 0 is (1 - cos)/w; G applied: kp (sin + z (1 - cos)/w)
        let dt = 1e-4;
        let mut xc = pi.initial_state();
        let mut t: f64 = 0.0;
        for _ in 0..20_000 {
            let m = Measurement { omega_ey: -(w * t).sin(), ..Default::default() };
            let (_, next) = sampled_update(&pi, &xc, &m, &RateCommand::default(), dt, &Default::default());
            xc = next;
            t += dt;
        }
        let m = Measurement { omega_ey: -(w * t).sin(), ..Default::default() };
        let u = pi.output(&xc, &m, &RateCommand::default()).elevation;
        let expect = 18.0 * ((w * t).sin() + 25.0 * (1.0 - (w * t).cos()) / w);
        // forward Euler on the integral: error O(dt)
        assert!((u - expect).abs() < 18.0 * 25.0 * dt * 2.0, "{u} vs {expect}");
    }

    #[test]
    fn matched_takes_the_rate_gains() {
        let k = Gain::new(-0.04, -48.6, 0.0, 0.01, 0.0, 0.0, -0.1, -83.9);
        let pi = Pi::matched(&k).unwrap();
        assert_eq!(pi.kp(), [48.6, 83.9]);
        assert_eq!(pi.zero(), [25.0, 25.0]);
        assert_eq!(pi.name(), "pi-matched");
    }

    #[test]
    fn rejects_bad_gains() {
        assert!(Pi::new("x", [0.0, 1.0], [1.0, 1.0]).is_err());
        assert!(Pi::new("x", [1.0, 1.0], [f64::NAN, 1.0]).is_err());
    }
}
