//! Closed-loop simulation: the full nonlinear gimbal ([`crate::model`]) under a line-of-sight rate
//! controller ([`crate::control::Controller`]) with its sensors and motors
//! ([`crate::control::Hardware`]), tracking a rate command on a moving base.
//!
//! State integrated by RK4 (15 numbers, [`ClosedLoopState`]):
//!
//! ```text
//! [0..4)   plant joint state [psi, theta, psi_dot, theta_dot]
//! [4..8)   controller state xc (continuous-time controllers; held between samples otherwise)
//! [8..10)  payload gyro filter states (pitch, yaw), used when the gyros have a bandwidth
//! [10..13) base gyro filter states (p, q, r)
//! [13..15) int(omega_ey - cmd_ey), int(omega_ez - cmd_ez) of the TRUE rates: the integrator part
//!          of the true tracking state x used for x'Rx and the disturbance residual
//! ```
//!
//! Base motion and command are evaluated at the RK4 sub-step times (t, t + dt/2, t + dt), each
//! once (the base motion and extra torque by the open loop's grid phasors, see
//! [`crate::sim::simulate`]), and the joint angles' sines and cosines once per stage. The evaluation at a
//! grid instant (sensors, controller, derivative) serves the controller update, the metering and
//! the next step's first RK4 stage. Sensor noise is drawn once per step (or per sample) and held.
//! The step does not allocate, with either weight rule
//! (`crates/gimbal/tests/sim/closed_loop_no_alloc.rs` counts).
//!
//! Sampled-data runs ([`Sampling::Sampled`]): the sample period `Ts = 1/rate` is split into
//! `n = ceil(Ts/dt)` RK4 steps of `Ts/n` (so the effective step is at most the scenario's dt); at
//! each sample instant the sensors are read, the controller produces the torque that is held for
//! the period, and its state advances by forward Euler (`control::sampled_update`) with
//! the sample period `Ts = 1/rate` itself (the constant an exported controller carries, see
//! [`crate::export`]); with a motor torque limit, the integrators are held by conditional
//! integration while their axis saturates (`MotorLimit::hold_integrators`, the exported code's
//! anti-windup). [`run_experiment_observed`] reports every sample instant (what the controller
//! read and commanded): the golden vectors of an export. With
//! [`Experiment::computation_delay_samples`] `= d` the torque computed at sample `k` is applied
//! from sample `k + d` on (zero before), the timing of an embedded controller that computes during
//! the period; `metrics::frequency` analyses the same loop with `Options::delay_samples = d`.
//!
//! Recorded and measured signals (every integration step feeds the metrics; every
//! `output_every`-th step is written): the open-loop columns, then
//!
//! * `e_y = cmd_ey - omega_ey`, `e_z = cmd_ez - omega_ez`: the tracking errors of the TRUE line-of-
//!   sight rates (what the payload actually does), rad/s. They differ from the error the
//!   controller sees by the gyro errors (15 deg/h = 7.3e-5 rad/s of drift in the paper);
//! * `cmd_y`, `cmd_z`: the commands, rad/s;
//! * `u_el`, `u_az`: the motor torques applied (after the torque limit), N m;
//! * `xRx`: x'Rx of the true tracking state
//!   `x = [int(omega_ey - cmd_ey), omega_ey - cmd_ey, int(omega_ez - cmd_ez), omega_ez - cmd_ez]`
//!   (R of the certificate, the identity without one).

use super::trajectory::write_columns_csv;
use super::{GridInputs, RATE_LIMIT, Scenario, Timing, Trajectory, describe_state, state_in_range};
use crate::control::{
    CommandProfile, Controller, ControllerState, Hardware, Measurement, NoiseSource, RateCommand, Sampling,
    Schedule, sampled_update,
};
use crate::error::{Error, Result};
use crate::metrics::Metrics;
use crate::model::{
    BaseSample, FrameRates, JointLosses, JointState, JointTrig, PSI, PSI_DOT, THETA, THETA_DOT, Torques,
    frame_rates, frame_rates_with,
};
use crate::synthesis::FtbDesign;
use nalgebra::SVector;
use std::io::Write;
use std::path::Path;

mod meter;

use meter::{Meter, Sample};

