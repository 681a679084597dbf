//! The sampled-data control law that `gimbal export` writes out, evaluated here in either
//! precision. The simulator's controllers ([`ScheduledStateFeedback`], [`Pi`] under
//! `control::sampled_update`) and this law are the same arithmetic, operation for
//! operation, so in f64 the two agree bit for bit (tested); the generated C and Rust follow the
//! same order again.
//!
//! Per sample, for the gain-scheduled state feedback (x = [z_y, e_y, z_z, e_z], e = gyro - cmd):
//!
//! ```text
//! v_i  = clamp(base_i, lo_i, hi_i)                     each scheduled side i (omega_ax, omega_ay, theta)
//! l_i  = clamp((v_i - lo_i) / (hi_i - lo_i), 0, 1)
//! w_j  = prod_i f_i,  f_i = 1 - l_i (low end) or l_i   multilinear weights, vertex order of lpv::Polytope
//! K    = 0 + w_1 K_1 + ... + w_N K_N                   blended gain (element by element, vertex order)
//! u_r  = K_r1 z_y + K_r2 e_y + K_r3 z_z + K_r4 e_z     left to right
//! z   <- z + e Ts                                      forward Euler, after the output
//! ```
//!
//! A side of zero width is not scheduled (its factor is 1). For the PI of eq 55, with its own sign
//! convention e = cmd - gyro: `u = kp (e + zero z)`, then `z <- z + e Ts`.

use crate::control::{
    Controller, ControllerState, Measurement, Pi, RateCommand, Schedule, ScheduledStateFeedback,
};
use crate::error::{Error, Result};
use crate::lpv::SchedulingPoint;
use crate::model::Torques;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// The arithmetic the law runs in: f64 or f32 (IEEE binary64/binary32, no fused multiply-add).
pub trait Real:
    Copy
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// The largest finite value (a number outside +-MAX is infinite or NaN).
    const MAX: Self;
    /// Whether the integrators carry a compensation term (Kahan summation): f32, whose 24-bit
    /// significand would otherwise drop small increments of a large integral.
    const COMPENSATED: bool;
    /// The nearest value of this type.
    fn of(v: f64) -> Self;
    /// Widened to f64 (exact).
    fn wide(self) -> f64;
}

impl Real for f64 {
    const ZERO: f64 = 0.0;
    const ONE: f64 = 1.0;
    const MAX: f64 = f64::MAX;
    const COMPENSATED: bool = false;
    #[inline]
    fn of(v: f64) -> f64 {
        v
    }
    #[inline]
    fn wide(self) -> f64 {
        self
    }
}

impl Real for f32 {
    const ZERO: f32 = 0.0;
    const ONE: f32 = 1.0;
    const MAX: f32 = f32::MAX;
    const COMPENSATED: bool = true;
    #[inline]
    fn of(v: f64) -> f32 {
        v as f32
    }
    #[inline]
    fn wide(self) -> f64 {
        self as f64
    }
}

/// `v` clamped to `[lo, hi]` exactly as `f64::clamp` does (NaN passes through).
#[inline]
fn clamp<T: Real>(v: T, lo: T, hi: T) -> T {
    if v < lo {
        lo
    } else if v > hi {
        hi
    } else {
        v
    }
}

/// Whether `v` is a finite number (false for NaN and +-inf), without a library call.
#[inline]
fn finite<T: Real>(v: T) -> bool {
    v >= -T::MAX && v <= T::MAX
}

/// One side of the scheduling box: `[lo, hi]`, scheduled when `hi > lo`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Side {
    /// Low end (rad/s, or rad for theta).
    pub lo: f64,
    /// High end.
    pub hi: f64,
    /// `hi - lo`, as the simulator computes it.
    pub width: f64,
}

impl Side {
    /// Whether the coordinate is scheduled (the side has a positive width).
    pub(crate) fn scheduled(&self) -> bool {
        self.hi > self.lo
    }
}

/// The constants of a law.
#[derive(Debug, Clone, PartialEq)]
pub enum LawKind {
    /// Gain-scheduled state feedback over a box.
    Scheduled {
        /// Vertex gains K_j, rows (T_el, T_az) by columns (z_y, e_y, z_z, e_z), in vertex order.
        gains: Vec<[[f64; 4]; 2]>,
        /// The box sides (omega_ax, omega_ay, theta).
        sides: [Side; 3],
    },
    /// The decoupled PI of eq 55.
    Pi {
        /// Proportional gains (elevation, azimuth), N m s/rad.
        kp: [f64; 2],
        /// Zeros (elevation, azimuth), rad/s.
        zero: [f64; 2],
    },
}

