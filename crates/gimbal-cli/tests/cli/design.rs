//! End-to-end tests of `gimbal design`: the default paper setting, the shipped examples, the JSON
//! it writes, and clean refusals with the documented exit codes.

use super::{gimbal, scratch, text, workspace};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

#[test]
fn default_design_prints_the_report_and_writes_a_loadable_json() {
    let dir = scratch("default");
    let out = dir.join("sub/design.json");
    let o = gimbal(&["design", "--out", out.to_str().unwrap()]);
    let (stdout, stderr) = (text(&o.stdout), text(&o.stderr));
    assert_eq!(o.status.code(), Some(0), "stderr: {stderr}");
    assert!(stderr.is_empty(), "{stderr}");
    for needle in [
        "built-in paper setting",
        "c1 = 1, c2 = 165, T = 13 s, d = 1, alpha = 0.2",
        "theta = 20 deg",
        "paper eq 48:",
        "-68.3903",
        "-132.5956",
        "CERTIFIED",
        "(41)",
        "(42) Theta_12 + Theta_21 < 0",
        "(43) Theta_44 < 0",
        "LMI Lab tmin = -",
        "A1 + B1 K1:",
        "A4 + B4 K4:",
        "wrote",
    ] {
        assert!(stdout.contains(needle), "missing '{needle}' in:\n{stdout}");
    }
    let json = fs::read_to_string(&out).unwrap();
    let d = gimbal::config::design::parse_design_json(&json, Some(&out)).expect("the written design loads");
    assert!(d.certificate.certified);
    assert_eq!(fs::read_dir(out.parent().unwrap()).unwrap().count(), 1, "no temporary file left");
}

#[test]
fn shipped_design_examples_run() {
    for (file, needle) in
        [("design-paper.toml", "feasibility mode"), ("design-min-c2.toml", "smallest certified c2")]
    {
        let cfg = workspace().join("examples").join(file);
        let o = gimbal(&["design", "--config", cfg.to_str().unwrap()]);
        let stdout = text(&o.stdout);
        assert_eq!(o.status.code(), Some(0), "{file}: {}", text(&o.stderr));
        assert!(stdout.contains(needle), "{file}: {stdout}");
    }
}

