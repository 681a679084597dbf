//! Inertial behaviour of the full model: a payload that starts inertially still stays still while
//! the base turns under it, and the model runs straight through theta = +-90 deg, where the
//! paper's reduced equations and the LPV model refuse.

use crate::support::*;
use gimbal::error::Error;
use gimbal::lpv::{LpvForm, LpvModel, SchedulingBox, SchedulingPoint};
use gimbal::model::{BaseSample, Effects, JointState, PSI, THETA, THETA_DOT, Torques, frame_rates, rk4_step};
use gimbal::paper::{self, PaperInputs, ReducedState};
use nalgebra::Vector3;

/// Simulates with no torque and no losses on a base turning at the constant rate `omega_b`, for
/// `t_end` s at `dt`, calling `each` with every state.
fn simulate(omega_b: Vector3<f64>, x0: JointState, t_end: f64, dt: f64, mut each: impl FnMut(&JointState)) {
    let g = paper_gimbal(Effects::NONE);
    let base = BaseSample { omega: omega_b, omega_dot: Vector3::zeros() };
    let mut f = |_t: f64, x: &JointState| g.derivative(x, &base, &Torques::default());
    let mut x = x0;
    each(&x);
    let steps = (t_end / dt).round() as usize;
    for k in 0..steps {
        x = rk4_step(&mut f, k as f64 * dt, &x, dt);
        each(&x);
    }
}

#[test]
fn yaw_base_rate_leaves_the_payload_inertially_still() {
    let r = 0.7;
    let omega_b = Vector3::new(0.0, 0.0, r);
    let x0 = JointState::new(0.3, 0.0, -r, 0.0);
    let mut worst: f64 = 0.0;
    let mut last = x0;
    simulate(omega_b, x0, 10.0, 1e-3, |x| {
        let w = frame_rates(x, &omega_b);
        worst = worst.max(w.omega_e.norm()).max(w.omega_a.z.abs());
        last = *x;
    });
    assert!(worst < 1e-12, "omega_ez / omega_az reached {worst}");
    // The azimuth joint turned back by exactly r t.
    assert!((last[PSI] - (0.3 - r * 10.0)).abs() < 1e-9, "psi {}", last[PSI]);
    assert!(last[THETA].abs() < 1e-12);
}

/// A pitch base rate q with psi = 0 and theta_dot = -q: the elevation joint unwinds the base's
/// pitch, and the payload stays still in inertial space. Over 10 s at q = 0.3 rad/s theta goes
/// from 0.2 rad to -2.8 rad, through -90 deg, which the full model handles.
#[test]
fn pitch_base_rate_with_theta_dot_minus_q_leaves_the_payload_still_through_90_deg() {
    let q = 0.3;
    let omega_b = Vector3::new(0.0, q, 0.0);
    let x0 = JointState::new(0.0, 0.2, 0.0, -q);
    let mut worst: f64 = 0.0;
    let mut last = x0;
    simulate(omega_b, x0, 10.0, 1e-3, |x| {
        worst = worst.max(frame_rates(x, &omega_b).omega_e.norm());
        last = *x;
    });
    assert!(worst < 1e-12, "|omega_E| reached {worst}");
    assert!((last[THETA] - (0.2 - q * 10.0)).abs() < 1e-9, "theta {}", last[THETA]);
    assert!(last[THETA] < -std::f64::consts::FRAC_PI_2);
}

#[test]
fn the_full_model_runs_through_90_deg_while_reduced_and_lpv_models_refuse() {
    let g = paper_gimbal(Effects::NONE);
    let still = Vector3::zeros();
    let x0 = JointState::new(0.0, 80f64.to_radians(), 0.5, 1.0);
    let e0 = g.kinetic_energy(&x0, &still);
    let mut worst: f64 = 0.0;
    let mut crossed = false;
    let mut last = x0;
    simulate(still, x0, 2.0, 1e-4, |x| {
        assert!(x.iter().all(|v| v.is_finite()), "non-finite state {x}");
        worst = worst.max(((g.kinetic_energy(x, &still) - e0) / e0).abs());
        crossed |= x[THETA] > std::f64::consts::FRAC_PI_2 + 0.1;
        last = *x;
    });
    assert!(crossed, "theta never passed 90 deg: {}", last[THETA]);
    assert!(worst < 1e-9, "relative energy drift {worst}");
    assert!(last[THETA_DOT] > 0.0);

    // At theta = +-90 deg the reduced equations and the LPV model give an error naming theta.
    for theta in [std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2] {
        let s = ReducedState { psi: 0.0, theta, omega_ey: 0.1, omega_ez: 0.1 };
        let b = BaseSample::default();
        let i = PaperInputs::default();
        let p = &g.params;
        let errors = [
            paper::eq10_omega_ey_dot(p, &s, &b, &i).unwrap_err(),
            paper::eq13_omega_ez_dot(p, &s, &b, &i).unwrap_err(),
            paper::eq16_omega_ez_dot(p, &s, &b, &i).unwrap_err(),
            paper::t_obase(p, &s, &b).unwrap_err(),
            paper::g_y(p, theta, 0.1).unwrap_err(),
            paper::g_z(p, theta, 0.1).unwrap_err(),
            paper::g_yz(p, theta).unwrap_err(),
            paper::reduced_rates(&s, &b).unwrap_err(),
            paper::eq27_t_obase(p, &s, &b).unwrap_err(),
            paper::eq28_t_nonlinear(theta, &i).unwrap_err(),
            LpvModel::new(p.clone(), LpvForm::Derived).a(&SchedulingPoint::new(0.0, 0.0, theta)).unwrap_err(),
            LpvModel::new(p.clone(), LpvForm::Paper).b(theta).unwrap_err(),
            LpvModel::new(p.clone(), LpvForm::Paper)
                .polytope(&SchedulingBox::fixed_theta(0.5, 0.5, theta))
                .unwrap_err(),
        ];
        for e in errors {
            assert!(matches!(e, Error::Input { .. }), "{e:?}");
            assert!(e.to_string().contains("theta"), "{e}");
        }
    }
}
