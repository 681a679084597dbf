//! The hardware between plant and controller: rate gyros on the payload and on the base, the
//! joint encoders, and the motors' torque limit.
//!
//! Gyro model, per axis: `y = F(s)[omega] + drift + n`, where `F(s) = 1/(tau s + 1)` with
//! `tau = 1/(2 pi bandwidth_hz)` when a bandwidth is given (identity otherwise), `drift` is a
//! constant bias and `n` white noise of one-sided density `noise_density` in (rad/s)/sqrt(Hz),
//! realised as a zero-order-held Gaussian sequence of standard deviation
//! `noise_density / sqrt(dt_noise)` where `dt_noise` is the interval at which a new sample is drawn
//! (the integration step, or the controller's sample period in sampled-data runs). The noise is
//! deterministic: a seeded generator, one stream per channel.

use crate::error::{Error, Result};
use crate::model::Torques;
use crate::rng::SplitMix64;
use serde::{Deserialize, Serialize};

/// One rate gyro axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct GyroModel {
    /// Constant drift (bias), rad/s.
    #[serde(default)]
    pub drift: f64,
    /// White-noise density, (rad/s)/sqrt(Hz); 0 = no noise.
    #[serde(default)]
    pub noise_density: f64,
    /// First-order bandwidth, Hz; `None` = ideal (infinite bandwidth).
    #[serde(default)]
    pub bandwidth_hz: Option<f64>,
}

impl GyroModel {
    /// An ideal gyro.
    pub(crate) const IDEAL: GyroModel = GyroModel { drift: 0.0, noise_density: 0.0, bandwidth_hz: None };

    /// A gyro with only a constant drift, rad/s.
    pub(crate) fn with_drift(drift: f64) -> Self {
        GyroModel { drift, ..GyroModel::IDEAL }
    }

    /// Checks the values; `field` names the gyro in error messages.
    pub(crate) fn validate(&self, field: &str) -> Result<()> {
        if !self.drift.is_finite() {
            return Err(Error::input(None, format!("{field}.drift"), "must be finite"));
        }
        if !(self.noise_density.is_finite() && self.noise_density >= 0.0) {
            return Err(Error::input(
                None,
                format!("{field}.noise_density"),
                format!("must be >= 0, got {}", self.noise_density),
            ));
        }
        if let Some(b) = self.bandwidth_hz
            && !(b.is_finite() && b > 0.0)
        {
            return Err(Error::input(None, format!("{field}.bandwidth_hz"), format!("must be > 0, got {b}")));
        }
        Ok(())
    }

    /// The first-order filter's time constant, s, if the gyro has a finite bandwidth.
    pub(crate) fn tau(&self) -> Option<f64> {
        self.bandwidth_hz.map(|b| 1.0 / (2.0 * std::f64::consts::PI * b))
    }

    /// The derivative of the filter state `f` driven by the true rate (zero without bandwidth: the
    /// state is then unused).
    #[inline]
    pub(crate) fn filter_derivative(&self, f: f64, true_rate: f64) -> f64 {
        match self.tau() {
            Some(tau) => (true_rate - f) / tau,
            None => 0.0,
        }
    }

    /// The gyro's output given its filter state `f`, the true rate and one standard-normal sample.
    #[inline]
    pub(crate) fn output(&self, f: f64, true_rate: f64, std_normal: f64, dt_noise: f64) -> f64 {
        let sensed = if self.bandwidth_hz.is_some() { f } else { true_rate };
        let noise =
            if self.noise_density > 0.0 { self.noise_density / dt_noise.sqrt() * std_normal } else { 0.0 };
        sensed + self.drift + noise
    }
}

/// The two payload rate gyros (on the inner gimbal, about y_E and z_E).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PayloadGyros {
    /// About y_E (pitch, omega_ey).
    pub pitch: GyroModel,
    /// About z_E (yaw, omega_ez).
    pub yaw: GyroModel,
}

/// Joint encoders.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Encoders {
    /// Quantisation step, rad; 0 = ideal.
    #[serde(default)]
    pub resolution: f64,
}

impl Encoders {
    /// The encoder reading of an angle.
    #[inline]
    pub(crate) fn read(&self, angle: f64) -> f64 {
        if self.resolution > 0.0 { (angle / self.resolution).round() * self.resolution } else { angle }
    }
}

/// Motor torque limits (saturation), N m; `None` = unlimited.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct MotorLimit {
    /// Elevation motor, N m.
    #[serde(default)]
    pub elevation: Option<f64>,
    /// Azimuth motor, N m.
    #[serde(default)]
    pub azimuth: Option<f64>,
}