/// The integrated state of a closed-loop run (see the module documentation for the layout).
pub(crate) type ClosedLoopState = SVector<f64, 15>;

const XC: usize = 4;
const GYRO_F: usize = 8;
const BASE_F: usize = 10;
const ERR_INT: usize = 13;

/// A controller state larger than this (rad, for integrals of rate errors) is a diverging run.
pub(crate) const CONTROLLER_STATE_LIMIT: f64 = 1.0e6;

/// The closed-loop CSV columns: the open-loop ones, then the closed-loop signals.
pub const CLOSED_LOOP_COLUMNS: [&str; 18] = [
    "t",
    "psi",
    "theta",
    "psi_dot",
    "theta_dot",
    "w_ex",
    "w_ey",
    "w_ez",
    "w_ax",
    "w_ay",
    "w_az",
    "e_y",
    "e_z",
    "cmd_y",
    "cmd_z",
    "u_el",
    "u_az",
    "xRx",
];

/// A closed-loop experiment: an open-loop scenario (gimbal, effects, initial state, base motion,
/// time grid; its `torque` acts as an extra disturbance torque at the motors) plus the command,
/// the hardware, the sampling and, optionally, the certificate to check against.
#[derive(Debug, Clone, PartialEq)]
pub struct Experiment {
    /// The plant, base motion and time grid.
    pub scenario: Scenario,
    /// The commanded line-of-sight rates.
    pub command: CommandProfile,
    /// Sensors and motors.
    pub hardware: Hardware,
    /// Continuous-time or sampled-data controller.
    pub sampling: Sampling,
    /// Whole samples of computation delay of a sampled-data controller (0: its torque is applied
    /// at the sample instant it reads the sensors). At most `crate::limits::MAX_DELAY_SAMPLES`; must be 0 for a
    /// continuous-time controller.
    pub computation_delay_samples: u32,
    /// The FTB design whose claim `(c1, c2, T, R, d)` the run is measured against (x'Rx, the
    /// disturbance energy on its design model and box): the design the run's controller comes from.
    pub certificate: Option<FtbDesign>,
}

/// A closed-loop trajectory: the open-loop columns plus the closed-loop signals (see the module
/// documentation and [`CLOSED_LOOP_COLUMNS`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ClosedLoopTrajectory {
    /// The open-loop columns.
    pub plant: Trajectory,
    /// Pitch error cmd_ey - omega_ey (true rate), rad/s.
    pub e_y: Vec<f64>,
    /// Yaw error cmd_ez - omega_ez, rad/s.
    pub e_z: Vec<f64>,
    /// Commanded omega_ey, rad/s.
    pub cmd_y: Vec<f64>,
    /// Commanded omega_ez, rad/s.
    pub cmd_z: Vec<f64>,
    /// Elevation motor torque applied, N m.
    pub u_el: Vec<f64>,
    /// Azimuth motor torque applied, N m.
    pub u_az: Vec<f64>,
    /// x'Rx of the true tracking state.
    pub xrx: Vec<f64>,
}

impl ClosedLoopTrajectory {
    fn with_capacity(rows: usize) -> Self {
        let v = || Vec::with_capacity(rows);
        ClosedLoopTrajectory {
            plant: Trajectory::with_capacity(rows),
            e_y: v(),
            e_z: v(),
            cmd_y: v(),
            cmd_z: v(),
            u_el: v(),
            u_az: v(),
            xrx: v(),
        }
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.plant.len()
    }

    /// True if there are no rows.
    pub fn is_empty(&self) -> bool {
        self.plant.is_empty()
    }

    /// The columns in [`CLOSED_LOOP_COLUMNS`] order.
    pub fn columns(&self) -> [&[f64]; 18] {
        let p = self.plant.columns();
        [
            p[0],
            p[1],
            p[2],
            p[3],
            p[4],
            p[5],
            p[6],
            p[7],
            p[8],
            p[9],
            p[10],
            &self.e_y,
            &self.e_z,
            &self.cmd_y,
            &self.cmd_z,
            &self.u_el,
            &self.u_az,
            &self.xrx,
        ]
    }

