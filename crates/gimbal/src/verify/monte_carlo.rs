//! Monte-Carlo runs of the scheduled state feedback on the **nonlinear** plant ([`crate::model`]).
//!
//! Each run `g` draws, from its own stream `Rng::for_run(seed, g)` only: the initial state on the
//! ellipsoid `x'Rx = c1^2` (or inside it), the initial elevation (uniform in a theta range, the
//! design theta otherwise), and a disturbance of kind `kinds[g mod len]` with energy exactly `d^2`
//! on the grid. The plant then runs for the design's T with fixed-step RK4 at `dt`:
//!
//! * base still (`omega_B = 0`), so the scheduling point is `(0, 0, theta(t))` and the base adds no
//!   torque; `psi(0) = 0`;
//! * the tracking state `x = [int omega_ey, omega_ey, int omega_ez, omega_ez]` (command zero), its
//!   integrators started at `x0[0], x0[2]` and the joint rates set so that the line-of-sight
//!   rates are `x0[1], x0[3]`;
//! * `u = K(p) x` applied as the motor torques; the disturbance `w` (held over each step) applied as
//!   joint torques that reproduce the design model's `G w`: in the derived form `tau = w`; in the
//!   paper's form, whose `G` lacks the `cos theta` of the azimuth axis, `tau_az = w_az / cos theta`;
//! * plant effects: [`PlantSet::Covered`] keeps only viscous friction, which the design model
//!   holds in A, so the runs are those the theory covers up to the neglected quadratic terms D(x)
//!   of eq 24 and the drift of theta with the pitch motion; [`PlantSet::Full`] adds Coulomb friction
//!   (tanh, 1e-3 rad/s) and the cable springs, whose torques are **counted** in w: the run table
//!   gives the total energy of injected plus friction and cable torques in the G channels, and a
//!   run is marked covered only if that total is within `d^2`.
//!
//! Recorded per run: the largest `x'Rx` over `[0, T]` (at every step) and its ratio to `c2^2`,
//! a violation when the ratio exceeds 1, divergence (non-finite or rates beyond 1e4 rad/s).

use super::disturbance::{
    BasisCell, DisturbanceKind, DisturbanceSettings, FrozenLoop, GeneratorInput, InitialSet,
    SampledDisturbance, generate, initial_state, sqrt_and_inv_sqrt,
};
use crate::error::{Error, Result};
use crate::lpv::{LpvForm, SchedulingPoint};
use crate::model::{
    BaseSample, Effects, Gimbal, JointLosses, JointState, JointTrig, Torques, rk4_step_lanes_from,
};
use crate::rng::{Rng, run_seed};
use crate::synthesis::FtbDesign;
use nalgebra::{Matrix2x4, Matrix4, SVector, Vector2, Vector4};
use serde::{Deserialize, Serialize};

/// Which plant effects are on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum PlantSet {
    /// Viscous friction only (what the design model holds).
    #[default]
    Covered,
    /// Viscous and Coulomb friction and the cable springs (their torques counted in w).
    Full,
}

impl PlantSet {
    /// The name used in files.
    pub fn name(&self) -> &'static str {
        match self {
            PlantSet::Covered => "covered",
            PlantSet::Full => "full",
        }
    }
}

/// The Monte-Carlo settings.
#[derive(Debug, Clone, PartialEq)]
pub struct McSettings {
    /// Number of runs (global indices `0..runs`).
    pub runs: usize,
    /// The base seed.
    pub seed: u64,
    /// RK4 step, s, and the grid the disturbances are drawn on (default 1e-4: unlike the built-in
    /// experiments', verify's metrics move by more than 1e-4 relative at 2e-4, docs/performance.md).
    pub dt: f64,
    /// Where initial states are drawn.
    pub initial: InitialSet,
    /// The disturbance kinds, cycled by run index.
    pub kinds: Vec<DisturbanceKind>,
    /// Generator ranges.
    pub disturbance: DisturbanceSettings,
    /// Plant effects.
    pub plant: PlantSet,
}

