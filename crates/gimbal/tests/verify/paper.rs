//! Verification of the paper-setting design finds no violation in the runs the theory covers,
//! and flags deliberately broken designs (gains scaled down by 100, a c2 claimed below the
//! certified one). Short runs keep the suite quick; the 1,000-run check is `#[ignore]`d:
//! `cargo test --release -p gimbal --test verify_paper -- --ignored`.

use super::scratch;
use gimbal::config::design::DesignSetup;
use gimbal::shard::Shard;
use gimbal::synthesis::FtbDesign;
use gimbal::verify::grid::{GridSettings, fixed_conditions};

use gimbal::verify::{McSettings, Summary, VerifySettings, run_verify};

fn paper_target() -> FtbDesign {
    let design = gimbal::synthesis::design(&DesignSetup::paper()).expect("the paper setting is feasible");
    FtbDesign::from_design(&design).unwrap()
}

fn verify(t: &FtbDesign, runs: usize, dt: f64, name: &str) -> Summary {
    let dir = scratch(name);
    let s = VerifySettings {
        mc: McSettings { runs, seed: 2024, dt, ..McSettings::default() },
        grid: GridSettings { per_side: 21, theta_points: 1 },
    };
    let out = run_verify(t, &s, Shard::WHOLE, &dir, None).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    out.summary.unwrap()
}

#[test]
fn paper_design_passes() {
    let t = paper_target();
    let s = verify(&t, 10, 5e-4, "pass");
    assert_eq!(s.verdict, "pass", "{:?}", s.reasons);
    assert_eq!(s.grid_lmi_failures, 0);
    assert_eq!(s.grid_hurwitz_failures, 0);
    assert_eq!(s.covered_runs, 10);
    assert_eq!(s.violations_covered + s.violations_uncovered, 0);
    // Far inside the bound: the state never leaves a small neighbourhood of the c1 ellipsoid.
    assert!(s.ratio_all.max < 1e-3, "{:?}", s.ratio_all);
    assert!(s.max_state_norm >= 1.0 - 1e-9 && s.max_state_norm < 2.0, "{}", s.max_state_norm);
}

#[test]
fn gains_scaled_down_by_100_are_flagged() {
    let t = paper_target();
    // The grid check fails everywhere: Theta(p) < 0 no longer holds with the certificate's X, Q2.
    let broken = t.with_gains_scaled(0.01);
    let s = verify(&broken, 5, 5e-4, "scaled");
    assert_eq!(s.verdict, "fail");
    assert_eq!(s.grid_lmi_failures, s.grid_points, "{s:?}");
    // On the plant: against the same tight claim c2 = 3, the real design stays inside (its states
    // stay near the c1 = 1 ellipsoid) while the one with 1/100 of the gains drifts out, and every
    // violation is listed with its seed.
    let good = verify(&t.with_claimed_c2(3.0), 10, 5e-4, "tight-good");
    assert_eq!(good.violations_covered, 0, "{:?}", good.ratio_all);
    let bad = verify(&broken.with_claimed_c2(3.0), 10, 5e-4, "tight-bad");
    assert!(bad.violations_covered > 0, "no run overshoots: {:?}", bad.ratio_all);
    assert!(bad.violations.iter().all(|v| v.ratio > 1.0 && v.run_seed != 0));
}

#[test]
fn a_c2_claimed_below_the_certificate_is_flagged() {
    let t = paper_target();
    let certified = fixed_conditions(&t).unwrap().c2_certified;
    // Below what (41) admits: the certificate check fails, although no run reaches it.
    let s = verify(&t.with_claimed_c2(0.5 * certified), 5, 5e-4, "claim-half");
    assert_eq!(s.verdict, "fail");
    assert!(s.reasons.iter().any(|r| r.contains("(41)")), "{:?}", s.reasons);
    // Below what the plant actually reaches: the runs flag it too, each with its seed.
    let s = verify(&t.with_claimed_c2(1.01), 5, 5e-4, "claim-tight");
    assert!(s.violations_covered > 0, "{:?}", s.ratio_all);
}

/// The full-size check: 1,000 runs of 13 s at dt = 1e-4 (about 40-70 s on two cores).
#[test]
#[ignore]
fn paper_design_passes_1000_runs() {
    let t = paper_target();
    let s = verify(&t, 1000, 1e-4, "1000");
    eprintln!("{s:#?}");
    assert_eq!(s.verdict, "pass", "{:?}", s.reasons);
    assert_eq!(s.violations_covered, 0);
}
