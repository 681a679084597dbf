//! Shared helpers of the synthesis tests: designs at the paper's setting, a linear RK4 simulation of
//! the LPV closed loop, and the worst disturbance for a frozen vertex.
#![allow(dead_code)]

use gimbal::config::design::DesignSetup;
use gimbal::model::rk4_step;
use gimbal::synthesis::Design;
use gimbal::synthesis::spec::{Mode, PoleRegion, Stability};
use nalgebra::{DMatrix, Matrix2x4, Matrix4, Matrix4x2, SMatrix, SVector, Vector2, Vector4};

pub fn paper_setup() -> DesignSetup {
    DesignSetup::paper()
}

/// `min-gamma` on the paper's polytope with a decay rate of 5 1/s, the disk of a 1 kHz controller
/// and a gain bound of 400.
pub fn min_gamma_setup() -> DesignSetup {
    let mut s = DesignSetup::paper();
    s.options.mode = Mode::MinGamma;
    s.options.gain_bound = Some(400.0);
    s.options.stability = Some(Stability { decay_rate: 5.0 });
    s.options.pole_region = Some(PoleRegion { sample_rate_hz: Some(1000.0), ..PoleRegion::default() });
    s
}

pub fn min_c2_setup(gain_bound: f64) -> DesignSetup {
    let mut s = DesignSetup::paper();
    s.options.mode = Mode::MinC2;
    s.options.gain_bound = Some(gain_bound);
    s
}

/// The library's generator (xoshiro256**), seeded: one RNG for the crate and its tests.
pub use gimbal::rng::Rng;

/// A random unit direction in R^4 (uniform: rejection from the cube into the unit ball).
pub fn unit4(rng: &mut Rng) -> Vector4<f64> {
    loop {
        let v = Vector4::from_fn(|_, _| rng.uniform_in(-1.0, 1.0));
        if v.norm() > 1e-3 && v.norm() <= 1.0 {
            return v / v.norm();
        }
    }
}

/// The closed-loop data of a design: vertex matrices and gains.
pub struct ClosedLoop {
    pub a: Vec<Matrix4<f64>>,
    pub b: Vec<Matrix4x2<f64>>,
    pub g: Vec<Matrix4x2<f64>>,
    pub k: Vec<Matrix2x4<f64>>,
    pub omega_ax0: f64,
    pub omega_ay0: f64,
    pub r: Matrix4<f64>,
}

impl ClosedLoop {
    pub fn of(d: &Design) -> Self {
        let m4 = |r: &Vec<Vec<f64>>| Matrix4::from_fn(|i, j| r[i][j]);
        let m42 = |r: &Vec<Vec<f64>>| Matrix4x2::from_fn(|i, j| r[i][j]);
        ClosedLoop {
            a: d.vertices.iter().map(|v| m4(&v.a)).collect(),
            b: d.vertices.iter().map(|v| m42(&v.b)).collect(),
            g: d.vertices.iter().map(|v| m42(&v.g)).collect(),
            k: d.gain_matrices(),
            omega_ax0: d.settings.omega_ax0,
            omega_ay0: d.settings.omega_ay0,
            r: m4(&d.settings.r),
        }
    }

    /// Multilinear weights of (omega_ax, omega_ay) in the 4-vertex box (vertex order of lpv.rs).
    pub fn weights(&self, wx: f64, wy: f64) -> [f64; 4] {
        let lx = ((wx + self.omega_ax0) / (2.0 * self.omega_ax0)).clamp(0.0, 1.0);
        let ly = ((wy + self.omega_ay0) / (2.0 * self.omega_ay0)).clamp(0.0, 1.0);
        [(1.0 - lx) * (1.0 - ly), lx * (1.0 - ly), (1.0 - lx) * ly, lx * ly]
    }

    /// `(A(p) + B(p) K(p), G(p))` at a point of the box.
    pub fn at(&self, wx: f64, wy: f64) -> (Matrix4<f64>, Matrix4x2<f64>) {
        let w = self.weights(wx, wy);
        let mut a = Matrix4::zeros();
        let mut b = Matrix4x2::zeros();
        let mut g = Matrix4x2::zeros();
        let mut k = Matrix2x4::zeros();
        for (j, wj) in w.iter().enumerate() {
            a += self.a[j] * *wj;
            b += self.b[j] * *wj;
            g += self.g[j] * *wj;
            k += self.k[j] * *wj;
        }
        (a + b * k, g)
    }

    /// The frozen closed loop at vertex `i` (`A_i + B_i K_i`, `G_i`).
    pub fn vertex(&self, i: usize) -> (Matrix4<f64>, Matrix4x2<f64>) {
        (self.a[i] + self.b[i] * self.k[i], self.g[i])
    }
}

