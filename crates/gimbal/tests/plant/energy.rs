//! Energy of the full model: conserved without losses (the test of record), decaying
//! monotonically with viscous friction, conserved with the cable springs counted.

use crate::support::*;
use gimbal::model::{BaseSample, Effects, Gimbal, JointState, PSI, THETA, Torques, rk4_step};
use nalgebra::Vector3;

const DT: f64 = 1e-4;
const STEPS: usize = 100_000; // 10 s

/// Runs the gimbal on a still base with no torque, calling `each` with every state.
fn run(g: &Gimbal, x0: JointState, mut each: impl FnMut(&JointState)) -> JointState {
    let still = BaseSample::default();
    let mut f = |_t: f64, x: &JointState| g.derivative(x, &still, &Torques::default());
    let mut x = x0;
    each(&x);
    for k in 0..STEPS {
        x = rk4_step(&mut f, k as f64 * DT, &x, DT);
        each(&x);
    }
    x
}

fn x0() -> JointState {
    // theta near 30 deg, both joints moving.
    JointState::new(0.1, 30f64.to_radians(), 0.8, -0.6)
}

#[test]
fn energy_is_conserved_without_losses_over_10_s() {
    let g = paper_gimbal(Effects::NONE);
    let e0 = g.kinetic_energy(&x0(), &Vector3::zeros());
    let mut worst: f64 = 0.0;
    let x = run(&g, x0(), |x| {
        let e = g.kinetic_energy(x, &Vector3::zeros());
        worst = worst.max(((e - e0) / e0).abs());
    });
    assert!(worst < 1e-8, "relative energy drift {worst}");
    // Both joints really moved and the elevation swept a range of angles.
    assert!((x[PSI] - x0()[PSI]).abs() > 1.0 && (x[THETA] - x0()[THETA]).abs() > 1.0, "{x}");
}

#[test]
fn viscous_friction_makes_energy_decrease_monotonically() {
    let g = paper_gimbal(viscous_only());
    let e0 = g.kinetic_energy(&x0(), &Vector3::zeros());
    let mut prev = f64::INFINITY;
    let mut increases = 0;
    run(&g, x0(), |x| {
        let e = g.kinetic_energy(x, &Vector3::zeros());
        if e > prev {
            increases += 1;
        }
        prev = e;
    });
    assert_eq!(increases, 0, "energy increased in {increases} steps");
    assert!(prev < 1e-3 * e0, "energy {prev} of {e0} left after 10 s");
}

#[test]
fn kinetic_plus_spring_energy_is_conserved_with_only_the_cable_springs() {
    let g = paper_gimbal(Effects { cable: true, ..Effects::NONE });
    let (ke, ka) = (g.params.elevation.cable, g.params.azimuth.cable);
    let total = |x: &JointState| {
        g.kinetic_energy(x, &Vector3::zeros()) + 0.5 * ke * x[THETA].powi(2) + 0.5 * ka * x[PSI].powi(2)
    };
    let e0 = total(&x0());
    let mut worst: f64 = 0.0;
    let mut spring_share: f64 = 0.0;
    run(&g, x0(), |x| {
        worst = worst.max(((total(x) - e0) / e0).abs());
        spring_share = spring_share.max((0.5 * ke * x[THETA].powi(2) + 0.5 * ka * x[PSI].powi(2)) / e0);
    });
    assert!(worst < 1e-8, "relative drift of kinetic + spring energy {worst}");
    assert!(spring_share > 0.1, "the springs should store a real share of the energy: {spring_share}");
}