    /// The column named `name` (one of [`CLOSED_LOOP_COLUMNS`]).
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        CLOSED_LOOP_COLUMNS.iter().position(|c| *c == name).map(|i| self.columns()[i])
    }

    /// Writes the CSV (header, then one line per row) to `w`, numbers in the open-loop CSV's format.
    pub fn write_csv_to(&self, w: &mut dyn Write) -> std::io::Result<()> {
        write_columns_csv(w, &CLOSED_LOOP_COLUMNS, &self.columns())
    }

    /// Writes the CSV to `path` atomically.
    pub fn write_csv(&self, path: &Path) -> Result<()> {
        crate::io::write_atomic_with(path, |w| self.write_csv_to(w))
    }
}

/// The result of [`run_experiment`].
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedLoopRun {
    /// The experiment's (scenario's) name.
    pub experiment: String,
    /// The controller's name.
    pub controller: String,
    /// The integration step actually used, s (smaller than the scenario's in sampled-data runs
    /// whose sample period it does not divide).
    pub dt: f64,
    /// The recorded rows.
    pub trajectory: ClosedLoopTrajectory,
    /// Everything measured over the run.
    pub metrics: Metrics,
}

/// Standard-normal samples for every noisy channel, held over one step or sample.
#[derive(Debug, Clone, Copy, Default)]
struct NoiseSample {
    payload: [f64; 2],
    base: [f64; 3],
}

struct Noise {
    sources: Option<[NoiseSource; 5]>,
}

impl Noise {
    fn new(h: &Hardware) -> Self {
        let sources =
            h.has_noise().then(|| std::array::from_fn(|i| NoiseSource::new(h.noise_seed, i as u64)));
        Noise { sources }
    }

    fn draw(&mut self) -> NoiseSample {
        match &mut self.sources {
            None => NoiseSample::default(),
            Some(s) => NoiseSample {
                payload: [s[0].standard_normal(), s[1].standard_normal()],
                base: [s[2].standard_normal(), s[3].standard_normal(), s[4].standard_normal()],
            },
        }
    }
}

/// The time-dependent inputs at one instant: base motion, command and its rate, and the
/// scenario's extra disturbance torque. A step needs them at t + dt/2 (RK4 stages 2 and 3) and at
/// the next grid time (stage 4, then the sensors, the metering and the next step's stage 1). The
/// base motion and the torque come from the open loop's grid phasors ([`GridInputs`]: no sin/cos
/// per step), the piecewise-linear command from its profile.
#[derive(Debug, Clone, Copy)]
struct Inputs {
    t: f64,
    base: BaseSample,
    cmd: RateCommand,
    cmd_dot: RateCommand,
    torque: Torques,
}

impl Inputs {
    #[inline]
    fn at(exp: &Experiment, grid: super::Inputs, t: f64) -> Self {
        let (cmd, cmd_dot) = exp.command.at(t);
        Inputs { t, base: grid.base, cmd, cmd_dot, torque: grid.torques }
    }
}

/// What one evaluation of the closed loop at a grid instant computed: shared by the controller
/// update, the metering and the first RK4 stage of the next step.
struct Point {
    trig: JointTrig,
    w: FrameRates,
    /// The plant's accelerations and losses under the applied torque.
    acc: ([f64; 2], JointLosses),
    /// The full state derivative (RK4's k1 of the step that starts here).
    dx: ClosedLoopState,
}

/// Everything the stepping loop needs, borrowed.
struct Loop<'a> {
    exp: &'a Experiment,
    c: &'a dyn Controller,
    sampled: bool,
    dt_noise: f64,
}

#[inline]
fn plant_of(x: &ClosedLoopState) -> JointState {
    x.fixed_rows::<4>(0).into_owned()
}

/// The plant's sine and cosine of psi when the encoder reads psi exactly (the same bits a
/// controller's own `m.psi.sin_cos()` would give), for [`Controller::output_scheduled_sc`].
#[inline]
fn psi_trig(m: &Measurement, plant: &JointState, trig: &JointTrig) -> Option<(f64, f64)> {
    (m.psi.to_bits() == plant[PSI].to_bits()).then_some((trig.sin_psi, trig.cos_psi))
}

#[inline]
fn xc_of(x: &ClosedLoopState) -> ControllerState {
    x.fixed_rows::<4>(XC).into_owned()
}

