//! The frequency-domain view of a LOS rate loop: the loop gain of each axis at one linear design
//! point, its crossover and stability margins, the sensitivity (disturbance rejection) at given
//! frequencies and the closed-loop bandwidth, for continuous-time or sampled controllers.
//!
//! Pure and file-free: computed from the LPV design model ([`crate::lpv`]) and any
//! [`Controller`], which is linearised at the design point (controllers here are linear in their
//! state and the measured rates for a fixed schedule, so the Jacobian is exact).
//!
//! # The loop
//!
//! Plant: the rate rows of the LPV model at the point (the integral states of the design model
//! do not feed back), from the motor torques `u = [T_el, T_az]` (N m) to the LOS rates
//! `y = [omega_ey, omega_ez]` (rad/s), through the payload gyros' first-order filters when they
//! have a bandwidth:
//!
//! ```text
//! P(s) = C (sI - A_r)^-1 B_r,   A_r = A[[1,3],[1,3]],  B_r = B[[1,3],:]
//! ```
//!
//! Controller: `u = K(s) y` (zero command), `K(s) = Cc (sI - Ac)^-1 Bc + Dc`.
//!
//! **Loop gain of axis i** (loop-at-a-time, broken at the plant input of axis i with the other
//! loop closed, the convention of `loopmargin`/`allmargin` for MIMO loops): with `M = K P`,
//!
//! ```text
//! L_i = -(M_ii + M_ij M_ji / (1 - M_jj)),   S_i = 1 / (1 + L_i),   T_i = L_i / (1 + L_i)
//! ```
//!
//! `S_i` is also the `(i, i)` entry of the input sensitivity `(I - K P)^-1`: the fraction of a
//! torque disturbance's effect on axis i (base-motion friction drag, cable, Coulomb) that the
//! closed loop leaves, against the open plant. Its magnitude in dB is the disturbance-rejection
//! (isolation) ratio: negative is attenuation.
//!
//! **Sampled controllers** ([`Sampling::Sampled`]) are analysed as the closed loop runs them
//! ([`crate::sim`]): gyros sampled at `t_k = k Ts`, the controller's state advanced by forward
//! Euler (`xc[k+1] = xc[k] + Ts f`), its torque held over the period (zero-order hold). The plant
//! is discretised exactly with the hold, `P(z) = C (zI - Ad)^-1 Bd`, and the loop is evaluated at
//! `z = exp(j w Ts)` up to the Nyquist frequency. [`Options::delay_samples`] adds a computation
//! delay of whole samples (`u_k` applied at `t_{k+d}`), `z^-d` on the controller's output, the
//! timing of an embedded controller that computes during the period; the simulator applies
//! `u_k` at once (d = 0).
//!
//! # Definitions of the numbers
//!
//! * crossover: where `|L_i|` crosses 1 (0 dB); with several crossings, the one of smallest phase
//!   margin (MATLAB's `margin` rule); refined by bisection.
//! * phase margin: `180 deg + arg L_i` at the crossover, wrapped to (-180, 180] deg.
//! * gain margin: `-20 log10 |L_i|` where the phase crosses -180 deg (refined by bisection); with
//!   several, the smallest in magnitude; `None` (infinite) when the phase never reaches -180 deg.
//! * bandwidth: the lowest frequency where `|T_i|` falls below -3 dB.
//! * stable: every closed-loop pole in the open left half plane (continuous) or inside the unit
//!   circle (sampled). Margins of an unstable loop are reported but mean nothing.

use crate::control::{Channel, Controller, Measurement, RateCommand, Sampling};
use crate::error::{Error, Result};
use crate::lpv::{LpvModel, SchedulingPoint};
use nalgebra::{Complex, DMatrix, Matrix2, Vector3};
use serde::{Deserialize, Serialize};

type C64 = Complex<f64>;

/// A linear time-invariant system `x_dot = A x + B u`, `y = C x + D u` (or its discrete-time
/// twin), real matrices of matching sizes.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    /// State matrix, n x n.
    pub a: DMatrix<f64>,
    /// Input matrix, n x m.
    pub b: DMatrix<f64>,
    /// Output matrix, p x n.
    pub c: DMatrix<f64>,
    /// Feedthrough, p x m.
    pub d: DMatrix<f64>,
}

