//! Closed-loop figures of merit of a frozen linear closed loop (one vertex of a design, or any
//! scheduling point), from the design model `x_dot = A x + B u + G w`, `u = K x`.
//!
//! The state feedback acts on the tracking state `x = [int e_y, e_y, int e_z, e_z]`,
//! `e = omega - r` for a rate command `r = (r_y, r_z)`. With `s = [int e_y, omega_ey, int e_z,
//! omega_ez]` the closed loop is
//!
//! ```text
//! s_dot = A_cl s + E r + G w,    A_cl = A + B K,    E = -B K P - Q,    omega = C s
//! ```
//!
//! where `P` puts `r` into the rate positions (1, 3), `Q` into the integrator positions (0, 2) and
//! `C` picks the rates. Definitions (all documented in `docs/sweep-verify.md`):
//!
//! * **rate bandwidth** (Hz), per channel: the lowest frequency at which the command-to-rate gain
//!   `|H_ii(j 2 pi f)|` of that channel (pitch: `r_y -> omega_ey`, yaw: `r_z -> omega_ez`) falls
//!   below `1/sqrt(2)` (-3 dB relative to perfect tracking); `NaN` if it starts below;
//! * **disturbance rejection** (dB) at `f_d` (the paper's 3 Hz): the largest singular value of the
//!   disturbance-torque-to-rate response `C (j 2 pi f_d I - A_cl)^{-1} G`, in dB re 1 (rad/s)/(N m);
//!   more negative is better;
//! * **damping**: the smallest damping ratio `-Re(lambda)/|lambda|` of the poles of `A_cl`
//!   (negative if a pole is unstable);
//! * **settling time** (s), per channel: after a unit step of that channel's command, the last time
//!   the commanded rate is outside 2 % of its final value (`inf` if not settled within
//!   `SETTLE_HORIZON`, 1000 s, or unstable); computed by the exact zero-order-hold solution on a
//!   time grid whose step grows with t (0.2 % of t, never coarser), so it resolves fast and slow
//!   modes alike.

use nalgebra::{Complex, Matrix2, Matrix2x4, Matrix4, Matrix4x2, SMatrix};

/// How long a step response is followed, s.
pub(crate) const SETTLE_HORIZON: f64 = 1000.0;

/// The figures of one frozen closed loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Figures {
    /// Pitch rate bandwidth, Hz.
    pub bandwidth_pitch_hz: f64,
    /// Yaw rate bandwidth, Hz.
    pub bandwidth_yaw_hz: f64,
    /// Disturbance-torque-to-rate gain at the rejection frequency, dB re 1 (rad/s)/(N m).
    pub rejection_db: f64,
    /// Smallest damping ratio of the closed-loop poles.
    pub min_damping: f64,
    /// Largest real part of the closed-loop poles, 1/s.
    pub max_real: f64,
    /// 2 % settling time of the pitch rate after a pitch command step, s.
    pub settling_pitch_s: f64,
    /// 2 % settling time of the yaw rate after a yaw command step, s.
    pub settling_yaw_s: f64,
}

/// The command input matrix `E = -B K P - Q` (see the module documentation).
pub(crate) fn command_input(b: &Matrix4x2<f64>, k: &Matrix2x4<f64>) -> Matrix4x2<f64> {
    let mut p = Matrix4x2::zeros();
    p[(1, 0)] = 1.0;
    p[(3, 1)] = 1.0;
    let mut q = Matrix4x2::zeros();
    q[(0, 0)] = 1.0;
    q[(2, 1)] = 1.0;
    -(b * k * p) - q
}

/// `C (s I - A)^{-1} M` at `s = j omega`, a 2 x 2 complex matrix (C picks rows 1 and 3); `None` if
/// the matrix is singular there.
pub(crate) fn rate_response(
    a: &Matrix4<f64>,
    m: &Matrix4x2<f64>,
    omega: f64,
) -> Option<Matrix2<Complex<f64>>> {
    let mut lhs: Matrix4<Complex<f64>> = a.map(|v| Complex::new(-v, 0.0));
    for i in 0..4 {
        lhs[(i, i)] += Complex::new(0.0, omega);
    }
    let rhs: Matrix4x2<Complex<f64>> = m.map(|v| Complex::new(v, 0.0));
    let sol = lhs.lu().solve(&rhs)?;
    Some(Matrix2::new(sol[(1, 0)], sol[(1, 1)], sol[(3, 0)], sol[(3, 1)]))
}

fn max_singular(h: &Matrix2<Complex<f64>>) -> f64 {
    // sigma_max^2 is the largest eigenvalue of the Hermitian H^H H = [[p, q], [conj q, r]].
    let p = h[(0, 0)].norm_sqr() + h[(1, 0)].norm_sqr();
    let r = h[(0, 1)].norm_sqr() + h[(1, 1)].norm_sqr();
    let q = h[(0, 0)].conj() * h[(0, 1)] + h[(1, 0)].conj() * h[(1, 1)];
    let mean = 0.5 * (p + r);
    let dev = (0.25 * (p - r) * (p - r) + q.norm_sqr()).sqrt();
    (mean + dev).max(0.0).sqrt()
}

