//! The compensation (friction and base-motion feed-forward) on the nonlinear plant: it helps on the
//! paper's runs and does not chatter where friction feed-forward is known to (at rest, at slow
//! reversals), with the "stable" v_s_hat = 2e-3 rad/s; a sharper one than the plant does.

use gimbal::GimbalParams;
use gimbal::control::compensation::{Compensated, Compensation, FrictionFeedForward};
use gimbal::control::{Channel, CommandProfile, Controller, Pi, Sampling};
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
    // a feed-forward sharper than the plant's friction (v_s_hat = v_s / 2): its linearised loop is
    // unstable (metrics::frequency::compensation) and it chatters at rest
    let sharp = |vs: f64| {
        with(Compensation {
            friction: Some(FrictionFeedForward { coulomb_nm: [0.75; 2], velocity_scale: vs }),
            base_motion: None,
        })
    };
    let a = iae(&rest, &pi());
    let b = iae(&rest, &sharp(5e-4));
    assert!(b > 2.0 * a, "sharp: {b} against {a}");
}
