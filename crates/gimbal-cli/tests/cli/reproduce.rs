//! End-to-end tests of `gimbal reproduce` on the built binary: the files and the JSON keys it
//! promises, the tables it prints, the report's self-containment, clean failure on a bad `--out`,
//! and (when Chromium is installed) that the report renders.

use super::{chromium, gimbal, headless, scratch, text, workspace};
use serde_json::Value;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

const EXPERIMENTS: [&str; 2] = ["paper-pitch", "paper-yaw"];
const CONTROLLERS: [&str; 9] = [
    "pi",
    "pi-matched",
    "ftb",
    "ftb-eq48",
    "ftb-tuned",
    "pi-matched-tuned",
    "pi-best",
    "pi-best-comp",
    "ftb-comp",
];

/// One `gimbal reproduce` run shared by the tests of this file: (output dir, stdout).
fn reproduced() -> &'static (PathBuf, String) {
    static RUN: OnceLock<(PathBuf, String)> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = scratch("full").join("out");
        let o = gimbal(&["reproduce", "--out", dir.to_str().unwrap()]);
        let (stdout, stderr) = (text(&o.stdout), text(&o.stderr));
        assert_eq!(o.status.code(), Some(0), "stderr: {stderr}\nstdout: {stdout}");
        assert!(stderr.is_empty(), "{stderr}");
        (dir, stdout)
    })
}

fn summary() -> Value {
    let (dir, _) = reproduced();
    serde_json::from_str(&fs::read_to_string(dir.join("summary.json")).unwrap())
        .expect("summary.json is JSON")
}

