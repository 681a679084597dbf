//! Line-of-sight rate controllers for the two-axis gimbal, and the hardware around them (rate
//! gyros, base gyro, encoders, motor torque limits).
//!
//! A controller is a continuous-time system with a fixed-size internal state `xc` (four numbers,
//! so that the closed loop stays allocation-free):
//!
//! ```text
//! u      = output(xc, m, cmd)             motor torques, N m
//! xc_dot = state_derivative(xc, m, cmd)   internal states, e.g. integrals of the rate error
//! ```
//!
//! where `m` is what the sensors report ([`Measurement`]) and `cmd` the commanded line-of-sight
//! rates ([`RateCommand`]). Two controllers are provided: the paper's PI compensator ([`Pi`],
//! eq 55, and a retuned `Pi::matched`) and the gain-scheduled state feedback u = K(p) x of the
//! finite-time-boundedness design ([`ScheduledStateFeedback`], eq 46).
//!
//! Sampled-data operation (`sampled_update`): the controller is evaluated at the sample instants
//! t_k = k Ts only, its output held constant over [t_k, t_k + Ts) (zero-order hold) and its state
//! advanced by one forward-Euler step, `xc[k+1] = xc[k] + Ts f(xc[k], m_k, cmd_k)`. Both provided
//! controllers' states are pure integrators of the sampled error, whose input is constant over the
//! period, so forward Euler *is* the exact integration of the held error: there is no separate
//! "exact" variant to choose.
//!
//! SI units throughout: rad, rad/s, N m.

mod command;
pub mod compensation;
mod hardware;
mod pi;
mod spec;
mod state_feedback;

pub use crate::lpv::Scheduling;
pub use command::{Channel, CommandProfile, RateProfile};
pub use hardware::{Encoders, GyroModel, Hardware, MotorLimit, NoiseSource, PayloadGyros, integrates};
pub use pi::{PAPER_KP, PAPER_ZERO, Pi};
pub use spec::{Against, BuiltController, PlantPolicy};
pub use spec::{ControllerKind, ControllerSpec, KINDS};
pub(crate) use spec::{DesignUse, Law, PerAxis};
pub use spec::{KEYS, KindDef};
pub use state_feedback::{Gain, Schedule, ScheduledStateFeedback};

use crate::model::Torques;
use nalgebra::{SVector, Vector3};
use serde::{Deserialize, Serialize};

/// The internal state of a controller. Controllers that need fewer than four states leave the
/// others at zero.
pub(crate) type ControllerState = SVector<f64, 4>;

/// What the sensors report at one instant (after gyro drift, noise, bandwidth and encoder
/// quantisation), SI units.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Measurement {
    /// Payload (inner gimbal) rate gyro about y_E: the measured pitch line-of-sight rate
    /// omega_ey, rad/s.
    pub omega_ey: f64,
    /// Payload rate gyro about z_E: the measured yaw line-of-sight rate omega_ez, rad/s.
    pub omega_ez: f64,
    /// Base rate gyro: omega_B = (p, q, r) in base coordinates, rad/s.
    pub base_omega: Vector3<f64>,
    /// Azimuth encoder: psi, rad.
    pub psi: f64,
    /// Elevation encoder: theta, rad.
    pub theta: f64,
}

/// The commanded line-of-sight rates, rad/s.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RateCommand {
    /// Commanded pitch rate omega_ey, rad/s.
    pub omega_ey: f64,
    /// Commanded yaw rate omega_ez, rad/s.
    pub omega_ez: f64,
}

/// A continuous-time line-of-sight rate controller with a fixed-size internal state.
///
/// Implementations must be pure functions of their arguments (no interior state), so the closed
/// loop can evaluate them at Runge-Kutta sub-steps and a controller can be shared between runs
/// and threads.
pub trait Controller: Send + Sync {
    /// A short name for reports and file names, e.g. `pi`, `ftb`.
    fn name(&self) -> &str;

    /// The internal state at t = 0 (zero unless a controller says otherwise).
    fn initial_state(&self) -> ControllerState {
        ControllerState::zeros()
    }

    /// The motor torques commanded for the given internal state, measurement and command, N m
    /// (before any motor torque limit).
    fn output(&self, xc: &ControllerState, m: &Measurement, cmd: &RateCommand) -> Torques;

    /// The derivative of the internal state.
    fn state_derivative(&self, xc: &ControllerState, m: &Measurement, cmd: &RateCommand) -> ControllerState;

