//! Disturbances and initial states for verification runs.
//!
//! A disturbance is a pair of torques `w = (w_el, w_az)` in the design model's two G channels
//! (N m), held constant over each integration step `[k dt, (k+1) dt)` (zero-order hold on the
//! simulation grid). Its energy on the grid is therefore exactly `sum_k |w_k|^2 dt`, and every
//! generator scales its signal so that this sum equals `d^2` (to rounding): the disturbance uses the
//! whole budget `int_0^T w'w dt <= d^2` of eq 35.
//!
//! Generators ([`DisturbanceKind`]), each drawn from a run's own [`Rng`]:
//!
//! * `sine`: `w_i(t) = a_i sin(2 pi f t + phi_i)`, f log-uniform in a frequency range, independent
//!   phases, channel mix `(a_el, a_az)` a uniform direction;
//! * `step`: a constant torque of uniform direction switched on at a uniform time in `[0, 0.9 T)`;
//! * `pulse`: the same switched on for a log-uniform width, at a uniform time where it fits;
//! * `noise`: band-limited noise: white Gaussian samples through a second-order Butterworth
//!   low-pass (bilinear transform, cut-off prewarped) per channel, cut-off log-uniform in a range,
//!   channel mix a uniform direction;
//! * `worst-case`: for a frozen linear closed loop `x_dot = A_cl x + G w` (a vertex of the design,
//!   or the run's own operating point), the input of energy `d^2` that maximises the terminal
//!   `x(T)' R x(T)`, computed exactly for the zero-order-hold grid (see [`worst_case`]).
//!
//! Initial states (`initial_state`) are `x0 = c1 R^{-1/2} u` with `u` uniform on the unit sphere,
//! so `x0' R x0 = c1^2` exactly (or, for [`InitialSet::Ball`], scaled by `U^{1/n}` to be uniform
//! in the ellipsoid).

use crate::error::{Error, Result};
use crate::rng::Rng;
use nalgebra::{Matrix4, Matrix4x2, SMatrix, SymmetricEigen, Vector2, Vector4};
use serde::{Deserialize, Serialize};

/// The kinds of disturbance generators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DisturbanceKind {
    /// A sinusoid of random frequency, phases and channel mix.
    Sine,
    /// A step of random direction and onset.
    Step,
    /// A rectangular pulse of random direction, onset and width.
    Pulse,
    /// Low-pass filtered white noise.
    Noise,
    /// The worst-case input of a frozen linear closed loop.
    WorstCase,
}

impl DisturbanceKind {
    /// Every kind, in a fixed order.
    pub(crate) const ALL: [DisturbanceKind; 5] = [
        DisturbanceKind::Sine,
        DisturbanceKind::Step,
        DisturbanceKind::Pulse,
        DisturbanceKind::Noise,
        DisturbanceKind::WorstCase,
    ];

    /// The name used in files and tables.
    pub(crate) fn name(&self) -> &'static str {
        match self {
            DisturbanceKind::Sine => "sine",
            DisturbanceKind::Step => "step",
            DisturbanceKind::Pulse => "pulse",
            DisturbanceKind::Noise => "noise",
            DisturbanceKind::WorstCase => "worst-case",
        }
    }

    /// The kind of a name.
    pub(crate) fn from_name(s: &str) -> Option<DisturbanceKind> {
        DisturbanceKind::ALL.into_iter().find(|k| k.name() == s)
    }
}

/// The ranges the generators draw from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DisturbanceSettings {
    /// Sinusoid frequencies, Hz (log-uniform), `[low, high]`.
    pub sine_hz: [f64; 2],
    /// Pulse widths, s (log-uniform).
    pub pulse_width_s: [f64; 2],
    /// Noise cut-off frequencies, Hz (log-uniform).
    pub noise_cutoff_hz: [f64; 2],
}

impl Default for DisturbanceSettings {
    fn default() -> Self {
        DisturbanceSettings { sine_hz: [0.1, 20.0], pulse_width_s: [0.01, 1.0], noise_cutoff_hz: [0.5, 20.0] }
    }
}

