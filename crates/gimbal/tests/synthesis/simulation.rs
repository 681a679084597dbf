//! The FTB guarantee in a linear simulation of the LPV closed loop: from initial states on
//! `x'Rx = c1^2`, with disturbances of energy `d^2` (the L2-worst input of a frozen vertex for a
//! terminal time, steps, sinusoids, a pulse) and scheduling that varies within the box, `x'Rx` stays
//! below the certified `c2^2` on `[0, T]`.

use crate::support::*;
use gimbal::synthesis::design;
use nalgebra::{Vector2, Vector4};

/// Runs the whole battery against one design; returns the largest `x'Rx` seen and the largest
/// frozen-vertex analytic worst case.
fn battery(d: &gimbal::synthesis::Design, dt: f64) -> (f64, f64) {
    let cl = ClosedLoop::of(d);
    let (c1, dd, t_end) = (d.settings.c1, d.settings.d, d.settings.t);
    let bound = d.certificate.c2_lyapunov.powi(2);
    let mut rng = Rng::new(11);
    let mut worst_sim: f64 = 0.0;
    let mut worst_analytic: f64 = 0.0;
    let schedules = [
        Schedule::Sweep { fx: 0.37, fy: 0.23 },
        Schedule::Sweep { fx: 2.1, fy: 3.3 },
        Schedule::Switch { period: 0.25 },
    ];
    // 1. For each frozen vertex and terminal time: the L2-worst input and initial state.
    for i in 0..4 {
        let (a, g) = cl.vertex(i);
        for tf in [0.05, 0.2, 0.5, 1.0, 2.0, t_end] {
            let wc = worst_case(&a, &g, c1, dd, tf, dt, &mut rng);
            worst_analytic = worst_analytic.max(wc.value);
            assert!(
                wc.value <= bound,
                "vertex {i}, tf {tf}: analytic worst case {} > c2_lyap^2 {bound}",
                wc.value
            );
            let e = wc.energy();
            assert!((e - dd * dd).abs() < 1e-6 * dd * dd + 1e-12, "energy {e}");
            let (m, _) = simulate(&cl, Schedule::Vertex(i), wc.x0, |t| wc.w(t), t_end, dt);
            assert!(
                (m - wc.value).abs() <= 1e-3 * wc.value.max(m) || m >= wc.value * (1.0 - 1e-3),
                "the frozen simulation reaches the analytic value: {m} vs {}",
                wc.value
            );
            worst_sim = worst_sim.max(m);
            for sch in schedules {
                let (m, _) = simulate(&cl, sch, wc.x0, |t| wc.w(t), t_end, dt);
                worst_sim = worst_sim.max(m);
            }
        }
    }
    // 2. Other initial states on x'Rx = c1^2 with steps, sinusoids and a pulse of energy d^2.
    let mut x0s: Vec<Vector4<f64>> =
        (0..4).map(|k| Vector4::from_fn(|i, _| if i == k { c1 } else { 0.0 })).collect();
    for _ in 0..4 {
        x0s.push(rng.unit4() * c1);
    }
    let shapes: Vec<Box<dyn Fn(f64) -> Vector2<f64>>> = vec![
        Box::new(|_| Vector2::new(1.0, 0.0)),
        Box::new(|_| Vector2::new(0.0, 1.0)),
        Box::new(|_| Vector2::new(1.0, -1.0)),
        Box::new(|t| {
            Vector2::new(
                (2.0 * std::f64::consts::PI * 0.5 * t).sin(),
                (2.0 * std::f64::consts::PI * 0.8 * t).cos(),
            )
        }),
        Box::new(|t| Vector2::new((2.0 * std::f64::consts::PI * 3.0 * t).sin(), 0.0)),
        Box::new(|t| if t < 0.02 { Vector2::new(1.0, 1.0) } else { Vector2::zeros() }),
    ];
    for shape in &shapes {
        let w = scaled(shape, dd, t_end);
        for x0 in &x0s {
            for sch in [Schedule::Vertex(0), Schedule::Vertex(3), schedules[0], schedules[2]] {
                let (m, _) = simulate(&cl, sch, *x0, &w, t_end, dt);
                worst_sim = worst_sim.max(m);
            }
        }
    }
    // The guarantee: x'Rx < c2_lyap^2 <= c2^2 (1e-9 relative for the integration).
    assert!(worst_sim <= bound * (1.0 + 1e-9), "max x'Rx = {worst_sim} > certified {bound}");
    assert!(worst_sim < d.certificate.c2.powi(2));
    (worst_sim, worst_analytic)
}

#[test]
fn paper_design_keeps_the_state_inside_c2_in_simulation() {
    let d = design(&paper_setup()).unwrap();
    let (sim, analytic) = battery(&d, 2e-3);
    eprintln!(
        "feasibility design: max x'Rx = {sim:.6} (sqrt {:.6}), analytic frozen worst {analytic:.6}, \
         certified c2_lyap^2 = {:.6}, c2^2 = {}",
        sim.sqrt(),
        d.certificate.c2_lyapunov.powi(2),
        d.certificate.c2.powi(2)
    );
    assert!(sim >= 1.0, "starts on x'Rx = c1^2 = 1");
}

#[test]
fn min_c2_design_keeps_the_state_inside_its_tight_certified_c2() {
    let d = design(&min_c2_setup(50.0)).unwrap();
    // Fast poles (gains up to 50 N m s/rad on J = 0.325 kg m^2): a finer step.
    let (sim, analytic) = battery(&d, 5e-4);
    eprintln!(
        "min-c2 design (gain bound 50): max x'Rx = {sim:.6}, analytic frozen worst {analytic:.6}, \
         certified c2^2 = {:.6} (c2 = {:.6}, alpha = {})",
        d.certificate.c2.powi(2),
        d.certificate.c2,
        d.settings.alpha
    );
}