    /// For a gain-scheduled controller: the scheduling point the measurement gives and whether it
    /// had to be clamped to the design box. `None` for controllers without scheduling.
    fn schedule(&self, m: &Measurement) -> Option<Schedule> {
        let _ = m;
        None
    }

    /// One sample period of the sampled-data controller (see `sampled_update`): the output at the
    /// sample instant (before the torque limit) and the internal state at the next one. The
    /// default is the output and one forward-Euler step of [`Controller::state_derivative`],
    /// without anti-windup; the provided controllers override it with conditional integration
    /// against `limit` (`MotorLimit::hold_integrators`), and a controller that runs in another
    /// arithmetic (the f32 law of [`crate::export`]) with its own.
    #[inline]
    fn sample(
        &self,
        xc: &ControllerState,
        m: &Measurement,
        cmd: &RateCommand,
        ts: f64,
        limit: &MotorLimit,
    ) -> (Torques, ControllerState) {
        let _ = limit;
        let u = self.output(xc, m, cmd);
        let next = xc + self.state_derivative(xc, m, cmd) * ts;
        (u, next)
    }

    /// [`Controller::sample`] with `offset` (N m, a feed-forward of [`compensation`]) added to the
    /// torque *before* the anti-windup decides: the integrators are held against the total torque
    /// the motors get, feedback plus feed-forward. Returns the total torque (before the limit).
    /// The default adds `offset` after [`Controller::sample`] (a law without anti-windup of its
    /// own); the provided laws override it.
    #[inline]
    fn sample_with(
        &self,
        xc: &ControllerState,
        m: &Measurement,
        cmd: &RateCommand,
        ts: f64,
        limit: &MotorLimit,
        offset: &Torques,
    ) -> (Torques, ControllerState) {
        let (u, next) = self.sample(xc, m, cmd, ts, limit);
        (Torques { elevation: u.elevation + offset.elevation, azimuth: u.azimuth + offset.azimuth }, next)
    }

    /// [`Controller::output`] and [`Controller::schedule`] together: what the closed loop calls
    /// at a step boundary, so that a scheduled controller finds its point once.
    #[inline]
    fn output_scheduled(
        &self,
        xc: &ControllerState,
        m: &Measurement,
        cmd: &RateCommand,
    ) -> (Torques, Option<Schedule>) {
        (self.output(xc, m, cmd), self.schedule(m))
    }

    /// [`Controller::output_scheduled`] given `psi_sc = Some(m.psi.sin_cos())` when the caller has
    /// them: the closed loop has them from the plant's own trigonometry when the azimuth encoder
    /// reads psi exactly, and a scheduled controller then projects the base rate (eqs 53-54)
    /// without a sin/cos of its own. The same bits as `output_scheduled`; the default ignores
    /// `psi_sc`.
    #[inline]
    fn output_scheduled_sc(
        &self,
        xc: &ControllerState,
        m: &Measurement,
        cmd: &RateCommand,
        psi_sc: Option<(f64, f64)>,
    ) -> (Torques, Option<Schedule>) {
        let _ = psi_sc;
        self.output_scheduled(xc, m, cmd)
    }

    /// [`Controller::schedule`] given `psi_sc = Some(m.psi.sin_cos())` (see [`Controller::output_scheduled_sc`]).
    #[inline]
    fn schedule_sc(&self, m: &Measurement, psi_sc: Option<(f64, f64)>) -> Option<Schedule> {
        let _ = psi_sc;
        self.schedule(m)
    }
}

/// One sample period of a sampled-data controller: the output at the sample instant (before the
/// torque limit; the motor then saturates it and holds it over the period) and the internal state
/// at the next sample instant, by forward Euler (exact for integrators of a held input; see the
/// module documentation), with conditional integration against `limit` (anti-windup, see
/// `MotorLimit::hold_integrators`; no limit, no change).
#[inline]
pub(crate) fn sampled_update(
    c: &dyn Controller,
    xc: &ControllerState,
    m: &Measurement,
    cmd: &RateCommand,
    ts: f64,
    limit: &MotorLimit,
) -> (Torques, ControllerState) {
    c.sample(xc, m, cmd, ts, limit)
}

/// How the controller is run in a closed loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "mode", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Sampling {
    /// Continuous time: the controller's state is integrated with the plant.
    #[default]
    Continuous,
    /// Sampled data at `rate_hz` with zero-order hold of the torque.
    Sampled {
        /// Sample rate, Hz.
        rate_hz: f64,
    },
}
