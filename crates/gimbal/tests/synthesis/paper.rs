//! The FTB design at the paper's setting (sec. 3): existence, certificate, closed-loop poles, the
//! design JSON and its loader, the alpha cap, infeasible settings, and the published eq 48 gains.

use crate::support::*;
use gimbal::error::{Error, exit};
use gimbal::paper::eq48_gains as paper_gains;
use gimbal::synthesis::design;
use gimbal::synthesis::spec::Mode;

#[test]
fn paper_setting_has_a_certified_design_with_hurwitz_vertices() {
    let d = design(&paper_setup()).expect("the paper's setting must be feasible");
    assert_eq!(d.vertices.len(), 4);
    assert_eq!(d.gains.len(), 4);
    assert!(d.certificate.certified && d.certificate.lmi_layer_certified);
    assert!(d.tmin < 0.0, "tmin = {}", d.tmin);
    assert!(d.certificate.min_margin > 0.0);
    // Every condition of (39)-(43): 5 + N(N+1)/2 = 15 for N = 4, each with a positive margin.
    assert_eq!(d.certificate.conditions.len(), 15);
    for c in &d.certificate.conditions {
        assert!(c.passed && c.margin > 0.0, "{c:?}");
    }
    // The certificate proves a bound well inside c2 = 165.
    assert!(d.certificate.c2_lyapunov <= d.certificate.c2_lmi + 1e-12);
    assert!(d.certificate.c2_lmi < 165.0);
    // Every closed-loop vertex A_i + B_i K_i is Hurwitz, and so is the grid of the box.
    assert!(d.spectra.hurwitz, "max Re = {}", d.spectra.max_real);
    for v in &d.spectra.vertices {
        assert!(v.max_real < 0.0, "{v:?}");
    }
    assert!(d.spectra.grid_points >= 121);
    assert!(d.warnings.is_empty(), "{:?}", d.warnings);
    // The settings are explicit in the result.
    let s = &d.settings;
    assert_eq!((s.c1, s.c2, s.t, s.d, s.alpha), (1.0, 165.0, 13.0, 1.0, 0.2));
    assert!((s.theta_min.to_degrees() - 20.0).abs() < 1e-12 && s.theta_min == s.theta_max);
    assert_eq!((s.omega_ax0, s.omega_ay0), (0.5, 0.5));
    assert_eq!(s.mode, Mode::Feasibility);
    assert_eq!(s.notes.len(), 2, "{:?}", s.notes);
}

#[test]
fn gains_respect_the_omega_ax_symmetry_of_the_polytope() {
    // A(-omega_ax) = S A(omega_ax) S with S = diag(1, 1, -1, -1): a design problem symmetric under
    // S has a symmetric central solution, K2 = diag(1, -1) K1 S (the paper's eq 48 has it too).
    let d = design(&paper_setup()).unwrap();
    let k = d.gain_matrices();
    for (a, b) in [(0, 1), (2, 3)] {
        for i in 0..2 {
            for j in 0..4 {
                let sign = if (i == 0) == (j < 2) { 1.0 } else { -1.0 };
                let (x, y) = (k[a][(i, j)], sign * k[b][(i, j)]);
                assert!(
                    (x - y).abs() <= 1e-6 * k[a].amax(),
                    "K{} vs K{} at ({i},{j}): {x} {y}",
                    a + 1,
                    b + 1
                );
            }
        }
    }
    let p = paper_gains();
    for (a, b) in [(0, 1), (2, 3)] {
        for i in 0..2 {
            for j in 0..4 {
                let sign = if (i == 0) == (j < 2) { 1.0 } else { -1.0 };
                assert_eq!(p[a][(i, j)], sign * p[b][(i, j)]);
            }
        }
    }
}

