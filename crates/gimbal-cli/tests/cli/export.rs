//! End-to-end tests of `gimbal export`: the generated C compiled with the system gcc
//! (`-std=c99 -Wall -Wextra -Werror -O2`) and driven by tests/export/driver.c, the generated Rust
//! crate's own `cargo test`, both replaying vectors.csv bit for bit; the vectors are what
//! `gimbal simulate --sample-rate-hz` runs; bad inputs get exit 1, one `error:` line and no
//! output directory.
//!
//! gcc missing: the C tests say so and pass, except under CI=true, where they fail.

use crate::{gimbal, scratch, text};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// The paper design, made once by `gimbal design`.
fn design() -> &'static Path {
    static D: OnceLock<PathBuf> = OnceLock::new();
    D.get_or_init(|| {
        let dir = scratch("design");
        let out = dir.join("design.json");
        let o = gimbal(&["design", "--out", out.to_str().unwrap()]);
        assert!(o.status.success(), "gimbal design failed: {}", text(&o.stderr));
        out
    })
}

/// Runs `gimbal export` into `dir/out` and returns the output directory.
fn export(dir: &Path, extra: &[&str]) -> PathBuf {
    let out = dir.join("out");
    let mut args = vec!["export", "--design", design().to_str().unwrap(), "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = gimbal(&args);
    assert!(o.status.success(), "gimbal export {extra:?} failed: {}", text(&o.stderr));
    assert!(text(&o.stdout).starts_with("exported `"), "{}", text(&o.stdout));
    out
}

/// Whether the system gcc is there; under CI=true its absence is a failure.
fn have_gcc() -> bool {
    let ok = Command::new("gcc").arg("--version").output().map(|o| o.status.success()).unwrap_or(false);
    if !ok {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "gcc is missing, and CI=true: the C tests must run"
        );
        eprintln!("gcc not found: the C part of this test is skipped (it fails under CI=true)");
    }
    ok
}

/// Compiles the exported module with the test driver and replays vectors.csv; returns the
/// driver's report line.
fn replay_c(out: &Path, real: &str) -> String {
    let c = out.join("c");
    // the module alone, as a user would build it
    let o = Command::new("gcc")
        .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2", "-c"])
        .arg(c.join("gimbal_controller.c"))
        .arg("-o")
        .arg(out.join("gimbal_controller.o"))
        .output()
        .unwrap();
    assert!(o.status.success(), "gcc rejects the module: {}", text(&o.stderr));
    let driver = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/export/driver.c");
    let exe = out.join(format!("driver-{real}"));
    let o = Command::new("gcc")
        .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-O2"])
        .arg(format!("-DREAL={real}"))
        .arg("-I")
        .arg(&c)
        .arg(&driver)
        .arg(c.join("gimbal_controller.c"))
        .arg("-o")
        .arg(&exe)
        .output()
        .unwrap();
    assert!(o.status.success(), "gcc rejects the driver build: {}", text(&o.stderr));
    let o = Command::new(&exe).arg(out.join("vectors.csv")).arg("20").output().unwrap();
    let report = text(&o.stdout);
    assert!(o.status.success(), "the C controller does not replay the vectors: {report}");
    assert!(report.contains("mismatches 0"), "{report}");
    eprintln!("C ({real}): {report}");
    report
}

/// `cargo test` inside the generated crate, with its own target directory.
fn cargo_test_crate(out: &Path) -> String {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let o = Command::new(cargo)
        .args(["test", "--offline", "--quiet"])
        .current_dir(out.join("rust"))
        .env("CARGO_TARGET_DIR", out.join("rust-target"))
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_BUILD_TARGET")
        .output()
        .unwrap();
    let all = format!("{}{}", text(&o.stdout), text(&o.stderr));
    assert!(o.status.success(), "cargo test of the generated crate failed:\n{all}");
    all
}

fn csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let s = fs::read_to_string(path).unwrap();
    let mut lines = s.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    (header, rows)
}

fn col(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"))
}

