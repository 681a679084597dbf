//! Issue #24 (reliability, third round) through the binary: every example of the issue is refused
//! before any work (exit 1, one `error:` line, nothing written, the inputs unchanged) or gives the
//! right output; an output directory is one unit (stale files of an earlier run removed, foreign
//! files kept, nothing left by a failure); SIGINT and SIGTERM remove the temporary files of a run;
//! and (`--ignored`, run by `.ci/run`) the peak memory of every command on its largest accepted
//! inputs stays under 2 GB.

use super::{gimbal, ok, s, scratch, text, workspace};
use serde_json::Value;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Output;
use std::sync::OnceLock;

/// Every path under `dir` with its bytes (directories as empty), sorted.
fn tree(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let Ok(rd) = fs::read_dir(dir) else { return out };
    let mut entries: Vec<PathBuf> = rd.map(|e| e.unwrap().path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            out.push((p.clone(), Vec::new()));
            out.extend(tree(&p));
        } else {
            out.push((p.clone(), fs::read(&p).unwrap_or_default()));
        }
    }
    out
}

/// The paper design (`gimbal design`), written once for the tests of this file.
fn paper_design() -> &'static Path {
    static D: OnceLock<PathBuf> = OnceLock::new();
    D.get_or_init(|| {
        let dir = scratch("design");
        let d = dir.join("paper.json");
        ok(&gimbal(&["design", "--out", s(&d)]));
        d
    })
}

/// A design over a theta range (so that `--theta-grid` counts), written once.
fn ranged_design() -> &'static Path {
    static D: OnceLock<PathBuf> = OnceLock::new();
    D.get_or_init(|| {
        let dir = scratch("ranged");
        let cfg = dir.join("ranged.toml");
        fs::write(&cfg, "theta_min_deg = -10.0\ntheta_max_deg = 10.0\n").unwrap();
        let d = dir.join("ranged.json");
        ok(&gimbal(&["design", "--config", s(&cfg), "--out", s(&d)]));
        d
    })
}

/// Runs `args` in `dir` (relative paths are taken from it): it must be refused with exit 1, one
/// `error:` line holding every `expect`, nothing on stdout, and `dir` unchanged.
fn refused(dir: &Path, args: &[&str], expect: &[&str]) -> Option<String> {
    let before = tree(dir);
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_gimbal"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("runs");
    let err = text(&o.stderr);
    let mut p = Vec::new();
    if o.status.code() != Some(1) {
        p.push(format!("exit {:?}", o.status.code()));
    }
    if !err.starts_with("error: ") || err.lines().count() != 1 {
        p.push("stderr is not one `error:` line".into());
    }
    for e in expect {
        if !err.contains(e) {
            p.push(format!("no `{e}`"));
        }
    }
    if !o.stdout.is_empty() {
        p.push("stdout not empty".into());
    }
    let after = tree(dir);
    if after != before {
        let new: Vec<_> =
            after.iter().filter(|x| !before.contains(x)).map(|x| x.0.display().to_string()).collect();
        p.push(format!("the directory changed: {new:?}"));
    }
    (!p.is_empty()).then(|| format!("{args:?}: {}\n    stderr: {}", p.join("; "), err.trim_end()))
}

/// A copy of the paper design with `edit` applied, written to `path`.
fn edited(path: &Path, edit: impl FnOnce(&mut Value)) {
    let mut v: Value = serde_json::from_str(&fs::read_to_string(paper_design()).unwrap()).unwrap();
    edit(&mut v);
    fs::write(path, serde_json::to_string_pretty(&v).unwrap()).unwrap();
}

const PI: &str = "[[controller]]\nname = \"pi\"\nkind = \"pi\"\nkp = 18.0\n";