impl Default for McSettings {
    fn default() -> Self {
        McSettings {
            runs: 1000,
            seed: 1,
            dt: 1e-4,
            initial: InitialSet::Surface,
            kinds: DisturbanceKind::ALL.to_vec(),
            disturbance: DisturbanceSettings::default(),
            plant: PlantSet::Covered,
        }
    }
}

/// The result of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// Global run index.
    pub index: usize,
    /// The run's 64-bit seed (`run_seed`).
    pub run_seed: u64,
    /// Disturbance kind.
    pub kind: DisturbanceKind,
    /// What the generator drew.
    pub description: String,
    /// Initial elevation, rad.
    pub theta0: f64,
    /// `x0' R x0`.
    pub x0_rx: f64,
    /// Energy of the injected disturbance on the grid (`d^2`).
    pub energy_injected: f64,
    /// Energy of injected plus counted plant torques (Coulomb, cable) in the G channels.
    pub energy_total: f64,
    /// Largest `|w|` injected, N m.
    pub peak_w: f64,
    /// `max_t x'Rx` over the run.
    pub max_xrx: f64,
    /// `max_t x'Rx / c2^2`.
    pub ratio: f64,
    /// When the maximum was reached, s.
    pub t_at_max: f64,
    /// Largest `|theta(t) - theta0|`, rad.
    pub theta_excursion: f64,
    /// Whether the run is in the class the theory covers.
    pub covered: bool,
    /// Whether the run diverged.
    pub diverged: bool,
}

impl RunResult {
    /// A violation of the FTB claim: `max x'Rx > c2^2`, or divergence.
    pub(crate) fn violation(&self) -> bool {
        self.diverged || self.ratio.is_nan() || self.ratio > 1.0
    }
}

/// Rates beyond this (rad/s) end a run as diverged.
pub(crate) const DIVERGENCE_RATE: f64 = 1.0e4;

/// Everything computed once for all runs.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// The design.
    pub target: FtbDesign,
    /// The settings.
    pub settings: McSettings,
    /// Steps per run.
    pub steps: usize,
    /// `R^{-1/2}`.
    pub r_inv_half: Matrix4<f64>,
    /// The frozen vertex loops `A_j + B_j K_j`, `G_j`.
    pub vertex_loops: Vec<FrozenLoop>,
    /// The worst-case generator's basis of each vertex loop, computed by the first run that picks
    /// it (the Gramian over every step: most of the generator's cost, the same in every run).
    vertex_bases: Vec<BasisCell>,
    /// The same for the operating-point loop, when theta is fixed (the same loop in every run).
    operating_basis: Option<BasisCell>,
    /// The plant.
    pub gimbal: Gimbal,
    /// The gain for a fixed-theta box (constant with a still base).
    fixed_gain: Option<Matrix2x4<f64>>,
}

impl Prepared {
    /// Checks the settings against the target and precomputes what the runs share.
    pub fn new(target: &FtbDesign, settings: &McSettings) -> Result<Prepared> {
        // the settings are `gimbal verify`'s flags: errors name them
        crate::check::positive(None, "--dt", settings.dt)?;
        let steps = (target.t / settings.dt).round();
        if !(1.0..=1e9).contains(&steps) {
            return Err(Error::input(
                None,
                "--dt",
                format!(
                    "T / dt = {} s / {} s must give 1 to 1e9 steps",
                    crate::float::fmt_f64(target.t),
                    crate::float::fmt_f64(settings.dt)
                ),
            ));
        }
        if settings.kinds.is_empty() {
            return Err(Error::input(None, "--kinds", "at least one disturbance kind is needed"));
        }
        settings.disturbance.validate(settings.dt, target.t)?;
        let (_, r_inv_half) = sqrt_and_inv_sqrt(&target.r);
        let vertex_loops = target
            .polytope
            .vertices
            .iter()
            .zip(&target.gains)
            .enumerate()
            .map(|(j, (v, k))| FrozenLoop { name: format!("vertex{}", j + 1), a_cl: v.a + v.b * k, g: v.g })
            .collect();
        let effects = match settings.plant {
            PlantSet::Covered => Effects { viscous: true, ..Effects::NONE },
            PlantSet::Full => Effects::all(),
        };
        let th = target.polytope.bounds.theta;
        let fixed_gain =
            if th.is_fixed() { Some(target.gain(&SchedulingPoint::new(0.0, 0.0, th.min))?) } else { None };
        Ok(Prepared {
            target: target.clone(),
            settings: settings.clone(),
            steps: steps as usize,
            r_inv_half,
            vertex_bases: target.polytope.vertices.iter().map(|_| BasisCell::new()).collect(),
            operating_basis: th.is_fixed().then(BasisCell::new),
            vertex_loops,
            gimbal: Gimbal::new(target.model.params.clone(), effects),
            fixed_gain,
        })
    }