/// The -3 dB frequency of channel `ch` (0 pitch, 1 yaw) of the command-to-rate response, Hz.
pub(crate) fn bandwidth_hz(a: &Matrix4<f64>, e: &Matrix4x2<f64>, ch: usize) -> f64 {
    let level = std::f64::consts::FRAC_1_SQRT_2;
    let gain = |f: f64| -> f64 {
        match rate_response(a, e, std::f64::consts::TAU * f) {
            Some(h) => h[(ch, ch)].norm(),
            None => f64::INFINITY,
        }
    };
    // Log grid 1e-4 .. 1e5 Hz, 40 points a decade, then bisection in log f.
    let (lo_exp, hi_exp, per_decade) = (-4.0, 5.0, 40.0);
    let n = ((hi_exp - lo_exp) * per_decade) as usize;
    let f_at = |i: usize| 10f64.powf(lo_exp + i as f64 / per_decade);
    if gain(f_at(0)) < level {
        return f64::NAN;
    }
    for i in 1..=n {
        let f = f_at(i);
        if gain(f) < level {
            let (mut lo, mut hi) = (f_at(i - 1).ln(), f.ln());
            for _ in 0..40 {
                let mid = 0.5 * (lo + hi);
                if gain(mid.exp()) < level {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return (0.5 * (lo + hi)).exp();
        }
    }
    f64::INFINITY
}

/// Eigenvalues of a 4 x 4 real matrix as complex numbers.
pub(crate) fn poles(a: &Matrix4<f64>) -> Vec<Complex<f64>> {
    a.complex_eigenvalues().iter().copied().collect()
}

/// `(min damping ratio, max real part)` of the poles.
pub(crate) fn damping(poles: &[Complex<f64>]) -> (f64, f64) {
    let mut zmin = f64::INFINITY;
    let mut rmax = f64::NEG_INFINITY;
    for p in poles {
        let m = p.norm();
        let z = if m > 0.0 { -p.re / m } else { 0.0 };
        zmin = zmin.min(z);
        rmax = rmax.max(p.re);
    }
    (zmin, rmax)
}

/// `(e^{A h}, int_0^h e^{A s} ds M)` by the exponential of the augmented matrix.
fn zoh(a: &Matrix4<f64>, m: &Matrix4x2<f64>, h: f64) -> (Matrix4<f64>, Matrix4x2<f64>) {
    let mut big = SMatrix::<f64, 6, 6>::zeros();
    big.fixed_view_mut::<4, 4>(0, 0).copy_from(&(a * h));
    big.fixed_view_mut::<4, 2>(0, 4).copy_from(&(m * h));
    let x = big.exp();
    (x.fixed_view::<4, 4>(0, 0).into_owned(), x.fixed_view::<4, 2>(0, 4).into_owned())
}

/// The 2 % settling time of channel `ch` after a unit command step (see the module docs), s.
pub(crate) fn settling_time(a: &Matrix4<f64>, e: &Matrix4x2<f64>, ch: usize, max_real: f64, rho: f64) -> f64 {
    if max_real.is_nan() || max_real >= 0.0 || !rho.is_finite() {
        return f64::INFINITY;
    }
    let mut r = nalgebra::Vector2::zeros();
    r[ch] = 1.0;
    let s_ss = match a.lu().solve(&(-(e * r))) {
        Some(s) => s,
        None => return f64::INFINITY,
    };
    let y_ss = s_ss[2 * ch + 1];
    let band = 0.02 * y_ss.abs();
    if band.is_nan() || band <= 0.0 {
        return f64::NAN;
    }
    let h0 = (0.05 / rho).min(1e-3);
    // Doubling table of exact steps.
    let (phi0, gam0) = zoh(a, e, h0);
    let mut table = vec![(h0, phi0, gam0 * r)];
    while table.last().map(|t| t.0).unwrap_or(h0) < SETTLE_HORIZON / 100.0 {
        let (h, phi, g) = table.last().cloned().expect("non-empty");
        table.push((2.0 * h, phi * phi, phi * g + g));
    }
    let mut s = nalgebra::Vector4::zeros();
    let mut t = 0.0;
    let mut last_out = 0.0;
    let mut level = 0;
    while t < SETTLE_HORIZON {
        while level + 1 < table.len() && table[level + 1].0 <= 0.002 * t {
            level += 1;
        }
        let (h, phi, g) = &table[level];
        s = phi * s + g;
        t += h;
        if !s[0].is_finite() {
            return f64::INFINITY;
        }
        if (s[2 * ch + 1] - y_ss).abs() > band {
            last_out = t;
        }
    }
    if SETTLE_HORIZON - last_out < 0.1 * SETTLE_HORIZON {
        // Still outside the band near the end of the horizon: not settled.
        return f64::INFINITY;
    }
    last_out
}

/// All figures of the frozen loop `(A, B, G, K)` with the rejection frequency `rejection_hz`.
pub(crate) fn figures(
    a: &Matrix4<f64>,
    b: &Matrix4x2<f64>,
    g: &Matrix4x2<f64>,
    k: &Matrix2x4<f64>,
    rejection_hz: f64,
) -> Figures {
    let acl = a + b * k;
    let e = command_input(b, k);
    let p = poles(&acl);
    let (min_damping, max_real) = damping(&p);
    let rho = p.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let rejection_db = match rate_response(&acl, g, std::f64::consts::TAU * rejection_hz) {
        Some(h) => 20.0 * max_singular(&h).log10(),
        None => f64::INFINITY,
    };
    Figures {
        bandwidth_pitch_hz: bandwidth_hz(&acl, &e, 0),
        bandwidth_yaw_hz: bandwidth_hz(&acl, &e, 1),
        rejection_db,
        min_damping,
        max_real,
        settling_pitch_s: settling_time(&acl, &e, 0, max_real, rho.max(1e-9)),
        settling_yaw_s: settling_time(&acl, &e, 1, max_real, rho.max(1e-9)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two decoupled first-order rate loops with integral action: `J w_dot = -c w + u`,
    /// `u = -ki int(e) - kp e`, i.e. `K = [-ki, -kp]` per channel in the convention `u = K x`.
    fn loop_of(j: f64, c: f64, kp: f64, ki: f64) -> (Matrix4<f64>, Matrix4x2<f64>, Matrix2x4<f64>) {
        let mut a = Matrix4::zeros();
        a[(0, 1)] = 1.0;
        a[(2, 3)] = 1.0;
        a[(1, 1)] = -c / j;
        a[(3, 3)] = -c / j;
        let mut b = Matrix4x2::zeros();
        b[(1, 0)] = 1.0 / j;
        b[(3, 1)] = 1.0 / j;
        let k = Matrix2x4::new(-ki, -kp, 0.0, 0.0, 0.0, 0.0, -ki, -kp);
        (a, b, k)
    }

    #[test]
    fn first_order_loop_matches_closed_form() {
        // ki = 0: H = kp / (J s + c + kp); |H| = 1/sqrt2 needs kp^2/(J^2 w^2 + (c+kp)^2) = 1/2.
        let (j, c, kp) = (0.5, 0.0, 10.0);
        // A tiny integral gain keeps the integrator poles off zero (at about -ki/kp) without
        // changing the rate response measurably.
        let (a, b, k) = loop_of(j, c, kp, 1e-6);
        let f = figures(&a, &b, &b, &k, 3.0);
        let w3 = (c + kp) / j; // c = 0: -3 dB at the pole
        assert!((f.bandwidth_pitch_hz - w3 / std::f64::consts::TAU).abs() < 1e-6, "{f:?}");
        assert!((f.bandwidth_yaw_hz - f.bandwidth_pitch_hz).abs() < 1e-9);
        // Disturbance: (1/J)/(s + kp/J) at 3 Hz.
        let w = std::f64::consts::TAU * 3.0;
        let mag = (1.0 / j) / (w * w + (kp / j) * (kp / j)).sqrt();
        assert!((f.rejection_db - 20.0 * mag.log10()).abs() < 1e-6, "{f:?}");
        // First-order step: 2 % at t = ln(50) J/kp.
        let ts = 50f64.ln() * j / kp;
        assert!((f.settling_pitch_s - ts).abs() < 0.003 * ts + 1e-4, "{} vs {ts}", f.settling_pitch_s);
        // Poles at -kp/J and about -ki/kp (real, damping 1).
        assert!(f.max_real < 0.0 && f.max_real > -1e-6, "{f:?}");
        assert!((f.min_damping - 1.0).abs() < 1e-9);
    }

    #[test]
    fn second_order_damping_and_settling() {
        // ki > 0 gives J s^2 + (c+kp) s + ki: wn = sqrt(ki/J), zeta = (c+kp)/(2 sqrt(ki J)).
        let (j, c, kp, ki) = (1.0, 0.0, 4.0, 16.0);
        let (a, b, k) = loop_of(j, c, kp, ki);
        let f = figures(&a, &b, &b, &k, 3.0);
        let zeta = (c + kp) / (2.0 * (ki * j).sqrt());
        assert!((f.min_damping - zeta).abs() < 1e-9, "{f:?}");
        assert!(f.settling_pitch_s.is_finite() && f.settling_pitch_s > 0.5 && f.settling_pitch_s < 5.0);
        // More gain: higher bandwidth.
        let (a2, b2, k2) = loop_of(j, c, 2.0 * kp, ki);
        let f2 = figures(&a2, &b2, &b2, &k2, 3.0);
        assert!(f2.bandwidth_pitch_hz > f.bandwidth_pitch_hz);
        assert!(f2.rejection_db < f.rejection_db);
    }

    #[test]
    fn unstable_loop_never_settles() {
        let (a, b, mut k) = loop_of(1.0, 0.0, 4.0, 16.0);
        k *= -1.0;
        let f = figures(&a, &b, &b, &k, 3.0);
        assert!(f.max_real > 0.0 && f.min_damping < 0.0);
        assert!(f.settling_pitch_s.is_infinite());
    }
}