impl StateSpace {
    /// The transfer matrix `C (sI - A)^-1 B + D` at the complex frequency `s` (or `z`).
    /// `None` if `s` is a pole.
    pub(crate) fn eval(&self, s: C64) -> Option<DMatrix<C64>> {
        let n = self.a.nrows();
        let cd = self.d.map(|v| C64::new(v, 0.0));
        if n == 0 {
            return Some(cd);
        }
        let mut m = self.a.map(|v| C64::new(-v, 0.0));
        for i in 0..n {
            m[(i, i)] += s;
        }
        let x = m.lu().solve(&self.b.map(|v| C64::new(v, 0.0)))?;
        Some(self.c.map(|v| C64::new(v, 0.0)) * x + cd)
    }

    /// The exact zero-order-hold discretisation at period `ts` (s): `Ad = exp(A ts)`,
    /// `Bd = int_0^ts exp(A t) dt B` from the exponential of `[[A, B], [0, 0]] ts`.
    pub(crate) fn zoh(&self, ts: f64) -> StateSpace {
        let (n, m) = (self.a.nrows(), self.b.ncols());
        let mut big = DMatrix::<f64>::zeros(n + m, n + m);
        big.view_mut((0, 0), (n, n)).copy_from(&(&self.a * ts));
        big.view_mut((0, n), (n, m)).copy_from(&(&self.b * ts));
        let e = big.exp();
        StateSpace {
            a: e.view((0, 0), (n, n)).into_owned(),
            b: e.view((0, n), (n, m)).into_owned(),
            c: self.c.clone(),
            d: self.d.clone(),
        }
    }
}

/// How the loop is analysed besides the sampling.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Options {
    /// Whole samples of computation delay of a sampled controller (0: as the simulator runs it).
    pub delay_samples: u32,
    /// Payload gyro bandwidths (pitch, yaw), Hz; `None` = ideal gyro.
    pub gyro_bandwidth_hz: [Option<f64>; 2],
    /// Lowest frequency of the grid, Hz.
    pub f_min_hz: f64,
    /// Highest frequency of the grid, Hz (capped below the Nyquist frequency when sampled).
    pub f_max_hz: f64,
    /// Grid points per decade.
    pub points_per_decade: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            delay_samples: 0,
            gyro_bandwidth_hz: [None, None],
            f_min_hz: 1e-2,
            f_max_hz: 1e4,
            points_per_decade: 100,
        }
    }
}

/// The linear loop of one design point: plant and controller state spaces, and the sampling.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearLoop {
    /// Plant from `[T_el, T_az]` (N m) to the measured `[omega_ey, omega_ez]` (rad/s), continuous.
    pub plant: StateSpace,
    /// Controller from the measured rates to the torques, `u = K y` (continuous; a sampled
    /// controller is discretised by forward Euler, as the simulator runs it).
    pub controller: StateSpace,
    /// Continuous or sampled.
    pub sampling: Sampling,
    /// Computation delay of a sampled controller, samples.
    pub delay_samples: u32,
}

/// The loop quantities of one axis at one frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisResponse {
    /// Loop gain `L_i` (negative-feedback convention).
    pub l: C64,
    /// Sensitivity `1 / (1 + L_i)`.
    pub s: C64,
    /// Complementary sensitivity `L_i / (1 + L_i)`.
    pub t: C64,
}

impl LinearLoop {
    /// The loop of `controller` on `model` at `point`: the plant is the model's rate dynamics there
    /// (with the gyro filters of `opts`), the controller its linearisation at the point (measured
    /// base rate `(omega_ax, omega_ay, 0)` at psi = 0, which gives exactly the point's
    /// `omega_ax`, `omega_ay`, and the point's theta on the encoder), zero command.
    pub fn at_point(
        model: &LpvModel,
        controller: &dyn Controller,
        point: &SchedulingPoint,
        sampling: Sampling,
        opts: &Options,
    ) -> Result<LinearLoop> {
        let a = model.a(point)?;
        let b = model.b(point.theta)?;
        let rate = [1usize, 3];
        let mut ar = DMatrix::<f64>::zeros(2, 2);
        let mut br = DMatrix::<f64>::zeros(2, 2);
        for (i, &ri) in rate.iter().enumerate() {
            for (j, &rj) in rate.iter().enumerate() {
                ar[(i, j)] = a[(ri, rj)];
            }
            for j in 0..2 {
                br[(i, j)] = b[(ri, j)];
            }
        }
        let plant = with_gyro_filters(ar, br, opts.gyro_bandwidth_hz)?;
        let ctl = linearise_controller(controller, point)?;
        if let Sampling::Sampled { rate_hz } = sampling
            && !(rate_hz.is_finite() && rate_hz > 0.0)
        {
            return Err(Error::input(None, "sampling.rate_hz", format!("must be > 0, got {rate_hz}")));
        }
        Ok(LinearLoop { plant, controller: ctl, sampling, delay_samples: opts.delay_samples })
    }