impl DisturbanceSettings {
    /// Checks the ranges: finite, `0 < low <= high`, frequencies resolved by the step `dt` (at least
    /// 10 steps a period), the shortest pulse at least one step and at most `t_end` (the longest is cut
    /// at `t_end`).
    pub(crate) fn validate(&self, dt: f64, t_end: f64) -> Result<()> {
        let range = |field: &str, r: [f64; 2]| -> Result<()> {
            if !(r[0].is_finite() && r[1].is_finite() && r[0] > 0.0 && r[0] <= r[1]) {
                return Err(Error::input(
                    None,
                    field,
                    format!("must be [low, high] with 0 < low <= high, finite, got [{}, {}]", r[0], r[1]),
                ));
            }
            Ok(())
        };
        range("disturbance.sine_hz", self.sine_hz)?;
        range("disturbance.pulse_width_s", self.pulse_width_s)?;
        range("disturbance.noise_cutoff_hz", self.noise_cutoff_hz)?;
        let nyq = 0.1 / dt;
        for (field, r) in
            [("disturbance.sine_hz", self.sine_hz), ("disturbance.noise_cutoff_hz", self.noise_cutoff_hz)]
        {
            if r[1] > nyq {
                return Err(Error::input(
                    None,
                    field,
                    format!(
                        "{} Hz is not resolved by --dt {} s (at most {} Hz, 10 steps a period)",
                        crate::float::fmt_f64(r[1]),
                        crate::float::fmt_f64(dt),
                        crate::float::fmt_f64(nyq)
                    ),
                ));
            }
        }
        if self.pulse_width_s[0] < dt || self.pulse_width_s[0] > t_end {
            return Err(Error::input(
                None,
                "disturbance.pulse_width_s",
                format!(
                    "the shortest pulse must lie in [dt, T] = [{}, {}] s, got {} (longer pulses are cut at T)",
                    crate::float::fmt_f64(dt),
                    crate::float::fmt_f64(t_end),
                    crate::float::fmt_f64(self.pulse_width_s[0])
                ),
            ));
        }
        Ok(())
    }
}

/// A disturbance sampled on the simulation grid: `samples[k]` acts over `[k dt, (k+1) dt)`.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledDisturbance {
    /// The step, s.
    pub dt: f64,
    /// `(w_el, w_az)` per step, N m.
    pub samples: Vec<[f64; 2]>,
    /// What was drawn, for the run table (e.g. `f=3.2Hz`).
    pub description: String,
}

impl SampledDisturbance {
    /// All zero.
    pub fn zero(dt: f64, steps: usize) -> Self {
        SampledDisturbance { dt, samples: vec![[0.0; 2]; steps], description: "zero".into() }
    }

    /// `sum_k |w_k|^2 dt`, the exact energy of the held signal.
    pub(crate) fn energy(&self) -> f64 {
        self.samples.iter().map(|w| w[0] * w[0] + w[1] * w[1]).sum::<f64>() * self.dt
    }

    /// The largest `|w_k|`.
    pub(crate) fn peak(&self) -> f64 {
        self.samples.iter().map(|w| (w[0] * w[0] + w[1] * w[1]).sqrt()).fold(0.0, f64::max)
    }

    /// The sample acting at step `k` (zero beyond the end).
    #[inline]
    pub(crate) fn at_step(&self, k: usize) -> Vector2<f64> {
        match self.samples.get(k) {
            Some(w) => Vector2::new(w[0], w[1]),
            None => Vector2::zeros(),
        }
    }

    /// Scales the signal so that its energy is `d^2` (left at zero if it is zero).
    pub(crate) fn scale_to(&mut self, d: f64) {
        let e = self.energy();
        if e > 0.0 {
            let s = d / e.sqrt();
            for w in &mut self.samples {
                w[0] *= s;
                w[1] *= s;
            }
        }
    }
}

/// A frozen linear closed loop for the worst-case generator.
#[derive(Debug, Clone, PartialEq)]
pub struct FrozenLoop {
    /// A name for the run table, e.g. `vertex 2` or `operating point`.
    pub name: String,
    /// `A + B K` at the frozen point.
    pub a_cl: Matrix4<f64>,
    /// The disturbance matrix G at the point.
    pub g: Matrix4x2<f64>,
}

