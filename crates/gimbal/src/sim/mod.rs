//! Time-domain simulation of the full nonlinear gimbal model ([`crate::model`]).
//!
//! A [`Scenario`] (usually read from a scenario file by [`crate::config::scenario`]) fixes the
//! gimbal, the active friction and restraint effects, the initial state, the base motion and the
//! motor torques; [`simulate`] integrates it with fixed-step RK4 and returns a [`Trajectory`].
//!
//! Time grid: the run takes `N = ceil(duration / dt)` steps of exactly `dt` (a ratio within 1e-9
//! of an integer counts as that integer), so step k ends at `t = k dt` and the last time is
//! `N dt >= duration`. A row is recorded at t = 0, after every `output_every`-th step, and after
//! the last step, so the trajectory always spans the whole run and has
//! `ceil(N / output_every) + 1` rows.
//!
//! The stepping loop does not allocate: the trajectory's columns are reserved up front and the
//! inputs (base motion, torques) are evaluated twice per step, at the midpoint and the end, the end
//! sample being reused as the next step's start. The sinusoids are evaluated on that half-step grid
//! by rotating their phasors, recomputed exactly every 512 steps, which matches
//! [`Scenario::inputs_at`] to a few 1e-12 of each amplitude at a fraction of the cost of sin/cos. Every step is checked: a state that is not finite
//! or a joint rate beyond [`RATE_LIMIT`] stops the run with [`Error::Numerical`], so a trajectory
//! never contains NaN or infinity.

pub(crate) mod closed_loop;
pub(crate) mod experiments;
mod plant;
mod signal;
mod trajectory;

pub use closed_loop::{
    CLOSED_LOOP_COLUMNS, ClosedLoopRun, Experiment, run_experiment, run_experiment_observed,
};
pub(crate) use closed_loop::{ClosedLoopTrajectory, ControllerSample};
pub use experiments::{BUILTIN_EXPERIMENTS, PAPER_DT, builtin_experiment, paper_experiment};
pub use plant::{Inputs, RATE_LIMIT, describe_state, rk4_step, state_in_range};
use signal::GridSignal;
pub use signal::{BaseMotion, Signal, Sine, TorqueProfile};
pub use trajectory::{COLUMNS, Trajectory};

use crate::error::{Error, Result};
use crate::model::{CoulombModel, Effects, Gimbal, GimbalParams, JointState, PSI_DOT, THETA_DOT};

/// The most integration steps one run may take (about 8 minutes of the stepping loop alone at
/// 2 million steps per second). More is almost surely a mistake in `duration` or `dt`.
pub const MAX_STEPS: u64 = 1_000_000_000;

/// The most rows one run may record (11 columns of 8 bytes: under 1 GB in memory, about 2 GB of
/// CSV).
pub(crate) const MAX_ROWS: u64 = 10_000_000;

/// The most sinusoids in one signal.
pub(crate) const MAX_SINES: usize = 64;

/// Sinusoids must be resolved by at least this many integration steps per period.
pub(crate) const MIN_STEPS_PER_PERIOD: f64 = 20.0;

/// RK4 is stable on a real decaying mode exp(-lambda t) only while lambda dt < 2.785; the friction
/// stiffness check keeps a margin below that.
pub(crate) const MAX_STIFFNESS_DT: f64 = 2.5;

/// The time grid of a run: validated, so `dt > 0`, `dt <= duration`, and the step and row counts
/// are within [`MAX_STEPS`] and `MAX_ROWS` (10,000,000).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    duration: f64,
    dt: f64,
    output_every: u64,
    steps: u64,
}

impl Timing {
    /// Checks and builds a time grid: `duration` and `dt` in s, a row every `output_every` steps.
    /// Errors name the scenario-file field (`duration`, `dt`, `output_every`).
    pub fn new(duration: f64, dt: f64, output_every: u64) -> Result<Timing> {
        let bad = |field: &str, reason: String| Err(Error::input(None, field, reason));
        crate::check::positive(None, "duration", duration)?;
        crate::check::positive(None, "dt", dt)?;
        if dt > duration {
            let fmt = crate::float::fmt_f64;
            return bad("dt", format!("must be <= duration ({} s), got {} s", fmt(duration), fmt(dt)));
        }
        if output_every == 0 {
            return bad("output_every", "must be >= 1 (write every Nth step), got 0".to_string());
        }
        let ratio = duration / dt;
        if ratio > MAX_STEPS as f64 {
            return bad(
                "dt",
                format!(
                    "duration / dt = {} s / {} s = {ratio:.3e} steps, more than the limit of \
                     {MAX_STEPS:.0e} steps; use a larger dt or a shorter duration",
                    crate::float::fmt_f64(duration),
                    crate::float::fmt_f64(dt)
                ),
            );
        }
        let nearest = ratio.round();
        let steps = if (ratio - nearest).abs() <= 1e-9 * nearest { nearest } else { ratio.ceil() } as u64;
        let steps = steps.max(1);
        let rows = steps.div_ceil(output_every) + 1;
        if rows > MAX_ROWS {
            let min_every = steps.div_ceil(MAX_ROWS - 1);
            return bad(
                "output_every",
                format!(
                    "{steps} steps written every {output_every} make {rows} rows, more than the limit of \
                     {MAX_ROWS:.0e}; use output_every >= {min_every}"
                ),
            );
        }
        Ok(Timing { duration, dt, output_every, steps })
    }

