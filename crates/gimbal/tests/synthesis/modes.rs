//! The other modes and options: min-c2 with and without a gain bound, max-margin, the stability
//! option, the paper's scheduling weights, theta ranges, the derived LPV form, other vertex counts,
//! analysis of a closed loop that is FTB but unstable, and badly scaled problems.

use crate::support::*;
use gimbal::error::Error;
use gimbal::lpv::{LpvForm, ThetaRange};
use gimbal::synthesis::spec::{FtbSpec, Hinf, Mode, PoleRegion, Scheduling, Stability, SynthesisOptions};
use gimbal::synthesis::{PlantVertex, design, max_gain_norm, synthesize};
use nalgebra::DMatrix;

#[test]
fn min_c2_with_a_gain_bound_beats_feasibility_and_respects_the_bound() {
    let feas = design(&paper_setup()).unwrap();
    for bound in [20.0, 200.0] {
        let d = design(&min_c2_setup(bound)).unwrap();
        assert!(d.certificate.certified);
        assert!(d.certificate.c2 < feas.certificate.c2, "smaller than the configured 165");
        assert!(
            d.certificate.c2 < feas.certificate.c2_lyapunov,
            "and than what the feasibility design proves"
        );
        let k = max_gain_norm(
            &d.gain_matrices().iter().map(gimbal::synthesis::spec::gain_to_dmatrix).collect::<Vec<_>>(),
        );
        assert!(k <= bound * (1.0 + 1e-9), "||K|| = {k} > {bound}");
        assert!(d.certificate.conditions.iter().filter(|c| c.group == "gain-bound").count() == 4);
        let search = d.alpha_search.as_ref().unwrap();
        assert!(search.len() >= 12);
        // The best alpha is the smallest c2 among the points searched.
        let best = search.iter().filter_map(|p| p.c2).fold(f64::INFINITY, f64::min);
        assert_eq!(best, d.certificate.c2);
        assert!(d.warnings.is_empty(), "{:?}", d.warnings);
        eprintln!(
            "gain bound {bound}: c2 = {:.6} at alpha = {:.5}, max ||K|| = {k:.3}",
            d.certificate.c2, d.settings.alpha
        );
    }
}

#[test]
fn min_c2_without_a_gain_bound_warns_about_the_degenerate_minimum() {
    let mut s = paper_setup();
    s.options.mode = Mode::MinC2;
    s.options.alpha_search.grid = 3;
    s.options.alpha_search.refine = 0;
    let d = design(&s).unwrap();
    assert!(d.warnings.iter().any(|w| w.contains("without a gain bound")), "{:?}", d.warnings);
    // c2 approaches c1 e^{alpha T / 2} with large gains.
    let c = (d.settings.alpha * d.settings.t / 2.0).exp();
    assert!(d.certificate.c2 < c * 1.01, "{} vs {c}", d.certificate.c2);
}

#[test]
fn max_margin_is_strictly_feasible_with_a_larger_margin() {
    let feas = design(&paper_setup()).unwrap();
    let mut s = paper_setup();
    s.options.mode = Mode::MaxMargin;
    let d = design(&s).unwrap();
    assert!(d.certificate.certified && d.tmin < 0.0);
    eprintln!("tmin: feasibility {:.4e}, max-margin {:.4e}", feas.tmin, d.tmin);
    // LMI Lab's tmin is what max-margin minimises: no smaller than the feasibility point's.
    assert!(d.tmin <= feas.tmin + 1e-9, "{} vs {}", d.tmin, feas.tmin);
    assert!(d.spectra.hurwitz);
}

#[test]
fn stability_option_certifies_a_decay_rate() {
    let mut s = paper_setup();
    s.options.stability = Some(Stability { decay_rate: 1.0 });
    let d = design(&s).unwrap();
    assert!(d.certificate.certified);
    let psi = d.certificate.conditions.iter().filter(|c| c.group == "stability").count();
    assert_eq!(psi, 10);
    // V = x' X^-1 x decays like e^{-2 beta t}: every frozen pole is left of -beta.
    assert!(d.spectra.max_real <= -1.0 + 1e-9, "max Re = {}", d.spectra.max_real);
}

