//! The paper's reduced equations (`gimbal::paper`) where they agree with the full model; where
//! they do not, `plant_errata.rs` shows the documented differences.

use crate::support::*;
use gimbal::model::{BaseSample, CoulombModel, Effects, Gimbal, GimbalParams, Torques, frame_rates};
use gimbal::paper::{self, PaperInputs, ReducedState};
use nalgebra::Vector3;

fn inputs_from(g: &Gimbal, x: &gimbal::model::JointState, base: &BaseSample, u: &Torques) -> PaperInputs {
    let (_, losses) = g.accelerations(x, base, u);
    PaperInputs {
        t_el_motor: u.elevation,
        t_az_motor: u.azimuth,
        t_efric: -losses.coulomb[0],
        t_afric: -losses.coulomb[1],
    }
}

/// With the base still, eqs 10 and 16 (with eqs 17-20) are exact for any theta, LOS rates, motor
/// torques, viscous and Coulomb friction: all their errata involve the base rate.
#[test]
fn eq10_and_eq16_agree_with_the_full_model_on_a_still_base() {
    let g = paper_gimbal(Effects {
        viscous: true,
        coulomb: true,
        cable: false,
        coulomb_model: CoulombModel::Tanh { velocity_scale: 0.05 },
    });
    let still = BaseSample::default();
    let mut rng = Rng::new(1);
    for _ in 0..500 {
        let (psi, theta) = (rng.range(-3.0, 3.0), rng.range(-1.4, 1.4));
        let (y, z) = (rng.range(-2.0, 2.0), rng.range(-2.0, 2.0));
        let u = Torques { elevation: rng.range(-1.0, 1.0), azimuth: rng.range(-1.0, 1.0) };
        let x = state_from_los(psi, theta, y, z, &still.omega);
        let full = los_rates_dot(&g, &x, &still, &u);
        let s = ReducedState { psi, theta, omega_ey: y, omega_ez: z };
        let i = inputs_from(&g, &x, &still, &u);
        let ey = paper::eq10_omega_ey_dot(&g.params, &s, &still, &i).unwrap();
        let ez = paper::eq16_omega_ez_dot(&g.params, &s, &still, &i).unwrap();
        assert!(close(ey, full[0], 1e-12, 1e-12), "eq 10 {ey} vs {}", full[0]);
        assert!(close(ez, full[1], 1e-12, 1e-12), "eq 16 {ez} vs {}", full[1]);
    }
}

/// At theta = 0 on a still base, with the elevation at rest (theta_dot = 0) and no azimuth viscous
/// friction, eqs 10, 13 and 16 all reduce to the single-axis equations and agree with the full
/// model.
#[test]
fn at_theta_zero_with_the_elevation_at_rest_all_reduced_equations_agree() {
    let mut params = GimbalParams::paper();
    params.azimuth.viscous = 0.0;
    let g = Gimbal::new(params, viscous_only());
    let still = BaseSample::default();
    let mut rng = Rng::new(2);
    for _ in 0..100 {
        let z = rng.range(-2.0, 2.0);
        let u = Torques { elevation: rng.range(-1.0, 1.0), azimuth: rng.range(-1.0, 1.0) };
        let x = state_from_los(0.5, 0.0, 0.0, z, &still.omega);
        let full = los_rates_dot(&g, &x, &still, &u);
        let s = ReducedState { psi: 0.5, theta: 0.0, omega_ey: 0.0, omega_ez: z };
        let i = inputs_from(&g, &x, &still, &u);
        let ey = paper::eq10_omega_ey_dot(&g.params, &s, &still, &i).unwrap();
        let ez13 = paper::eq13_omega_ez_dot(&g.params, &s, &still, &i).unwrap();
        let ez16 = paper::eq16_omega_ez_dot(&g.params, &s, &still, &i).unwrap();
        assert!(close(ey, full[0], 1e-13, 1e-13));
        assert!(close(ez13, full[1], 1e-13, 1e-13));
        assert!(close(ez16, full[1], 1e-13, 1e-13));
        // The single-axis limits.
        assert!(close(full[0], u.elevation / g.params.inner.yy, 1e-13, 1e-13));
        assert!(close(full[1], u.azimuth / g.params.jbar_az(0.0), 1e-13, 1e-13));
    }
}