    /// The requested duration, s.
    pub fn duration(&self) -> f64 {
        self.duration
    }
    /// The integration step, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// A row is recorded every this many steps (and after the last one).
    pub(crate) fn output_every(&self) -> u64 {
        self.output_every
    }
    /// Number of integration steps, `ceil(duration / dt)`.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// The time at the end of the run, `steps * dt`, s.
    pub fn end_time(&self) -> f64 {
        self.steps as f64 * self.dt
    }
    /// The same run on the step `dt`, s: the same duration, and a row every `output_every x dt`
    /// seconds still (to the nearest step, at least one). What `simulate --dt` and sampled-data
    /// controllers on a finer step use.
    ///
    /// # Errors
    /// As [`Timing::new`].
    pub(crate) fn with_dt(&self, dt: f64) -> Result<Timing> {
        crate::check::positive(None, "dt", dt)?;
        let every = ((self.output_every as f64 * self.dt / dt).round() as u64).max(1);
        Timing::new(self.duration, dt, every)
    }

    /// The same run on the step `dt`, s, with rows exactly `output_every x dt` s apart still (what
    /// `simulate --dt` promises): refused, with the nearest steps that do, when `dt` does not
    /// divide that spacing (to 1e-9).
    ///
    /// # Errors
    /// [`Error::Input`] naming `dt`; as [`Timing::new`].
    pub(crate) fn with_dt_keeping_rows(&self, dt: f64) -> Result<Timing> {
        crate::check::positive(None, "dt", dt)?;
        let spacing = self.output_every as f64 * self.dt;
        let ratio = spacing / dt;
        let every = ratio.round();
        if every < 1.0 || (ratio - every).abs() > 1e-9 * every {
            let fmt = crate::float::fmt_f64;
            let finer = spacing / ratio.ceil();
            let coarser =
                if ratio >= 1.0 { format!(" or {} s", fmt(spacing / ratio.floor())) } else { String::new() };
            return Err(Error::input(
                None,
                "dt",
                format!(
                    "{} s does not divide the scenario's row spacing of {} s (output_every x dt), so the rows \
                     could not keep their spacing: give a step that divides it, e.g. {} s{coarser}",
                    fmt(dt),
                    fmt(spacing),
                    fmt(finer)
                ),
            ));
        }
        Timing::new(self.duration, dt, every as u64)
    }

    /// Number of recorded rows, `ceil(steps / output_every) + 1`.
    pub fn rows(&self) -> usize {
        (self.steps.div_ceil(self.output_every) + 1) as usize
    }
}

/// The resource estimate of one run that keeps its `timing.rows()` rows in memory, each of
/// `bytes_per_row` (its columns, and the figure's copies when one is drawn); `source` names what
/// sets the rows (`the scenario's duration / (dt x output_every)`).
pub fn estimate_rows(timing: &Timing, bytes_per_row: f64, source: &str) -> crate::limits::Estimate {
    let rows = timing.rows() as f64;
    let need = (timing.output_every() as f64 * rows * bytes_per_row / crate::limits::MAX_MEMORY_BYTES).ceil();
    crate::limits::Estimate::new().part(
        "rows in memory",
        format!(
            "{source}: {} s / ({} s x {})",
            crate::float::fmt_f64(timing.duration()),
            crate::float::fmt_f64(timing.dt()),
            timing.output_every()
        ),
        rows,
        (f64::INFINITY, "MAX_MEMORY_BYTES"),
        bytes_per_row,
        format!(
            "output_every >= {} fits (a row every {} s)",
            need.max(1.0),
            crate::float::fmt_f64(need.max(1.0) * timing.dt())
        ),
    )
}