#[test]
fn writes_every_promised_file() {
    let (dir, stdout) = reproduced();
    let mut expected: Vec<String> = vec![
        "summary.json".into(),
        "design.json".into(),
        "design-tuned.json".into(),
        "design-ftb-comp.json".into(),
        "report.html".into(),
    ];
    for e in EXPERIMENTS {
        for c in CONTROLLERS {
            expected.push(format!("{e}-{c}.csv"));
        }
        for c in ["pi", "ftb-eq48"] {
            expected.push(format!("{e}-no-coulomb-{c}.csv"));
        }
    }
    let mut found: Vec<String> =
        fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    found.sort();
    expected.sort();
    // the list of what gimbal wrote there (io::OWNED_LIST), beside the promised files
    assert!(found.iter().any(|f| f == ".gimbal-outputs"), "{found:?}");
    found.retain(|f| f != ".gimbal-outputs");
    assert_eq!(found, expected, "exactly the promised files, no temporary leftovers");
    assert!(stdout.contains(&format!("wrote {} files", expected.len())), "{stdout}");
    // CSV: the closed-loop header and 13 001 rows (13 s, a row every 1 ms).
    let csv = fs::read_to_string(dir.join("paper-pitch-ftb.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("t,psi,theta,psi_dot,theta_dot,w_ex,w_ey,w_ez,w_ax,w_ay,w_az,e_y,e_z,cmd_y,cmd_z,u_el,u_az,xRx")
    );
    assert_eq!(lines.count(), 13_001);
    let design: Value = serde_json::from_str(&fs::read_to_string(dir.join("design.json")).unwrap()).unwrap();
    assert!(design.get("gains").is_some_and(|g| g.as_array().is_some_and(|a| a.len() == 4)), "{design}");
    assert_eq!(design["format"].as_str(), Some("gimbal-design"));
}

#[test]
fn summary_has_the_required_keys() {
    let s = summary();
    for e in EXPERIMENTS {
        for c in CONTROLLERS {
            for ch in ["tracking", "coupling"] {
                for k in ["iae", "ise", "max_abs"] {
                    let v = &s["experiments"][e][c][ch][k];
                    assert!(
                        v.as_f64().is_some_and(|x| x.is_finite() && x >= 0.0),
                        "experiments.{e}.{c}.{ch}.{k} = {v}"
                    );
                }
            }
        }
        for c in ["ftb", "ftb-eq48", "ftb-tuned"] {
            let x = &s["experiments"][e][c]["max_xRx"];
            assert!(
                x.as_f64().is_some_and(|x| x > 0.0 && x.is_finite()),
                "experiments.{e}.{c}.max_xRx = {x}"
            );
        }
    }
    assert_eq!(s["settings"]["c2"].as_f64(), Some(165.0));
    assert_eq!(s["settings"]["c1"].as_f64(), Some(1.0));
    assert!(s["gimbal_version"].as_str().is_some());
    assert!(s["design"]["gains"].is_array());
    assert!(s["published"]["paper-pitch"]["tracking"]["pi"]["iae"].as_f64() == Some(0.01881));
    assert!(s["sensitivity"]["no-coulomb"]["paper-yaw"]["ftb-eq48"]["tracking"]["iae"].is_f64());
    assert_eq!(s["design"]["certified"].as_bool(), Some(true), "the synthesised design is certified");
    // Values in rad/s units: the peak errors are well below 1 rad/s, the tracking IAE a few
    // hundredths of a rad.
    let iae = s["experiments"]["paper-pitch"]["pi"]["tracking"]["iae"].as_f64().unwrap();
    assert!(iae > 1e-3 && iae < 1.0, "{iae}");
}

/// `ftb-tuned` (examples/design-spec.toml: the engineering specification of issue #21, 1 kHz, one
/// sample of delay, PM >= 45 deg, GM >= 6 dB, 2 N m) against the paper's PI, the PI matched to it
/// and pi-best, on the nonlinear plant with Table 1's friction. Measured 2026-12-20 (`gimbal
/// reproduce`): tuned / pi-best 1.022 (pitch tracking), 1.056 (pitch experiment's yaw coupling),
/// 1.036 (yaw tracking), 1.029 (yaw experiment's pitch coupling), asserted at most 1.1 (the
/// target); tuned / PI 0.016-0.068, asserted below 0.45; tuned / matched PI 0.28-0.53, below 1.
#[test]
fn the_tuned_design_is_near_pi_best_under_its_own_certificate() {
    let s = summary();
    for e in EXPERIMENTS {
        let tuned = &s["experiments"][e]["ftb-tuned"];
        let pi = &s["experiments"][e]["pi"];
        let matched = &s["experiments"][e]["pi-matched-tuned"];
        let best = &s["experiments"][e]["pi-best"];
        for ch in ["tracking", "coupling"] {
            let (t, p, m, b) = (
                tuned[ch]["iae"].as_f64().unwrap(),
                pi[ch]["iae"].as_f64().unwrap(),
                matched[ch]["iae"].as_f64().unwrap(),
                best[ch]["iae"].as_f64().unwrap(),
            );
            assert!(t < 0.45 * p, "{e} {ch}: tuned IAE {t} against the PI's {p}: more than 0.45 of it");
            assert!(t < m, "{e} {ch}: tuned / matched PI = {}", t / m);
            assert!(t <= 1.1 * b, "{e} {ch}: tuned / pi-best = {} (target 1.1)", t / b);
        }
        // the peak guarantee for amplitude-bounded disturbances (rad/s) holds the measured peaks
        let pb = tuned["peak_bound"].as_array().expect("experiments.<exp>.ftb-tuned.peak_bound");
        for (i, ch) in ["pitch", "yaw"].iter().enumerate() {
            let measured = tuned["metrics"][ch]["max_abs"].as_f64().unwrap();
            let bound = pb[i].as_f64().unwrap();
            assert!(measured < bound, "{e} {ch}: measured {measured} rad/s above {pb:?}");
            // issue #21's target: within 10x of the measured peak (1.5-2.3x at this writing)
            assert!(
                bound < 10.0 * measured,
                "{e} {ch}: bound {bound} rad/s, {} x the measured peak",
                bound / measured
            );
        }
        // its own certificate covers the run: its own d^2 and c2
        assert_eq!(tuned["hypotheses_hold"].as_bool(), Some(true), "{e}: {tuned}");
        assert_eq!(tuned["within_c2"].as_bool(), Some(true), "{e}");
        let d2 = tuned["w_energy"]["d2"].as_f64().unwrap();
        assert!(d2 > 100.0 && d2 < 300.0, "{e}: the budget's d^2 = {d2}");
        assert!(tuned["w_energy"]["residual"].as_f64().unwrap() < d2);
    }
    let t = &s["tuned"];
    assert_eq!(t["controller"].as_str(), Some("ftb-tuned"));
    // what the search tried and what it cost
    let search = &t["search"];
    assert_eq!(search["lmi_designs"].as_array().map(Vec::len), Some(2), "{search}");
    let chosen: Vec<&Value> = search["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["verdict"].as_str().unwrap().starts_with("chosen"))
        .collect();
    assert_eq!(chosen.len(), 1, "{search}");
    assert!(search["runs"].as_u64().unwrap() > 0 && search["lmi_solves"].as_u64().unwrap() > 0);
    assert_eq!(t["cells"].as_array().map(Vec::len), Some(4));
    assert!(t["cells"].as_array().unwrap().iter().all(|c| c["target_met"].as_bool() == Some(true)));
    let g = t["guaranteed_peak_deg_s"][0].as_f64().unwrap();
    let measured = t["coverage"][0]["peak_deg_s"][0].as_f64().unwrap();
    assert!(
        measured < g && g <= 120.0 + 1e-9,
        "guaranteed {g} deg/s, measured {measured} deg/s, tolerance 120"
    );
    let causes: Vec<&str> =
        t["budget"]["terms"].as_array().unwrap().iter().map(|x| x["cause"].as_str().unwrap()).collect();
    assert_eq!(causes, ["coulomb", "cable", "base", "command", "model"]);
    let (dir, stdout) = reproduced();
    assert!(
        stdout.contains("Designed to a specification") && stdout.contains("met (4 of 4 cells"),
        "{stdout}"
    );
    let design: Value =
        serde_json::from_str(&fs::read_to_string(dir.join("design-tuned.json")).unwrap()).unwrap();
    assert!(design["budget"]["d2"].as_f64().is_some_and(|v| (v - d2_of(&s)).abs() < 1e-9 * v));
}

/// The margins of `ftb-tuned` as the summary reports them (`frequency.ftb-tuned`, every design
/// point, the loop as it runs: 1 kHz, one sample of delay) meet the rule of its specification:
/// stable, PM >= 45 deg and |GM| >= 6 dB on both axes; and its runs were sampled with that delay.
#[test]
fn the_tuned_designs_margins_in_the_summary_meet_the_rule() {
    let s = summary();
    let points = s["frequency"]["ftb-tuned"].as_array().expect("frequency.ftb-tuned");
    assert!(points.len() >= 4, "every vertex: {}", points.len());
    for p in points {
        let a = &p["analysis"];
        assert_eq!(a["sample_rate_hz"].as_f64(), Some(1000.0), "{}", p["label"]);
        assert_eq!(a["delay_samples"].as_u64(), Some(1), "{}", p["label"]);
        assert_eq!(a["stable"].as_bool(), Some(true), "{}", p["label"]);
        for ax in a["axes"].as_array().unwrap() {
            let pm = ax["phase_margin_deg"].as_f64().unwrap();
            assert!(pm >= 45.0 - 1e-9, "{} {}: PM {pm} deg", p["label"], ax["axis"]);
            if let Some(gm) = ax["gain_margin_db"].as_f64() {
                assert!(gm.abs() >= 6.0, "{} {}: GM {gm} dB", p["label"], ax["axis"]);
            }
        }
    }
    for e in EXPERIMENTS {
        let m = &s["experiments"][e]["ftb-tuned"]["metrics"];
        assert!(m["peak_torque"].as_array().unwrap().iter().all(|v| v.as_f64().unwrap() <= 2.0), "{m}");
    }
}

fn d2_of(s: &Value) -> f64 {
    s["experiments"]["paper-pitch"]["ftb-tuned"]["w_energy"]["d2"].as_f64().unwrap()
}

#[test]
fn prints_the_papers_tables_beside_this_projects() {
    let (_, stdout) = reproduced();
    for s in [
        "Paper's Table 2.",
        "Paper's Table 3.",
        "Paper's sec. 4 maxima.",
        "0.01881",
        "3.507e-5",
        "0.05914",
        "not printed",
        "this project",
        "FTB/PI",
        "pitch coupling",
        "outside the design's assumptions",
    ] {
        assert!(stdout.contains(s), "missing {s:?} in\n{stdout}");
    }
}

#[test]
fn the_report_is_self_contained_and_complete() {
    let (dir, _) = reproduced();
    let html = fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    let no_ns = html.replace("xmlns=\"http://www.w3.org/2000/svg\"", "");
    for bad in ["<script", "<link", "src=", "@import", "url(", "http://", "https://"] {
        assert!(!no_ns.contains(bad), "found {bad}");
    }
    for s in [
        "Summary",
        "Setup",
        "Design and certificate",
        "Paper&#39;s Table 2.",
        "Paper&#39;s Table 3.",
        "Outside the design&#39;s assumptions",
        "Without Coulomb friction",
        "Discussion",
        "Frequency domain",
        "paper-errata.md",
    ] {
        assert!(html.contains(s), "missing {s:?}");
    }
    assert_eq!(html.matches("<svg").count(), 6, "command, two error figures, x'Rx, two Bode figures");
    assert!(!html.contains("Plot note"), "a figure dropped data");
}

#[test]
fn a_bad_out_fails_cleanly_before_any_work() {
    let dir = scratch("bad-out");
    // --out is a file.
    let file = dir.join("not-a-dir");
    fs::write(&file, "keep me").unwrap();
    let o = gimbal(&["reproduce", "--out", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert!(err.starts_with("error: ") && err.contains("not-a-dir") && err.lines().count() == 1, "{err}");
    assert!(o.stdout.is_empty(), "{}", text(&o.stdout));
    assert_eq!(fs::read_to_string(&file).unwrap(), "keep me");
    // --out lies under a file.
    let o = gimbal(&["reproduce", "--out", file.join("sub").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    // --out cannot be created (no permission, even for root).
    let o = gimbal(&["reproduce", "--out", "/proc/gimbal-reproduce-test"]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("/proc/gimbal-reproduce-test"));
    // Nothing was written anywhere in the scratch directory.
    let names: Vec<_> = fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names, vec![std::ffi::OsString::from("not-a-dir")]);
}

/// Renders the report in headless Chromium and checks a screenshot was taken. Skips, saying so,
/// where Chromium is not installed; under `CI=true` a missing browser is a failure (`.ci/run`
/// installs Debian's `chromium`).
#[test]
fn the_report_renders_in_headless_chromium() {
    let Some(browser) = chromium() else { return };
    let (dir, _) = reproduced();
    let shots = scratch("chromium");
    let png = shots.join("report.png");
    let extra = [format!("--screenshot={}", png.display()), "--window-size=1200,3000".to_string()];
    let o = headless(browser, &shots, &dir.join("report.html"), &extra);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let bytes = fs::read(&png).expect("a screenshot was written");
    assert!(bytes.starts_with(b"\x89PNG"), "not a PNG");
    assert!(bytes.len() > 50_000, "a blank page? {} bytes", bytes.len());
}

/// A JSON output without what differs from run to run: timings (`timing`, each run's `seconds`,
/// the solver's `solve_time_s` and the certificate line that quotes it) and the version.
fn without_timing(mut v: Value) -> Value {
    fn walk(v: &mut Value) {
        match v {
            Value::Object(m) => {
                for k in ["timing", "seconds", "run_seconds", "solve_time_s", "work_s", "gimbal_version"] {
                    m.remove(k);
                }
                m.values_mut().for_each(walk);
            }
            Value::Array(a) => a.iter_mut().for_each(walk),
            Value::String(s) if s.starts_with("Solver: ") => {
                // "Solver: Solved in 9 iterations, 1 solve(s), 0.017 s."
                if let Some(i) = s.rfind(", ") {
                    s.truncate(i);
                }
            }
            _ => {}
        }
    }
    walk(&mut v);
    v
}

/// `gimbal reproduce` is the study examples/paper-study.toml: `gimbal study` of that file writes
/// the same files, the CSVs byte for byte and the JSON files equal but for timings and version.
#[test]
fn the_paper_study_writes_what_reproduce_writes() {
    let (dir, _) = reproduced();
    let examples = workspace().join("examples");
    let out = scratch("paper-study").join("out");
    let o = gimbal(&[
        "study",
        "--config",
        examples.join("paper-study.toml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let names = |d: &Path| {
        let mut v: Vec<String> =
            fs::read_dir(d).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        v.sort();
        v
    };
    assert_eq!(names(&out), names(dir));
    let mut csvs = 0;
    for f in names(dir) {
        let (a, b) = (fs::read(dir.join(&f)).unwrap(), fs::read(out.join(&f)).unwrap());
        if f.ends_with(".csv") {
            assert!(a == b, "{f} differs");
            csvs += 1;
        } else if f.ends_with(".json") {
            let json = |x: &[u8]| without_timing(serde_json::from_slice(x).unwrap());
            assert_eq!(json(&a), json(&b), "{f} differs");
        }
    }
    assert_eq!(
        csvs, 22,
        "12 of the paper's parts, 4 of ftb-tuned and its matched PI, 2 of pi-best, 2 of pi-best-comp, 2 of ftb-comp"
    );
}

#[test]
fn pi_best_comp_meets_issue_22s_targets_with_a_stable_check() {
    let s = summary();
    let c = &s["compensation"][0];
    assert_eq!(c["controller"], "pi-best-comp", "{c}");
    assert_eq!(c["targets_met"], true, "{c}");
    assert_eq!(c["check"]["stable"], true, "{c}");
    let r = c["check"]["worst_spectral_radius"].as_f64().unwrap();
    assert!(r > 0.5 && r < 1.0, "{r}");
    for e in EXPERIMENTS {
        let run = &s["experiments"][e]["pi-best-comp"];
        for part in ["tracking", "coupling"] {
            assert!(run[part]["iae"].as_f64().unwrap() > 0.0, "{e} {part}: {run}");
        }
    }
    assert!(text_of_report().contains("Beyond the PI: friction and base-motion feed-forward"));
}

/// Issue #22's targets for `ftb-comp` (ftb-tuned's design with pi-best-comp's compensation): at
/// most 0.67x pi-best's IAE in both tracking cells and 0.5x in both coupling cells, its feedback
/// (ftb-tuned's, the same synthesis) within the margin rule at every design point, and the peak
/// torque within the limit.
#[test]
fn ftb_comp_meets_issue_22s_targets_with_the_margins_of_its_feedback() {
    let (dir, _) = reproduced();
    let s = summary();
    let rows = s["compensation"].as_array().unwrap();
    let c = rows.iter().find(|r| r["controller"] == "ftb-comp").expect("an ftb-comp row");
    assert_eq!(c["check"]["stable"], true, "{c}");
    let of: Vec<f64> = c["of_pi_best"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    for (k, target) in [0.67, 0.5, 0.67, 0.5].iter().enumerate() {
        assert!(of[k] > 0.0 && of[k] <= *target, "cell {k}: {} x pi-best > {target}: {c}", of[k]);
    }
    assert_eq!(c["targets_met"], true, "{c}");
    let search = &s["tuned"]["search"];
    let spec = &search["spec"];
    let chosen = search["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .find(|k| k["verdict"].as_str().unwrap().starts_with("chosen"))
        .expect("a chosen candidate");
    for a in 0..2 {
        let pm = chosen["phase_margin_deg"][a].as_f64().unwrap();
        let gm = chosen["gain_margin_db"][a].as_f64().unwrap();
        assert!(pm >= spec["phase_margin_deg"].as_f64().unwrap(), "PM {pm}: {chosen}");
        assert!(gm >= spec["gain_margin_db"].as_f64().unwrap(), "GM {gm}: {chosen}");
        let peak = c["peak_torque"][a].as_f64().unwrap();
        assert!(peak > 0.0 && peak <= spec["torque_max_nm"][a].as_f64().unwrap(), "peak torque {peak}");
    }
    // the feedback is ftb-tuned's: one synthesis, the same gains
    let read =
        |f: &str| -> Value { serde_json::from_str(&fs::read_to_string(dir.join(f)).unwrap()).unwrap() };
    assert_eq!(read("design-ftb-comp.json")["gains"], read("design-tuned.json")["gains"]);
    for e in EXPERIMENTS {
        let run = &s["experiments"][e]["ftb-comp"];
        assert!(run["max_xRx"].as_f64().is_some(), "{e}: ftb-tuned's layout: {run}");
    }
    assert!(text_of_report().contains("<td>ftb-comp</td>"), "the report's tables list ftb-comp");
}

fn text_of_report() -> String {
    let (dir, _) = reproduced();
    fs::read_to_string(dir.join("report.html")).unwrap()
}