/// The gyro range of an export when none is given: 2000 deg/s, the largest full scale of common
/// MEMS rate gyros, in rad/s.
pub(crate) const DEFAULT_GYRO_MAX: f64 = 2000.0 * std::f64::consts::PI / 180.0;

/// What the law checks and limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Torque limit per axis (T_el, T_az), N m, > 0; `None` = unlimited (no saturation, no
    /// anti-windup).
    pub torque_max: Option<[f64; 2]>,
    /// The gyro range, rad/s: a gyro reading with |gyro| > gyro_max (or NaN, inf) is a fault.
    pub gyro_max: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits { torque_max: None, gyro_max: DEFAULT_GYRO_MAX }
    }
}

/// What one call reported (`gimbal_ctrl_status` in the C, `Status` in the Rust crate; the same
/// codes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Status {
    /// A normal sample.
    Ok = 0,
    /// A normal sample whose torque was limited on at least one axis (not a fault); the
    /// integrator of a saturated axis was held where it would have wound up.
    Saturated = 1,
    /// A gyro reading was NaN, infinite or beyond the gyro range: the torque is zero and the
    /// state is held (the sample is dropped).
    GyroFault = 2,
    /// A command, scheduling input or requested value was NaN or infinite: the torque is zero
    /// and the state is held.
    InputFault = 3,
    /// Bumpless transfer: the integrator gain cannot produce the requested torque (singular);
    /// the state is unchanged.
    Singular = 4,
}

impl Status {
    /// All codes, in order.
    pub(crate) const ALL: [Status; 5] =
        [Status::Ok, Status::Saturated, Status::GyroFault, Status::InputFault, Status::Singular];

    /// The code (the C enum's value).
    pub(crate) fn code(self) -> u8 {
        self as u8
    }

    /// The C enumerator.
    pub(crate) fn c_name(self) -> &'static str {
        match self {
            Status::Ok => "GIMBAL_CTRL_OK",
            Status::Saturated => "GIMBAL_CTRL_SATURATED",
            Status::GyroFault => "GIMBAL_CTRL_FAULT_GYRO",
            Status::InputFault => "GIMBAL_CTRL_FAULT_INPUT",
            Status::Singular => "GIMBAL_CTRL_FAULT_SINGULAR",
        }
    }

    /// The Rust variant.
    pub(crate) fn rust_name(self) -> &'static str {
        match self {
            Status::Ok => "Ok",
            Status::Saturated => "Saturated",
            Status::GyroFault => "GyroFault",
            Status::InputFault => "InputFault",
            Status::Singular => "Singular",
        }
    }

    /// Whether this is a fault (the step dropped the sample).
    pub(crate) fn is_fault(self) -> bool {
        matches!(self, Status::GyroFault | Status::InputFault | Status::Singular)
    }
}

/// The state of a law in its precision: the integrals z = (z_y, z_z) and, in f32, their Kahan
/// compensation terms (zero in f64).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LawState<T> {
    /// The integrals (z_y, z_z), rad.
    pub z: [T; 2],
    /// The compensation terms of the integrals (f32; zero in f64), rad.
    pub zc: [T; 2],
}

/// A sampled-data law: its constants, the sample period and the limits.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledLaw {
    /// The constants.
    pub kind: LawKind,
    /// The sample period Ts, s.
    pub ts: f64,
    /// The torque limit and the gyro range.
    pub limits: Limits,
}

/// `z <- z + x` (in f32 with Kahan's compensation `zc`): the forward-Euler step of an integrator.
#[inline]
fn integrate<T: Real>(z: &mut T, zc: &mut T, x: T) {
    if T::COMPENSATED {
        let y = x - *zc;
        let t = *z + y;
        *zc = (t - *z) - y;
        *z = t;
    } else {
        *z = *z + x;
    }
}

impl SampledLaw {
    /// The law of a gain-scheduled design with the exact weights, at period `ts`, without limits
    /// but the default gyro range.
    pub(crate) fn scheduled(c: &ScheduledStateFeedback, ts: f64) -> Result<Self> {
        if c.rule() != crate::control::Scheduling::Exact {
            return Err(Error::input(
                None,
                "settings.scheduling",
                "only designs scheduled with the exact convex weights can be exported (the paper's \
                 eqs 49-52 do not reproduce the scheduling point, see docs/lpv.md)",
            ));
        }
        let gains =
            c.gains().iter().map(|k| std::array::from_fn(|r| std::array::from_fn(|j| k[(r, j)]))).collect();
        let sides = c.polytope().bounds.sides().map(|(lo, hi)| Side { lo, hi, width: hi - lo });
        Ok(SampledLaw { kind: LawKind::Scheduled { gains, sides }, ts, limits: Limits::default() })
    }