    /// The sample period, s, if sampled.
    pub(crate) fn period(&self) -> Option<f64> {
        match self.sampling {
            Sampling::Continuous => None,
            Sampling::Sampled { rate_hz } => Some(1.0 / rate_hz),
        }
    }

    /// The plant and controller as evaluated: continuous, or discrete (ZOH plant, Euler controller).
    fn systems(&self) -> (StateSpace, StateSpace) {
        match self.period() {
            None => (self.plant.clone(), self.controller.clone()),
            Some(ts) => {
                let p = self.plant.zoh(ts);
                let k = &self.controller;
                let n = k.a.nrows();
                let kd = StateSpace {
                    a: DMatrix::identity(n, n) + &k.a * ts,
                    b: &k.b * ts,
                    c: k.c.clone(),
                    d: k.d.clone(),
                };
                (p, kd)
            }
        }
    }

    /// `M = K P` at frequency `f_hz`, 2 x 2; `None` at a pole.
    fn return_matrix(&self, f_hz: f64, systems: &(StateSpace, StateSpace)) -> Option<Matrix2<C64>> {
        let w = 2.0 * std::f64::consts::PI * f_hz;
        let (s, delay) = match self.period() {
            None => (C64::new(0.0, w), C64::new(1.0, 0.0)),
            Some(ts) => {
                let z = C64::from_polar(1.0, w * ts);
                (z, z.powi(-(self.delay_samples as i32)))
            }
        };
        let p = systems.0.eval(s)?;
        let k = systems.1.eval(s)?;
        let m = k * p * delay;
        Some(Matrix2::new(m[(0, 0)], m[(0, 1)], m[(1, 0)], m[(1, 1)]))
    }

    /// The loop gain, sensitivity and complementary sensitivity of both axes (pitch, yaw) at
    /// `f_hz`. `None` at a pole of the plant or controller.
    pub fn response(&self, f_hz: f64) -> Option<[AxisResponse; 2]> {
        self.response_with(f_hz, &self.systems())
    }

    fn response_with(&self, f_hz: f64, sys: &(StateSpace, StateSpace)) -> Option<[AxisResponse; 2]> {
        let m = self.return_matrix(f_hz, sys)?;
        let one = C64::new(1.0, 0.0);
        let axis = |i: usize, j: usize| {
            let l = -(m[(i, i)] + m[(i, j)] * m[(j, i)] / (one - m[(j, j)]));
            AxisResponse { l, s: one / (one + l), t: l / (one + l) }
        };
        Some([axis(0, 1), axis(1, 0)])
    }

    /// The closed-loop response of the measured rates to torque disturbances at the plant input,
    /// `(I - P K)^-1 P` (rad/s per N m, 2 x 2), at `f_hz`, for a continuous-time loop. (A sampled
    /// loop has no such transfer matrix: a continuous disturbance is not held.) `None` when
    /// sampled or at a pole.
    pub fn disturbance_response(&self, f_hz: f64) -> Option<Matrix2<C64>> {
        if self.period().is_some() {
            return None;
        }
        let s = C64::new(0.0, 2.0 * std::f64::consts::PI * f_hz);
        let p = self.plant.eval(s)?;
        let k = self.controller.eval(s)?;
        let p = Matrix2::new(p[(0, 0)], p[(0, 1)], p[(1, 0)], p[(1, 1)]);
        let k = Matrix2::new(k[(0, 0)], k[(0, 1)], k[(1, 0)], k[(1, 1)]);
        (Matrix2::identity() - p * k).try_inverse().map(|m| m * p)
    }

    /// The closed-loop poles: the eigenvalues of [`LinearLoop::closed_loop_matrix`].
    pub(crate) fn closed_loop_poles(&self) -> Vec<C64> {
        self.closed_loop_matrix().complex_eigenvalues().iter().copied().collect()
    }

