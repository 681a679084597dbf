//! Friction in the open-loop simulation: runs with every effect on stay finite, and Coulomb
//! friction stops a spinning joint as the rigid-body physics says it must.

use gimbal::model::{CoulombModel, Effects, Gimbal, GimbalParams, JointState};
use gimbal::sim::{BaseMotion, Scenario, Signal, Sine, Timing, TorqueProfile, Trajectory, simulate};

fn sines(amplitude: f64, frequency_hz: f64) -> Signal {
    Signal::sines(vec![Sine { amplitude, frequency_hz, phase: 0.0 }])
}

fn scenario(
    effects: Effects,
    initial: JointState,
    base: BaseMotion,
    torque: TorqueProfile,
    t: f64,
) -> Scenario {
    Scenario {
        name: "test".into(),
        timing: Timing::new(t, 1e-4, 10).unwrap(),
        gimbal: Gimbal::new(GimbalParams::paper(), effects),
        initial,
        base,
        torque,
    }
}

fn paper_base() -> BaseMotion {
    let a = 3f64.to_radians();
    BaseMotion { p: sines(a, 3.0), q: sines(a, 3.0), r: sines(a, 3.0) }
}

fn all_finite(tr: &Trajectory) -> bool {
    tr.columns().iter().all(|c| c.iter().all(|v| v.is_finite()))
}

#[test]
fn friction_on_runs_stay_finite_and_bounded() {
    let torque = TorqueProfile { elevation: sines(0.5, 1.0), azimuth: Signal::constant(0.3) };
    for model in [CoulombModel::default(), CoulombModel::Karnopp { velocity_window: 1e-3 }] {
        let effects = Effects { coulomb_model: model, ..Effects::all() };
        let x0 = JointState::new(0.2, 30f64.to_radians(), 0.5, -0.5);
        let tr = simulate(&scenario(effects, x0, paper_base(), torque.clone(), 13.0)).unwrap();
        assert_eq!(tr.len(), 13_001);
        assert!(all_finite(&tr), "{model:?}");
        // 0.5 N m against 0.75 N m of Coulomb friction and 0.56 N m s/rad of viscous friction
        // cannot drive a joint faster than the initial slew plus the base rate.
        let peak = Trajectory::peak_abs(&tr.theta_dot).max(Trajectory::peak_abs(&tr.psi_dot));
        assert!(peak < 1.0, "{model:?}: peak joint rate {peak}");
    }
}

/// With Coulomb friction only and no torque, a joint spinning at v0 decelerates at T_c / J and stops
/// after J v0 / T_c, having turned J v0^2 / (2 T_c). Checked for each joint alone.
#[test]
fn coulomb_friction_brings_a_spinning_joint_to_rest() {
    let p = GimbalParams::paper();
    let v0 = 1.0;
    // (joint index of the rate, its inertia, its Coulomb level)
    let cases = [(3usize, p.inner.yy, p.elevation.coulomb), (2usize, p.jbar_az(0.0), p.azimuth.coulomb)];
    for model in [CoulombModel::default(), CoulombModel::Karnopp { velocity_window: 1e-3 }] {
        let effects = Effects { viscous: false, coulomb: true, cable: false, coulomb_model: model };
        for &(rate, inertia, level) in &cases {
            let mut x0 = JointState::zeros();
            x0[rate] = v0;
            let t_stop = inertia * v0 / level;
            let s = scenario(effects, x0, BaseMotion::still(), TorqueProfile::zero(), 1.5 * t_stop);
            let tr = simulate(&s).unwrap();
            assert!(all_finite(&tr));
            let rates = [&tr.psi_dot, &tr.theta_dot][rate - 2];
            let angles = [&tr.psi, &tr.theta][rate - 2];
            let at = |t: f64| tr.t.iter().position(|&ti| ti >= t).unwrap();
            // Still moving, at the predicted rate, shortly before the predicted stop...
            let i = at(0.8 * t_stop);
            assert!((rates[i] - 0.2 * v0).abs() < 0.01 * v0, "{model:?} joint {rate}: {}", rates[i]);
            // ...and at rest after it, having turned the predicted angle.
            let end = tr.len() - 1;
            let window = match model {
                CoulombModel::Karnopp { velocity_window } => velocity_window,
                CoulombModel::Tanh { .. } => 1e-6,
            };
            for (t, v) in tr.t.iter().zip(rates.iter()).skip(at(1.1 * t_stop)) {
                assert!(v.abs() <= window, "{model:?} joint {rate} at t = {t}: {v}");
            }
            let turned = inertia * v0 * v0 / (2.0 * level);
            assert!((angles[end] - turned).abs() < 0.01 * turned, "{model:?}: {} vs {turned}", angles[end]);
            // The other joint was never disturbed.
            let other = [&tr.psi_dot, &tr.theta_dot][3 - rate];
            assert!(Trajectory::peak_abs(other) < 1e-12);
        }
    }
}

/// Viscous friction alone: the joint rate decays as exp(-K t / J).
#[test]
fn viscous_friction_decays_exponentially() {
    let p = GimbalParams::paper();
    let effects = Effects { viscous: true, ..Effects::NONE };
    let x0 = JointState::new(0.0, 0.0, 0.0, 1.0);
    let tr = simulate(&scenario(effects, x0, BaseMotion::still(), TorqueProfile::zero(), 1.0)).unwrap();
    let tau = p.inner.yy / p.elevation.viscous;
    for (t, v) in tr.t.iter().zip(&tr.theta_dot) {
        assert!((v - (-t / tau).exp()).abs() < 1e-10, "t = {t}: {v}");
    }
}