#[test]
fn paper_scheduling_imposes_every_ordered_pair_and_covers_eqs_49_52() {
    let mut s = paper_setup();
    s.options.scheduling = Scheduling::Paper;
    let d = design(&s).unwrap();
    let thetas = d.certificate.conditions.iter().filter(|c| c.name.contains("Theta")).count();
    assert_eq!(thetas, 16);
    assert!(d.warnings.iter().any(|w| w.contains("scheduling = paper")));
    assert!(d.spectra.hurwitz);
    // Refused where eqs 49-52 are negative.
    let mut bad = paper_setup();
    bad.options.scheduling = Scheduling::Paper;
    bad.bounds.omega_ax0 = 0.8;
    let e = design(&bad).unwrap_err();
    assert!(e.to_string().contains("scheduling"), "{e}");
}

#[test]
fn theta_ranges_the_derived_form_and_other_vertex_counts() {
    // 8 vertices over a theta range.
    let mut s = paper_setup();
    s.bounds.theta = ThetaRange { min: 0.0, max: 30f64.to_radians() };
    let d = design(&s).unwrap();
    assert_eq!(d.vertices.len(), 8);
    assert_eq!(d.certificate.conditions.len(), 5 + 36);
    assert!(d.warnings.iter().any(|w| w.contains("not affine in theta")));
    assert!(gimbal::config::design::parse_design_json(&d.to_json().unwrap(), None).is_ok());
    // The derived form.
    let mut s = paper_setup();
    s.form = LpvForm::Derived;
    let d = design(&s).unwrap();
    assert!(d.certificate.certified && d.spectra.hurwitz);
    // 2 vertices (omega_ay fixed at 0) and 1 vertex (a single LTI plant).
    for (ax, ay, n) in [(0.5, 0.0, 2), (0.0, 0.0, 1)] {
        let mut s = paper_setup();
        s.bounds.omega_ax0 = ax;
        s.bounds.omega_ay0 = ay;
        let d = design(&s).unwrap();
        assert_eq!(d.vertices.len(), n);
        assert!(d.certificate.certified);
    }
}

/// The paper's plant at its four vertices, as plain vertices for the low-level API.
fn paper_vertices() -> Vec<PlantVertex> {
    let s = paper_setup();
    let poly = s.model().polytope(&s.bounds).unwrap();
    gimbal::synthesis::plant_vertices(&poly)
}

#[test]
fn ftb_is_not_stability_an_unstable_loop_can_be_certified_ftb() {
    // Positive feedback on the elevation angle: the closed loop has a real pole near +0.018 1/s,
    // left of alpha / 2 = 0.1, so it is FTB on [0, 13 s] yet unstable; the design warns.
    let mut k = DMatrix::zeros(2, 4);
    k[(0, 0)] = 0.01;
    k[(1, 2)] = -1.0;
    k[(1, 3)] = -2.0;
    let mut s = paper_setup();
    s.options.mode = Mode::Analysis;
    s.options.gains = Some(vec![k; 4]);
    s.options.alpha_search.grid = 4;
    s.options.alpha_search.refine = 0;
    let d = design(&s).unwrap();
    assert!(d.certificate.certified, "FTB certified");
    assert!(!d.spectra.hurwitz && d.spectra.max_real > 0.0, "and unstable: {}", d.spectra.max_real);
    assert!(d.warnings.iter().any(|w| w.contains("not stable")), "{:?}", d.warnings);
}

#[test]
fn low_level_api_any_number_of_vertices() {
    let v = paper_vertices();
    let spec = FtbSpec::paper();
    let opts = SynthesisOptions::default();
    for n in [1, 2, 3, 4] {
        let syn = synthesize(&v[..n], &spec, &opts).unwrap();
        assert!(syn.verification.passed);
        assert_eq!(syn.solution.gains.len(), n);
    }
    let s = paper_setup();
    let poly = s.model().polytope(&s.bounds).unwrap();
    let syn = gimbal::synthesis::synthesize_polytope(&poly, &spec, &opts).unwrap();
    assert!(syn.verification.passed && syn.solves == 1);
    // Shapes are checked.
    let mut bad = v.clone();
    bad[1].b = DMatrix::zeros(4, 3);
    let e = synthesize(&bad, &spec, &opts).unwrap_err();
    assert!(matches!(e, Error::Input { .. }), "{e}");
}