/// `examples/design-spec.toml`: d derived from the physical bounds (breakdown by cause in the
/// text and the JSON), R and c2 from the tolerance, the guaranteed peak reported and consistent
/// with the tolerance the budget assumed (docs/synthesis.md, section 13).
#[test]
fn design_to_a_specification_reports_the_budget_and_the_guaranteed_peak() {
    let dir = scratch("spec");
    let out = dir.join("design-tuned.json");
    let cfg = workspace().join("examples/design-spec.toml");
    let o = gimbal(&["design", "--config", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let stdout = text(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    for needle in
        ["disturbance budget", "coulomb", "cable", "base", "command", "model", "d^2 = T (b_el^2 + b_az^2)"]
    {
        assert!(stdout.contains(needle), "missing '{needle}' in:\n{stdout}");
    }
    assert!(stdout.contains("the certificate guarantees |e_y| <="), "{stdout}");
    // the search for the loop as it runs: what it tried, what it cost, which it chose
    for needle in ["designed to the loop as it runs", "the search:", "LMI design, max-decay", "chosen"] {
        assert!(stdout.contains(needle), "missing '{needle}' in:\n{stdout}");
    }
    assert!(
        !stdout.contains("more than the"),
        "the guarantee must lie within the budget's tolerance:\n{stdout}"
    );
    let json = fs::read_to_string(&out).unwrap();
    let d = gimbal::config::design::parse_design_json(&json, Some(&out)).expect("the written design loads");
    let b = d.budget.as_ref().expect("budget in the design JSON");
    let causes: Vec<&str> = b.terms.iter().map(|t| t.cause.as_str()).collect();
    assert_eq!(causes, ["coulomb", "cable", "base", "command", "model"]);
    assert!((b.d - d.settings.d).abs() <= 1e-12 * b.d, "the certificate's d is the budget's");
    // Table 1's Coulomb friction alone could put T (0.75^2 + ...) ~ 14 into w
    assert!(b.terms[0].energy > 13.0 && b.d2 > b.terms[0].energy);
    assert_eq!(d.settings.loop_spec, Some(gimbal::synthesis::loop_spec::LoopSpec::default()));
    assert!(
        d.loop_search.as_ref().is_some_and(|s| s.candidates.iter().any(|c| c.verdict.starts_with("chosen")))
    );
    let tol = d.tolerance.as_ref().expect("tolerance in the design JSON");
    for i in 0..2 {
        assert!(tol.guaranteed_peak_deg_s[i] <= tol.peak_error_deg_s[i], "{tol:?}");
        assert!(tol.guaranteed_peak_deg_s[i] > 0.5 * tol.peak_error_deg_s[i], "{tol:?}");
    }
}

#[test]
fn infeasible_settings_exit_2_and_bad_input_exits_1_before_any_work() {
    let dir = scratch("refuse");
    let cfg = dir.join("tight.toml");
    fs::write(&cfg, "c2 = 1.5\n").unwrap();
    let out = dir.join("never.json");
    let o = gimbal(&["design", "--config", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let stderr = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.starts_with("error: infeasible") && stderr.contains("(41)") && stderr.contains("raise c2"),
        "{stderr}"
    );
    assert!(!out.exists(), "nothing is written on error");

    fs::write(&cfg, "c2 = 0.5\n").unwrap();
    let o = gimbal(&["design", "--config", cfg.to_str().unwrap()]);
    let stderr = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("`c2`") && stderr.contains("tight.toml"), "{stderr}");

    // The output location is checked before the work: a directory as --out.
    let o = gimbal(&["design", "--out", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stdout).is_empty(), "no design was run");
    // The config itself as --out is refused.
    fs::write(&cfg, "").unwrap();
    let o = gimbal(&["design", "--config", cfg.to_str().unwrap(), "--out", cfg.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(fs::read_to_string(&cfg).unwrap(), "");
}

/// An infeasible pole region ends as infeasible (exit 2) through the command line, naming the two
/// requirements that conflict (a decay rate of 10 1/s cannot fit in a disk of radius 5 rad/s).
#[test]
fn infeasible_pole_region_exits_2_naming_the_conflicting_requirements() {
    let dir = scratch("pole-region");
    let cfg = dir.join("region.toml");
    fs::write(&cfg, "[stability]\ndecay_rate = 10.0\n[pole_region]\nmax_frequency = 5.0\n").unwrap();
    let out = dir.join("never.json");
    let o = gimbal(&["design", "--config", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let stderr = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.starts_with("error: infeasible") && stderr.contains("Requirements in conflict"),
        "{stderr}"
    );
    assert!(stderr.contains("pole-region disk") && stderr.contains("decay rate"), "{stderr}");
    assert!(!out.exists(), "nothing is written on error");
}

/// `min-gamma` through the command line: the JSON carries gamma, its minimum and the pole region
/// as certified (absent parts null), and loads again (the loader re-verifies every block).
#[test]
fn min_gamma_design_writes_gamma_and_the_pole_region_into_the_certificate() {
    let dir = scratch("min-gamma");
    let cfg = dir.join("mg.toml");
    fs::write(&cfg, "mode = \"min-gamma\"\ngain_bound = 400.0\n[pole_region]\nsample_rate_hz = 1000.0\n")
        .unwrap();
    let out = dir.join("design.json");
    let o = gimbal(&["design", "--config", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let stdout = text(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(
        stdout.contains("L2 gain from w (N m) to z = x[1, 3]") && stdout.contains("|lambda| <= 314.159"),
        "{stdout}"
    );
    let json = fs::read_to_string(&out).unwrap();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let c = &v["certificate"];
    let (g, gmin) = (c["gamma"].as_f64().unwrap(), c["gamma_min"].as_f64().unwrap());
    assert!((g / gmin - 1.1).abs() < 1e-12, "deployed at the default back-off: {g} {gmin}");
    let pr = &c["pole_region"];
    assert!(pr["decay_rate"].is_null() && pr["min_damping"].is_null(), "{pr}");
    assert!(
        (pr["max_frequency"].as_f64().unwrap() - 2.0 * std::f64::consts::PI * 1000.0 / 20.0).abs() < 1e-9
    );
    for key in ["X", "L", "Q1", "Q2", "lambda1", "lambda2", "lambda3"] {
        assert!(!c[key].is_null(), "certificate.{key}");
    }
    gimbal::config::design::parse_design_json(&json, Some(&out)).expect("the written design loads");
    // A tampered gamma is refused by the loader.
    let bad =
        json.replacen(&format!("\"gamma\": {}", serde_json::to_string(&g).unwrap()), "\"gamma\": 1e-6", 1);
    assert_ne!(bad, json);
    let e = gimbal::config::design::parse_design_json(&bad, Some(&out)).unwrap_err().to_string();
    assert!(e.contains("certificate"), "{e}");
}

// ---- `gimbal designer` (docs/designer.md) ----

/// Writes the designer page into a fresh directory; `None` if this gimbal was built without the
/// WebAssembly module, which only a build without the wasm step may do (CI builds it: under
/// CI=true a missing module fails the test).
fn designer_page(name: &str) -> Option<(PathBuf, String)> {
    let dir = scratch(name);
    let o = gimbal(&["designer", "--offline", "--out", dir.to_str().unwrap()]);
    let (stdout, stderr) = (text(&o.stdout), text(&o.stderr));
    if o.status.code() == Some(1) && stderr.contains("without the designer's WebAssembly module") {
        assert!(std::env::var("CI").is_err(), "CI must build the designer's module first: {stderr}");
        eprintln!("skipped: {stderr}");
        return None;
    }
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    assert!(stdout.starts_with("wrote ") && stdout.contains("designer.html"), "{stdout}");
    let page = dir.join("designer.html");
    let html = fs::read_to_string(&page).unwrap();
    Some((page, html))
}

#[test]
fn designer_writes_one_self_contained_page_that_never_builds_markup_from_values() {
    let Some((_, html)) = designer_page("page") else { return };
    assert!(html.starts_with("<!DOCTYPE html>"));
    // One file: the module and the scripts inlined, nothing fetched.
    for needle in ["id=\"wasm\"", "id=\"worker-src\"", "id=\"presets\"", "Content-Security-Policy"] {
        assert!(html.contains(needle), "{needle}");
    }
    for banned in ["http://", "https://", " src=", "@import", "url("] {
        let hits: Vec<&str> = html.matches(banned).collect();
        // the SVG namespace is the one URL, and it is a name, not a fetch
        let allowed =
            if banned == "http://" { html.matches("http://www.w3.org/2000/svg").count() } else { 0 };
        assert_eq!(hits.len(), allowed, "{banned} in the page");
    }
    // Values reach the page as text only: no markup sinks in the scripts.
    for sink in ["innerHTML", "outerHTML", "insertAdjacentHTML", "document.write", "eval(", "new Function"] {
        assert!(!html.contains(sink), "{sink} in the page");
    }
    // Every key of every shipped preset is a field of the page.
    let presets = &html[html.find("id=\"presets\">").unwrap() + 13..];
    let presets: serde_json::Value =
        serde_json::from_str(&presets[..presets.find("</script>").unwrap()]).unwrap();
    let fields = &html[html.find("id=\"fields\">").unwrap() + 12..];
    let fields: serde_json::Value =
        serde_json::from_str(&fields[..fields.find("</script>").unwrap()]).unwrap();
    let fields: Vec<&str> = fields.as_array().unwrap().iter().map(|f| f["key"].as_str().unwrap()).collect();
    let schema: Vec<&str> = gimbal::config::design::design_keys().iter().map(|k| k.key).collect();
    assert_eq!(fields, schema, "the page's fields are the design file's keys");
    for p in presets.as_array().unwrap() {
        for key in p["values"].as_object().unwrap().keys() {
            assert!(fields.contains(&key.as_str()), "preset {}: no field for {key}", p["name"]);
        }
    }
    // A second run replaces the page atomically and leaves nothing else behind.
    let dir = scratch("page");
    for _ in 0..2 {
        let o = gimbal(&["designer", "--offline", "--out", dir.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(0));
    }
    let mut names: Vec<String> =
        fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    // the page and the list of the files this command owns there (gimbal::io::OutputDir)
    assert_eq!(names, [".gimbal-outputs", "designer.html"]);
    let o = gimbal(&["designer", "--offline", "--out", "/proc/version"]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
}

/// The relative difference of two equally shaped JSON number trees, at most.
fn max_rel_diff(a: &serde_json::Value, b: &serde_json::Value) -> f64 {
    match (a, b) {
        (serde_json::Value::Array(x), serde_json::Value::Array(y)) => {
            assert_eq!(x.len(), y.len());
            x.iter().zip(y).map(|(p, q)| max_rel_diff(p, q)).fold(0.0, f64::max)
        }
        _ => {
            let (p, q) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            (p - q).abs() / p.abs().max(q.abs()).max(1e-300)
        }
    }
}

/// The keys of every object in a JSON tree, by path, to compare two documents' layout.
fn layout(v: &serde_json::Value, path: &str, out: &mut Vec<String>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                out.push(format!("{path}.{k}"));
                layout(x, &format!("{path}.{k}"), out);
            }
        }
        serde_json::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                layout(x, &format!("{path}[{i}]"), out);
            }
        }
        _ => {}
    }
}

/// The CLI on the page's own settings: `gimbal design --config designer.toml [--out design.json]`
/// in `dir`; returns (exit code, stderr, design JSON if written).
fn cli_on(dir: &Path, toml: &str) -> (Option<i32>, String, Option<serde_json::Value>) {
    fs::write(dir.join("designer.toml"), toml).unwrap();
    let _ = fs::remove_file(dir.join("design.json"));
    let o = Command::new(env!("CARGO_BIN_EXE_gimbal"))
        .args(["design", "--config", "designer.toml", "--out", "design.json"])
        .current_dir(dir)
        .output()
        .unwrap();
    let json = fs::read_to_string(dir.join("design.json")).ok().map(|t| serde_json::from_str(&t).unwrap());
    (o.status.code(), text(&o.stderr), json)
}

/// The page's design JSON against the CLI's for the same settings: the same layout, the same
/// settings, gains equal to 1e-9 relative (the WebAssembly build's libm differs from the native
/// one in the last bits: docs/designer.md).
fn same_design(dir: &Path, what: &str, shot: &serde_json::Value) {
    same_design_to(dir, what, shot, 1e-9);
}

/// [`same_design`] with the gains' tolerance `tol` (relative).
fn same_design_to(dir: &Path, what: &str, shot: &serde_json::Value, tol: f64) {
    assert_eq!(shot["status"], "certified", "{what}: {shot}");
    assert!(shot["verdict"].as_str().unwrap().starts_with("certified"), "{what}");
    let page: serde_json::Value = serde_json::from_str(shot["design_json"].as_str().unwrap()).unwrap();
    let (code, stderr, cli) = cli_on(dir, shot["design_toml"].as_str().unwrap());
    assert_eq!(code, Some(0), "{what}: {stderr}");
    let cli = cli.unwrap();
    let (mut a, mut b) = (Vec::new(), Vec::new());
    layout(&page, "", &mut a);
    layout(&cli, "", &mut b);
    assert_eq!(a, b, "{what}: the same keys");
    let rel = max_rel_diff(&page["gains"], &cli["gains"]);
    let alpha = max_rel_diff(&page["settings"]["alpha"], &cli["settings"]["alpha"]);
    let c2 = max_rel_diff(&page["certificate"]["c2"], &cli["certificate"]["c2"]);
    assert!(
        rel <= tol,
        "{what}: gains differ by {rel:e} relative (alpha by {alpha:e}, certified c2 by {c2:e})"
    );
    eprintln!("{what}: gains differ by {rel:.2e} relative (alpha by {alpha:.2e}, certified c2 by {c2:.2e})");
    assert_eq!(page["settings"]["mode"], cli["settings"]["mode"]);
    assert_eq!(page["certificate"]["certified"], true);
    assert_eq!(
        page["certificate"]["conditions"].as_array().unwrap().len(),
        cli["certificate"]["conditions"].as_array().unwrap().len()
    );
}

/// The browser test (docs/designer.md): the page in Debian's headless Chromium, driven over the
/// DevTools protocol by tests/designer/browser.mjs (Node, no packages). .ci/run installs chromium
/// and runs it:
/// `cargo test -p gimbal-cli --test cli -- --ignored designer_in_chromium`
#[test]
#[ignore = "needs chromium and node: .ci/run runs it"]
fn designer_in_chromium() {
    let (page, _) = designer_page("chromium").expect("the designer's module must be built for this test");
    in_chromium(page.to_str().unwrap(), "designer.png", 1e-2);
}

/// The same browser test on the page `gimbal designer` serves (the default build: no
/// WebAssembly), whose engine is the native library: its designs are the CLI's to the last bit
/// but the solve time, the min-c2 preset included.
/// `cargo test -p gimbal-cli --test cli -- --ignored designer_served_in_chromium --nocapture`
#[test]
#[ignore = "needs chromium and node: .ci/run runs it"]
fn designer_served_in_chromium() {
    let s = Served::start();
    in_chromium(&s.url(), "designer-served.png", 1e-9);
    let log = s.stderr.lock().unwrap().clone();
    assert!(!log.contains("refused"), "the page's own requests are never refused: {log}");
}

/// Runs tests/designer/browser.mjs on `page` (a file or the served URL) and checks what the page
/// showed against the CLI; `preset_tol` is the min-c2 preset's tolerance on the gains.
fn in_chromium(page: &str, shot: &str, preset_tol: f64) {
    let chromium = std::env::var("CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into());
    assert!(Path::new(&chromium).exists(), "no {chromium}: apt-get install chromium (or set CHROMIUM)");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/designer/browser.mjs");
    let shot_png = Path::new(env!("CARGO_TARGET_TMPDIR")).join(shot);
    let o = Command::new("node")
        .arg(&script)
        .args([&chromium, page, shot_png.to_str().unwrap()])
        .output()
        .expect("node must be installed");
    let report: serde_json::Value = serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("{e}: {} {}", text(&o.stdout), text(&o.stderr)));
    assert!(report["error"].is_null(), "{}\n{}", report["error"].as_str().unwrap_or(""), text(&o.stderr));
    let sc = &report["scenarios"];
    let cli_dir = scratch(&format!("chromium-cli-{shot}"));

    // A design from the query string: certified, its JSON the CLI's; responses and tables shown.
    let q = &sc["query"];
    assert!(q["design_toml"].as_str().unwrap().contains("c2 = 120\n"), "{q}");
    assert!(q["design_toml"].as_str().unwrap().contains("alpha = 0.3\n"), "{q}");
    same_design(&cli_dir, "query", q);
    assert_eq!(q["plots"], 4, "tracking and coupling, both experiments");
    assert_eq!(q["iae_rows"], 12, "IAE, ISE, max for tracking and coupling, both experiments");
    assert!(q["margins"].as_u64().unwrap() > 4 && q["poles"].as_u64().unwrap() >= 16);
    eprintln!(
        "{shot}: first certified verdict and design JSON {} ms after the request",
        q["first_verdict_ms"]
    );

    // Every key of the design file is a field, in the schema's order.
    let schema: Vec<&str> = gimbal::config::design::design_keys().iter().map(|k| k.key).collect();
    let fields: Vec<&str> = q["fields"].as_array().unwrap().iter().map(|f| f.as_str().unwrap()).collect();
    assert_eq!(fields, schema, "the page's fields against the design file's keys");

    // The frontier: IAE against crossover and torque, the margins of 3 controllers x 2 axes, the
    // guaranteed against the measured peak of both channels.
    assert_eq!(q["frontier_plots"], 2, "{}", q["frontier_text"]);
    assert_eq!(q["loops_rows"], 6, "{}", q["frontier_text"]);
    assert_eq!(q["peaks_rows"], 2, "{}", q["frontier_text"]);

    // The link round-trips: the same settings, the same design.
    let r = &sc["roundtrip"];
    assert_eq!(r["status"], "certified", "{r}");
    for line in [
        "R = [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 2, 0], [0, 0, 0, 1]]\n",
        "outputs = [1, 3]\n",
        "max_iter = 150\n",
    ] {
        assert!(r["design_toml"].as_str().unwrap().contains(line), "{line}: {}", r["design_toml"]);
    }
    assert_eq!(r["again"]["design_toml"], r["design_toml"], "{}", r["share_url"]);
    assert_eq!(r["again"]["share_url"], r["share_url"]);
    // (offline: the libm of wasm32 against the native one, as for the preset)
    same_design_to(&cli_dir, "roundtrip", r, preset_tol);

    // Changing a control re-runs the design.
    for (what, key, value) in [("changed", "c2", "150"), ("changed_again", "alpha", "0.25")] {
        let s = &sc[what];
        assert!(s["designs"].as_u64().unwrap() > q["designs"].as_u64().unwrap(), "re-designed: {s}");
        assert!(s["design_toml"].as_str().unwrap().contains(&format!("{key} = {value}\n")));
        same_design(&cli_dir, what, s);
    }
    assert_ne!(sc["changed"]["design_json"], q["design_json"]);

    // An infeasible setting says so, as the CLI does (exit 2).
    let s = &sc["infeasible"];
    assert_eq!(s["status"], "infeasible", "{s}");
    assert!(s["verdict"].as_str().unwrap().starts_with("infeasible"), "{s}");
    let (code, stderr, _) = cli_on(&cli_dir, s["design_toml"].as_str().unwrap());
    assert_eq!(code, Some(2));
    assert_eq!(stderr.trim_end(), format!("error: {}", s["verdict"].as_str().unwrap()));

    // A bad value is marked at its field with the CLI's message.
    for (what, field) in [("bad", "c2"), ("bad_alpha", "alpha")] {
        let s = &sc[what];
        assert_eq!(s["status"], "input", "{what}: {s}");
        let msg =
            s["field_errors"][field].as_str().unwrap_or_else(|| panic!("{what}: no error at {field}: {s}"));
        let (code, stderr, _) = cli_on(&cli_dir, s["design_toml"].as_str().unwrap());
        assert_eq!(code, Some(1));
        assert_eq!(stderr.trim_end(), format!("error: {msg}"), "{what}");
    }

    // A script-injection link shows a field error and runs nothing.
    let s = &sc["injection"];
    assert_eq!(s["status"], "input", "{s}");
    let msg = s["field_errors"]["c2"].as_str().unwrap_or_else(|| panic!("no error at c2: {s}"));
    assert!(msg.contains("<img src=x onerror=alert(1)>"), "the value is shown as text: {msg}");
    let (_, stderr, _) = cli_on(&cli_dir, s["design_toml"].as_str().unwrap());
    assert_eq!(stderr.trim_end(), format!("error: {msg}"));
    let s2 = &sc["injection2"];
    assert_eq!(s2["status"], "input", "{s2}");
    assert!(
        s2["notice"].as_str().unwrap().contains("<b onmouseover=alert(3)>"),
        "an unknown key, as text: {s2}"
    );
    for snap in [s, &s["after"], s2, &s2["after"]] {
        assert_eq!(snap["imgs"], 0, "no element made from the link: {snap}");
        assert_eq!(snap["foreign"], 0, "no element made from the link: {snap}");
        assert_eq!(snap["pwned"], false);
        assert_eq!(snap["scripts"], sc["query"]["scripts"], "no script added");
    }
    assert_eq!(report["dialogs"].as_array().unwrap().len(), 0, "{}", report["dialogs"]);

    // Fixing the value clears the error.
    let s = &sc["bad_fixed"];
    assert_eq!(s["status"], "certified", "{s}");
    assert_eq!(s["field_errors"].as_object().unwrap().len(), 0, "{s}");

    // A panic in the module is an error message, and the page keeps working.
    let s = &sc["panic"];
    assert_eq!(s["status"], "panic", "{s}");
    assert!(s["verdict"].as_str().unwrap().contains("deliberate panic"), "{s}");
    same_design(&cli_dir, "after_panic", &sc["after_panic"]);

    // A shipped example as a preset.
    // min-c2 optimises c2, not the gains: at the optimum they are not unique, and the last bits of
    // libm move the solver to another optimal point. alpha and the certified c2 agree (measured:
    // equal, and 5e-11), the gains by 2.3e-4 (docs/designer.md).
    same_design_to(&cli_dir, "preset", &sc["preset"], preset_tol);
    assert!(sc["preset"]["design_toml"].as_str().unwrap().contains("mode = \"min-c2\""));

    assert_eq!(report["console_errors"].as_array().unwrap().len(), 0, "{}", report["console_errors"]);
    // The times are measured, not asserted (docs/designer.md quotes them).
    eprintln!("designer timings (ms): {}", report["timings"]);
    eprintln!("screenshot: {}", shot_png.display());
}

// ---- `gimbal designer` served over loopback (the default, docs/designer.md) ----

/// A running `gimbal designer --no-browser`, stopped (Ctrl-C) when dropped.
struct Served {
    child: std::process::Child,
    port: u16,
    secret: String,
    stderr: std::sync::Arc<std::sync::Mutex<String>>,
}

impl Served {
    fn start() -> Served {
        use std::io::BufRead;
        let mut child = Command::new(env!("CARGO_BIN_EXE_gimbal"))
            .args(["designer", "--no-browser"])
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let mut out = std::io::BufReader::new(child.stdout.take().unwrap());
        let mut line = String::new();
        out.read_line(&mut line).unwrap();
        let url =
            line.trim().strip_prefix("gimbal designer: ").unwrap_or_else(|| panic!("{line}")).to_string();
        let rest = url.strip_prefix("http://127.0.0.1:").unwrap_or_else(|| panic!("{url}"));
        let (port, secret) = rest.split_once("/?key=").unwrap();
        let stderr = std::sync::Arc::new(std::sync::Mutex::new(String::new()));
        let (mut err, log) = (child.stderr.take().unwrap(), stderr.clone());
        std::thread::spawn(move || {
            let mut buf = [0u8; 4096];
            while let Ok(n) = std::io::Read::read(&mut err, &mut buf) {
                if n == 0 {
                    break;
                }
                log.lock().unwrap().push_str(&String::from_utf8_lossy(&buf[..n]));
            }
        });
        // keep reading stdout so that the server never blocks on it
        std::thread::spawn(move || std::io::copy(&mut out, &mut std::io::sink()));
        Served { child, port: port.parse().unwrap(), secret: secret.to_string(), stderr }
    }

    fn url(&self) -> String {
        format!("http://127.0.0.1:{}/?key={}", self.port, self.secret)
    }

    /// Sends `raw` bytes as one request; returns (status, headers, body).
    fn raw(&self, raw: &[u8]) -> (u16, String, String) {
        use std::io::{Read, Write};
        let mut s = std::net::TcpStream::connect(("127.0.0.1", self.port)).unwrap();
        s.set_read_timeout(Some(std::time::Duration::from_secs(60))).unwrap();
        // the server may answer (and close) before it has read all of an oversized request
        let _ = s.write_all(raw);
        let mut out = Vec::new();
        let _ = s.read_to_end(&mut out);
        let text = String::from_utf8_lossy(&out).into_owned();
        let (head, body) = text.split_once("\r\n\r\n").unwrap_or_else(|| panic!("no answer: {text:?}"));
        let status = head.split(' ').nth(1).unwrap().parse().unwrap();
        (status, head.to_string(), body.to_string())
    }

    /// A request with the given method, target, headers (Host added unless given) and body.
    fn request(
        &self,
        method: &str,
        target: &str,
        headers: &[(&str, &str)],
        body: &str,
    ) -> (u16, String, String) {
        let mut r = format!("{method} {target} HTTP/1.1\r\n");
        if !headers.iter().any(|(k, _)| k.eq_ignore_ascii_case("host")) {
            r.push_str(&format!("Host: 127.0.0.1:{}\r\n", self.port));
        }
        for (k, v) in headers {
            r.push_str(&format!("{k}: {v}\r\n"));
        }
        if !body.is_empty() || method == "POST" {
            r.push_str(&format!("Content-Length: {}\r\n", body.len()));
        }
        r.push_str("\r\n");
        r.push_str(body);
        self.raw(r.as_bytes())
    }

    /// The server's log once it holds `needle` (it is written just after the answer), or as it
    /// is after 10 s.
    fn log_with(&self, needle: &str) -> String {
        let t0 = std::time::Instant::now();
        loop {
            let log = self.stderr.lock().unwrap().clone();
            if log.contains(needle) || t0.elapsed().as_secs() >= 10 {
                return log;
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
    }

    fn api(&self, body: &str) -> (u16, String, String) {
        self.request(
            "POST",
            &format!("/api?key={}", self.secret),
            &[("Content-Type", "application/json")],
            body,
        )
    }
}

impl Drop for Served {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

#[test]
fn designer_serves_its_page_with_the_native_engine_and_refuses_everyone_else() {
    let s = Served::start();
    let me = format!("127.0.0.1:{}", s.port);
    // The page: every design key a field, the shipped presets' keys among them.
    let (code, head, page) = s.request("GET", &format!("/?key={}", s.secret), &[], "");
    assert_eq!(code, 200, "{head}");
    assert!(
        head.contains("Content-Security-Policy") && head.contains("Referrer-Policy: no-referrer"),
        "{head}"
    );
    assert!(page.starts_with("<!DOCTYPE html>") && page.contains(r#"{"kind": "server"}"#));
    let fields = &page[page.find("id=\"fields\">").unwrap() + 12..];
    let fields: serde_json::Value =
        serde_json::from_str(&fields[..fields.find("</script>").unwrap()]).unwrap();
    let page_keys: Vec<&str> =
        fields.as_array().unwrap().iter().map(|f| f["key"].as_str().unwrap()).collect();
    let schema: Vec<&str> = gimbal::config::design::design_keys().iter().map(|k| k.key).collect();
    assert_eq!(page_keys, schema, "the page's fields are the design file's keys");
    for sink in ["innerHTML", "outerHTML", "insertAdjacentHTML", "document.write", "eval(", "new Function"] {
        assert!(!page.contains(sink), "{sink} in the page");
    }

    // A design: the CLI's, bit for bit but the solve time (the same native code).
    let (code, _, body) = s.api(r#"{"op": "design", "toml": "c2 = 120\nalpha = 0.3\n"}"#);
    assert_eq!(code, 200, "{body}");
    let a: serde_json::Value = serde_json::from_str(&body).unwrap();
    assert_eq!(a["status"], "certified", "{a}");
    let mut served: serde_json::Value = serde_json::from_str(a["design_json"].as_str().unwrap()).unwrap();
    let dir = scratch("served");
    let (code, stderr, cli) = cli_on(&dir, "c2 = 120\nalpha = 0.3\n");
    assert_eq!(code, Some(0), "{stderr}");
    let mut cli = cli.unwrap();
    for d in [&mut served, &mut cli] {
        d["solver"]["solve_time_s"] = serde_json::Value::Null;
    }
    assert_eq!(served, cli);
    // The loops and an experiment answer too.
    let req = serde_json::json!({ "op": "loops", "design_json": a["design_json"] }).to_string();
    let (code, _, body) = s.api(&req);
    assert_eq!(code, 200);
    assert!(body.contains("\"status\":\"ok\"") && body.contains("pi-matched"), "{body}");

    // Refusals: HTTP 403, logged, the secret never in the log.
    let wrong_secret = format!("/?key={}", "0".repeat(32));
    // (what, request target, headers, what the log says)
    type Case<'a> = (&'a str, String, Vec<(&'a str, String)>, &'a str);
    let refusals: Vec<Case> = vec![
        ("no secret", "/".into(), vec![], "no secret"),
        ("wrong secret", wrong_secret, vec![], "wrong secret"),
        (
            "wrong Host",
            format!("/?key={}", s.secret),
            vec![("Host", format!("evil.example:{}", s.port))],
            "Host",
        ),
        ("no Host", format!("/?key={}", s.secret), vec![("Host", String::new())], "Host"),
        (
            "another origin",
            format!("/api?key={}", s.secret),
            vec![("Origin", "http://evil.example".into())],
            "another origin",
        ),
    ];
    for (what, target, headers, logged) in &refusals {
        let headers: Vec<(&str, &str)> = headers.iter().map(|(k, v)| (*k, v.as_str())).collect();
        let method = if target.starts_with("/api") { "POST" } else { "GET" };
        let (code, _, body) = s.request(method, target, &headers, if method == "POST" { "{}" } else { "" });
        assert_eq!(code, 403, "{what}: {body}");
        assert!(body.starts_with("forbidden: "), "{what}: {body}");
        let log = s.log_with(logged);
        assert!(log.contains(logged) && log.contains("(HTTP 403)"), "{what} not logged: {log}");
    }
    // the page's own origin is welcome
    let (code, _, _) =
        s.request("GET", &format!("/?key={}", s.secret), &[("Origin", &format!("http://{me}"))], "");
    assert_eq!(code, 200);

    // Oversized and malformed requests: a clear error each, and the server goes on.
    let key = format!("/api?key={}", s.secret);
    let big = format!("POST {key} HTTP/1.1\r\nHost: {me}\r\nContent-Length: 100000000\r\n\r\n{{}}");
    let (code, _, body) = s.raw(big.as_bytes());
    assert!(code == 413 && body.contains("at most"), "{code} {body}");
    let long_head =
        format!("GET /?key={} HTTP/1.1\r\nHost: {me}\r\nX-Pad: {}\r\n\r\n", s.secret, "a".repeat(40_000));
    let (code, _, body) = s.raw(long_head.as_bytes());
    assert!(code == 431 && body.contains("larger than"), "{code} {body}");
    let (code, _, body) = s.raw(b"\x16\x03\x01 garbage that is no HTTP\r\n\r\n");
    assert!(code == 400 && body.contains("malformed"), "{code} {body}");
    let (code, _, body) = s.api("not json");
    assert!(code == 400 && body.contains("not JSON"), "{code} {body}");
    let (code, _, body) = s.api(r#"{"op": "design", "toml": 1}"#);
    assert!(code == 400 && body.contains("bad request"), "{code} {body}");
    let chunked = format!(
        "POST {key} HTTP/1.1\r\nHost: {me}\r\nTransfer-Encoding: chunked\r\n\r\n2\r\n{{}}\r\n0\r\n\r\n"
    );
    let (code, _, _) = s.raw(chunked.as_bytes());
    assert_eq!(code, 411);
    let (code, _, _) = s.request("DELETE", &key, &[], "");
    assert_eq!(code, 405);
    let (code, _, body) = s.api(r#"{"op": "test-panic"}"#);
    assert!(code == 500 && body.contains("deliberate panic"), "{code} {body}");
    let (code, _, body) = s.api(r#"{"op": "design", "toml": ""}"#);
    assert!(code == 200 && body.contains("\"status\":\"certified\""), "still serving after all that: {body}");
    let log = s.stderr.lock().unwrap().clone();
    assert!(!log.contains(&s.secret), "the secret is never logged: {log}");
    assert!(!log.contains("panicked") || log.contains("deliberate panic"), "{log}");

    // Ctrl-C stops it.
    let mut s = s;
    let pid = s.child.id().to_string();
    let ok = Command::new("kill").args(["-INT", &pid]).status().unwrap();
    assert!(ok.success());
    let t0 = std::time::Instant::now();
    loop {
        if let Some(status) = s.child.try_wait().unwrap() {
            assert!(!status.success() || status.code() == Some(0), "{status}");
            break;
        }
        assert!(t0.elapsed().as_secs() < 30, "still running 30 s after SIGINT");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let _ = s.url();
}