/// Eqs 14-15 and the rate relations after eq 4 are right: the reduced rates equal the frame rates
/// of the full model's kinematics.
#[test]
fn eqs_14_15_reduced_rates_match_the_frame_rates() {
    let mut rng = Rng::new(3);
    for _ in 0..300 {
        let (psi, theta) = (rng.range(-3.0, 3.0), rng.range(-1.4, 1.4));
        let omega_b = Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
        let omega_dot = Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
        let (y, z) = (rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
        let x = state_from_los(psi, theta, y, z, &omega_b);
        let w = frame_rates(&x, &omega_b);
        assert!((w.omega_e.y - y).abs() < 1e-12 && (w.omega_e.z - z).abs() < 1e-12);
        let base = BaseSample { omega: omega_b, omega_dot };
        let r = paper::reduced_rates(&ReducedState { psi, theta, omega_ey: y, omega_ez: z }, &base).unwrap();
        for (a, b) in [
            (r.omega_ax, w.omega_a.x),
            (r.omega_ay, w.omega_a.y),
            (r.omega_az, w.omega_a.z),
            (r.omega_ex, w.omega_e.x),
            (r.theta_dot, x[3]),
            (r.psi_dot, x[2]),
        ] {
            assert!(close(a, b, 1e-12, 1e-12), "{a} vs {b}");
        }
        // omega_ax_dot: directional derivative of omega_ax along the motion.
        let h = 1e-6;
        let xp = x + gimbal::model::JointState::new(x[2], x[3], 0.0, 0.0) * h;
        let xm = x - gimbal::model::JointState::new(x[2], x[3], 0.0, 0.0) * h;
        let num = (frame_rates(&xp, &(omega_b + omega_dot * h)).omega_a.x
            - frame_rates(&xm, &(omega_b - omega_dot * h)).omega_a.x)
            / (2.0 * h);
        assert!(close(r.omega_ax_dot, num, 1e-7, 1e-8), "{} vs {num}", r.omega_ax_dot);
    }
}

/// The tests' kinematic map from joint accelerations to (omega_ey_dot, omega_ez_dot)
/// (`crate::support::los_rates_dot`) agrees with finite differences of the frame rates along the
/// motion, on an accelerating base.
#[test]
fn the_kinematic_map_used_by_the_tests_matches_finite_differences() {
    let g = paper_gimbal(Effects::all());
    let mut rng = Rng::new(4);
    for _ in 0..200 {
        let x = gimbal::model::JointState::new(
            rng.range(-3.0, 3.0),
            rng.range(-3.0, 3.0),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
        );
        let base = BaseSample {
            omega: Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)),
            omega_dot: Vector3::new(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0), rng.range(-2.0, 2.0)),
        };
        let u = Torques { elevation: rng.range(-1.0, 1.0), azimuth: rng.range(-1.0, 1.0) };
        let xd = g.derivative(&x, &base, &u);
        let h = 1e-5;
        let wp = frame_rates(&(x + xd * h), &(base.omega + base.omega_dot * h)).omega_e;
        let wm = frame_rates(&(x - xd * h), &(base.omega - base.omega_dot * h)).omega_e;
        let num = (wp - wm) / (2.0 * h);
        let map = los_rates_dot(&g, &x, &base, &u);
        assert!(close(map[0], num.y, 1e-7, 1e-8), "{} vs {}", map[0], num.y);
        assert!(close(map[1], num.z, 1e-7, 1e-8), "{} vs {}", map[1], num.z);
    }
}