#[test]
fn design_json_round_trips_and_tampering_is_refused() {
    let d = design(&paper_setup()).unwrap();
    let json = d.to_json().unwrap();
    for key in [
        "\"settings\"",
        "\"vertices\"",
        "\"gains\"",
        "\"certificate\"",
        "\"Q1\"",
        "\"Q2\"",
        "\"L\"",
        "\"lambda1\"",
        "\"lambda2\"",
        "\"lambda3\"",
        "\"min_margin\"",
        "\"solver\"",
        "\"status\"",
        "\"iterations\"",
        "\"solve_time_s\"",
        "\"spectra\"",
        "\"warnings\"",
        "\"tmin\"",
        "\"omega_ax\"",
        "\"omega_ay\"",
        "\"theta\"",
        "\"A\"",
        "\"B\"",
        "\"G\"",
        "\"R\"",
        "\"T\"",
        "\"alpha\"",
        "\"mode\"",
    ] {
        assert!(json.contains(key), "missing {key}");
    }
    let back = gimbal::config::design::parse_design_json(&json, None).expect("a fresh design must load");
    assert_eq!(back, d);

    let mut v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let refuse = |v: &serde_json::Value, needle: &str| {
        let e = gimbal::config::design::parse_design_json(&v.to_string(), None).unwrap_err();
        assert!(matches!(e, Error::Input { .. }), "{e}");
        assert!(e.to_string().contains(needle), "expected '{needle}' in: {e}");
    };
    // Certificate: Q1 scaled down breaks (39) Q1 > lambda1 I and L = K X.
    let mut t = v.clone();
    t["certificate"]["lambda1"] = serde_json::json!(0.9);
    refuse(&t, "(39) Q1 > lambda1 I");
    // A gain changed: L_j = K_j X no longer holds.
    let mut t = v.clone();
    t["gains"][2][1][3] = serde_json::json!(5.0);
    refuse(&t, "certificate.L[2]");
    // A gain and its L changed consistently (L_1 = K_1 X still holds) so that Theta fails: a
    // destabilising K_1.
    let mut t = v.clone();
    let x: Vec<Vec<f64>> = serde_json::from_value(t["certificate"]["X"].clone()).unwrap();
    let mut k1: Vec<Vec<f64>> = serde_json::from_value(t["gains"][0].clone()).unwrap();
    k1[0][0] += 50.0;
    let l1: Vec<Vec<f64>> =
        (0..2).map(|i| (0..4).map(|j| (0..4).map(|m| k1[i][m] * x[m][j]).sum()).collect()).collect();
    t["gains"][0] = serde_json::json!(k1);
    t["certificate"]["L"][0] = serde_json::json!(l1);
    refuse(&t, "(43) Theta_11 < 0");
    // A vertex matrix changed.
    let mut t = v.clone();
    t["vertices"][0]["A"][1][1] = serde_json::json!(-1.0);
    refuse(&t, "vertices[0]");
    // Settings changed: another gimbal than the vertices were made for.
    let mut t = v.clone();
    t["settings"]["gimbal_params"]["inner"]["yy"] = serde_json::json!(0.5);
    refuse(&t, "vertices[0]");
    // Wrong shapes and non-finite numbers.
    let mut t = v.clone();
    t["certificate"]["Q2"] = serde_json::json!([[1.0, 0.0]]);
    refuse(&t, "certificate.Q2");
    let mut t = v.clone();
    t["gains"].as_array_mut().unwrap().pop();
    refuse(&t, "gains");
    // c2 shrunk below what the lambdas allow: (41) fails.
    let mut t = v.clone();
    t["settings"]["c2"] = serde_json::json!(2.0);
    t["certificate"]["c2"] = serde_json::json!(2.0);
    refuse(&t, "(41)");
    // Unknown keys and bad JSON.
    v["extra"] = serde_json::json!(1);
    let e = gimbal::config::design::parse_design_json(&v.to_string(), None).unwrap_err();
    assert!(matches!(e, Error::Parse { .. }) && e.to_string().contains("extra"), "{e}");
    let e = gimbal::config::design::parse_design_json("{", None).unwrap_err();
    assert!(matches!(e, Error::Parse { .. }), "{e}");
}

