//! Compensation, a part of any controller: friction feed-forward and base-motion feed-forward,
//! added to the torque of the feedback law (a PI, `pi-best`, a state feedback) at each sample.
//!
//! Both act outside the linear loop: the feedback's margins are the feedback's own, unchanged.
//! What the compensation reads is what an embedded controller has: the payload rate gyros
//! (`omega_ey`, `omega_ez`), the base rate gyro (`p`, `q`, `r`) and the joint encoders (`psi`,
//! `theta`), all in [`Measurement`]. No joint rate is measured; it is estimated from the
//! kinematics of [`crate::model::frame_rates`]:
//!
//! ```text
//! theta_dot_hat = omega_ey - omega_ay
//! psi_dot_hat   = (omega_ez - sin(theta) omega_ax) / cos(theta) - r
//! (omega_ax, omega_ay) = (p cos psi + q sin psi, -p sin psi + q cos psi)      (eqs 53-54)
//! ```
//!
//! (so it carries the gyro drift, 7.3e-5 rad/s in the paper, well below `v_s_hat`).
//!
//! * **Friction feed-forward**: `T_ff = Tc_hat tanh(rate_hat / v_s_hat)` per joint, the Coulomb
//!   torque of the model with a smooth sign. Defaults: `Tc_hat` the gimbal's Coulomb level,
//!   `v_s_hat` = `DEFAULT_VELOCITY_SCALE` = 2e-3 rad/s, twice the model's tanh scale (1e-3):
//!   the velocity scale must be known within about 2x, erring high.
//!   **The risk near zero velocity**: there the feed-forward is delayed *positive* rate feedback
//!   of slope `Tc_hat / v_s_hat` (375 N m s/rad at the defaults, three times `pi-best`'s kp). The
//!   plant's own friction slope `Tc / v_s` (750) holds it; a sharper `v_s_hat` (1e-3) or a plant
//!   whose friction is softer than assumed makes the loop chatter at standstill and at slow
//!   reversals. `crate::metrics::frequency::compensation` checks the linearised loop.
//! * **Base-motion feed-forward**: `T_ff = -w_base`, where `w_base` is the equivalent joint torque
//!   of the base motion of the design model, [`LpvModel::base_disturbance`] (derived form: the
//!   linearisation of the full model at zero LOS rate), i.e. the model's coupling terms, chiefly
//!   `tan(theta) (J_azz + J_exx) d omega_ax/dt` on yaw and the viscous drag of the base rates.
//!   `d omega_ax/dt` comes from the base gyro's backward difference over the sample period (the
//!   previous `p`, `q` are kept in the controller state's free slots 1 and 3); at the first sample
//!   (the whole controller state at zero) it is taken as 0.
//!
//! * **Disturbance observer** (DOB, off by default; `observer_bandwidth_rad_s`): per axis the
//!   nominal inverse model of the axis inertia, `J_n d omega/dt = u + d`, and a first-order Q
//!   filter `w_q / (s + w_q)` estimate the lumped torque `d` (friction, base motion, coupling, model
//!   error) from the gyro rate and the commanded torque; `-d_hat` is added to the torque. With one
//!   filter state `x` per axis (forward Euler at the controller's samples, like the integrators):
//!
//!   ```text
//!   d_hat = J_n w_q omega - x                     (= Q(s) [J_n s omega - u])
//!   x    <- x + Ts w_q (J_n w_q omega + u - x)     u the total torque of this sample, limited
//!   J_n   = J_eyy (elevation), Jbar(theta) / cos(theta) (azimuth, LOS-rate form)
//!   ```
//!
//!   On a plant that is the nominal model, `d_hat` follows `d` through `Q(z) = w_q Ts / (z - 1 + w_q
//!   Ts)`: a constant `d` is reached with the error falling by `1 - w_q Ts` per sample. It is
//!   inside the loop: its margins are not the feedback's (`metrics::frequency::compensation::observer_loop` is its linear model,
//!   and [`crate::metrics::frequency::compensation`] checks the loop with it). Its state takes the
//!   controller state's free slots 1 and 3, which the base-motion feed-forward uses otherwise: the
//!   two do not go together (the observer estimates the base torque with the rest), and the
//!   observer's order is 1 (`observer_order`; the state has no room for more). On `gimbal
//!   reproduce`'s experiments it loses to the feed-forward under the margin rule
//!   (docs/experiments.md).
//!
//! It runs with the controller's samples only ([`Controller::sample`]), so its torque goes through
//! the zero-order hold and the computation delay like the feedback's. A continuous-time controller
//! cannot carry it (`crate::control::ControllerSpec::check` refuses one). [`Compensated`]'s
//! `output` and `state_derivative` are the feedback law's, so every linear analysis of it
//! (margins, the frequency view, the sampled certificate) is the feedback's (with an observer,
//! see `metrics::frequency::compensation::observer_loop`). The feed-forward and the observer's torque go through the motors' torque
//! limit with the feedback's, and the anti-windup holds the integrators against the *total*
//! torque ([`Controller::sample_with`]).
//!
//! SI units: N m, rad/s.

