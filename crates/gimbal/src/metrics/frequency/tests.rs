use super::*;
use crate::control::{Gain, Hardware, Pi, ScheduledStateFeedback, Scheduling};
use crate::lpv::{LpvForm, SchedulingBox};
use crate::model::{Effects, GimbalParams, Inertia, Joint};
use crate::sim::{Signal, Sine, Timing, paper_experiment, run_experiment};
use std::f64::consts::PI;

/// A gimbal whose two rate axes at theta = 0 are `1 / (J s + K)` with the given J (kg m^2) and
/// viscous K (N m s/rad): J_eyy for pitch, Jbar_az = J_azz + J_ezz for yaw.
fn gimbal(j: [f64; 2], k: [f64; 2]) -> GimbalParams {
    GimbalParams {
        name: "second-order".into(),
        inner: Inertia { xx: 0.01, yy: j[0], zz: 0.01 },
        outer: Inertia { xx: 0.02, yy: 0.02, zz: j[1] - 0.01 },
        elevation: Joint { viscous: k[0], coulomb: 0.0, cable: 0.0 },
        azimuth: Joint { viscous: k[1], coulomb: 0.0, cable: 0.0 },
    }
}

fn one_vertex_design(params: &GimbalParams, k: Gain) -> ScheduledStateFeedback {
    let poly = LpvModel::new(params.clone(), LpvForm::Derived)
        .polytope(&SchedulingBox::fixed_theta(0.0, 0.0, 0.0))
        .unwrap();
    ScheduledStateFeedback::new("int", vec![k], poly, Scheduling::Exact).unwrap()
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

/// Integral-only state feedback on `1/(J s + K)` gives the textbook loop
/// `L = wn^2 / (s (s + 2 zeta wn))`, `wn^2 = ki / J`, `2 zeta wn = K / J`, whose crossover, phase
/// margin, bandwidth and sensitivity have closed forms.
#[test]
fn second_order_loop_matches_closed_forms() {
    let (zeta, wn) = (0.4_f64, 2.0 * PI * 5.0);
    let (jp, jy) = (0.325, 0.8);
    let params = gimbal([jp, jy], [2.0 * zeta * wn * jp, 2.0 * zeta * wn * jy]);
    let k = Gain::new(-jp * wn * wn, 0.0, 0.0, 0.0, 0.0, 0.0, -jy * wn * wn, 0.0);
    let design = one_vertex_design(&params, k);
    let model = LpvModel::new(params, LpvForm::Derived);
    let opts = Options::default();
    let lp = LinearLoop::at_point(
        &model,
        &design,
        &SchedulingPoint::new(0.0, 0.0, 0.0),
        Sampling::Continuous,
        &opts,
    )
    .unwrap();
    let dist = [1.0, 3.0, 20.0];
    let an = lp.analyse(&dist, &opts).unwrap();
    assert!(an.stable);
    let z2 = zeta * zeta;
    let wc = wn * ((1.0 + 4.0 * z2 * z2).sqrt() - 2.0 * z2).sqrt();
    let pm = (2.0 * zeta * wn / wc).atan().to_degrees();
    let wb = wn * (1.0 - 2.0 * z2 + (4.0 * z2 * z2 - 4.0 * z2 + 2.0).sqrt()).sqrt();
    for ax in &an.axes {
        assert!(close(ax.crossover_hz.unwrap(), wc / (2.0 * PI), 1e-9), "{ax:?}");
        assert!(close(ax.phase_margin_deg.unwrap(), pm, 1e-9), "{ax:?}");
        assert!(close(ax.bandwidth_hz.unwrap(), wb / (2.0 * PI), 1e-9), "{ax:?}");
        assert_eq!(ax.gain_margin_db, None, "the phase of a type-1 second-order loop stays above -180 deg");
        for s in &ax.sensitivity {
            let jw = C64::new(0.0, 2.0 * PI * s.frequency_hz);
            let sens = jw * (jw + 2.0 * zeta * wn) / (jw * jw + jw * 2.0 * zeta * wn + wn * wn);
            assert!((s.sensitivity_db - db(sens.norm())).abs() < 1e-9, "{s:?}");
        }
        // peak sensitivity of the second-order loop, on the grid (so slightly below the true peak)
        assert!(ax.peak_sensitivity_db > 0.0 && ax.peak_sensitivity_db < 6.0);
    }
}

/// A PI whose zero cancels the plant's pole, `kp (s + K/J) / s * 1/(J s + K) = kp / (J s)`: a pure
/// integrator, crossover kp / J, phase margin 90 deg, bandwidth kp / J.
#[test]
fn pi_cancelling_the_friction_pole_is_an_integrator_loop() {
    let params = gimbal([0.325, 0.8], [0.56, 0.56]);
    let model = LpvModel::new(params, LpvForm::Derived);
    let pi = Pi::new("pi", [18.0, 30.0], [0.56 / 0.325, 0.56 / 0.8]).unwrap();
    let opts = Options::default();
    let lp =
        LinearLoop::at_point(&model, &pi, &SchedulingPoint::new(0.0, 0.0, 0.0), Sampling::Continuous, &opts)
            .unwrap();
    let an = lp.analyse(&[], &opts).unwrap();
    for (ax, wc) in an.axes.iter().zip([18.0 / 0.325, 30.0 / 0.8]) {
        assert!(close(ax.crossover_hz.unwrap(), wc / (2.0 * PI), 1e-9), "{ax:?}");
        assert!((ax.phase_margin_deg.unwrap() - 90.0).abs() < 1e-7, "{ax:?}");
        assert!(close(ax.bandwidth_hz.unwrap(), wc / (2.0 * PI), 1e-9), "{ax:?}");
        // the Bode phase is -90 deg throughout
        assert!(ax.bode.phase_deg.iter().all(|p| (p + 90.0).abs() < 1e-6));
    }
}

/// Sampled P control of `1/(J s + K)`: the ZOH plant is `b / (z - a)` with `a = exp(-K Ts / J)`,
/// `b = (1 - a) / K`; the loop is stable iff `kp b < 1 + a` and its gain margin is
/// `20 log10((1 + a) / (kp b))` at the Nyquist frequency. A one-sample delay adds exactly
/// `360 f Ts` deg of phase lag.
#[test]
fn sampled_loop_matches_the_zoh_discretisation() {
    let (j, kf, ts) = (0.325, 0.56, 1e-3);
    let params = gimbal([j, 0.8], [kf, kf]);
    let model = LpvModel::new(params, LpvForm::Derived);
    let a = (-kf * ts / j).exp();
    let b = (1.0 - a) / kf;
    let kp_limit = (1.0 + a) / b;
    let pt = SchedulingPoint::new(0.0, 0.0, 0.0);
    let sampling = Sampling::Sampled { rate_hz: 1.0 / ts };
    let opts = Options { f_max_hz: 1e6, points_per_decade: 200, ..Options::default() };
    for (kp, stable) in [(0.9 * kp_limit, true), (1.1 * kp_limit, false)] {
        let pi = Pi::new("p", [kp, kp], [0.0, 0.0]).unwrap();
        let lp = LinearLoop::at_point(&model, &pi, &pt, sampling, &opts).unwrap();
        assert_eq!(lp.is_stable(), stable, "kp = {kp}");
        // |L| near Nyquist approaches kp b / (1 + a)
        let r = lp.response(0.5 / ts).unwrap()[0];
        assert!(close(r.l.norm(), kp * b / (1.0 + a), 1e-9), "{}", r.l.norm());
        let gm = lp.analyse(&[], &opts).unwrap().axes[0].gain_margin_db.unwrap();
        assert!((gm - db((1.0 + a) / (kp * b))).abs() < 1e-9, "{gm}");
    }
    // one-sample delay on a PI loop: same crossover, phase margin less by 360 fc Ts
    let pi = Pi::new("pi", [18.0, 18.0], [25.0, 25.0]).unwrap();
    let l0 = LinearLoop::at_point(&model, &pi, &pt, sampling, &opts).unwrap();
    let l1 = LinearLoop::at_point(&model, &pi, &pt, sampling, &Options { delay_samples: 1, ..opts }).unwrap();
    let (a0, a1) = (l0.analyse(&[], &opts).unwrap(), l1.analyse(&[], &opts).unwrap());
    let (x0, x1) = (&a0.axes[0], &a1.axes[0]);
    let fc = x0.crossover_hz.unwrap();
    assert!(close(x1.crossover_hz.unwrap(), fc, 1e-9));
    let lag = 360.0 * fc * ts;
    assert!((x0.phase_margin_deg.unwrap() - x1.phase_margin_deg.unwrap() - lag).abs() < 1e-6);
    assert!(a1.delay_samples == 1 && a1.sample_rate_hz == Some(1.0 / ts));
    // at low frequency the sampled loop approaches the continuous one
    let lc = LinearLoop::at_point(&model, &pi, &pt, Sampling::Continuous, &opts).unwrap();
    let (rc, rs) = (lc.response(1.0).unwrap()[0].l, l0.response(1.0).unwrap()[0].l);
    assert!((rc - rs).norm() / rc.norm() < 2e-2, "{rc} vs {rs}");
    // and ZOH + sampling cost phase: a finite gain margin where the continuous loop has none
    assert!(x0.gain_margin_db.is_some() && lc.analyse(&[], &opts).unwrap().axes[0].gain_margin_db.is_none());
    assert!(x0.phase_margin_deg.unwrap() < lc.analyse(&[], &opts).unwrap().axes[0].phase_margin_deg.unwrap());
}

/// Amplitude and phase of the component at `f` (Hz) of `y(t)` over the given samples (least
/// squares on a constant, sin and cos): `y ~ c + re sin + im cos`, returned as `re + j im` so that
/// a sine input of unit amplitude gives the complex gain.
fn fundamental(t: &[f64], y: &[f64], f: f64) -> C64 {
    let w = 2.0 * PI * f;
    let mut ata = nalgebra::Matrix3::<f64>::zeros();
    let mut atb = nalgebra::Vector3::<f64>::zeros();
    for (&ti, &yi) in t.iter().zip(y) {
        let r = nalgebra::Vector3::new(1.0, (w * ti).sin(), (w * ti).cos());
        ata += r * r.transpose();
        atb += r * yi;
    }
    let c = ata.lu().solve(&atb).unwrap();
    C64::new(c[1], c[2])
}

/// The sine-sweep check: the nonlinear plant (Table 1's gimbal, viscous friction only: no Coulomb,
/// no cable) on a base oscillating at small amplitude, closed by the paper's PI and by the eq-48
/// gains. The base pitch rate q drags the elevation joint with `K_ef q` and the base yaw rate r
/// the azimuth joint with `K_af r` (the derived model's w); the LOS rate's fundamental must
/// match `K_f [(I - P K)^-1 P]_ii` of the analysis, and the closed loop must attenuate the base
/// motion by |S| relative to the open plant `P_ii`.
#[test]
fn sine_sweep_of_the_nonlinear_plant_matches_the_loop() {
    let params = GimbalParams::paper();
    let model = LpvModel::new(params.clone(), LpvForm::Derived);
    let pi = Pi::paper();
    let eq48 = ScheduledStateFeedback::paper_eq48(Scheduling::Exact);
    let opts = Options::default();
    let pt = SchedulingPoint::new(0.0, 0.0, 0.0);
    let amp = 1e-3; // rad/s of base rate
    for (ctl, name) in [(&pi as &dyn Controller, "pi"), (&eq48, "eq48")] {
        let lp = LinearLoop::at_point(&model, ctl, &pt, Sampling::Continuous, &opts).unwrap();
        for ch in [Channel::Pitch, Channel::Yaw] {
            for f in [0.5, 3.0, 12.0, 40.0] {
                let mut x = paper_experiment(ch);
                x.command = crate::control::CommandProfile::zero();
                x.hardware = Hardware::ideal();
                x.certificate = None;
                x.scenario.gimbal.effects = Effects { viscous: true, ..Effects::NONE };
                x.scenario.timing = Timing::new(3.0, 1e-4, 1).unwrap();
                let sig = Signal::sines(vec![Sine { amplitude: amp, frequency_hz: f, phase: 0.0 }]);
                x.scenario.base = crate::sim::BaseMotion::still();
                let (i, kf) = match ch {
                    Channel::Pitch => {
                        x.scenario.base.q = sig;
                        (0, params.elevation.viscous)
                    }
                    Channel::Yaw => {
                        x.scenario.base.r = sig;
                        (1, params.azimuth.viscous)
                    }
                };
                let run = run_experiment(&x, ctl).unwrap();
                let tr = &run.trajectory;
                let t = tr.column("t").unwrap();
                let y = tr.column(if i == 0 { "w_ey" } else { "w_ez" }).unwrap();
                // the last 2 s: transients (slowest closed-loop pole about -11 1/s) are gone
                let from = t.iter().position(|&ti| ti >= 1.0).unwrap();
                let measured = fundamental(&t[from..], &y[from..], f) / amp;
                let predicted = lp.disturbance_response(f).unwrap()[(i, i)] * kf;
                let err = (measured - predicted).norm() / predicted.norm();
                assert!(
                    err < 5e-3,
                    "{name} {ch:?} {f} Hz: measured {measured}, predicted {predicted} ({err:.2e})"
                );
                // against the open plant: the ratio is the sensitivity
                let open = lp.plant.eval(C64::new(0.0, 2.0 * PI * f)).unwrap()[(i, i)] * kf;
                let s = lp.response(f).unwrap()[i].s;
                let ratio = measured / open;
                assert!(
                    (ratio - s).norm() / s.norm() < 5e-3,
                    "{name} {ch:?} {f} Hz: |y/y_open| {ratio} vs S {s}"
                );
            }
        }
    }
}

/// The state feedback design's margins are in range and the PI matched to it crosses over near
/// the same frequency (the rule of `Pi::matched`).
#[test]
fn matched_pi_crosses_over_near_the_design() {
    let model = LpvModel::new(GimbalParams::paper(), LpvForm::Derived);
    let eq48 = ScheduledStateFeedback::paper_eq48(Scheduling::Exact);
    let matched = Pi::matched_to(&eq48).unwrap();
    let opts = Options::default();
    let pt = SchedulingPoint::new(0.0, 0.0, 0.0);
    let a = LinearLoop::at_point(&model, &eq48, &pt, Sampling::Continuous, &opts)
        .unwrap()
        .analyse(&[3.0], &opts)
        .unwrap();
    let b = LinearLoop::at_point(&model, &matched, &pt, Sampling::Continuous, &opts)
        .unwrap()
        .analyse(&[3.0], &opts)
        .unwrap();
    assert!(a.stable && b.stable);
    for (x, y) in a.axes.iter().zip(&b.axes) {
        let (fx, fy) = (x.crossover_hz.unwrap(), y.crossover_hz.unwrap());
        assert!((fx / fy - 1.0).abs() < 0.1, "{fx} vs {fy}");
        assert!(x.sensitivity[0].sensitivity_db < 0.0);
    }
}
