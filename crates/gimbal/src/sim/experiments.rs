//! The built-in closed-loop experiments: the paper's sec. 4.
//!
//! `paper-pitch` and `paper-yaw`: the paper's gimbal (Table 1) with viscous + Coulomb (smooth,
//! tanh with 1e-3 rad/s) + cable restraint on, on a base turning at p = q = r = 3 sin(6 pi t) deg/s
//! (the paper prints "3 sin(6 pi)"; read as 3 deg/s at 3 Hz), with payload gyros drifting 15 deg/h,
//! over T = 13 s. The command is one period of a trapezoidal wave of peak 6 deg/s (the paper's
//! Fig. 3 is not reproduced in the text; its shape is chosen here): ramp 0 -> 6 deg/s in 1 s, hold
//! 4 s, ramp to -6 deg/s in 2 s, hold 4 s, ramp to 0 in 1 s, rest 1 s. Its angle rises to 30 deg at
//! t = 6 s and returns to 0 at t = 12 s. It drives the pitch channel with yaw commanded to zero
//! (`paper-pitch`), or the reverse (`paper-yaw`). Initial state: at rest at psi = 0, theta = 0, the
//! design elevation of `FtbDesign::paper_box`. RK4 step 2e-4 s (65,000 steps; every reported metric
//! within 1e-4 relative of a 1e-5 s step: docs/performance.md), a row every 5 steps (1 ms).
//! Continuous-time controller, ideal base gyro and encoders, no torque limit; runs are measured
//! against the paper's design ([`FtbDesign::paper_eq48`]).

use super::closed_loop::Experiment;
use super::{BaseMotion, Scenario, Signal, Sine, Timing, TorqueProfile};
use crate::control::{Channel, CommandProfile, Hardware, RateProfile, Sampling};
use crate::error::{Error, Result};
use crate::model::{Effects, Gimbal, GimbalParams, JointState};
use crate::synthesis::FtbDesign;

/// The names of the built-in experiments.
pub const BUILTIN_EXPERIMENTS: [&str; 2] = ["paper-pitch", "paper-yaw"];

/// The built-in experiments' RK4 step, s: the largest step of the convergence study that keeps
/// every reported metric of `gimbal reproduce` within 1e-4 relative of a 1e-5 s step
/// (docs/performance.md, "Step size").
pub const PAPER_DT: f64 = 2.0e-4;

/// Peak of the paper's trapezoidal rate command, rad/s (6 deg/s).
pub(crate) const PAPER_COMMAND_PEAK: f64 = 6f64.to_radians();

/// The paper's base disturbance: p = q = r = 3 sin(6 pi t) deg/s.
pub(crate) fn paper_base_motion() -> BaseMotion {
    let s = || Signal::sines(vec![Sine { amplitude: 3f64.to_radians(), frequency_hz: 3.0, phase: 0.0 }]);
    BaseMotion { p: s(), q: s(), r: s() }
}

/// The trapezoidal command of the paper's experiments on one channel (see the module
/// documentation).
pub(crate) fn paper_command(channel: Channel) -> CommandProfile {
    let field = format!("command.{}", channel.as_str());
    let wave = RateProfile::trapezoid_wave(&field, PAPER_COMMAND_PEAK, 1.0, 4.0, 0.0).expect("valid");
    CommandProfile::on(channel, wave)
}

/// The paper's experiment with the command on `channel` (see the module documentation).
pub fn paper_experiment(channel: Channel) -> Experiment {
    let theta0 = FtbDesign::paper_box().theta.min;
    Experiment {
        scenario: Scenario {
            name: format!("paper-{}", channel.as_str()),
            timing: Timing::new(13.0, PAPER_DT, 5).expect("valid"),
            gimbal: Gimbal::new(GimbalParams::paper(), Effects::all()),
            initial: JointState::new(0.0, theta0, 0.0, 0.0),
            base: paper_base_motion(),
            torque: TorqueProfile::zero(),
        },
        command: paper_command(channel),
        hardware: Hardware::paper(),
        sampling: Sampling::Continuous,
        computation_delay_samples: 0,
        certificate: Some(FtbDesign::paper_eq48()),
    }
}

/// A built-in experiment by name (one of [`BUILTIN_EXPERIMENTS`]).
pub fn builtin_experiment(name: &str) -> Result<Experiment> {
    match name {
        "paper-pitch" => Ok(paper_experiment(Channel::Pitch)),
        "paper-yaw" => Ok(paper_experiment(Channel::Yaw)),
        _ => Err(Error::input(
            None,
            "scenario",
            format!(
                "`{name}` is neither a file nor a built-in experiment ({})",
                BUILTIN_EXPERIMENTS.join(", ")
            ),
        )),
    }
}