use super::{Controller, ControllerState, Measurement, MotorLimit, RateCommand, Schedule};
use crate::error::Result;
use crate::lpv::{LpvForm, LpvModel, SchedulingPoint, theta_defined};
use crate::model::{GimbalParams, Torques, base_rate_projection_sc};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::Arc;

/// Default `v_s_hat` of the friction feed-forward, rad/s: twice the model's default tanh scale
/// ([`crate::model::CoulombModel`], 1e-3 rad/s), the "stable" choice.
pub(crate) const DEFAULT_VELOCITY_SCALE: f64 = 2.0e-3;

/// The `compensation` of a controller as a file writes it (a scenario's
/// `[controller.compensation]`, a study's `[controller.compensation]` under its `[[controller]]`).
/// Absent keys take the defaults of `Compensation::resolve`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CompensationSpec {
    /// Friction feed-forward on (default `true`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<bool>,
    /// `Tc_hat`, N m: one number or `[elevation, azimuth]` (default: the gimbal's Coulomb levels).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coulomb_nm: Option<super::PerAxis>,
    /// `v_s_hat`, rad/s (default `DEFAULT_VELOCITY_SCALE`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_scale: Option<f64>,
    /// Base-motion feed-forward on (default `true`; `false` with an observer, which it cannot
    /// go with).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_motion: Option<bool>,
    /// The disturbance observer's Q-filter bandwidth `w_q`, rad/s (default: no observer). At
    /// most half the sample rate in rad/s (`w_q Ts <= 0.5`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub observer_bandwidth_rad_s: Option<f64>,
    /// The Q filter's order (default and only value: 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub observer_order: Option<u32>,
}

/// The disturbance observer (see the module documentation): a first-order Q filter of bandwidth
/// `w_q` on the nominal inverse model of each axis' inertia.
#[derive(Debug, Clone, PartialEq)]
pub struct Observer {
    /// `w_q`, rad/s.
    pub bandwidth_rad_s: f64,
    /// The nominal gimbal whose inertias are inverted.
    pub params: GimbalParams,
}

impl Observer {
    /// The nominal inertias `J_n` (elevation, azimuth) at `sc = (sin, cos)` of theta, kg m^2: the
    /// torque per LOS acceleration; the azimuth 0 where theta is undefined (`None`).
    #[inline]
    pub fn inertia(&self, sc: Option<(f64, f64)>) -> [f64; 2] {
        [self.params.inner.yy, sc.map_or(0.0, |(s, c)| self.params.jbar_az_sc(s, c) / c)]
    }

    /// The estimate `d_hat` (elevation, azimuth), N m, from the filter states `x` and the gyro rates.
    #[inline]
    pub fn estimate(&self, x: [f64; 2], m: &Measurement) -> [f64; 2] {
        let j = self.inertia(theta_defined(m.theta));
        let wq = self.bandwidth_rad_s;
        [j[0] * wq * m.omega_ey - x[0], j[1] * wq * m.omega_ez - x[1]]
    }

    /// The filter states at the next sample, given the total torque `u` of this one (limited), N m.
    #[inline]
    pub fn advance(&self, x: [f64; 2], m: &Measurement, u: &Torques, ts: f64) -> [f64; 2] {
        let j = self.inertia(theta_defined(m.theta));
        let wq = self.bandwidth_rad_s;
        let y = [m.omega_ey, m.omega_ez];
        let u = [u.elevation, u.azimuth];
        [0, 1].map(|i| x[i] + ts * wq * (j[i] * wq * y[i] + u[i] - x[i]))
    }
}

