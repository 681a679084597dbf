//! The stability check of a compensated loop ([`crate::control::compensation`]) near zero joint
//! rate, where the friction feed-forward is delayed positive rate feedback.
//!
//! At each design point the loop of [`rule::analyse`] (ZOH plant, Euler controller, the delay
//! line) is taken with both frictions linearised at the point's joint rates (those of zero LOS
//! rate: `theta_dot = -omega_ay`, `psi_dot = -tan(theta) omega_ax`, base at `r = 0`):
//!
//! ```text
//! plant:         tau_fric = -diag(k_el, k_az / cos theta) [omega_ey, omega_ez],  k = Tc / v_s sech^2(v / v_s)
//! feed-forward:  u_ff     = +diag(f_el, f_az / cos theta) [omega_ey_meas, omega_ez_meas],
//!                f = Tc_hat / v_s_hat sech^2(v / v_s_hat)
//! ```
//!
//! the friction torque entering like the motors' (`G` of the model), the feed-forward's slope
//! added to the feedback's direct term. The verdict is the spectral radius of the one-step map:
//! below 1, the equilibrium of the linearised loop is asymptotically stable. The base-motion
//! feed-forward does not depend on the LOS rates and does not enter. A disturbance observer is in
//! the loop: its filter states are appended to the controller's ([`observer_loop`]). Every design point gets the
//! standstill point at its theta (`omega_ax = omega_ay = 0`, the largest slopes).
//!
//! What this certifies, and what not: local stability of the linearised sampled loop at the listed
//! points, for a plant whose Coulomb friction is `tanh` with the given scale. It is no certificate
//! of the nonlinear loop (limit cycles of larger amplitude, stick-slip friction with no linear
//! slope, a plant softer than `v_s`), nor of points between the listed ones. The margins of the
//! feedback ([`rule`]) are unchanged: the feed-forward is outside the loop they are of.

use super::StateSpace;
use super::{LinearLoop, rule};
use crate::control::compensation::Compensation;
use crate::control::{Controller, Sampling};
use crate::error::Result;
use crate::lpv::{LpvModel, SchedulingPoint, check_theta};
use crate::synthesis::loop_spec::LoopSpec;
use serde::Serialize;

/// The plant's friction the check linearises: `Tc tanh(v / v_s)` per joint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlantFriction {
    /// Coulomb levels (elevation, azimuth), N m.
    pub coulomb_nm: [f64; 2],
    /// The tanh velocity scale, rad/s.
    pub velocity_scale: f64,
}

/// The check at one point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PointCheck {
    /// The design point.
    pub point: SchedulingPoint,
    /// Spectral radius of the sampled loop with the feed-forward.
    pub spectral_radius: f64,
    /// The same without the compensation.
    pub spectral_radius_without: f64,
    /// The feed-forward's slope on each joint rate, N m s/rad (elevation, azimuth).
    pub feed_forward_slope: [f64; 2],
    /// The plant friction's slope, N m s/rad.
    pub plant_slope: [f64; 2],
}

/// The check at every point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CompensationCheck {
    /// The plant friction assumed.
    pub plant: PlantFriction,
    /// Each point, the design points first, then the standstill points added.
    pub points: Vec<PointCheck>,
    /// The largest spectral radius.
    pub worst_spectral_radius: f64,
    /// Whether every point is stable (`worst_spectral_radius < 1`).
    pub stable: bool,
}

/// The check of `feedback` with `comp` on `model` at `points` (plus the standstill point of each
/// theta), the loop as `spec` says it runs, the plant's friction `plant`.
///
/// # Errors
/// As [`LinearLoop::at_point`] (a theta the model refuses).
pub(crate) fn check(
    model: &LpvModel,
    feedback: &dyn Controller,
    comp: &Compensation,
    plant: PlantFriction,
    points: &[SchedulingPoint],
    spec: &LoopSpec,
) -> Result<CompensationCheck> {
    let mut all: Vec<SchedulingPoint> = points.to_vec();
    for p in points {
        let rest = SchedulingPoint::new(0.0, 0.0, p.theta);
        if !all.contains(&rest) {
            all.push(rest);
        }
    }
    if all.is_empty() {
        all.push(SchedulingPoint::new(0.0, 0.0, 0.0));
    }
    let o = rule::options(spec);
    let sampling = Sampling::Sampled { rate_hz: spec.sample_rate_hz };
    let slope = |tc: f64, vs: f64, v: f64| {
        let t = (v / vs).tanh();
        tc / vs * (1.0 - t * t)
    };
    let mut out = Vec::with_capacity(all.len());
    for pt in &all {
        let (s, c) = check_theta("theta", pt.theta)?;
        let rates = [-pt.omega_ay, -s / c * pt.omega_ax];
        let plant_slope = [0, 1].map(|i| slope(plant.coulomb_nm[i], plant.velocity_scale, rates[i]));
        let ff = [0, 1].map(|i| comp.friction.map_or(0.0, |f| f.slope(i, rates[i])));
        // joint rates per LOS rate: 1 on elevation, 1 / cos(theta) on azimuth
        let per = [1.0, 1.0 / c];
        let mut lp = LinearLoop::at_point(model, feedback, pt, sampling, &o)?;
        let g = model.g(pt.theta)?;
        for (i, &ri) in [1usize, 3].iter().enumerate() {
            for j in 0..2 {
                lp.plant.a[(i, j)] -= g[(ri, j)] * plant_slope[j] * per[j];
            }
        }
        let without = crate::synthesis::sampled::spectral_radius(&[lp.closed_loop_matrix()]);
        for j in 0..2 {
            lp.controller.d[(j, j)] += ff[j] * per[j];
        }
        if let Some(o) = &comp.observer {
            lp.controller = observer_loop(&lp.controller, o.bandwidth_rad_s, o.inertia(Some((s, c))));
        }
        let with = crate::synthesis::sampled::spectral_radius(&[lp.closed_loop_matrix()]);
        out.push(PointCheck {
            point: *pt,
            spectral_radius: with,
            spectral_radius_without: without,
            feed_forward_slope: ff,
            plant_slope,
        });
    }
    let worst = out.iter().map(|p| p.spectral_radius).fold(0.0, f64::max);
    Ok(CompensationCheck { plant, points: out, worst_spectral_radius: worst, stable: worst < 1.0 })
}