#[test]
fn badly_scaled_problems_solve_or_fail_clearly() {
    // Inertias in g cm^2 (times 1e7) with friction still in SI: a gimbal 1e7 times heavier.
    let mut s = paper_setup();
    for j in [&mut s.params.inner, &mut s.params.outer] {
        j.xx *= 1e7;
        j.yy *= 1e7;
        j.zz *= 1e7;
    }
    match design(&s) {
        Ok(d) => {
            assert!(d.certificate.certified);
            let k = d.gain_matrices().iter().map(|k| k.amax()).fold(0.0, f64::max);
            eprintln!("inertias x 1e7: certified, largest gain {k:.3e}, max Re {:.3e}", d.spectra.max_real);
        }
        Err(e) => {
            eprintln!("inertias x 1e7: {e}");
            assert!(matches!(e, Error::Numerical(_) | Error::Infeasible(_)), "{e}");
        }
    }
    // Gains of order 1e4 to analyse (the paper's times 100).
    let mut s = paper_setup();
    s.options.mode = Mode::Analysis;
    s.options.gains = Some(
        gimbal::paper::eq48_gains()
            .iter()
            .map(|k| gimbal::synthesis::spec::gain_to_dmatrix(&(k * 100.0)))
            .collect(),
    );
    s.options.alpha_search.grid = 4;
    s.options.alpha_search.refine = 0;
    match design(&s) {
        Ok(d) => {
            assert!(d.certificate.certified);
            eprintln!(
                "paper gains x 100: certified, c2 = {:.6} at alpha = {}",
                d.certificate.c2, d.settings.alpha
            );
        }
        Err(e) => {
            eprintln!("paper gains x 100: {e}");
            assert!(matches!(e, Error::Numerical(_) | Error::Infeasible(_)), "{e}");
        }
    }
}

/// Issue #10, item 3: over decay_rate x gain_bound every point of the grid ends in a verdict,
/// certified or infeasible (never a numerical failure), and the verdicts are monotone: a point
/// that is certified stays certified for a smaller decay rate or a larger bound.
#[test]
fn decay_rate_by_gain_bound_grid_gives_monotone_verdicts() {
    let rates = [1.0, 5.0, 10.0, 15.0, 20.0, 30.0, 40.0];
    let bounds = [100.0, 200.0, 400.0];
    let mut certified = vec![vec![false; rates.len()]; bounds.len()];
    for (b, &bound) in bounds.iter().enumerate() {
        for (r, &rate) in rates.iter().enumerate() {
            let mut s = paper_setup();
            s.options.gain_bound = Some(bound);
            s.options.stability = Some(Stability { decay_rate: rate });
            match design(&s) {
                Ok(d) => {
                    assert!(d.certificate.certified);
                    // The decay rate is certified: every frozen pole left of -rate.
                    assert!(d.spectra.max_real < -rate, "{bound}/{rate}: {}", d.spectra.max_real);
                    certified[b][r] = true;
                }
                Err(Error::Infeasible(msg)) => assert!(msg.contains("gain bound"), "{msg}"),
                Err(e) => panic!("decay_rate {rate}, gain_bound {bound}: not a verdict: {e}"),
            }
        }
    }
    for b in 0..bounds.len() {
        for r in 0..rates.len() {
            if certified[b][r] {
                assert!((0..=r).all(|q| certified[b][q]), "not monotone in the rate: {certified:?}");
                assert!(
                    (b..bounds.len()).all(|c| certified[c][r]),
                    "not monotone in the bound: {certified:?}"
                );
            }
        }
    }
    // What the grid gives today (docs/synthesis.md, "Conditioning and verdicts").
    assert_eq!(certified[0], [true, true, false, false, false, false, false]);
    assert_eq!(certified[1], [true, true, true, false, false, false, false]);
    assert_eq!(certified[2], [true, true, true, false, false, false, false]);
}
/// A single-vertex textbook plant with no control authority (B = 0): `x'' + 2 x' + 5 x = w`,
/// poles -1 +- 2i (damping 1/sqrt(5) = 0.447, modulus sqrt(5) = 2.236), and the H-infinity norm
/// from w to x' is 0.5 (at omega = sqrt(5): |j w / (5 - w^2 + 2 j w)| = 1/2).
fn textbook() -> (Vec<PlantVertex>, FtbSpec) {
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -5.0, -2.0]);
    let b = DMatrix::zeros(2, 1);
    let g = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
    // A loose FTB setting, so that the other conditions decide (cond(Q1) up to c2^2/c1^2 = 1e4).
    let spec = FtbSpec { c1: 1.0, c2: 100.0, t: 1.0, d: 0.1, alpha: 0.0, r: DMatrix::identity(2, 2) };
    (vec![PlantVertex { a, b, g }], spec)
}

