//! Feeds arbitrary bytes to every input parser and its validation: the gimbal, scenario, design,
//! sweep and study TOML files, the design JSON and the shard manifest JSON. None may panic; each gives a
//! one-line input error or a value that passed validation, whose invariants are checked here
//! (among them the limits of issue #13: inertias in their physical range, names bounded, no
//! message longer than the cut, initial angles within one turn).
#![no_main]

use gimbal::config::gimbal::GimbalFile;
use gimbal::config::scenario::ScenarioFile;
use gimbal::config::parse_toml;
use gimbal::error::{Error, exit};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fn input_error(e: &Error) {
    assert_eq!(e.exit_code(), exit::INPUT, "not an input error: {e}");
    let msg = e.to_string();
    assert!(!msg.contains('\n'), "multi-line message: {e}");
    // every echoed value is cut: the path, the field and the reason have bounded lengths
    assert!(msg.chars().count() < 2_000, "a {} character message", msg.chars().count());
}

fn gimbal_file(text: &str) {
    let file = Some(Path::new("fuzz.toml"));
    match parse_toml::<GimbalFile>(text, file).and_then(|g| g.validate(file, "fuzz")) {
        Ok(p) => {
            for v in [p.inner.xx, p.inner.yy, p.inner.zz, p.outer.xx, p.outer.yy, p.outer.zz] {
                assert!((gimbal::sim::MIN_INERTIA..=gimbal::sim::MAX_INERTIA).contains(&v));
            }
            assert!(p.name.chars().count() <= gimbal::limits::MAX_NAME_CHARS);
            assert!(p.param_hash().starts_with("sha256:"));
        }
        Err(e) => input_error(&e),
    }
}

fn scenario_file(text: &str) {
    // Scenarios may name a gimbal file: resolve it against a directory that does not exist, so
    // the fuzzer never reads the machine's files.
    let file = Some(Path::new("/nonexistent-gimbal-fuzz/fuzz.toml"));
    match parse_toml::<ScenarioFile>(text, file).and_then(|s| s.validate(file, "fuzz")) {
        Ok(s) => {
            let t = s.timing;
            assert!(t.dt() > 0.0 && t.dt() <= t.duration() && t.steps() <= gimbal::sim::MAX_STEPS);
            assert!(s.initial.iter().all(|v| v.is_finite()));
            assert!(s.initial[0].abs() <= gimbal::sim::MAX_INITIAL_ANGLE);
            assert!(s.initial[1].abs() <= gimbal::sim::MAX_INITIAL_ANGLE);
        }
        Err(e) => input_error(&e),
    }
}

fn closed_loop_file(text: &str) {
    let file = Some(Path::new("/nonexistent-gimbal-fuzz/fuzz.toml"));
    let r = parse_toml::<ScenarioFile>(text, file)
        .and_then(|s| gimbal::config::scenario::experiment_from(&s, file, "fuzz"));
    if let Err(e) = r {
        input_error(&e);
    }
}

fn design_file(text: &str) {
    // Validation only: solving is not fuzzed (it is seconds per input).
    let file = Some(Path::new("/nonexistent-gimbal-fuzz/fuzz.toml"));
    if let Err(e) = gimbal::config::design::parse_design(text, file, Some(Path::new("/nonexistent-gimbal-fuzz"))) {
        input_error(&e);
    }
}

fn design_json(text: &str) {
    match gimbal::config::design::parse_design_json(text, Some(Path::new("fuzz.json"))) {
        // Anything accepted passed the independent re-verification: its gains are finite, its
        // levels within the LMIs' range, and every claim it prints re-derived from its matrices
        // (issue #24: an edited c2_lmi, c2_lyapunov, min_margin or tmin is refused).
        Ok(d) => {
            assert!(d.gains.iter().flatten().flatten().all(|v| v.is_finite()));
            let (lo, hi) = gimbal::synthesis::spec::LEVELS;
            assert!((lo..=hi).contains(&d.settings.c1) && d.settings.c2 <= hi && d.certificate.certified);
            assert!(d.certificate.c2_lmi.is_finite() && d.certificate.c2_lyapunov.is_finite() && d.tmin < 0.0);
        }
        Err(e) => input_error(&e),
    }
}

