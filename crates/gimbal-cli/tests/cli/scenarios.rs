//! End-to-end tests of the `gimbal` binary: the examples run, bad inputs are refused cleanly.

use super::{gimbal, scratch, text, workspace};
use std::fs;
use std::path::Path;

const HEADER: &str = "t,psi,theta,psi_dot,theta_dot,w_ex,w_ey,w_ez,w_ax,w_ay,w_az";

/// Runs `simulate` on a scenario and checks the CSV: exact header, the expected number of rows
/// (`ceil(steps / output_every) + 1`), every value finite, times increasing to the end time.
fn check_example(file: &str, steps: usize, every: usize, end_time: f64) {
    let dir = scratch(&format!("example-{file}"));
    let out = dir.join("nested/traj.csv");
    let scenario = workspace().join("examples").join(file);
    let o = gimbal(&["simulate", "--scenario", scenario.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let (stdout, stderr) = (text(&o.stdout), text(&o.stderr));
    assert_eq!(o.status.code(), Some(0), "{file}: stderr: {stderr}");
    assert_eq!(stdout.lines().count(), 1, "one-line summary expected: {stdout}");
    assert!(stdout.starts_with("simulated ") && stdout.contains("rows to"), "{stdout}");
    assert!(stderr.is_empty(), "{stderr}");

    let csv = fs::read_to_string(&out).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some(HEADER));
    let rows: Vec<Vec<f64>> =
        lines.map(|l| l.split(',').map(|v| v.parse::<f64>().expect(v)).collect()).collect();
    assert_eq!(rows.len(), steps.div_ceil(every) + 1, "{file}: row count");
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), 11, "{file}: row {i}");
        assert!(r.iter().all(|v| v.is_finite()), "{file}: row {i} not finite: {r:?}");
        if i > 0 {
            assert!(r[0] > rows[i - 1][0], "{file}: time not increasing at row {i}");
        }
    }
    assert_eq!(rows[0][0], 0.0);
    assert!((rows.last().unwrap()[0] - end_time).abs() < 1e-9, "{file}: end time");
    // No temporary file is left beside the output.
    assert_eq!(fs::read_dir(out.parent().unwrap()).unwrap().count(), 1);
}

#[test]
fn open_loop_example() {
    check_example("open-loop.toml", 50_000, 10, 5.0);
}

#[test]
fn coulomb_and_cable_example() {
    check_example("coulomb-cable.toml", 130_000, 10, 13.0);
}

#[test]
fn custom_gimbal_example() {
    check_example("custom-gimbal.toml", 30_000, 5, 3.0);
}

#[test]
fn a_failed_run_leaves_the_previous_output() {
    let dir = scratch("keeps-previous");
    let out = dir.join("traj.csv");
    fs::write(&out, "previous").unwrap();
    let bad = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad-inputs/diverging-torque.toml");
    let o = gimbal(&["simulate", "--scenario", bad.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(3));
    assert_eq!(fs::read_to_string(&out).unwrap(), "previous");
    assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
}

#[test]
fn unwritable_output_is_refused_before_work() {
    let dir = scratch("unwritable");
    let scenario = workspace().join("examples/open-loop.toml");
    let scenario = scenario.to_str().unwrap();
    let a_file = dir.join("a-file");
    fs::write(&a_file, "x").unwrap();
    let under_file = a_file.join("traj.csv");
    let cases = [
        (dir.to_str().unwrap().to_string(), "is a directory"),
        (under_file.to_str().unwrap().to_string(), "a-file"),
        ("/proc/gimbal-no-such-dir/traj.csv".to_string(), "/proc/gimbal-no-such-dir"),
        (scenario.to_string(), "refusing to overwrite an input file"),
    ];
    for (out, expect) in cases {
        let o = gimbal(&["simulate", "--scenario", scenario, "--out", &out]);
        let stderr = text(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "--out {out}: {stderr}");
        assert!(stderr.starts_with("error: ") && stderr.contains(expect), "--out {out}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(o.stdout.is_empty());
    }
    let left: Vec<_> = fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(left, vec![std::ffi::OsString::from("a-file")]);
    assert!(fs::read_to_string(scenario).unwrap().contains("duration"), "the scenario was overwritten");
}

#[test]
fn missing_scenario_file_names_it() {
    let dir = scratch("missing-scenario");
    let out = dir.join("traj.csv");
    let o = gimbal(&["simulate", "--scenario", "no/such/scenario.toml", "--out", out.to_str().unwrap()]);
    let stderr = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr.contains("no/such/scenario.toml") && stderr.contains("cannot read"), "{stderr}");
    assert!(!out.exists());
}

#[test]
fn help_and_usage() {
    let o = gimbal(&["--help"]);
    assert_eq!(o.status.code(), Some(0));
    let help = text(&o.stdout);
    assert!(help.contains("simulate") && help.contains("Exit codes"), "{help}");

    let o = gimbal(&["simulate", "--help"]);
    assert_eq!(o.status.code(), Some(0));
    let help = text(&o.stdout);
    assert!(help.contains("--scenario") && help.contains("--out") && help.contains("w_ey"), "{help}");

    assert_eq!(gimbal(&["--version"]).status.code(), Some(0));

    for args in [&[][..], &["simulate"][..], &["simulate", "--scenario", "x.toml"][..], &["fly"][..]] {
        let o = gimbal(args);
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        assert!(!text(&o.stderr).contains("panicked"));
    }
}

/// `simulate` of a compensated controller names its compensation, and an observer's too.
#[test]
fn simulate_names_the_compensation() {
    let dir = scratch("simulate-compensation");
    let base = fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad-inputs/compensation-velocity-scale-zero.toml"),
    )
    .unwrap();
    for (name, section, want) in [
        ("ff", "velocity_scale = 2e-3", "compensation: friction feed-forward Tc_hat = 0.7500 / 0.7500 N m"),
        (
            "dob",
            "friction = false\nobserver_bandwidth_rad_s = 100.0",
            "compensation: disturbance observer (first-order Q filter, w_q = 100.0 rad/s",
        ),
    ] {
        let scenario = dir.join(format!("{name}.toml"));
        fs::write(&scenario, base.replace("velocity_scale = 0.0", section)).unwrap();
        let out = dir.join(format!("{name}.csv"));
        let o =
            gimbal(&["simulate", "--scenario", scenario.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        let stdout = text(&o.stdout);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
        assert!(stdout.contains(want), "{name}: {stdout}");
    }
}