/// The scheduling trajectory of a simulation.
#[derive(Clone, Copy, Debug)]
pub enum Schedule {
    /// Frozen at a vertex.
    Vertex(usize),
    /// Sinusoids through the whole box at incommensurate frequencies (Hz).
    Sweep { fx: f64, fy: f64 },
    /// Switching between opposite corners every `period` s.
    Switch { period: f64 },
}

impl Schedule {
    pub fn point(&self, cl: &ClosedLoop, t: f64) -> (f64, f64) {
        let (x0, y0) = (cl.omega_ax0, cl.omega_ay0);
        match *self {
            Schedule::Vertex(i) => {
                let sx = if i % 2 == 0 { -x0 } else { x0 };
                let sy = if i / 2 == 0 { -y0 } else { y0 };
                (sx, sy)
            }
            Schedule::Sweep { fx, fy } => (
                x0 * (2.0 * std::f64::consts::PI * fx * t).sin(),
                y0 * (2.0 * std::f64::consts::PI * fy * t + 0.7).cos(),
            ),
            Schedule::Switch { period } => {
                if ((t / period).floor() as i64) % 2 == 0 {
                    (x0, -y0)
                } else {
                    (-x0, y0)
                }
            }
        }
    }
}

/// Simulates `x_dot = (A(p) + B(p) K(p)) x + G(p) w(t)` with RK4 and returns `max_t x'Rx` on
/// `[0, T]` and the disturbance energy actually applied (trapezoid rule on the RK4 grid).
pub fn simulate<W: Fn(f64) -> Vector2<f64>>(
    cl: &ClosedLoop,
    sched: Schedule,
    x0: Vector4<f64>,
    w: W,
    t_end: f64,
    dt: f64,
) -> (f64, f64) {
    let steps = (t_end / dt).round() as usize;
    let mut x: SVector<f64, 4> = x0;
    let mut max = (x.transpose() * cl.r * x)[(0, 0)];
    let mut energy = 0.0;
    let mut f = |t: f64, x: &SVector<f64, 4>| {
        let (wx, wy) = sched.point(cl, t);
        let (acl, g) = cl.at(wx, wy);
        acl * x + g * w(t)
    };
    for k in 0..steps {
        let t = k as f64 * dt;
        let (w0, w1) = (w(t), w(t + dt));
        energy += 0.5 * dt * (w0.norm_squared() + w1.norm_squared());
        x = rk4_step(&mut f, t, &x, dt);
        let v = (x.transpose() * cl.r * x)[(0, 0)];
        if !v.is_finite() {
            return (f64::INFINITY, energy);
        }
        max = max.max(v);
    }
    (max, energy)
}

/// The worst case for the frozen LTI closed loop `(a, g)` and terminal time `tf`: maximises
/// `x(tf)' R x(tf)` over `x(0)' R x(0) = c1^2` and `int_0^tf w'w = d^2` for the direction `v`
/// (in `R^{1/2}` coordinates, R = I here) that is best among eigen-directions and random samples.
///
/// Returns `(value, x0, adjoint)`: the terminal value `(c1 |M1' v| + d sqrt(v' W v))^2`, the initial
/// state, and the adjoint samples `y(s) = e^{A'(tf - s)} v` on the grid `s = k dt/2` with which
/// the worst input is `w(s) = d G' y(s) / sqrt(v' W v)`.
pub struct WorstCase {
    pub value: f64,
    pub x0: Vector4<f64>,
    pub w_samples: Vec<Vector2<f64>>,
    pub half_dt: f64,
}

impl WorstCase {
    /// The input's energy `int w'w` (trapezoid rule on its samples).
    pub fn energy(&self) -> f64 {
        let n = self.w_samples.len();
        let sum: f64 = self.w_samples.iter().map(|w| w.norm_squared()).sum();
        (sum - 0.5 * (self.w_samples[0].norm_squared() + self.w_samples[n - 1].norm_squared())) * self.half_dt
    }

    /// The worst input at time t (zero after tf), linear interpolation between samples.
    pub fn w(&self, t: f64) -> Vector2<f64> {
        let pos = t / self.half_dt;
        let last = self.w_samples.len() - 1;
        if pos > last as f64 + 1e-9 {
            return Vector2::zeros();
        }
        let k = (pos.floor() as usize).min(last);
        if k == last {
            return self.w_samples[last];
        }
        let f = pos - k as f64;
        self.w_samples[k] * (1.0 - f) + self.w_samples[k + 1] * f
    }
}