    /// The closed-loop state matrix: continuous, or the sampled loop's one-step map
    /// `[x, xc, q_1 .. q_d][k+1] = Phi [x, xc, q_1 .. q_d][k]` (ZOH plant state, Euler controller
    /// state, the delay line of the last `d` torques; `q_d` is the torque applied).
    pub(crate) fn closed_loop_matrix(&self) -> DMatrix<f64> {
        let (p, k) = self.systems();
        let (np, nk) = (p.a.nrows(), k.a.nrows());
        let d = if self.period().is_some() { self.delay_samples as usize } else { 0 };
        // u = Cc xc + Dc C x when d = 0; with a delay line u = q_d, q_1' = Cc xc + Dc C x, q_i' = q_{i-1}.
        let n = np + nk + 2 * d;
        let mut acl = DMatrix::<f64>::zeros(n, n);
        let kc = &k.c;
        let kdc = &k.d * &p.c;
        // controller output rows as a function of [x, xc]
        let mut out = DMatrix::<f64>::zeros(2, np + nk);
        out.view_mut((0, 0), (2, np)).copy_from(&kdc);
        out.view_mut((0, np), (2, nk)).copy_from(kc);
        acl.view_mut((0, 0), (np, np)).copy_from(&p.a);
        if d == 0 {
            let bu = &p.b * &out;
            let mut blk = acl.view_mut((0, 0), (np, np + nk));
            blk += bu;
        } else {
            let last = np + nk + 2 * (d - 1);
            acl.view_mut((0, last), (np, 2)).copy_from(&p.b);
            acl.view_mut((np + nk, 0), (2, np + nk)).copy_from(&out);
            for i in 1..d {
                let r = np + nk + 2 * i;
                let c = np + nk + 2 * (i - 1);
                acl.view_mut((r, c), (2, 2)).copy_from(&DMatrix::identity(2, 2));
            }
        }
        acl.view_mut((np, 0), (nk, np)).copy_from(&(&k.b * &p.c));
        acl.view_mut((np, np), (nk, nk)).copy_from(&k.a);
        acl
    }

    /// Whether every closed-loop pole is stable (continuous: Re < 0; sampled: |z| < 1).
    pub(crate) fn is_stable(&self) -> bool {
        let poles = self.closed_loop_poles();
        match self.period() {
            None => poles.iter().all(|p| p.re < 0.0),
            Some(_) => poles.iter().all(|p| p.norm() < 1.0),
        }
    }

    /// The frequency grid of `opts`, Hz (up to the Nyquist frequency when sampled, where the
    /// sampled loop gain is real: its phase reaches -180 deg there at the latest).
    pub(crate) fn grid(&self, opts: &Options) -> Vec<f64> {
        let mut hi = opts.f_max_hz;
        if let Some(ts) = self.period() {
            hi = hi.min(0.5 / ts);
        }
        let lo = opts.f_min_hz.min(hi * 0.1);
        let decades = (hi / lo).log10();
        let n = ((decades * opts.points_per_decade.max(2) as f64).ceil() as usize).max(2);
        (0..=n).map(|k| lo * 10f64.powf(decades * k as f64 / n as f64)).collect()
    }