/// Everything a generator needs besides its random stream.
#[derive(Debug, Clone)]
pub(crate) struct GeneratorInput<'a> {
    /// The step, s.
    pub dt: f64,
    /// Number of steps (the horizon is `steps * dt`).
    pub steps: usize,
    /// The energy budget `d` (the signal's energy is `d^2`).
    pub d: f64,
    /// The generator ranges.
    pub settings: &'a DisturbanceSettings,
    /// The frozen loops the worst-case generator picks from (uniformly); must not be empty for it.
    pub loops: &'a [FrozenLoop],
    /// The weight R of `x' R x`.
    pub r: &'a Matrix4<f64>,
    /// The run's initial state (the worst-case input takes the sign that adds to its free response).
    pub x0: &'a Vector4<f64>,
    /// For each of `loops` that is the same in every run, a cell its [`WorstCaseBasis`] is kept in
    /// once computed (`None` or a missing entry: computed for this run alone).
    pub(crate) bases: &'a [Option<&'a BasisCell>],
}

/// Where a loop's [`WorstCaseBasis`] is kept between runs (`None` inside: it failed, and each run
/// computes it again for its error).
pub(crate) type BasisCell = std::sync::OnceLock<Option<WorstCaseBasis>>;

/// Draws one disturbance of the given kind, scaled to energy `d^2` on the grid.
pub(crate) fn generate(
    kind: DisturbanceKind,
    input: &GeneratorInput,
    rng: &mut Rng,
) -> Result<SampledDisturbance> {
    let (dt, n, s) = (input.dt, input.steps, input.settings);
    let t_end = dt * n as f64;
    let mut w = match kind {
        DisturbanceKind::Sine => {
            let f = rng.log_uniform_in(s.sine_hz[0], s.sine_hz[1]);
            let mix = rng.uniform_in(0.0, std::f64::consts::TAU);
            let (a0, a1) = (mix.cos(), mix.sin());
            let (p0, p1) =
                (rng.uniform_in(0.0, std::f64::consts::TAU), rng.uniform_in(0.0, std::f64::consts::TAU));
            let om = std::f64::consts::TAU * f;
            // The value at mid-step represents the step.
            let samples = (0..n)
                .map(|k| {
                    let t = (k as f64 + 0.5) * dt;
                    [a0 * (om * t + p0).sin(), a1 * (om * t + p1).sin()]
                })
                .collect();
            SampledDisturbance { dt, samples, description: format!("f={:.4}Hz mix={:.3}rad", f, mix) }
        }
        DisturbanceKind::Step => {
            let dir = direction(rng);
            let k0 = ((rng.uniform() * 0.9 * n as f64) as usize).min(n.saturating_sub(1));
            let samples = (0..n).map(|k| if k >= k0 { dir } else { [0.0; 2] }).collect();
            SampledDisturbance { dt, samples, description: format!("onset={:.4}s", k0 as f64 * dt) }
        }
        DisturbanceKind::Pulse => {
            let dir = direction(rng);
            let width =
                rng.log_uniform_in(s.pulse_width_s[0], s.pulse_width_s[1].min(t_end).max(s.pulse_width_s[0]));
            let kw = ((width / dt).round() as usize).clamp(1, n.max(1));
            let k0 = (rng.uniform() * (n - kw + 1) as f64) as usize;
            let samples = (0..n).map(|k| if k >= k0 && k < k0 + kw { dir } else { [0.0; 2] }).collect();
            SampledDisturbance {
                dt,
                samples,
                description: format!("onset={:.4}s width={:.4}s", k0 as f64 * dt, kw as f64 * dt),
            }
        }
        DisturbanceKind::Noise => {
            let fc = rng.log_uniform_in(s.noise_cutoff_hz[0], s.noise_cutoff_hz[1]);
            let mix = rng.uniform_in(0.0, std::f64::consts::TAU);
            let (a0, a1) = (mix.cos(), mix.sin());
            let mut f0 = Biquad::butterworth_lowpass(fc, dt);
            let mut f1 = f0.clone();
            let samples = (0..n).map(|_| [a0 * f0.step(rng.normal()), a1 * f1.step(rng.normal())]).collect();
            SampledDisturbance { dt, samples, description: format!("fc={:.4}Hz mix={:.3}rad", fc, mix) }
        }
        DisturbanceKind::WorstCase => {
            if input.loops.is_empty() {
                return Err(Error::input(
                    None,
                    "disturbance",
                    "the worst-case generator needs a linear loop",
                ));
            }
            let j = rng.below(input.loops.len() as u64) as usize;
            let lp = &input.loops[j];
            let cached =
                input.bases.get(j).copied().flatten().and_then(|cell| {
                    cell.get_or_init(|| WorstCaseBasis::new(lp, input.r, dt, n).ok()).as_ref()
                });
            let mut w = match cached {
                Some(b) => b.signal(&lp.name, input.r, dt, input.x0)?,
                None => worst_case(lp, input.r, dt, n, input.x0)?,
            };
            w.description = format!("{} {}", lp.name, w.description);
            w
        }
    };
    w.scale_to(input.d);
    Ok(w)
}

