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
use std::ops::{Add, Div, Mul, Sub};

/// The arithmetic the law runs in: f64 or f32 (IEEE binary64/binary32, no fused multiply-add).
pub trait Real:
    Copy + PartialOrd + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self>
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// The nearest value of this type.
    fn of(v: f64) -> Self;
    /// Widened to f64 (exact).
    fn wide(self) -> f64;
}

impl Real for f64 {
    const ZERO: f64 = 0.0;
    const ONE: f64 = 1.0;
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
    pub fn scheduled(&self) -> bool {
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

/// A sampled-data law: its constants and the sample period.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledLaw {
    /// The constants.
    pub kind: LawKind,
    /// The sample period Ts, s.
    pub ts: f64,
}

impl SampledLaw {
    /// The law of a gain-scheduled design with the exact weights, at period `ts`.
    pub fn scheduled(c: &ScheduledStateFeedback, ts: f64) -> Result<Self> {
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
        Ok(SampledLaw { kind: LawKind::Scheduled { gains, sides }, ts })
    }

    /// The law of a PI at period `ts`.
    pub fn pi(p: &Pi, ts: f64) -> Self {
        SampledLaw { kind: LawKind::Pi { kp: p.kp(), zero: p.zero() }, ts }
    }

    /// Whether theta is an input (a design over a theta range).
    pub fn schedules_theta(&self) -> bool {
        matches!(&self.kind, LawKind::Scheduled { sides, .. } if sides[2].scheduled())
    }

    /// One sample: the torques (T_el, T_az) from the state `z` and the inputs, then `z` advanced.
    /// `base` is (omega_ax, omega_ay, theta); theta is read only by a design over a theta range.
    #[inline]
    pub fn step<T: Real>(&self, z: &mut [T; 2], gyro: [T; 2], cmd: [T; 2], base: [T; 3]) -> [T; 2] {
        let ts = T::of(self.ts);
        match &self.kind {
            LawKind::Scheduled { gains, sides } => {
                let e = [gyro[0] - cmd[0], gyro[1] - cmd[1]];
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
                let x = [z[0], e[0], z[1], e[1]];
                let u = [0, 1].map(|r| k[r][0] * x[0] + k[r][1] * x[1] + k[r][2] * x[2] + k[r][3] * x[3]);
                z[0] = z[0] + e[0] * ts;
                z[1] = z[1] + e[1] * ts;
                u
            }
            LawKind::Pi { kp, zero } => {
                let e = [cmd[0] - gyro[0], cmd[1] - gyro[1]];
                let u = [0, 1].map(|a| T::of(kp[a]) * (e[a] + T::of(zero[a]) * z[a]));
                z[0] = z[0] + e[0] * ts;
                z[1] = z[1] + e[1] * ts;
                u
            }
        }
    }
}

/// The law's inputs from a measurement and a command: gyro (omega_ey, omega_ez), cmd, and base =
/// (omega_ax, omega_ay) by eqs 53-54 from the base gyro and the azimuth encoder, with theta from
/// the elevation encoder.
pub fn inputs_of(m: &Measurement, cmd: &RateCommand) -> ([f64; 2], [f64; 2], [f64; 3]) {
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
    pub fn name(&self) -> &'static str {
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

/// The exported controller as a closed-loop [`Controller`]: the law in its precision, sampled. Its
/// internal state keeps z_y in slot 0 and z_z in slot 2, like the simulator's controllers; in f32
/// those hold f32 values exactly.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportedController {
    name: String,
    law: SampledLaw,
    precision: Precision,
}

impl ExportedController {
    /// The law in the given precision.
    pub fn new(name: impl Into<String>, law: SampledLaw, precision: Precision) -> Self {
        ExportedController { name: name.into(), law, precision }
    }

    /// The law.
    pub fn law(&self) -> &SampledLaw {
        &self.law
    }

