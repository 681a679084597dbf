//! The LPV design model (`gimbal::lpv`) against the full nonlinear model, and the polytope's
//! vertices and weights.

use crate::support::*;
use gimbal::error::Error;
use gimbal::lpv::{
    LpvForm, LpvModel, MIN_COS_THETA, Polytope, SchedulingBox, SchedulingPoint, ThetaRange, paper_weights,
};
use gimbal::model::{BaseSample, Effects, GimbalParams, Torques};
use nalgebra::{Matrix4, Vector3, Vector4};

fn model(form: LpvForm) -> LpvModel {
    LpvModel::new(GimbalParams::paper(), form)
}

/// The numerical Jacobian of (omega_ey_dot, omega_ez_dot) of the full model with respect to
/// (omega_ey, omega_ez) and (T_el, T_az) at omega_ey = omega_ez = 0, T = 0, for a gimbal at
/// `(psi, theta)` on a base turning at `omega_b` with no acceleration. Rows: (ey, ez); columns:
/// (omega_ey, omega_ez, T_el, T_az).
fn numerical_jacobian(psi: f64, theta: f64, omega_b: &Vector3<f64>) -> [[f64; 4]; 2] {
    let g = paper_gimbal(viscous_only());
    let base = BaseSample { omega: *omega_b, omega_dot: Vector3::zeros() };
    let f = |y: f64, z: f64, t_el: f64, t_az: f64| {
        let x = state_from_los(psi, theta, y, z, omega_b);
        los_rates_dot(&g, &x, &base, &Torques { elevation: t_el, azimuth: t_az })
    };
    // The map is polynomial (at most quadratic) in each of these variables, so central
    // differences are exact up to rounding; a large step keeps rounding small.
    let h = 1e-3;
    let mut jac = [[0.0; 4]; 2];
    for col in 0..4 {
        let mut plus = [0.0; 4];
        let mut minus = [0.0; 4];
        plus[col] = h;
        minus[col] = -h;
        let fp = f(plus[0], plus[1], plus[2], plus[3]);
        let fm = f(minus[0], minus[1], minus[2], minus[3]);
        for row in 0..2 {
            jac[row][col] = (fp[row] - fm[row]) / (2.0 * h);
        }
    }
    jac
}

#[test]
fn derived_a_and_b_match_the_numerical_jacobian_of_the_full_model() {
    let lpv = model(LpvForm::Derived);
    let mut rng = Rng::new(7);
    for _ in 0..25 {
        let pt = SchedulingPoint::new(
            rng.range(-0.5, 0.5),
            rng.range(-0.5, 0.5),
            rng.range(-60.0, 60.0).to_radians(),
        );
        let a = lpv.a(&pt).unwrap();
        let b = lpv.b(pt.theta).unwrap();
        let analytic =
            [[a[(1, 1)], a[(1, 3)], b[(1, 0)], b[(1, 1)]], [a[(3, 1)], a[(3, 3)], b[(3, 0)], b[(3, 1)]]];
        // Different azimuth angles and base rates with the same (omega_ax, omega_ay): psi and r
        // must not matter.
        for _ in 0..3 {
            let psi = rng.range(-std::f64::consts::PI, std::f64::consts::PI);
            let r = rng.range(-0.5, 0.5);
            let omega_b = base_rate_for(psi, pt.omega_ax, pt.omega_ay, r);
            let num = numerical_jacobian(psi, pt.theta, &omega_b);
            for row in 0..2 {
                for col in 0..4 {
                    assert!(
                        close(num[row][col], analytic[row][col], 1e-6, 1e-9),
                        "entry ({row}, {col}) at {pt:?}, psi {psi}, r {r}: numerical {} vs derived {}",
                        num[row][col],
                        analytic[row][col]
                    );
                }
            }
        }
        // The integrator rows and the zero columns.
        for (i, j, v) in [(0, 1, 1.0), (2, 3, 1.0), (0, 0, 0.0), (1, 0, 0.0), (3, 2, 0.0), (1, 2, 0.0)] {
            assert_eq!(a[(i, j)], v);
        }
    }
}