#[test]
fn textbook_decay_rate_damping_and_disk_are_exact_for_a_known_system() {
    let (v, spec) = textbook();
    let run = |stab: Option<f64>, pr: Option<PoleRegion>| {
        let o = SynthesisOptions {
            stability: stab.map(|decay_rate| Stability { decay_rate }),
            pole_region: pr,
            ..SynthesisOptions::default()
        };
        synthesize(&v, &spec, &o)
    };
    // The decay rate is 1 (Re = -1): quadratic stability is exact for one LTI vertex.
    let r = run(Some(0.95), None);
    assert!(r.is_ok(), "{:?}", r.err());
    assert!(matches!(run(Some(1.05), None), Err(Error::Infeasible(_))));
    let damping = |z| PoleRegion { min_damping: Some(z), ..PoleRegion::default() };
    assert!(run(None, Some(damping(0.40))).is_ok());
    assert!(matches!(run(None, Some(damping(0.50))), Err(Error::Infeasible(_))), "damping 0.447 < 0.5");
    let disk = |r| PoleRegion { max_frequency: Some(r), ..PoleRegion::default() };
    assert!(run(None, Some(disk(2.30))).is_ok());
    assert!(matches!(run(None, Some(disk(2.15))), Err(Error::Infeasible(_))), "|lambda| 2.236 > 2.15");
    // The certificate carries the region and the independent check rebuilt each block.
    let s = run(
        Some(0.5),
        Some(PoleRegion { min_damping: Some(0.4), max_frequency: Some(2.3), sample_rate_hz: None }),
    )
    .unwrap();
    let groups: Vec<&str> = s.verification.checks.iter().map(|c| c.group.as_str()).collect();
    assert!(groups.contains(&"pole region") && groups.contains(&"stability"), "{groups:?}");
}

#[test]
fn textbook_hinf_norm_matches_a_frequency_sweep() {
    let (v, spec) = textbook();
    let h = Hinf { gamma: None, backoff: 1.1, outputs: vec![1] };
    let o = SynthesisOptions { mode: Mode::MinGamma, hinf: Some(h.clone()), ..SynthesisOptions::default() };
    let s = synthesize(&v, &spec, &o).unwrap();
    let gmin = s.gamma_min.unwrap();
    // Frequency sweep of |H(j w)| = w / |5 - w^2 + 2 j w|.
    let sweep = (1..20000)
        .map(|k| {
            let w = k as f64 * 1e-3;
            w / ((5.0 - w * w).powi(2) + 4.0 * w * w).sqrt()
        })
        .fold(0.0, f64::max);
    assert!((sweep - 0.5).abs() < 1e-6, "{sweep}");
    assert!(gmin >= sweep * (1.0 - 1e-4) && gmin < sweep * 1.01, "gamma_min {gmin} vs {sweep}");
    // Deployed at the back-off, certified by the independent check.
    assert!((s.solution.gamma.unwrap() - 1.1 * gmin).abs() < 1e-12);
    assert!(s.verification.checks.iter().any(|c| c.group == "hinf" && c.passed));
    // A bound below the norm is infeasible.
    let o = SynthesisOptions { hinf: Some(Hinf { gamma: Some(0.45), ..h }), ..SynthesisOptions::default() };
    assert!(matches!(synthesize(&v, &spec, &o), Err(Error::Infeasible(_))));
}