    fn gain_at(&self, theta: f64) -> Matrix2x4<f64> {
        match self.fixed_gain {
            Some(k) => k,
            // The weights of a point of the box never fail (clamped); keep the last resort safe.
            None => self
                .target
                .gain(&SchedulingPoint::new(0.0, 0.0, theta))
                .unwrap_or_else(|_| Matrix2x4::zeros()),
        }
    }

    /// Joint torques that reproduce the design model's `G w` at elevation theta.
    #[inline]
    fn injected(&self, w: &Vector2<f64>, cos_theta: f64) -> Vector2<f64> {
        match self.target.model.form {
            LpvForm::Derived => *w,
            LpvForm::Paper => Vector2::new(w[0], w[1] / cos_theta),
        }
    }

    /// Runs the run with global index `g`.
    pub fn run(&self, g: usize) -> Result<RunResult> {
        let draws = self.draw(g)?;
        let [state] = self.step_lanes(&[&draws]);
        Ok(self.result(draws, state))
    }

    /// Runs the runs with global indices `gs`, [`LANES`] at a time in lockstep
    /// (`crate::model::rk4_step_lanes`); the results, in the order of `gs`, are bit-identical
    /// to [`Prepared::run`] of each index (each lane's arithmetic is that of a run alone).
    pub fn run_batch(&self, gs: &[usize]) -> Vec<Result<RunResult>> {
        let mut out: Vec<Option<Result<RunResult>>> = (0..gs.len()).map(|_| None).collect();
        let mut ready: Vec<(usize, RunDraws)> = Vec::with_capacity(gs.len());
        for (i, &g) in gs.iter().enumerate() {
            match self.draw(g) {
                Ok(d) => ready.push((i, d)),
                Err(e) => out[i] = Some(Err(e)),
            }
        }
        let mut rest = ready.into_iter().peekable();
        while rest.peek().is_some() {
            let chunk: Vec<(usize, RunDraws)> = rest.by_ref().take(LANES).collect();
            // A short last chunk repeats its last run in the spare lanes (their results are dropped).
            let lanes: [&RunDraws; LANES] = std::array::from_fn(|l| &chunk[l.min(chunk.len() - 1)].1);
            let states = self.step_lanes(&lanes);
            for ((i, draws), state) in chunk.into_iter().zip(states) {
                out[i] = Some(Ok(self.result(draws, state)));
            }
        }
        out.into_iter().map(|r| r.expect("every run has a result")).collect()
    }

