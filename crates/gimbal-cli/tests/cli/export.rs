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

/// The test driver (tests/export/driver.c) built by `cc` with `flags` against the module in `c`
/// (`REAL` = `real`) into `exe`, then run on `c/../vectors.csv` checking every `every`-th row:
/// whether it exited 0, and what it printed.
fn build_and_replay(
    cc: &str,
    flags: &[&str],
    real: &str,
    c: &Path,
    exe: &Path,
    every: &str,
) -> (bool, String) {
    let driver = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/export/driver.c");
    let o = Command::new(cc)
        .args(flags)
        .arg(format!("-DREAL={real}"))
        .arg("-I")
        .arg(c)
        .arg(&driver)
        .arg(c.join("gimbal_controller.c"))
        .arg("-o")
        .arg(exe)
        .output()
        .unwrap();
    assert!(o.status.success(), "{cc} {flags:?} rejects the driver build: {}", text(&o.stderr));
    let vectors = c.parent().expect("the C files sit in the export's c/").join("vectors.csv");
    let o = Command::new(exe).arg(vectors).arg(every).output().unwrap();
    (o.status.success(), text(&o.stdout))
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
    let exe = out.join(format!("driver-{real}"));
    let (ok, report) =
        build_and_replay("gcc", &["-std=c99", "-Wall", "-Wextra", "-Werror", "-O2"], real, &c, &exe, "20");
    assert!(ok, "the C controller does not replay the vectors: {report}");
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
        "gimbal_ctrl_status gimbal_ctrl_step(gimbal_ctrl *c, const double gyro[2], const double cmd[2],\n                                    const double base[2], double torque[2]);"
    ));
    assert!(h.contains("void gimbal_ctrl_init(gimbal_ctrl *c);") && h.contains("} gimbal_ctrl;"));
    assert!(
        h.contains("gimbal_ctrl_bumpless(")
            && h.contains("gimbal_ctrl_set_state(")
            && h.contains("} gimbal_ctrl_status;")
    );
    assert!(h.contains("No torque limit") && h.contains("assumes unlimited torque"), "{h}");
    let c_src = fs::read_to_string(out.join("c/gimbal_controller.c")).unwrap();
    assert!(!c_src.contains("malloc") && !c_src.contains("#include <"), "no dynamic memory, no library");
    let lib = fs::read_to_string(out.join("rust/src/lib.rs")).unwrap();
    assert!(lib.contains("#![no_std]") && !lib.contains("alloc"));

    // The vectors are the run `gimbal simulate --sample-rate-hz` makes: its torque column (a row
    // per 1 ms = per sample, no torque limit) is the controller's output at each sample.
    let (vh, vrows) = csv(&out.join("vectors.csv"));
    let run_rows = 13_001;
    assert!(vrows.len() > run_rows + 500, "{} rows", vrows.len());
    corners_are_covered(&vh, &vrows, false);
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
    assert_eq!(srows.len(), run_rows);
    same_torques(&vh, &vrows, &sh, &srows);

    if have_gcc() {
        replay_c(&out, "double");
    }
    let log = cargo_test_crate(&out);
    assert!(log.contains("test result: ok. 4 passed"), "{log}");
}

/// The vectors' torques are simulate's `u_el, u_az` columns, bit for bit, over the run's rows.
fn same_torques(vh: &[String], vrows: &[Vec<f64>], sh: &[String], srows: &[Vec<f64>]) {
    for (name_v, name_s) in [("torque_el", "u_el"), ("torque_az", "u_az")] {
        let (a, b) = (col(vh, name_v), col(sh, name_s));
        for (i, (v, s)) in vrows.iter().zip(srows).enumerate() {
            assert_eq!(
                v[a].to_bits(),
                s[b].to_bits(),
                "row {i}: {name_v} {} vs simulate's {name_s} {}",
                v[a],
                s[b]
            );
        }
    }
}