#[test]
fn the_two_forms_share_a_and_differ_in_b_by_cos_theta() {
    let (paper, derived) = (model(LpvForm::Paper), model(LpvForm::Derived));
    let mut rng = Rng::new(11);
    for _ in 0..200 {
        let pt = SchedulingPoint::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.5, 1.5));
        let (ap, ad) = (paper.a(&pt).unwrap(), derived.a(&pt).unwrap());
        let scale = ap.abs().max().max(1.0);
        assert!((ap - ad).abs().max() <= 1e-13 * scale, "A differs at {pt:?}:\n{ap}\n{ad}");
        let (bp, bd) = (paper.b(pt.theta).unwrap(), derived.b(pt.theta).unwrap());
        assert_eq!(bp[(1, 0)], bd[(1, 0)]);
        assert!((bd[(3, 1)] - pt.theta.cos() * bp[(3, 1)]).abs() < 1e-15);
        assert_eq!(paper.g(pt.theta).unwrap(), bp);
        assert_eq!(derived.g(pt.theta).unwrap(), bd);
    }
}

/// The derived form is exact up to the quadratic terms D(x) of eq 24: for any state, constant or
/// accelerating base, motor torques, Coulomb friction and cable springs,
/// `x_dot = A x + B u + G (w_base + w_joint) + D(x)` in rows 2 and 4.
#[test]
fn the_derived_form_plus_d_and_the_disturbances_is_the_full_model_exactly() {
    let lpv = model(LpvForm::Derived);
    let g = paper_gimbal(Effects::all());
    let mut rng = Rng::new(23);
    for _ in 0..200 {
        let psi = rng.range(-3.0, 3.0);
        let theta = rng.range(-1.3, 1.3);
        let omega_b = Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
        let omega_dot = Vector3::new(rng.range(-5.0, 5.0), rng.range(-5.0, 5.0), rng.range(-5.0, 5.0));
        let base = BaseSample { omega: omega_b, omega_dot };
        let (y, z) = (rng.range(-0.5, 0.5), rng.range(-0.5, 0.5));
        let u = Torques { elevation: rng.range(-2.0, 2.0), azimuth: rng.range(-2.0, 2.0) };
        let x = state_from_los(psi, theta, y, z, &omega_b);
        let full = los_rates_dot(&g, &x, &base, &u);
        let (_, losses) = g.accelerations(&x, &base, &u);

        let pt = SchedulingPoint::from_base(psi, theta, &omega_b);
        let (sp, cp) = psi.sin_cos();
        let w_base = lpv.base_disturbance(&pt, omega_b.z, cp * omega_dot.x + sp * omega_dot.y).unwrap();
        let w_joint =
            nalgebra::Vector2::new(losses.coulomb[0] + losses.cable[0], losses.coulomb[1] + losses.cable[1]);
        let xs = Vector4::new(0.3, y, -0.2, z);
        let uv = nalgebra::Vector2::new(u.elevation, u.azimuth);
        let pred = lpv.a(&pt).unwrap() * xs
            + lpv.b(theta).unwrap() * uv
            + lpv.g(theta).unwrap() * (w_base + w_joint)
            + lpv.d(&pt, &xs).unwrap();
        assert_eq!(pred[0], y);
        assert_eq!(pred[2], z);
        for (k, row) in [(0, 1), (1, 3)] {
            assert!(
                close(pred[row], full[k], 1e-10, 1e-10),
                "row {row}: decomposition {} vs full model {} (psi {psi}, theta {theta})",
                pred[row],
                full[k]
            );
        }
    }
}

#[test]
fn theta_at_or_beyond_90_deg_is_refused_with_an_error_naming_theta() {
    use std::f64::consts::FRAC_PI_2;
    for form in [LpvForm::Paper, LpvForm::Derived] {
        let lpv = model(form);
        for theta in [FRAC_PI_2, -FRAC_PI_2, 1.5705, 2.0, -3.0, f64::NAN, f64::INFINITY] {
            let pt = SchedulingPoint::new(0.1, 0.1, theta);
            let errs = [
                lpv.a(&pt).unwrap_err(),
                lpv.b(theta).unwrap_err(),
                lpv.g(theta).unwrap_err(),
                lpv.d(&pt, &Vector4::zeros()).unwrap_err(),
                lpv.base_disturbance(&pt, 0.0, 0.0).unwrap_err(),
                lpv.polytope(&SchedulingBox::fixed_theta(0.5, 0.5, theta)).unwrap_err(),
                lpv.polytope(&SchedulingBox {
                    omega_ax0: 0.5,
                    omega_ay0: 0.5,
                    theta: ThetaRange { min: 0.0, max: theta },
                })
                .unwrap_err(),
            ];
            for e in errs {
                assert!(matches!(e, Error::Input { .. }), "{e:?}");
                let msg = e.to_string();
                assert!(msg.contains("theta"), "message does not name theta: {msg}");
            }
        }
        // Just inside the limit everything is finite.
        let theta = MIN_COS_THETA.acos() - 1e-9;
        let poly = lpv.polytope(&SchedulingBox::fixed_theta(0.5, 0.5, theta)).unwrap();
        for v in &poly.vertices {
            assert!(v.a.iter().chain(v.b.iter()).chain(v.g.iter()).all(|e| e.is_finite()));
        }
    }
}