    /// The full analysis: Bode data of both axes on the grid, margins, bandwidth, and the
    /// sensitivity at `disturbance_hz` (e.g. the base-motion frequencies).
    pub fn analyse(&self, disturbance_hz: &[f64], opts: &Options) -> Result<LoopAnalysis> {
        let sys = self.systems();
        let grid = self.grid(opts);
        let mut resp: Vec<[AxisResponse; 2]> = Vec::with_capacity(grid.len());
        let mut freqs = Vec::with_capacity(grid.len());
        for &f in &grid {
            // a pole on the grid (an integrator is at 0 only) is skipped
            if let Some(r) = self.response_with(f, &sys)
                && r.iter().all(|a| a.l.re.is_finite() && a.l.im.is_finite())
            {
                resp.push(r);
                freqs.push(f);
            }
        }
        if freqs.len() < 2 {
            return Err(Error::Numerical("the loop has no finite frequency response on the grid".into()));
        }
        let stable = self.is_stable();
        let axes = [Channel::Pitch, Channel::Yaw].map(|ch| {
            let i = ch as usize;
            let at = |f: f64| self.response_with(f, &sys).map(|r| r[i]);
            let l: Vec<C64> = resp.iter().map(|r| r[i].l).collect();
            let t: Vec<C64> = resp.iter().map(|r| r[i].t).collect();
            let s: Vec<C64> = resp.iter().map(|r| r[i].s).collect();
            let bode = Bode::from_response(&freqs, &l, &s, &t);
            let (crossover_hz, phase_margin_deg) = crossover(&freqs, &l, &at);
            let (phase_crossover_hz, gain_margin_db) = phase_crossover(&freqs, &l, &at);
            let bandwidth_hz = bandwidth(&freqs, &t, &at);
            let peak = s.iter().map(|v| v.norm()).fold(0.0, f64::max);
            let sensitivity = disturbance_hz
                .iter()
                .map(|&f| SensitivityAt {
                    frequency_hz: f,
                    sensitivity_db: at(f).map(|r| db(r.s.norm())).unwrap_or(f64::NAN),
                })
                .collect();
            AxisLoop {
                axis: ch,
                crossover_hz,
                phase_margin_deg,
                phase_crossover_hz,
                gain_margin_db,
                bandwidth_hz,
                peak_sensitivity_db: db(peak),
                sensitivity,
                bode,
            }
        });
        Ok(LoopAnalysis {
            sample_rate_hz: self.period().map(|ts| 1.0 / ts),
            delay_samples: if self.period().is_some() { self.delay_samples } else { 0 },
            stable,
            axes,
        })
    }
}

/// Magnitude in dB.
pub(crate) fn db(x: f64) -> f64 {
    20.0 * x.log10()
}

/// The sensitivity of one axis at one frequency.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SensitivityAt {
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// `20 log10 |S_i|`, dB (negative: the loop attenuates a disturbance there).
    pub sensitivity_db: f64,
}

/// Bode data of one axis on the analysis grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Bode {
    /// Frequencies, Hz.
    pub frequency_hz: Vec<f64>,
    /// `|L_i|`, dB.
    pub magnitude_db: Vec<f64>,
    /// `arg L_i`, deg, unwrapped along the grid (starting in (-360, 0]).
    pub phase_deg: Vec<f64>,
    /// `|S_i|`, dB.
    pub sensitivity_db: Vec<f64>,
    /// `|T_i|`, dB.
    pub complementary_db: Vec<f64>,
}

impl Bode {
    fn from_response(f: &[f64], l: &[C64], s: &[C64], t: &[C64]) -> Bode {
        let mut phase = Vec::with_capacity(l.len());
        let mut prev: Option<f64> = None;
        for v in l {
            let mut p = v.arg().to_degrees();
            match prev {
                None => {
                    if p > 0.0 {
                        p -= 360.0;
                    }
                }
                Some(q) => {
                    while p - q > 180.0 {
                        p -= 360.0;
                    }
                    while p - q < -180.0 {
                        p += 360.0;
                    }
                }
            }
            phase.push(p);
            prev = Some(p);
        }
        Bode {
            frequency_hz: f.to_vec(),
            magnitude_db: l.iter().map(|v| db(v.norm())).collect(),
            phase_deg: phase,
            sensitivity_db: s.iter().map(|v| db(v.norm())).collect(),
            complementary_db: t.iter().map(|v| db(v.norm())).collect(),
        }
    }
}

/// The loop of one axis at one design point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AxisLoop {
    /// The axis: pitch (elevation motor, omega_ey) or yaw (azimuth motor, omega_ez).
    pub axis: Channel,
    /// Gain crossover frequency, Hz (`None`: |L| never crosses 0 dB on the grid).
    pub crossover_hz: Option<f64>,
    /// Phase margin, deg.
    pub phase_margin_deg: Option<f64>,
    /// Phase crossover frequency (phase -180 deg), Hz.
    pub phase_crossover_hz: Option<f64>,
    /// Gain margin, dB (`None`: infinite, the phase never reaches -180 deg on the grid).
    pub gain_margin_db: Option<f64>,
    /// Closed-loop bandwidth (|T| below -3 dB), Hz.
    pub bandwidth_hz: Option<f64>,
    /// Peak sensitivity max |S| over the grid, dB.
    pub peak_sensitivity_db: f64,
    /// |S| at the requested frequencies.
    pub sensitivity: Vec<SensitivityAt>,
    /// Bode data on the grid (not serialised: figures only).
    #[serde(skip)]
    pub bode: Bode,
}