/// An open-loop simulation: everything [`simulate`] needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// A name for summaries and reports (a scenario file's stem).
    pub name: String,
    /// The time grid.
    pub timing: Timing,
    /// The gimbal's parameters and its active friction and restraint effects.
    pub gimbal: Gimbal,
    /// The initial joint state `[psi, theta, psi_dot, theta_dot]`, rad and rad/s.
    pub initial: JointState,
    /// The base's angular velocity, rad/s.
    pub base: BaseMotion,
    /// The motor torques, N m.
    pub torque: TorqueProfile,
}

impl Scenario {
    /// The inputs (base motion and torques) at time `t`, s.
    #[inline]
    pub fn inputs_at(&self, t: f64) -> Inputs {
        Inputs { base: self.base.sample(t), torques: self.torque.at(t) }
    }

    /// The rules that involve more than one field, which the integrator relies on: initial rates
    /// in range, every number finite, each sinusoid resolved by the step, and friction that
    /// fixed-step RK4 can integrate at this `dt`. Errors name the scenario-file field.
    /// [`simulate`] calls this; [`crate::config::scenario`] calls it once when loading a file.
    pub(crate) fn check(&self) -> Result<()> {
        let dt = self.timing.dt;
        check_params(&self.gimbal.params)?;
        for (i, field) in ["initial.psi_deg", "initial.theta_deg"].iter().enumerate() {
            let v = crate::check::finite(None, field, self.initial[i])?;
            if v.abs() > MAX_INITIAL_ANGLE {
                return Err(Error::input(
                    None,
                    *field,
                    format!("{:.6e} deg is more than one turn (360 deg) from zero", v.to_degrees()),
                ));
            }
        }
        for (i, field) in [(PSI_DOT, "initial.psi_dot_deg_s"), (THETA_DOT, "initial.theta_dot_deg_s")] {
            let v = crate::check::finite(None, field, self.initial[i])?;
            if v.abs() > RATE_LIMIT {
                return Err(Error::input(
                    None,
                    field,
                    format!(
                        "{v:.3e} rad/s ({:.3e} deg/s) is beyond the physical limit of {RATE_LIMIT:.0e} rad/s",
                        v.to_degrees()
                    ),
                ));
            }
        }
        let signals = self.base.components().into_iter().chain(self.torque.components());
        for (field, signal) in signals {
            check_signal(field, signal, dt)?;
        }
        check_friction(&self.gimbal, dt)
    }

    /// One line about the plant: gimbal name and active effects.
    pub fn describe_plant(&self) -> String {
        format!("{} gimbal, {}", self.gimbal.params.name, describe_effects(&self.gimbal.effects))
    }
}

/// The active effects in words, e.g. `viscous + Coulomb (tanh, 0.001 rad/s) + cable`.
pub(crate) fn describe_effects(e: &Effects) -> String {
    let mut parts = Vec::new();
    if e.viscous {
        parts.push("viscous".to_string());
    }
    if e.coulomb {
        parts.push(match e.coulomb_model {
            CoulombModel::Tanh { velocity_scale } => format!("Coulomb (tanh, {velocity_scale} rad/s)"),
            CoulombModel::Karnopp { velocity_window } => {
                format!("Coulomb (Karnopp, {velocity_window} rad/s)")
            }
        });
    }
    if e.cable {
        parts.push("cable".to_string());
    }
    if parts.is_empty() { "no friction or restraint".to_string() } else { parts.join(" + ") }
}

/// The smallest principal moment of inertia accepted, kg m^2.
pub(crate) const MIN_INERTIA: f64 = 1e-9;
/// The largest principal moment of inertia accepted, kg m^2.
pub(crate) const MAX_INERTIA: f64 = 1e6;
/// The largest initial joint angle accepted, rad (one turn).
pub(crate) const MAX_INITIAL_ANGLE: f64 = std::f64::consts::TAU;