    fn run(&self, xc: &ControllerState, m: &Measurement, cmd: &RateCommand) -> (Torques, ControllerState) {
        let (gyro, c, base) = inputs_of(m, cmd);
        let (u, z) = match self.precision {
            Precision::F64 => {
                let mut z = [xc[0], xc[2]];
                let u = self.law.step(&mut z, gyro, c, base);
                (u, z)
            }
            Precision::F32 => {
                let mut z = [xc[0] as f32, xc[2] as f32];
                let u = self.law.step(&mut z, gyro.map(f32::of), c.map(f32::of), base.map(f32::of));
                (u.map(f64::from), z.map(f64::from))
            }
        };
        (Torques { elevation: u[0], azimuth: u[1] }, ControllerState::new(z[0], 0.0, z[1], 0.0))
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

    fn sample(
        &self,
        xc: &ControllerState,
        m: &Measurement,
        cmd: &RateCommand,
        _ts: f64,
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

    /// In f64 the law is the simulator's sampled controller, bit for bit, for the state feedback
    /// over 1, 2, 4 and 8 vertices and for the PI.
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
        for c in &controllers {
            let law = ExportedController::new("x", SampledLaw::scheduled(c, ts).unwrap(), Precision::F64);
            for _ in 0..2000 {
                let (xc, m, cmd) = random_case(&mut seed);
                let (u0, n0) = sampled_update(c, &xc, &m, &cmd, ts);
                let (u1, n1) = sampled_update(&law, &xc, &m, &cmd, ts);
                assert!(same(&u0, &u1), "{u0:?} vs {u1:?}");
                assert_eq!(n0.map(f64::to_bits), n1.map(f64::to_bits));
                assert_eq!(c.schedule(&m), law.schedule(&m));
            }
        }
        let pi = Pi::paper();
        let law = ExportedController::new("x", SampledLaw::pi(&pi, ts), Precision::F64);
        for _ in 0..2000 {
            let (xc, m, cmd) = random_case(&mut seed);
            let (u0, n0) = sampled_update(&pi, &xc, &m, &cmd, ts);
            let (u1, n1) = sampled_update(&law, &xc, &m, &cmd, ts);
            assert!(same(&u0, &u1));
            assert_eq!(n0.map(f64::to_bits), n1.map(f64::to_bits));
        }
    }

    #[test]
    fn f32_law_is_close_to_f64() {
        let c = ScheduledStateFeedback::paper_eq48(Scheduling::Exact);
        let law = SampledLaw::scheduled(&c, 1e-3).unwrap();
        let mut seed = 3;
        for _ in 0..1000 {
            let (xc, m, cmd) = random_case(&mut seed);
            let (g, cm, b) = inputs_of(&m, &cmd);
            let mut z64 = [xc[0], xc[2]];
            let mut z32 = [xc[0] as f32, xc[2] as f32];
            let u64 = law.step(&mut z64, g, cm, b);
            let u32 = law.step(&mut z32, g.map(f32::of), cm.map(f32::of), b.map(f32::of));
            for r in 0..2 {
                let scale = 140.0 * 0.5; // |K| |x| at most
                assert!((u64[r] - u32[r] as f64).abs() < 1e-6 * scale, "{u64:?} {u32:?}");
            }
        }
    }

    /// A whole sampled-data closed loop with the exported law in f64 is the simulator's run with
    /// its own controller, bit for bit (trajectory and metrics).
    #[test]
    fn closed_loop_with_the_f64_law_is_identical() {
        let mut e = crate::sim::paper_experiment(crate::control::Channel::Pitch);
        e.sampling = crate::control::Sampling::Sampled { rate_hz: 1000.0 };
        e.scenario.timing = crate::sim::Timing::new(3.0, 1e-4, 10).unwrap();
        let c = ScheduledStateFeedback::paper_eq48(Scheduling::Exact);
        let law = ExportedController::new("ftb", SampledLaw::scheduled(&c, 1e-3).unwrap(), Precision::F64);
        let a = crate::sim::run_experiment(&e, &c).unwrap();
        let b = crate::sim::run_experiment(&e, &law).unwrap();
        assert_eq!(a.trajectory, b.trajectory);
        assert_eq!(a.metrics, b.metrics);
    }

    #[test]
    fn paper_weights_are_refused() {
        let c = ScheduledStateFeedback::paper_eq48(Scheduling::Paper);
        let e = SampledLaw::scheduled(&c, 1e-3).unwrap_err();
        assert!(e.to_string().contains("exact convex weights"), "{e}");
    }
}