fn sweep_file(text: &str) {
    // Parse and validation only (no point is designed).
    let file = Some(Path::new("/nonexistent-gimbal-fuzz/fuzz.toml"));
    let r = parse_toml::<gimbal::config::sweep::SweepFile>(text, file).and_then(|f| {
        f.resolve(file, "/nonexistent-gimbal-fuzz".into(), "fuzz".into())
    });
    if let Err(e) = r {
        input_error(&e);
    }
}

/// The files a fuzzed study may name: compiled in (`StudyFiles::Embedded`), so the fuzzer never
/// reads the machine's files but still reaches the checks behind a name that exists.
const STUDY_FILES: &[(&str, &str)] = &[
    ("gimbal-custom.toml", include_str!("../../examples/gimbal-custom.toml")),
    ("custom-gimbal.toml", include_str!("../../examples/custom-gimbal.toml")),
    ("design-small-seeker.toml", include_str!("../../examples/design-small-seeker.toml")),
    ("design-paper.toml", include_str!("../../examples/design-paper.toml")),
    ("design-paper.json", include_str!("../seeds/design-paper.json")),
];

fn study_file(text: &str) {
    // Parse and check only (no design is solved, no experiment run).
    let label = Path::new("fuzz-study.toml");
    match gimbal::config::study::parse_embedded_study(text, label, STUDY_FILES) {
        Ok(s) => {
            assert!(!s.experiments.is_empty() && !s.controllers.is_empty());
            for (i, c) in s.controllers.iter().enumerate() {
                assert!(s.controllers[..i].iter().all(|o| o.name != c.name), "two controllers named {}", c.name);
                if let Some(r) = c.sample_rate_hz {
                    assert!(r.is_finite() && r > 0.0);
                }
                if let gimbal::config::study::ControllerSpec::Pi { kp, zero } = c.spec {
                    assert!(kp.iter().chain(&zero).all(|v| v.is_finite()));
                }
            }
            for c in &s.controllers {
                assert!(c.name.chars().count() <= gimbal::limits::MAX_NAME_CHARS);
            }
            // Every file the study would write is known before any work: distinct, valid names
            // (issue #24), or an input error naming both runs.
            match gimbal::study::output_plan(&s, &gimbal::study::RunOptions::default()) {
                Ok(plan) => {
                    let names: Vec<&str> = plan.names().collect();
                    for (i, n) in names.iter().enumerate() {
                        assert!(!names[..i].contains(n), "{n} planned twice");
                        assert!(n.len() <= gimbal::io::MAX_FILE_NAME_BYTES && !n.contains(".."));
                    }
                }
                Err(e) => input_error(&e),
            }
            let p = &s.gimbal_params;
            for v in [p.inner.xx, p.inner.yy, p.inner.zz, p.outer.xx, p.outer.yy, p.outer.zz] {
                assert!((gimbal::sim::MIN_INERTIA..=gimbal::sim::MAX_INERTIA).contains(&v));
            }
        }
        Err(e) => input_error(&e),
    }
}

fn manifest(text: &str) {
    // A shard manifest as `gimbal merge` reads it: checksums are plain strings, compared, never
    // trusted as anything else.
    match gimbal::config::parse_json::<gimbal::shard::Manifest>(text, Some(Path::new("manifest.json"))) {
        Ok(m) => assert!(m.to_json().ends_with('\n')),
        Err(e) => input_error(&e),
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    gimbal_file(text);
    scenario_file(text);
    closed_loop_file(text);
    design_file(text);
    design_json(text);
    sweep_file(text);
    manifest(text);
    study_file(text);
});
