//! Numerics of the synthesis: each way a solve can end maps to one clear outcome and exit code,
//! and badly scaled gimbals (g cm^2 values, 1e-6 kg m^2 gimbals) design or fail clearly.

use gimbal::config::design::parse_design;
use gimbal::error::{Error, exit};
use gimbal::synthesis::design;
use std::path::Path;

fn outcome(text: &str, base_dir: Option<&Path>) -> gimbal::error::Result<gimbal::synthesis::Design> {
    let setup = parse_design(text, Some(Path::new("d.toml")), base_dir)?;
    design(&setup)
}

/// A one-line message, never a NaN in it.
fn clean(e: &Error) {
    let m = e.to_string();
    assert!(!m.contains('\n'), "multi-line: {m}");
    assert!(!m.contains("NaN"), "NaN in the message: {m}");
}

#[test]
fn iteration_limit_is_a_numerical_failure() {
    let e = outcome("[solver]\nmax_iter = 1\n", None).unwrap_err();
    clean(&e);
    assert_eq!(e.exit_code(), exit::NUMERICAL, "{e}");
    assert!(e.to_string().contains("MaxIterations"), "{e}");
}

#[test]
fn an_impossible_specification_is_infeasible() {
    // (41) with lambda_1 < 1 (39) needs c2^2 exp(-alpha T) > c1^2: 1.5^2 exp(-2.6) = 0.17 < 1.
    let e = outcome("c1 = 1.0\nc2 = 1.5\nT = 13.0\nalpha = 0.2\n", None).unwrap_err();
    clean(&e);
    assert_eq!(e.exit_code(), exit::INFEASIBLE, "{e}");
    // It says what the certificate proves.
    assert!(e.to_string().contains("excludes every solution with unknowns of norm <"), "{e}");
}

fn scaled_gimbal_file(dir: &Path, name: &str, inertia: f64, friction: f64) -> String {
    let text = format!(
        "[inner]\njxx = {a}\njyy = {b}\njzz = {c}\n[outer]\njxx = {d}\njyy = {e}\njzz = {f}\n\
         [elevation]\nviscous = {v}\ncoulomb = {k}\ncable = {w}\n[azimuth]\nviscous = {v}\ncoulomb = {k}\ncable = {w}\n",
        a = 0.05 * inertia,
        b = 0.325 * inertia,
        c = 0.2 * inertia,
        d = 0.1 * inertia,
        e = 0.4 * inertia,
        f = 0.6 * inertia,
        v = 0.56 * friction,
        k = 0.75 * friction,
        w = 0.1 * friction,
    );
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    name.to_string()
}

/// The paper's gimbal with inertias and friction written in g cm^2 (x 1e4), and a 1e-6 scale
/// gimbal: the synthesis either certifies a design with finite gains or fails with an exit code
/// and a one-line message; never a panic, never a design with a non-finite number.
#[test]
fn badly_scaled_gimbals_design_or_fail_clearly() {
    let dir = super::scratch("scaled-gimbals");
    for (name, inertia, friction) in
        [("gcm2.toml", 1e4, 1e4), ("tiny.toml", 1e-6, 1e-6), ("tiny-paper-friction.toml", 1e-6, 1.0)]
    {
        let g = scaled_gimbal_file(&dir, name, inertia, friction);
        match outcome(&format!("gimbal = \"{g}\"\n"), Some(&dir)) {
            Ok(d) => {
                assert!(d.gains.iter().flatten().flatten().all(|v| v.is_finite()), "{name}");
                assert!(d.certificate.certified, "{name}");
                let json = d.to_json().unwrap();
                assert!(
                    !json.contains("null") || json.contains("\"alpha_search\": null"),
                    "{name}: null in the JSON"
                );
            }
            Err(e) => {
                clean(&e);
                // Infeasible only with a conclusive certificate; a weak one is a numerical failure
                // that says so.
                let m = e.to_string();
                match e.exit_code() {
                    exit::INFEASIBLE => assert!(m.contains("norm <"), "{name}: {m}"),
                    exit::NUMERICAL => assert!(m.contains("weak") || m.contains("status"), "{name}: {m}"),
                    _ => panic!("{name}: unexpected exit code: {m}"),
                }
            }
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