/// The corner rows exercise the scheduling clamp, faults (gyro and other inputs), resets and,
/// with a limit, saturation.
fn corners_are_covered(vh: &[String], rows: &[Vec<f64>], limited: bool) {
    let st = col(vh, "status");
    let count = |code: f64| rows.iter().filter(|r| r[st] == code).count();
    assert!(count(2.0) >= 4 && count(3.0) >= 2, "faults: {} gyro, {} input", count(2.0), count(3.0));
    assert_eq!(count(1.0) > 100, limited, "{} saturated rows", count(1.0));
    assert!(rows.iter().filter(|r| r[col(vh, "reset")] == 1.0).count() >= 2);
    assert!(rows.iter().any(|r| r[col(vh, "gyro_y")].is_nan()));
    assert!(rows.iter().any(|r| r[col(vh, "base_ax")].abs() > 0.9), "the clamp");
}

/// A torque limit: the golden run saturates, the vectors are `gimbal simulate`'s run on motors with
/// that limit (the simulator's sampled controller integrating conditionally) bit for bit, and the
/// C and Rust replay them.
#[test]
fn torque_limit_saturates_with_anti_windup_as_simulated() {
    let dir = scratch("limit");
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/closed-loop.toml");
    let scenario = fs::read_to_string(example)
        .unwrap()
        .replace("sample_rate_hz = 5000", "sample_rate_hz = 1000")
        .replace("[sensors]", "[sensors]\nmotor_limit_elevation = 0.3\nmotor_limit_azimuth = 0.3");
    let file = dir.join("limited.toml");
    fs::write(&file, scenario).unwrap();
    let f = file.to_str().unwrap();
    let out = export(&dir, &["--sample-rate-hz", "1000", "--scenario", f, "--torque-max", "0.3"]);
    let h = fs::read_to_string(out.join("c/gimbal_controller.h")).unwrap();
    assert!(
        h.contains("#define GIMBAL_CTRL_TORQUE_MAX_EL 0.3") && h.contains("conditional integration"),
        "{h}"
    );
    assert!(h.contains("assumes the loop does not saturate") || h.contains("never saturate"), "{h}");
    let (vh, vrows) = csv(&out.join("vectors.csv"));
    corners_are_covered(&vh, &vrows, true);
    let sim_csv = dir.join("sim.csv");
    let d = design().to_str().unwrap();
    let o = gimbal(&[
        "simulate",
        "--scenario",
        f,
        "--design",
        d,
        "--sample-rate-hz",
        "1000",
        "--out",
        sim_csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let (sh, srows) = csv(&sim_csv);
    let st = col(&vh, "status");
    assert!(vrows[..srows.len()].iter().filter(|r| r[st] == 1.0).count() > 100, "the run itself saturates");
    same_torques(&vh, &vrows, &sh, &srows);
    if have_gcc() {
        replay_c(&out, "double");
    }
    cargo_test_crate(&out);
    // f32 with the limit
    let dir32 = scratch("limit32");
    let out32 = export(
        &dir32,
        &["--sample-rate-hz", "1000", "--scenario", f, "--torque-max", "0.3,0.4", "--precision", "f32"],
    );
    if have_gcc() {
        replay_c(&out32, "float");
    }
    let log = cargo_test_crate(&out32);
    assert!(log.contains("test result: ok. 5 passed"), "{log}");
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
    assert!(h.contains("const float gyro[2], const float cmd[2],\n                                    const float base[2], float torque[2]);"));
    assert!(h.contains("float zc[2];"), "the f32 integrators are compensated");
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
    assert!(log.contains("test result: ok. 5 passed"), "{log}");
}

#[test]
fn pi_exports_the_same_way() {
    let dir = scratch("pi");
    let out = export(&dir, &["--sample-rate-hz", "2000", "--controller", "pi", "--scenario", "paper-yaw"]);
    let (vh, rows) = csv(&out.join("vectors.csv"));
    assert!(rows.len() > 26_001);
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
    assert!(text(&o.stdout).contains("90 mul, 80 add, 3 div, 26 cmp"), "{}", text(&o.stdout));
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
    refused(
        &["export", "--design", d, "--sample-rate-hz", "1000", "--torque-max", "0", "--out", o],
        &out,
        "--torque-max",
    );
    refused(
        &["export", "--design", d, "--sample-rate-hz", "1000", "--gyro-range-deg-s", "0", "--out", o],
        &out,
        "gyro",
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

/// Whether the tools are on PATH; under CI=true a missing one is a failure.
fn have_tools(tools: &[&str], what: &str) -> bool {
    let missing: Vec<&str> = tools
        .iter()
        .copied()
        .filter(|t| Command::new(t).arg("--version").output().map(|o| !o.status.success()).unwrap_or(true))
        .collect();
    if !missing.is_empty() {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "{missing:?} missing, and CI=true: {what} must run (.ci/run installs them)"
        );
        eprintln!("{missing:?} not found: {what} skipped (it fails under CI=true)");
    }
    missing.is_empty()
}

/// The golden vectors as C arrays of bit patterns (inputs rounded once to the precision, as the
/// drivers do): `IN[ROWS][4 + base]`, `OUT[ROWS][2]`, `STATUS`, `RESET`.
fn vectors_as_c(out: &Path, f32: bool) -> String {
    let (h, rows) = csv(&out.join("vectors.csv"));
    let mut inputs = vec!["gyro_y", "gyro_z", "cmd_y", "cmd_z", "base_ax", "base_ay"];
    if h.iter().any(|c| c == "theta") {
        inputs.push("theta");
    }
    let bits = |v: f64| {
        if f32 { format!("0x{:08x}u", (v as f32).to_bits()) } else { format!("0x{:016x}u", v.to_bits()) }
    };
    let list = |r: &Vec<f64>, names: &[&str]| {
        names.iter().map(|n| bits(r[col(&h, n)])).collect::<Vec<_>>().join(",")
    };
    let mut s = format!("#define ROWS {}\nstatic const BITS IN[ROWS][{}] = {{\n", rows.len(), inputs.len());
    for r in &rows {
        s.push_str(&format!("{{{}}},\n", list(r, &inputs)));
    }
    s.push_str("};\nstatic const BITS OUT[ROWS][2] = {\n");
    for r in &rows {
        s.push_str(&format!("{{{}}},\n", list(r, &["torque_el", "torque_az"])));
    }
    for (name, c) in [("STATUS", "status"), ("RESET", "reset")] {
        let v: Vec<String> = rows.iter().map(|r| (r[col(&h, c)] as u8).to_string()).collect();
        s.push_str(&format!("}};\nstatic const unsigned char {name}[ROWS] = {{{}", v.join(",")));
    }
    s.push_str("};\n");
    s
}

/// The Rust crate as a static library for the Cortex-M4F, behind two C functions
/// (`pil_rust_reset`, `pil_rust_step`), built with cargo for thumbv7em-none-eabihf.
fn rust_staticlib(dir: &Path, out: &Path, t: &str, nb: usize) -> PathBuf {
    let shim = dir.join("pil-shim");
    fs::create_dir_all(&shim).unwrap();
    fs::write(
        shim.join("Cargo.toml"),
        format!(
            "[package]\nname = \"pil_shim\"\nversion = \"0.1.0\"\nedition = \"2021\"\npublish = false\n\n[lib]\npath = \"lib.rs\"\ncrate-type = [\"staticlib\"]\n\n[dependencies]\ngimbal_controller = {{ path = {:?} }}\n\n[profile.release]\npanic = \"abort\"\ncodegen-units = 1\n\n[workspace]\n",
            out.join("rust").display().to_string()
        ),
    )
    .unwrap();
    fs::write(
        shim.join("lib.rs"),
        format!(
            "//! The generated crate behind C functions, for the processor-in-the-loop program.\n#![no_std]\n\nuse core::ptr::addr_of_mut;\nuse gimbal_controller::Controller;\n\nstatic mut C: Controller = Controller::new();\n\n#[panic_handler]\nfn panic(_: &core::panic::PanicInfo) -> ! {{\n    loop {{}}\n}}\n\n#[no_mangle]\npub extern \"C\" fn pil_rust_reset() {{\n    unsafe {{ (*addr_of_mut!(C)).reset() }}\n}}\n\n#[no_mangle]\npub extern \"C\" fn pil_rust_step(gyro: &[{t}; 2], cmd: &[{t}; 2], base: &[{t}; {nb}], torque: &mut [{t}; 2]) -> u8 {{\n    let (u, st) = unsafe {{ (*addr_of_mut!(C)).step(*gyro, *cmd, *base) }};\n    *torque = u;\n    st as u8\n}}\n"
        ),
    )
    .unwrap();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let target = dir.join("pil-shim-target");
    let o = Command::new(cargo)
        .args(["build", "--offline", "--release", "--target", "thumbv7em-none-eabihf"])
        .current_dir(&shim)
        .env("CARGO_TARGET_DIR", &target)
        .env_remove("RUSTFLAGS")
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "the Rust crate does not build for thumbv7em-none-eabihf: {}",
        text(&o.stderr)
    );
    target.join("thumbv7em-none-eabihf/release/libpil_shim.a")
}

/// Whether rustup's thumbv7em-none-eabihf target is installed (its core library is there).
fn have_thumb_target() -> bool {
    let o = Command::new("rustc")
        .args(["--print", "target-libdir", "--target", "thumbv7em-none-eabihf"])
        .output();
    let ok = o.ok().filter(|o| o.status.success()).is_some_and(|o| {
        let dir = PathBuf::from(text(&o.stdout).trim());
        fs::read_dir(dir)
            .map(|d| d.flatten().any(|e| e.file_name().to_string_lossy().starts_with("libcore")))
            .unwrap_or(false)
    });
    if !ok {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "the thumbv7em-none-eabihf target is missing, and CI=true: `rustup target add thumbv7em-none-eabihf`"
        );
        eprintln!("thumbv7em-none-eabihf not installed: the Rust part of the PIL test is skipped");
    }
    ok
}

/// Processor in the loop (issue #23): the exported C and the Rust crate built for a Cortex-M4F
/// (Debian's gcc-arm-none-eabi and newlib, this project's own start-up code and linker script in
/// tests/export/pil/, the Rust crate as a thumbv7em-none-eabihf static library), run on QEMU's
/// mps2-an386 board; every golden vector (the run at 1 kHz with a 0.5 N m limit that it hits, and
/// the corner rows) replayed on the emulated CPU and compared bit for bit, f64 and f32; code size
/// and stack printed. `cargo test -p gimbal-cli --test cli -- --ignored pil_ --nocapture`.
#[test]
#[ignore]
fn pil_cortex_m4f_replays_every_vector_bit_for_bit() {
    if !have_tools(
        &["arm-none-eabi-gcc", "arm-none-eabi-size", "arm-none-eabi-nm", "qemu-system-arm"],
        "the PIL test",
    ) {
        return;
    }
    let rust = have_thumb_target();
    let pil = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/export/pil");
    let arch = ["-mcpu=cortex-m4", "-mthumb", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard"];
    for (p, real, bits) in [("f64", "double", "uint64_t"), ("f32", "float", "uint32_t")] {
        let dir = scratch(&format!("pil-{p}"));
        let out = export(&dir, &["--sample-rate-hz", "1000", "--precision", p, "--torque-max", "0.5"]);
        let c = out.join("c");
        fs::write(dir.join("vectors_data.h"), vectors_as_c(&out, p == "f32")).unwrap();
        // the module alone: its size
        let obj = dir.join("gimbal_controller.o");
        let o = Command::new("arm-none-eabi-gcc")
            .args(["-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic", "-c"])
            .args(arch)
            .arg(c.join("gimbal_controller.c"))
            .arg("-o")
            .arg(&obj)
            .output()
            .unwrap();
        assert!(o.status.success(), "arm-none-eabi-gcc rejects the module: {}", text(&o.stderr));
        let size = text(&Command::new("arm-none-eabi-size").arg(&obj).output().unwrap().stdout);
        let nm = text(
            &Command::new("arm-none-eabi-nm").args(["-S", "--size-sort"]).arg(&obj).output().unwrap().stdout,
        );
        let elf = dir.join("pil.elf");
        let mut cmd = Command::new("arm-none-eabi-gcc");
        cmd.args(["-std=c99", "-O2", "-Wall", "-Wextra", "-Werror"])
            .args(arch)
            .arg(format!("-DREAL={real}"))
            .arg(format!("-DBITS={bits}"))
            .arg("-I")
            .arg(&c)
            .arg("-I")
            .arg(&dir)
            .args(["-nostartfiles", "-Wl,--gc-sections", "--specs=nano.specs", "--specs=rdimon.specs", "-T"])
            .arg(pil.join("link.ld"))
            .arg(pil.join("startup.c"))
            .arg(pil.join("main.c"))
            .arg(c.join("gimbal_controller.c"));
        let nb = if csv(&out.join("vectors.csv")).0.iter().any(|h| h == "theta") { 3 } else { 2 };
        if rust {
            cmd.arg("-DPIL_RUST").arg(rust_staticlib(&dir, &out, p, nb));
        }
        let o = cmd.arg("-o").arg(&elf).output().unwrap();
        assert!(o.status.success(), "the PIL program does not link: {}", text(&o.stderr));
        let o = Command::new("timeout")
            .args([
                "600",
                "qemu-system-arm",
                "-M",
                "mps2-an386",
                "-cpu",
                "cortex-m4",
                "-nographic",
                "-monitor",
                "none",
            ])
            .args(["-semihosting-config", "enable=on,target=native", "-kernel"])
            .arg(&elf)
            .output()
            .unwrap();
        let said = text(&o.stdout);
        eprintln!("PIL {p}: {}", said.trim());
        eprintln!("PIL {p}: module size (arm-none-eabi-size, -O2):\n{size}symbols:\n{nm}");
        assert!(
            o.status.success() && said.contains("mismatches 0 status_mismatches 0"),
            "{said}{}",
            text(&o.stderr)
        );
        let rows = csv(&out.join("vectors.csv")).1.len();
        assert!(said.contains(&format!("pil rows {rows} ")), "{said}");
        if rust {
            assert!(said.contains("rust_mismatches 0"), "{said}");
        }
    }
}

/// The C module under clang and gcc at -O2, C99 and GNU99, with and without -march=native (FMA
/// hardware here): 0 outputs or statuses differ from the vectors, f64 and f32; -ffast-math (and
/// -Ofast) refused with the module's #error. `cargo test -p gimbal-cli --test cli -- --ignored
/// c_compilers --nocapture` (.ci/run installs clang).
#[test]
#[ignore]
fn c_compilers_and_flags_give_the_same_bits_and_fast_math_is_refused() {
    if !have_tools(&["gcc", "clang"], "the compiler matrix") {
        return;
    }
    for (p, real) in [("f64", "double"), ("f32", "float")] {
        let dir = scratch(&format!("cc-{p}"));
        let out = export(&dir, &["--sample-rate-hz", "1000", "--precision", p, "--torque-max", "0.5"]);
        let c = out.join("c");
        for cc in ["gcc", "clang"] {
            for std in ["-std=c99", "-std=gnu99"] {
                for march in [None, Some("-march=native")] {
                    let exe = dir.join(format!("drv-{cc}{std}{}", march.unwrap_or("")));
                    let mut flags = vec![std, "-O2", "-Wall", "-Wextra", "-Werror"];
                    flags.extend(march);
                    let (ok, said) = build_and_replay(cc, &flags, real, &c, &exe, "1");
                    eprintln!("{p} {cc} {std} -O2 {}: {}", march.unwrap_or(""), said.trim());
                    assert!(ok && said.contains("mismatches 0 status_mismatches 0"), "{said}");
                }
            }
            for fast in [&["-O2", "-ffast-math"][..], &["-Ofast"][..]] {
                let o = Command::new(cc)
                    .arg("-std=c99")
                    .args(fast)
                    .arg("-c")
                    .arg(c.join("gimbal_controller.c"))
                    .arg("-o")
                    .arg(dir.join("fast.o"))
                    .output()
                    .unwrap();
                let err = text(&o.stderr);
                assert!(
                    !o.status.success() && err.contains("must not be built with -ffast-math"),
                    "{cc} {fast:?}: {err}"
                );
            }
        }
    }
}