    /// What run `g` draws from its own stream: the kind, the initial state and elevation, the
    /// disturbance.
    fn draw(&self, g: usize) -> Result<RunDraws> {
        let s = &self.settings;
        let t = &self.target;
        let mut rng = Rng::for_run(s.seed, g as u64);
        let kind = s.kinds[g % s.kinds.len()];
        let x0 = initial_state(&self.r_inv_half, t.c1, s.initial, &mut rng);
        let th = t.polytope.bounds.theta;
        let theta0 = if th.is_fixed() { th.min } else { rng.uniform_in(th.min, th.max) };

        // The run's own operating point, for the worst-case generator, besides the vertices.
        let pt0 = SchedulingPoint::new(0.0, 0.0, theta0);
        let (a0, b0, g0) = t.plant(&pt0)?;
        let mut loops =
            vec![FrozenLoop { name: "operating-point".into(), a_cl: a0 + b0 * self.gain_at(theta0), g: g0 }];
        loops.extend(self.vertex_loops.iter().cloned());
        let mut bases = vec![self.operating_basis.as_ref()];
        bases.extend(self.vertex_bases.iter().map(Some));
        let input = GeneratorInput {
            dt: s.dt,
            steps: self.steps,
            d: t.d,
            settings: &s.disturbance,
            loops: &loops,
            r: &t.r,
            x0: &x0,
            bases: &bases,
        };
        let w = generate(kind, &input, &mut rng)?;
        Ok(RunDraws { g, kind, x0, theta0, w })
    }

    /// `x'Rx` of the tracking state of `y`, with `ct = cos theta`.
    #[inline]
    fn xrx(&self, y: &SVector<f64, 6>, ct: f64) -> f64 {
        let x = Vector4::new(y[4], y[3], y[5], ct * y[2]);
        x.dot(&(self.target.r * x))
    }

    /// The joint trigonometry the still-base model needs, from `(sin theta, cos theta)`.
    ///
    /// With the base still, psi enters the equations of motion only through the base-rate
    /// projections `p cos psi + q sin psi` and their derivatives, whose rates are all `+0`: while
    /// `cos psi > 0` those products sum to `+0` whatever `sin psi` is, so `sin psi = 0, cos psi = 1`
    /// gives the same bits as the true values and saves a sincos per stage. Beyond `|psi| = 1.5`
    /// rad the true values are used.
    #[inline]
    fn still_trig(psi: f64, (sin_theta, cos_theta): (f64, f64)) -> JointTrig {
        let (sin_psi, cos_psi) = if psi.abs() < 1.5 { (0.0, 1.0) } else { psi.sin_cos() };
        JointTrig { sin_psi, cos_psi, sin_theta, cos_theta }
    }

    /// The derivative of the run state `y` under the held disturbance `wk`, with `sc_theta` the
    /// sine and cosine of `y[1]`, and the plant's friction and restraint torques that acted.
    #[inline]
    fn derivative(
        &self,
        y: &SVector<f64, 6>,
        sc_theta: (f64, f64),
        wk: &Vector2<f64>,
    ) -> (SVector<f64, 6>, JointLosses) {
        let joint = JointState::new(y[0], y[1], y[2], y[3]);
        let trig = Self::still_trig(y[0], sc_theta);
        let ct = trig.cos_theta;
        let w_ey = y[3];
        let w_ez = ct * y[2];
        let x = Vector4::new(y[4], w_ey, y[5], w_ez);
        let u = self.gain_at(y[1]) * x;
        let tau = u + self.injected(wk, ct);
        let ([psi_ddot, theta_ddot], losses) = self.gimbal.accelerations_with(
            &joint,
            &trig,
            &BaseSample::default(),
            &Torques { elevation: tau[0], azimuth: tau[1] },
        );
        (SVector::<f64, 6>::from([y[2], y[3], psi_ddot, theta_ddot, w_ey, w_ez]), losses)
    }