/// Both axes of one design point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoopAnalysis {
    /// The controller's sample rate, Hz (`None`: continuous time).
    pub sample_rate_hz: Option<f64>,
    /// Computation delay included, samples.
    pub delay_samples: u32,
    /// Whether the closed loop at this point is stable.
    pub stable: bool,
    /// Pitch, then yaw.
    pub axes: [AxisLoop; 2],
}

/// Bisection on `[a, b]` (log frequency) for a sign change of `g`.
fn bisect(mut a: f64, mut b: f64, g: &dyn Fn(f64) -> Option<f64>) -> f64 {
    let mut ga = g(a).unwrap_or(f64::NAN);
    for _ in 0..60 {
        let m = (a * b).sqrt();
        let Some(gm) = g(m) else { break };
        if (gm > 0.0) == (ga > 0.0) {
            a = m;
            ga = gm;
        } else {
            b = m;
        }
        if b / a - 1.0 < 1e-12 {
            break;
        }
    }
    (a * b).sqrt()
}

fn wrap180(deg: f64) -> f64 {
    let mut d = deg % 360.0;
    if d > 180.0 {
        d -= 360.0;
    }
    if d <= -180.0 {
        d += 360.0;
    }
    d
}

type At<'a> = dyn Fn(f64) -> Option<AxisResponse> + 'a;

fn crossover(f: &[f64], l: &[C64], at: &At) -> (Option<f64>, Option<f64>) {
    let g = |x: f64| at(x).map(|r| r.l.norm().ln());
    let mut best: Option<(f64, f64)> = None;
    for k in 1..f.len() {
        let (a, b) = (l[k - 1].norm().ln(), l[k].norm().ln());
        if (a > 0.0) != (b > 0.0) {
            let fc = bisect(f[k - 1], f[k], &g);
            let Some(r) = at(fc) else { continue };
            let pm = wrap180(180.0 + r.l.arg().to_degrees());
            if best.is_none_or(|(_, p)| pm < p) {
                best = Some((fc, pm));
            }
        }
    }
    (best.map(|b| b.0), best.map(|b| b.1))
}

fn phase_crossover(f: &[f64], l: &[C64], at: &At) -> (Option<f64>, Option<f64>) {
    let g = |x: f64| at(x).map(|r| r.l.im);
    let mut best: Option<(f64, f64)> = None;
    for k in 1..f.len() {
        let (a, b) = (l[k - 1], l[k]);
        if (a.im > 0.0) != (b.im > 0.0) && (a.re < 0.0 || b.re < 0.0) {
            let fp = bisect(f[k - 1], f[k], &g);
            let Some(r) = at(fp) else { continue };
            if r.l.re >= 0.0 {
                continue;
            }
            let gm = -db(r.l.norm());
            if best.is_none_or(|(_, m)| gm.abs() < m.abs()) {
                best = Some((fp, gm));
            }
        }
    }
    // A sampled loop's gain is real at the Nyquist frequency, the grid's end: its phase
    // reaches -180 deg there without crossing.
    if let (Some(&fl), Some(&ll)) = (f.last(), l.last())
        && ll.re < 0.0
        && ll.im.abs() <= 1e-9 * ll.norm()
    {
        let gm = -db(ll.norm());
        if best.is_none_or(|(_, m)| gm.abs() < m.abs()) {
            best = Some((fl, gm));
        }
    }
    (best.map(|b| b.0), best.map(|b| b.1))
}

fn bandwidth(f: &[f64], t: &[C64], at: &At) -> Option<f64> {
    let level = std::f64::consts::FRAC_1_SQRT_2;
    let g = |x: f64| at(x).map(|r| r.t.norm() - level);
    (1..f.len())
        .find(|&k| t[k - 1].norm() >= level && t[k].norm() < level)
        .map(|k| bisect(f[k - 1], f[k], &g))
}

