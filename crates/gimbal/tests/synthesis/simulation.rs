//! The FTB guarantee in a linear simulation of the LPV closed loop (and, last, the certified L2
//! gain on the nonlinear plant): from initial states on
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
    let mut rng = Rng::from_seed(11);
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
        x0s.push(unit4(&mut rng) * c1);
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

/// The closed loop on the nonlinear plant: a `min-gamma` design (decay rate 5 1/s, the disk of a
/// 1 kHz controller, gain bound 400) run on the full gimbal near its design point (theta = 20
/// deg, still base, no command, no friction or cable, ideal sensors) with a sinusoidal torque
/// injected at the motors. The measured L2 gain from the design model's disturbance (the residual
/// w the run itself measures, which holds the injected torque and every model error) to the errors
/// z = [e_y, e_z], `sqrt((ISE_y + ISE_z) / int w'w)`, stays below the certified gamma at every
/// frequency; at the frozen loop's peak frequency it comes within a factor 2 of it (the bound is
/// not vacuous). The frozen design-model loop's frequency sweep stays below gamma too.
#[test]
fn measured_l2_gain_on_the_nonlinear_plant_stays_below_gamma() {
    use gimbal::control::{Channel, CommandProfile, Hardware, ScheduledStateFeedback};
    use gimbal::model::{Effects, JointState};
    use gimbal::sim::{BaseMotion, Signal, Sine, Timing, TorqueProfile, paper_experiment, run_experiment};
    use gimbal::synthesis::FtbDesign;
    use nalgebra::{Complex, DMatrix};

    let s = min_gamma_setup();
    let d = design(&s).unwrap();
    let gamma = d.certificate.gamma.unwrap();
    // The frozen loop at the first vertex: sigma_max(C (jw I - A - B K)^-1 G), 0.1-1000 rad/s.
    let cl = ClosedLoop::of(&d);
    let acl = cl.a[0] + cl.b[0] * cl.k[0];
    let n = 4;
    let mut peak = (0.0, 0.0);
    for k in 0..400 {
        let w = 0.1 * 10f64.powf(k as f64 * 4.0 / 400.0);
        let m = DMatrix::<Complex<f64>>::from_fn(n, n, |i, j| {
            Complex::new(-acl[(i, j)], if i == j { w } else { 0.0 })
        });
        let inv = m.try_inverse().unwrap();
        let h = DMatrix::<Complex<f64>>::from_fn(2, 2, |r, c| {
            (0..n).map(|q| inv[([1, 3][r], q)] * Complex::new(cl.g[0][(q, c)], 0.0)).sum()
        });
        let sv = h.svd(false, false).singular_values.max();
        if sv > peak.0 {
            peak = (sv, w);
        }
    }
    assert!(peak.0 < gamma, "frozen H-infinity norm {} >= gamma {gamma}", peak.0);
    let ftb = FtbDesign::from_design(&d).unwrap();
    let controller = ScheduledStateFeedback::from_design("ftb-min-gamma", &ftb).unwrap();
    let f_peak = peak.1 / (2.0 * std::f64::consts::PI);
    let mut worst: f64 = 0.0;
    for (f_hz, elevation) in [(f_peak, true), (f_peak, false), (0.2, true), (5.0 * f_peak, false)] {
        let mut e = paper_experiment(Channel::Pitch);
        e.command = CommandProfile::zero();
        e.scenario.base = BaseMotion::still();
        e.scenario.gimbal.effects = Effects::NONE;
        e.scenario.initial = JointState::new(0.0, 20f64.to_radians(), 0.0, 0.0);
        e.scenario.timing = Timing::new(3.0, 1e-4, 100).unwrap();
        e.hardware = Hardware::ideal();
        let sine = Signal::sines(vec![Sine { amplitude: 0.05, frequency_hz: f_hz, phase: 0.0 }]);
        e.scenario.torque = if elevation {
            TorqueProfile { elevation: sine, azimuth: Signal::zero() }
        } else {
            TorqueProfile { elevation: Signal::zero(), azimuth: sine }
        };
        e.certificate = Some(ftb.clone());
        let m = run_experiment(&e, &controller).unwrap().metrics;
        let w = m.ftb.as_ref().unwrap().w_energy.residual;
        let gain = ((m.pitch.ise + m.yaw.ise) / w).sqrt();
        eprintln!(
            "{f_hz:.3} Hz {}: measured L2 gain {gain:.5} (gamma {gamma:.5}, frozen peak {:.5} at {:.2} rad/s)",
            if elevation { "elevation" } else { "azimuth" },
            peak.0,
            peak.1
        );
        assert!(gain < gamma, "{f_hz} Hz: measured L2 gain {gain} >= certified gamma {gamma}");
        worst = worst.max(gain);
    }
    assert!(worst > 0.5 * peak.0, "the measured gain {worst} is far below the frozen peak {}", peak.0);
}