#[test]
fn bad_boxes_and_rates_are_input_errors() {
    let lpv = model(LpvForm::Derived);
    for (bx, field) in [
        (SchedulingBox::fixed_theta(-0.1, 0.5, 0.0), "omega_ax0"),
        (SchedulingBox::fixed_theta(0.5, f64::NAN, 0.0), "omega_ay0"),
        (SchedulingBox { omega_ax0: 0.5, omega_ay0: 0.5, theta: ThetaRange { min: 0.5, max: 0.1 } }, "theta"),
    ] {
        let e = lpv.polytope(&bx).unwrap_err();
        assert!(matches!(&e, Error::Input { field: f, .. } if f == field), "{e:?}");
    }
    let e = lpv.a(&SchedulingPoint::new(f64::NAN, 0.0, 0.0)).unwrap_err();
    assert!(e.to_string().contains("omega_ax"), "{e}");
    let mut params = GimbalParams::paper();
    params.inner.yy = 0.0;
    let e = LpvModel::new(params, LpvForm::Paper).b(0.0).unwrap_err();
    assert!(e.to_string().contains("inner.jyy"), "{e}");
}

fn corners(p: &Polytope) -> Vec<(f64, f64, f64)> {
    p.vertices.iter().map(|v| (v.point.omega_ax, v.point.omega_ay, v.point.theta)).collect()
}

/// Vertex order of eqs 33-34 (index typo fixed): A1 (-, -), A2 (+, -), A3 (-, +), A4 (+, +). A1
/// and A2 differ in the sign of the coupling entries (omega_ax), A1 and A3 only in the azimuth
/// damping entry g_z (omega_ay): the pattern of the published gains K1..K4 of eq 48.
#[test]
fn fixed_theta_polytope_has_the_papers_four_vertices_in_order() {
    let th = 30f64.to_radians();
    for form in [LpvForm::Paper, LpvForm::Derived] {
        let poly = model(form).polytope(&SchedulingBox::fixed_theta(0.5, 0.4, th)).unwrap();
        assert_eq!(poly.len(), 4);
        assert_eq!(poly.form, form);
        assert_eq!(corners(&poly), vec![(-0.5, -0.4, th), (0.5, -0.4, th), (-0.5, 0.4, th), (0.5, 0.4, th)]);
        let [a1, a2, a3, a4] = [0, 1, 2, 3].map(|j| poly.vertices[j].a);
        // A1 vs A2: the coupling entries change sign, the diagonal stays.
        assert_eq!(a1[(1, 3)], -a2[(1, 3)]);
        assert_eq!(a1[(3, 1)], -a2[(3, 1)]);
        assert_eq!(a1[(3, 3)], a2[(3, 3)]);
        assert_eq!(a1[(1, 3)], a3[(1, 3)]);
        // A1 vs A3: only g_z (the azimuth damping) changes.
        let diff = a3 - a1;
        for i in 0..4 {
            for j in 0..4 {
                if (i, j) != (3, 3) {
                    assert_eq!(diff[(i, j)], 0.0, "({i}, {j})");
                }
            }
        }
        assert!(diff[(3, 3)] > 0.0, "omega_ay > 0 at theta > 0 reduces the damping");
        assert_eq!(a4, model(form).a(&SchedulingPoint::new(0.5, 0.4, th)).unwrap());
        for v in &poly.vertices {
            assert_eq!(v.b, poly.vertices[0].b);
            assert_eq!(v.g, v.b);
        }
    }
}

