//! End-to-end tests of `gimbal design`: the default paper setting, the shipped examples, the JSON
//! it writes, and clean refusals with the documented exit codes.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn gimbal(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gimbal")).args(args).output().expect("cannot run the gimbal binary")
}

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("design-cli-{name}"));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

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