    /// Steps the `L` runs of `lanes` together over `[0, T]`; a lane that diverges stops changing.
    fn step_lanes<const L: usize>(&self, lanes: &[&RunDraws; L]) -> [LaneState; L] {
        let mut st: [LaneState; L] = std::array::from_fn(|l| {
            let d = lanes[l];
            // State [psi, theta, psi_dot, theta_dot, int omega_ey, int omega_ez].
            let sc_theta = d.theta0.sin_cos();
            let c0 = sc_theta.1;
            let y = SVector::<f64, 6>::from([0.0, d.theta0, d.x0[3] / c0, d.x0[1], d.x0[0], d.x0[2]]);
            LaneState {
                y,
                sc_theta,
                max_xrx: self.xrx(&y, c0),
                t_at_max: 0.0,
                energy_total: 0.0,
                theta_excursion: 0.0,
                diverged: false,
            }
        });
        let dt = self.settings.dt;
        let full = self.settings.plant == PlantSet::Full;
        let mut running = L;
        for k in 0..self.steps {
            let wk: [Vector2<f64>; L] = std::array::from_fn(|l| lanes[l].w.at_step(k));
            // The first stage, which also gives the plant torques counted in the step's energy.
            let k1: [SVector<f64, 6>; L] = std::array::from_fn(|l| {
                let s = &mut st[l];
                let (d, losses) = self.derivative(&s.y, s.sc_theta, &wk[l]);
                if !s.diverged {
                    s.energy_total += self.step_energy(&wk[l], &losses, s.sc_theta.1, full);
                }
                d
            });
            let mut f = |l: usize, _t: f64, y: &SVector<f64, 6>| self.derivative(y, y[1].sin_cos(), &wk[l]).0;
            let y0: [SVector<f64, 6>; L] = std::array::from_fn(|l| st[l].y);
            let ys = rk4_step_lanes_from(&mut f, k as f64 * dt, &y0, &k1, dt);
            let t_next = (k + 1) as f64 * dt;
            for ((st, y), d) in st.iter_mut().zip(ys).zip(lanes) {
                if st.diverged {
                    continue;
                }
                let sc_theta = y[1].sin_cos();
                let v = self.xrx(&y, sc_theta.1);
                if !v.is_finite() || y[2].abs() > DIVERGENCE_RATE || y[3].abs() > DIVERGENCE_RATE {
                    st.diverged = true;
                    st.max_xrx = f64::INFINITY;
                    st.t_at_max = t_next;
                    running -= 1;
                    continue;
                }
                st.y = y;
                st.sc_theta = sc_theta;
                if v > st.max_xrx {
                    st.max_xrx = v;
                    st.t_at_max = t_next;
                }
                st.theta_excursion = st.theta_excursion.max((y[1] - d.theta0).abs());
            }
            if running == 0 {
                break;
            }
        }
        st
    }

    /// The energy counted over a step with the held disturbance `wk`: `|w|^2 dt`, and on the full
    /// plant the Coulomb and cable torques at the step start (`losses`, in the G channels: `ct` is
    /// cos theta there) too.
    #[inline]
    fn step_energy(&self, wk: &Vector2<f64>, losses: &JointLosses, ct: f64, full: bool) -> f64 {
        let dt = self.settings.dt;
        if !full {
            return wk.norm_squared() * dt;
        }
        let extra = Vector2::new(losses.coulomb[0] + losses.cable[0], losses.coulomb[1] + losses.cable[1]);
        let extra_w = match self.target.model.form {
            LpvForm::Derived => extra,
            LpvForm::Paper => Vector2::new(extra[0], extra[1] * ct),
        };
        (wk + extra_w).norm_squared() * dt
    }

    /// The run table's row of a finished run.
    fn result(&self, draws: RunDraws, st: LaneState) -> RunResult {
        let s = &self.settings;
        let t = &self.target;
        let RunDraws { g, kind, x0, theta0, w } = draws;
        let budget = t.d * t.d * (1.0 + 1e-9) + 1e-300;
        let covered = s.plant == PlantSet::Covered || st.energy_total <= budget;
        RunResult {
            index: g,
            run_seed: run_seed(s.seed, g as u64),
            kind,
            energy_injected: w.energy(),
            peak_w: w.peak(),
            description: w.description,
            theta0,
            x0_rx: x0.dot(&(t.r * x0)),
            energy_total: st.energy_total,
            max_xrx: st.max_xrx,
            ratio: st.max_xrx / (t.c2 * t.c2),
            t_at_max: st.t_at_max,
            theta_excursion: st.theta_excursion,
            covered,
            diverged: st.diverged,
        }
    }
}

/// Runs stepped together by [`Prepared::run_batch`]: independent runs overlap in the processor
/// (a run alone is latency-bound); measured in docs/performance.md.
pub const LANES: usize = 4;