#[test]
fn theta_range_polytope_has_eight_vertices_and_degenerate_sides_fewer() {
    let lpv = model(LpvForm::Derived);
    let (t0, t1) = (-0.2, 0.7);
    let poly = lpv
        .polytope(&SchedulingBox { omega_ax0: 0.3, omega_ay0: 0.2, theta: ThetaRange { min: t0, max: t1 } })
        .unwrap();
    assert_eq!(poly.len(), 8);
    let mut expect = vec![];
    for t in [t0, t1] {
        for ay in [-0.2, 0.2] {
            for ax in [-0.3, 0.3] {
                expect.push((ax, ay, t));
            }
        }
    }
    assert_eq!(corners(&poly), expect);
    assert_ne!(poly.vertices[0].b, poly.vertices[7].b, "B depends on theta in the derived form");

    let two = lpv.polytope(&SchedulingBox::fixed_theta(0.0, 0.5, 0.1)).unwrap();
    assert_eq!(corners(&two), vec![(0.0, -0.5, 0.1), (0.0, 0.5, 0.1)]);
    let one = lpv.polytope(&SchedulingBox::fixed_theta(0.0, 0.0, 0.1)).unwrap();
    assert_eq!(one.len(), 1);
    assert_eq!(one.convex_weights(&SchedulingPoint::new(0.0, 0.0, 0.1)).unwrap(), vec![1.0]);
    let w = two.convex_weights(&SchedulingPoint::new(0.0, 0.25, 0.1)).unwrap();
    assert_eq!(w, vec![0.25, 0.75]);
    // Off a zero-width side is outside the box.
    let e = two.convex_weights(&SchedulingPoint::new(0.01, 0.0, 0.1)).unwrap_err();
    assert!(e.to_string().contains("omega_ax"), "{e}");
    let e = two.convex_weights(&SchedulingPoint::new(0.0, 0.0, 0.2)).unwrap_err();
    assert!(e.to_string().contains("theta"), "{e}");
}

fn check_weights(w: &[f64]) {
    assert!(w.iter().all(|&x| x >= 0.0), "negative weight {w:?}");
    assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-14, "sum {}", w.iter().sum::<f64>());
}

fn max_rel(a: &Matrix4<f64>, b: &Matrix4<f64>) -> f64 {
    (a - b).abs().max() / a.abs().max().max(1.0)
}

#[test]
fn convex_weights_reproduce_a_exactly_for_a_fixed_theta() {
    let mut rng = Rng::new(3);
    for form in [LpvForm::Paper, LpvForm::Derived] {
        let lpv = model(form);
        for _ in 0..50 {
            let bx =
                SchedulingBox::fixed_theta(rng.range(0.05, 1.0), rng.range(0.05, 1.0), rng.range(-1.2, 1.2));
            let poly = lpv.polytope(&bx).unwrap();
            for _ in 0..20 {
                let pt = SchedulingPoint::new(
                    rng.range(-bx.omega_ax0, bx.omega_ax0),
                    rng.range(-bx.omega_ay0, bx.omega_ay0),
                    bx.theta.min,
                );
                let w = poly.convex_weights(&pt).unwrap();
                check_weights(&w);
                let (a, b, g) = poly.blend(&w).unwrap();
                assert!(max_rel(&a, &lpv.a(&pt).unwrap()) < 1e-12, "{form:?} {pt:?}");
                assert!((b - lpv.b(pt.theta).unwrap()).abs().max() < 1e-12);
                assert!((g - lpv.g(pt.theta).unwrap()).abs().max() < 1e-12);
            }
        }
    }
}

#[test]
fn convex_weights_over_a_theta_range_reproduce_the_point_and_a_at_the_theta_levels() {
    let lpv = model(LpvForm::Derived);
    let mut rng = Rng::new(5);
    let bx = SchedulingBox { omega_ax0: 0.5, omega_ay0: 0.5, theta: ThetaRange { min: 0.0, max: 1.0 } };
    let poly = lpv.polytope(&bx).unwrap();
    for _ in 0..500 {
        let theta = match rng.range(0.0, 3.0) as u32 {
            0 => bx.theta.min,
            1 => bx.theta.max,
            _ => rng.range(bx.theta.min, bx.theta.max),
        };
        let pt = SchedulingPoint::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), theta);
        let w = poly.convex_weights(&pt).unwrap();
        assert_eq!(w.len(), 8);
        check_weights(&w);
        let mut back = [0.0; 3];
        for (wj, v) in w.iter().zip(&poly.vertices) {
            back[0] += wj * v.point.omega_ax;
            back[1] += wj * v.point.omega_ay;
            back[2] += wj * v.point.theta;
        }
        assert!((back[0] - pt.omega_ax).abs() < 1e-12);
        assert!((back[1] - pt.omega_ay).abs() < 1e-12);
        assert!((back[2] - pt.theta).abs() < 1e-12);
        if theta == bx.theta.min || theta == bx.theta.max {
            let (a, _, _) = poly.blend(&w).unwrap();
            assert!(max_rel(&a, &lpv.a(&pt).unwrap()) < 1e-12);
        }
    }
    // A is not affine in theta: inside the range the corners only approximate it.
    let mid = SchedulingPoint::new(0.5, 0.5, 0.5);
    let (a, _, _) = poly.blend(&poly.convex_weights(&mid).unwrap()).unwrap();
    let err = max_rel(&a, &lpv.a(&mid).unwrap());
    assert!(err > 0.1, "theta interpolation error {err} unexpectedly small");
}