/// Friction feed-forward: `Tc_hat tanh(rate_hat / v_s_hat)` per joint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrictionFeedForward {
    /// `Tc_hat` (elevation, azimuth), N m.
    pub coulomb_nm: [f64; 2],
    /// `v_s_hat`, rad/s.
    pub velocity_scale: f64,
}

impl FrictionFeedForward {
    /// The slope of the feed-forward torque against the joint rate at joint rate `v` (rad/s) on
    /// axis `i`, N m s/rad: `Tc_hat / v_s_hat` at zero.
    pub(crate) fn slope(&self, i: usize, v: f64) -> f64 {
        let t = (v / self.velocity_scale).tanh();
        self.coulomb_nm[i] / self.velocity_scale * (1.0 - t * t)
    }
}

/// A resolved compensation: what [`Compensated`] adds to a feedback law.
#[derive(Debug, Clone, PartialEq)]
pub struct Compensation {
    /// The friction feed-forward, if on.
    pub friction: Option<FrictionFeedForward>,
    /// The nominal model whose base-motion torque is cancelled, if on (derived form).
    pub base_motion: Option<LpvModel>,
    /// The disturbance observer, if on.
    pub observer: Option<Observer>,
}

impl Compensation {
    /// Both parts at the defaults for `params`: `Tc_hat` its Coulomb levels, `v_s_hat`
    /// `DEFAULT_VELOCITY_SCALE`.
    pub fn nominal(params: &GimbalParams) -> Self {
        Compensation {
            friction: Some(FrictionFeedForward {
                coulomb_nm: [params.elevation.coulomb, params.azimuth.coulomb],
                velocity_scale: DEFAULT_VELOCITY_SCALE,
            }),
            base_motion: Some(LpvModel::new(params.clone(), LpvForm::Derived)),
            observer: None,
        }
    }

    /// The compensation `spec` asks for on the gimbal `params` (its nominal model). `field`
    /// names the section in messages (`controller[2].compensation`), `file` the file.
    ///
    /// # Errors
    /// [`crate::Error::Input`] naming the field: `velocity_scale` not in [1e-6, 1] rad/s,
    /// `coulomb_nm` negative, not finite or above 1e3 N m, or every part switched off.
    pub fn resolve(
        spec: &CompensationSpec,
        params: &GimbalParams,
        field: &str,
        file: Option<&Path>,
    ) -> Result<Self> {
        let f = |k: &str| format!("{field}.{k}");
        let mut c = Compensation::nominal(params);
        let vs = crate::check::in_range(
            file,
            &f("velocity_scale"),
            spec.velocity_scale.unwrap_or(DEFAULT_VELOCITY_SCALE),
            1e-6,
            1.0,
        )?;
        let tc = match spec.coulomb_nm {
            Some(p) => p.pair(),
            None => [params.elevation.coulomb, params.azimuth.coulomb],
        };
        for (i, axis) in ["elevation", "azimuth"].iter().enumerate() {
            crate::check::in_range(file, &format!("{} ({axis})", f("coulomb_nm")), tc[i], 0.0, 1e3)?;
        }
        c.friction = spec
            .friction
            .unwrap_or(true)
            .then_some(FrictionFeedForward { coulomb_nm: tc, velocity_scale: vs });
        if let Some(o) = spec.observer_order
            && o != 1
        {
            return Err(crate::Error::input(
                file,
                f("observer_order"),
                format!(
                    "must be 1, got {o}: the observer's filter states take the controller state's two free slots, one \
                     per axis"
                ),
            ));
        }
        if spec.observer_order.is_some() && spec.observer_bandwidth_rad_s.is_none() {
            return Err(crate::Error::input(
                file,
                f("observer_order"),
                "an observer needs its bandwidth: give observer_bandwidth_rad_s (rad/s)",
            ));
        }
        if let Some(wq) = spec.observer_bandwidth_rad_s {
            let wq = crate::check::in_range(file, &f("observer_bandwidth_rad_s"), wq, 1e-3, 1e6)?;
            if spec.base_motion == Some(true) {
                return Err(crate::Error::input(
                    file,
                    f("base_motion"),
                    "the base-motion feed-forward does not go with an observer (the observer estimates the base \
                     torque with the rest, and its states take the slots the feed-forward keeps the previous base \
                     rates in): set base_motion = false or remove observer_bandwidth_rad_s",
                ));
            }
            c.observer = Some(Observer { bandwidth_rad_s: wq, params: params.clone() });
        }
        if !spec.base_motion.unwrap_or(c.observer.is_none()) {
            c.base_motion = None;
        }
        if c.friction.is_none() && c.base_motion.is_none() && c.observer.is_none() {
            return Err(crate::Error::input(
                file,
                field,
                "both parts are off (friction = false, base_motion = false): remove the section instead",
            ));
        }
        Ok(c)
    }

