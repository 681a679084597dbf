//! Rate commands: piecewise-linear line-of-sight rate profiles, among them the trapezoidal wave of
//! the paper's Fig. 3.

use super::RateCommand;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// A piecewise-linear rate profile through `(t, value)` breakpoints (s, rad/s), held constant
/// before the first and after the last breakpoint. An empty profile is zero at all times.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RateProfile {
    /// Breakpoints `(t, value)`, strictly increasing in t.
    points: Vec<(f64, f64)>,
}

impl RateProfile {
    /// A profile that is zero at all times.
    pub(crate) fn zero() -> Self {
        RateProfile::default()
    }

    /// A profile through the given breakpoints `(t_s, rad/s)`; times must be finite and strictly
    /// increasing, values finite. `field` names the profile in error messages.
    pub(crate) fn piecewise_linear(field: &str, points: Vec<(f64, f64)>) -> Result<Self> {
        if points.is_empty() {
            return Err(Error::input(
                None,
                format!("{field}.t_s"),
                "is empty: a piecewise-linear command needs at least one (time, rate) point",
            ));
        }
        for (i, &(t, v)) in points.iter().enumerate() {
            if !t.is_finite() || !v.is_finite() {
                return Err(Error::input(
                    None,
                    format!("{field}[{i}]"),
                    format!("must be finite, got ({t}, {v})"),
                ));
            }
            if i > 0 && t <= points[i - 1].0 {
                return Err(Error::input(
                    None,
                    format!("{field}[{i}]"),
                    format!("times must increase strictly, got {} after {}", t, points[i - 1].0),
                ));
            }
        }
        Ok(RateProfile { points })
    }

    /// One period of a trapezoidal wave starting at `delay` (s): ramp 0 -> +peak in `ramp` s, hold
    /// `hold` s, ramp +peak -> -peak in 2 `ramp` s, hold `hold` s, ramp -peak -> 0 in `ramp` s,
    /// then zero. Its integral (the commanded angle) returns to zero at the end of the period,
    /// which lasts `4 ramp + 2 hold`. `peak` in rad/s.
    pub(crate) fn trapezoid_wave(field: &str, peak: f64, ramp: f64, hold: f64, delay: f64) -> Result<Self> {
        if !(ramp.is_finite() && ramp > 0.0) {
            return Err(Error::input(None, format!("{field}.ramp_s"), format!("must be > 0, got {ramp}")));
        }
        if !(hold.is_finite() && hold >= 0.0) {
            return Err(Error::input(None, format!("{field}.hold_s"), format!("must be >= 0, got {hold}")));
        }
        if !(delay.is_finite() && delay >= 0.0) {
            return Err(Error::input(None, format!("{field}.delay_s"), format!("must be >= 0, got {delay}")));
        }
        let mut pts = vec![(delay, 0.0), (delay + ramp, peak)];
        let mut t = delay + ramp;
        if hold > 0.0 {
            t += hold;
            pts.push((t, peak));
        }
        t += 2.0 * ramp;
        pts.push((t, -peak));
        if hold > 0.0 {
            t += hold;
            pts.push((t, -peak));
        }
        pts.push((t + ramp, 0.0));
        RateProfile::piecewise_linear(field, pts)
    }

    /// The breakpoints.
    pub(crate) fn points(&self) -> &[(f64, f64)] {
        &self.points
    }

    /// The value (rad/s) and its time derivative (rad/s^2) at `t`; at a breakpoint the derivative
    /// is the next segment's. Does not allocate.
    #[inline]
    pub(crate) fn value_and_rate(&self, t: f64) -> (f64, f64) {
        let p = &self.points;
        match p.len() {
            0 => return (0.0, 0.0),
            _ if t < p[0].0 => return (p[0].1, 0.0),
            _ => {}
        }
        // index of the segment [p[i], p[i+1]] holding t
        let i = p.partition_point(|&(ti, _)| ti <= t);
        if i >= p.len() {
            return (p[p.len() - 1].1, 0.0);
        }
        let ((t0, v0), (t1, v1)) = (p[i - 1], p[i]);
        let slope = (v1 - v0) / (t1 - t0);
        (v0 + slope * (t - t0), slope)
    }

    /// The value at `t`, rad/s.
    #[inline]
    pub fn value(&self, t: f64) -> f64 {
        self.value_and_rate(t).0
    }

    /// The largest |value|, rad/s.
    pub(crate) fn peak_abs(&self) -> f64 {
        self.points.iter().map(|p| p.1.abs()).fold(0.0, f64::max)
    }
}

