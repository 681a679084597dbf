//! Time signals that drive an open-loop run: sums of sinusoids for the base rates and the motor
//! torques, each with its exact time derivative.

use crate::model::{BaseSample, Torques};
use nalgebra::Vector3;
use std::f64::consts::TAU;

/// One sinusoid `amplitude * sin(2 pi frequency_hz t + phase)`, in the unit of the signal it
/// belongs to (rad/s for base rates, N m for torques).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sine {
    /// Amplitude, in the signal's unit.
    pub amplitude: f64,
    /// Frequency, Hz (>= 0).
    pub frequency_hz: f64,
    /// Phase at t = 0, rad.
    pub phase: f64,
}

impl Sine {
    /// The value and its exact time derivative at `t` (s).
    #[inline]
    pub(crate) fn value_and_rate(&self, t: f64) -> (f64, f64) {
        let w = TAU * self.frequency_hz;
        let (s, c) = (w * t + self.phase).sin_cos();
        (self.amplitude * s, self.amplitude * w * c)
    }
}

/// A constant plus a sum of sinusoids.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Signal {
    /// Constant part, in the signal's unit.
    pub constant: f64,
    /// Sinusoidal parts.
    pub sines: Vec<Sine>,
}

impl Signal {
    /// A signal that is zero at all times.
    pub fn zero() -> Self {
        Signal::default()
    }

    /// A constant signal.
    pub fn constant(value: f64) -> Self {
        Signal { constant: value, sines: Vec::new() }
    }

    /// A sum of sinusoids with no constant part.
    pub fn sines(sines: Vec<Sine>) -> Self {
        Signal { constant: 0.0, sines }
    }

    /// The value and its exact time derivative at `t` (s). Does not allocate.
    #[inline]
    pub(crate) fn value_and_rate(&self, t: f64) -> (f64, f64) {
        let mut v = self.constant;
        let mut d = 0.0;
        for s in &self.sines {
            let (sv, sd) = s.value_and_rate(t);
            v += sv;
            d += sd;
        }
        (v, d)
    }

    /// The value at `t` (s).
    #[inline]
    pub(crate) fn value(&self, t: f64) -> f64 {
        self.value_and_rate(t).0
    }

    /// The highest frequency present, Hz (0 for a constant signal).
    pub fn max_frequency_hz(&self) -> f64 {
        self.sines.iter().map(|s| s.frequency_hz).fold(0.0, f64::max)
    }
}

/// The base's angular velocity omega_B = (p, q, r) in base coordinates, each component a
/// [`Signal`] in rad/s.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BaseMotion {
    /// Roll rate p about x_B, rad/s.
    pub p: Signal,
    /// Pitch rate q about y_B, rad/s.
    pub q: Signal,
    /// Yaw rate r about z_B, rad/s.
    pub r: Signal,
}

impl BaseMotion {
    /// A base at rest.
    pub fn still() -> Self {
        BaseMotion::default()
    }

    /// omega_B and its exact derivative at `t` (s).
    #[inline]
    pub(crate) fn sample(&self, t: f64) -> BaseSample {
        let (p, p_dot) = self.p.value_and_rate(t);
        let (q, q_dot) = self.q.value_and_rate(t);
        let (r, r_dot) = self.r.value_and_rate(t);
        BaseSample { omega: Vector3::new(p, q, r), omega_dot: Vector3::new(p_dot, q_dot, r_dot) }
    }

    /// The three components with their names as written in a scenario file (`base.p`, ...).
    pub fn components(&self) -> [(&'static str, &Signal); 3] {
        [("base.p", &self.p), ("base.q", &self.q), ("base.r", &self.r)]
    }
}

/// Open-loop motor torques, each a [`Signal`] in N m.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TorqueProfile {
    /// Elevation motor torque T_elMotor, N m.
    pub elevation: Signal,
    /// Azimuth motor torque T_azMotor, N m.
    pub azimuth: Signal,
}

impl TorqueProfile {
    /// No torque at all.
    pub fn zero() -> Self {
        TorqueProfile::default()
    }

    /// The torques at `t` (s).
    #[inline]
    pub(crate) fn at(&self, t: f64) -> Torques {
        Torques { elevation: self.elevation.value(t), azimuth: self.azimuth.value(t) }
    }