#[test]
fn alpha_cap_of_the_paper_setting() {
    let s = paper_setup();
    let cap = s.spec.alpha_cap();
    assert!((cap - 0.785530).abs() < 1e-6, "cap = {cap}");
    assert!((cap - (165.0f64 * 165.0).ln() / 13.0).abs() < 1e-15);
    // At or above the cap the design is infeasible, and the error says why.
    let mut over = paper_setup();
    over.spec.alpha = cap * 1.001;
    let e = design(&over).unwrap_err();
    assert_eq!(e.exit_code(), exit::INFEASIBLE);
    let m = e.to_string();
    assert!(m.contains("cap") && m.contains("0.7855"), "{m}");
    // Just below it a certified design still exists.
    let mut under = paper_setup();
    under.spec.alpha = 0.99 * cap;
    let d = design(&under).unwrap();
    assert!(d.certificate.certified);
}

#[test]
fn c2_far_too_small_is_infeasible_naming_the_constraints_and_the_setting() {
    let mut s = paper_setup();
    s.spec.c2 = 1.5; // c1 e^{alpha T / 2} = e^1.3 = 3.67 > 1.5
    let e = design(&s).unwrap_err();
    assert!(matches!(e, Error::Infeasible(_)), "{e}");
    assert_eq!(e.exit_code(), 2);
    let m = e.to_string();
    assert!(m.contains("(41)"), "the failing constraint must be named: {m}");
    assert!(m.contains("raise c2") && m.contains("alpha"), "the setting to change must be named: {m}");
}

#[test]
fn paper_gains_satisfy_the_paper_lmis_at_our_alpha_and_theta() {
    let mut s = paper_setup();
    s.options.mode = Mode::Analysis;
    s.options.gains = Some(paper_gains().iter().map(gimbal::synthesis::spec::gain_to_dmatrix).collect());
    s.gains_are_paper = true;
    let d = design(&s).expect("the published gains are FTB at the paper's setting");
    assert!(d.certificate.certified);
    let search = d.alpha_search.as_ref().unwrap();
    let at = search.iter().find(|p| p.alpha == 0.2).expect("the configured alpha is a point of the search");
    let c2 = at.c2.expect("certified at alpha = 0.2");
    eprintln!(
        "paper gains: smallest certified c2 at alpha = 0.2: {c2:.6}; best alpha {} c2 {:.6}",
        d.settings.alpha, d.certificate.c2
    );
    assert!(c2 < 165.0, "at alpha = 0.2 the paper's gains satisfy (39)-(45) with c2 = 165");
    assert!(d.spectra.hurwitz);
}

#[test]
fn distance_of_our_gains_from_the_published_ones() {
    let d = design(&paper_setup()).unwrap();
    let cmp = d.paper_comparison.as_ref().unwrap();
    assert_eq!(cmp.relative_difference.len(), 4);
    for (j, r) in cmp.relative_difference.iter().enumerate() {
        eprintln!("K{}: ||K - K_paper||_F / ||K_paper||_F = {r:.4}", j + 1);
        assert!(r.is_finite());
    }
    // A feasibility problem has a continuum of solutions: ours are certified, but not eq 48's.
    assert!(cmp.relative_difference.iter().all(|r| *r > 0.1));
}

#[test]
fn shipped_design_examples_load_and_the_paper_one_is_the_default() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let paper = gimbal::config::design::load_design(&root.join("design-paper.toml")).unwrap();
    let default = paper_setup();
    assert_eq!(paper.spec, default.spec);
    assert_eq!(paper.bounds, default.bounds);
    assert_eq!(paper.options, default.options);
    assert_eq!((paper.params, paper.form), (default.params, default.form));
    let min = gimbal::config::design::load_design(&root.join("design-min-c2.toml")).unwrap();
    assert_eq!(min.options.mode, Mode::MinC2);
    let d = design(&min).unwrap();
    assert!(d.certificate.certified && d.certificate.c2 < 2.0 && d.spectra.max_real <= -0.1 + 1e-9);
}

#[test]
fn design_gives_the_scheduled_controller_of_eq_46() {
    let d = design(&paper_setup()).unwrap();
    let c = gimbal::control::ScheduledStateFeedback::from_design(
        "ftb-syn",
        &gimbal::synthesis::FtbDesign::from_design(&d).unwrap(),
    )
    .unwrap();
    assert_eq!(c.gains(), &d.gain_matrices()[..]);
    assert_eq!(c.polytope().len(), 4);
    assert_eq!(c.rule(), gimbal::control::Scheduling::Exact);
}
