//! The tables of `docs/synthesis.md`: gain growth towards the alpha cap, min-c2 against alpha and
//! the gain bound, and the published eq 48 gains analysed against alpha and theta. The printing
//! test is ignored by default; regenerate the tables with
//!
//!   cargo test --release -p gimbal --test synthesis_tables -- --ignored --nocapture

use crate::support::*;
use gimbal::format::sig_trim as sig;
use gimbal::paper::eq48_gains as paper_gains;
use gimbal::synthesis::spec::{Mode, gain_to_dmatrix};
use gimbal::synthesis::{design, max_gain_norm};
use nalgebra::DMatrix;

fn gains(d: &gimbal::synthesis::Design) -> Vec<DMatrix<f64>> {
    d.gain_matrices().iter().map(gain_to_dmatrix).collect()
}

#[test]
fn gain_norm_grows_steeply_near_the_alpha_cap() {
    let cap = paper_setup().spec.alpha_cap();
    let mut norms = Vec::new();
    for f in [0.5, 0.99, 0.9999] {
        let mut s = paper_setup();
        s.spec.alpha = f * cap;
        let d = design(&s).unwrap();
        norms.push(max_gain_norm(&gains(&d)));
    }
    assert!(norms[0] < norms[1] && norms[1] < norms[2], "{norms:?}");
    assert!(norms[2] > 100.0 * norms[0], "{norms:?}");
}

#[test]
#[ignore = "prints the tables of docs/synthesis.md"]
fn print_tables() {
    let cap = paper_setup().spec.alpha_cap();
    println!("### Feasibility designs against alpha (paper setting, theta = 20 deg; cap = {cap:.6})\n");
    println!(
        "| alpha (1/s) | alpha / cap | max ||K_j||_2 | K1 rate gains (el, az) | max Re(eig) | c2 proved (Lyapunov) | tmin | iterations |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- |");
    for a in [0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.75, 0.78, 0.785, 0.7855] {
        let mut s = paper_setup();
        s.spec.alpha = a;
        match design(&s) {
            Ok(d) => {
                let k = d.gain_matrices();
                println!(
                    "| {a} | {:.4} | {} | {}, {} | {} | {} | {:.3e} | {} |",
                    a / cap,
                    sig(max_gain_norm(&gains(&d)), 4),
                    sig(k[0][(0, 1)], 4),
                    sig(k[0][(1, 3)], 4),
                    sig(d.spectra.max_real, 4),
                    sig(d.certificate.c2_lyapunov, 5),
                    d.tmin,
                    d.solver.iterations
                );
            }
            Err(e) => println!("| {a} | {:.4} | {e} | | | | | |", a / cap),
        }
    }
    println!("\n### min-c2 against the gain bound (alpha line search on [0, 0.999 cap])\n");
    println!(
        "| gain bound (N m s/rad) | best alpha | certified c2 | max ||K_j||_2 | c2 at alpha = 0.2 | max Re(eig) |"
    );
    println!("| --- | --- | --- | --- | --- | --- |");
    for kb in [0.1, 1.0, 5.0, 20.0, 50.0, 200.0, 1000.0] {
        let d = design(&min_c2_setup(kb)).unwrap();
        let at02 = {
            let mut s = min_c2_setup(kb);
            s.options.alpha_search.min = 0.2;
            s.options.alpha_search.max = Some(0.2000001);
            s.options.alpha_search.grid = 2;
            s.options.alpha_search.refine = 0;
            design(&s).map(|d| sig(d.certificate.c2, 6)).unwrap_or_else(|e| e.to_string())
        };
        println!(
            "| {kb} | {} | {} | {} | {at02} | {} |",
            sig(d.settings.alpha, 4),
            sig(d.certificate.c2, 7),
            sig(max_gain_norm(&gains(&d)), 5),
            sig(d.spectra.max_real, 4)
        );
    }
    println!("\n### The published eq 48 gains: smallest certified c2 against alpha and theta (analysis)\n");
    let alphas = [0.0, 0.01, 0.05, 0.1, 0.2, 0.4, 0.6, 0.75, 0.78];
    print!("| theta (deg) |");
    for a in alphas {
        print!(" alpha = {a} |");
    }
    println!(" max Re(eig) |");
    println!("|{}", " --- |".repeat(alphas.len() + 2));
    for th in [0.0, 10.0, 20.0, 30.0, 45.0, 60.0] {
        print!("| {th} |");
        let mut max_re = f64::NAN;
        for a in alphas {
            let mut s = paper_setup();
            s.bounds.theta = gimbal::lpv::ThetaRange::fixed(f64::to_radians(th));
            s.options.mode = Mode::Analysis;
            s.options.gains = Some(paper_gains().iter().map(gain_to_dmatrix).collect());
            s.options.alpha_search.min = a;
            s.options.alpha_search.max = Some(a + 1e-9);
            s.options.alpha_search.grid = 2;
            s.options.alpha_search.refine = 0;
            match design(&s) {
                Ok(d) => {
                    max_re = d.spectra.max_real;
                    print!(" {} |", sig(d.certificate.c2, 5));
                }
                Err(_) => print!(" infeasible |"),
            }
        }
        println!(" {} |", sig(max_re, 4));
    }
}