/// What one run drew from its stream.
struct RunDraws {
    g: usize,
    kind: DisturbanceKind,
    x0: Vector4<f64>,
    theta0: f64,
    w: SampledDisturbance,
}

/// A run's state and running figures.
#[derive(Clone, Copy)]
struct LaneState {
    y: SVector<f64, 6>,
    /// `(sin, cos)` of `y[1]`.
    sc_theta: (f64, f64),
    max_xrx: f64,
    t_at_max: f64,
    energy_total: f64,
    theta_excursion: f64,
    diverged: bool,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::verify::eq48_plain_target;

    fn settings(runs: usize) -> McSettings {
        McSettings { runs, seed: 42, dt: 1e-3, ..McSettings::default() }
    }

    #[test]
    fn runs_are_reproducible_and_bounded() {
        let t = eq48_plain_target(1.0);
        let p = Prepared::new(&t, &settings(5)).unwrap();
        for g in 0..5 {
            let a = p.run(g).unwrap();
            let b = p.run(g).unwrap();
            assert_eq!(a, b);
            assert!((a.x0_rx - 1.0).abs() < 1e-12);
            assert!((a.energy_injected - 1.0).abs() < 1e-12, "{a:?}");
            assert!(a.covered && !a.diverged && !a.violation(), "{a:?}");
            assert!(a.max_xrx >= 1.0 - 1e-12, "{a:?}");
        }
    }

    /// The run as it was written before the lanes: one run, [`rk4_step`], the true sin/cos of
    /// both joint angles at every stage, the energy from its own model evaluation.
    fn plain_run(p: &Prepared, g: usize) -> RunResult {
        use crate::model::rk4_step;
        let draws = p.draw(g).unwrap();
        let (s, t) = (&p.settings, &p.target);
        let mut y = SVector::<f64, 6>::from([
            0.0,
            draws.theta0,
            draws.x0[3] / draws.theta0.cos(),
            draws.x0[1],
            draws.x0[0],
            draws.x0[2],
        ]);
        let xrx = |y: &SVector<f64, 6>| {
            let x = Vector4::new(y[4], y[3], y[5], y[1].cos() * y[2]);
            x.dot(&(t.r * x))
        };
        let mut st = LaneState {
            y,
            sc_theta: (0.0, 0.0),
            max_xrx: xrx(&y),
            t_at_max: 0.0,
            energy_total: 0.0,
            theta_excursion: 0.0,
            diverged: false,
        };
        let still = BaseSample::default();
        for k in 0..p.steps {
            let wk = draws.w.at_step(k);
            let torque = |y: &SVector<f64, 6>| {
                let x = Vector4::new(y[4], y[3], y[5], y[1].cos() * y[2]);
                let tau = p.gain_at(y[1]) * x + p.injected(&wk, y[1].cos());
                Torques { elevation: tau[0], azimuth: tau[1] }
            };
            let joint = JointState::new(y[0], y[1], y[2], y[3]);
            let (_, losses) = p.gimbal.accelerations(&joint, &still, &torque(&y));
            st.energy_total += p.step_energy(&wk, &losses, y[1].cos(), s.plant == PlantSet::Full);
            let mut f = |_t: f64, y: &SVector<f64, 6>| {
                let joint = JointState::new(y[0], y[1], y[2], y[3]);
                let d = p.gimbal.derivative(&joint, &still, &torque(y));
                SVector::<f64, 6>::from([d[0], d[1], d[2], d[3], y[3], y[1].cos() * y[2]])
            };
            y = rk4_step(&mut f, k as f64 * s.dt, &y, s.dt);
            let v = xrx(&y);
            let t_next = (k + 1) as f64 * s.dt;
            if !v.is_finite() || y[2].abs() > DIVERGENCE_RATE || y[3].abs() > DIVERGENCE_RATE {
                st.diverged = true;
                st.max_xrx = f64::INFINITY;
                st.t_at_max = t_next;
                break;
            }
            if v > st.max_xrx {
                st.max_xrx = v;
                st.t_at_max = t_next;
            }
            st.theta_excursion = st.theta_excursion.max((y[1] - draws.theta0).abs());
        }
        p.result(draws, st)
    }