    /// The feed-forward torque at one sample, N m: from the measurement `m` and the previous
    /// sample's base rates `(p, q)` (`None` at the first sample), `ts` the sample period, s.
    /// Where `cos(theta)` is below [`crate::lpv::MIN_COS_THETA`] the azimuth parts are 0 (the
    /// estimates divide by it).
    #[inline]
    pub(crate) fn torque(&self, m: &Measurement, prev_pq: Option<(f64, f64)>, ts: f64) -> Torques {
        let (sp, cp) = m.psi.sin_cos();
        let (w_ax, w_ay) = base_rate_projection_sc(sp, cp, &m.base_omega);
        let r = m.base_omega.z;
        let sc = theta_defined(m.theta);
        let mut u = Torques::default();
        if let Some(f) = &self.friction {
            let theta_dot = m.omega_ey - w_ay;
            u.elevation += f.coulomb_nm[0] * (theta_dot / f.velocity_scale).tanh();
            if let Some((s, c)) = sc {
                let psi_dot = (m.omega_ez - s * w_ax) / c - r;
                u.azimuth += f.coulomb_nm[1] * (psi_dot / f.velocity_scale).tanh();
            }
        }
        if let (Some(model), Some((s, c))) = (&self.base_motion, sc) {
            let w_ax_dot_base = match prev_pq {
                Some((p0, q0)) => ((m.base_omega.x - p0) * cp + (m.base_omega.y - q0) * sp) / ts,
                None => 0.0,
            };
            let pt = SchedulingPoint::new(w_ax, w_ay, m.theta);
            let w = model.base_disturbance_sc(&pt, s, c, r, w_ax_dot_base);
            // G = B in both forms: a torque -w at the motors cancels w at the joints.
            u.elevation -= w[0];
            u.azimuth -= w[1];
        }
        u
    }

    /// A short description for reports.
    pub fn describe(&self) -> String {
        let mut parts = Vec::new();
        if let Some(f) = &self.friction {
            parts.push(format!(
                "friction feed-forward Tc_hat = {} / {} N m, v_s_hat = {} rad/s",
                crate::format::num(f.coulomb_nm[0]),
                crate::format::num(f.coulomb_nm[1]),
                crate::format::num(f.velocity_scale)
            ));
        }
        if self.base_motion.is_some() {
            parts.push("base-motion feed-forward (the model's coupling terms)".to_string());
        }
        if let Some(o) = &self.observer {
            parts.push(format!(
                "disturbance observer (first-order Q filter, w_q = {} rad/s, nominal inertias)",
                crate::format::num(o.bandwidth_rad_s)
            ));
        }
        parts.join(" + ")
    }
}

/// A feedback law with a [`Compensation`]: the law's torque plus the feed-forward at each sample.
/// `output` and `state_derivative` are the law's (see the module documentation).
#[derive(Clone)]
pub struct Compensated {
    inner: Arc<dyn Controller>,
    comp: Compensation,
}

impl std::fmt::Debug for Compensated {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Compensated").field("inner", &self.inner.name()).field("comp", &self.comp).finish()
    }
}

impl Compensated {
    /// `inner` with `comp`.
    pub fn new(inner: Arc<dyn Controller>, comp: Compensation) -> Self {
        Compensated { inner, comp }
    }

    /// The feedback law.
    pub fn feedback(&self) -> &dyn Controller {
        self.inner.as_ref()
    }

    /// The compensation.
    pub fn compensation(&self) -> &Compensation {
        &self.comp
    }
}

/// The slots of the controller state that hold the previous sample's base rates `p`, `q` (free in
/// both provided laws, whose integrators are slots 0 and 2).
const PREV_P: usize = 1;
const PREV_Q: usize = 3;
/// The slots of the observer's filter states (the same free slots: the two parts exclude each
/// other, [`Compensation::resolve`]).
const OBSERVER_EL: usize = 1;
const OBSERVER_AZ: usize = 3;

