//! Property tests of the open-loop simulation: random valid gimbals (inertias over ten decades,
//! friction on or off) and scenarios give a finite trajectory, or a clean error: an input error
//! naming the field (friction too stiff for the step) or a numerical failure naming the time, the
//! state and the likely cause. Never a NaN in a trajectory, never a panic.

use crate::support::{gimbal_params, log_uniform};
use gimbal::error::{Error, exit};
use gimbal::model::{CoulombModel, Effects, Gimbal, JointState};
use gimbal::sim::{BaseMotion, RATE_LIMIT, Scenario, Signal, Sine, Timing, TorqueProfile, simulate};
use proptest::prelude::*;

fn effects() -> impl Strategy<Value = Effects> {
    let model = prop_oneof![
        log_uniform(1e-5, 4.0).prop_map(|velocity_scale| CoulombModel::Tanh { velocity_scale }),
        log_uniform(1e-5, 4.0).prop_map(|velocity_window| CoulombModel::Karnopp { velocity_window }),
    ];
    (any::<bool>(), any::<bool>(), any::<bool>(), model).prop_map(
        |(viscous, coulomb, cable, coulomb_model)| Effects { viscous, coulomb, cable, coulomb_model },
    )
}

/// A signal of up to three sinusoids at most `f_max` Hz, amplitudes up to `amp`.
fn signal(amp: f64, f_max: f64) -> impl Strategy<Value = Signal> {
    let sine = (-amp..amp, 0.0..f_max, -4.0..4.0f64).prop_map(|(amplitude, frequency_hz, phase)| Sine {
        amplitude,
        frequency_hz,
        phase,
    });
    (-amp..amp, proptest::collection::vec(sine, 0..3))
        .prop_map(|(constant, sines)| Signal { constant, sines })
}

fn scenario() -> impl Strategy<Value = Scenario> {
    (log_uniform(1e-5, 2.0), 1usize..2000, 1u64..50).prop_flat_map(|(dt, steps, every)| {
        let f_max = 1.0 / (20.0 * dt);
        let timing = Timing::new(dt * steps as f64, dt, every).expect("a valid grid");
        (
            gimbal_params(),
            effects(),
            (-3.0..3.0f64, -1.5..1.5f64, -10.0..10.0f64, -10.0..10.0f64),
            (signal(2.0, f_max), signal(2.0, f_max), signal(2.0, f_max)),
            (signal(10.0, f_max), signal(10.0, f_max)),
        )
            .prop_map(move |(params, effects, x0, (p, q, r), (el, az))| Scenario {
                name: "random".into(),
                timing,
                gimbal: Gimbal::new(params, effects),
                initial: JointState::new(x0.0, x0.1, x0.2, x0.3),
                base: BaseMotion { p, q, r },
                torque: TorqueProfile { elevation: el, azimuth: az },
            })
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn simulation_is_finite_or_fails_cleanly(s in scenario()) {
        match simulate(&s) {
            Ok(traj) => {
                prop_assert_eq!(traj.len(), s.timing.rows());
                for (k, col) in traj.columns().iter().enumerate() {
                    prop_assert!(col.iter().all(|v| v.is_finite()), "column {} not finite", k);
                }
                for col in [3, 4] {
                    prop_assert!(traj.columns()[col].iter().all(|v| v.abs() <= RATE_LIMIT));
                }
            }
            Err(e @ Error::Numerical(_)) => {
                let m = e.to_string();
                prop_assert_eq!(e.exit_code(), exit::NUMERICAL);
                prop_assert!(m.contains("left the physical range at t = "), "{}", m);
                prop_assert!(m.contains("Last state in range") && m.contains("Likely cause"), "{}", m);
                prop_assert!(!m.contains('\n'), "{}", m);
            }
            Err(e @ Error::Input { .. }) => {
                let m = e.to_string();
                prop_assert_eq!(e.exit_code(), exit::INPUT);
                prop_assert!(m.contains("friction") || m.contains("dt"), "unexpected input error: {}", m);
            }
            Err(e) => prop_assert!(false, "unexpected error: {}", e),
        }
    }
}

/// A gimbal written in g cm^2 (values ~1e3..1e4 with friction to match) simulates as well as the
/// same gimbal in kg m^2: the model has no scale assumption.
#[test]
fn gcm2_gimbal_simulates() {
    use gimbal::model::GimbalParams;
    let mut p = GimbalParams::paper();
    let k = 1e4; // kg m^2 -> g cm^2
    for i in [&mut p.inner, &mut p.outer] {
        i.xx *= k;
        i.yy *= k;
        i.zz *= k;
    }
    for j in [&mut p.elevation, &mut p.azimuth] {
        j.viscous *= k;
        j.coulomb *= k;
        j.cable *= k;
    }
    let s = Scenario {
        name: "gcm2".into(),
        timing: Timing::new(0.5, 1e-4, 10).unwrap(),
        gimbal: Gimbal::new(p, Effects::all()),
        initial: JointState::new(0.0, 0.3, 0.0, 0.0),
        base: BaseMotion { p: Signal::constant(0.05), q: Signal::zero(), r: Signal::zero() },
        torque: TorqueProfile { elevation: Signal::constant(100.0), azimuth: Signal::zero() },
    };
    let traj = simulate(&s).unwrap();
    assert!(traj.columns().iter().all(|c| c.iter().all(|v| v.is_finite())));
}

/// A stiff tiny gimbal (1e-6 kg m^2 with the paper's friction) is refused with a message that
/// names the field and the fix, or simulates: never a NaN.
#[test]
fn tiny_gimbal_with_paper_friction_is_refused_with_the_fix() {
    use gimbal::model::GimbalParams;
    let mut p = GimbalParams::paper();
    for i in [&mut p.inner, &mut p.outer] {
        i.xx = 1e-6;
        i.yy = 1e-6;
        i.zz = 1e-6;
    }
    let s = Scenario {
        name: "tiny".into(),
        timing: Timing::new(0.1, 1e-4, 10).unwrap(),
        gimbal: Gimbal::new(p, Effects::all()),
        initial: JointState::zeros(),
        base: BaseMotion::still(),
        torque: TorqueProfile::zero(),
    };
    let e = simulate(&s).unwrap_err();
    assert_eq!(e.exit_code(), exit::INPUT);
    let m = e.to_string();
    assert!(m.contains("too fast for RK4") && m.contains("use dt <="), "{m}");
}
