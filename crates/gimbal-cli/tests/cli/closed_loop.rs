//! End-to-end tests of `gimbal simulate` in closed loop.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const HEADER: &str =
    "t,psi,theta,psi_dot,theta_dot,w_ex,w_ey,w_ez,w_ax,w_ay,w_az,e_y,e_z,cmd_y,cmd_z,u_el,u_az,xRx";

fn gimbal(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gimbal")).args(args).output().expect("cannot run the gimbal binary")
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("cl-cli-{name}"));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn rows(csv: &Path) -> Vec<Vec<f64>> {
    let s = fs::read_to_string(csv).unwrap();
    let mut lines = s.lines();
    assert_eq!(lines.next(), Some(HEADER));
    lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect()
}

#[test]
fn builtin_experiment_with_each_controller() {
    let dir = scratch("builtin");
    for c in ["pi", "pi-matched", "ftb"] {
        let out = dir.join(format!("{c}.csv"));
        let metrics = dir.join(format!("{c}.json"));
        let o = gimbal(&[
            "simulate",
            "--scenario",
            "paper-yaw",
            "--controller",
            c,
            "--out",
            out.to_str().unwrap(),
            "--metrics",
            metrics.to_str().unwrap(),
        ]);
        let stdout = text(&o.stdout);
        assert_eq!(o.status.code(), Some(0), "{c}: {}", text(&o.stderr));
        assert!(stdout.contains("closed loop with `") && stdout.contains("yaw (tracking)"), "{stdout}");
        assert!(stdout.contains("FTB certificate promises nothing"), "{stdout}");
        let r = rows(&out);
        assert_eq!(r.len(), 13_001);
        assert!(r.iter().all(|row| row.len() == 18 && row.iter().all(|v| v.is_finite())));
        let json = fs::read_to_string(&metrics).unwrap();
        assert!(json.contains("\"commanded\": \"yaw\"") && json.contains("\"iae\""), "{json}");
    }
}

#[test]
fn closed_loop_example_file_runs_and_the_flag_overrides_its_controller() {
    let dir = scratch("example");
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/closed-loop.toml");
    let out = dir.join("x.csv");
    let o = gimbal(&["simulate", "--scenario", scenario.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("with `ftb`"), "{}", text(&o.stdout));
    let o = gimbal(&[
        "simulate",
        "--scenario",
        scenario.to_str().unwrap(),
        "--controller",
        "pi",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("with `pi`"));
}

#[test]
fn bad_closed_loop_requests_are_refused() {
    let dir = scratch("bad");
    let out = dir.join("x.csv");
    let o = gimbal(&[
        "simulate",
        "--scenario",
        "paper-roll",
        "--controller",
        "pi",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stderr).contains("paper-pitch, paper-yaw"), "{}", text(&o.stderr));
    let o = gimbal(&["simulate", "--scenario", "paper-pitch", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stderr).contains("--controller"), "{}", text(&o.stderr));
    let o = gimbal(&[
        "simulate",
        "--scenario",
        "paper-pitch",
        "--controller",
        "lqr",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(!out.exists());
}
