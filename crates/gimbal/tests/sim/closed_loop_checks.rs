//! Closed-loop mechanics: the disturbance bookkeeping, sensors, torque limits, scheduling outside
//! the box, divergence reporting and the CSV.

use gimbal::control::{
    Channel, CommandProfile, Controller, GyroModel, Pi, Sampling, ScheduledStateFeedback, Scheduling,
};
use gimbal::error::Error;
use gimbal::model::Effects;
use gimbal::sim::{CLOSED_LOOP_COLUMNS, Experiment, Signal, Sine, paper_experiment, run_experiment};

fn ftb() -> ScheduledStateFeedback {
    ScheduledStateFeedback::paper_eq48(Scheduling::Exact)
}

/// Short runs keep these tests fast.
fn short(mut e: Experiment, seconds: f64) -> Experiment {
    e.scenario.timing = gimbal::sim::Timing::new(seconds, 1e-4, 10).unwrap();
    e
}

/// With no command, no Coulomb friction and no cable, what the design model leaves unexplained (the
/// residual w) is the base-motion torque (the physical w) up to the neglected quadratic terms D(x)
/// and the linearisation: the two energies agree closely.
#[test]
fn residual_disturbance_is_the_base_torque_when_the_model_fits() {
    let mut e = short(paper_experiment(Channel::Pitch), 3.0);
    e.command = CommandProfile::zero();
    e.scenario.gimbal.effects = Effects { coulomb: false, cable: false, ..Effects::all() };
    let f = run_experiment(&e, &ftb()).unwrap().metrics.ftb.unwrap();
    let w = f.w_energy;
    assert_eq!((w.coulomb, w.cable), (0.0, 0.0));
    assert!(w.base > 0.0 && (w.physical - w.base).abs() < 1e-12);
    assert!((w.residual / w.physical - 1.0).abs() < 0.05, "{w:?}");
}

/// A command's own dynamics are part of the design model's disturbance (docs/experiments.md): on a
/// still base with no friction, the residual w is the command torque J c' (plus the viscous and
/// coupling terms the command causes in the design model, absent here).
#[test]
fn command_dynamics_enter_the_residual_disturbance() {
    let mut e = paper_experiment(Channel::Yaw);
    e.scenario.base = gimbal::sim::BaseMotion::still();
    e.scenario.gimbal.effects = Effects::NONE;
    e.hardware = gimbal::control::Hardware::ideal();
    let w = run_experiment(&e, &ftb()).unwrap().metrics.ftb.unwrap().w_energy;
    assert_eq!(w.physical, 0.0);
    // the design model's viscous term -K_af/Jbar omega_ez is absent from this frictionless plant, so
    // it is in the residual too: w_az = Jbar c' + K_af c (+ the small tracking error's share)
    let jbar: f64 = 0.8;
    let c_dot: f64 = 6f64.to_radians();
    let ramp_energy = (jbar * c_dot).powi(2) * 4.0;
    assert!(w.residual > ramp_energy, "{w:?} vs {ramp_energy}");
    assert!(w.residual < 2.0 * ramp_energy + 0.56f64.powi(2) * 6f64.to_radians().powi(2) * 13.0, "{w:?}");
}

#[test]
fn noise_is_deterministic_per_seed() {
    let mut e = short(paper_experiment(Channel::Pitch), 1.0);
    e.hardware.payload_gyros.pitch.noise_density = 1e-4;
    e.hardware.payload_gyros.yaw.noise_density = 1e-4;
    e.hardware.noise_seed = 7;
    let c = Pi::paper();
    let a = run_experiment(&e, &c).unwrap().metrics;
    let b = run_experiment(&e, &c).unwrap().metrics;
    assert_eq!(a, b);
    e.hardware.noise_seed = 8;
    let d = run_experiment(&e, &c).unwrap().metrics;
    assert_ne!(a.pitch, d.pitch);
    e.hardware.payload_gyros.pitch.noise_density = 0.0;
    e.hardware.payload_gyros.yaw.noise_density = 0.0;
    let quiet = run_experiment(&e, &c).unwrap().metrics;
    assert!(a.pitch.ise > quiet.pitch.ise);
}

#[test]
fn gyro_bandwidth_runs_and_costs_a_little() {
    let e = short(paper_experiment(Channel::Yaw), 2.0);
    let base = run_experiment(&e, &Pi::paper()).unwrap().metrics;
    let mut slow = e.clone();
    let g = GyroModel { bandwidth_hz: Some(100.0), ..slow.hardware.payload_gyros.yaw };
    slow.hardware.payload_gyros.yaw = g;
    slow.hardware.payload_gyros.pitch = g;
    let m = run_experiment(&slow, &Pi::paper()).unwrap().metrics;
    assert!(m.yaw.iae > base.yaw.iae && m.yaw.iae < 2.0 * base.yaw.iae, "{:?} vs {:?}", m.yaw, base.yaw);
}

#[test]
fn torque_limit_saturates_and_caps_the_torque() {
    let mut e = short(paper_experiment(Channel::Pitch), 2.0);
    e.hardware.motor_limit.elevation = Some(0.5);
    e.hardware.motor_limit.azimuth = Some(0.5);
    let m = run_experiment(&e, &ftb()).unwrap().metrics;
    assert!(m.saturated_steps > 0);
    assert!(m.peak_torque.iter().all(|&u| u <= 0.5), "{:?}", m.peak_torque);
}

#[test]
fn scheduling_outside_the_box_is_clamped_and_counted() {
    let mut e = short(paper_experiment(Channel::Pitch), 1.0);
    let fast = Signal::sines(vec![Sine { amplitude: 40f64.to_radians(), frequency_hz: 1.0, phase: 0.0 }]);
    e.scenario.base.p = fast.clone();
    e.scenario.base.q = fast;
    let m = run_experiment(&e, &ftb()).unwrap().metrics;
    assert!(m.schedule_clamped > 0 && m.schedule_clamped < m.schedule_checked, "{m:?}");
    let pi = run_experiment(&e, &Pi::paper()).unwrap().metrics;
    assert_eq!(pi.schedule_checked, 0);
}

#[test]
fn an_unstable_loop_stops_with_a_numerical_error_naming_the_time() {
    let mut e = short(paper_experiment(Channel::Pitch), 2.0);
    e.sampling = Sampling::Sampled { rate_hz: 100.0 };
    let wild = Pi::new("wild", [1e3, 1e3], [25.0, 25.0]).unwrap();
    match run_experiment(&e, &wild) {
        Err(Error::Numerical(msg)) => {
            assert!(
                msg.contains("closed-loop run") && msg.contains("at t = ") && msg.contains("wild"),
                "{msg}"
            );
            assert!(msg.contains("psi_dot"), "{msg}");
        }
        other => panic!("expected a numerical error, got {other:?}"),
    }
}

#[test]
fn csv_has_the_closed_loop_columns() {
    let e = short(paper_experiment(Channel::Yaw), 0.05);
    let r = run_experiment(&e, &Pi::paper() as &dyn Controller).unwrap();
    let mut buf = Vec::new();
    r.trajectory.write_csv_to(&mut buf).unwrap();
    let text = String::from_utf8(buf).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), CLOSED_LOOP_COLUMNS.join(","));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 51);
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row.len(), 18);
        // e = cmd - true rate
        assert!((row[12] - (row[14] - row[7])).abs() < 1e-15, "row {i}");
        assert!((row[11] - (row[13] - row[6])).abs() < 1e-15, "row {i}");
    }
    assert_eq!(r.trajectory.column("xRx").unwrap().len(), 51);
}