/// `max-decay` on the paper's polytope with `gain_bound = 400`: the bisection's sigma_max lies
/// between the acceptance grid's last certified (10 1/s) and first infeasible (15 1/s) decay
/// rate, the design is deployed at the back-off 0.9 sigma_max, its frozen poles are left of
/// -0.9 sigma_max, and its JSON (with the claim in `certificate.pole_region`) loads again.
#[test]
fn max_decay_bisects_to_the_grid_boundary_and_deploys_with_back_off() {
    let mut s = paper_setup();
    s.options.mode = Mode::MaxDecay;
    s.options.gain_bound = Some(400.0);
    let d = design(&s).unwrap();
    let smax = d.certificate.decay_rate_max.unwrap();
    assert!((10.0..15.0).contains(&smax), "sigma_max = {smax}");
    let claim = d.certificate.pole_region.unwrap();
    let deployed = claim.decay_rate.unwrap();
    assert!((deployed - 0.9 * smax).abs() < 1e-12, "{deployed} vs {smax}");
    assert!(claim.min_damping.is_none() && claim.max_frequency.is_none());
    assert!(d.spectra.max_real < -deployed, "{}", d.spectra.max_real);
    let pts = d.decay_search.as_ref().unwrap();
    // Monotone verdicts along the search: certified below sigma_max, not above.
    for p in pts {
        assert_eq!(p.verdict == "certified", p.decay_rate <= smax, "{pts:?}");
    }
    let json = d.to_json().unwrap();
    let back = gimbal::config::design::parse_design_json(&json, None).unwrap();
    assert_eq!(back.certificate.pole_region, d.certificate.pole_region);
    // Claiming a faster decay than certified is refused by the loader.
    let bad = json.replacen(
        &format!("\"decay_rate\": {}", serde_json::to_string(&deployed).unwrap()),
        "\"decay_rate\": 14.9",
        1,
    );
    assert_ne!(bad, json);
    assert!(gimbal::config::design::parse_design_json(&bad, None).is_err());
    // Without anything that bounds the gains, max-decay is refused before any solve.
    s.options.gain_bound = None;
    let e = design(&s).unwrap_err().to_string();
    assert!(e.contains("max-decay needs something that bounds the gains"), "{e}");
}

/// `min-gamma` on the paper's polytope, combined with a decay rate and the disk of a 1 kHz
/// controller: gamma is minimised, deployed at 1.1 gamma_min, every block is re-checked, and a
/// bound below the minimum is infeasible.
#[test]
fn min_gamma_on_the_paper_polytope_backs_off_and_a_lower_bound_is_infeasible() {
    let mut s = min_gamma_setup();
    let d = design(&s).unwrap();
    let (g, gmin) = (d.certificate.gamma.unwrap(), d.certificate.gamma_min.unwrap());
    assert!((g - 1.1 * gmin).abs() < 1e-12 * g);
    for group in ["hinf", "pole region", "stability", "gain-bound"] {
        assert!(d.certificate.conditions.iter().any(|c| c.group == group && c.passed), "{group}");
    }
    let r = 2.0 * std::f64::consts::PI * 1000.0 / 20.0;
    for v in &d.spectra.vertices {
        for e in &v.eigenvalues {
            assert!(e[0] < -5.0 && e[0].hypot(e[1]) < r, "{e:?}");
        }
    }
    s.options.mode = Mode::Feasibility;
    s.options.hinf = Some(Hinf { gamma: Some(0.9 * gmin), ..Hinf::default() });
    assert!(matches!(design(&s), Err(Error::Infeasible(_))));
    s.options.hinf = Some(Hinf { gamma: Some(1.05 * gmin), ..Hinf::default() });
    assert!(design(&s).unwrap().certificate.certified);
}