    /// The two components with their names as written in a scenario file.
    pub fn components(&self) -> [(&'static str, &Signal); 2] {
        [("torque.elevation", &self.elevation), ("torque.azimuth", &self.azimuth)]
    }
}

/// A [`Signal`] evaluated on the fixed grid t_j = j * step without calling sin/cos at each point:
/// each sinusoid's phasor (cos, sin) is rotated by a precomputed angle per point and recomputed
/// exactly by [`GridSignal::resync`], which a driver calls every few hundred points so that the
/// rounding error stays within a few 1e-12 of the amplitude, no more than that of the direct
/// formula's argument w t.
#[derive(Debug, Clone)]
pub(crate) struct GridSignal {
    constant: f64,
    oscillators: Vec<Oscillator>,
}

#[derive(Debug, Clone, Copy)]
struct Oscillator {
    amplitude: f64,
    omega: f64,
    phase: f64,
    /// cos and sin of the rotation per grid point.
    rot: (f64, f64),
    /// cos and sin of the current angle.
    now: (f64, f64),
}

impl GridSignal {
    /// Starts at t = 0 on a grid of spacing `step` (s).
    pub(crate) fn new(signal: &Signal, step: f64) -> Self {
        let oscillators = signal
            .sines
            .iter()
            .map(|s| {
                let omega = TAU * s.frequency_hz;
                let (rs, rc) = (omega * step).sin_cos();
                let (ns, nc) = s.phase.sin_cos();
                Oscillator { amplitude: s.amplitude, omega, phase: s.phase, rot: (rc, rs), now: (nc, ns) }
            })
            .collect();
        GridSignal { constant: signal.constant, oscillators }
    }

    /// The value and its derivative at the current grid point.
    #[inline]
    pub(crate) fn value_and_rate(&self) -> (f64, f64) {
        let mut v = self.constant;
        let mut d = 0.0;
        for o in &self.oscillators {
            v += o.amplitude * o.now.1;
            d += o.amplitude * o.omega * o.now.0;
        }
        (v, d)
    }

    /// Moves to the next grid point.
    #[inline]
    pub(crate) fn advance(&mut self) {
        for o in &mut self.oscillators {
            let ((c, s), (rc, rs)) = (o.now, o.rot);
            o.now = (c * rc - s * rs, s * rc + c * rs);
        }
    }

    /// Sets the phasors exactly for time `t` (s), as [`Signal::value_and_rate`] computes them.
    pub(crate) fn resync(&mut self, t: f64) {
        for o in &mut self.oscillators {
            let (s, c) = (o.omega * t + o.phase).sin_cos();
            o.now = (c, s);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_signal_tracks_the_exact_one() {
        let s = Signal {
            constant: -0.1,
            sines: vec![
                Sine { amplitude: 1.0, frequency_hz: 500.0, phase: 0.3 },
                Sine { amplitude: 0.5, frequency_hz: 3.0, phase: 0.0 },
                Sine { amplitude: 2.0, frequency_hz: 0.0, phase: 1.0 },
            ],
        };
        let step = 0.5e-4;
        let mut g = GridSignal::new(&s, step);
        let mut worst = (0.0f64, 0.0f64);
        for j in 0..260_000u64 {
            let t = j as f64 * step;
            let (v, d) = g.value_and_rate();
            let (ve, de) = s.value_and_rate(t);
            worst = (worst.0.max((v - ve).abs()), worst.1.max((d - de).abs() / (TAU * 500.0)));
            if j % 1024 == 1023 {
                g.resync((j + 1) as f64 * step);
            } else {
                g.advance();
            }
        }
        // The direct formula is no more exact: at 500 Hz and t = 13 s the rounding of its argument
        // w t alone is 4e4 * 1.1e-16 = 5e-12 rad.
        assert!(worst.0 < 5e-11 && worst.1 < 5e-11, "{worst:?}");
    }

    #[test]
    fn derivative_is_exact() {
        let s = Signal {
            constant: 0.3,
            sines: vec![
                Sine { amplitude: 2.0, frequency_hz: 3.0, phase: 0.4 },
                Sine { amplitude: -0.5, frequency_hz: 0.0, phase: 1.0 },
                Sine { amplitude: 1.5, frequency_hz: 7.5, phase: -2.0 },
            ],
        };
        for &t in &[0.0, 0.123, 1.7, 12.9] {
            let h = 1e-6;
            let numeric = (s.value(t + h) - s.value(t - h)) / (2.0 * h);
            let (_, exact) = s.value_and_rate(t);
            assert!((numeric - exact).abs() < 1e-6 * exact.abs().max(1.0), "{numeric} vs {exact}");
        }
        assert_eq!(s.max_frequency_hz(), 7.5);
    }

    #[test]
    fn paper_base_motion() {
        // p = 3 sin(6 pi t) deg/s: at t = 1/12 s the sine peaks.
        let a = 3f64.to_radians();
        let base = BaseMotion {
            p: Signal::sines(vec![Sine { amplitude: a, frequency_hz: 3.0, phase: 0.0 }]),
            ..BaseMotion::still()
        };
        let b = base.sample(1.0 / 12.0);
        assert!((b.omega.x - a).abs() < 1e-15);
        assert!(b.omega_dot.x.abs() < 1e-12);
        assert_eq!(b.omega.y, 0.0);
    }
}