    /// The law of a PI at period `ts`, without limits but the default gyro range.
    pub(crate) fn pi(p: &Pi, ts: f64) -> Self {
        SampledLaw { kind: LawKind::Pi { kp: p.kp(), zero: p.zero() }, ts, limits: Limits::default() }
    }

    /// The same law with these limits.
    pub(crate) fn with_limits(self, limits: Limits) -> Self {
        SampledLaw { limits, ..self }
    }

    /// Whether theta is an input (a design over a theta range).
    pub(crate) fn schedules_theta(&self) -> bool {
        matches!(&self.kind, LawKind::Scheduled { sides, .. } if sides[2].scheduled())
    }

    /// Entries of `base` the generated code takes (2, or 3 with theta).
    pub(crate) fn base_len(&self) -> usize {
        if self.schedules_theta() { 3 } else { 2 }
    }

    /// The fault checks of a step's inputs: the gyro within its range, everything else finite.
    #[inline]
    pub(crate) fn check<T: Real>(&self, gyro: [T; 2], cmd: [T; 2], base: [T; 3]) -> Status {
        let g = T::of(self.limits.gyro_max);
        if !(gyro[0] >= -g && gyro[0] <= g && gyro[1] >= -g && gyro[1] <= g) {
            return Status::GyroFault;
        }
        if !(finite(cmd[0]) && finite(cmd[1]) && base[..self.base_len()].iter().all(|b| finite(*b))) {
            return Status::InputFault;
        }
        Status::Ok
    }

    /// The blended gain K(p) of a scheduled law at `base` (clamped onto the box).
    #[inline]
    fn gain<T: Real>(gains: &[[[f64; 4]; 2]], sides: &[Side; 3], base: [T; 3]) -> [[T; 4]; 2] {
        let mut f = [[T::ONE; 2]; 3];
        let mut levels = [1usize; 3];
        for i in 0..3 {
            let s = sides[i];
            if s.scheduled() {
                let (lo, hi) = (T::of(s.lo), T::of(s.hi));
                let v = clamp(base[i], lo, hi);
                let l = clamp((v - lo) / T::of(s.width), T::ZERO, T::ONE);
                f[i] = [T::ONE - l, l];
                levels[i] = 2;
            }
        }
        let mut k = [[T::ZERO; 4]; 2];
        let mut j = 0;
        for ft in &f[2][..levels[2]] {
            for fy in &f[1][..levels[1]] {
                for fx in &f[0][..levels[0]] {
                    // the simulator's weight is fx * fy * ft with 1 for unscheduled sides:
                    // multiplying by 1 is exact, so this is the same number
                    let w = *fx * *fy * *ft;
                    let g = &gains[j];
                    for r in 0..2 {
                        for c in 0..4 {
                            k[r][c] = k[r][c] + T::of(g[r][c]) * w;
                        }
                    }
                    j += 1;
                }
            }
        }
        k
    }

    /// The unlimited torques, what each integrator integrates, and du/dz of each axis' own
    /// integrator, at state `z`.
    #[inline]
    fn unlimited<T: Real>(
        &self,
        z: [T; 2],
        gyro: [T; 2],
        cmd: [T; 2],
        base: [T; 3],
    ) -> ([T; 2], [T; 2], [T; 2]) {
        match &self.kind {
            LawKind::Scheduled { gains, sides } => {
                let e = [gyro[0] - cmd[0], gyro[1] - cmd[1]];
                let k = Self::gain(gains, sides, base);
                let x = [z[0], e[0], z[1], e[1]];
                let u = [0, 1].map(|r| k[r][0] * x[0] + k[r][1] * x[1] + k[r][2] * x[2] + k[r][3] * x[3]);
                (u, e, [k[0][0], k[1][2]])
            }
            LawKind::Pi { kp, zero } => {
                let e = [cmd[0] - gyro[0], cmd[1] - gyro[1]];
                let u = [0, 1].map(|a| T::of(kp[a]) * (e[a] + T::of(zero[a]) * z[a]));
                (u, e, [0, 1].map(|a| T::of(kp[a]) * T::of(zero[a])))
            }
        }
    }