#[test]
fn f64_export_is_the_simulators_controller_in_c_and_rust() {
    let dir = scratch("f64");
    let out = export(&dir, &["--sample-rate-hz", "1000"]);
    for f in [
        "c/gimbal_controller.h",
        "c/gimbal_controller.c",
        "vectors.csv",
        "rust/Cargo.toml",
        "rust/src/lib.rs",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let h = fs::read_to_string(out.join("c/gimbal_controller.h")).unwrap();
    assert!(h.contains(
        "void gimbal_ctrl_step(gimbal_ctrl *c, const double gyro[2], const double cmd[2],\n                      const double base[2], double torque[2]);"
    ));
    assert!(h.contains("void gimbal_ctrl_init(gimbal_ctrl *c);") && h.contains("} gimbal_ctrl;"));
    let c_src = fs::read_to_string(out.join("c/gimbal_controller.c")).unwrap();
    assert!(!c_src.contains("malloc") && !c_src.contains("#include <"), "no dynamic memory, no library");
    let lib = fs::read_to_string(out.join("rust/src/lib.rs")).unwrap();
    assert!(lib.contains("#![no_std]") && !lib.contains("alloc"));

    // The vectors are the run `gimbal simulate --sample-rate-hz` makes: its torque column (a row
    // per 1 ms = per sample, no torque limit) is the controller's output at each sample.
    let (vh, vrows) = csv(&out.join("vectors.csv"));
    assert_eq!(vrows.len(), 13_001);
    let sim_csv = dir.join("sim.csv");
    let o = gimbal(&[
        "simulate",
        "--scenario",
        "paper-pitch",
        "--controller",
        "ftb",
        "--design",
        design().to_str().unwrap(),
        "--sample-rate-hz",
        "1000",
        "--out",
        sim_csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let (sh, srows) = csv(&sim_csv);
    assert_eq!(srows.len(), vrows.len());
    for (name_v, name_s) in [("torque_el", "u_el"), ("torque_az", "u_az")] {
        let (a, b) = (col(&vh, name_v), col(&sh, name_s));
        for (i, (v, s)) in vrows.iter().zip(&srows).enumerate() {
            assert_eq!(
                v[a].to_bits(),
                s[b].to_bits(),
                "row {i}: {name_v} {} vs simulate's {name_s} {}",
                v[a],
                s[b]
            );
        }
    }

    if have_gcc() {
        replay_c(&out, "double");
    }
    let log = cargo_test_crate(&out);
    assert!(log.contains("test result: ok. 1 passed"), "{log}");
}

#[test]
fn f32_export_meets_its_bounds_in_c_and_rust() {
    let dir = scratch("f32");
    let out = dir.join("out");
    let o = gimbal(&[
        "export",
        "--design",
        design().to_str().unwrap(),
        "--sample-rate-hz",
        "1000",
        "--precision",
        "f32",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    // the export itself checked the torque bound and the closed loop with the f32 controller
    let said = text(&o.stdout);
    assert!(
        said.contains("f32: max |u_f32 - u_f64|") && said.contains("closed-loop metrics change"),
        "{said}"
    );
    let h = fs::read_to_string(out.join("c/gimbal_controller.h")).unwrap();
    assert!(h.contains("const float gyro[2], const float cmd[2],\n                      const float base[2], float torque[2]);"));
    let (vh, rows) = csv(&out.join("vectors.csv"));
    let (u, s) = (col(&vh, "torque_el"), col(&vh, "sim_el"));
    let peak = rows.iter().map(|r| r[s].abs()).fold(0.0, f64::max);
    let dev = rows.iter().map(|r| (r[u] - r[s]).abs()).fold(0.0, f64::max);
    assert!(dev <= 1e-4 * peak && dev > 0.0, "f32 deviation {dev} for peak {peak}");
    assert!(rows.iter().all(|r| (r[u] as f32) as f64 == r[u]), "f32 outputs are f32 numbers");
    if have_gcc() {
        replay_c(&out, "float");
    }
    let log = cargo_test_crate(&out);
    assert!(log.contains("test result: ok. 2 passed"), "{log}");
}

#[test]
fn pi_exports_the_same_way() {
    let dir = scratch("pi");
    let out = export(&dir, &["--sample-rate-hz", "2000", "--controller", "pi", "--scenario", "paper-yaw"]);
    let (vh, rows) = csv(&out.join("vectors.csv"));
    assert_eq!(rows.len(), 26_001);
    assert!(rows.iter().any(|r| r[col(&vh, "torque_az")] != 0.0));
    if have_gcc() {
        replay_c(&out, "double");
    }
    cargo_test_crate(&out);
}

/// A design over a theta range (8 vertices) takes theta as a third scheduling input, in C and Rust.
#[test]
fn theta_range_design_schedules_theta_too() {
    let dir = scratch("theta");
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/design-paper.toml");
    let config = fs::read_to_string(example)
        .unwrap()
        .replace("theta_deg = 20.0", "theta_min_deg = 0.0\ntheta_max_deg = 20.0");
    let cfg = dir.join("theta.toml");
    fs::write(&cfg, config).unwrap();
    let d = dir.join("design.json");
    let o = gimbal(&["design", "--config", cfg.to_str().unwrap(), "--out", d.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = dir.join("out");
    let o = gimbal(&[
        "export",
        "--design",
        d.to_str().unwrap(),
        "--sample-rate-hz",
        "1000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("90 mul, 80 add, 3 div, 12 cmp"), "{}", text(&o.stdout));
    let h = fs::read_to_string(out.join("c/gimbal_controller.h")).unwrap();
    assert!(
        h.contains("const double base[3], double torque[2]);")
            && h.contains("#define GIMBAL_CTRL_BASE_LEN 3")
    );
    let (vh, _) = csv(&out.join("vectors.csv"));
    col(&vh, "theta");
    if have_gcc() {
        replay_c(&out, "double");
    }
    cargo_test_crate(&out);
}

/// Exit 1, exactly one line on stderr starting with `error: ` and containing `needle`, nothing on
/// stdout, no output directory.
fn refused(args: &[&str], out: &Path, needle: &str) {
    let o = gimbal(args);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    assert!(err.starts_with("error: ") && err.contains(needle), "{args:?}: {err}");
    assert!(o.stdout.is_empty());
    assert!(!out.exists(), "{args:?} left {}", out.display());
    let parent = out.parent().unwrap();
    let stray: Vec<_> = fs::read_dir(parent)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("out"))
        .collect();
    assert!(stray.is_empty(), "{args:?} left {stray:?}");
}

#[test]
fn bad_inputs_are_refused_without_output() {
    let dir = scratch("bad");
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    let d = design().to_str().unwrap();
    // too low a rate for the closed-loop poles, with the reason
    refused(
        &["export", "--design", d, "--sample-rate-hz", "20", "--out", o],
        &out,
        "too low for the closed-loop poles",
    );
    refused(&["export", "--design", d, "--sample-rate-hz", "0", "--out", o], &out, "--sample-rate-hz");
    refused(&["export", "--design", d, "--sample-rate-hz", "NaN", "--out", o], &out, "--sample-rate-hz");

    let json: serde_json::Value = serde_json::from_str(&fs::read_to_string(design()).unwrap()).unwrap();
    let variant = |name: &str, f: &dyn Fn(&mut serde_json::Value)| {
        let mut v = json.clone();
        f(&mut v);
        let p = dir.join(name);
        fs::write(&p, serde_json::to_string_pretty(&v).unwrap()).unwrap();
        p
    };
    // not certified
    let p = variant("uncertified.json", &|v| v["certificate"]["certified"] = false.into());
    refused(
        &["export", "--design", p.to_str().unwrap(), "--sample-rate-hz", "1000", "--out", o],
        &out,
        "not certified",
    );
    // a certificate that does not verify
    let p = variant("tampered.json", &|v| v["gains"][0][0][1] = 5.0.into());
    refused(
        &["export", "--design", p.to_str().unwrap(), "--sample-rate-hz", "1000", "--out", o],
        &out,
        "gains",
    );
    // empty boxes
    let p = variant("theta-empty.json", &|v| {
        let t = v["settings"]["theta_min"].as_f64().unwrap();
        v["settings"]["theta_max"] = (t - 0.1).into();
    });
    refused(
        &["export", "--design", p.to_str().unwrap(), "--sample-rate-hz", "1000", "--out", o],
        &out,
        "theta",
    );
    let p = variant("negative-width.json", &|v| v["settings"]["omega_ax0"] = (-0.5).into());
    refused(
        &["export", "--design", p.to_str().unwrap(), "--sample-rate-hz", "1000", "--out", o],
        &out,
        "omega_ax0",
    );
    // an output that is a file
    let file = dir.join("a-file");
    fs::write(&file, "keep").unwrap();
    let r = gimbal(&["export", "--design", d, "--sample-rate-hz", "1000", "--out", file.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(1));
    assert_eq!(fs::read_to_string(&file).unwrap(), "keep");
}

/// The generated crate builds for a Cortex-M4F. Needs `rustup target add thumbv7em-none-eabihf`
/// (not available offline in CI): `cargo test -p gimbal-cli --test cli -- --ignored crate_builds_for_thumbv7em`.
#[test]
#[ignore]
fn crate_builds_for_thumbv7em() {
    for p in ["f64", "f32"] {
        let dir = scratch(&format!("thumb-{p}"));
        let out = export(&dir, &["--sample-rate-hz", "1000", "--precision", p]);
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let o = Command::new(cargo)
            .args(["build", "--offline", "--release", "--target", "thumbv7em-none-eabihf"])
            .current_dir(out.join("rust"))
            .env("CARGO_TARGET_DIR", out.join("rust-target"))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", text(&o.stderr));
    }
}
