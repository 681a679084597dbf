//! The paper's sec. 4 experiments, reproduced with the full nonlinear model, and its claims checked
//! as claims. Every assertion states what this reproduction shows (see docs/experiments.md for the
//! numbers and the reasons); none of the settings was tuned to make a claim hold.

use gimbal::control::{Channel, Controller, Pi, ScheduledStateFeedback, Scheduling};
use gimbal::metrics::Metrics;
use gimbal::sim::{ClosedLoopRun, Experiment, paper_experiment, run_experiment};
use std::collections::HashMap;
use std::sync::OnceLock;

const CONTROLLERS: [&str; 3] = ["pi", "pi-matched", "ftb"];

fn controller(name: &str) -> Box<dyn Controller> {
    let ftb = ScheduledStateFeedback::paper_eq48(Scheduling::Exact);
    match name {
        "pi" => Box::new(Pi::paper()),
        "pi-matched" => Box::new(Pi::matched_to(&ftb).unwrap()),
        "ftb" => Box::new(ftb),
        _ => unreachable!(),
    }
}

/// The paper's experiment, or the same without Coulomb friction (the investigation of why the
/// magnitudes differ from the paper's).
fn experiment(channel: Channel, coulomb: bool) -> Experiment {
    let mut e = paper_experiment(channel);
    e.scenario.gimbal.effects.coulomb = coulomb;
    e
}

type Key = (Channel, bool, &'static str);

/// All runs, computed once per test binary (in parallel, two at a time).
fn runs() -> &'static HashMap<Key, ClosedLoopRun> {
    static RUNS: OnceLock<HashMap<Key, ClosedLoopRun>> = OnceLock::new();
    RUNS.get_or_init(|| {
        let mut keys = Vec::new();
        for ch in [Channel::Pitch, Channel::Yaw] {
            for coulomb in [true, false] {
                for c in CONTROLLERS {
                    keys.push((ch, coulomb, c));
                }
            }
        }
        let (a, b) = keys.split_at(keys.len() / 2);
        let work = |ks: &[Key]| -> Vec<(Key, ClosedLoopRun)> {
            ks.iter()
                .map(|&k| {
                    let r = run_experiment(&experiment(k.0, k.1), controller(k.2).as_ref())
                        .unwrap_or_else(|e| panic!("{k:?}: {e}"));
                    (k, r)
                })
                .collect()
        };
        let (ra, rb) = std::thread::scope(|s| {
            let h = s.spawn(|| work(a));
            let rb = work(b);
            (h.join().unwrap(), rb)
        });
        ra.into_iter().chain(rb).collect()
    })
}