fn direction(rng: &mut Rng) -> [f64; 2] {
    let a = rng.uniform_in(0.0, std::f64::consts::TAU);
    [a.cos(), a.sin()]
}

/// A second-order IIR section `y = (b0 x + b1 x1 + b2 x2 - a1 y1 - a2 y2)`.
#[derive(Debug, Clone)]
pub(crate) struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
    x: [f64; 2],
    y: [f64; 2],
}

impl Biquad {
    /// A second-order Butterworth low-pass of cut-off `fc` (Hz) at sample step `dt` (s), by the
    /// bilinear transform with the cut-off prewarped (unit DC gain).
    pub(crate) fn butterworth_lowpass(fc: f64, dt: f64) -> Self {
        let k = (std::f64::consts::PI * fc * dt).tan();
        let q = std::f64::consts::FRAC_1_SQRT_2;
        let norm = 1.0 / (1.0 + k / q + k * k);
        let b0 = k * k * norm;
        Biquad {
            b: [b0, 2.0 * b0, b0],
            a: [2.0 * (k * k - 1.0) * norm, (1.0 - k / q + k * k) * norm],
            x: [0.0; 2],
            y: [0.0; 2],
        }
    }

    /// Filters one sample.
    #[inline]
    pub(crate) fn step(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.b[1] * self.x[0] + self.b[2] * self.x[1]
            - self.a[0] * self.y[0]
            - self.a[1] * self.y[1];
        self.x = [x, self.x[0]];
        self.y = [y, self.y[0]];
        y
    }
}

/// `(e^{A dt}, int_0^dt e^{A s} ds G)`: the exact zero-order-hold discretisation.
pub(crate) fn zoh(a: &Matrix4<f64>, g: &Matrix4x2<f64>, dt: f64) -> (Matrix4<f64>, Matrix4x2<f64>) {
    let mut m = SMatrix::<f64, 6, 6>::zeros();
    m.fixed_view_mut::<4, 4>(0, 0).copy_from(&(a * dt));
    m.fixed_view_mut::<4, 2>(0, 4).copy_from(&(g * dt));
    let e = m.exp();
    (e.fixed_view::<4, 4>(0, 0).into_owned(), e.fixed_view::<4, 2>(0, 4).into_owned())
}

/// The worst-case input of the frozen loop `x_dot = A_cl x + G w` on the zero-order-hold grid of
/// `steps` steps of `dt`: the samples `w_k` that maximise `x_N' R x_N` (`x_N` the terminal state
/// from `x_0 = 0`) for a given energy `sum |w_k|^2 dt`.
///
/// With `Phi = e^{A dt}` and `Gamma = int_0^dt e^{A s} ds G`, `x_N = sum_k Phi^{N-1-k} Gamma w_k`.
/// The maximiser is `w_k = Gamma' (Phi')^{N-1-k} R v` with `v` the top eigenvector of the
/// generalised problem `W R v = lambda v` (`W = sum_m Phi^m Gamma Gamma' (Phi')^m`, the
/// finite-horizon reachability Gramian of the grid), computed as `v = R^{-1/2} u`, `u` the top
/// eigenvector of `R^{1/2} W R^{1/2}`; then `x_N' R x_N = lambda d^2 / dt` for energy `d^2`. This is
/// the grid version of the continuous `w*(t) = G' e^{A_cl'(T - t)} R v`.
///
/// The sign of `v` is chosen so that the forced response adds to the free response from `x0`
/// (`(Phi^N x0)' R x_N >= 0`). The signal is returned at unit scale (call
/// `SampledDisturbance::scale_to`); the description gives `lambda`.
pub(crate) fn worst_case(
    lp: &FrozenLoop,
    r: &Matrix4<f64>,
    dt: f64,
    steps: usize,
    x0: &Vector4<f64>,
) -> Result<SampledDisturbance> {
    WorstCaseBasis::new(lp, r, dt, steps)?.signal(&lp.name, r, dt, x0)
}