    /// One sample: the torques (T_el, T_az) from the state and the inputs, then the state
    /// advanced, and the status. `base` is (omega_ax, omega_ay, theta); theta is read only by a
    /// design over a theta range.
    ///
    /// A fault (see [`Status`]) gives zero torque and leaves the state as it was. With a torque
    /// limit, each torque is clamped to +-limit and an axis' integrator is held while its torque
    /// is beyond the limit and integrating would push it further (conditional integration,
    /// [`crate::control::integrates`]).
    #[inline]
    pub(crate) fn step<T: Real>(
        &self,
        s: &mut LawState<T>,
        gyro: [T; 2],
        cmd: [T; 2],
        base: [T; 3],
    ) -> ([T; 2], Status) {
        let status = self.check(gyro, cmd, base);
        if status != Status::Ok {
            return ([T::ZERO; 2], status);
        }
        let ts = T::of(self.ts);
        let (mut u, e, slope) = self.unlimited(s.z, gyro, cmd, base);
        let mut status = Status::Ok;
        let mut run = [true; 2];
        if let Some(max) = self.limits.torque_max {
            for a in 0..2 {
                let m = T::of(max[a]);
                run[a] = crate::control::integrates(u[a], m, slope[a], e[a], T::ZERO);
                if u[a] > m || u[a] < -m {
                    status = Status::Saturated;
                }
                u[a] = clamp(u[a], -m, m);
            }
        }
        for a in 0..2 {
            if run[a] {
                integrate(&mut s.z[a], &mut s.zc[a], e[a] * ts);
            }
        }
        (u, status)
    }

    /// Sets the state to `z` (compensation cleared). Refuses a non-finite value
    /// ([`Status::InputFault`], state unchanged).
    pub fn set_state<T: Real>(&self, s: &mut LawState<T>, z: [T; 2]) -> Status {
        if !(finite(z[0]) && finite(z[1])) {
            return Status::InputFault;
        }
        *s = LawState { z, zc: [T::ZERO; 2] };
        Status::Ok
    }

    /// Bumpless transfer: sets the integrators so that a step with these inputs outputs `torque`
    /// (clamped to the limit first), to rounding: z solves K_z z = torque - K_e e at the inputs'
    /// scheduling point (K_z the 2 x 2 integrator columns, by Cramer's rule). A fault of the
    /// inputs, or a non-finite torque, gives that fault; a singular K_z (or a PI with a zero of
    /// 0) [`Status::Singular`]; the state is then unchanged.
    pub fn bumpless<T: Real>(
        &self,
        s: &mut LawState<T>,
        torque: [T; 2],
        gyro: [T; 2],
        cmd: [T; 2],
        base: [T; 3],
    ) -> Status {
        let status = self.check(gyro, cmd, base);
        if status != Status::Ok {
            return status;
        }
        if !(finite(torque[0]) && finite(torque[1])) {
            return Status::InputFault;
        }
        let mut u = torque;
        if let Some(max) = self.limits.torque_max {
            for a in 0..2 {
                u[a] = clamp(u[a], -T::of(max[a]), T::of(max[a]));
            }
        }
        let z = match &self.kind {
            LawKind::Scheduled { gains, sides } => {
                let e = [gyro[0] - cmd[0], gyro[1] - cmd[1]];
                let k = Self::gain(gains, sides, base);
                let r = [0, 1].map(|i| u[i] - (k[i][1] * e[0] + k[i][3] * e[1]));
                let det = k[0][0] * k[1][2] - k[0][2] * k[1][0];
                [(r[0] * k[1][2] - k[0][2] * r[1]) / det, (k[0][0] * r[1] - k[1][0] * r[0]) / det]
            }
            LawKind::Pi { kp, zero } => {
                let e = [cmd[0] - gyro[0], cmd[1] - gyro[1]];
                [0, 1].map(|a| (u[a] / T::of(kp[a]) - e[a]) / T::of(zero[a]))
            }
        };
        if !(finite(z[0]) && finite(z[1])) {
            return Status::Singular;
        }
        *s = LawState { z, zc: [T::ZERO; 2] };
        Status::Ok
    }
}

/// The law's inputs from a measurement and a command: gyro (omega_ey, omega_ez), cmd, and base =
/// (omega_ax, omega_ay) by eqs 53-54 from the base gyro and the azimuth encoder, with theta from
/// the elevation encoder.
pub(crate) fn inputs_of(m: &Measurement, cmd: &RateCommand) -> ([f64; 2], [f64; 2], [f64; 3]) {
    let p = SchedulingPoint::from_base(m.psi, m.theta, &m.base_omega);
    ([m.omega_ey, m.omega_ez], [cmd.omega_ey, cmd.omega_ez], [p.omega_ax, p.omega_ay, p.theta])
}

/// The arithmetic of an exported controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Precision {
    /// IEEE binary64 (`double`, `f64`).
    #[default]
    F64,
    /// IEEE binary32 (`float`, `f32`): constants and inputs rounded to f32, all arithmetic in f32.
    F32,
}

