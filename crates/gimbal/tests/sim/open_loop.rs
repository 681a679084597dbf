//! The open-loop simulation against closed-form answers, its time grid, its CSV, and its guard.

use gimbal::error::Error;
use gimbal::model::{Effects, Gimbal, GimbalParams, JointState};
use gimbal::sim::{BaseMotion, COLUMNS, Scenario, Signal, Sine, Timing, TorqueProfile, simulate};
use std::f64::consts::TAU;

fn frictionless(timing: Timing, initial: JointState, base: BaseMotion, torque: TorqueProfile) -> Scenario {
    Scenario {
        name: "test".into(),
        timing,
        gimbal: Gimbal::new(GimbalParams::paper(), Effects::NONE),
        initial,
        base,
        torque,
    }
}

/// A constant elevation torque on a still base: theta is a parabola, which RK4 integrates exactly.
#[test]
fn constant_torque_gives_a_parabola() {
    let (torque, j) = (0.13, GimbalParams::paper().inner.yy);
    let theta0 = 0.3;
    let s = frictionless(
        Timing::new(2.0, 1e-3, 7).unwrap(),
        JointState::new(0.0, theta0, 0.0, 0.0),
        BaseMotion::still(),
        TorqueProfile { elevation: Signal::constant(torque), azimuth: Signal::zero() },
    );
    let tr = simulate(&s).unwrap();
    for i in 0..tr.len() {
        let t = tr.t[i];
        assert!((tr.theta_dot[i] - torque / j * t).abs() < 1e-12);
        assert!((tr.theta[i] - theta0 - 0.5 * torque / j * t * t).abs() < 1e-12);
        assert!(tr.psi[i].abs() < 1e-12 && tr.psi_dot[i].abs() < 1e-12);
    }
}

/// A frictionless azimuth joint isolates the payload from base yaw: omega_az stays zero and the
/// joint counter-rotates, psi_dot = -r. Exercises r and its exact derivative at the stage times.
#[test]
fn frictionless_azimuth_isolates_base_yaw() {
    let (a, f) = (0.1, 2.0);
    let s = frictionless(
        Timing::new(3.0, 1e-4, 10).unwrap(),
        JointState::new(0.0, 20f64.to_radians(), 0.0, 0.0),
        BaseMotion {
            r: Signal::sines(vec![Sine { amplitude: a, frequency_hz: f, phase: 0.0 }]),
            ..Default::default()
        },
        TorqueProfile::zero(),
    );
    let tr = simulate(&s).unwrap();
    let w = TAU * f;
    for i in 0..tr.len() {
        let t = tr.t[i];
        assert!(tr.w_az[i].abs() < 1e-10, "t = {t}: w_az = {}", tr.w_az[i]);
        assert!((tr.psi[i] - a / w * ((w * t).cos() - 1.0)).abs() < 1e-10);
        assert!(tr.theta_dot[i].abs() < 1e-12 && tr.w_ey[i].abs() < 1e-12);
    }
}

/// Without losses, torques or base motion, the two coupled bodies keep their kinetic energy
/// through the whole simulation (the gyroscopic coupling only exchanges it between the axes).
#[test]
fn energy_is_conserved_on_a_still_base() {
    let s = frictionless(
        Timing::new(5.0, 1e-4, 100).unwrap(),
        JointState::new(0.1, 0.5, 0.8, -0.6),
        BaseMotion::still(),
        TorqueProfile::zero(),
    );
    let tr = simulate(&s).unwrap();
    let still = nalgebra::Vector3::zeros();
    let e = |i: usize| {
        let x = JointState::new(tr.psi[i], tr.theta[i], tr.psi_dot[i], tr.theta_dot[i]);
        s.gimbal.kinetic_energy(&x, &still)
    };
    let e0 = e(0);
    for i in 0..tr.len() {
        assert!(((e(i) - e0) / e0).abs() < 1e-9, "row {i}");
    }
}

#[test]
fn time_grid_and_rows() {
    // 1 s at 3e-4 s: 3334 steps, the last ending at 1.0002 s; a row every 7 steps and at the end.
    let s = frictionless(
        Timing::new(1.0, 3e-4, 7).unwrap(),
        JointState::new(0.0, 0.2, 0.0, 0.0),
        BaseMotion::still(),
        TorqueProfile::zero(),
    );
    let tr = simulate(&s).unwrap();
    assert_eq!(tr.len(), 3334usize.div_ceil(7) + 1);
    assert_eq!(tr.len(), s.timing.rows());
    assert_eq!(tr.t[0], 0.0);
    assert_eq!(tr.t[1], 7.0 * 3e-4);
    assert_eq!(*tr.t.last().unwrap(), 3334.0 * 3e-4);
    assert_eq!(tr.row(0)[2], 0.2);
    assert_eq!(tr.final_state().unwrap()[1], 0.2);
}

#[test]
fn csv_file_matches_the_trajectory() {
    let a = 3f64.to_radians();
    let sine = |ph: f64| Signal::sines(vec![Sine { amplitude: a, frequency_hz: 3.0, phase: ph }]);
    let mut s = frictionless(
        Timing::new(0.5, 1e-4, 10).unwrap(),
        JointState::new(0.0, 20f64.to_radians(), 0.0, 0.0),
        BaseMotion { p: sine(0.0), q: sine(std::f64::consts::FRAC_PI_2), r: Signal::zero() },
        TorqueProfile { elevation: Signal::constant(0.05), azimuth: Signal::constant(0.02) },
    );
    s.gimbal.effects = Effects::all();
    let tr = simulate(&s).unwrap();
    let dir = super::scratch("csv");
    let path = dir.join("traj.csv");
    tr.write_csv(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), COLUMNS.join(","));
    let mut n = 0;
    for (i, line) in lines.enumerate() {
        let vals: Vec<f64> = line.split(',').map(|v| v.parse().unwrap()).collect();
        let row = tr.row(i);
        assert!((vals[0] - row[0]).abs() < 1e-12);
        assert_eq!(&vals[1..], &row[1..], "row {i}");
        n += 1;
    }
    assert_eq!(n, tr.len());
}

#[test]
fn divergence_is_a_numerical_error_naming_time_and_state() {
    let s = frictionless(
        Timing::new(1.0, 1e-4, 10).unwrap(),
        JointState::zeros(),
        BaseMotion::still(),
        TorqueProfile { elevation: Signal::zero(), azimuth: Signal::constant(1e5) },
    );
    let e = simulate(&s).unwrap_err();
    assert_eq!(e.exit_code(), 3);
    let msg = e.to_string();
    // psi_ddot = 1e5 / 0.8 rad/s^2 passes 1e4 rad/s at t = 0.08 s.
    assert!(msg.contains("t = 0.08"), "{msg}");
    assert!(
        msg.contains("psi_dot = 1.0") && msg.contains("Likely cause") && msg.contains("azimuth"),
        "{msg}"
    );
}

#[test]
fn invalid_programmatic_scenarios_are_input_errors() {
    let mut s = frictionless(
        Timing::new(1.0, 1e-3, 1).unwrap(),
        JointState::new(0.0, f64::NAN, 0.0, 0.0),
        BaseMotion::still(),
        TorqueProfile::zero(),
    );
    let e = simulate(&s).unwrap_err();
    assert!(matches!(e, Error::Input { .. }) && e.to_string().contains("initial.theta_deg"), "{e}");
    s.initial = JointState::zeros();
    s.gimbal.params.outer.zz = -1.0;
    assert!(simulate(&s).unwrap_err().to_string().contains("outer.jzz"));
}
