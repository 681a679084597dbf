//! The closed-loop stepping loop does not allocate: a run's allocation count does not grow with
//! its steps, for the PI and for the FTB controller with every weight rule, continuous-time and
//! sampled, with and without the certificate's metering.

use crate::allocations;
use gimbal::control::{Channel, Controller, Pi, Sampling, ScheduledStateFeedback, Scheduling};
use gimbal::sim::{Timing, paper_experiment, run_experiment};

fn allocations_for(c: &dyn Controller, duration: f64, sampling: Sampling, certificate: bool) -> usize {
    let mut e = paper_experiment(Channel::Pitch);
    e.scenario.timing = Timing::new(duration, 1e-4, 10).unwrap();
    e.sampling = sampling;
    e.certificate = certificate.then(gimbal::synthesis::FtbDesign::paper_eq48);
    let before = allocations();
    let r = run_experiment(&e, c).unwrap();
    let count = allocations() - before;
    drop(r);
    count
}

#[test]
fn closed_loop_allocations_do_not_grow_with_steps() {
    let pi = Pi::paper();
    let exact = ScheduledStateFeedback::paper_eq48(Scheduling::Exact);
    let paper = ScheduledStateFeedback::paper_eq48(Scheduling::Paper);
    // warm up: one-time allocations of the first run (lazily initialised runtime state)
    allocations_for(&pi, 0.01, Sampling::Continuous, false);
    for certificate in [false, true] {
        for sampling in [Sampling::Continuous, Sampling::Sampled { rate_hz: 2000.0 }] {
            for c in [&pi as &dyn Controller, &exact, &paper] {
                let short = allocations_for(c, 0.01, sampling, certificate);
                let long = allocations_for(c, 1.0, sampling, certificate);
                assert_eq!(
                    short,
                    long,
                    "{} {sampling:?} certificate {certificate}: 100 steps {short} allocations, 10000 steps {long}",
                    c.name()
                );
            }
        }
    }
}