/// What [`worst_case`] computes from the loop, R and the grid alone (the same in every run of a
/// Monte-Carlo set that picks this loop): the discretisation, the Gramian and `Phi^N` (the
/// N-step recursion that is most of its cost), and the top generalised eigenvector.
#[derive(Debug, Clone)]
pub(crate) struct WorstCaseBasis {
    phi: Matrix4<f64>,
    gamma: Matrix4x2<f64>,
    w_gram: Matrix4<f64>,
    phi_n: Matrix4<f64>,
    v: Vector4<f64>,
    lambda: f64,
    steps: usize,
}

impl WorstCaseBasis {
    pub(crate) fn new(lp: &FrozenLoop, r: &Matrix4<f64>, dt: f64, steps: usize) -> Result<Self> {
        let (phi, gamma) = zoh(&lp.a_cl, &lp.g, dt);
        if !phi.iter().chain(gamma.iter()).all(|v| v.is_finite()) {
            return Err(Error::Numerical(format!("worst-case input: e^(A dt) of {} is not finite", lp.name)));
        }
        let gg = gamma * gamma.transpose();
        let mut w_gram = Matrix4::zeros();
        let mut phi_n = Matrix4::identity();
        for _ in 0..steps {
            w_gram = phi * w_gram * phi.transpose() + gg;
            phi_n = phi * phi_n;
        }
        let w_gram = (w_gram + w_gram.transpose()) * 0.5;
        if !w_gram.iter().all(|v| v.is_finite()) {
            return Err(Error::Numerical(format!(
                "worst-case input: the reachability Gramian of {} overflows over {} s",
                lp.name,
                dt * steps as f64
            )));
        }
        let (r_half, r_inv_half) = sqrt_and_inv_sqrt(r);
        let s = r_half * w_gram * r_half;
        let eig = SymmetricEigen::new((s + s.transpose()) * 0.5);
        let (imax, lambda) = eig
            .eigenvalues
            .iter()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |b, (i, &l)| if l > b.1 { (i, l) } else { b });
        let u: Vector4<f64> = eig.eigenvectors.column(imax).into_owned();
        let v = r_inv_half * u;
        Ok(WorstCaseBasis { phi, gamma, w_gram, phi_n, v, lambda, steps })
    }

    /// The input for a run from `x0`: the sign, then the backward recursion.
    pub(crate) fn signal(
        &self,
        name: &str,
        r: &Matrix4<f64>,
        dt: f64,
        x0: &Vector4<f64>,
    ) -> Result<SampledDisturbance> {
        let mut eta = r * self.v;
        let x_n = self.w_gram * eta;
        if (self.phi_n * x0).dot(&(r * x_n)) < 0.0 {
            eta = -eta;
        }
        // Backward recursion y_k = (Phi')^{N-1-k} eta.
        let mut samples = vec![[0.0; 2]; self.steps];
        let mut y = eta;
        let phit = self.phi.transpose();
        let gt = self.gamma.transpose();
        for k in (0..self.steps).rev() {
            let wk = gt * y;
            samples[k] = [wk[0], wk[1]];
            y = phit * y;
            if !y[0].is_finite() {
                return Err(Error::Numerical(format!("worst-case input of {name} overflows")));
            }
        }
        Ok(SampledDisturbance {
            dt,
            samples,
            description: format!("lambda={}", crate::float::fmt_f64(self.lambda)),
        })
    }
}

/// `(R^{1/2}, R^{-1/2})` of a symmetric positive definite R.
pub(crate) fn sqrt_and_inv_sqrt(r: &Matrix4<f64>) -> (Matrix4<f64>, Matrix4<f64>) {
    let e = SymmetricEigen::new((r + r.transpose()) * 0.5);
    let q = e.eigenvectors;
    let d = e.eigenvalues.map(|l| l.max(0.0).sqrt());
    let di = e.eigenvalues.map(|l| 1.0 / l.max(f64::MIN_POSITIVE).sqrt());
    (q * Matrix4::from_diagonal(&d) * q.transpose(), q * Matrix4::from_diagonal(&di) * q.transpose())
}