fn check_params(p: &GimbalParams) -> Result<()> {
    let bad = |what: String| Err(Error::input(None, "gimbal", what));
    for (body, i) in [("inner", &p.inner), ("outer", &p.outer)] {
        for (axis, v) in [("jxx", i.xx), ("jyy", i.yy), ("jzz", i.zz)] {
            if !(v.is_finite() && v > 0.0) {
                return bad(format!("{body}.{axis} must be a finite number > 0, got {v}"));
            }
            if !(MIN_INERTIA..=MAX_INERTIA).contains(&v) {
                return bad(format!(
                    "{body}.{axis} = {v:e} kg m^2 is outside the physical range [{MIN_INERTIA:e}, {MAX_INERTIA:e}] \
                     kg m^2 (a gimbal from a MEMS mirror to a ship's director)"
                ));
            }
        }
    }
    for (joint, j) in [("elevation", &p.elevation), ("azimuth", &p.azimuth)] {
        for (what, v) in [("viscous", j.viscous), ("coulomb", j.coulomb), ("cable", j.cable)] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(format!("{joint}.{what} must be a finite number >= 0, got {v}"));
            }
        }
    }
    Ok(())
}

fn check_signal(field: &str, s: &Signal, dt: f64) -> Result<()> {
    use crate::check;
    if s.sines.len() > MAX_SINES {
        return Err(Error::input(
            None,
            field,
            format!("has {} sinusoids, more than the limit of {MAX_SINES}", s.sines.len()),
        ));
    }
    check::finite(None, field, s.constant)?;
    for (i, sine) in s.sines.iter().enumerate() {
        check::finite(None, &format!("{field}[{i}].amplitude"), sine.amplitude)?;
        check::finite(None, &format!("{field}[{i}].phase"), sine.phase)?;
        let f_field = format!("{field}[{i}].frequency_hz");
        let f = check::non_negative(None, &f_field, sine.frequency_hz)?;
        let f_max = 1.0 / (MIN_STEPS_PER_PERIOD * dt);
        if f > f_max {
            return Err(Error::input(
                None,
                f_field,
                format!(
                    "{} Hz is too fast for dt = {} s: RK4 needs at least {MIN_STEPS_PER_PERIOD} steps per \
                     period, so frequencies up to {} Hz, or dt <= {} s for this one",
                    crate::float::fmt_f64(f),
                    crate::float::fmt_f64(dt),
                    crate::float::fmt_f64(f_max),
                    crate::float::fmt_f64(1.0 / (MIN_STEPS_PER_PERIOD * f))
                ),
            ));
        }
    }
    Ok(())
}

