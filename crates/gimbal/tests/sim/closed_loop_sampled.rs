//! Numerical convergence of the closed loop: sampled-data runs approach the continuous-time one as
//! the sample rate rises, and the continuous-time run is converged in the step.

use gimbal::control::{Channel, Controller, Pi, Sampling, ScheduledStateFeedback, Scheduling};
use gimbal::metrics::ErrorStats;
use gimbal::sim::{Timing, paper_experiment, run_experiment};

fn rel(a: &ErrorStats, b: &ErrorStats) -> f64 {
    [(a.iae, b.iae), (a.ise, b.ise), (a.max_abs, b.max_abs)]
        .iter()
        .map(|(x, y)| (x / y - 1.0).abs())
        .fold(0.0, f64::max)
}

fn check(c: &dyn Controller) {
    let cont = paper_experiment(Channel::Yaw);
    let reference = run_experiment(&cont, c).unwrap().metrics;
    let mut dev = Vec::new();
    for rate in [2_000.0, 20_000.0] {
        let mut e = cont.clone();
        e.sampling = Sampling::Sampled { rate_hz: rate };
        let r = run_experiment(&e, c).unwrap();
        // The built-in step is 2e-4 s: 2 kHz (5e-4 s) is three RK4 steps of 1/6000 s per sample;
        // at 20 kHz the step is the 5e-5 s period itself
        let expected_dt = if rate == 2_000.0 { 5e-4 / 3.0 } else { 5e-5 };
        assert!((r.dt - expected_dt).abs() < 1e-15, "{rate}: dt {}", r.dt);
        // the rows stay every 1 ms on the finer step
        let t = &r.trajectory.plant.t;
        assert_eq!(t.len(), 13_001, "{rate}");
        assert!(
            (t[1] - 1e-3).abs() < 1e-15 && (t[13_000] - 13.0).abs() < 1e-9,
            "{rate}: {} {}",
            t[1],
            t[13_000]
        );
        dev.push(rel(&r.metrics.pitch, &reference.pitch).max(rel(&r.metrics.yaw, &reference.yaw)));
    }
    assert!(dev[1] < 2e-3, "{}: 20 kHz deviates by {:.2e}", c.name(), dev[1]);
    assert!(dev[1] < dev[0], "{}: no convergence: {dev:?}", c.name());
}

#[test]
fn sampled_data_converges_to_continuous_time_pi() {
    check(&Pi::paper());
}

#[test]
fn sampled_data_converges_to_continuous_time_ftb() {
    check(&ScheduledStateFeedback::paper_eq48(Scheduling::Exact));
}

#[test]
fn continuous_time_run_is_converged_in_dt() {
    let c = ScheduledStateFeedback::paper_eq48(Scheduling::Exact);
    let e = paper_experiment(Channel::Pitch);
    let a = run_experiment(&e, &c).unwrap().metrics;
    let mut fine = e.clone();
    fine.scenario.timing = Timing::new(13.0, 5e-5, 20).unwrap(); // a quarter of the built-in step
    let b = run_experiment(&fine, &c).unwrap().metrics;
    let d = rel(&a.pitch, &b.pitch).max(rel(&a.yaw, &b.yaw));
    assert!(d < 1e-3, "a quarter of dt changes the metrics by {d:.2e}");
}

/// One sample of computation delay: the torque applied over sample period k is the one computed
/// at sample k - 1 (zero over the first), what `metrics::frequency` analyses with
/// `delay_samples = 1`; two samples shift it by two. A continuous-time controller takes none.
#[test]
fn computation_delay_applies_the_torque_of_an_earlier_sample() {
    use gimbal::sim::run_experiment_observed;
    let pi = Pi::new("pi", [120.0, 300.0], [80.0, 80.0]).unwrap();
    let mut e = paper_experiment(Channel::Pitch);
    e.scenario.timing = Timing::new(0.2, 2e-4, 5).unwrap();
    e.sampling = Sampling::Sampled { rate_hz: 1000.0 };
    for d in [1u32, 2] {
        e.computation_delay_samples = d;
        let mut computed = Vec::new();
        let r = run_experiment_observed(&e, &pi, &mut |s| computed.push(s.torque)).unwrap();
        let u = &r.trajectory.u_el;
        assert_eq!(u.len(), computed.len(), "a row per sample");
        for k in 0..u.len() {
            let want = if k < d as usize { 0.0 } else { computed[k - d as usize].elevation };
            assert_eq!(u[k], want, "delay {d}, sample {k}");
        }
        assert!(computed.iter().any(|t| t.elevation != 0.0));
    }
    e.sampling = Sampling::Continuous;
    e.computation_delay_samples = 1;
    let err = run_experiment(&e, &pi).unwrap_err().to_string();
    assert!(err.contains("computation_delay_samples") && err.contains("sampled"), "{err}");
    e.sampling = Sampling::Sampled { rate_hz: 1000.0 };
    e.computation_delay_samples = 9;
    let err = run_experiment(&e, &pi).unwrap_err().to_string();
    assert!(err.contains("at most 8"), "{err}");
}
