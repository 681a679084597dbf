//! Feeds arbitrary bytes to every input parser and its validation: the gimbal, scenario, design
//! and sweep TOML files and the design JSON. None may panic; each gives a one-line input error
//! or a value that passed validation, whose invariants are checked here.
#![no_main]

use gimbal::config::gimbal::GimbalFile;
use gimbal::config::scenario::ScenarioFile;
use gimbal::config::parse_toml;
use gimbal::error::{Error, exit};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fn input_error(e: &Error) {
    assert_eq!(e.exit_code(), exit::INPUT, "not an input error: {e}");
    assert!(!e.to_string().contains('\n'), "multi-line message: {e}");
}

fn gimbal_file(text: &str) {
    let file = Some(Path::new("fuzz.toml"));
    match parse_toml::<GimbalFile>(text, file).and_then(|g| g.validate(file, "fuzz")) {
        Ok(p) => {
            for v in [p.inner.xx, p.inner.yy, p.inner.zz, p.outer.xx, p.outer.yy, p.outer.zz] {
                assert!(v.is_finite() && v > 0.0);
            }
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
        // Anything accepted passed the independent re-verification: its gains are finite.
        Ok(d) => assert!(d.gains.iter().flatten().flatten().all(|v| v.is_finite())),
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
});