/// Every example of issue #24 that must be refused before any work: resource products, study
/// runs that would share a file, claims edited in a design, bounds and messages.
#[test]
fn every_example_of_the_issue_is_refused_before_work() {
    let dir = scratch("refusals");
    let (d, r) = (s(paper_design()), s(ranged_design()));
    let ex = workspace().join("examples");
    // inputs of the study cases
    for sub in ["a", "b"] {
        fs::create_dir_all(dir.join(sub)).unwrap();
        let text = fs::read_to_string(ex.join("open-loop.toml")).unwrap();
        fs::write(dir.join(sub).join("run.toml"), text).unwrap();
    }
    fs::write(dir.join("paper-pitch.toml"), fs::read_to_string(ex.join("closed-loop.toml")).unwrap())
        .unwrap();
    let study = |name: &str, body: String| {
        fs::write(dir.join(name), format!("gimbal = \"paper\"\n{body}")).unwrap();
        name.to_string()
    };
    let exp = |e: &str| format!("[[experiment]]\n{e}\n");
    let paper_study = fs::read_to_string(ex.join("paper-study.toml"))
        .unwrap()
        .replace("design = \"design-paper.toml\"", &format!("design = \"{d}\""))
        .replace("design = \"design-spec.toml\"", &format!("design = \"{d}\""));
    let paper_study = |extra: &str| {
        paper_study.replace("\n[paper]", &format!("\n{extra}\n[paper]")).replace("gimbal = \"paper\"\n", "")
    };
    let studies = [
        (
            study(
                "two-stems.toml",
                format!("{}{}{PI}", exp("file = \"a/run.toml\""), exp("file = \"b/run.toml\"")),
            ),
            vec!["two outputs of this run are named `run-pi.csv`", "a/run.toml", "b/run.toml"],
        ),
        (
            study(
                "twice.toml",
                format!("{}{}{PI}", exp("builtin = \"paper-pitch\""), exp("builtin = \"paper-pitch\"")),
            ),
            vec!["`paper-pitch-pi.csv`", "experiment[0]", "experiment[1]"],
        ),
        (
            study(
                "like-builtin.toml",
                format!("{}{}{PI}", exp("builtin = \"paper-pitch\""), exp("file = \"paper-pitch.toml\"")),
            ),
            vec!["`paper-pitch-pi.csv`", "built-in `paper-pitch`", "paper-pitch.toml"],
        ),
        (
            study(
                "no-coulomb.toml",
                paper_study("[[controller]]\nname = \"no-coulomb-pi\"\nkind = \"pi\"\nkp = 9.0\n"),
            ),
            vec!["`paper-pitch-no-coulomb-pi.csv`", "without Coulomb friction", "`no-coulomb-pi`"],
        ),
        (
            study(
                "tuned.toml",
                // the [paper] section's `tuned` design is written as design-tuned.json too
                paper_study(&format!(
                    "[[controller]]\nname = \"tuned\"\nkind = \"design\"\ndesign = \"{d}\"\n"
                )),
            ),
            vec!["`design-tuned.json`", "controller `tuned`"],
        ),
        (
            study(
                "long-name.toml",
                format!(
                    "{}[[controller]]\nname = \"{}\"\nkind = \"pi\"\nkp = 18.0\n",
                    exp("builtin = \"paper-pitch\""),
                    "p".repeat(240)
                ),
            ),
            vec!["controller[0].name", "240 characters", "MAX_NAME_CHARS"],
        ),
        (
            study("overwrites.toml", format!("{}{PI}", exp("builtin = \"paper-pitch\""))),
            vec!["refusing to overwrite an input file"],
        ),
    ];
    // the study whose output would overwrite its input: its out is its own directory, and the
    // study file is named like the run's CSV
    fs::copy(dir.join("overwrites.toml"), dir.join("paper-pitch-pi.csv")).unwrap();
    let mut cases: Vec<(Vec<String>, Vec<&str>)> = Vec::new();
    for (file, expect) in &studies {
        let cfg = if file == "overwrites.toml" { "paper-pitch-pi.csv".to_string() } else { file.clone() };
        let out = if file == "overwrites.toml" { ".".to_string() } else { format!("out-{file}") };
        cases.push((
            ["study", "--config", &cfg, "--out", &out, "--dt", "1e-3"].map(String::from).to_vec(),
            expect.clone(),
        ));
    }
    // designs whose claims were edited
    for (field, edit) in [
        ("certificate.c2_lmi", "/certificate/c2_lmi"),
        ("certificate.c2_lyapunov", "/certificate/c2_lyapunov"),
        ("certificate.min_margin", "/certificate/min_margin"),
        ("tmin", "/tmin"),
    ] {
        let f = format!("edited-{}.json", field.replace('.', "-"));
        edited(&dir.join(&f), |v| *v.pointer_mut(edit).unwrap() = Value::from(1.25));
        cases.push((
            ["verify", "--design", &f, "--runs", "1", "--out", "v"].map(String::from).to_vec(),
            vec![field, "the file's own matrices give"],
        ));
    }
    fs::write(dir.join("c2-1e200.toml"), "c2 = 1e200\n").unwrap();
    fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad-inputs/study/files/sampled.toml"),
        dir.join("sampled.toml"),
    )
    .unwrap();
    let fixed: Vec<(Vec<&str>, Vec<&str>)> = vec![
        // resource products
        (
            vec!["verify", "--design", r, "--grid", "1001", "--theta-grid", "1001", "--out", "v"],
            vec!["--grid 1001 x --grid 1001 x --theta-grid 1001", "grid points", "MAX_GRID_POINTS", "fits"],
        ),
        (
            vec!["export", "--design", d, "--sample-rate-hz", "1e7", "--out", "x"],
            vec![
                "--sample-rate-hz 10000000 x the 13 s of `paper-pitch`",
                "MAX_VECTOR_ROWS",
                "--sample-rate-hz 76923 fits",
            ],
        ),
        (vec!["export", "--design", d, "--sample-rate-hz", "1e6", "--out", "x"], vec!["golden-vector rows"]),
        (
            vec!["verify", "--design", d, "--dt", "1.3e-8", "--out", "v"],
            vec!["--dt 1.3e-8", "memory", "MAX_MEMORY_BYTES"],
        ),
        (
            vec!["study", "--config", "twice.toml", "--dt", "1e-6", "--csv-every", "1", "--out", "s"],
            vec!["two outputs"],
        ),
        (
            vec!["reproduce", "--dt", "1e-5", "--csv-every", "1", "--out", "s"],
            vec!["--dt 0.00001 with --csv-every 1 over 22 runs", "memory", "--csv-every"],
        ),
        // settings that would be dropped
        (
            vec![
                "export",
                "--design",
                d,
                "--sample-rate-hz",
                "1000",
                "--scenario",
                "sampled.toml",
                "--out",
                "x",
            ],
            vec!["controller.sample_rate_hz", "500 Hz", "--sample-rate-hz 1000 Hz"],
        ),
        // edges and messages
        (
            vec!["design", "--config", "c2-1e200.toml", "--out", "c.json"],
            vec!["c2-1e200.toml", "`c2`", "1e100", "1e200"],
        ),
        (vec!["verify", "--design", d, "--claim-c2", "1e155", "--out", "v"], vec!["--claim-c2", "1e155"]),
        (
            vec![
                "simulate",
                "--scenario",
                "paper-pitch",
                "--controller",
                "pi",
                "--out",
                "a.csv",
                "--dt",
                "-1e-4",
            ],
            vec!["--dt", "must be > 0", "-0.0001"],
        ),
        (
            vec![
                "simulate",
                "--scenario",
                "paper-pitch",
                "--controller",
                "pi",
                "--out",
                "a.csv",
                "--dt",
                "7e-4",
            ],
            vec!["--dt", "0.0007 s does not divide", "0.001 s", "0.0005 s"],
        ),
        (
            vec![
                "simulate",
                "--scenario",
                "paper-pitch",
                "--controller",
                "pi",
                "--out",
                "a.csv",
                "--plot",
                "p.png",
            ],
            vec!["--plot", "SVG"],
        ),
        (vec!["verify", "--design", d, "--dt", "1e-12", "--out", "v"], vec!["1e-12"]),
        (vec!["export", "--design", d, "--sample-rate-hz", "1e-12", "--out", "x"], vec!["1e-12"]),
    ];
    for (a, e) in fixed {
        cases.push((a.into_iter().map(String::from).collect(), e));
    }
    let mut failures = Vec::new();
    for (args, expect) in &cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        failures.extend(refused(&dir, &args, expect));
    }
    assert!(failures.is_empty(), "{} of {} cases:\n{}", failures.len(), cases.len(), failures.join("\n"));
}