impl Loop<'_> {
    /// What the sensors report at state `x` (plant part `plant`, frame rates `w`) with base sample
    /// `base` and noise `n`.
    #[inline]
    fn measure(
        &self,
        x: &ClosedLoopState,
        plant: &JointState,
        w: &FrameRates,
        base: &BaseSample,
        n: &NoiseSample,
    ) -> Measurement {
        let h = &self.exp.hardware;
        let g = &h.payload_gyros;
        let bg = &h.base_gyro;
        let dtn = self.dt_noise;
        Measurement {
            omega_ey: g.pitch.output(x[GYRO_F], w.omega_e.y, n.payload[0], dtn),
            omega_ez: g.yaw.output(x[GYRO_F + 1], w.omega_e.z, n.payload[1], dtn),
            base_omega: nalgebra::Vector3::new(
                bg.output(x[BASE_F], base.omega.x, n.base[0], dtn),
                bg.output(x[BASE_F + 1], base.omega.y, n.base[1], dtn),
                bg.output(x[BASE_F + 2], base.omega.z, n.base[2], dtn),
            ),
            psi: h.encoders.read(plant[PSI]),
            theta: h.encoders.read(plant[THETA]),
        }
    }

    /// The total torque at the joints from the motors (`u`, after the limit) and the scenario's
    /// extra disturbance torque `d`.
    #[inline]
    fn joint_torque(u: &Torques, d: &Torques) -> Torques {
        Torques { elevation: u.elevation + d.elevation, azimuth: u.azimuth + d.azimuth }
    }

    /// The rest of the state derivative once the motor torque `u` is known; `dx` holds the
    /// controller's part already. Returns the accelerations and losses too.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn plant_derivative(
        &self,
        mut dx: ClosedLoopState,
        inp: &Inputs,
        x: &ClosedLoopState,
        plant: &JointState,
        trig: &JointTrig,
        w: &FrameRates,
        u: &Torques,
    ) -> (ClosedLoopState, ([f64; 2], JointLosses)) {
        let h = &self.exp.hardware;
        let acc = self.exp.scenario.gimbal.accelerations_with(
            plant,
            trig,
            &inp.base,
            &Self::joint_torque(u, &inp.torque),
        );
        let [psi_dd, theta_dd] = acc.0;
        dx[PSI] = plant[PSI_DOT];
        dx[THETA] = plant[THETA_DOT];
        dx[PSI_DOT] = psi_dd;
        dx[THETA_DOT] = theta_dd;
        let g = &h.payload_gyros;
        dx[GYRO_F] = g.pitch.filter_derivative(x[GYRO_F], w.omega_e.y);
        dx[GYRO_F + 1] = g.yaw.filter_derivative(x[GYRO_F + 1], w.omega_e.z);
        for i in 0..3 {
            dx[BASE_F + i] = h.base_gyro.filter_derivative(x[BASE_F + i], inp.base.omega[i]);
        }
        dx[ERR_INT] = w.omega_e.y - inp.cmd.omega_ey;
        dx[ERR_INT + 1] = w.omega_e.z - inp.cmd.omega_ez;
        (dx, acc)
    }

    /// The state derivative at an RK4 stage with inputs `inp`. `held` is the motor torque in
    /// sampled-data runs. The joint angles' sines and cosines are computed once, here.
    #[inline]
    fn derivative(
        &self,
        inp: &Inputs,
        x: &ClosedLoopState,
        n: &NoiseSample,
        held: &Torques,
    ) -> ClosedLoopState {
        let plant = plant_of(x);
        let trig = JointTrig::of(&plant);
        let w = frame_rates_with(&plant, &trig, &inp.base.omega);
        let mut dx = ClosedLoopState::zeros();
        let u = if self.sampled {
            *held
        } else {
            let m = self.measure(x, &plant, &w, &inp.base, n);
            let xc = xc_of(x);
            dx.fixed_rows_mut::<4>(XC).copy_from(&self.c.state_derivative(&xc, &m, &inp.cmd));
            let (u, _) = self.c.output_scheduled_sc(&xc, &m, &inp.cmd, psi_trig(&m, &plant, &trig));
            self.exp.hardware.motor_limit.apply(u)
        };
        self.plant_derivative(dx, inp, x, &plant, &trig, &w, &u).0
    }

    /// One RK4 step from `x` at the grid time of `k1` (its derivative there), with the inputs at
    /// the midpoint and the end.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn rk4(
        &self,
        x: &ClosedLoopState,
        dt: f64,
        k1: &ClosedLoopState,
        mid: &Inputs,
        end: &Inputs,
        n: &NoiseSample,
        held: &Torques,
    ) -> ClosedLoopState {
        let h2 = 0.5 * dt;
        let k2 = self.derivative(mid, &(x + k1 * h2), n, held);
        let k3 = self.derivative(mid, &(x + k2 * h2), n, held);
        let k4 = self.derivative(end, &(x + k3 * dt), n, held);
        x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0)
    }
}

