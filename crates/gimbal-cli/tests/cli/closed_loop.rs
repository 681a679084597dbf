//! End-to-end tests of `gimbal simulate` in closed loop.

use super::{gimbal, scratch, text};
use std::fs;
use std::path::Path;

const HEADER: &str =
    "t,psi,theta,psi_dot,theta_dot,w_ex,w_ey,w_ez,w_ax,w_ay,w_az,e_y,e_z,cmd_y,cmd_z,u_el,u_az,xRx";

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
        // only the FTB controller's run is checked against the FTB certificate
        assert_eq!(stdout.contains("FTB certificate promises nothing"), c == "ftb", "{c}: {stdout}");
        let r = rows(&out);
        assert_eq!(r.len(), 13_001);
        assert!(r.iter().all(|row| row.len() == 18 && row.iter().all(|v| v.is_finite())));
        let json = fs::read_to_string(&metrics).unwrap();
        assert!(json.contains("\"commanded\": \"yaw\"") && json.contains("\"iae\""), "{json}");
    }
}

/// `--dt` puts a built-in experiment (2e-4 s) or a scenario file on another step, rows still
/// every 1 ms; a bad step is an error naming `--dt`.
#[test]
fn dt_flag_sets_the_step() {
    let dir = scratch("dt-flag");
    let out = dir.join("x.csv");
    let run = |scenario: &str, extra: &[&str]| {
        let mut a = vec!["simulate", "--scenario", scenario, "--out", out.to_str().unwrap()];
        a.extend_from_slice(extra);
        gimbal(&a)
    };
    let o = run("paper-pitch", &["--controller", "pi"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("RK4 step 2.000e-4 s"), "{}", text(&o.stdout));
    let o = run("paper-pitch", &["--controller", "pi", "--dt", "1e-4"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("RK4 step 1.000e-4 s"), "{}", text(&o.stdout));
    let r = rows(&out);
    assert_eq!(r.len(), 13_001);
    assert!((r[1][0] - 1e-3).abs() < 1e-15, "{}", r[1][0]);
    let open = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/open-loop.toml");
    let o = run(open.to_str().unwrap(), &["--dt", "2e-4"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(
        text(&o.stdout).contains("25000 RK4 steps of 2.000e-4 s") && text(&o.stdout).contains("5001 rows"),
        "{}",
        text(&o.stdout)
    );
    for bad in ["-1e-4", "0", "100"] {
        let o = run("paper-pitch", &["--controller", "pi", &format!("--dt={bad}")]);
        assert_eq!(o.status.code(), Some(1), "{bad}: {}", text(&o.stderr));
        assert!(text(&o.stderr).contains("--dt"), "{bad}: {}", text(&o.stderr));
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

/// `simulate --design` measures the run against the design's own FTB settings (its c2 and d, on its
/// R), not the paper's c2 = 165, d = 1: a design with c2 = 150, d = 0.5 and R = diag(2, 1, 2, 1).
#[test]
fn a_design_run_is_judged_against_the_designs_own_certificate() {
    let dir = scratch("own-certificate");
    let config = dir.join("design.toml");
    fs::write(&config, "c2 = 150.0\nd = 0.5\nR = [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 2, 0], [0, 0, 0, 1]]\n")
        .unwrap();
    let design = dir.join("design.json");
    let o = gimbal(&["design", "--config", config.to_str().unwrap(), "--out", design.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let run = |design: Option<&Path>, name: &str| {
        let out = dir.join(format!("{name}.csv"));
        let metrics = dir.join(format!("{name}.json"));
        let mut args = vec!["simulate", "--scenario", "paper-yaw", "--controller", "ftb"];
        if let Some(d) = design {
            args.extend(["--design", d.to_str().unwrap()]);
        }
        args.extend(["--out", out.to_str().unwrap(), "--metrics", metrics.to_str().unwrap()]);
        let o = gimbal(&args);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
        let m: serde_json::Value = serde_json::from_str(&fs::read_to_string(&metrics).unwrap()).unwrap();
        (text(&o.stdout), m["ftb"].clone(), rows(&out))
    };
    let (stdout, ftb, rows) = run(Some(&design), "own");
    assert_eq!(ftb["c2_sq"], 150.0 * 150.0, "{ftb}");
    assert_eq!(ftb["w_energy"]["d2"], 0.25, "{ftb}");
    assert!(stdout.contains("c2^2 = 22500") && stdout.contains("d^2 = 0.2500"), "{stdout}");
    // The reported peak (over every RK4 step) bounds the CSV's x'Rx column (every 10th step).
    let max_xrx = rows.iter().map(|r| r[17]).fold(0.0, f64::max);
    let peak = ftb["max_xrx"].as_f64().unwrap();
    assert!(max_xrx <= peak && peak < 1.01 * max_xrx, "{peak} against the CSV's {max_xrx}");
    // Without a design the paper's eq-48 design and its settings are the reference.
    let (stdout, ftb, _) = run(None, "paper");
    assert_eq!(ftb["c2_sq"], 165.0 * 165.0, "{ftb}");
    assert_eq!(ftb["w_energy"]["d2"], 1.0, "{ftb}");
    assert!(stdout.contains("c2^2 = 27225"), "{stdout}");
}