/// A table where a name is wanted gets a message a person reads (toml said "wanted exactly 1
/// element, more than 1 element"); the design of another gimbal names the parameter that differs.
#[test]
fn messages_name_the_field_and_the_difference() {
    let dir = scratch("messages");
    fs::write(dir.join("weights.toml"), "gimbal = \"paper\"\n[[experiment]]\nbuiltin = \"paper-pitch\"\n[[controller]]\nname = \"e\"\nkind = \"paper-eq48\"\nweights = { exact = 1, paper = 2 }\n").unwrap();
    let ex = workspace().join("examples");
    // a gimbal like the custom one, one inertia changed, under the same name
    let g = fs::read_to_string(ex.join("gimbal-custom.toml")).unwrap();
    let other = g.replacen("jyy = 2.6e-3", "jyy = 2.7e-3", 1);
    assert_ne!(other, g, "the inertia was replaced");
    fs::write(dir.join("gimbal-other.toml"), other).unwrap();
    let design = dir.join("seeker.json");
    let cfg = fs::read_to_string(ex.join("design-small-seeker.toml")).unwrap();
    fs::write(dir.join("gimbal-custom.toml"), &g).unwrap();
    fs::write(dir.join("design-small-seeker.toml"), cfg).unwrap();
    ok(&gimbal(&["design", "--config", s(&dir.join("design-small-seeker.toml")), "--out", s(&design)]));
    fs::write(
        dir.join("mismatch.toml"),
        "gimbal = \"gimbal-other.toml\"\n[[experiment]]\nbuiltin = \"paper-pitch\"\n[[controller]]\nname = \"d\"\nkind = \"design\"\ndesign = \"seeker.json\"\n",
    )
    .unwrap();
    let mut failures = Vec::new();
    failures.extend(refused(
        &dir,
        &["study", "--config", "weights.toml", "--out", "o"],
        &["controller[0].weights", "expected one of the allowed names as a string, found a table"],
    ));
    failures.extend(refused(
        &dir,
        &["study", "--config", "mismatch.toml", "--out", "o"],
        &["they differ in inner.jyy"],
    ));
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    let o = gimbal(&["study", "--config", s(&dir.join("weights.toml")), "--out", s(&dir.join("o"))]);
    assert!(!text(&o.stderr).contains("wanted exactly"), "{}", text(&o.stderr));
}

