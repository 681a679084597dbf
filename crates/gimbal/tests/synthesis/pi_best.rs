//! `pi-best` (the PI tuner, `gimbal::tune`) against a brute-force `kp x z` grid per axis on a
//! small case: the paper's two experiments cut to 3 s, under the same rule (1 kHz, one sample of
//! delay, PM >= 45 deg, GM >= 6 dB, 2 N m).

use gimbal::control::{Channel, Pi};
use gimbal::lpv::{LpvForm, LpvModel, SchedulingPoint};
use gimbal::metrics::frequency::rule;
use gimbal::model::GimbalParams;
use gimbal::sim::{Timing, paper_experiment, run_experiment};
use gimbal::synthesis::loop_spec::LoopSpec;
use gimbal::tune::{as_run, tune_pi};
use rayon::prelude::*;

#[test]
fn pi_best_is_within_5_percent_of_a_dense_grid_per_axis() {
    let spec = LoopSpec::default();
    let model = LpvModel::new(GimbalParams::paper(), LpvForm::Derived);
    let points = [SchedulingPoint::new(0.0, 0.0, 20f64.to_radians())];
    let exps: Vec<_> = [Channel::Pitch, Channel::Yaw]
        .map(|c| {
            let mut e = paper_experiment(c);
            e.scenario.timing = Timing::new(3.0, 5e-4, 2).unwrap();
            e
        })
        .to_vec();
    let best = tune_pi(&model, &points, &exps, &spec).unwrap();
    // the rule holds on the final pair
    for a in &best.analyses {
        assert!(rule::meets(a, &spec), "{a:?}");
    }
    assert!(best.trial.peak_torque.iter().zip(spec.torque_max_nm).all(|(p, m)| *p <= m));
    let runs = as_run(&exps, &spec);
    // each axis on a grid of 28 gains x 20 zeros, the other axis at its tuned gains
    for axis in 0..2 {
        let kps: Vec<f64> = (0..28).map(|k| 10.0 * 200f64.powf(k as f64 / 27.0)).collect();
        let zs: Vec<f64> = (0..20).map(|k| 5.0 * 80f64.powf(k as f64 / 19.0)).collect();
        let pairs: Vec<(f64, f64)> = kps.iter().flat_map(|&k| zs.iter().map(move |&z| (k, z))).collect();
        let costs: Vec<f64> = pairs
            .par_iter()
            .map(|&(k, z)| {
                let (mut kp, mut zero) = (best.kp, best.zero);
                kp[axis] = k;
                zero[axis] = z;
                let pi = Pi::new("grid", kp, zero).unwrap();
                let ok = points.iter().all(|p| {
                    rule::analyse(&model, &pi, p, &spec)
                        .is_ok_and(|a| rule::axis_violation(&a, axis, &spec).is_none())
                });
                if !ok {
                    return f64::INFINITY;
                }
                let mut iae = 0.0;
                for e in &runs {
                    let Ok(r) = run_experiment(e, &pi) else { return f64::INFINITY };
                    if r.metrics.peak_torque[axis] > spec.torque_max_nm[axis] {
                        return f64::INFINITY;
                    }
                    iae += [r.metrics.pitch.iae, r.metrics.yaw.iae][axis];
                }
                iae
            })
            .collect();
        let (i, grid_best) =
            costs.iter().enumerate().fold((0, f64::INFINITY), |a, (i, &c)| if c < a.1 { (i, c) } else { a });
        assert!(grid_best.is_finite(), "axis {axis}: no grid point meets the rule");
        let tuned = best.trial.iae[axis];
        assert!(
            tuned <= 1.05 * grid_best,
            "axis {axis}: pi-best {tuned} (kp {}, z {}) vs grid {grid_best} at (kp, z) = {:?}",
            best.kp[axis],
            best.zero[axis],
            pairs[i]
        );
        eprintln!(
            "axis {axis}: pi-best {tuned:.6} (kp {:.2}, z {:.2}) vs grid {grid_best:.6} at {:?}: {}",
            best.kp[axis],
            best.zero[axis],
            pairs[i],
            best.summary()
        );
    }
}

/// The full paper experiments (what `gimbal reproduce` runs), margins at the four vertices of the
/// paper's design box: the frontier PI of the project's notes (kp about 120 / 310 N m s/rad, zero
/// 80-90 rad/s, crossover near 60 Hz), the rule met at every vertex, the sampled loop certified.
/// Prints the gains, the four cells and the search's cost.
/// `cargo test --release -p gimbal --test synthesis pi_best_on_the_paper_experiments -- --ignored --nocapture`
#[test]
#[ignore]
fn pi_best_on_the_paper_experiments() {
    let spec = LoopSpec::default();
    let model = LpvModel::new(GimbalParams::paper(), LpvForm::Derived);
    let th = 20f64.to_radians();
    let points: Vec<SchedulingPoint> = [(-0.5, -0.5), (0.5, -0.5), (-0.5, 0.5), (0.5, 0.5)]
        .map(|(a, b)| SchedulingPoint::new(a, b, th))
        .to_vec();
    let exps = vec![paper_experiment(Channel::Pitch), paper_experiment(Channel::Yaw)];
    let best = tune_pi(&model, &points, &exps, &spec).unwrap();
    eprintln!("{}", best.summary());
    eprintln!("trial {:?}", best.trial);
    eprintln!("certificate rho {} decay {:?}", best.certificate.rho, best.certificate.decay_rate);
    for a in &best.analyses {
        for ax in &a.axes {
            eprintln!(
                "  {:?}: fc {:?} Hz PM {:?} GM {:?}",
                ax.axis, ax.crossover_hz, ax.phase_margin_deg, ax.gain_margin_db
            );
        }
    }
    for a in &best.analyses {
        assert!(rule::meets(a, &spec));
        for ax in &a.axes {
            assert!((40.0..75.0).contains(&ax.crossover_hz.unwrap()), "{ax:?}");
        }
    }
    assert!((100.0..140.0).contains(&best.kp[0]) && (260.0..340.0).contains(&best.kp[1]), "{:?}", best.kp);
    assert!(best.zero.iter().all(|z| (60.0..120.0).contains(z)), "{:?}", best.zero);
    assert!(best.certificate.certified && best.certificate.rho < 1.0);
    let runs = as_run(&exps, &spec);
    let pi = best.pi("pi-best").unwrap();
    for e in &runs {
        let m = run_experiment(e, &pi).unwrap().metrics;
        eprintln!("{}: pitch {} yaw {} peak {:?}", e.scenario.name, m.pitch.iae, m.yaw.iae, m.peak_torque);
    }
}