    fn assert_lanes_match_plain(t: &FtbDesign, s: &McSettings, runs: usize) -> Vec<RunResult> {
        let p = Prepared::new(t, s).unwrap();
        let gs: Vec<usize> = (0..runs).collect();
        let batch: Vec<RunResult> = p.run_batch(&gs).into_iter().map(|r| r.unwrap()).collect();
        for (g, b) in gs.iter().zip(&batch) {
            let plain = plain_run(&p, *g);
            // bit for bit: PartialEq on f64 would let -0 equal +0
            assert_eq!(format!("{b:?}"), format!("{plain:?}"), "run {g}");
            assert_eq!(format!("{:?}", p.run(*g).unwrap()), format!("{plain:?}"), "run {g} alone");
        }
        batch
    }

    #[test]
    fn lanes_equal_the_plain_loop_bit_for_bit() {
        // 6 runs: a full batch of LANES and a short one; covered and full plants; paper and
        // derived forms; a fixed theta and a theta range (gain rescheduled at every stage).
        let t = eq48_plain_target(0.5);
        assert_lanes_match_plain(&t, &settings(6), 6);
        assert_lanes_match_plain(&t, &McSettings { plant: PlantSet::Full, ..settings(6) }, 6);
        let mut ranged = eq48_plain_target(0.5);
        ranged.model = crate::lpv::LpvModel::new(ranged.model.params.clone(), LpvForm::Derived);
        ranged.polytope = ranged
            .model
            .polytope(&crate::lpv::SchedulingBox {
                omega_ax0: 0.5,
                omega_ay0: 0.5,
                theta: crate::lpv::ThetaRange { min: (-10f64).to_radians(), max: 30f64.to_radians() },
            })
            .unwrap();
        ranged.gains = vec![crate::paper::eq48_gains()[0]; ranged.polytope.len()];
        let r = assert_lanes_match_plain(&ranged, &McSettings { plant: PlantSet::Full, ..settings(5) }, 5);
        assert!(r.iter().any(|r| r.theta0 != r.theta0.round()), "theta0 drawn in the range");
    }

    #[test]
    fn a_diverging_lane_ends_as_alone() {
        // Positive feedback diverges; its batch mates are the same diverging runs of other seeds.
        let t = eq48_plain_target(1.0).with_gains_scaled(-3.0);
        let r = assert_lanes_match_plain(&t, &settings(3), 3);
        assert!(r.iter().all(|r| r.diverged && r.t_at_max < 1.0), "{r:?}");
    }

    #[test]
    fn full_plant_counts_friction_energy() {
        let t = eq48_plain_target(1.0);
        let s = McSettings { plant: PlantSet::Full, ..settings(2) };
        let p = Prepared::new(&t, &s).unwrap();
        let r = p.run(0).unwrap();
        // 0.75 N m of Coulomb friction whenever a joint moves: far beyond d^2 = 1 over 1 s? At least
        // counted: the total differs from the injected energy.
        assert!(r.energy_total != r.energy_injected, "{r:?}");
    }

    #[test]
    fn gains_scaled_down_break_the_bound() {
        // With 1/100 of the gains, a worst-case push over 1 s grows x'Rx well beyond a tight c2.
        let t = eq48_plain_target(1.0).with_gains_scaled(0.01).with_claimed_c2(1.5);
        let s = McSettings { kinds: vec![DisturbanceKind::WorstCase], ..settings(3) };
        let p = Prepared::new(&t, &s).unwrap();
        let r = p.run(0).unwrap();
        assert!(r.violation(), "{r:?}");
    }
}

#[cfg(test)]
mod timing {
    use super::*;
    use crate::verify::eq48_plain_target;