/// The linear model of a feedback `ctl` (continuous state space `u = C xc + D y`, run by forward
/// Euler) with the observer of bandwidth `wq` and nominal inertias `j` added: the filter states
/// `x` appended, `u_total = u + x - J_n w_q y`, `x' = w_q (J_n w_q y + u_total - x) = w_q u`.
/// Forward Euler of this is the observer of [`crate::control::compensation::Compensated`] exactly (without the torque limit).
/// Any feed-forward slope must already be in `D`.
pub fn observer_loop(ctl: &StateSpace, wq: f64, j: [f64; 2]) -> StateSpace {
    use nalgebra::DMatrix;
    let (n, m) = (ctl.a.nrows(), ctl.b.ncols());
    let mut a = DMatrix::<f64>::zeros(n + 2, n + 2);
    let mut b = DMatrix::<f64>::zeros(n + 2, m);
    let mut c = DMatrix::<f64>::zeros(2, n + 2);
    a.view_mut((0, 0), (n, n)).copy_from(&ctl.a);
    b.view_mut((0, 0), (n, m)).copy_from(&ctl.b);
    a.view_mut((n, 0), (2, n)).copy_from(&(&ctl.c * wq));
    b.view_mut((n, 0), (2, m)).copy_from(&(&ctl.d * wq));
    c.view_mut((0, 0), (2, n)).copy_from(&ctl.c);
    c[(0, n)] = 1.0;
    c[(1, n + 1)] = 1.0;
    let mut d = ctl.d.clone();
    d[(0, 0)] -= j[0] * wq;
    d[(1, 1)] -= j[1] * wq;
    StateSpace { a, b, c, d }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::Pi;
    use crate::control::compensation::FrictionFeedForward;
    use crate::lpv::LpvForm;
    use crate::model::GimbalParams;

    #[test]
    fn the_stable_choice_is_stable_and_the_sharp_one_is_not() {
        let p = GimbalParams::paper();
        let model = LpvModel::new(p.clone(), LpvForm::Derived);
        // the note's yardstick PI
        let pi = Pi::new("pi", [116.39, 291.23], [90.16, 87.60]).unwrap();
        let plant = PlantFriction { coulomb_nm: [0.75; 2], velocity_scale: 1e-3 };
        let spec = LoopSpec::default();
        let pts = [SchedulingPoint::new(0.0, 0.0, 0.0)];
        let at = |vs: f64| {
            let comp = Compensation {
                friction: Some(FrictionFeedForward { coulomb_nm: [0.75; 2], velocity_scale: vs }),
                base_motion: None,
                observer: None,
            };
            check(&model, &pi, &comp, plant, &pts, &spec).unwrap()
        };
        let stable = at(2e-3);
        assert!(stable.stable, "{stable:?}");
        assert!(stable.points[0].spectral_radius_without < 1.0);
        // v_s_hat at the plant's own scale: the delayed cancellation is at the edge (the sampled
        // plant's pole at exp(-Ts Tc / (v_s J)) and the delay leave a pole near -0.9)
        let matched = at(1e-3);
        assert!(matched.stable, "{matched:?}");
        // sharper than the plant: unstable
        let sharp = at(5e-4);
        assert!(!sharp.stable && sharp.worst_spectral_radius > 1.1, "{sharp:?}");
        // the stable choice on a plant softer than assumed (v_s = 1e-2): unstable too
        let soft = PlantFriction { velocity_scale: 1e-2, ..plant };
        let comp = Compensation::nominal(&p);
        let soft = check(&model, &pi, &comp, soft, &pts, &spec).unwrap();
        assert!(!soft.stable, "{soft:?}");
        // a moving base saturates the tanh: the slopes vanish at a vertex of a large box
        let moving = check(
            &model,
            &pi,
            &Compensation::nominal(&p),
            plant,
            &[SchedulingPoint::new(0.0, 0.5, 0.0)],
            &spec,
        )
        .unwrap();
        assert_eq!(moving.points.len(), 2);
        assert!(moving.points[0].feed_forward_slope[0] < 1e-6);
    }
}
