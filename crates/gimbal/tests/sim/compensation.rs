//! The compensation (friction and base-motion feed-forward) on the nonlinear plant: it helps on the
//! paper's runs and does not chatter where friction feed-forward is known to (at rest, at slow
//! reversals), with the "stable" v_s_hat = 2e-3 rad/s; a sharper one than the plant does.

use gimbal::GimbalParams;
use gimbal::control::compensation::{Compensated, Compensation, FrictionFeedForward};
use gimbal::control::{Channel, CommandProfile, Controller, Pi, Sampling};
use gimbal::model::CoulombModel;
use gimbal::sim::{BaseMotion, Experiment, Signal, Sine, Timing, paper_experiment, run_experiment};
use std::sync::Arc;

/// A PI on the margin rule with one sample of delay at 1 kHz (the gains of the friction note's
/// yardstick, close to `pi-best`'s), run as it would be: 1 kHz, one sample late.
fn pi() -> Pi {
    Pi::new("pi", [116.39, 291.23], [90.16, 87.60]).unwrap()
}

fn sampled(mut e: Experiment, seconds: f64) -> Experiment {
    e.sampling = Sampling::Sampled { rate_hz: 1000.0 };
    e.computation_delay_samples = 1;
    e.certificate = None;
    e.scenario.timing = Timing::new(seconds, e.scenario.timing.dt(), 5).unwrap();
    e
}

/// The IAE of both axes (pitch + yaw), rad.
fn iae(e: &Experiment, c: &dyn Controller) -> f64 {
    let r = run_experiment(e, c).unwrap();
    r.metrics.pitch.iae + r.metrics.yaw.iae
}

fn with(comp: Compensation) -> Compensated {
    Compensated::new(Arc::new(pi()), comp)
}

#[test]
fn feed_forward_helps_on_the_paper_runs() {
    let comp = with(Compensation::nominal(&GimbalParams::paper()));
    for ch in [Channel::Pitch, Channel::Yaw] {
        let e = sampled(paper_experiment(ch), 13.0);
        let (a, b) = (iae(&e, &pi()), iae(&e, &comp));
        assert!(b < 0.7 * a, "{ch:?}: {b} with, {a} without");
    }
}

#[test]
fn no_chatter_at_rest_nor_at_slow_reversals() {
    let p = GimbalParams::paper();
    let nominal = with(Compensation::nominal(&p));
    let mut rest = sampled(paper_experiment(Channel::Pitch), 2.0);
    rest.scenario.base = BaseMotion::still();
    rest.command = CommandProfile::zero();
    // the base turning back and forth at 0.25 Hz: the joints pass through zero rate slowly
    let mut slow = sampled(paper_experiment(Channel::Pitch), 4.0);
    let s = || Signal::sines(vec![Sine { amplitude: 3f64.to_radians(), frequency_hz: 0.25, phase: 0.0 }]);
    slow.scenario.base = BaseMotion { p: s(), q: s(), r: s() };
    slow.command = CommandProfile::zero();
    // At rest both sit on the drift floor (2 axes x 7.27e-5 rad/s x 2 s = 2.9e-4 rad): the
    // feed-forward's estimate of the joint rate carries the drift, so it leaves the integrator the
    // same friction to hold; 1 % covers the transient. Chatter would be several times the floor.
    for (name, e, tol) in [("rest", &rest, 1.01), ("slow reversals", &slow, 1.0)] {
        let (a, b) = (iae(e, &pi()), iae(e, &nominal));
        assert!(b <= a * tol, "{name}: {b} with the feed-forward, {a} without");
    }
    // `gimbal reproduce`'s pi-best-comp (pi-best's gains with the compensation) against pi-best,
    // the same two runs
    let (best, comp) = (pi_best(), pi_best_comp());
    for (name, e) in [("rest", &rest), ("slow reversals", &slow)] {
        let (a, b) = (iae(e, &best), iae(e, &comp));
        assert!(b <= a * 1.01, "{name}: pi-best-comp {b}, pi-best {a}");
    }
    // a feed-forward sharper than the plant's friction (v_s_hat = v_s / 2): its linearised loop is
    // unstable (metrics::frequency::compensation) and it chatters at rest
    let sharp = |vs: f64| {
        with(Compensation {
            friction: Some(FrictionFeedForward { coulomb_nm: [0.75; 2], velocity_scale: vs }),
            base_motion: None,
            observer: None,
        })
    };
    let a = iae(&rest, &pi());
    let b = iae(&rest, &sharp(5e-4));
    assert!(b > 2.0 * a, "sharp: {b} against {a}");
}

