//! Property tests of the polytopic LPV model over random valid gimbals and scheduling boxes:
//! everything it builds is finite, and its convex weights are non-negative and sum to one.

use gimbal::lpv::{LpvForm, LpvModel, MIN_COS_THETA, SchedulingBox, SchedulingPoint, ThetaRange};

use crate::support::gimbal_params;
use gimbal::model::GimbalParams;
use proptest::prelude::*;

/// The largest |theta| the LPV model accepts, rad (a hair inside, against rounding).
fn theta_limit() -> f64 {
    MIN_COS_THETA.acos() * (1.0 - 1e-12)
}

/// Random valid scheduling boxes: half-widths 0 (a fixed parameter) or up to 10 rad/s, a fixed
/// theta or a range, anywhere the model accepts.
fn scheduling_box() -> impl Strategy<Value = SchedulingBox> {
    let half = || prop_oneof![Just(0.0), 0.0..10.0f64];
    let lim = theta_limit();
    let theta = prop_oneof![
        (-lim..lim).prop_map(ThetaRange::fixed),
        (-lim..lim, -lim..lim).prop_map(|(a, b)| ThetaRange { min: a.min(b), max: a.max(b) }),
    ];
    (half(), half(), theta).prop_map(|(omega_ax0, omega_ay0, theta)| SchedulingBox {
        omega_ax0,
        omega_ay0,
        theta,
    })
}

fn form() -> impl Strategy<Value = LpvForm> {
    prop_oneof![Just(LpvForm::Paper), Just(LpvForm::Derived)]
}

/// A point of the box from three unit fractions.
fn point_in(b: &SchedulingBox, f: (f64, f64, f64)) -> SchedulingPoint {
    let [x, y, t] = b.sides();
    let lerp = |(lo, hi): (f64, f64), l: f64| lo + (hi - lo) * l;
    SchedulingPoint::new(lerp(x, f.0), lerp(y, f.1), lerp(t, f.2))
}

fn check_weights(w: &[f64], n: usize) -> Result<(), TestCaseError> {
    prop_assert_eq!(w.len(), n);
    prop_assert!(w.iter().all(|x| x.is_finite() && *x >= 0.0), "weights {:?}", w);
    let sum: f64 = w.iter().sum();
    prop_assert!((sum - 1.0).abs() < 1e-12, "weights sum to {}", sum);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn polytope_vertices_are_finite(params in gimbal_params(), bounds in scheduling_box(), form in form()) {
        let model = LpvModel::new(params, form);
        let poly = model.polytope(&bounds).expect("a valid box and gimbal");
        prop_assert!([1, 2, 4, 8].contains(&poly.len()));
        for v in &poly.vertices {
            prop_assert!(v.a.iter().all(|x| x.is_finite()), "A not finite at {:?}: {}", v.point, v.a);
            prop_assert!(v.b.iter().all(|x| x.is_finite()), "B not finite at {:?}", v.point);
            prop_assert!(v.g.iter().all(|x| x.is_finite()), "G not finite at {:?}", v.point);
        }
    }

    #[test]
    fn convex_weights_inside_the_box(
        params in gimbal_params(),
        bounds in scheduling_box(),
        form in form(),
        f in (0.0..=1.0f64, 0.0..=1.0f64, 0.0..=1.0f64),
    ) {
        let poly = LpvModel::new(params, form).polytope(&bounds).unwrap();
        let pt = point_in(&bounds, f);
        let w = poly.convex_weights(&pt).expect("a point of the box");
        check_weights(&w, poly.len())?;
        // The weights reproduce the point.
        let mut back = [0.0; 3];
        for (wj, v) in w.iter().zip(&poly.vertices) {
            back[0] += wj * v.point.omega_ax;
            back[1] += wj * v.point.omega_ay;
            back[2] += wj * v.point.theta;
        }
        for (k, (a, b)) in back.iter().zip([pt.omega_ax, pt.omega_ay, pt.theta]).enumerate() {
            prop_assert!((a - b).abs() <= 1e-12 * (1.0 + b.abs()) * 10.0, "coordinate {}: {} vs {}", k, a, b);
        }
        let (a, b, g) = poly.blend(&w).unwrap();
        prop_assert!(a.iter().chain(b.iter()).chain(g.iter()).all(|x| x.is_finite()));
    }

    #[test]
    fn clamped_weights_anywhere(
        params in gimbal_params(),
        bounds in scheduling_box(),
        pt in (-1e6..1e6f64, -1e6..1e6f64, -10.0..10.0f64),
    ) {
        let poly = LpvModel::new(params, LpvForm::Derived).polytope(&bounds).unwrap();
        let w = poly.convex_weights_clamped(&SchedulingPoint::new(pt.0, pt.1, pt.2)).unwrap();
        check_weights(&w, poly.len())?;
    }

    #[test]
    fn non_finite_points_are_refused(bounds in scheduling_box(), bad in prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)], k in 0..3usize) {
        let poly = LpvModel::new(GimbalParams::paper(), LpvForm::Paper).polytope(&bounds).unwrap();
        let mut c = [0.0, 0.0, bounds.theta.min];
        c[k] = bad;
        let pt = SchedulingPoint::new(c[0], c[1], c[2]);
        prop_assert!(poly.convex_weights(&pt).is_err());
        prop_assert!(poly.convex_weights_clamped(&pt).is_err());
    }

    #[test]
    fn invalid_boxes_are_refused_not_built(
        a in prop_oneof![Just(f64::NAN), Just(-1.0), Just(f64::INFINITY)],
        theta in prop_oneof![Just(f64::NAN), Just(std::f64::consts::FRAC_PI_2), Just(3.0)],
        which in 0..3usize,
    ) {
        let mut b = SchedulingBox::fixed_theta(0.5, 0.5, 0.0);
        match which {
            0 => b.omega_ax0 = a,
            1 => b.omega_ay0 = a,
            _ => b.theta = ThetaRange::fixed(theta),
        }
        let e = LpvModel::new(GimbalParams::paper(), LpvForm::Paper).polytope(&b).unwrap_err();
        prop_assert_eq!(e.exit_code(), gimbal::error::exit::INPUT);
    }
}
