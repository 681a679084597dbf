use super::*;
use nalgebra::DMatrix;
use serde::Deserialize;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)]
struct Inner {
    jxx: f64,
    jyy: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)]
struct Wave {
    frequency_hz: f64,
}

#[derive(Debug, Deserialize, PartialEq)]
#[serde(rename_all = "kebab-case")]
enum Form {
    Paper,
    Derived,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)]
struct Doc {
    duration: Option<f64>,
    output_every: Option<u64>,
    form: Option<Form>,
    inner: Inner,
    #[serde(default)]
    wave: Vec<Wave>,
}

fn toml_err(text: &str) -> String {
    parse_toml::<Doc>(text, Some(Path::new("run.toml"))).unwrap_err().to_string()
}

fn json_err(text: &str) -> String {
    parse_json::<Doc>(text, Some(Path::new("d.json"))).unwrap_err().to_string()
}

const INNER: &str = "[inner]\njxx = 1.0\njyy = 2.0\n";

#[test]
fn unknown_top_level_key_suggests_the_closest() {
    let e = toml_err(&format!("durration = 3.0\n{INNER}"));
    assert!(
        e.starts_with("run.toml: line 1, column 1: unknown field `durration` in the top-level table"),
        "{e}"
    );
    assert!(e.contains("did you mean `duration`?"), "{e}");
    assert!(e.contains("allowed: `duration`, `output_every`"), "{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
}

#[test]
fn unknown_nested_key_names_its_table() {
    let e = toml_err("[inner]\njxx = 1.0\njyyy = 2.0\n");
    assert!(
        e.contains("line 3, column 1: unknown field `jyyy` in table `inner`; did you mean `jyy`?"),
        "{e}"
    );
    let e = toml_err("inner = { jxx = 1.0, jyy = 2.0, jzz = 3 }\n");
    assert!(e.contains("column 33") && e.contains("table `inner`"), "{e}");
    let e = toml_err("inner.jxx = 1.0\ninner.jyy = 2.0\ninner.Jxx = 3\n");
    assert!(e.contains("line 3") && e.contains("did you mean `jxx`?"), "{e}");
    let e = toml_err(&format!("{INNER}[[wave]]\nfrequency_hz = 1\n[[wave]]\nfrequency = 2\n"));
    assert!(e.contains("line 7") && e.contains("table `wave[1]`") && e.contains("`frequency_hz`?"), "{e}");
}

#[test]
fn unrelated_key_gets_no_suggestion() {
    let e = toml_err(&format!("banana = 3.0\n{INNER}"));
    assert!(e.contains("unknown field `banana`") && !e.contains("did you mean"), "{e}");
}

#[test]
fn dashes_and_case_are_forgiven_in_suggestions() {
    let e = toml_err(&format!("output-every = 3\n{INNER}"));
    assert!(e.contains("did you mean `output_every`?"), "{e}");
}

#[test]
fn unknown_variant_suggests_a_value() {
    let e = toml_err(&format!("form = \"papr\"\n{INNER}"));
    assert!(e.contains("line 1, column 8: field `form`: \"papr\" is not one of the allowed values"), "{e}");
    assert!(e.contains("did you mean \"paper\"?") && e.contains("\"derived\""), "{e}");
}

#[test]
fn missing_keys_name_table_and_key() {
    let e = toml_err("[inner]\njxx = 1.0\n");
    assert!(
        e.contains("line 1, column 1: missing field `jyy` (required) in table `inner` (`inner.jyy`)"),
        "{e}"
    );
    let e = toml_err("duration = 1.0\n");
    assert!(e.contains("missing field `inner` (required) in the top-level table"), "{e}");
    let e = toml_err("");
    assert!(e.contains("the file is empty: missing field `inner`"), "{e}");
    let e = toml_err("# only a comment\n\n");
    assert!(e.contains("the file is empty"), "{e}");
}

#[test]
fn type_errors_read_well() {
    let e = toml_err("[inner]\njxx = \"a\"\njyy = 1.0\n");
    assert!(
        e.contains("line 2, column 7: field `inner.jxx`: wrong type: expected a number, found string \"a\""),
        "{e}"
    );
    let e = toml_err(&format!("output_every = 1e13\n{INNER}"));
    assert!(
        e.contains("field `output_every`: wrong type: expected a whole number >= 0") && e.contains("decimal"),
        "{e}"
    );
    let e = toml_err(&format!("output_every = -1\n{INNER}"));
    assert!(
        e.contains("field `output_every`: invalid value integer `-1`: expected a whole number >= 0"),
        "{e}"
    );
    let e = toml_err("inner = 3\n");
    assert!(e.contains("field `inner`: wrong type: expected a table, found integer `3`"), "{e}");
    let e = toml_err(&format!("form = 3\n{INNER}"));
    assert!(e.contains("field `form`: wrong type: expected a string"), "{e}");
}

#[test]
fn syntax_errors_keep_line_and_column() {
    let e = toml_err("[inner\n");
    assert!(e.contains("line 1, column 7"), "{e}");
    let e = toml_err(&format!("{INNER}[inner]\n"));
    assert!(e.contains("line 4") && e.contains("duplicate key") && e.contains("`inner`"), "{e}");
    let e = toml_err("duration = \n");
    assert!(e.contains("line 1"), "{e}");
}

#[test]
fn non_finite_numbers_parse_for_validation_to_refuse() {
    // TOML has nan and inf literals: parsing accepts them, so every validator must check.
    let d: Doc = parse_toml(&format!("duration = nan\n{INNER}"), None).unwrap();
    assert!(d.duration.unwrap().is_nan());
    let e = check::finite(Some(Path::new("run.toml")), "duration", d.duration.unwrap()).unwrap_err();
    assert_eq!(e.to_string(), "run.toml: field `duration`: must be a finite number, got NaN");
}

#[test]
fn json_errors_have_line_column_path_and_suggestion() {
    let e = json_err(r#"{"inner": {"jxx": 1.0, "jyy": 2.0}, "duraton": 1}"#);
    assert!(e.starts_with("d.json: line 1, column "), "{e}");
    assert!(e.contains("unknown field `duraton` in the top-level object; did you mean `duration`?"), "{e}");
    let e = json_err("{\"inner\": {\"jxx\": 1.0,\n \"jyyy\": 2.0}}");
    assert!(e.contains("line 2") && e.contains("object `inner`") && e.contains("`jyy`?"), "{e}");
    let e = json_err(r#"{"inner": {"jxx": 1.0}}"#);
    assert!(e.contains("missing field `jyy` (required) in object `inner`"), "{e}");
    let e = json_err(r#"{"inner": {"jxx": null, "jyy": 2.0}}"#);
    assert!(e.contains("field `inner.jxx`: wrong type: expected a number, found null"), "{e}");
    let e = json_err(r#"{"inner": {"jxx": NaN, "jyy": 2.0}}"#);
    assert!(e.contains("not valid JSON"), "{e}");
    let e = json_err(r#"{"inner": {"jxx": 1.0, "#);
    assert!(e.contains("truncated"), "{e}");
    let e = json_err("");
    assert!(e.contains("the file is empty"), "{e}");
    let e = json_err(r#"{"inner": {"jxx": 1.0, "jyy": 2.0}} trailing"#);
    assert!(e.contains("not valid JSON") && e.contains("trailing"), "{e}");
    let e = json_err(r#"{"inner": {"jxx": 1.0, "jyy": 2.0}, "wave": [{"frequency_hz": 1}, {"freq": 2}]}"#);
    assert!(e.contains("object `wave[1]`") && e.contains("`frequency_hz`?"), "{e}");
}

#[test]
fn binary_and_oversized_files_are_refused() {
    let dir = crate::io::scratch("binary");
    let bin = dir.join("garbage.toml");
    std::fs::write(&bin, b"name = \"x\"\n\xff\xfe\x00\x01").unwrap();
    let e = read_toml::<Doc>(&bin).unwrap_err().to_string();
    assert!(e.contains("garbage.toml") && e.contains("line 2, column 1") && e.contains("not UTF-8"), "{e}");
    let e = read_json::<Doc>(&bin).unwrap_err().to_string();
    assert!(e.contains("not UTF-8"), "{e}");
    let e = read_toml::<Doc>(&dir.join("missing.toml")).unwrap_err();
    assert_eq!(e.exit_code(), crate::error::exit::INPUT);
    assert!(e.to_string().contains("missing.toml") && e.to_string().contains("cannot read"), "{e}");
    let e = read_toml::<Doc>(&dir).unwrap_err();
    assert_eq!(e.exit_code(), crate::error::exit::INPUT);
    assert!(e.to_string().contains("it is a directory"), "{e}");
    let e = read_toml::<Doc>(Path::new("/dev/null")).unwrap_err();
    assert!(e.to_string().contains("/dev/null") && e.to_string().contains("not a regular file"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn closest_is_conservative() {
    let keys = ["duration", "dt", "output_every", "gimbal", "c1", "c2", "T"];
    assert_eq!(closest("durration", &keys), Some("duration"));
    assert_eq!(closest("duraton", &keys), Some("duration"));
    assert_eq!(closest("dt_s", &keys), Some("dt"));
    assert_eq!(closest("t", &keys), Some("T"));
    assert_eq!(closest("gimbel", &keys), Some("gimbal"));
    assert_eq!(closest("banana", &keys), None);
    assert_eq!(closest("x", &keys), None);
    assert_eq!(closest("", &keys), None);
}

#[test]
fn check_helpers_name_field_value_and_rule() {
    let f = Some(Path::new("g.toml"));
    let e = check::finite_vec(f, "wave.amplitude", &[1.0, f64::INFINITY]).unwrap_err().to_string();
    assert_eq!(e, "g.toml: field `wave.amplitude[1]`: must be a finite number, got inf");
    assert!(check::finite_vec(f, "x", &[0.0, -1.0]).is_ok());
    let e = check::in_range(f, "duty", 1.5, 0.0, 1.0).unwrap_err().to_string();
    assert!(e.contains("`duty`") && e.contains("[0, 1]") && e.contains("1.5"), "{e}");
    assert_eq!(check::in_range(f, "duty", 1.0, 0.0, 1.0).unwrap(), 1.0);
    assert!(check::in_range(f, "duty", f64::NAN, 0.0, 1.0).unwrap_err().to_string().contains("NaN"));
    let e = check::at_most_len(f, "gimbals", &[1, 2, 3], 2).unwrap_err().to_string();
    assert!(e.contains("`gimbals`") && e.contains("3 entries") && e.contains("at most 2"), "{e}");
    assert!(check::at_most_len(f, "gimbals", &[1, 2], 2).is_ok());
}

#[test]
fn angles_must_stay_away_from_90_deg() {
    let f = Some(Path::new("d.toml"));
    assert_eq!(crate::model::angle_deg_below_90(f, "theta_deg", 20.0).unwrap(), 20.0);
    assert_eq!(crate::model::angle_deg_below_90(f, "theta_deg", -89.9).unwrap(), -89.9);
    for bad in [90.0, -90.0, 89.99, 135.0, f64::NAN, f64::INFINITY] {
        let e = crate::model::angle_deg_below_90(f, "theta_deg", bad).unwrap_err().to_string();
        assert!(e.contains("`theta_deg`"), "{e}");
    }
    let e = crate::model::angle_deg_below_90(f, "theta_deg", 90.0).unwrap_err().to_string();
    assert!(e.contains("< 90 deg") && e.contains("got 90 deg"), "{e}");
    // Whatever the check accepts, the LPV model accepts.
    let limit = crate::model::MIN_COS_THETA.acos().to_degrees();
    for deg in [limit - 1e-9, -(limit - 1e-9), 89.9] {
        let ok = crate::model::angle_deg_below_90(f, "theta_deg", deg).unwrap();
        assert!(crate::model::check_theta("theta", ok.to_radians()).is_ok());
    }
    assert!(crate::model::angle_deg_below_90(f, "theta_deg", limit + 1e-6).is_err());
}

#[test]
fn r_matrices_must_be_symmetric_positive_definite() {
    let f = Some(Path::new("d.toml"));
    let spd = |m: DMatrix<f64>| check::symmetric_positive_definite(f, "R", &m);
    assert!(spd(DMatrix::identity(4, 4)).is_ok());
    assert!(spd(DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 2.0])).is_ok());
    let e = spd(DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 0.0, 1.0])).unwrap_err().to_string();
    assert!(e.contains("`R`") && e.contains("symmetric") && e.contains("R[0][1] = 2"), "{e}");
    let e = spd(DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0])).unwrap_err().to_string();
    assert!(e.contains("positive definite") && e.contains("-1.0"), "{e}");
    let e = spd(DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0])).unwrap_err().to_string();
    assert!(e.contains("positive definite"), "{e}");
    let e = spd(DMatrix::zeros(2, 2)).unwrap_err().to_string();
    assert!(e.contains("positive definite"), "{e}");
    let e = spd(DMatrix::from_row_slice(2, 2, &[1.0, f64::NAN, f64::NAN, 1.0])).unwrap_err().to_string();
    assert!(e.contains("`R[0][1]`") && e.contains("NaN"), "{e}");
    let e = spd(DMatrix::zeros(2, 3)).unwrap_err().to_string();
    assert!(e.contains("square") && e.contains("2 x 3"), "{e}");
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
#[allow(dead_code)]
enum NumAxis {
    One(f64),
    List(Vec<f64>),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)]
struct Grid {
    c2: NumAxis,
}

#[test]
fn untagged_enums_say_what_they_accept() {
    let e = parse_toml::<Grid>("c2 = \"many\"\n", Some(Path::new("s.toml"))).unwrap_err().to_string();
    assert!(e.contains("line 1, column 6: field `c2`: the value has none of the accepted forms"), "{e}");
    assert!(e.contains("a list of numbers"), "{e}");
}

#[test]
fn messages_without_spans_get_the_same_treatment() {
    let table: toml::Table = toml::from_str("durration = 1.0\n[inner]\njxx = 1.0\njyy = 2.0\n").unwrap();
    let e = toml::Value::Table(table).try_into::<Doc>().unwrap_err();
    let m = describe_value_error("base", e.message());
    assert!(m.starts_with("unknown field `durration` in table `base`; did you mean `duration`?"), "{m}");
    let m = describe_value_error("", "invalid type: string \"x\", expected f64");
    assert_eq!(m, "wrong type: expected a number, found string \"x\"");
}
