//! Property tests of the closed loop: random valid gimbals (inertias over ten decades, friction on
//! or off) under the paper's controllers, continuous or sampled, give a finite trajectory and
//! finite metrics (no `null` in the metrics JSON), or a clean input or numerical error.

use crate::support::gimbal_params;
use gimbal::control::{Controller, Pi, Sampling, ScheduledStateFeedback, Scheduling};
use gimbal::error::{Error, exit};
use gimbal::model::Effects;
use gimbal::sim::{Timing, paper_experiment, run_experiment};
use proptest::prelude::*;

fn controller(k: u8) -> Box<dyn Controller> {
    match k % 3 {
        0 => Box::new(ScheduledStateFeedback::paper_eq48(Scheduling::Exact)),
        1 => Box::new(ScheduledStateFeedback::paper_eq48(Scheduling::Paper)),
        _ => Box::new(Pi::paper()),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn closed_loop_is_finite_or_fails_cleanly(
        params in gimbal_params(),
        k in any::<u8>(),
        effects in (any::<bool>(), any::<bool>(), any::<bool>()),
        rate in prop_oneof![Just(None), (500.0..20_000.0f64).prop_map(Some)],
    ) {
        let mut exp = paper_experiment(gimbal::control::Channel::Pitch);
        exp.scenario.gimbal.params = params;
        exp.scenario.gimbal.effects =
            Effects { viscous: effects.0, coulomb: effects.1, cable: effects.2, ..Effects::all() };
        exp.scenario.timing = Timing::new(0.05, 1e-4, 5).unwrap();
        if let Some(rate_hz) = rate {
            exp.sampling = Sampling::Sampled { rate_hz };
        }
        let c = controller(k);
        match run_experiment(&exp, c.as_ref()) {
            Ok(run) => {
                for (i, col) in run.trajectory.columns().iter().enumerate() {
                    prop_assert!(col.iter().all(|v| v.is_finite()), "column {} not finite", i);
                }
                let json = run.metrics.to_json_pretty();
                prop_assert!(!json.contains("null"), "a metric is not finite: {}", json);
            }
            Err(e @ Error::Numerical(_)) => {
                let m = e.to_string();
                prop_assert_eq!(e.exit_code(), exit::NUMERICAL);
                prop_assert!(m.contains("left the physical range at t = ") && !m.contains('\n'), "{}", m);
            }
            Err(e @ Error::Input { .. }) => {
                prop_assert_eq!(e.exit_code(), exit::INPUT);
                prop_assert!(!e.to_string().contains('\n'));
            }
            Err(e) => prop_assert!(false, "unexpected error: {}", e),
        }
    }
}