impl MotorLimit {
    /// The torques after saturation.
    #[inline]
    pub(crate) fn apply(&self, u: Torques) -> Torques {
        let sat = |v: f64, l: Option<f64>| match l {
            Some(l) => v.clamp(-l, l),
            None => v,
        };
        Torques { elevation: sat(u.elevation, self.elevation), azimuth: sat(u.azimuth, self.azimuth) }
    }

    /// Whether a torque pair is at (or beyond) a limit.
    pub(crate) fn saturated(&self, u: &Torques) -> bool {
        self.elevation.is_some_and(|l| u.elevation.abs() >= l)
            || self.azimuth.is_some_and(|l| u.azimuth.abs() >= l)
    }

    /// Anti-windup of a sampled-data controller by conditional integration: `next` is the state
    /// after a forward-Euler step from `xc`; on each limited axis whose unlimited torque `u` is
    /// beyond the limit and whose integrator would push it further, that integrator keeps its
    /// value from `xc` (elevation: slot 0, z_y; azimuth: slot 2, z_z). `slope` is du/dz of the
    /// axis' own integrator (the diagonal z gain), `e` what it integrates. See [`integrates`].
    #[inline]
    pub(crate) fn hold_integrators(
        &self,
        next: &mut super::ControllerState,
        xc: &super::ControllerState,
        u: &Torques,
        slope: [f64; 2],
        e: [f64; 2],
    ) {
        let u = [u.elevation, u.azimuth];
        for (a, l) in [self.elevation, self.azimuth].into_iter().enumerate() {
            if let Some(l) = l
                && !integrates(u[a], l, slope[a], e[a], 0.0)
            {
                next[2 * a] = xc[2 * a];
            }
        }
    }
}

/// Conditional integration (anti-windup), one axis: whether its integrator may take this sample's
/// step. It may not when the unlimited torque `u` is beyond the limit `max` (strictly) and the
/// step would push `u` further out: `slope * e` (du/dz times the integrator's input) has the sign
/// of `u`. The one rule of the simulator's sampled controllers and of the exported code (generic
/// so that the f32 law uses it in f32).
#[inline]
pub fn integrates<T>(u: T, max: T, slope: T, e: T, zero: T) -> bool
where
    T: Copy + PartialOrd + std::ops::Neg<Output = T> + std::ops::Mul<Output = T>,
{
    let push = slope * e;
    !((u > max && push > zero) || (u < -max && push < zero))
}

/// All the hardware of a closed-loop run.
///
/// Anti-windup: a continuous-time controller's integrators keep integrating the error while the
/// motor saturates, as in the paper's (unsaturated) setting; a sampled-data controller integrates
/// conditionally (`MotorLimit::hold_integrators`), as the exported code does.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Hardware {
    /// Payload rate gyros.
    #[serde(default)]
    pub payload_gyros: PayloadGyros,
    /// Base rate gyro, the same model on each of p, q, r.
    #[serde(default)]
    pub base_gyro: GyroModel,
    /// Joint encoders (both joints).
    #[serde(default)]
    pub encoders: Encoders,
    /// Motor torque limits.
    #[serde(default)]
    pub motor_limit: MotorLimit,
    /// Seed of the sensor noise.
    #[serde(default)]
    pub noise_seed: u64,
}

/// The paper's payload gyro drift, 15 deg/h, in rad/s.
pub(crate) const PAPER_GYRO_DRIFT: f64 = 15.0 / 3600.0 * std::f64::consts::PI / 180.0;

impl Hardware {
    /// Ideal sensors and unlimited motors.
    pub fn ideal() -> Self {
        Hardware::default()
    }

    /// The paper's sec. 4: payload rate gyros with a constant drift of 15 deg/h (same sign on both),
    /// everything else ideal.
    pub(crate) fn paper() -> Self {
        Hardware {
            payload_gyros: PayloadGyros {
                pitch: GyroModel::with_drift(PAPER_GYRO_DRIFT),
                yaw: GyroModel::with_drift(PAPER_GYRO_DRIFT),
            },
            ..Hardware::default()
        }
    }