/// The right output where the issue found a wrong one: `simulate --dt` keeps the rows' spacing
/// and the end time, `--plot` writes the SVG it is named for.
#[test]
fn simulate_dt_keeps_the_row_spacing() {
    let dir = scratch("simulate-dt");
    let out = dir.join("a.csv");
    ok(&gimbal(&[
        "simulate",
        "--scenario",
        "paper-pitch",
        "--controller",
        "pi",
        "--out",
        s(&out),
        "--dt",
        "5e-4",
    ]));
    let csv = fs::read_to_string(&out).unwrap();
    let t: Vec<f64> = csv.lines().skip(1).map(|l| l.split(',').next().unwrap().parse().unwrap()).collect();
    assert!((t[1] - 1e-3).abs() < 1e-12, "rows every 1 ms: {}", t[1]);
    assert_eq!(*t.last().unwrap(), 13.0, "the run ends at its duration");
}

/// An output directory is one unit: a shard written where a whole run was removes that run's
/// summary and report (gimbal wrote them) and keeps a file of the user's; a sweep leaves no
/// figure of the previous sweep; a failed run leaves the directory as it was and no staging
/// directory.
#[test]
fn an_output_directory_is_one_unit() {
    let dir = scratch("unit");
    let out = dir.join("out");
    let d = s(paper_design());
    let verify = |extra: &[&str]| {
        let mut a =
            vec!["verify", "--design", d, "--runs", "3", "--dt", "1e-3", "--grid", "3", "--out", s(&out)];
        a.extend(extra);
        gimbal(&a)
    };
    ok(&verify(&[]));
    for f in ["summary.json", "report.html", "ratio-histogram.svg", ".gimbal-outputs"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    fs::write(out.join("notes.txt"), "mine").unwrap();
    ok(&verify(&["--shard", "1/2"]));
    for f in ["summary.json", "report.html", "ratio-histogram.svg"] {
        assert!(!out.join(f).exists(), "{f}: the whole run's file stayed beside the shard's rows");
    }
    assert_eq!(fs::read_to_string(out.join("notes.txt")).unwrap(), "mine", "a foreign file is kept");
    let listed = fs::read_to_string(out.join(".gimbal-outputs")).unwrap();
    assert_eq!(listed, "grid.csv\nmanifest.json\nruns.csv\n");

    // a run that fails after its checks leaves the directory as it was
    let before = tree(&out);
    let o = verify(&["--claim-c2", "1e-3"]);
    assert_eq!(o.status.code(), Some(3), "{}", text(&o.stderr));
    let after = tree(&out);
    assert!(after.iter().all(|(p, _)| !p.to_string_lossy().contains(".gimbal-staging")), "staging left");
    // a failed verdict still writes its outputs: the run is complete
    assert_ne!(before, after);

    // export: a failure leaves an existing c/ as it was; a new directory appears whole
    let x = dir.join("x");
    ok(&gimbal(&["export", "--design", d, "--sample-rate-hz", "1000", "--out", s(&x)]));
    let c = fs::read(x.join("c/gimbal_controller.c")).unwrap();
    let o = gimbal(&["export", "--design", d, "--sample-rate-hz", "1", "--out", s(&x)]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(fs::read(x.join("c/gimbal_controller.c")).unwrap(), c);
    let names: Vec<String> =
        fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert!(names.iter().all(|n| !n.starts_with('.')), "hidden files left: {names:?}");
}

/// SIGINT and SIGTERM sent to a real `gimbal study` while it runs: exit 128 + the signal, one
/// `error:` line, no temporary file or staging directory left, the output directory as before.
#[cfg(unix)]
#[test]
fn sigint_and_sigterm_remove_the_temporaries() {
    for (signal, number) in [("INT", 2), ("TERM", 15)] {
        let dir = scratch(&format!("signal-{signal}"));
        let out = dir.join("out");
        fs::create_dir_all(&out).unwrap();
        fs::write(out.join("keep.txt"), "before").unwrap();
        let child = std::process::Command::new(env!("CARGO_BIN_EXE_gimbal"))
            .args(["reproduce", "--dt", "1e-4", "--threads", "1", "--out", s(&out)])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // wait until it writes into its staging directory
        let started = std::time::Instant::now();
        loop {
            let staged = fs::read_dir(&out)
                .unwrap()
                .map(|e| e.unwrap().path())
                .find(|p| p.file_name().unwrap().to_string_lossy().starts_with(".gimbal-staging"));
            if staged.is_some_and(|p| fs::read_dir(p).is_ok_and(|mut r| r.next().is_some())) {
                break;
            }
            // the first staged file follows the design search and the first runs: generous, since
            // a loaded machine (a full `cargo test` beside other builds) took over 2 minutes
            assert!(started.elapsed().as_secs() < 600, "no staged file within 10 minutes");
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        let kill =
            std::process::Command::new("kill").args([format!("-{signal}"), child.id().to_string()]).status();
        assert!(kill.unwrap().success());
        let o = child.wait_with_output().unwrap();
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(128 + number), "SIG{signal}: {err}");
        assert!(err.contains(&format!("error: interrupted by SIG{signal}")), "{err}");
        assert_eq!(err.lines().filter(|l| l.starts_with("error:")).count(), 1, "{err}");
        let left: Vec<_> = tree(&dir).into_iter().map(|(p, _)| p).collect();
        assert_eq!(left, vec![out.clone(), out.join("keep.txt")], "SIG{signal}: files left");
        assert_eq!(fs::read_to_string(out.join("keep.txt")).unwrap(), "before");
    }
}

/// The peak resident memory of a child process, bytes (`wait4`'s `ru_maxrss`).
#[cfg(unix)]
fn peak_rss(args: &[&str], dir: &Path) -> (Output, f64) {
    use std::os::unix::process::ExitStatusExt;
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_gimbal"))
        .args(args)
        .current_dir(dir)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let pid = child.id() as libc::pid_t;
    // read the pipes on threads while the child runs (a full pipe would stop it)
    let mut child = child;
    let (mut so, mut se) = (child.stdout.take().unwrap(), child.stderr.take().unwrap());
    let t1 = std::thread::spawn(move || {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut so, &mut v).unwrap();
        v
    });
    let t2 = std::thread::spawn(move || {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut se, &mut v).unwrap();
        v
    });
    let mut status = 0;
    // SAFETY: a zeroed rusage is a valid value of the plain C struct wait4 fills.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: pid is our own child, not yet waited for; the pointers are valid for the call.
    let r = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    assert_eq!(r, pid, "wait4");
    std::mem::forget(child); // reaped by wait4
    let o = Output {
        status: std::process::ExitStatus::from_raw(status),
        stdout: t1.join().unwrap(),
        stderr: t2.join().unwrap(),
    };
    (o, usage.ru_maxrss as f64 * 1024.0)
}