fn record(tr: &mut ClosedLoopTrajectory, t: f64, x: &ClosedLoopState, w: &FrameRates, s: &Sample) {
    tr.plant.push_rates(t, &plant_of(x), w);
    tr.e_y.push(s.e[0]);
    tr.e_z.push(s.e[1]);
    tr.cmd_y.push(s.cmd.omega_ey);
    tr.cmd_z.push(s.cmd.omega_ez);
    tr.u_el.push(s.u.elevation);
    tr.u_az.push(s.u.azimuth);
    tr.xrx.push(s.xrx);
}

fn in_range(x: &ClosedLoopState) -> bool {
    state_in_range(&plant_of(x))
        && x.iter().skip(XC).all(|v| v.is_finite() && v.abs() <= CONTROLLER_STATE_LIMIT.max(RATE_LIMIT))
}

fn diverged(
    exp: &Experiment,
    c: &dyn Controller,
    t0: f64,
    x0: &ClosedLoopState,
    t1: f64,
    x1: &ClosedLoopState,
) -> Error {
    let rest = |x: &ClosedLoopState| {
        format!(
            "controller state [{:.6e}, {:.6e}, {:.6e}, {:.6e}], gyro filters [{:.6e}, {:.6e}]",
            x[XC],
            x[XC + 1],
            x[XC + 2],
            x[XC + 3],
            x[GYRO_F],
            x[GYRO_F + 1]
        )
    };
    Error::Numerical(format!(
        "closed-loop run of `{}` with controller `{}` left the physical range at t = {t1} s: {}, {}. Last \
         state in range, at t = {t0} s: {}, {}. The loop is unstable (controller gains, sample rate, torque \
         limit) or the step is too large for it (dt = {} s)",
        exp.scenario.name,
        c.name(),
        describe_state(&plant_of(x1)),
        rest(x1),
        describe_state(&plant_of(x0)),
        rest(x0),
        exp.scenario.timing.dt()
    ))
}

impl Experiment {
    /// The checks that involve more than one part: the scenario's own, the hardware's, the sample
    /// rate, and gyro filters that fixed-step RK4 can integrate at the step.
    pub fn check(&self) -> Result<()> {
        self.scenario.check()?;
        self.hardware.validate()?;
        let dt = self.effective_timing()?.dt();
        let gyros = [
            ("sensors.payload_gyros.pitch.bandwidth_hz", &self.hardware.payload_gyros.pitch),
            ("sensors.payload_gyros.yaw.bandwidth_hz", &self.hardware.payload_gyros.yaw),
            ("sensors.base_gyro.bandwidth_hz", &self.hardware.base_gyro),
        ];
        for (field, g) in gyros {
            if let Some(tau) = g.tau()
                && dt / tau > super::MAX_STIFFNESS_DT
            {
                return Err(Error::input(
                    None,
                    field,
                    format!(
                        "a bandwidth of {} Hz (time constant {tau:.3e} s) is too fast for RK4 at dt = {} s: use \
                         dt <= {:.3e} s or a lower bandwidth",
                        crate::float::fmt_f64(g.bandwidth_hz.unwrap_or_default()),
                        crate::float::fmt_f64(dt),
                        super::MAX_STIFFNESS_DT * tau
                    ),
                ));
            }
        }
        let d = self.computation_delay_samples;
        if d > crate::limits::MAX_DELAY_SAMPLES {
            return Err(Error::input(
                None,
                "controller.computation_delay_samples",
                format!("must be at most {}, got {d}", crate::limits::MAX_DELAY_SAMPLES),
            ));
        }
        if d > 0 && matches!(self.sampling, Sampling::Continuous) {
            return Err(Error::input(
                None,
                "controller.computation_delay_samples",
                format!("{d} samples of delay need a sampled controller (a sample rate)"),
            ));
        }
        if let Some(c) = &self.certificate {
            c.polytope.bounds.validate()?;
            for (f, v) in [("certificate.c1", c.c1), ("certificate.c2", c.c2), ("certificate.d", c.d)] {
                crate::check::non_negative(None, f, v)?;
            }
        }
        Ok(())
    }