/// Which line-of-sight channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Channel {
    /// Pitch: omega_ey, the elevation axis.
    Pitch,
    /// Yaw: omega_ez, the azimuth axis.
    Yaw,
}

impl Channel {
    /// The other channel.
    pub(crate) fn other(self) -> Channel {
        match self {
            Channel::Pitch => Channel::Yaw,
            Channel::Yaw => Channel::Pitch,
        }
    }

    /// `pitch` or `yaw`.
    pub fn as_str(self) -> &'static str {
        match self {
            Channel::Pitch => "pitch",
            Channel::Yaw => "yaw",
        }
    }
}

/// The commanded line-of-sight rates of a run.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CommandProfile {
    /// Commanded omega_ey, rad/s.
    pub pitch: RateProfile,
    /// Commanded omega_ez, rad/s.
    pub yaw: RateProfile,
}

impl CommandProfile {
    /// No command: pure stabilisation.
    pub fn zero() -> Self {
        CommandProfile::default()
    }

    /// `profile` on one channel, zero on the other.
    pub(crate) fn on(channel: Channel, profile: RateProfile) -> Self {
        match channel {
            Channel::Pitch => CommandProfile { pitch: profile, yaw: RateProfile::zero() },
            Channel::Yaw => CommandProfile { pitch: RateProfile::zero(), yaw: profile },
        }
    }

    /// The command and its time derivative at `t`.
    #[inline]
    pub(crate) fn at(&self, t: f64) -> (RateCommand, RateCommand) {
        let (y, y_dot) = self.pitch.value_and_rate(t);
        let (z, z_dot) = self.yaw.value_and_rate(t);
        (RateCommand { omega_ey: y, omega_ez: z }, RateCommand { omega_ey: y_dot, omega_ez: z_dot })
    }

    /// The channel that carries a command, if exactly one does.
    pub(crate) fn commanded_channel(&self) -> Option<Channel> {
        match (self.pitch.peak_abs() > 0.0, self.yaw.peak_abs() > 0.0) {
            (true, false) => Some(Channel::Pitch),
            (false, true) => Some(Channel::Yaw),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trapezoid_wave_shape_and_angle() {
        let p = RateProfile::trapezoid_wave("c", 6.0, 1.0, 4.0, 0.0).unwrap();
        assert_eq!(p.points(), &[(0.0, 0.0), (1.0, 6.0), (5.0, 6.0), (7.0, -6.0), (11.0, -6.0), (12.0, 0.0)]);
        assert_eq!(p.value_and_rate(0.5), (3.0, 6.0));
        assert_eq!(p.value_and_rate(3.0), (6.0, 0.0));
        assert_eq!(p.value_and_rate(6.0), (0.0, -6.0));
        assert_eq!(p.value_and_rate(12.5), (0.0, 0.0));
        assert_eq!(p.value_and_rate(-1.0), (0.0, 0.0));
        // the commanded angle returns to zero, peaking at 30 (deg if the rate is in deg/s) at t = 6
        let (mut a, mut amax, dt) = (0.0, 0.0f64, 1e-4);
        for k in 0..130_000 {
            let t = k as f64 * dt;
            a += 0.5 * (p.value(t) + p.value(t + dt)) * dt;
            amax = amax.max(a);
        }
        assert!(a.abs() < 1e-6 && (amax - 30.0).abs() < 1e-3, "{a} {amax}");
    }

    #[test]
    fn bad_profiles_are_refused() {
        assert!(RateProfile::piecewise_linear("c", vec![(0.0, 1.0), (0.0, 2.0)]).is_err());
        assert!(RateProfile::piecewise_linear("c", vec![(0.0, f64::NAN)]).is_err());
        assert!(RateProfile::trapezoid_wave("c", 1.0, 0.0, 1.0, 0.0).is_err());
    }

    #[test]
    fn commanded_channel() {
        let p = RateProfile::trapezoid_wave("c", 0.1, 1.0, 4.0, 0.0).unwrap();
        assert_eq!(CommandProfile::on(Channel::Yaw, p.clone()).commanded_channel(), Some(Channel::Yaw));
        assert_eq!(CommandProfile::zero().commanded_channel(), None);
        let (c, _) = CommandProfile::on(Channel::Pitch, p).at(0.5);
        assert_eq!((c.omega_ey, c.omega_ez), (0.05, 0.0));
    }
}