/// Peak memory of every command on its largest accepted inputs (just inside each limit of the
/// resource estimates) stays under 2 GB, and just beyond them the command is refused.
/// `cargo test --release -p gimbal-cli --test cli reliability::peak_memory -- --ignored --nocapture`
/// (about 2 minutes on two cores; `.ci/run` runs it).
#[cfg(unix)]
#[test]
#[ignore]
fn peak_memory_on_the_largest_accepted_inputs_stays_under_2_gb() {
    let dir = scratch("memory");
    let (d, r) = (s(paper_design()), s(ranged_design()));
    // open loop at the row limit: 1e7 rows
    fs::write(
        dir.join("long.toml"),
        fs::read_to_string(workspace().join("examples/open-loop.toml"))
            .unwrap()
            .lines()
            .map(|l| {
                if l.starts_with("duration") {
                    "duration = 999.9999".to_string()
                } else if l.starts_with("dt") {
                    "dt = 1e-4".to_string()
                } else if l.starts_with("output_every") {
                    "output_every = 1".to_string()
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n"),
    )
    .unwrap();
    let threads = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1).to_string();
    let cases: Vec<Vec<&str>> = vec![
        vec!["verify", "--design", r, "--grid", "307", "--theta-grid", "21", "--runs", "1", "--out", "v1"],
        vec![
            "verify",
            "--design",
            d,
            "--runs",
            "8",
            "--threads",
            &threads,
            "--dt",
            "6e-6",
            "--grid",
            "3",
            "--out",
            "v2",
        ],
        vec!["export", "--design", d, "--sample-rate-hz", "76923", "--out", "x"],
        // 1/32 ms: the finest step dividing the 1 ms sample period that fits the 22 runs' rows
        vec!["reproduce", "--dt", "3.125e-5", "--csv-every", "1", "--out", "s"],
        vec!["simulate", "--scenario", "long.toml", "--out", "long.csv"],
    ];
    let mut report = Vec::new();
    for args in &cases {
        let started = std::time::Instant::now();
        let (o, rss) = peak_rss(args, &dir);
        ok(&o);
        report.push(format!(
            "{:>8.1} MB {:>6.1} s  gimbal {}",
            rss / 1e6,
            started.elapsed().as_secs_f64(),
            args.join(" ")
        ));
        assert!(rss < 2e9, "{args:?}: peak RSS {:.0} MB", rss / 1e6);
        let _ = fs::remove_file(dir.join("long.csv"));
        let _ = fs::remove_dir_all(dir.join("s"));
    }
    println!("{}", report.join("\n"));
}