fn m(ch: Channel, coulomb: bool, c: &'static str) -> &'static Metrics {
    &runs()[&(ch, coulomb, c)].metrics
}

fn deg(v: f64) -> f64 {
    v.to_radians()
}

/// Integral of |cmd| over the run: 60 deg of commanded travel.
const COMMAND_TRAVEL: f64 = 60.0 * std::f64::consts::PI / 180.0;

#[test]
fn both_controllers_are_stable_and_track() {
    for ch in [Channel::Pitch, Channel::Yaw] {
        for c in CONTROLLERS {
            let mm = m(ch, true, c);
            let (tr, co) = (mm.tracking().unwrap(), mm.coupling().unwrap());
            // bounded: errors stay below the 6 deg/s command and the torques below 2 N m
            assert!(tr.max_abs < deg(3.5) && co.max_abs < deg(3.5), "{ch:?} {c}: {tr:?} {co:?}");
            assert!(mm.peak_torque.iter().all(|&u| u < 2.0), "{ch:?} {c}: {:?}", mm.peak_torque);
            // tracking: the mean error is a fraction of the mean command (PIs below 10 %, the FTB
            // design, which has practically no integral action, below 25 %: see the next test)
            let bound = if c == "ftb" { 0.25 } else { 0.10 };
            assert!(tr.iae < bound * COMMAND_TRAVEL, "{ch:?} {c}: IAE {} vs travel {COMMAND_TRAVEL}", tr.iae);
        }
    }
}

/// Why the FTB design tracks worst in IAE: its integral gains (0.04 and 0.1 N m/rad) are
/// negligible, so while the command holds a constant rate the 0.75 N m of Coulomb friction leaves a
/// steady error of T_c / |K_rate| (K_rate = -48.6 pitch, -83.9 yaw at the nominal point).
#[test]
fn ftb_steady_error_is_coulomb_over_rate_gain() {
    let k = ScheduledStateFeedback::paper_eq48(Scheduling::Exact).nominal_gain();
    for (ch, krate, col) in [(Channel::Pitch, k[(0, 1)], "e_y"), (Channel::Yaw, k[(1, 3)], "e_z")] {
        let r = &runs()[&(ch, true, "ftb")];
        let t = r.trajectory.column("t").unwrap();
        let e = r.trajectory.column(col).unwrap();
        // the hold at +6 deg/s, after the ramp's transient: t in [2, 5] s
        let held: Vec<f64> =
            t.iter().zip(e).filter(|(t, _)| (2.0..=5.0).contains(*t)).map(|(_, e)| *e).collect();
        let mean = held.iter().sum::<f64>() / held.len() as f64;
        let predicted = 0.75 / krate.abs();
        assert!((mean / predicted - 1.0).abs() < 0.3, "{ch:?}: mean hold error {mean} vs T_c/K {predicted}");
    }
}

#[test]
fn ftb_state_stays_within_c2() {
    for ch in [Channel::Pitch, Channel::Yaw] {
        for coulomb in [true, false] {
            let f = m(ch, coulomb, "ftb").ftb.unwrap();
            assert!(f.x0_rx0 <= f.c1_sq);
            assert!(f.state_within_c2(), "{ch:?}: max x'Rx {} vs {}", f.max_xrx, f.c2_sq);
            // by a margin of more than six orders of magnitude: c2 = 165 says little about errors of
            // a few hundredths of a rad/s
            assert!(f.max_xrx < 1e-6 * f.c2_sq, "{ch:?}: {}", f.max_xrx);
        }
    }
}

/// With the Table-1 Coulomb friction the disturbance the design model lumps into w is an order of
/// magnitude over the budget d^2 = 1, so the FTB certificate says nothing about these runs; without
/// it the budget holds.
#[test]
fn coulomb_friction_breaks_the_certificate_budget() {
    for ch in [Channel::Pitch, Channel::Yaw] {
        let f = m(ch, true, "ftb").ftb.unwrap();
        let w = f.w_energy;
        assert!(w.coulomb > 0.75 * 0.75 * 13.0, "{ch:?}: Coulomb energy {}", w.coulomb);
        assert!(w.physical > 10.0 * w.d2 && w.residual > 10.0 * w.d2, "{ch:?}: {w:?}");
        assert!(!f.hypotheses_hold());
        let f = m(ch, false, "ftb").ftb.unwrap();
        assert!(f.hypotheses_hold(), "{ch:?} without Coulomb: {:?}", f.w_energy);
    }
}

/// Table 3 / sec. 4: "FTB controller have a stronger coupling inhibition ability" than the PI. The
/// reproduction agrees on both channels, with and without Coulomb friction.
#[test]
fn paper_claim_ftb_reduces_coupling_relative_to_pi() {
    for ch in [Channel::Pitch, Channel::Yaw] {
        for coulomb in [true, false] {
            let (pi, ftb) =
                (m(ch, coulomb, "pi").coupling().unwrap(), m(ch, coulomb, "ftb").coupling().unwrap());
            assert!(ftb.iae < 0.8 * pi.iae, "{ch:?} coulomb={coulomb}: IAE {} vs {}", ftb.iae, pi.iae);
            assert!(ftb.ise < pi.ise && ftb.max_abs < pi.max_abs, "{ch:?} coulomb={coulomb}");
        }
    }
}

/// ... but the reduction is the FTB gains' higher bandwidth, not the FTB design: a PI with the same
/// proportional gains (pi-matched) has less coupling error still, on both channels.
#[test]
fn matched_pi_couples_less_than_ftb() {
    for ch in [Channel::Pitch, Channel::Yaw] {
        for coulomb in [true, false] {
            let (pm, ftb) =
                (m(ch, coulomb, "pi-matched").coupling().unwrap(), m(ch, coulomb, "ftb").coupling().unwrap());
            assert!(pm.iae < ftb.iae, "{ch:?} coulomb={coulomb}: IAE {} vs {}", pm.iae, ftb.iae);
            assert!(pm.ise < ftb.ise, "{ch:?} coulomb={coulomb}");
        }
    }
}

/// Table 2 claims the FTB tracking error is smaller than the PI's on both channels. With the
/// Table-1 Coulomb friction the reproduction shows the opposite in IAE and ISE on the pitch channel
/// (the FTB's steady error, see above), while the FTB's peak error is smaller.
#[test]
fn paper_claim_ftb_tracks_better_fails_with_coulomb_friction() {
    let (pi, ftb) = (
        m(Channel::Pitch, true, "pi").tracking().unwrap(),
        m(Channel::Pitch, true, "ftb").tracking().unwrap(),
    );
    assert!(ftb.iae > 2.0 * pi.iae && ftb.ise > pi.ise, "pitch: FTB {ftb:?} PI {pi:?}");
    assert!(ftb.max_abs < pi.max_abs);
    let (pi, ftb) =
        (m(Channel::Yaw, true, "pi").tracking().unwrap(), m(Channel::Yaw, true, "ftb").tracking().unwrap());
    assert!(ftb.iae > pi.iae, "yaw: FTB {ftb:?} PI {pi:?}");
    assert!(ftb.max_abs < pi.max_abs);
}

/// Without Coulomb friction the reproduction lands near the paper's numbers: the six maxima quoted
/// in sec. 4 (0.2, 0.8, 0.3, 0.14, 0.14, 0.06 deg/s, read with 0.2 for both pitch tracking maxima)
/// within a factor of 2.5, and the FTB's Table-2 IAE within a factor of 2. With Coulomb friction
/// every one is several times larger. This is the evidence that the paper's simulation did not
/// apply 0.75 N m of Coulomb friction.
#[test]
fn without_coulomb_friction_the_magnitudes_match_the_paper() {
    let quoted = [
        (Channel::Pitch, "pi", true, 0.2),
        (Channel::Pitch, "ftb", true, 0.2),
        (Channel::Pitch, "pi", false, 0.8),
        (Channel::Pitch, "ftb", false, 0.2),
        (Channel::Yaw, "pi", true, 0.3),
        (Channel::Yaw, "ftb", true, 0.14),
        (Channel::Yaw, "pi", false, 0.14),
        (Channel::Yaw, "ftb", false, 0.06),
    ];
    for (ch, c, tracking, paper) in quoted {
        let pick = |mm: &Metrics| {
            if tracking { mm.tracking().unwrap().max_abs } else { mm.coupling().unwrap().max_abs }
        };
        let ours = pick(m(ch, false, c)).to_degrees();
        assert!(
            (0.4..=2.5).contains(&(ours / paper)),
            "{ch:?} {c} tracking={tracking}: {ours} vs {paper} deg/s"
        );
        let with_coulomb = pick(m(ch, true, c)).to_degrees();
        assert!(
            with_coulomb > 2.5 * paper,
            "{ch:?} {c} tracking={tracking}: {with_coulomb} deg/s with Coulomb"
        );
    }
    for (ch, paper_iae) in [(Channel::Pitch, 0.01417), (Channel::Yaw, 0.01086)] {
        let ours = m(ch, false, "ftb").tracking().unwrap().iae;
        assert!((0.5..=2.0).contains(&(ours / paper_iae)), "{ch:?}: FTB IAE {ours} vs {paper_iae}");
    }
}

/// The printed weights (eqs 49-52) and the exact ones give practically the same run here: the base
/// rates keep the scheduling point near the centre of the 0.5 rad/s box, where both are about 1/4.
#[test]
fn paper_weights_change_little_in_the_paper_experiment() {
    let e = experiment(Channel::Pitch, true);
    let pw = ScheduledStateFeedback::paper_eq48(Scheduling::Paper);
    let r = run_experiment(&e, &pw).unwrap();
    let exact = m(Channel::Pitch, true, "ftb");
    assert_eq!(r.metrics.schedule_clamped, 0);
    assert_eq!(exact.schedule_clamped, 0);
    for (a, b) in [(r.metrics.pitch, exact.pitch), (r.metrics.yaw, exact.yaw)] {
        assert!((a.iae / b.iae - 1.0).abs() < 0.02, "{a:?} vs {b:?}");
    }
}