impl Controller for Compensated {
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn initial_state(&self) -> ControllerState {
        self.inner.initial_state()
    }

    fn output(&self, xc: &ControllerState, m: &Measurement, cmd: &RateCommand) -> Torques {
        self.inner.output(xc, m, cmd)
    }

    fn state_derivative(&self, xc: &ControllerState, m: &Measurement, cmd: &RateCommand) -> ControllerState {
        self.inner.state_derivative(xc, m, cmd)
    }

    fn schedule(&self, m: &Measurement) -> Option<Schedule> {
        self.inner.schedule(m)
    }

    #[inline]
    fn sample(
        &self,
        xc: &ControllerState,
        m: &Measurement,
        cmd: &RateCommand,
        ts: f64,
        limit: &MotorLimit,
    ) -> (Torques, ControllerState) {
        let first = xc.iter().all(|v| *v == 0.0);
        let mut ff = self.comp.torque(m, (!first).then_some((xc[PREV_P], xc[PREV_Q])), ts);
        let x = [xc[OBSERVER_EL], xc[OBSERVER_AZ]];
        if let Some(o) = &self.comp.observer {
            let d = o.estimate(x, m);
            ff.elevation -= d[0];
            ff.azimuth -= d[1];
        }
        // the feedback's torque plus ff, its integrators held against that total
        let (u, mut next) = self.inner.sample_with(xc, m, cmd, ts, limit, &ff);
        if self.comp.base_motion.is_some() {
            next[PREV_P] = m.base_omega.x;
            next[PREV_Q] = m.base_omega.y;
        }
        if let Some(o) = &self.comp.observer {
            let x = o.advance(x, m, &limit.apply(u), ts);
            next[OBSERVER_EL] = x[0];
            next[OBSERVER_AZ] = x[1];
        }
        (u, next)
    }

    fn output_scheduled(
        &self,
        xc: &ControllerState,
        m: &Measurement,
        cmd: &RateCommand,
    ) -> (Torques, Option<Schedule>) {
        self.inner.output_scheduled(xc, m, cmd)
    }

    fn output_scheduled_sc(
        &self,
        xc: &ControllerState,
        m: &Measurement,
        cmd: &RateCommand,
        psi_sc: Option<(f64, f64)>,
    ) -> (Torques, Option<Schedule>) {
        self.inner.output_scheduled_sc(xc, m, cmd, psi_sc)
    }