    /// The time grid actually integrated: the scenario's, or for a sampled-data run the largest
    /// step not above the scenario's dt that divides the sample period, with a row every
    /// `output_every x dt` s still (to the nearest step).
    pub(crate) fn effective_timing(&self) -> Result<Timing> {
        let t = self.scenario.timing;
        match self.sampling {
            Sampling::Continuous => Ok(t),
            Sampling::Sampled { rate_hz } => {
                let rate = crate::check::positive(None, "controller.sample_rate_hz", rate_hz)?;
                let ts = 1.0 / rate;
                if ts > t.duration() {
                    return Err(Error::input(
                        None,
                        "controller.sample_rate_hz",
                        format!(
                            "a sample period of {} s is longer than the run ({} s)",
                            crate::float::fmt_f64(ts),
                            crate::float::fmt_f64(t.duration())
                        ),
                    ));
                }
                let n = (ts / t.dt() - 1e-9).ceil().max(1.0);
                // Rows keep their spacing in time (output_every x dt) on the finer step.
                t.with_dt(ts / n).map_err(|e| {
                    let why = match &e {
                        Error::Input { field, reason, .. } => format!("the step {field} {reason}"),
                        other => other.to_string(),
                    };
                    Error::input(
                        None,
                        "controller.sample_rate_hz",
                        format!(
                            "{} Hz cannot be integrated on this run's time grid: {why}",
                            crate::float::fmt_f64(rate)
                        ),
                    )
                })
            }
        }
    }

    /// The controller's sample period `1/rate`, s (`None` for continuous-time runs): the `Ts` of
    /// its forward-Euler state update.
    pub(crate) fn sample_period(&self) -> Option<f64> {
        match self.sampling {
            Sampling::Continuous => None,
            Sampling::Sampled { rate_hz } => Some(1.0 / rate_hz),
        }
    }

    /// Integration steps per controller sample (1 for continuous-time runs).
    fn steps_per_sample(&self, dt: f64) -> u64 {
        match self.sampling {
            Sampling::Continuous => 1,
            Sampling::Sampled { rate_hz } => ((1.0 / rate_hz) / dt).round().max(1.0) as u64,
        }
    }
}

/// Runs an experiment with a controller: integrates the closed loop, records the trajectory and
/// measures the run (see the module documentation).
///
/// # Errors
/// [`Error::Input`] if [`Experiment::check`] fails; [`Error::Numerical`] if the state becomes
/// non-finite or absurd (naming the time and the state). Steps where the design model is not
/// defined (theta near +-90 deg) are left out of the disturbance energies and counted
/// ([`crate::metrics::DisturbanceEnergy::undefined_steps`]).
pub fn run_experiment(exp: &Experiment, c: &dyn Controller) -> Result<ClosedLoopRun> {
    run_experiment_observed(exp, c, &mut |_| {})
}

/// What a sampled-data controller read and commanded at one sample instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerSample {
    /// The sample index k (t = k Ts).
    pub k: u64,
    /// The sample instant, s.
    pub t: f64,
    /// What the sensors reported.
    pub measurement: Measurement,
    /// The commanded rates, rad/s.
    pub command: RateCommand,
    /// The controller's internal state before the update.
    pub state: ControllerState,
    /// The controller's torque (before any motor limit), N m.
    pub torque: Torques,
}

