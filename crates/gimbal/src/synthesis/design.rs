//! The whole design process ([`design`]): the setup's combined checks, the polytope, the
//! synthesis, the spectra, warnings and notes, and the [`Design`] record written as the design JSON.

use super::result::{
    self, CertificateJson, DesignSettings, PaperComparison, SolverReport, VertexJson, to_rows,
};
use super::spec::{self, DesignSetup, FtbSpec, Mode, Scheduling, SynthesisOptions};
use super::{Design, budget, max_gain_norm, plant_vertices, spectrum, synthesize};
use crate::error::{Error, Result};
use crate::format::sig_trim;
use crate::lpv::SchedulingBox;
use nalgebra::DMatrix;

/// The number of vertices of the polytope of a box (1, 2, 4 or 8).
pub(crate) fn vertex_count(bounds: &SchedulingBox) -> usize {
    bounds.sides().iter().map(|&(lo, hi)| if hi > lo { 2 } else { 1 }).product()
}

/// Checks the combination of box, specification and options that the individual validations
/// cannot: the paper's scheduling rule needs the paper's 4-vertex box with non-negative weights,
/// and analysis gains must come one per vertex.
pub(crate) fn check_setup(bounds: &SchedulingBox, spec: &FtbSpec, options: &SynthesisOptions) -> Result<()> {
    spec.validate()?;
    options.validate()?;
    bounds.validate()?;
    let n = vertex_count(bounds);
    if options.scheduling == Scheduling::Paper {
        if !bounds.theta.is_fixed() || bounds.omega_ax0 <= 0.0 || bounds.omega_ay0 <= 0.0 {
            return Err(Error::input(
                None,
                "scheduling",
                format!(
                    "\"paper\" (eqs 49-52) is defined for the paper's 4-vertex box only (fixed theta, \
                     omega_ax0 > 0, omega_ay0 > 0); this box has {n} vertices. Use \"exact\""
                ),
            ));
        }
        if bounds.omega_ax0 + bounds.omega_ay0 > 1.0 {
            return Err(Error::input(
                None,
                "scheduling",
                format!(
                    "\"paper\": the weights of eqs 49-52 are negative where |omega_ax| + |omega_ay| > 1 \
                     rad/s, and this box reaches omega_ax0 + omega_ay0 = {} rad/s. Use \"exact\"",
                    bounds.omega_ax0 + bounds.omega_ay0
                ),
            ));
        }
    }
    if options.mode == Mode::Analysis
        && let Some(g) = &options.gains
    {
        if g.len() != n {
            return Err(Error::input(
                None,
                "gains",
                format!("{} gains given, but the box has {n} vertices (one gain per vertex)", g.len()),
            ));
        }
        if let Some((j, k)) = g.iter().enumerate().find(|(_, k)| k.shape() != (2, 4)) {
            return Err(Error::input(
                None,
                format!("gains[{j}]"),
                format!("is {} x {}, expected 2 x 4 (inputs x states)", k.nrows(), k.ncols()),
            ));
        }
    }
    Ok(())
}

fn is_paper_box(bounds: &SchedulingBox) -> bool {
    bounds.theta.is_fixed() && bounds.omega_ax0 > 0.0 && bounds.omega_ay0 > 0.0
}

