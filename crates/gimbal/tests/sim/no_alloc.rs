//! The stepping loop does not allocate: a run's allocation count does not grow with its steps.

use crate::allocations;
use gimbal::model::{Effects, Gimbal, GimbalParams, JointState};
use gimbal::sim::{BaseMotion, Scenario, Signal, Sine, Timing, TorqueProfile, simulate};

fn allocations_for(duration: f64) -> usize {
    let sine = |a: f64| Signal::sines(vec![Sine { amplitude: a, frequency_hz: 3.0, phase: 0.0 }]);
    let s = Scenario {
        name: "alloc".into(),
        timing: Timing::new(duration, 1e-4, 10).unwrap(),
        gimbal: Gimbal::new(GimbalParams::paper(), Effects::all()),
        initial: JointState::new(0.0, 0.3, 0.0, 0.0),
        base: BaseMotion { p: sine(0.05), q: sine(0.05), r: sine(0.05) },
        torque: TorqueProfile { elevation: sine(0.1), azimuth: Signal::constant(0.05) },
    };
    let before = allocations();
    let tr = simulate(&s).unwrap();
    let count = allocations() - before;
    assert_eq!(tr.len(), s.timing.rows());
    count
}

#[test]
fn allocations_do_not_grow_with_steps() {
    let short = allocations_for(0.01);
    let long = allocations_for(2.0);
    assert_eq!(short, long, "100 steps: {short} allocations, 20000 steps: {long}");
}