pub fn worst_case(
    a: &Matrix4<f64>,
    g: &Matrix4x2<f64>,
    c1: f64,
    d: f64,
    tf: f64,
    dt: f64,
    rng: &mut Rng,
) -> WorstCase {
    // Phi(tf) = e^{A tf}, and the Gramian W = int_0^tf e^{As} G G' e^{A's} ds = W_inf - Phi W_inf Phi'
    // with A W_inf + W_inf A' + G G' = 0 (A Hurwitz), solved in Kronecker form.
    let phi = (a * tf).exp();
    let gg = g * g.transpose();
    let mut kron = SMatrix::<f64, 16, 16>::zeros();
    for i in 0..4 {
        for j in 0..4 {
            for k in 0..4 {
                // vec index (row r, col c) -> c * 4 + r; (A W + W A')_{rc} = sum_k A_rk W_kc + W_rk A_ck.
                kron[(j * 4 + i, j * 4 + k)] += a[(i, k)];
                kron[(j * 4 + i, k * 4 + i)] += a[(j, k)];
            }
        }
    }
    let rhs = SVector::<f64, 16>::from_fn(|idx, _| -gg[(idx % 4, idx / 4)]);
    let sol = kron.lu().solve(&rhs).expect("A + A is nonsingular for a Hurwitz A");
    let w_inf = Matrix4::from_fn(|r, c| sol[c * 4 + r]);
    let gram = w_inf - phi * w_inf * phi.transpose();
    let gram = (gram + gram.transpose()) * 0.5;
    let value_of = |v: &Vector4<f64>| {
        let p = (phi.transpose() * v).norm();
        let q = (v.transpose() * gram * v)[(0, 0)].max(0.0).sqrt();
        (c1 * p + d * q).powi(2)
    };
    let mut cands: Vec<Vector4<f64>> = Vec::new();
    for m in [phi * phi.transpose() * (c1 * c1) + gram * (d * d), phi * phi.transpose(), gram] {
        let e = m.symmetric_eigen();
        for i in 0..4 {
            cands.push(e.eigenvectors.column(i).into_owned());
        }
    }
    for _ in 0..200 {
        cands.push(unit4(rng));
    }
    let mut best = cands[0];
    for c in &cands {
        if value_of(c) > value_of(&best) {
            best = *c;
        }
    }
    // Local refinement by random perturbation.
    let mut scale = 0.2;
    for _ in 0..400 {
        let trial = best + unit4(rng) * scale;
        let trial = trial / trial.norm();
        if value_of(&trial) > value_of(&best) {
            best = trial;
        } else {
            scale *= 0.99;
        }
    }
    let v = best;
    let p = phi.transpose() * v;
    let x0 = if p.norm() > 0.0 { p * (c1 / p.norm()) } else { Vector4::new(c1, 0.0, 0.0, 0.0) };
    // Adjoint y(s) = e^{A'(tf - s)} v on s = k h, exactly: y_{k-1} = e^{A' h} y_k from y(tf) = v.
    let n = (tf / (dt / 2.0)).round().max(1.0) as usize;
    let h = tf / n as f64;
    let eh = (a.transpose() * h).exp();
    let mut y = v;
    let mut ys = vec![Vector4::zeros(); n + 1];
    ys[n] = y;
    for k in (0..n).rev() {
        y = eh * y;
        ys[k] = y;
    }
    let raw: Vec<Vector2<f64>> = ys.iter().map(|y| g.transpose() * y).collect();
    let mut out = WorstCase { value: value_of(&v), x0, w_samples: raw, half_dt: h };
    // Normalise the sampled input to energy d^2 exactly (as measured by WorstCase::energy, which
    // bounds the energy of the interpolated input from above).
    let e = out.energy();
    if e > 0.0 {
        let s = d / e.sqrt();
        for w in &mut out.w_samples {
            *w *= s;
        }
    }
    out
}

/// Scales a disturbance shape to energy d^2 over [0, T] (numerically, on a fine grid).
pub fn scaled<W: Fn(f64) -> Vector2<f64>>(shape: W, d: f64, t_end: f64) -> impl Fn(f64) -> Vector2<f64> {
    let n = 200_000;
    let h = t_end / n as f64;
    let e: f64 = (0..n).map(|k| shape((k as f64 + 0.5) * h).norm_squared() * h).sum();
    let s = d / e.sqrt();
    move |t| if t <= t_end { shape(t) * s } else { Vector2::zeros() }
}

pub fn dmat(m: &Matrix4<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(4, 4, |i, j| m[(i, j)])
}