/// The whole design process for a design problem: polytope, synthesis, independent check,
/// closed-loop spectra, warnings, and the [`Design`] written to the design JSON.
///
/// # Errors
/// Besides the synthesis's own, [`Error::Input`] for a setup with a `[loop]` specification: that
/// design is searched with closed-loop runs (`tune::design_to_loop`, `gimbal design`, a study).
pub fn design(setup: &DesignSetup) -> Result<Design> {
    if setup.loop_spec.is_some() {
        return Err(Error::input(
            setup.source.as_deref(),
            "loop",
            "a design to a [loop] specification is searched with closed-loop runs: use `gimbal design`, a \
             study, the designer, or gimbal::tune::design_setup (the synthesis alone cannot measure it)",
        ));
    }
    check_setup(&setup.bounds, &setup.spec, &setup.options)?;
    let model = setup.model();
    let poly = model.polytope(&setup.bounds)?;
    let vertices = plant_vertices(&poly);
    let syn = synthesize(&vertices, &setup.spec, &setup.options)?;
    let spectra =
        spectrum::closed_loop_spectra(&model, &poly, &syn.solution.gains, setup.options.scheduling)?;
    let opts = &setup.options;
    let mut warnings = Vec::new();
    if !spectra.hurwitz {
        warnings.push(format!(
            "closed-loop poles with non-negative real part (largest {:.4e} 1/s): the design is FTB on \
             [0, T] but not stable (FTB only places the vertex poles left of alpha/2 = {:.4}); enable \
             [stability]",
            spectra.max_real,
            syn.spec.alpha / 2.0
        ));
    }
    if opts.mode == Mode::MinC2 && opts.gain_bound.is_none() {
        warnings.push(format!(
            "min-c2 without a gain bound: with G = B the minimum is degenerate (c2 tends to c1 e^(alpha \
             T/2) while the gains grow without limit; here max ||K_j|| = {:.3e}); set gain_bound",
            max_gain_norm(&syn.solution.gains)
        ));
    }
    if opts.mode == Mode::MinC2 && syn.solution.c2 > setup.spec.c2 {
        warnings.push(format!(
            "the smallest certified c2 = {} exceeds the configured c2 = {}",
            sig_trim(syn.solution.c2, 6),
            setup.spec.c2
        ));
    }
    let cap = setup.spec.alpha_cap();
    if matches!(opts.mode, Mode::Feasibility | Mode::MaxMargin) && setup.spec.alpha > 0.9 * cap {
        warnings.push(format!(
            "alpha = {} is within 10% of its cap ln(c2^2/c1^2)/T = {cap:.4}: the gains grow steeply there",
            setup.spec.alpha
        ));
    }
    if !setup.bounds.theta.is_fixed() {
        warnings.push(
            "A is not affine in theta: the certificate covers the 8-vertex polytope, which only \
             approximates the model between theta_min and theta_max; the closed-loop spectrum is \
             checked on a theta grid with the model's own matrices"
                .into(),
        );
    }
    if opts.scheduling == Scheduling::Paper {
        warnings.push(
            "scheduling = paper: eqs 49-52 do not reproduce A(p) from the vertices, so every \
             Theta_ij < 0 (all ordered pairs) is imposed; the certificate then holds for any \
             weights, the paper's included"
                .into(),
        );
    }
    if let Some(tl) = opts.solver.time_limit_s
        && syn.solve_time_s > tl
    {
        warnings.push(format!("the solves took {:.3} s in all (limit {tl} s per solve)", syn.solve_time_s));
    }
    if let Some(b) = &setup.budget {
        let g = budget::guaranteed_peak(&setup.spec.r, syn.solution.c2);
        if g[0] > b.error_bound[0] * (1.0 + 1e-9) || g[1] > b.error_bound[1] * (1.0 + 1e-9) {
            warnings.push(format!(
                "the certificate guarantees |e_y| <= {} and |e_z| <= {} deg/s, more than the {} and {} deg/s \
                 the disturbance budget assumed for the model residual: d does not cover runs with such \
                 errors (lower the tolerance's demand, or raise the gains)",
                sig_trim(g[0].to_degrees(), 4),
                sig_trim(g[1].to_degrees(), 4),
                sig_trim(b.error_bound[0].to_degrees(), 4),
                sig_trim(b.error_bound[1].to_degrees(), 4)
            ));
        }
    }
    let peak_bound = match &setup.budget {
        Some(b) => budget_peak(setup, b, &vertices, &syn.solution.gains, &mut warnings)?,
        None => None,
    };
    let paper_comparison = (is_paper_box(&setup.bounds) && poly.len() == 4).then(|| {
        let pg: Vec<DMatrix<f64>> = crate::paper::eq48_gains().iter().map(spec::gain_to_dmatrix).collect();
        PaperComparison {
            paper_gains: pg.iter().map(to_rows).collect(),
            relative_difference: syn
                .solution
                .gains
                .iter()
                .zip(&pg)
                .map(|(k, p)| (k - p).norm() / p.norm())
                .collect(),
        }
    });
    let mut notes = Vec::new();
    if setup.bounds.theta.is_fixed()
        && (setup.bounds.theta.min - spec::PAPER_THETA_DEG.to_radians()).abs() < 1e-12
    {
        notes.push(format!(
            "theta = {} deg is this project's choice: the paper does not state it (docs/synthesis.md)",
            spec::PAPER_THETA_DEG
        ));
    }
    if matches!(opts.mode, Mode::Feasibility | Mode::MaxMargin) && setup.spec.alpha == spec::PAPER_ALPHA {
        notes.push(format!(
            "alpha = {} 1/s is this project's choice: the paper does not state it (docs/synthesis.md)",
            spec::PAPER_ALPHA
        ));
    }
    if setup.gains_are_paper {
        notes.push("the analysed gains are the paper's published eq 48 gains".into());
    }
    let s = &setup.spec;
    let settings = DesignSettings {
        c1: s.c1,
        c2: s.c2,
        t: s.t,
        d: s.d,
        alpha: syn.spec.alpha,
        alpha_cap: cap,
        r: to_rows(&s.r),
        mode: opts.mode,
        scheduling: opts.scheduling,
        theta_min: setup.bounds.theta.min,
        theta_max: setup.bounds.theta.max,
        omega_ax0: setup.bounds.omega_ax0,
        omega_ay0: setup.bounds.omega_ay0,
        form: setup.form,
        gimbal: setup.gimbal_ref.clone(),
        gimbal_params: setup.params.clone(),
        gain_bound: opts.gain_bound,
        stability: opts.stability,
        alpha_search: matches!(opts.mode, Mode::MinC2 | Mode::Analysis).then_some(opts.alpha_search),
        solver: opts.solver,
        pole_region: opts.pole_region,
        hinf: opts.hinf.clone(),
        decay_search: (opts.mode == Mode::MaxDecay).then_some(opts.decay_search),
        loop_spec: None,
        notes,
    };
    let vertices_json = poly
        .vertices
        .iter()
        .zip(&vertices)
        .map(|(v, pv)| VertexJson {
            omega_ax: v.point.omega_ax,
            omega_ay: v.point.omega_ay,
            theta: v.point.theta,
            a: to_rows(&pv.a),
            b: to_rows(&pv.b),
            g: to_rows(&pv.g),
        })
        .collect();
    let sol = &syn.solution;
    let ver = &syn.verification;
    Ok(Design {
        format: result::FORMAT.into(),
        version: result::VERSION,
        settings,
        vertices: vertices_json,
        gains: sol.gains.iter().map(to_rows).collect(),
        certificate: CertificateJson {
            q1: to_rows(&sol.q1),
            q2: to_rows(&sol.q2),
            l: sol.l.iter().map(to_rows).collect(),
            x: to_rows(&sol.x),
            lambda1: sol.lambda1,
            lambda2: sol.lambda2,
            lambda3: sol.lambda3,
            c2: sol.c2,
            c2_lmi: ver.c2_lmi,
            c2_lyapunov: ver.c2_lyapunov,
            min_margin: ver.min_margin,
            conditions: ver.checks.clone(),
            lmi_layer_certified: sol.layer_certified,
            certified: ver.passed,
            gamma: sol.gamma,
            gamma_min: syn.gamma_min,
            decay_rate_max: syn.decay_rate_max,
            pole_region: result::PoleRegionClaim::of(syn.options.stability, syn.options.pole_region),
        },
        tmin: ver.tmin,
        solver: SolverReport {
            status: sol.status.clone(),
            iterations: sol.iterations,
            solve_time_s: syn.solve_time_s,
            solves: syn.solves,
        },
        spectra,
        alpha_search: syn.alpha_search,
        decay_search: syn.decay_search,
        paper_comparison,
        warnings,
        budget: setup.budget.clone(),
        tolerance: setup.tolerance.map(|tol| {
            let deg = |v: [f64; 2]| [v[0].to_degrees(), v[1].to_degrees()];
            result::ToleranceReport {
                peak_error_deg_s: deg(tol.peak_error),
                integral_deg: deg(tol.integral),
                guaranteed_peak_deg_s: deg(budget::guaranteed_peak(&setup.spec.r, sol.c2)),
            }
        }),
        loop_search: None,
        peak_bound,
    })
}