/// Where the initial states are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum InitialSet {
    /// On the ellipsoid `x' R x = c1^2` (the hardest initial states for FTB).
    #[default]
    Surface,
    /// Uniform in the ellipsoid `x' R x <= c1^2`.
    Ball,
}

/// An initial state `x0` with `x0' R x0 = c1^2` (surface) or `<= c1^2` (ball), uniform in
/// direction in the R metric: `x0 = rho c1 R^{-1/2} u`, `u` uniform on the unit sphere.
pub(crate) fn initial_state(
    r_inv_half: &Matrix4<f64>,
    c1: f64,
    set: InitialSet,
    rng: &mut Rng,
) -> Vector4<f64> {
    let u = rng.unit_vector(4);
    let rho = match set {
        InitialSet::Surface => 1.0,
        InitialSet::Ball => rng.uniform().powf(0.25),
    };
    r_inv_half * Vector4::new(u[0], u[1], u[2], u[3]) * (rho * c1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn test_loop() -> FrozenLoop {
        // A damped double-integrator-like pair of axes.
        #[rustfmt::skip]
        let a = Matrix4::new(
            0.0, 1.0, 0.0, 0.0,
            -2.0, -3.0, 0.0, 0.1,
            0.0, 0.0, 0.0, 1.0,
            0.0, -0.1, -1.0, -2.0,
        );
        let mut g = Matrix4x2::zeros();
        g[(1, 0)] = 1.0 / 0.325;
        g[(3, 1)] = 1.0 / 0.8;
        FrozenLoop { name: "test".into(), a_cl: a, g }
    }

    #[test]
    fn every_generator_uses_the_whole_budget() {
        let settings = DisturbanceSettings::default();
        let loops = [test_loop()];
        let r = Matrix4::from_diagonal(&Vector4::new(1.0, 2.0, 1.0, 0.5));
        let x0 = Vector4::new(0.1, 0.0, 0.0, 0.2);
        for d in [0.0, 0.3, 1.0, 7.5] {
            let input = GeneratorInput {
                dt: 1e-3,
                steps: 2000,
                d,
                settings: &settings,
                loops: &loops,
                r: &r,
                x0: &x0,
                bases: &[],
            };
            for kind in DisturbanceKind::ALL {
                for seed in 0..5 {
                    let w = generate(kind, &input, &mut Rng::for_run(11, seed)).unwrap();
                    assert_eq!(w.samples.len(), 2000);
                    let e = w.energy();
                    assert!((e - d * d).abs() <= 1e-12 * (1.0 + d * d), "{kind:?} d={d}: energy {e}");
                }
            }
        }
    }

    #[test]
    fn generators_are_reproducible() {
        let settings = DisturbanceSettings::default();
        let loops = [test_loop()];
        let r = Matrix4::identity();
        let x0 = Vector4::zeros();
        let input = GeneratorInput {
            dt: 1e-3,
            steps: 500,
            d: 1.0,
            settings: &settings,
            loops: &loops,
            r: &r,
            x0: &x0,
            bases: &[],
        };
        for kind in DisturbanceKind::ALL {
            let a = generate(kind, &input, &mut Rng::for_run(5, 9)).unwrap();
            let b = generate(kind, &input, &mut Rng::for_run(5, 9)).unwrap();
            assert_eq!(a, b);
        }
    }

    /// A worst-case input from the basis kept between runs is the one computed alone, bit for bit
    /// (both signs, every run after the first reading the cell).
    #[test]
    fn a_kept_worst_case_basis_gives_the_same_bits() {
        let settings = DisturbanceSettings::default();
        let loops = [test_loop(), FrozenLoop { name: "other".into(), ..test_loop() }];
        let r = Matrix4::from_diagonal(&Vector4::new(1.0, 2.0, 1.0, 0.5));
        let cells = [BasisCell::new(), BasisCell::new()];
        let kept: Vec<Option<&BasisCell>> = cells.iter().map(Some).collect();
        for (seed, x0) in [Vector4::new(0.3, -0.2, 0.1, 0.4), Vector4::new(-0.3, 0.2, -0.1, -0.4)]
            .into_iter()
            .cycle()
            .take(6)
            .enumerate()
        {
            let input = |bases| GeneratorInput {
                dt: 1e-3,
                steps: 700,
                d: 1.5,
                settings: &settings,
                loops: &loops,
                r: &r,
                x0: &x0,
                bases,
            };
            let mut rng = Rng::for_run(3, seed as u64);
            let alone = generate(DisturbanceKind::WorstCase, &input(&[]), &mut rng.clone()).unwrap();
            let from_cell = generate(DisturbanceKind::WorstCase, &input(&kept), &mut rng).unwrap();
            assert_eq!(format!("{alone:?}"), format!("{from_cell:?}"), "seed {seed}");
        }
        assert!(cells.iter().all(|c| c.get().is_some_and(Option::is_some)), "both loops were kept");
    }

    /// The worst-case input beats every other input of the same energy for the terminal x'Rx of
    /// the linear loop, and reaches the predicted lambda d^2 / dt.
    #[test]
    fn worst_case_is_worst() {
        let lp = test_loop();
        let r = Matrix4::from_diagonal(&Vector4::new(1.0, 2.0, 1.0, 0.5));
        let (dt, n) = (1e-3, 3000);
        let (phi, gamma) = zoh(&lp.a_cl, &lp.g, dt);
        let terminal = |w: &SampledDisturbance| {
            let mut x = Vector4::zeros();
            for k in 0..n {
                x = phi * x + gamma * w.at_step(k);
            }
            x.dot(&(r * x))
        };
        let mut wc = worst_case(&lp, &r, dt, n, &Vector4::zeros()).unwrap();
        let lambda: f64 = wc.description.trim_start_matches("lambda=").parse().unwrap();
        wc.scale_to(1.0);
        let best = terminal(&wc);
        assert!((best - lambda / dt).abs() < 1e-9 * best, "{best} vs {}", lambda / dt);
        let settings = DisturbanceSettings::default();
        let loops = [lp.clone()];
        let x0 = Vector4::zeros();
        let input = GeneratorInput {
            dt,
            steps: n,
            d: 1.0,
            settings: &settings,
            loops: &loops,
            r: &r,
            x0: &x0,
            bases: &[],
        };
        for kind in
            [DisturbanceKind::Sine, DisturbanceKind::Step, DisturbanceKind::Pulse, DisturbanceKind::Noise]
        {
            for seed in 0..20 {
                let w = generate(kind, &input, &mut Rng::for_run(1, seed)).unwrap();
                assert!(terminal(&w) <= best * (1.0 + 1e-12), "{kind:?} seed {seed} beats the worst case");
            }
        }
    }

    #[test]
    fn initial_states_lie_on_the_ellipsoid() {
        let r = Matrix4::from_diagonal(&Vector4::new(4.0, 1.0, 9.0, 0.25));
        let (_, ri) = sqrt_and_inv_sqrt(&r);
        let mut rng = Rng::from_seed(3);
        for _ in 0..100 {
            let x = initial_state(&ri, 1.5, InitialSet::Surface, &mut rng);
            assert!((x.dot(&(r * x)) - 2.25).abs() < 1e-12);
            let y = initial_state(&ri, 1.5, InitialSet::Ball, &mut rng);
            assert!(y.dot(&(r * y)) <= 2.25 + 1e-12);
        }
    }

    #[test]
    fn butterworth_has_unit_dc_gain_and_half_power_at_cutoff() {
        let dt = 1e-4;
        let mut f = Biquad::butterworth_lowpass(10.0, dt);
        let mut y = 0.0;
        for _ in 0..100_000 {
            y = f.step(1.0);
        }
        assert!((y - 1.0).abs() < 1e-9);
        // Steady-state amplitude of a 10 Hz sine.
        let mut f = Biquad::butterworth_lowpass(10.0, dt);
        let mut peak: f64 = 0.0;
        for k in 0..200_000 {
            let v = f.step((std::f64::consts::TAU * 10.0 * k as f64 * dt).sin());
            if k > 100_000 {
                peak = peak.max(v.abs());
            }
        }
        assert!((peak - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-3, "{peak}");
    }
}