    /// Checks every value.
    pub(crate) fn validate(&self) -> Result<()> {
        self.payload_gyros.pitch.validate("sensors.payload_gyros.pitch")?;
        self.payload_gyros.yaw.validate("sensors.payload_gyros.yaw")?;
        self.base_gyro.validate("sensors.base_gyro")?;
        if !(self.encoders.resolution.is_finite() && self.encoders.resolution >= 0.0) {
            return Err(Error::input(None, "sensors.encoders.resolution", "must be >= 0"));
        }
        for (f, l) in [("elevation", self.motor_limit.elevation), ("azimuth", self.motor_limit.azimuth)] {
            if let Some(l) = l
                && !(l.is_finite() && l > 0.0)
            {
                return Err(Error::input(
                    None,
                    format!("sensors.motor_limit.{f}"),
                    format!("must be > 0, got {l}"),
                ));
            }
        }
        Ok(())
    }

    /// Whether any channel draws noise.
    pub(crate) fn has_noise(&self) -> bool {
        self.payload_gyros.pitch.noise_density > 0.0
            || self.payload_gyros.yaw.noise_density > 0.0
            || self.base_gyro.noise_density > 0.0
    }
}

/// A deterministic source of standard-normal samples: the SplitMix64 sequence (Steele, Lea and
/// Flood 2014) for uniform 64-bit words, turned into normals by the Box-Muller transform.
#[derive(Debug, Clone)]
pub struct NoiseSource {
    bits: SplitMix64,
    spare: Option<f64>,
}

impl NoiseSource {
    /// A source for one channel: `stream` separates channels that share a seed.
    pub(crate) fn new(seed: u64, stream: u64) -> Self {
        let mut bits = SplitMix64::new(seed ^ stream.wrapping_mul(0xD1B5_4A32_D192_ED03));
        // decorrelate nearby seeds
        bits.next_u64();
        NoiseSource { bits, spare: None }
    }

    /// The next 64-bit word.
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.bits.next_u64()
    }

    /// A uniform sample in (0, 1].
    fn uniform_open0(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 1.0) * (1.0 / (1u64 << 53) as f64)
    }

    /// The next standard-normal sample.
    pub(crate) fn standard_normal(&mut self) -> f64 {
        if let Some(v) = self.spare.take() {
            return v;
        }
        let (u1, u2) = (self.uniform_open0(), self.uniform_open0());
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (2.0 * std::f64::consts::PI * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_drift_is_15_deg_per_hour() {
        assert!((PAPER_GYRO_DRIFT.to_degrees() * 3600.0 - 15.0).abs() < 1e-12);
        let h = Hardware::paper();
        h.validate().unwrap();
        let g = h.payload_gyros.pitch;
        assert_eq!(g.output(0.0, 0.1, 0.0, 1e-3), 0.1 + PAPER_GYRO_DRIFT);
    }

    #[test]
    fn noise_is_deterministic_and_standard() {
        let mut a = NoiseSource::new(42, 1);
        let mut b = NoiseSource::new(42, 1);
        let mut c = NoiseSource::new(42, 2);
        let n = 200_000;
        let (mut sum, mut sq, mut same_c) = (0.0, 0.0, 0);
        for _ in 0..n {
            let (x, y, z) = (a.standard_normal(), b.standard_normal(), c.standard_normal());
            assert_eq!(x, y);
            if x == z {
                same_c += 1;
            }
            sum += x;
            sq += x * x;
        }
        let mean = sum / n as f64;
        let var = sq / n as f64 - mean * mean;
        assert!(mean.abs() < 0.01 && (var - 1.0).abs() < 0.02, "mean {mean} var {var}");
        assert!(same_c < 10);
    }

    #[test]
    fn first_order_gyro_filter() {
        let g = GyroModel { bandwidth_hz: Some(100.0), ..GyroModel::IDEAL };
        let tau = g.tau().unwrap();
        // step response of the filter with forward Euler at dt << tau: 63 % after one tau
        let (dt, mut f) = (tau / 1000.0, 0.0);
        for _ in 0..1000 {
            f += dt * g.filter_derivative(f, 1.0);
        }
        assert!((f - (1.0 - (-1.0f64).exp())).abs() < 1e-3, "{f}");
        assert_eq!(g.output(f, 1.0, 0.0, dt), f);
    }

    #[test]
    fn motor_limit_and_encoders() {
        let l = MotorLimit { elevation: Some(1.0), azimuth: None };
        let u = l.apply(Torques { elevation: -3.0, azimuth: 5.0 });
        assert_eq!((u.elevation, u.azimuth), (-1.0, 5.0));
        assert!(l.saturated(&u));
        let e = Encoders { resolution: 0.01 };
        assert!((e.read(0.123) - 0.12).abs() < 1e-12);
        assert_eq!(Encoders::default().read(0.123), 0.123);
    }
}