impl Precision {
    /// `f64` or `f32`.
    pub(crate) fn name(&self) -> &'static str {
        match self {
            Precision::F64 => "f64",
            Precision::F32 => "f32",
        }
    }

    /// From `f64` / `f32`.
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "f64" => Ok(Precision::F64),
            "f32" => Ok(Precision::F32),
            _ => Err(Error::input(None, "precision", format!("must be f64 or f32, got `{s}`"))),
        }
    }
}

/// The exported controller as a closed-loop [`Controller`]: the law in its precision, sampled,
/// with its own limits. Its internal state keeps z_y in slot 0 and z_z in slot 2, like the
/// simulator's controllers, and the f32 compensation terms in slots 1 and 3; in f32 those hold
/// f32 values exactly. Its sampled output is the law's, already limited.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ExportedController {
    name: String,
    law: SampledLaw,
    precision: Precision,
}

impl ExportedController {
    /// The law in the given precision.
    pub(crate) fn new(name: impl Into<String>, law: SampledLaw, precision: Precision) -> Self {
        ExportedController { name: name.into(), law, precision }
    }

    fn run(&self, xc: &ControllerState, m: &Measurement, cmd: &RateCommand) -> (Torques, ControllerState) {
        let (gyro, c, base) = inputs_of(m, cmd);
        let (u, s) = match self.precision {
            Precision::F64 => {
                let mut s = LawState { z: [xc[0], xc[2]], zc: [xc[1], xc[3]] };
                let (u, _) = self.law.step(&mut s, gyro, c, base);
                (u, s)
            }
            Precision::F32 => {
                let mut s = LawState { z: [xc[0] as f32, xc[2] as f32], zc: [xc[1] as f32, xc[3] as f32] };
                let (u, _) = self.law.step(&mut s, gyro.map(f32::of), c.map(f32::of), base.map(f32::of));
                let w = |v: [f32; 2]| v.map(f64::from);
                (w(u), LawState { z: w(s.z), zc: w(s.zc) })
            }
        };
        (Torques { elevation: u[0], azimuth: u[1] }, ControllerState::new(s.z[0], s.zc[0], s.z[1], s.zc[1]))
    }
}

impl Controller for ExportedController {
    fn name(&self) -> &str {
        &self.name
    }

    fn output(&self, xc: &ControllerState, m: &Measurement, cmd: &RateCommand) -> Torques {
        self.run(xc, m, cmd).0
    }

    /// The integrated error (a continuous-time run integrates it; the law is meant to be sampled).
    fn state_derivative(&self, xc: &ControllerState, m: &Measurement, cmd: &RateCommand) -> ControllerState {
        (self.run(xc, m, cmd).1 - xc) / self.law.ts
    }

    /// The law's step (its own limits; `limit` is the motor's, applied after it by the loop).
    fn sample(
        &self,
        xc: &ControllerState,
        m: &Measurement,
        cmd: &RateCommand,
        _ts: f64,
        _limit: &crate::control::MotorLimit,
    ) -> (Torques, ControllerState) {
        self.run(xc, m, cmd)
    }