    /// `cargo test -p gimbal --lib verify::monte_carlo::timing -- --ignored --nocapture`
    #[test]
    #[ignore]
    fn one_paper_run_at_1e4() {
        let t = eq48_plain_target(13.0);
        let p = Prepared::new(&t, &McSettings::default()).unwrap();
        for g in 0..5 {
            let start = std::time::Instant::now();
            let r = p.run(g).unwrap();
            println!("{:?} {:.3} s: {r:?}", r.kind, start.elapsed().as_secs_f64());
        }
    }
}

/// The step-size study of `gimbal verify` (docs/performance.md): every reported per-run metric
/// of `runs.csv` at several dt against dt = 1e-5 s, per disturbance kind.
/// `cargo test --release -p gimbal --lib verify::monte_carlo::convergence -- --ignored --nocapture`
#[cfg(test)]
mod convergence {
    use super::*;

    /// The convergent columns of `runs.csv` (`t_at_max` left out: a grid quantity; `theta0_deg`,
    /// `x0_rx` drawn, not integrated).
    fn metrics(r: &RunResult) -> [(&'static str, f64); 6] {
        [
            ("energy_injected", r.energy_injected),
            ("energy_total", r.energy_total),
            ("peak_w", r.peak_w),
            ("max_xrx", r.max_xrx),
            ("ratio", r.ratio),
            ("theta_excursion_deg", r.theta_excursion.to_degrees()),
        ]
    }

    #[test]
    #[ignore]
    fn runs_against_a_fine_step() {
        let design = crate::synthesis::design(&crate::config::design::DesignSetup::paper()).unwrap();
        let target = FtbDesign::from_design(&design).unwrap();
        let runs: Vec<usize> = (0..10).collect();
        for plant in [PlantSet::Covered, PlantSet::Full] {
            let at = |dt: f64| {
                let s = McSettings { runs: runs.len(), dt, plant, ..McSettings::default() };
                let p = Prepared::new(&target, &s).unwrap();
                p.run_batch(&runs).into_iter().map(|r| r.unwrap()).collect::<Vec<_>>()
            };
            let reference = at(1e-5);
            let names = metrics(&reference[0]).map(|m| m.0);
            println!(
                "\nplant {}: worst relative deviation from dt = 1e-5 s over runs 0-9 (2 per kind), \
                 the noise runs apart",
                plant.name()
            );
            println!("| dt (s) | {} | noise runs, worst | worst of the others, where |", names.join(" | "));
            println!("|{}", " --- |".repeat(names.len() + 3));
            for dt in [4e-4, 2e-4, 1e-4, 5e-5] {
                let rs = at(dt);
                let (mut per_metric, mut per_kind) = ([0.0f64; 6], [0.0f64; 5]);
                let (mut noise, mut worst) = (0.0f64, (0.0f64, String::new()));
                for (a, b) in rs.iter().zip(&reference) {
                    for (i, ((name, x), (_, y))) in metrics(a).into_iter().zip(metrics(b)).enumerate() {
                        let rel = if x == y { 0.0 } else { (x - y).abs() / y.abs() };
                        let k = DisturbanceKind::ALL.iter().position(|x| *x == b.kind).expect("in ALL");
                        per_kind[k] = per_kind[k].max(rel);
                        if b.kind == DisturbanceKind::Noise {
                            noise = noise.max(rel);
                            continue;
                        }
                        per_metric[i] = per_metric[i].max(rel);
                        if rel > worst.0 {
                            worst = (rel, format!("run {} ({}) {name}", b.index, b.kind.name()));
                        }
                    }
                }
                let cells: Vec<String> = per_metric.iter().map(|x| format!("{x:.2e}")).collect();
                println!("| {dt:e} | {} | {noise:.2e} | {:.2e} {} |", cells.join(" | "), worst.0, worst.1);
                let kinds: Vec<String> = per_kind.iter().map(|x| format!("{x:.2e}")).collect();
                println!("|   by kind (sine, step, pulse, noise, worst-case): {} |", kinds.join(", "));
            }
        }
    }
}