/// Refuses friction that fixed-step RK4 cannot integrate at `dt`: the smooth Coulomb model's slope
/// at zero rate, T_c / velocity_scale, acts like a (very stiff) viscous term; the Karnopp model
/// needs a stick window the rate cannot jump across in one step.
fn check_friction(g: &Gimbal, dt: f64) -> Result<()> {
    let p = &g.params;
    let e = &g.effects;
    let j_az_min = p.outer.zz + p.inner.xx.min(p.inner.zz);
    for (name, joint, inertia) in [("elevation", &p.elevation, p.inner.yy), ("azimuth", &p.azimuth, j_az_min)]
    {
        let viscous = if e.viscous { joint.viscous } else { 0.0 };
        let coulomb = if e.coulomb { joint.coulomb } else { 0.0 };
        match e.coulomb_model {
            CoulombModel::Tanh { velocity_scale } => {
                crate::check::positive(None, "friction.coulomb_model.velocity_scale", velocity_scale)?;
                let lambda = (viscous + coulomb / velocity_scale) / inertia;
                if lambda * dt > MAX_STIFFNESS_DT {
                    let dt_max = MAX_STIFFNESS_DT / lambda;
                    let room = MAX_STIFFNESS_DT * inertia / dt - viscous;
                    let (field, fix) = if coulomb > 0.0 && room > 0.0 {
                        (
                            "friction.coulomb_model.velocity_scale",
                            format!(
                                "use dt <= {dt_max:.3e} s, or velocity_scale >= {:.3e} rad/s",
                                coulomb / room
                            ),
                        )
                    } else {
                        ("dt", format!("use dt <= {dt_max:.3e} s"))
                    };
                    return Err(Error::input(
                        None,
                        field,
                        format!(
                            "the {name} joint's friction (viscous {viscous} N m s/rad, Coulomb {coulomb} N m \
                             over velocity_scale {velocity_scale} rad/s, on {inertia} kg m^2) has a time \
                             constant of {:.3e} s, too fast for RK4 at dt = {dt} s: {fix}",
                            1.0 / lambda
                        ),
                    ));
                }
            }
            CoulombModel::Karnopp { velocity_window } => {
                let field = "friction.coulomb_model.velocity_window";
                crate::check::positive(None, field, velocity_window)?;
                let jump = coulomb * dt / inertia;
                if velocity_window < jump {
                    return Err(Error::input(
                        None,
                        field,
                        format!(
                            "{velocity_window} rad/s is narrower than the {name} joint's rate change in one \
                             step ({coulomb} N m * {dt} s / {inertia} kg m^2 = {jump:.3e} rad/s): the joint \
                             would chatter instead of sticking; use velocity_window >= {jump:.3e} rad/s or a \
                             smaller dt"
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Integrates the scenario with fixed-step RK4 and returns the recorded trajectory
/// (see the module documentation for the time grid). Shows a progress bar for a long run inside
/// [`crate::progress::on_this_thread`].
///
/// # Errors
/// [`Error::Input`] if `Scenario::check` fails; [`Error::Numerical`] if the state becomes
/// non-finite or a joint rate exceeds [`RATE_LIMIT`], naming the time, the state and the likely
/// cause.
pub fn simulate(s: &Scenario) -> Result<Trajectory> {
    s.check()?;
    let timing = s.timing;
    let (dt, n, every) = (timing.dt, timing.steps, timing.output_every);
    let mut traj = Trajectory::with_capacity(timing.rows());
    let mut x = s.initial;
    let mut inputs = GridInputs::new(s, dt);
    let mut start = inputs.current();
    traj.push(0.0, &x, &start.base.omega);
    let mut countdown = every;
    let bar = crate::progress::steps(n, "simulate");
    for k in 0..n {
        if k.is_multiple_of(crate::progress::STEP_CHUNK) {
            crate::progress::check_cancel()?;
            if let Some(b) = &bar {
                b.set_position(k);
            }
        }
        let t0 = k as f64 * dt;
        let t1 = (k + 1) as f64 * dt;
        let (mid, end) = inputs.next_step(t1);
        let next = rk4_step(&s.gimbal, &x, dt, &start, &mid, &end);
        if !state_in_range(&next) {
            return Err(diverged(s, k + 1, t0, &x, t1, &next));
        }
        x = next;
        start = end;
        countdown -= 1;
        if countdown == 0 || k + 1 == n {
            traj.push(t1, &x, &end.base.omega);
            countdown = every;
        }
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(traj)
}

/// The inputs' phasors are recomputed exactly every this many steps (see [`signal::GridSignal`]).
const RESYNC_STEPS: u32 = 512;

/// The scenario's five input signals on the half-step grid of the simulation loop.
pub(super) struct GridInputs {
    /// The distinct signals among p, q, r, the elevation and the azimuth torque.
    signals: Vec<GridSignal>,
    /// For each of the five inputs, its signal in `signals` (the paper's p = q = r share one).
    of: [usize; 5],
    /// Steps until the phasors are set from the exact time again.
    resync: u32,
}

impl GridInputs {
    /// The inputs of scenario `s` on the RK4 grid of step `dt` (phasors advanced by `dt / 2`).
    pub(super) fn new(s: &Scenario, dt: f64) -> Self {
        let inputs = [&s.base.p, &s.base.q, &s.base.r, &s.torque.elevation, &s.torque.azimuth];
        let mut distinct: Vec<&Signal> = Vec::new();
        let of = inputs.map(|sig| match distinct.iter().position(|d| *d == sig) {
            Some(i) => i,
            None => {
                distinct.push(sig);
                distinct.len() - 1
            }
        });
        GridInputs {
            signals: distinct.into_iter().map(|sig| GridSignal::new(sig, 0.5 * dt)).collect(),
            of,
            resync: RESYNC_STEPS,
        }
    }

    /// The inputs at the current grid time.
    #[inline]
    pub(super) fn current(&self) -> Inputs {
        let v = |i: usize| self.signals[self.of[i]].value_and_rate();
        let (p, q, r, el, az) = (v(0), v(1), v(2), v(3), v(4));
        Inputs {
            base: crate::model::BaseSample {
                omega: nalgebra::Vector3::new(p.0, q.0, r.0),
                omega_dot: nalgebra::Vector3::new(p.1, q.1, r.1),
            },
            torques: crate::model::Torques { elevation: el.0, azimuth: az.0 },
        }
    }

    /// Moves on by one step ending at `t1`: the inputs at its midpoint and at its end (RK4's
    /// stages 2-3 and 4). Every [`RESYNC_STEPS`] steps the end is set from `t1` exactly, which
    /// keeps the rotation's rounding from accumulating.
    #[inline]
    pub(super) fn next_step(&mut self, t1: f64) -> (Inputs, Inputs) {
        self.signals.iter_mut().for_each(GridSignal::advance);
        let mid = self.current();
        self.resync -= 1;
        if self.resync == 0 {
            self.signals.iter_mut().for_each(|g| g.resync(t1));
            self.resync = RESYNC_STEPS;
        } else {
            self.signals.iter_mut().for_each(GridSignal::advance);
        }
        (mid, self.current())
    }
}

fn diverged(s: &Scenario, step: u64, t0: f64, x0: &JointState, t1: f64, x1: &JointState) -> Error {
    let peak = |sig: &Signal| sig.constant.abs() + sig.sines.iter().map(|q| q.amplitude.abs()).sum::<f64>();
    let p = &s.gimbal.params;
    let duration = s.timing.end_time();
    let spin_el = peak(&s.torque.elevation) / p.inner.yy * duration;
    let spin_az = peak(&s.torque.azimuth) / p.jbar_az(x0[crate::model::THETA]) * duration;
    let base_peak = [&s.base.p, &s.base.q, &s.base.r].map(peak).into_iter().fold(0.0, f64::max);
    let cause = if spin_el.max(spin_az) > 0.1 * RATE_LIMIT {
        format!(
            "the motor torques are too large for this gimbal (alone they would spin the {} joint to about \
             {:.1e} rad/s within the run); check [torque]",
            if spin_el >= spin_az { "elevation" } else { "azimuth" },
            spin_el.max(spin_az)
        )
    } else if base_peak > 0.1 * RATE_LIMIT {
        format!("the base rates are too large (up to {base_peak:.1e} rad/s); check [base]")
    } else {
        format!(
            "the integration is unstable at dt = {} s (a mode faster than the step, e.g. stiff friction); \
             try a smaller dt",
            s.timing.dt
        )
    };
    let (t0, t1) = (trajectory::round_significant(t0), trajectory::round_significant(t1));
    Error::Numerical(format!(
        "simulation of `{}` left the physical range at t = {t1} s (step {step} of {}): {}; the limit is a \
         finite state with |rate| <= {RATE_LIMIT:.0e} rad/s. Last state in range, at t = {t0} s: {}. \
         Likely cause: {cause}",
        s.name,
        s.timing.steps,
        describe_state(x1),
        describe_state(x0),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The built-in grid (2e-4 s, a row every 5 steps) on other steps keeps a row every 1 ms.
    #[test]
    fn a_grid_on_another_step_keeps_its_row_spacing() {
        let t = Timing::new(13.0, 2e-4, 5).unwrap();
        assert_eq!((t.steps(), t.rows()), (65_000, 13_001));
        let fine = t.with_dt(1e-4).unwrap();
        assert_eq!((fine.steps(), fine.output_every(), fine.rows()), (130_000, 10, 13_001));
        let sixth = t.with_dt(5e-4 / 3.0).unwrap();
        assert_eq!((sixth.steps(), sixth.output_every(), sixth.rows()), (78_000, 6, 13_001));
        // coarser than a row: a row every step
        assert_eq!(t.with_dt(2e-3).unwrap().output_every(), 1);
        assert!(t.with_dt(-1e-4).unwrap_err().to_string().contains("dt"));
        assert!(t.with_dt(20.0).unwrap_err().to_string().contains("dt"));
    }

    #[test]
    fn time_grid() {
        let t = Timing::new(13.0, 1e-4, 10).unwrap();
        assert_eq!(t.steps(), 130_000);
        assert_eq!(t.rows(), 13_001);
        let t = Timing::new(1.0, 3e-4, 7).unwrap();
        assert_eq!(t.steps(), 3334);
        assert_eq!(t.rows(), 3334usize.div_ceil(7) + 1);
        assert!(t.end_time() >= 1.0);
        let t = Timing::new(1e-3, 1e-3, 5).unwrap();
        assert_eq!((t.steps(), t.rows()), (1, 2));
    }

    #[test]
    fn time_grid_refusals() {
        let msg = |r: Result<Timing>| r.unwrap_err().to_string();
        assert!(msg(Timing::new(0.0, 1e-4, 1)).contains("duration"));
        assert!(msg(Timing::new(1.0, -1e-4, 1)).contains("dt"));
        assert!(msg(Timing::new(1.0, 2.0, 1)).contains("<= duration"));
        assert!(msg(Timing::new(1.0, 1e-3, 0)).contains("output_every"));
        let m = msg(Timing::new(1e9, 1e-4, 1000));
        assert!(m.contains("1.000e13") && m.contains("limit"), "{m}");
        let m = msg(Timing::new(1e4, 1e-4, 1));
        assert!(m.contains("output_every >= 11"), "{m}");
    }
}