    fn schedule(&self, m: &Measurement) -> Option<Schedule> {
        let LawKind::Scheduled { sides, .. } = &self.law.kind else { return None };
        let measured = SchedulingPoint::from_base(m.psi, m.theta, &m.base_omega);
        let c = |v: f64, s: &Side| v.clamp(s.lo, s.hi);
        let point = SchedulingPoint {
            omega_ax: c(measured.omega_ax, &sides[0]),
            omega_ay: c(measured.omega_ay, &sides[1]),
            theta: c(measured.theta, &sides[2]),
        };
        let clamped = point.omega_ax != measured.omega_ax
            || point.omega_ay != measured.omega_ay
            || (sides[2].scheduled() && point.theta != measured.theta);
        Some(Schedule { point, measured, clamped })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{ScheduledStateFeedback, Scheduling, sampled_update};
    use nalgebra::Vector3;

    /// Deterministic pseudo-random numbers in [-1, 1).
    fn rng(seed: &mut u64) -> f64 {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    fn random_case(seed: &mut u64) -> (ControllerState, Measurement, RateCommand) {
        let xc = ControllerState::new(rng(seed) * 0.3, 0.0, rng(seed) * 0.3, 0.0);
        let m = Measurement {
            omega_ey: rng(seed) * 0.2,
            omega_ez: rng(seed) * 0.2,
            // out to 1.6 times the paper's box, so clamping is exercised too
            base_omega: Vector3::new(rng(seed) * 0.8, rng(seed) * 0.8, rng(seed) * 0.8),
            psi: rng(seed) * 3.0,
            theta: rng(seed) * 0.5,
        };
        let cmd = RateCommand { omega_ey: rng(seed) * 0.1, omega_ez: rng(seed) * 0.1 };
        (xc, m, cmd)
    }

    fn same(a: &Torques, b: &Torques) -> bool {
        a.elevation.to_bits() == b.elevation.to_bits() && a.azimuth.to_bits() == b.azimuth.to_bits()
    }

    /// The limits of the tests: none, and torque limits that the random cases often exceed.
    fn limit_cases() -> [(Limits, crate::control::MotorLimit); 2] {
        [
            (Limits::default(), crate::control::MotorLimit::default()),
            (
                Limits { torque_max: Some([3.0, 5.0]), gyro_max: DEFAULT_GYRO_MAX },
                crate::control::MotorLimit { elevation: Some(3.0), azimuth: Some(5.0) },
            ),
        ]
    }

    /// In f64 the law is the simulator's sampled controller, bit for bit, for the state feedback
    /// over 1, 2, 4 and 8 vertices and for the PI, without and with a torque limit (the limited
    /// torque and the anti-windup's next state).
    #[test]
    fn f64_law_is_the_simulators_controller_bit_for_bit() {
        let paper = ScheduledStateFeedback::paper_eq48(Scheduling::Exact);
        let model =
            crate::lpv::LpvModel::new(crate::model::GimbalParams::paper(), crate::lpv::LpvForm::Paper);
        let boxes = [
            crate::lpv::SchedulingBox::fixed_theta(0.0, 0.0, 0.1),
            crate::lpv::SchedulingBox::fixed_theta(0.0, 0.4, 0.1),
            crate::lpv::SchedulingBox {
                omega_ax0: 0.5,
                omega_ay0: 0.3,
                theta: crate::lpv::ThetaRange { min: -0.2, max: 0.4 },
            },
        ];
        let mut controllers = vec![paper.clone()];
        for b in boxes {
            let poly = model.polytope(&b).unwrap();
            let gains = (0..poly.len()).map(|j| paper.gains()[j % 4] * (1.0 + 0.1 * j as f64)).collect();
            controllers.push(ScheduledStateFeedback::new("t", gains, poly, Scheduling::Exact).unwrap());
        }
        let ts = 1.0 / 1000.0;
        let mut seed = 7;
        let mut held = 0;
        for (limits, motor) in limit_cases() {
            for c in &controllers {
                let law = SampledLaw::scheduled(c, ts).unwrap().with_limits(limits);
                let law = ExportedController::new("x", law, Precision::F64);
                for _ in 0..2000 {
                    let (xc, m, cmd) = random_case(&mut seed);
                    let (u0, n0) = sampled_update(c, &xc, &m, &cmd, ts, &motor);
                    let (u1, n1) = sampled_update(&law, &xc, &m, &cmd, ts, &motor);
                    assert!(same(&motor.apply(u0), &u1), "{u0:?} vs {u1:?}");
                    assert_eq!(n0.map(f64::to_bits), n1.map(f64::to_bits));
                    assert_eq!(c.schedule(&m), law.schedule(&m));
                    held += usize::from(n0[0] == xc[0]) + usize::from(n0[2] == xc[2]);
                }
            }
            let pi = Pi::paper();
            let law =
                ExportedController::new("x", SampledLaw::pi(&pi, ts).with_limits(limits), Precision::F64);
            for _ in 0..2000 {
                let (xc, m, cmd) = random_case(&mut seed);
                let (u0, n0) = sampled_update(&pi, &xc, &m, &cmd, ts, &motor);
                let (u1, n1) = sampled_update(&law, &xc, &m, &cmd, ts, &motor);
                assert!(same(&motor.apply(u0), &u1));
                assert_eq!(n0.map(f64::to_bits), n1.map(f64::to_bits));
                held += usize::from(n0[0] == xc[0]) + usize::from(n0[2] == xc[2]);
            }
        }
        // the anti-windup acted in many of the limited cases
        assert!(held > 1000, "{held}");
    }

    #[test]
    fn f32_law_is_close_to_f64() {
        let c = ScheduledStateFeedback::paper_eq48(Scheduling::Exact);
        let law = SampledLaw::scheduled(&c, 1e-3).unwrap();
        let mut seed = 3;
        for _ in 0..1000 {
            let (xc, m, cmd) = random_case(&mut seed);
            let (g, cm, b) = inputs_of(&m, &cmd);
            let mut s64 = LawState { z: [xc[0], xc[2]], zc: [0.0; 2] };
            let mut s32 = LawState { z: [xc[0] as f32, xc[2] as f32], zc: [0.0; 2] };
            let (u64, _) = law.step(&mut s64, g, cm, b);
            let (u32, _) = law.step(&mut s32, g.map(f32::of), cm.map(f32::of), b.map(f32::of));
            for r in 0..2 {
                let scale = 140.0 * 0.5; // |K| |x| at most
                assert!((u64[r] - u32[r] as f64).abs() < 1e-6 * scale, "{u64:?} {u32:?}");
            }
        }
    }

    /// Issue #23's f32 integrator: a constant error of 2e-5 rad/s for 10 minutes at 1 kHz (600,000
    /// samples) from z0 = 0, 0.1 and 1 integrates to within 1e-3 relative of the exact 0.012 rad
    /// (without the compensation: 0.7 %, 11.8 % and 100 % lost).
    #[test]
    fn f32_integral_over_ten_minutes_is_accurate() {
        let c = ScheduledStateFeedback::paper_eq48(Scheduling::Exact);
        let law = SampledLaw::scheduled(&c, 1e-3).unwrap();
        let e = 2e-5f32;
        let exact = 600_000.0 * f64::from(e) * f64::from(1e-3f32);
        for z0 in [0.0f32, 0.1, 1.0] {
            let mut s = LawState { z: [z0, -z0], zc: [0.0; 2] };
            for _ in 0..600_000 {
                let (_, st) = law.step(&mut s, [e, e], [0.0; 2], [0.0; 3]);
                assert_eq!(st, Status::Ok);
            }
            for (a, z) in s.z.iter().enumerate() {
                let got = f64::from(*z) - f64::from([z0, -z0][a]);
                let rel = (got - exact).abs() / exact;
                assert!(
                    rel < 1e-3,
                    "z0 = {z0}: integral {got} rad, exact {exact} rad, relative error {rel:e}"
                );
            }
        }
    }

    /// Faults never latch: one sample of 1e6 rad/s, of NaN (gyro, command, scheduling input) or of
    /// inf gives zero torque and the fault's status and leaves the state as it was; the torques
    /// afterwards are those of the run without the bad sample (the documented hold policy: the
    /// dropped sample is not integrated), bit for bit, whatever the bad value was.
    #[test]
    fn faults_hold_the_state_and_do_not_latch() {
        let c = ScheduledStateFeedback::paper_eq48(Scheduling::Exact);
        for limits in [Limits::default(), Limits { torque_max: Some([0.5, 0.5]), gyro_max: 10.0 }] {
            let law = SampledLaw::scheduled(&c, 1e-3).unwrap().with_limits(limits);
            let input = |k: usize| {
                let t = k as f64 * 1e-3;
                ([0.01 * (3.0 * t).sin(), -0.02 * t.cos()], [0.005, 0.0], [0.3 * t.sin(), -0.2, 0.0])
            };
            type Bad = (usize, [f64; 2], [f64; 2], [f64; 3], Status);
            let bad: [Bad; 5] = [
                (0, [1e6, 0.0], [0.0; 2], [0.0; 3], Status::GyroFault),
                (0, [0.0, f64::NAN], [0.0; 2], [0.0; 3], Status::GyroFault),
                (0, [0.0, f64::NEG_INFINITY], [0.0; 2], [0.0; 3], Status::GyroFault),
                (1, [0.0; 2], [f64::NAN, 0.0], [0.0; 3], Status::InputFault),
                (2, [0.0; 2], [0.0; 2], [0.0, f64::INFINITY, 0.0], Status::InputFault),
            ];
            // the reference: the same inputs without sample 500 (dropped)
            let mut reference = LawState::<f64>::default();
            let mut want = vec![];
            for k in 0..1000 {
                let (g, m, b) = input(k);
                if k != 500 {
                    want.push(law.step(&mut reference, g, m, b).0);
                } else {
                    want.push([0.0; 2]);
                }
            }
            for (which, g_bad, m_bad, b_bad, status) in bad {
                let mut s = LawState::<f64>::default();
                for (k, want_k) in want.iter().enumerate() {
                    let (mut g, mut m, mut b) = input(k);
                    if k == 500 {
                        match which {
                            0 => g = g_bad,
                            1 => m = m_bad,
                            _ => b = b_bad,
                        }
                    }
                    let before = s;
                    let (u, st) = law.step(&mut s, g, m, b);
                    assert!(s.z.iter().all(|z| z.is_finite()));
                    if k == 500 {
                        assert_eq!(st, status);
                        assert_eq!(s, before, "the state is held");
                        assert_eq!(u, [0.0; 2], "the safe torque is zero");
                    } else {
                        assert!(!st.is_fault());
                        assert_eq!(u.map(f64::to_bits), want_k.map(f64::to_bits), "sample {k}");
                    }
                }
            }
        }
    }

    /// Bumpless transfer: after `bumpless` the next step with the same inputs outputs the given
    /// torque (to rounding), in f64 and f32, for the state feedback and the PI; a singular
    /// integrator gain or a non-finite request is refused without touching the state.
    #[test]
    fn bumpless_transfer_starts_from_the_given_torque() {
        let c = ScheduledStateFeedback::paper_eq48(Scheduling::Exact);
        let laws = [SampledLaw::scheduled(&c, 1e-3).unwrap(), SampledLaw::pi(&Pi::paper(), 1e-3)];
        for law in &laws {
            let (g, m, b) = ([0.01, -0.02], [0.003, 0.001], [0.2, -0.4, 0.0]);
            for u0 in [[0.7, -0.3], [0.0, 0.0], [-1.5, 1.2]] {
                let mut s = LawState::<f64>::default();
                assert_eq!(law.bumpless(&mut s, u0, g, m, b), Status::Ok);
                let (u, _) = law.step(&mut s, g, m, b);
                for a in 0..2 {
                    assert!((u[a] - u0[a]).abs() <= 1e-12, "{u:?} vs {u0:?}");
                }
                let mut s = LawState::<f32>::default();
                let f = |v: [f64; 2]| v.map(|x| x as f32);
                let b32 = b.map(|x| x as f32);
                assert_eq!(law.bumpless(&mut s, f(u0), f(g), f(m), b32), Status::Ok);
                let (u, _) = law.step(&mut s, f(g), f(m), b32);
                for a in 0..2 {
                    assert!((u[a] as f64 - u0[a]).abs() <= 1e-5, "{u:?} vs {u0:?}");
                }
            }
            let mut s = LawState { z: [0.25, 0.5], zc: [0.0; 2] };
            assert_eq!(law.bumpless(&mut s, [f64::NAN, 0.0], g, m, b), Status::InputFault);
            assert_eq!(law.bumpless(&mut s, [0.0, 0.0], [f64::NAN, 0.0], m, b), Status::GyroFault);
            assert_eq!(law.set_state(&mut s, [f64::INFINITY, 0.0]), Status::InputFault);
            assert_eq!(s.z, [0.25, 0.5]);
        }
        let zero_gain = SampledLaw { kind: LawKind::Pi { kp: [1.0; 2], zero: [0.0; 2] }, ..laws[1].clone() };
        let mut s = LawState::<f64>::default();
        assert_eq!(zero_gain.bumpless(&mut s, [1.0, 1.0], [0.0; 2], [0.0; 2], [0.0; 3]), Status::Singular);
    }

    /// A whole sampled-data closed loop with the exported law in f64 is the simulator's run with
    /// its own controller, bit for bit (trajectory and metrics), without and with a torque limit
    /// that the run hits.
    #[test]
    fn closed_loop_with_the_f64_law_is_identical() {
        let c = ScheduledStateFeedback::paper_eq48(Scheduling::Exact);
        for (limits, motor) in [
            limit_cases()[0],
            (
                Limits { torque_max: Some([0.2, 0.3]), gyro_max: DEFAULT_GYRO_MAX },
                crate::control::MotorLimit { elevation: Some(0.2), azimuth: Some(0.3) },
            ),
        ] {
            let mut e = crate::sim::paper_experiment(crate::control::Channel::Pitch);
            e.sampling = crate::control::Sampling::Sampled { rate_hz: 1000.0 };
            e.scenario.timing = crate::sim::Timing::new(3.0, 1e-4, 10).unwrap();
            e.hardware.motor_limit = motor;
            let law = SampledLaw::scheduled(&c, 1e-3).unwrap().with_limits(limits);
            let law = ExportedController::new("ftb", law, Precision::F64);
            let a = crate::sim::run_experiment(&e, &c).unwrap();
            let b = crate::sim::run_experiment(&e, &law).unwrap();
            assert_eq!(a.trajectory, b.trajectory);
            assert_eq!(a.metrics, b.metrics);
            if limits.torque_max.is_some() {
                assert!(a.metrics.saturated_steps > 0, "the limit is hit");
            }
        }
    }

    #[test]
    fn paper_weights_are_refused() {
        let c = ScheduledStateFeedback::paper_eq48(Scheduling::Paper);
        let e = SampledLaw::scheduled(&c, 1e-3).unwrap_err();
        assert!(e.to_string().contains("exact convex weights"), "{e}");
    }
}