/// The four cells (pitch tracking, yaw coupling, yaw tracking, pitch coupling) of a controller on
/// the paper's two runs with the plant `plant` (and its Coulomb model `model`), sampled at 1 kHz,
/// one sample late.
fn cells(c: &dyn Controller, plant: &GimbalParams, model: Option<CoulombModel>) -> [f64; 4] {
    let run = |ch: Channel| {
        let mut e = sampled(paper_experiment(ch), 13.0);
        e.scenario.gimbal.params = plant.clone();
        if let Some(m) = model {
            e.scenario.gimbal.effects.coulomb_model = m;
        }
        run_experiment(&e, c).unwrap().metrics
    };
    let (p, y) = (run(Channel::Pitch), run(Channel::Yaw));
    [p.pitch.iae, p.yaw.iae, y.yaw.iae, y.pitch.iae]
}

/// `gimbal reproduce`'s `pi-best` (its tuned gains).
fn pi_best() -> Pi {
    Pi::new("pi-best", [115.543, 301.676], [90.831, 87.802]).unwrap()
}

/// `gimbal reproduce`'s `pi-best-comp`: `pi-best` with the compensation of the nominal gimbal.
fn pi_best_comp() -> Compensated {
    Compensated::new(Arc::new(pi_best()), Compensation::nominal(&GimbalParams::paper()))
}

/// The perturbed plants of issue #22: (name, parameters, Coulomb model).
fn perturbed() -> Vec<(&'static str, GimbalParams, Option<CoulombModel>)> {
    let nominal = GimbalParams::paper();
    let scaled = |k: f64| {
        let mut p = nominal.clone();
        for i in [&mut p.inner, &mut p.outer] {
            (i.xx, i.yy, i.zz) = (i.xx * k, i.yy * k, i.zz * k);
        }
        p
    };
    let coulomb = |k: f64| {
        let mut p = nominal.clone();
        p.elevation.coulomb *= k;
        p.azimuth.coulomb *= k;
        p
    };
    vec![
        ("nominal", nominal.clone(), None),
        ("inertia -20 %", scaled(0.8), None),
        ("inertia +20 %", scaled(1.2), None),
        ("Coulomb -50 %", coulomb(0.5), None),
        ("Coulomb +50 %", coulomb(1.5), None),
        ("Karnopp friction", nominal.clone(), Some(CoulombModel::Karnopp { velocity_window: 1e-3 })),
    ]
}

