//! Property tests of the input parsers: arbitrary bytes, arbitrary UTF-8 and mutated valid files
//! never panic; they give an `Err` that is an input error, or a value that passed validation.

use gimbal::config::gimbal::GimbalFile;
use gimbal::config::scenario::ScenarioFile;
use gimbal::config::{parse_json, parse_toml};
use gimbal::error::{Error, exit};
use proptest::prelude::*;
use std::path::Path;

const GIMBAL: &str = "[inner]\njxx = 0.05\njyy = 0.325\njzz = 0.2\n[outer]\njxx = 0.1\njyy = 0.4\njzz = 0.6\n\
[elevation]\nviscous = 0.56\ncoulomb = 0.75\ncable = 0.1\n[azimuth]\nviscous = 0.56\ncoulomb = 0.75\ncable = 0.1\n";

/// Every parse or validation failure is an input error with a one-line message naming the file.
fn input_error(e: &Error) -> Result<(), TestCaseError> {
    prop_assert_eq!(e.exit_code(), exit::INPUT, "{}", e);
    let s = e.to_string();
    prop_assert!(s.starts_with("f.toml: ") || s.starts_with("f.json: "), "{}", s);
    prop_assert!(!s.contains('\n'), "multi-line message: {:?}", s);
    Ok(())
}

/// Parses and validates a gimbal file; checks the outcome.
fn gimbal_outcome(text: &str) -> Result<(), TestCaseError> {
    let file = Some(Path::new("f.toml"));
    match parse_toml::<GimbalFile>(text, file).and_then(|g| g.validate(file, "f")) {
        Ok(p) => {
            for v in [p.inner.xx, p.inner.yy, p.inner.zz, p.outer.xx, p.outer.yy, p.outer.zz] {
                prop_assert!(v.is_finite() && v > 0.0);
            }
            for j in [p.elevation, p.azimuth] {
                for v in [j.viscous, j.coulomb, j.cable] {
                    prop_assert!(v.is_finite() && v >= 0.0);
                }
            }
        }
        Err(e) => input_error(&e)?,
    }
    Ok(())
}

const SCENARIO: &str = include_str!("../../../../examples/open-loop.toml");

/// Parses and validates a scenario file (a relative gimbal path is taken from the working
/// directory); a valid one has a sane time grid and finite inputs.
fn scenario_outcome(text: &str) -> Result<(), TestCaseError> {
    let file = Some(Path::new("f.toml"));
    match parse_toml::<ScenarioFile>(text, file).and_then(|s| s.validate(file, "f")) {
        Ok(s) => {
            let t = s.timing;
            prop_assert!(t.dt() > 0.0 && t.dt() <= t.duration() && t.duration().is_finite());
            prop_assert!(t.steps() >= 1 && t.steps() <= gimbal::sim::MAX_STEPS);
            prop_assert!(s.initial.iter().all(|v| v.is_finite()));
            for (_, sig) in s.base.components().into_iter().chain(s.torque.components()) {
                prop_assert!(sig.constant.is_finite());
                prop_assert!(sig.sines.iter().all(|q| q.amplitude.is_finite() && q.frequency_hz >= 0.0));
            }
        }
        Err(e) => input_error(&e)?,
    }
    Ok(())
}

const CLOSED_LOOP: &str = include_str!("../../../../examples/closed-loop.toml");

/// Parses a scenario file as a closed-loop experiment and validates it.
fn closed_loop_outcome(text: &str) -> Result<(), TestCaseError> {
    let file = Some(Path::new("f.toml"));
    let r = parse_toml::<ScenarioFile>(text, file)
        .and_then(|s| gimbal::config::scenario::experiment_from(&s, file, "f"));
    if let Err(e) = r {
        input_error(&e)?;
    }
    Ok(())
}

/// Replacement tokens for mutating a valid file: numbers of every kind, other types, syntax.
fn token() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("-0.0".to_string()),
        Just("0".to_string()),
        Just("1e308".to_string()),
        Just("1e-308".to_string()),
        Just("\"x\"".to_string()),
        Just("[1, 2]".to_string()),
        Just("{}".to_string()),
        Just("true".to_string()),
        Just("=".to_string()),
        Just("[".to_string()),
        Just("\n".to_string()),
        Just("#".to_string()),
        any::<f64>().prop_map(|x| format!("{x:?}")),
        any::<i64>().prop_map(|x| x.to_string()),
        "[a-z_]{1,12}",
    ]
}

/// A valid text with one or more spans replaced by tokens.
fn mutated(base: &'static str) -> impl Strategy<Value = String> {
    proptest::collection::vec((0..base.len(), 0..8usize, token()), 1..4).prop_map(move |edits| {
        let mut s = base.to_string();
        for (at, len, tok) in edits {
            let mut at = at.min(s.len());
            while !s.is_char_boundary(at) {
                at -= 1;
            }
            let mut end = (at + len).min(s.len());
            while !s.is_char_boundary(end) {
                end -= 1;
            }
            s.replace_range(at..end, &tok);
        }
        s
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn gimbal_arbitrary_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        let text = String::from_utf8_lossy(&bytes);
        gimbal_outcome(&text)?;
    }

    #[test]
    fn gimbal_arbitrary_utf8(text in "\\PC{0,300}") {
        gimbal_outcome(&text)?;
    }

    #[test]
    fn gimbal_mutated(text in mutated(GIMBAL)) {
        gimbal_outcome(&text)?;
    }

    #[test]
    fn scenario_arbitrary_utf8(text in "\\PC{0,300}") {
        scenario_outcome(&text)?;
    }

    #[test]
    fn scenario_mutated(text in mutated(SCENARIO)) {
        scenario_outcome(&text)?;
    }

    #[test]
    fn closed_loop_mutated(text in mutated(CLOSED_LOOP)) {
        closed_loop_outcome(&text)?;
    }

    #[test]
    fn json_arbitrary_text(text in "\\PC{0,200}") {
        if let Err(e) = parse_json::<GimbalFile>(&text, Some(Path::new("f.json"))) {
            input_error(&e)?;
        }
    }
}

#[test]
fn gimbal_with_every_value_non_finite_is_refused_by_name() {
    for field in ["jxx = 0.05", "jyy = 0.4", "viscous = 0.56", "coulomb = 0.75", "cable = 0.1"] {
        for bad in ["nan", "inf", "-inf", "-1.0"] {
            let key = field.split(" = ").next().unwrap();
            let text = GIMBAL.replacen(field, &format!("{key} = {bad}"), 1);
            let file = Some(Path::new("f.toml"));
            let e = parse_toml::<GimbalFile>(&text, file).unwrap().validate(file, "f").unwrap_err();
            let s = e.to_string();
            assert!(s.contains(&format!(".{key}`")), "{s}");
            assert!(s.contains(if bad == "-1.0" { "-1" } else { "must be a finite number" }), "{s}");
        }
    }
}