/// The invariant-ellipsoid bound ([`super::peak`]) of the design's loop for the amplitude bounds of
/// its budget, with the budget's assumption on the errors brought down to the bound itself: the
/// budget bounds the model residual for errors up to `E` (first the tolerance); if the certified
/// bound `P` is at most `E`, the argument closes (while `|e| <= E`, `|w| <= b`, so `|e| <= P <= E`),
/// and the budget is derived again for `E = P`, a few times. `None` (with a warning) when no bound
/// closes the argument.
fn budget_peak(
    setup: &DesignSetup,
    b: &budget::DisturbanceBudget,
    vertices: &[super::PlantVertex],
    gains: &[DMatrix<f64>],
    warnings: &mut Vec<String>,
) -> Result<Option<super::peak::PeakBound>> {
    let c = spec::Hinf::default().c(vertices[0].a.nrows());
    let model = setup.model();
    let (mut e, mut amp) = (b.error_bound, b.peak);
    let mut best: Option<super::peak::PeakBound> = None;
    let mut solves = 0;
    for _ in 0..4 {
        let near = best.as_ref().map(|p| p.alpha.clone());
        let p = match super::peak::peak_bound_near(vertices, gains, &c, &amp, (0.01, 2000.0), near.as_deref())
        {
            Ok(p) => p,
            Err(Error::Infeasible(_) | Error::Numerical(_)) => break,
            Err(err) => return Err(err),
        };
        solves += p.solves;
        if p.bound[0] > e[0] || p.bound[1] > e[1] {
            break;
        }
        let next = [p.bound[0], p.bound[1]];
        best = Some(super::peak::PeakBound { error_bound_assumed: e.to_vec(), solves, ..p });
        // converged: deriving the budget again would change the bound by less than this
        if next[0] >= 0.99 * e[0] && next[1] >= 0.99 * e[1] {
            break;
        }
        e = next;
        amp = budget::derive_budget(&model, &setup.bounds, &b.bounds, setup.spec.t, e)?.peak;
    }
    if best.is_none() {
        warnings.push(
            "no invariant ellipsoid bounds the errors within the budget's tolerance: no peak guarantee for \
             amplitude-bounded disturbances"
                .into(),
        );
    }
    Ok(best)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{
        Channel, Controller, ControllerState, Hardware, Measurement, RateCommand, ScheduledStateFeedback,
    };
    use crate::model::Torques;
    use crate::sim::{Signal, Sine, TorqueProfile, paper_experiment, run_experiment};
    use crate::synthesis::FtbDesign;

    /// A controller that adds a torque of `a` N m per axis at the motors, `|d| <= a`: bang-bang
    /// with the sign of the axis' error (`switch: None`: it pushes the error away from zero), or the
    /// shape of the linear loop's worst case for a peak at a given time: `-a s` until a switch time,
    /// `+a s` after (`switch: Some([(t, s); 2])`; the error's response to a torque step changes sign
    /// once, a few ms after the step). The clock is the controller state's free slot 1.
    struct Pushed<'a> {
        inner: &'a ScheduledStateFeedback,
        a: f64,
        switch: Option<[(f64, f64); 2]>,
    }

    impl Controller for Pushed<'_> {
        fn name(&self) -> &str {
            "pushed"
        }
        fn output(&self, xc: &ControllerState, m: &Measurement, cmd: &RateCommand) -> Torques {
            let u = self.inner.output(xc, m, cmd);
            let sign = |v: f64| {
                if v > 0.0 {
                    1.0
                } else if v < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            };
            let push = |i: usize, e: f64| match self.switch {
                None => self.a * sign(e),
                Some(sw) => self.a * sw[i].1 * if xc[1] < sw[i].0 { -1.0 } else { 1.0 },
            };
            Torques {
                elevation: u.elevation + push(0, m.omega_ey - cmd.omega_ey),
                azimuth: u.azimuth + push(1, m.omega_ez - cmd.omega_ez),
            }
        }
        fn state_derivative(
            &self,
            xc: &ControllerState,
            m: &Measurement,
            cmd: &RateCommand,
        ) -> ControllerState {
            let mut d = self.inner.state_derivative(xc, m, cmd);
            d[1] = 1.0;
            d
        }
        fn schedule(&self, m: &Measurement) -> Option<crate::control::Schedule> {
            self.inner.schedule(m)
        }
    }

    /// A square wave of amplitude at most `a` at `f` Hz: its Fourier series to the 7th harmonic,
    /// scaled so that the series' own maximum (Gibbs' overshoot included) is `a`.
    fn square(a: f64, f: f64) -> Signal {
        let sines: Vec<Sine> = (0..4)
            .map(|k| {
                let h = (2 * k + 1) as f64;
                Sine { amplitude: 4.0 / (std::f64::consts::PI * h), frequency_hz: f * h, phase: 0.0 }
            })
            .collect();
        let s = Signal::sines(sines.clone());
        let top =
            (0..20_000).map(|i| s.value_and_rate(i as f64 / (20_000.0 * f)).0.abs()).fold(0.0, f64::max);
        Signal::sines(sines.into_iter().map(|x| Sine { amplitude: x.amplitude * a / top, ..x }).collect())
    }

    /// The invariant-ellipsoid bound on the nonlinear plant (issue #21): the paper's two runs with
    /// Table 1 friction, the continuous-time loop of a decentralised PI state feedback near
    /// `ftb-tuned`'s gains (the certificate's loop; ideal sensors), with a worst-case-shaped
    /// disturbance of amplitude `a` on top of the physical ones: bang-bang pushing each error, a
    /// square wave at the loop's resonance, and the linear loop's worst
    /// shape for a peak (a reversal 5.5 ms before the undisturbed run's peak, both signs). The bound is certified for the budget's
    /// amplitudes plus `a` (at the motors: `G = B`; at the joints: as more Coulomb friction), the
    /// budget's error assumption brought down to the bound; no run exceeds it, and the worst comes
    /// within a factor 3 of it (it is not vacuous).
    #[test]
    fn no_worst_case_shaped_disturbance_within_the_bounds_exceeds_the_peak_bound() {
        let mut setup = crate::config::design::parse_design(
            include_str!("../../../../examples/design-spec.toml"),
            None,
            None,
        )
        .unwrap();
        setup.loop_spec = None;
        let model = setup.model();
        let poly = model.polytope(&setup.bounds).unwrap();
        let vertices = super::super::plant_vertices(&poly);
        let (kp, z) = ([104.0, 342.0], [99.0, 72.0]);
        let k = nalgebra::Matrix2x4::new(-kp[0] * z[0], -kp[0], 0.0, 0.0, 0.0, 0.0, -kp[1] * z[1], -kp[1]);
        let gains: Vec<DMatrix<f64>> =
            vertices.iter().map(|_| DMatrix::from_fn(2, 4, |i, j| k[(i, j)])).collect();
        let c = spec::Hinf::default().c(4);
        let a = 0.25;
        let budget = setup.budget.clone().unwrap();
        // the certified bound for extra amplitude a at the motors (`motor`) or at the joints
        let certify = |motor: bool| -> Vec<f64> {
            let mut bounds = budget.bounds.clone();
            if !motor {
                bounds.coulomb = [bounds.coulomb[0] + a, bounds.coulomb[1] + a];
            }
            let mut e = budget.error_bound;
            let (mut p, mut near): (Vec<f64>, Option<Vec<f64>>) = (Vec::new(), None);
            for _ in 0..3 {
                let mut amp =
                    budget::derive_budget(&model, &setup.bounds, &bounds, setup.spec.t, e).unwrap().peak;
                if motor {
                    amp = [amp[0] + a, amp[1] + a];
                }
                let q = super::super::peak::peak_bound_near(
                    &vertices,
                    &gains,
                    &c,
                    &amp,
                    (0.01, 2000.0),
                    near.as_deref(),
                )
                .unwrap();
                assert!(q.certified && q.bound[0] <= e[0] && q.bound[1] <= e[1], "{q:?} against {e:?}");
                e = [q.bound[0], q.bound[1]];
                near = Some(q.alpha);
                p = q.bound;
            }
            p
        };
        let (at_motor, at_joint) = (certify(true), certify(false));
        let ftb = FtbDesign {
            model: model.clone(),
            polytope: poly.clone(),
            scheduling: setup.options.scheduling,
            gains: vec![k; vertices.len()],
            c1: setup.spec.c1,
            c2: setup.spec.c2,
            t: setup.spec.t,
            d: setup.spec.d,
            r: nalgebra::Matrix4::from_fn(|i, j| setup.spec.r[(i, j)]),
            certificate: None,
        };
        let pi = ScheduledStateFeedback::from_design("pi", &ftb).unwrap();
        let f_res = (kp[0] * z[0] / model.params.inner.yy).sqrt() / std::f64::consts::TAU;
        let mut worst = 0.0f64;
        for ch in [Channel::Pitch, Channel::Yaw] {
            let mut e = paper_experiment(ch);
            e.hardware = Hardware::ideal();
            e.certificate = None;
            let none = run_experiment(&e, &pi).unwrap().metrics;
            // the loop's torque-step response changes sign after about 5-6 ms on both axes
            let before = 5.5e-3;
            let t = [none.pitch.max_abs_time - before, none.yaw.max_abs_time - before];
            let pushed: Vec<Pushed> = [None, Some([1.0, 1.0]), Some([-1.0, -1.0])]
                .into_iter()
                .map(|s| Pushed { inner: &pi, a, switch: s.map(|s: [f64; 2]| [(t[0], s[0]), (t[1], s[1])]) })
                .collect();
            let mut runs: Vec<(&str, TorqueProfile, &dyn Controller, &Vec<f64>)> = vec![
                ("none", TorqueProfile::zero(), &pi, &at_joint),
                ("bang-bang at the motors", TorqueProfile::zero(), &pushed[0], &at_motor),
                (
                    "resonant square wave",
                    TorqueProfile { elevation: square(a, f_res), azimuth: square(a, f_res) },
                    &pi,
                    &at_joint,
                ),
            ];
            for p in &pushed[1..] {
                runs.push(("reversal before the peak", TorqueProfile::zero(), p, &at_motor));
            }
            for (what, torque, ctl, bound) in runs {
                e.scenario.torque = torque;
                let m = run_experiment(&e, ctl).unwrap().metrics;
                assert!(
                    m.peak_torque[0] < 2.0 && m.peak_torque[1] < 2.0,
                    "{what}: torque {:?}",
                    m.peak_torque
                );
                let peak = [m.pitch.max_abs, m.yaw.max_abs];
                eprintln!(
                    "{} {what}: |e_y| {:.4} |e_z| {:.4} deg/s (at {:.3} / {:.3} s), bound {:.4} / {:.4} deg/s",
                    ch.as_str(),
                    peak[0].to_degrees(),
                    peak[1].to_degrees(),
                    m.pitch.max_abs_time,
                    m.yaw.max_abs_time,
                    bound[0].to_degrees(),
                    bound[1].to_degrees()
                );
                for i in 0..2 {
                    assert!(peak[i] <= bound[i], "{what}: {peak:?} above the bound {bound:?}");
                    worst = worst.max(peak[i] / bound[i]);
                }
            }
        }
        assert!(worst > 1.0 / 3.0, "the worst run reaches only {worst} of the bound");
    }
}