/// [`run_experiment`], calling `on_sample` at every sample instant of a sampled-data run (never for
/// a continuous-time one). The run itself is the same, bit for bit. Shows a progress bar for a
/// long run inside [`crate::progress::on_this_thread`].
pub fn run_experiment_observed(
    exp: &Experiment,
    c: &dyn Controller,
    on_sample: &mut dyn FnMut(&ControllerSample),
) -> Result<ClosedLoopRun> {
    exp.check()?;
    let timing = exp.effective_timing()?;
    let (dt, n_steps, every) = (timing.dt(), timing.steps(), timing.output_every());
    let sampled = matches!(exp.sampling, Sampling::Sampled { .. });
    let per_sample = exp.steps_per_sample(dt);
    let ts = per_sample as f64 * dt;
    let ctrl_ts = exp.sample_period().unwrap_or(dt);
    let lp = Loop { exp, c, sampled, dt_noise: if sampled { ts } else { dt } };
    let mut noise = Noise::new(&exp.hardware);
    let mut meter = Meter::new(exp);
    let mut traj = ClosedLoopTrajectory::with_capacity(timing.rows());

    // initial state: gyro filters settled on the initial rates
    let mut x = ClosedLoopState::zeros();
    x.fixed_rows_mut::<4>(0).copy_from(&exp.scenario.initial);
    x.fixed_rows_mut::<4>(XC).copy_from(&c.initial_state());
    let base0 = exp.scenario.base.sample(0.0);
    let w0 = frame_rates(&exp.scenario.initial, &base0.omega);
    x[GYRO_F] = w0.omega_e.y;
    x[GYRO_F + 1] = w0.omega_e.z;
    for i in 0..3 {
        x[BASE_F + i] = base0.omega[i];
    }

    let mut ns = noise.draw();
    let mut held = Torques::default();
    let mut raw = Torques::default();
    // the computation delay line: the torques computed at the last d samples, oldest at `next_out`
    let delay = exp.computation_delay_samples as usize;
    let mut line = [Torques::default(); crate::limits::MAX_DELAY_SAMPLES as usize];
    let mut next_out = 0usize;
    // The loop at grid instant k: the sensors, the controller's torque (sampled runs update at
    // sample instants), and the full derivative there, which is RK4's first stage of step k and
    // what the meter reads (nothing is evaluated twice).
    let mut observe = |k: u64,
                       inp: &Inputs,
                       x: &mut ClosedLoopState,
                       ns: &NoiseSample,
                       held: &mut Torques,
                       raw: &mut Torques|
     -> (Point, Option<Schedule>) {
        let plant = plant_of(x);
        let trig = JointTrig::of(&plant);
        let w = frame_rates_with(&plant, &trig, &inp.base.omega);
        let m = lp.measure(x, &plant, &w, &inp.base, ns);
        let mut dx = ClosedLoopState::zeros();
        let schedule = if sampled {
            if k.is_multiple_of(per_sample) {
                let xc = xc_of(x);
                let (u, next) = sampled_update(c, &xc, &m, &inp.cmd, ctrl_ts, &exp.hardware.motor_limit);
                on_sample(&ControllerSample {
                    k: k / per_sample,
                    t: k as f64 * dt,
                    measurement: m,
                    command: inp.cmd,
                    state: xc,
                    torque: u,
                });
                let u = if delay == 0 {
                    u
                } else {
                    let out = std::mem::replace(&mut line[next_out], u);
                    next_out = (next_out + 1) % delay;
                    out
                };
                *raw = u;
                *held = exp.hardware.motor_limit.apply(u);
                x.fixed_rows_mut::<4>(XC).copy_from(&next);
            }
            c.schedule_sc(&m, psi_trig(&m, &plant, &trig))
        } else {
            let xc = xc_of(x);
            let (u, schedule) = c.output_scheduled_sc(&xc, &m, &inp.cmd, psi_trig(&m, &plant, &trig));
            *raw = u;
            *held = exp.hardware.motor_limit.apply(u);
            dx.fixed_rows_mut::<4>(XC).copy_from(&c.state_derivative(&xc, &m, &inp.cmd));
            schedule
        };
        let (dx, acc) = lp.plant_derivative(dx, inp, x, &plant, &trig, &w, held);
        (Point { trig, w, acc, dx }, schedule)
    };

    let mut grid = GridInputs::new(&exp.scenario, dt);
    let mut now = Inputs::at(exp, grid.current(), 0.0);
    let (mut pt, schedule) = observe(0, &now, &mut x, &ns, &mut held, &mut raw);
    // in a sampled run the state just advanced to xc[1]; the measured instant is t = 0 with xc[0]
    let s = meter.push(&now, &x, &pt, schedule, &raw, &held);
    record(&mut traj, 0.0, &x, &pt.w, &s);
    let mut countdown = every;
    let bar = crate::progress::steps(n_steps, "closed loop");
    for k in 0..n_steps {
        if k.is_multiple_of(crate::progress::STEP_CHUNK) {
            crate::progress::check_cancel()?;
            if let Some(b) = &bar {
                b.set_position(k);
            }
        }
        let t0 = k as f64 * dt;
        let t1 = (k + 1) as f64 * dt;
        let (grid_mid, grid_end) = grid.next_step(t1);
        let mid = Inputs::at(exp, grid_mid, t0 + 0.5 * dt);
        let end = Inputs::at(exp, grid_end, t1);
        let next = lp.rk4(&x, dt, &pt.dx, &mid, &end, &ns, &held);
        if !in_range(&next) {
            return Err(diverged(exp, c, t0, &x, t1, &next));
        }
        x = next;
        if !sampled || (k + 1).is_multiple_of(per_sample) {
            ns = noise.draw();
        }
        now = end;
        let schedule;
        (pt, schedule) = observe(k + 1, &now, &mut x, &ns, &mut held, &mut raw);
        let s = meter.push(&now, &x, &pt, schedule, &raw, &held);
        countdown -= 1;
        if countdown == 0 || k + 1 == n_steps {
            record(&mut traj, t1, &x, &pt.w, &s);
            countdown = every;
        }
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(ClosedLoopRun {
        experiment: exp.scenario.name.clone(),
        controller: c.name().to_string(),
        dt,
        trajectory: traj,
        metrics: meter.finish(timing.end_time()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::COLUMNS;

    #[test]
    fn columns_extend_the_open_loop_ones() {
        assert_eq!(&CLOSED_LOOP_COLUMNS[..11], &COLUMNS[..]);
    }

    /// The loop's two approximations, the base motion from rotated phasors and the scheduled gain
    /// in its polynomial form, against the loop that evaluated sin/cos of every input time and the
    /// weighted sum of the vertex gains (main at 9b439a2, `gimbal reproduce`'s summary.json, dt =
    /// 1e-4 s): the paper's yaw experiment with the eq-48 FTB controller and the PI agree to 1e-11.
    #[test]
    fn phasors_and_gain_form_keep_the_exact_loops_metrics() {
        use crate::control::{Channel, Pi, ScheduledStateFeedback, Scheduling};
        let mut exp = crate::sim::paper_experiment(Channel::Yaw);
        exp.scenario.timing = Timing::new(13.0, 1e-4, 10).unwrap();
        let close = |what: &str, got: f64, want: f64| {
            assert!((got - want).abs() <= 1e-11 * want.abs(), "{what}: {got} vs {want}");
        };
        let ftb =
            run_experiment(&exp, &ScheduledStateFeedback::paper_eq48(Scheduling::Exact)).unwrap().metrics;
        close("ftb yaw iae", ftb.yaw.iae, 0.12003024172633674);
        close("ftb yaw ise", ftb.yaw.ise, 0.001129603107347527);
        close("ftb pitch iae", ftb.pitch.iae, 0.17103872412072943);
        close("ftb peak torque az", ftb.peak_torque[1], 0.9163908607069471);
        let f = ftb.ftb.unwrap();
        close("ftb max x'Rx", f.max_xrx, 0.0030675889874366576);
        close("ftb residual energy", f.w_energy.residual, 14.319652233461031);
        close("ftb coulomb energy", f.w_energy.coulomb, 13.063010799599738);
        let exp = Experiment { certificate: None, ..exp };
        let pi = run_experiment(&exp, &Pi::paper()).unwrap().metrics;
        close("pi yaw iae", pi.yaw.iae, 0.06274256896160293);
        close("pi pitch ise", pi.pitch.ise, 0.006511786997525717);
        close("pi peak torque el", pi.peak_torque[0], 0.998352276186364);
    }
}
