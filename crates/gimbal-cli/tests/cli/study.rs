//! End-to-end tests of `gimbal study` on the built binary: a study of the custom gimbal in
//! examples/ (two experiments, three controllers) whose report headless Chromium opens, and bad
//! study files refused with nothing written.

use super::{chromium, gimbal, headless, scratch, text};
use serde_json::Value;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

/// One run of examples/study-custom.toml shared by the tests: (output dir, stdout).
fn studied() -> &'static (PathBuf, String) {
    static RUN: OnceLock<(PathBuf, String)> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = scratch("custom").join("out");
        let cfg = examples().join("study-custom.toml");
        let o = gimbal(&["study", "--config", cfg.to_str().unwrap(), "--out", dir.to_str().unwrap()]);
        let (so, se) = (text(&o.stdout), text(&o.stderr));
        assert_eq!(o.status.code(), Some(0), "stderr: {se}\nstdout: {so}");
        (dir, so)
    })
}

#[test]
fn a_custom_gimbal_study_writes_its_files_and_the_frequency_view() {
    let (dir, stdout) = studied();
    for f in ["report.html", "summary.json", "design-ftb.json"] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    for e in ["paper-yaw", "custom-gimbal"] {
        for c in ["pi", "ftb", "pi-matched"] {
            assert!(dir.join(format!("{e}-{c}.csv")).is_file(), "{e}-{c}.csv missing");
        }
    }
    let s: Value = serde_json::from_str(&fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["gimbal"]["name"], "small-seeker");
    assert_eq!(s["experiments"].as_array().unwrap().len(), 2);
    assert_eq!(s["controllers"].as_array().unwrap().len(), 3);
    // every design point of every controller: 4 vertices of the design, the centre for the PIs
    assert_eq!(s["frequency"]["ftb"].as_array().unwrap().len(), 4);
    let pi = &s["frequency"]["pi"][0];
    assert_eq!(pi["label"], "centre");
    assert_eq!(pi["analysis"]["sample_rate_hz"], 2000.0);
    assert!(pi["with_delay"]["delay_samples"] == 1);
    for ax in pi["analysis"]["axes"].as_array().unwrap() {
        let fc = ax["crossover_hz"].as_f64().unwrap();
        assert!(fc > 5.0 && fc < 60.0, "PI crossover {fc} Hz");
        assert!(ax["phase_margin_deg"].as_f64().unwrap() > 30.0);
        // the base-motion frequencies of both experiments: 0.5, 3, 17 Hz
        let hz: Vec<f64> = ax["sensitivity"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x["frequency_hz"].as_f64().unwrap())
            .collect();
        assert_eq!(hz, vec![0.5, 3.0, 17.0]);
        assert!(ax["sensitivity"][0]["sensitivity_db"].as_f64().unwrap() < -10.0, "rejection at 0.5 Hz");
    }
    assert!(stdout.contains("crossover") && stdout.contains("phase margin"), "{stdout}");
}

/// Opens the report in headless Chromium with every host unresolvable: the DOM it renders has the
/// tables and figures, and nothing in it points at the network. Fails under CI=true when Chromium is
/// missing (`.ci/run` installs Debian's `chromium`); skips, saying so, elsewhere.
#[test]
fn the_study_report_renders_in_headless_chromium_without_network() {
    let Some(browser) = chromium() else { return };
    let (dir, _) = studied();
    let work = scratch("chromium");
    let common = |extra: &[String]| headless(browser, &work, &dir.join("report.html"), extra);
    let o = common(&["--dump-dom".to_string()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let dom = text(&o.stdout);
    assert!(dom.matches("<table").count() >= 6, "tables: {}", dom.matches("<table").count());
    assert!(dom.matches("<svg").count() >= 4, "figures: {}", dom.matches("<svg").count());
    for id in [
        "tab-gimbal",
        "tab-experiments",
        "tab-controllers",
        "tab-frequency",
        "fig-bode-pitch",
        "fig-bode-yaw",
    ] {
        assert!(dom.contains(&format!("id=\"{id}\"")), "{id} missing from the rendered page");
    }
    for bad in ["src=\"http", "href=\"http", "url(http", "<script src", "<link rel=\"stylesheet\""] {
        assert!(!dom.contains(bad), "the page reaches for the network: {bad}");
    }
    let png = work.join("report.png");
    let o = common(&[format!("--screenshot={}", png.display()), "--window-size=1200,4000".to_string()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let bytes = fs::read(&png).expect("a screenshot was written");
    assert!(bytes.starts_with(b"\x89PNG") && bytes.len() > 50_000, "a blank page? {} bytes", bytes.len());
}

fn refused(name: &str, study: &str, field: &str) {
    let dir = scratch(name);
    let cfg = dir.join("study.toml");
    fs::write(&cfg, study.replace("EXAMPLES", examples().canonicalize().unwrap().to_str().unwrap())).unwrap();
    let out = dir.join("out");
    let o = gimbal(&["study", "--config", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let se = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{name}: {se}");
    assert!(se.contains("study.toml") || se.contains(".toml"), "{name}: names the file: {se}");
    assert!(se.contains(field), "{name}: names `{field}`: {se}");
    let files = fs::read_dir(&out).map(|d| d.count()).unwrap_or(0);
    assert_eq!(files, 0, "{name}: nothing written");
}

#[test]
fn bad_study_files_are_refused_with_nothing_written() {
    refused(
        "unknown-kind",
        "gimbal = \"paper\"\n[[experiment]]\nbuiltin = \"paper-pitch\"\n[[controller]]\nkind = \"pid\"\n",
        "controller[0].kind",
    );
    refused(
        "other-gimbal",
        "gimbal = \"paper\"\n[[experiment]]\nbuiltin = \"paper-pitch\"\n[[controller]]\nkind = \"design\"\n\
         design = \"EXAMPLES/design-small-seeker.toml\"\n",
        "small-seeker",
    );
    refused(
        "missing-experiment",
        "gimbal = \"paper\"\n[[experiment]]\nfile = \"nowhere.toml\"\n[[controller]]\nkind = \"pi\"\nkp = 18.0\n",
        "experiment[0].file",
    );
    refused(
        "paper-on-another-gimbal",
        "gimbal = \"EXAMPLES/gimbal-custom.toml\"\n[[experiment]]\nbuiltin = \"paper-yaw\"\n[[controller]]\n\
         kind = \"pi\"\nkp = 0.3\n[paper]\n",
        "paper",
    );
    refused(
        "eq48-on-another-gimbal",
        "gimbal = \"EXAMPLES/gimbal-custom.toml\"\n[[experiment]]\nbuiltin = \"paper-yaw\"\n[[controller]]\n\
         kind = \"paper-eq48\"\n",
        "controller[0].kind",
    );
}
