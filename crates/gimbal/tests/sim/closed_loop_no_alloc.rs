//! The closed-loop stepping loop does not allocate: a run's allocation count does not grow with
//! its steps, for the PI and for the FTB controller with the paper's weights. (With the exact
//! weights each controller evaluation allocates inside `lpv::Polytope::convex_weights_clamped`,
//! which returns a `Vec`; that is measured here too, so a change shows.)

use crate::allocations;
use gimbal::control::{Channel, Controller, Pi, Sampling, ScheduledStateFeedback, Scheduling};
use gimbal::sim::{Timing, paper_experiment, run_experiment};

fn allocations_for(c: &dyn Controller, duration: f64, sampling: Sampling) -> usize {
    let mut e = paper_experiment(Channel::Pitch);
    e.scenario.timing = Timing::new(duration, 1e-4, 10).unwrap();
    e.sampling = sampling;
    let before = allocations();
    let r = run_experiment(&e, c).unwrap();
    let count = allocations() - before;
    drop(r);
    count
}

#[test]
fn closed_loop_allocations_do_not_grow_with_steps_except_in_the_exact_weights() {
    let pi = Pi::paper();
    let ftb = ScheduledStateFeedback::paper_eq48(Scheduling::Paper);
    // warm up: one-time allocations of the first run (lazily initialised runtime state)
    allocations_for(&pi, 0.01, Sampling::Continuous);
    for sampling in [Sampling::Continuous, Sampling::Sampled { rate_hz: 2000.0 }] {
        for c in [&pi as &dyn Controller, &ftb] {
            let short = allocations_for(c, 0.01, sampling);
            let long = allocations_for(c, 1.0, sampling);
            assert_eq!(
                short,
                long,
                "{} {sampling:?}: 100 steps {short} allocations, 10000 steps {long}",
                c.name()
            );
        }
    }
    let ftb = ScheduledStateFeedback::paper_eq48(Scheduling::Exact);
    let short = allocations_for(&ftb, 0.01, Sampling::Continuous);
    let long = allocations_for(&ftb, 1.0, Sampling::Continuous);
    assert!(long > short, "if this fails the exact weights became allocation-free: merge the two tests");
}
