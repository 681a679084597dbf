//! Design JSON files that are broken, tampered with or not JSON at all are refused by the loader
//! (which re-verifies the certificate) with an input error naming the file and the field; never a
//! panic. The corpus is `crates/gimbal-cli/tests/bad-inputs/design-json/`.

use gimbal::error::exit;
use std::path::{Path, PathBuf};

fn corpus(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../gimbal-cli/tests/bad-inputs/design-json").join(name)
}

/// (file, substrings the message must contain).
pub const CASES: &[(&str, &[&str])] = &[
    ("truncated.json", &["truncated"]),
    ("empty.json", &["the file is empty"]),
    ("garbage.json", &["not UTF-8 text"]),
    ("nan-literal.json", &["not valid JSON"]),
    ("null-gain.json", &["gains[0][1][3]", "found null"]),
    ("gain-wrong-shape.json", &["gains[0]"]),
    ("tampered-gain.json", &["certificate.L[0]"]),
    ("tampered-certificate.json", &["certificate"]),
    ("unknown-key.json", &["unknown field `gians`", "did you mean `gains`?"]),
    ("missing-certificate.json", &["missing field `certificate`"]),
    ("wrong-format.json", &["field `format`", "gimbal-desing"]),
    ("tampered-vertex.json", &["vertices[0]", "does not match"]),
    ("wrong-type-version.json", &["field `version`", "wrong type"]),
    ("trailing-garbage.json", &["not valid JSON", "trailing"]),
    ("number-out-of-range.json", &["out of range"]),
    ("tampered-lambda.json", &["certificate"]),
    ("negative-inertia.json", &["settings.", "inner.jyy"]),
    ("tampered-c2.json", &["c2"]),
    ("too-few-gains.json", &["gains", "3 gains for 4 vertices"]),
    ("r-not-symmetric.json", &["settings.R", "symmetric"]),
];

#[test]
fn broken_and_tampered_designs_are_refused() {
    let mut failures = Vec::new();
    for (name, expects) in CASES {
        let path = corpus(name);
        match gimbal::config::design::read_design_json(&path) {
            Ok(_) => failures.push(format!("{name}: accepted")),
            Err(e) => {
                let m = e.to_string();
                let mut p = Vec::new();
                if e.exit_code() != exit::INPUT {
                    p.push(format!("exit code {}", e.exit_code()));
                }
                if !m.contains(name) {
                    p.push("does not name the file".into());
                }
                if m.contains('\n') {
                    p.push("multi-line".into());
                }
                for x in *expects {
                    if !m.contains(x) {
                        p.push(format!("lacks `{x}`"));
                    }
                }
                if !p.is_empty() {
                    failures.push(format!("{name}: {}\n    {m}", p.join("; ")));
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} misbehaved:\n{}",
        failures.len(),
        CASES.len(),
        failures.join("\n")
    );
}