/// The plant `y = F(s) x_r`, with first-order gyro filters appended where a bandwidth is given.
fn with_gyro_filters(ar: DMatrix<f64>, br: DMatrix<f64>, bw: [Option<f64>; 2]) -> Result<StateSpace> {
    let nf = bw.iter().filter(|b| b.is_some()).count();
    let n = 2 + nf;
    let mut a = DMatrix::<f64>::zeros(n, n);
    let mut b = DMatrix::<f64>::zeros(n, 2);
    let mut c = DMatrix::<f64>::zeros(2, n);
    a.view_mut((0, 0), (2, 2)).copy_from(&ar);
    b.view_mut((0, 0), (2, 2)).copy_from(&br);
    let mut k = 2;
    for (i, bwi) in bw.iter().enumerate() {
        match bwi {
            None => c[(i, i)] = 1.0,
            Some(hz) => {
                if !(hz.is_finite() && *hz > 0.0) {
                    return Err(Error::input(None, "gyro bandwidth_hz", format!("must be > 0, got {hz}")));
                }
                let wb = 2.0 * std::f64::consts::PI * hz;
                a[(k, i)] = wb;
                a[(k, k)] = -wb;
                c[(i, k)] = 1.0;
                k += 1;
            }
        }
    }
    Ok(StateSpace { a, b, c, d: DMatrix::zeros(2, 2) })
}

/// The controller's Jacobians at `point` (zero command), as `u = K(s) y`. Internal states that
/// never reach the output are dropped (they would only add poles at the origin).
fn linearise_controller(c: &dyn Controller, point: &SchedulingPoint) -> Result<StateSpace> {
    let m0 = Measurement {
        omega_ey: 0.0,
        omega_ez: 0.0,
        base_omega: Vector3::new(point.omega_ax, point.omega_ay, 0.0),
        psi: 0.0,
        theta: point.theta,
    };
    let cmd = RateCommand::default();
    let x0 = c.initial_state() * 0.0;
    let h = 1e-2;
    let nx = x0.len();
    let u = |xc: &crate::control::ControllerState, m: &Measurement| {
        let t = c.output(xc, m, &cmd);
        [t.elevation, t.azimuth]
    };
    let f = |xc: &crate::control::ControllerState, m: &Measurement| c.state_derivative(xc, m, &cmd);
    let mut ac = DMatrix::<f64>::zeros(nx, nx);
    let mut cc = DMatrix::<f64>::zeros(2, nx);
    for j in 0..nx {
        let mut xp = x0;
        let mut xm = x0;
        xp[j] += h;
        xm[j] -= h;
        let (up, um) = (u(&xp, &m0), u(&xm, &m0));
        let (fp, fm) = (f(&xp, &m0), f(&xm, &m0));
        for i in 0..2 {
            cc[(i, j)] = (up[i] - um[i]) / (2.0 * h);
        }
        for i in 0..nx {
            ac[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    let mut bc = DMatrix::<f64>::zeros(nx, 2);
    let mut dc = DMatrix::<f64>::zeros(2, 2);
    for j in 0..2 {
        let mut mp = m0;
        let mut mm = m0;
        if j == 0 {
            mp.omega_ey += h;
            mm.omega_ey -= h;
        } else {
            mp.omega_ez += h;
            mm.omega_ez -= h;
        }
        let (up, um) = (u(&x0, &mp), u(&x0, &mm));
        let (fp, fm) = (f(&x0, &mp), f(&x0, &mm));
        for i in 0..2 {
            dc[(i, j)] = (up[i] - um[i]) / (2.0 * h);
        }
        for i in 0..nx {
            bc[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    if ac.iter().chain(bc.iter()).chain(cc.iter()).chain(dc.iter()).any(|v| !v.is_finite()) {
        return Err(Error::Numerical(format!(
            "controller `{}` has no finite linearisation at omega_ax = {}, omega_ay = {} rad/s, theta = {} rad",
            c.name(),
            point.omega_ax,
            point.omega_ay,
            point.theta
        )));
    }
    // keep the states that reach the output (directly or through another kept state)
    let mut keep: Vec<bool> = (0..nx).map(|j| (0..2).any(|i| cc[(i, j)] != 0.0)).collect();
    loop {
        let mut changed = false;
        for j in 0..nx {
            if !keep[j] && (0..nx).any(|i| keep[i] && ac[(i, j)] != 0.0) {
                keep[j] = true;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    let idx: Vec<usize> = (0..nx).filter(|&j| keep[j]).collect();
    let k = idx.len();
    Ok(StateSpace {
        a: DMatrix::from_fn(k, k, |i, j| ac[(idx[i], idx[j])]),
        b: DMatrix::from_fn(k, 2, |i, j| bc[(idx[i], j)]),
        c: DMatrix::from_fn(2, k, |i, j| cc[(i, idx[j])]),
        d: dc,
    })
}

pub mod compensation;
pub mod rule;

#[cfg(test)]
mod tests;