#[test]
fn points_outside_the_box_are_refused_or_clamped() {
    let lpv = model(LpvForm::Paper);
    let poly = lpv.polytope(&SchedulingBox::fixed_theta(0.5, 0.5, 0.2)).unwrap();
    let out = SchedulingPoint::new(0.7, -0.1, 0.2);
    let e = poly.convex_weights(&out).unwrap_err();
    assert!(matches!(e, Error::Input { .. }));
    assert!(e.to_string().contains("omega_ax") && e.to_string().contains("outside"), "{e}");
    let wc = poly.convex_weights_clamped(&out).unwrap();
    assert_eq!(wc, poly.convex_weights(&SchedulingPoint::new(0.5, -0.1, 0.2)).unwrap());
    // Rounding at the boundary is absorbed.
    let edge = SchedulingPoint::new(0.5 * (1.0 + 1e-15), -0.5, 0.2 + 1e-16);
    check_weights(&poly.convex_weights(&edge).unwrap());
    let e = poly.convex_weights(&SchedulingPoint::new(0.0, 0.0, 0.3)).unwrap_err();
    assert!(e.to_string().contains("theta"), "{e}");
    assert!(poly.convex_weights_clamped(&SchedulingPoint::new(f64::NAN, 0.0, 0.2)).is_err());
    assert!(poly.blend(&[1.0]).is_err());
}

/// Eqs 49-52: they sum to one and are convex in the paper's box (omega_ax0 = omega_ay0 = 0.5),
/// but with the vertex labels of eqs 33-34 the weighted vertex sum is the point
/// (omega_ay / 2, omega_ax / 2): swapped and halved; with p2 and p3 exchanged it is
/// (omega_ax / 2, omega_ay / 2). They agree with the exact weights only at the centre.
#[test]
fn paper_weights_reproduce_a_swapped_half_scale_point() {
    let lpv = model(LpvForm::Paper);
    let th = 20f64.to_radians();
    let poly = lpv.polytope(&SchedulingBox::fixed_theta(0.5, 0.5, th)).unwrap();
    let mut rng = Rng::new(13);
    for _ in 0..200 {
        let (ax, ay) = (rng.range(-0.5, 0.5), rng.range(-0.5, 0.5));
        let p = paper_weights(ax, ay);
        check_weights(&p);
        let mut back = (0.0, 0.0);
        for (pj, v) in p.iter().zip(&poly.vertices) {
            back.0 += pj * v.point.omega_ax;
            back.1 += pj * v.point.omega_ay;
        }
        assert!((back.0 - ay / 2.0).abs() < 1e-14 && (back.1 - ax / 2.0).abs() < 1e-14, "{back:?}");
        let (a, _, _) = poly.blend(&p).unwrap();
        assert!(max_rel(&a, &lpv.a(&SchedulingPoint::new(ay / 2.0, ax / 2.0, th)).unwrap()) < 1e-12);
        // Relabelled (p2 <-> p3): the point at half scale.
        let q = [p[0], p[2], p[1], p[3]];
        let mut back2 = (0.0, 0.0);
        for (qj, v) in q.iter().zip(&poly.vertices) {
            back2.0 += qj * v.point.omega_ax;
            back2.1 += qj * v.point.omega_ay;
        }
        assert!((back2.0 - ax / 2.0).abs() < 1e-14 && (back2.1 - ay / 2.0).abs() < 1e-14);
    }
    assert_eq!(paper_weights(0.0, 0.0), [0.25; 4]);
    assert_eq!(poly.convex_weights(&SchedulingPoint::new(0.0, 0.0, th)).unwrap(), vec![0.25; 4]);
    // At a corner the exact weights pick the vertex, the paper's do not.
    assert_eq!(poly.convex_weights(&SchedulingPoint::new(0.5, 0.5, th)).unwrap(), vec![0.0, 0.0, 0.0, 1.0]);
    assert_eq!(paper_weights(0.5, 0.5), [0.0, 0.25, 0.25, 0.5]);
    // Outside |omega_ax| + |omega_ay| <= 1 they go negative.
    assert!(paper_weights(0.8, 0.4)[0] < 0.0);
}