    fn schedule_sc(&self, m: &Measurement, psi_sc: Option<(f64, f64)>) -> Option<Schedule> {
        self.inner.schedule_sc(m, psi_sc)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{BaseSample, Effects, Gimbal, JointState, frame_rates};
    use nalgebra::{Vector3, Vector4};

    /// The measurement ideal sensors give at joint state `x` on base rate `omega_b`.
    fn ideal(x: &JointState, omega_b: Vector3<f64>) -> Measurement {
        let w = frame_rates(x, &omega_b);
        Measurement {
            omega_ey: w.omega_e.y,
            omega_ez: w.omega_e.z,
            base_omega: omega_b,
            psi: x[0],
            theta: x[1],
        }
    }

    #[test]
    fn joint_rates_come_back_from_the_gyros() {
        // a velocity scale so wide that Tc_hat tanh(v / vs) reads back v / vs
        let comp = Compensation {
            friction: Some(FrictionFeedForward { coulomb_nm: [1.0, 1.0], velocity_scale: 1e6 }),
            base_motion: None,
            observer: None,
        };
        let x = JointState::new(0.3, -0.4, 0.02, -0.05);
        let m = ideal(&x, Vector3::new(0.1, -0.2, 0.05));
        let u = comp.torque(&m, None, 1e-3);
        assert!((u.elevation * 1e6 - x[3]).abs() < 1e-12, "{}", u.elevation * 1e6);
        assert!((u.azimuth * 1e6 - x[2]).abs() < 1e-12, "{}", u.azimuth * 1e6);
    }

    #[test]
    fn base_feed_forward_cancels_the_linearised_base_torque() {
        // On the design model x_dot = A x + B u + G w_base (G = B): B u_ff + G w_base = 0.
        let p = GimbalParams::paper();
        let model = LpvModel::new(p.clone(), LpvForm::Derived);
        let comp = Compensation { friction: None, base_motion: Some(model.clone()), observer: None };
        let ts = 1e-3;
        for &(psi, theta, pq0, pq1, r) in &[
            (0.0, 0.0, (0.0, 0.0), (0.01, 0.02), 0.0),
            (0.3, 0.5, (0.1, -0.2), (0.12, -0.17), 0.3),
            (-1.0, -0.7, (0.5, 0.4), (0.49, 0.41), -0.2),
        ] {
            let omega_b = Vector3::new(pq1.0, pq1.1, r);
            let m = Measurement { omega_ey: 0.0, omega_ez: 0.0, base_omega: omega_b, psi, theta };
            let u = comp.torque(&m, Some(pq0), ts);
            let (sp, cp) = f64::sin_cos(psi);
            let w_ax_dot = ((pq1.0 - pq0.0) * cp + (pq1.1 - pq0.1) * sp) / ts;
            let pt = SchedulingPoint::from_base(psi, theta, &omega_b);
            let w = model.base_disturbance(&pt, r, w_ax_dot).unwrap();
            let (b, g) = (model.b(theta).unwrap(), model.g(theta).unwrap());
            let res = b * nalgebra::Vector2::new(u.elevation, u.azimuth) + g * w;
            let scale = (g * w).norm().max(1e-300);
            assert!(res.norm() <= 4.0 * f64::EPSILON * scale, "residual {res} of {scale}");
        }
    }

    #[test]
    fn base_feed_forward_on_the_nonlinear_plant_holds_the_line_of_sight() {
        // At the operating point of the linearisation (LOS rates zero), Coulomb and cable off, the
        // feed-forward torque leaves the nonlinear plant's LOS accelerations at rounding level:
        // d omega_ey/dt = omega_ay_dot + theta_ddot, d omega_ez/dt from the frame rates.
        let p = GimbalParams::paper();
        let g = Gimbal::new(p.clone(), Effects { coulomb: false, cable: false, ..Effects::all() });
        let comp = Compensation {
            friction: None,
            base_motion: Some(LpvModel::new(p, LpvForm::Derived)),
            observer: None,
        };
        let (psi, theta) = (0.4, 0.3);
        let omega_b = Vector3::new(0.2, -0.1, 0.05);
        let omega_dot = Vector3::new(1.5, -0.8, 0.3);
        let (sp, cp) = f64::sin_cos(psi);
        let (w_ax, w_ay) = base_rate_projection_sc(sp, cp, &omega_b);
        let (st, ct) = f64::sin_cos(theta);
        // LOS rates zero: theta_dot = -omega_ay, omega_az = -tan(theta) omega_ax
        let x = JointState::new(psi, theta, -st / ct * w_ax - omega_b.z, -w_ay);
        let ts = 1e-3;
        // the previous sample's base rate, so that the difference is omega_dot
        let prev = (omega_b.x - omega_dot.x * ts, omega_b.y - omega_dot.y * ts);
        let m = ideal(&x, omega_b);
        assert!(m.omega_ey.abs() < 1e-15 && m.omega_ez.abs() < 1e-15);
        let u = comp.torque(&m, Some(prev), ts);
        let base = BaseSample { omega: omega_b, omega_dot };
        // d omega_ey/dt = omega_ay_dot + theta_ddot; d omega_ez/dt = s omega_ax_dot + c omega_az_dot
        // + theta_dot omega_ex (the frame rates differentiated)
        let los_dot = |u: &Torques| {
            let d = g.derivative(&x, &base, u);
            let (psi_dot, theta_dot) = (x[2], x[3]);
            let w_ax_dot = omega_dot.x * cp + omega_dot.y * sp + psi_dot * w_ay;
            let w_ay_dot = -omega_dot.x * sp + omega_dot.y * cp - psi_dot * w_ax;
            let w_az = omega_b.z + psi_dot;
            let w_ex = ct * w_ax - st * w_az;
            let w_az_dot = omega_dot.z + d[2];
            Vector4::new(w_ay_dot + d[3], st * w_ax_dot + ct * w_az_dot + theta_dot * w_ex, 0.0, 0.0)
        };
        let without = los_dot(&Torques::default());
        let with = los_dot(&u);
        assert!(without.norm() > 0.1, "the base motion disturbs the LOS: {without}");
        assert!(with.norm() < 1e-12 * without.norm().max(1.0), "left {with} of {without}");
    }

    /// The observer on a known first-order plant `J omega' = u + d` (the nominal model, sampled
    /// exactly: ZOH torque, `d` held over the sample) follows `d` through `Q(z) = (1 - a) / (z -
    /// a)`, `a = 1 - w_q Ts`: a constant `d` with the error falling by exactly `a` per sample
    /// (`exp(-w_q t)` to first order), a sinusoid with `Q`'s gain and phase at its frequency, which
    /// at `w_q` is the designed bandwidth (-3 dB, -45 deg, to `w_q Ts`).
    #[test]
    fn observer_converges_with_its_designed_bandwidth() {
        let p = GimbalParams::paper();
        let (wq, ts) = (50.0, 1e-3);
        let o = Observer { bandwidth_rad_s: wq, params: p.clone() };
        let theta: f64 = 0.3;
        let j = o.inertia(Some(theta.sin_cos()));
        assert_eq!(j[0], p.inner.yy);
        assert!((j[1] - p.jbar_az(theta) / theta.cos()).abs() < 1e-15 * j[1]);
        let a = 1.0 - wq * ts;
        // d(t) on each axis, an arbitrary torque u(t) (the estimate must not depend on it)
        let run = |d: &dyn Fn(f64) -> [f64; 2], n: usize| {
            let (mut w, mut x) = ([0.0f64; 2], [0.0f64; 2]);
            let mut out = Vec::with_capacity(n);
            for k in 0..n {
                let t = k as f64 * ts;
                let m = Measurement { omega_ey: w[0], omega_ez: w[1], theta, ..Default::default() };
                let u = Torques { elevation: 0.3 * (7.0 * t).sin(), azimuth: -0.2 * (3.0 * t).cos() };
                out.push((o.estimate(x, &m), d(t)));
                x = o.advance(x, &m, &u, ts);
                let dk = d(t);
                w = [w[0] + ts / j[0] * (u.elevation + dk[0]), w[1] + ts / j[1] * (u.azimuth + dk[1])];
            }
            out
        };
        // constant: e_k = a^k e_0
        let d0 = [0.75, -0.6];
        let r = run(&|_| d0, 400);
        for (k, (dh, _)) in r.iter().enumerate() {
            for i in 0..2 {
                let want = a.powi(k as i32) * (r[0].0[i] - d0[i]);
                assert!(
                    ((dh[i] - d0[i]) - want).abs() < 1e-12,
                    "axis {i}, sample {k}: {} vs {want}",
                    dh[i] - d0[i]
                );
            }
        }
        // 400 samples = 20 / w_q: converged to e^-20 of the step, within a^400 of exp(-w_q t)
        assert!((r[399].0[0] - d0[0]).abs() < 1e-8);
        assert!((a.powi(400) / (-wq * 0.4f64).exp() - 1.0).abs() < 0.6);
        // sinusoid at the bandwidth and at 4 x it: the steady state is |Q| sin(W t + arg Q)
        for big_w in [wq, 4.0 * wq] {
            let q = {
                let z = nalgebra::Complex::new(0.0, big_w * ts).exp();
                nalgebra::Complex::new(1.0 - a, 0.0) / (z - a)
            };
            let amp = [0.4, 0.25];
            let r = run(&|t| [amp[0] * (big_w * t).sin(), amp[1] * (big_w * t).sin()], 2000);
            for (k, (dh, _)) in r.iter().enumerate().skip(1000) {
                let t = k as f64 * ts;
                for i in 0..2 {
                    // Q delays by one sample: d_hat_k responds to d up to k - 1
                    let want = amp[i] * q.norm() * (big_w * t + q.arg()).sin();
                    assert!(
                        (dh[i] - want).abs() < 1e-9,
                        "W = {big_w}, axis {i}, sample {k}: {} vs {want}",
                        dh[i]
                    );
                }
            }
            if big_w == wq {
                // the designed bandwidth: |Q(j w_q)| = 1 / sqrt 2 of the continuous filter, to w_q Ts
                assert!((q.norm() * 2f64.sqrt() - 1.0).abs() < wq * ts, "{}", q.norm());
            } else {
                assert!((q.norm() - 1.0 / 17f64.sqrt()).abs() < 0.05, "{}", q.norm());
            }
        }
    }

    /// The anti-windup holds an integrator against the total torque: a feedback torque inside the
    /// limit whose feed-forward takes the sum beyond it, pushing further out, stops integrating;
    /// the same feedback alone integrates. Below the limit nothing changes, bit for bit.
    #[test]
    fn integrators_are_held_against_the_total_torque() {
        use crate::control::{MotorLimit, Pi};
        let pi = Pi::new("pi", [10.0, 10.0], [5.0, 5.0]).unwrap();
        // Tc_hat = 1.8 N m on elevation, the joint moving forward: the feed-forward adds ~1.8 N m
        let comp = Compensation {
            friction: Some(FrictionFeedForward { coulomb_nm: [1.8, 0.0], velocity_scale: 2e-3 }),
            base_motion: None,
            observer: None,
        };
        let c = Compensated::new(Arc::new(pi.clone()), comp);
        let m = Measurement { omega_ey: 0.05, theta: 0.1, ..Default::default() };
        // cmd above the gyro: e = cmd - gyro = 0.05 > 0 pushes u up; u_fb = kp e = 0.5 N m
        let cmd = RateCommand { omega_ey: 0.1, omega_ez: 0.0 };
        let xc = ControllerState::zeros();
        let limit = MotorLimit { elevation: Some(2.0), azimuth: Some(2.0) };
        let (u_fb, next_fb) = pi.sample(&xc, &m, &cmd, 1e-3, &limit);
        assert!(u_fb.elevation < 2.0 && next_fb[0] > 0.0, "the feedback alone integrates: {u_fb:?}");
        let (u, next) = c.sample(&xc, &m, &cmd, 1e-3, &limit);
        assert!(u.elevation > 2.0, "{u:?}");
        assert_eq!(next[0], xc[0], "held against the total torque");
        let unlimited = MotorLimit::default();
        let (u0, n0) = c.sample(&xc, &m, &cmd, 1e-3, &unlimited);
        assert_eq!((u0.elevation.to_bits(), n0[0].to_bits()), (u.elevation.to_bits(), next_fb[0].to_bits()));
    }

    #[test]
    fn bad_values_are_refused_with_their_field() {
        let p = GimbalParams::paper();
        let at = "controller[3].compensation";
        let e = Compensation::resolve(
            &CompensationSpec { velocity_scale: Some(0.0), ..Default::default() },
            &p,
            at,
            None,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("controller[3].compensation.velocity_scale") && e.contains("must be in"), "{e}");
        let e = Compensation::resolve(
            &CompensationSpec {
                coulomb_nm: Some(super::super::PerAxis::Each([0.5, -1.0])),
                ..Default::default()
            },
            &p,
            at,
            None,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("compensation.coulomb_nm (azimuth)"), "{e}");
        let off = CompensationSpec { friction: Some(false), base_motion: Some(false), ..Default::default() };
        assert!(
            Compensation::resolve(&off, &p, at, None).unwrap_err().to_string().contains("both parts are off")
        );
        let obs = |wq: Option<f64>, order: Option<u32>, base: Option<bool>| {
            let s = CompensationSpec {
                observer_bandwidth_rad_s: wq,
                observer_order: order,
                base_motion: base,
                ..Default::default()
            };
            Compensation::resolve(&s, &p, at, None)
        };
        let e = obs(Some(100.0), Some(2), None).unwrap_err().to_string();
        assert!(e.contains("compensation.observer_order") && e.contains("must be 1"), "{e}");
        let e = obs(None, Some(1), None).unwrap_err().to_string();
        assert!(e.contains("observer_bandwidth_rad_s"), "{e}");
        let e = obs(Some(-1.0), None, None).unwrap_err().to_string();
        assert!(e.contains("compensation.observer_bandwidth_rad_s") && e.contains("must be in"), "{e}");
        let e = obs(Some(100.0), None, Some(true)).unwrap_err().to_string();
        assert!(e.contains("compensation.base_motion") && e.contains("observer"), "{e}");
        // with an observer the base-motion feed-forward is off unless asked for
        let c = obs(Some(100.0), Some(1), None).unwrap();
        assert!(c.base_motion.is_none() && c.friction.is_some() && c.observer.is_some());
        let d = Compensation::resolve(&CompensationSpec::default(), &p, at, None).unwrap();
        assert_eq!(d, Compensation::nominal(&p));
        assert!((d.friction.unwrap().slope(0, 0.0) - 375.0).abs() < 1e-9);
    }
}