/// Issue #22's robustness runs: `pi-best-comp` (the compensation on the *nominal* gimbal) on
/// plants whose inertias are off by +/- 20 % or whose Coulomb levels are off by +/- 50 % keeps at
/// most 0.8x the IAE of `pi-best` on the nominal plant in every cell. With Karnopp stick-slip
/// friction instead of tanh it keeps less than `pi-best` but misses 0.8x (0.85-0.90, measured;
/// docs/experiments.md).
#[test]
fn pi_best_comp_is_robust_to_the_model_it_inverts() {
    let nominal = GimbalParams::paper();
    let yardstick = cells(&pi_best(), &nominal, None);
    let comp = pi_best_comp();
    let mut failures = Vec::new();
    for (name, plant, model) in perturbed() {
        let c = cells(&comp, &plant, model);
        let ratio: Vec<f64> = (0..4).map(|k| c[k] / yardstick[k]).collect();
        eprintln!("{name:18} ratios to pi-best on the nominal plant: {ratio:.3?}");
        let target = if model.is_some() { 0.95 } else { 0.8 };
        if ratio.iter().any(|r| *r > target) {
            failures.push(format!("{name}: {ratio:.3?} above {target}"));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// Why `pi-best-comp` is `pi-best`'s gains and not a PI tuned with the feed-forward in the loop:
/// the retuned PI (`tune::tune_pi_with`) is better on the nominal plant but drops most of its
/// integral action (zeros 7 / 12 rad/s instead of 91 / 88) and loses to `pi-best` itself under a
/// 50 % Coulomb error. Tunes (about 100 closed-loop runs):
/// `cargo test --release -p gimbal --test sim retuned_with_the_feed_forward -- --ignored --nocapture`
#[test]
#[ignore = "tunes a PI: about 100 closed-loop runs"]
fn retuned_with_the_feed_forward_is_fragile_to_the_coulomb_level() {
    use gimbal::lpv::{LpvForm, LpvModel, SchedulingPoint};
    use gimbal::synthesis::loop_spec::LoopSpec;
    let nominal = GimbalParams::paper();
    let model = LpvModel::new(nominal.clone(), LpvForm::Derived);
    let theta = 20f64.to_radians();
    let points: Vec<SchedulingPoint> = [(-0.5, -0.5), (0.5, -0.5), (-0.5, 0.5), (0.5, 0.5)]
        .iter()
        .map(|&(a, b)| SchedulingPoint::new(a, b, theta))
        .collect();
    let exps = [paper_experiment(Channel::Pitch), paper_experiment(Channel::Yaw)];
    let comp = Compensation::nominal(&nominal);
    let spec = LoopSpec::default();
    let t = gimbal::tune::tune_pi_with(&model, &points, &exps, &spec, Some(&comp)).unwrap();
    eprintln!("retuned with the feed-forward: kp = {:?}, zero = {:?}", t.kp, t.zero);
    let retuned = Compensated::new(Arc::new(t.pi("retuned").unwrap()), comp);
    let yardstick = cells(&pi_best(), &nominal, None);
    let mut worst_coulomb: f64 = 0.0;
    for (name, plant, m) in perturbed() {
        let c = cells(&retuned, &plant, m);
        let ratio: Vec<f64> = (0..4).map(|k| c[k] / yardstick[k]).collect();
        eprintln!("{name:18} retuned, ratios to pi-best on the nominal plant: {ratio:.3?}");
        if name.starts_with("Coulomb") {
            worst_coulomb = ratio.iter().copied().fold(worst_coulomb, f64::max);
        }
    }
    assert!(worst_coulomb > 1.0, "the retuned PI held up under a 50 % Coulomb error: {worst_coulomb}");
}

/// The disturbance observer (issue #22) on `gimbal reproduce`'s runs under the margin rule: at
/// `pi-best`'s gains and retuned (kp and zero scaled on a grid) until the loop *with the observer*
/// meets the rule again (PM >= 45 deg, GM >= 6 dB, 1 kHz, one sample of delay, at the four design
/// points of the paper's box and at rest), against `pi-best` and `pi-best-comp`
/// (docs/experiments.md). About 250 closed-loop runs:
/// `cargo test --release -p gimbal --test sim observer_under_the_margin_rule -- --ignored --nocapture`
#[test]
#[ignore = "about 250 closed-loop runs"]
fn observer_under_the_margin_rule() {
    use gimbal::control::compensation::{CompensationSpec, Observer};
    use gimbal::lpv::{LpvForm, LpvModel, SchedulingPoint};
    use gimbal::metrics::frequency::compensation::observer_loop;
    use gimbal::metrics::frequency::{LinearLoop, rule};
    use gimbal::synthesis::loop_spec::LoopSpec;
    let nominal = GimbalParams::paper();
    let model = LpvModel::new(nominal.clone(), LpvForm::Derived);
    let theta = 20f64.to_radians();
    let points: Vec<SchedulingPoint> = [(-0.5, -0.5), (0.5, -0.5), (-0.5, 0.5), (0.5, 0.5), (0.0, 0.0)]
        .iter()
        .map(|&(a, b)| SchedulingPoint::new(a, b, theta))
        .collect();
    let spec = LoopSpec::default();
    let o = rule::options(&spec);
    let sampling = Sampling::Sampled { rate_hz: spec.sample_rate_hz };
    // the worst PM and |GM| per axis over the points of the loop of `pi` with the observer
    let margins = |pi: &Pi, wq: f64| -> ([f64; 2], [f64; 2], bool) {
        let (mut pm, mut gm, mut ok) = ([f64::INFINITY; 2], [f64::INFINITY; 2], true);
        for pt in &points {
            let mut lp = LinearLoop::at_point(&model, pi, pt, sampling, &o).unwrap();
            let obs = Observer { bandwidth_rad_s: wq, params: nominal.clone() };
            lp.controller = observer_loop(&lp.controller, wq, obs.inertia(Some(pt.theta.sin_cos())));
            let a = lp.analyse(&[], &o).unwrap();
            ok &= rule::meets(&a, &spec);
            for i in 0..2 {
                pm[i] = pm[i].min(a.axes[i].phase_margin_deg.unwrap_or(f64::NEG_INFINITY));
                gm[i] = gm[i].min(a.axes[i].gain_margin_db.map_or(f64::INFINITY, f64::abs));
                if !a.stable {
                    pm[i] = f64::NEG_INFINITY;
                }
            }
        }
        (pm, gm, ok)
    };
    let best = pi_best();
    let yardstick = cells(&best, &nominal, None);
    let ratio = |c: &dyn Controller| -> Vec<f64> {
        let c = cells(c, &nominal, None);
        (0..4).map(|k| c[k] / yardstick[k]).collect()
    };
    eprintln!("pi-best-comp (feed-forward): {:.3?}", ratio(&pi_best_comp()));
    let observer = |wq: f64| {
        let spec = CompensationSpec {
            friction: Some(false),
            observer_bandwidth_rad_s: Some(wq),
            ..Default::default()
        };
        Compensation::resolve(&spec, &nominal, "compensation", None).unwrap()
    };
    let mut best_restored = f64::INFINITY;
    for wq in [25.0, 50.0, 100.0, 200.0, 400.0] {
        let (pm, gm, ok) = margins(&best, wq);
        let at_gains = ratio(&Compensated::new(Arc::new(best.clone()), observer(wq)));
        eprintln!(
            "w_q = {wq:5} rad/s at pi-best's gains: PM {pm:.1?} deg, |GM| {gm:.1?} dB, rule met: {ok}; ratios {at_gains:.3?}"
        );
        // retuned to the rule with the observer in the loop: on a grid of kp and zero scales (both
        // axes alike), the rule-meeting PI with the lowest worst cell
        let mut best_here: Option<(f64, f64, Vec<f64>)> = None;
        for ks in [1.0, 0.85, 0.7, 0.55, 0.4, 0.3, 0.2, 0.1] {
            for zs in [1.0, 0.7, 0.5, 0.35, 0.25, 0.15, 0.08] {
                let pi = Pi::new(
                    "pi-dob",
                    [best.kp()[0] * ks, best.kp()[1] * ks],
                    [best.zero()[0] * zs, best.zero()[1] * zs],
                )
                .unwrap();
                if !margins(&pi, wq).2 {
                    continue;
                }
                let r = ratio(&Compensated::new(Arc::new(pi), observer(wq)));
                let worst = r.iter().copied().fold(0.0, f64::max);
                if best_here.as_ref().is_none_or(|b| worst < b.2.iter().copied().fold(0.0, f64::max)) {
                    best_here = Some((ks, zs, r));
                }
            }
        }
        match best_here {
            Some((ks, zs, r)) => {
                let pi = Pi::new(
                    "pi-dob",
                    [best.kp()[0] * ks, best.kp()[1] * ks],
                    [best.zero()[0] * zs, best.zero()[1] * zs],
                )
                .unwrap();
                let (pm, gm, _) = margins(&pi, wq);
                eprintln!(
                    "w_q = {wq:5} rad/s retuned to the rule (kp x {ks}, zero x {zs}: PM {pm:.1?} deg, |GM| {gm:.1?} dB): ratios {r:.3?}"
                );
                best_restored = best_restored.min(r.iter().copied().fold(0.0, f64::max));
            }
            None => eprintln!("w_q = {wq:5} rad/s: no PI of the grid meets the rule"),
        }
    }
    // what the friction note measured: under the rule the observer does not beat the feed-forward
    let ff_worst = ratio(&pi_best_comp()).iter().copied().fold(0.0, f64::max);
    assert!(
        best_restored > ff_worst,
        "an observer under the rule beat the feed-forward: {best_restored} <= {ff_worst}"
    );
}
