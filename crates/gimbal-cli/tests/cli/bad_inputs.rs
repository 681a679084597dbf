//! The bad-input corpus: scenarios, design configs, sweep configs and design JSON files are run
//! through the binary, each must be refused with its exit code and a one-line message naming
//! the field, without a panic and without writing an output file. Also: every subcommand refuses
//! an unwritable `--out` before doing any work, and binary garbage or an empty file is refused
//! wherever a file is read.
//!
//! Corpus format: a TOML file's leading comment lines hold one or more `# expect: <substring>`
//! and optionally `# exit: <code>` (default 1). The subdirectory says which command reads the file:
//!
//! | directory | command |
//! | --- | --- |
//! | top level | `gimbal simulate --scenario FILE --out OUT.csv` (`gimbals/`: the gimbal files they name) |
//! | `design/` | `gimbal design --config FILE --out OUT.json` |
//! | `sweep/` | `gimbal sweep --config FILE --out DIR` (no file may appear under DIR) |
//!
//! JSON files cannot hold comments: `design-json/` is run through `gimbal verify --design FILE
//! --out DIR` with the expectations of the table [`JSON_CASES`] (the same files are checked through
//! the library loader in `crates/gimbal/tests/robust/design_json.rs`).

use super::{gimbal, scratch, text, workspace};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad-inputs")
}

/// The expectations in a corpus file's leading comments (see the module documentation).
fn expectations(path: &Path) -> (Vec<String>, i32) {
    let body = fs::read_to_string(path).unwrap();
    let mut expects = Vec::new();
    let mut exit = 1;
    for line in body.lines().take_while(|l| l.starts_with('#')) {
        if let Some(e) = line.strip_prefix("# expect:") {
            expects.push(e.trim().to_string());
        } else if let Some(c) = line.strip_prefix("# exit:") {
            exit = c.trim().parse().expect("bad `# exit:` line");
        }
    }
    assert!(!expects.is_empty(), "{}: no `# expect:` line", path.display());
    (expects, exit)
}

/// What went wrong with one run, if anything: exit code, one `error:` line with every expected
/// substring, no panic, nothing on stdout.
fn problems(o: &Output, expects: &[String], exit: i32) -> Vec<String> {
    let stderr = text(&o.stderr);
    let mut p = Vec::new();
    if o.status.code() != Some(exit) {
        p.push(format!("exit code {:?}, expected {exit}", o.status.code()));
    }
    if !stderr.starts_with("error: ") || stderr.lines().count() != 1 {
        p.push("stderr is not one `error: ` line".to_string());
    }
    if stderr.contains("panicked") || stderr.contains("RUST_BACKTRACE") || stderr.contains("internal error") {
        p.push("panicked".to_string());
    }
    for e in expects {
        if !stderr.contains(e.as_str()) {
            p.push(format!("stderr lacks `{e}`"));
        }
    }
    if !o.stdout.is_empty() {
        p.push(format!("stdout not empty: {}", text(&o.stdout)));
    }
    p
}

/// Runs `args`, which must be refused (exit 1) with every one of `expects` in its one error line
/// (see [`problems`]); returns what went wrong, with the command and its stderr, if anything did.
fn refusal_problem<S: AsRef<str>>(args: &[S], expects: &[&str]) -> Option<String> {
    let args: Vec<&str> = args.iter().map(AsRef::as_ref).collect();
    let o = gimbal(&args);
    let expects: Vec<String> = expects.iter().map(|s| s.to_string()).collect();
    let p = problems(&o, &expects, 1);
    (!p.is_empty()).then(|| format!("{args:?}: {}\n    stderr: {}", p.join("; "), text(&o.stderr).trim_end()))
}

/// Every file (not directory) under `dir`, recursively.
fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() { out.extend(files_under(&p)) } else { out.push(p) }
    }
    out
}

/// Runs every `*.toml` of `corpus/<sub>` with `args(file, out)` and checks each (see
/// [`problems`]) and that no output was written; returns the number of files run.
fn run_corpus(sub: &str, ext: &str, args: impl Fn(&str, &str) -> Vec<String>) -> usize {
    let dir = corpus().join(sub);
    let mut files: Vec<PathBuf> = fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    let out_dir = scratch(sub);
    let mut failures = Vec::new();
    for file in &files {
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        let (expects, exit) = expectations(file);
        let out = out_dir.join(format!("{name}.{ext}"));
        let a = args(file.to_str().unwrap(), out.to_str().unwrap());
        let o = gimbal(&a.iter().map(String::as_str).collect::<Vec<_>>());
        let p = problems(&o, &expects, exit);
        if !p.is_empty() {
            failures.push(format!(
                "{sub}/{name}: {}\n    stderr: {}",
                p.join("; "),
                text(&o.stderr).trim_end()
            ));
        }
    }
    let left = files_under(&out_dir);
    assert!(left.is_empty(), "output files written on error: {left:?}");
    assert!(
        failures.is_empty(),
        "{} of {} bad inputs misbehaved:\n{}",
        failures.len(),
        files.len(),
        failures.join("\n")
    );
    files.len()
}

#[test]
fn bad_scenarios_are_refused_cleanly() {
    let n = run_corpus("", "csv", |file, out| {
        ["simulate", "--scenario", file, "--out", out].map(String::from).to_vec()
    });
    assert!(n >= 30, "scenario corpus shrank: {n} files");
}

#[test]
fn bad_design_configs_are_refused_cleanly() {
    let n = run_corpus("design", "json", |file, out| {
        ["design", "--config", file, "--out", out].map(String::from).to_vec()
    });
    assert!(n >= 30, "design corpus shrank: {n} files");
}

#[test]
fn bad_sweep_configs_are_refused_cleanly() {
    let n = run_corpus("sweep", "out", |file, out| {
        ["sweep", "--config", file, "--out", out].map(String::from).to_vec()
    });
    assert!(n >= 15, "sweep corpus shrank: {n} files");
}

/// Issue #24: study files whose runs or designs would share an output file, whose names are too
/// long or not file names, or whose values are of the wrong form, are refused before any run;
/// `study/a`, `study/b` and `study/files` hold the files they name.
#[test]
fn bad_study_files_are_refused_before_any_run() {
    let n = run_corpus("study", "out", |file, out| {
        ["study", "--config", file, "--out", out, "--dt", "1e-3"].map(String::from).to_vec()
    });
    assert!(n >= 9, "study corpus shrank: {n} files");
}

/// A directory named like a built-in experiment (`paper-pitch` in the working directory) is
/// refused as a directory by every command that takes `--scenario` (`simulate --controller`
/// panicked on it), and nothing is written.
#[test]
fn a_directory_named_like_a_builtin_experiment_is_refused() {
    let dir = scratch("builtin-name-dir");
    let o = gimbal(&["design", "--out", dir.join("paper.json").to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    fs::create_dir(dir.join("paper-pitch")).unwrap();
    let cases: [&[&str]; 3] = [
        &["simulate", "--scenario", "paper-pitch", "--controller", "pi", "--out", "x.csv"],
        &["simulate", "--scenario", "paper-pitch", "--out", "x.csv"],
        &[
            "export",
            "--design",
            "paper.json",
            "--sample-rate-hz",
            "1000",
            "--scenario",
            "paper-pitch",
            "--out",
            "e",
        ],
    ];
    for args in cases {
        let o = Command::new(env!("CARGO_BIN_EXE_gimbal")).args(args).current_dir(&dir).output().unwrap();
        let p = problems(&o, &["paper-pitch".into(), "it is a directory".into()], 1);
        assert!(p.is_empty(), "{args:?}: {}\n    stderr: {}", p.join("; "), text(&o.stderr));
    }
    let mut left: Vec<_> = fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    left.sort();
    assert_eq!(
        left,
        vec![std::ffi::OsString::from("paper-pitch"), "paper.json".into()],
        "outputs left behind"
    );
}

/// Bytes that are no text file: a PNG header, NUL bytes, invalid UTF-8.
const GARBAGE: &[u8] = b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\xff\xfe\x00\x01garbage";

/// Binary garbage, an empty file and a directory are refused by name wherever a file is read.
#[test]
fn garbage_empty_and_directory_inputs() {
    let dir = scratch("garbage");
    let garbage = dir.join("garbage.toml");
    fs::write(&garbage, GARBAGE).unwrap();
    let empty = dir.join("empty.toml");
    fs::write(&empty, "").unwrap();
    let sub = dir.join("a-directory.toml");
    fs::create_dir_all(&sub).unwrap();
    let out = dir.join("out/x.csv");
    let o = |s: &Path| s.to_str().unwrap().to_string();
    let cases: Vec<(Vec<String>, Vec<&str>)> = vec![
        (
            vec!["simulate".into(), "--scenario".into(), o(&garbage), "--out".into(), o(&out)],
            vec!["garbage.toml", "not UTF-8 text"],
        ),
        (
            vec!["simulate".into(), "--scenario".into(), o(&empty), "--out".into(), o(&out)],
            vec!["empty.toml", "the file is empty", "missing field `duration`"],
        ),
        (
            vec!["simulate".into(), "--scenario".into(), o(&sub), "--out".into(), o(&out)],
            vec!["a-directory.toml"],
        ),
        (
            vec![
                "simulate".into(),
                "--scenario".into(),
                o(&garbage),
                "--controller".into(),
                "ftb".into(),
                "--out".into(),
                o(&out),
            ],
            vec!["garbage.toml", "not UTF-8 text"],
        ),
    ];
    let mut failures = Vec::new();
    for (args, expects) in cases {
        let r = gimbal(&args.iter().map(String::as_str).collect::<Vec<_>>());
        let expects: Vec<String> = expects.into_iter().map(String::from).collect();
        let p = problems(&r, &expects, 1);
        if !p.is_empty() {
            failures.push(format!("{args:?}: {}\n    stderr: {}", p.join("; "), text(&r.stderr).trim_end()));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(!out.exists());
}

/// Every subcommand that writes files refuses an output it cannot write, before any work, with
/// exit 1 and the path in the message; nothing is left behind.
#[test]
fn unwritable_outputs_are_refused_for_every_subcommand() {
    let dir = scratch("unwritable");
    let a_file = dir.join("a-file");
    fs::write(&a_file, "x").unwrap();
    let scenario = workspace().join("examples/open-loop.toml");
    let closed = workspace().join("examples/closed-loop.toml");
    let design = workspace().join("examples/design-paper.toml");
    let (scenario, closed, design) =
        (scenario.to_str().unwrap(), closed.to_str().unwrap(), design.to_str().unwrap());
    let good = dir.join("good.csv");
    let good = good.to_str().unwrap();
    let unwritable: Vec<(String, &str)> = vec![
        (dir.to_str().unwrap().to_string(), "is a directory"),
        (a_file.join("x.out").to_str().unwrap().to_string(), "a-file"),
        ("/proc/gimbal-no-such-dir/x.out".to_string(), "/proc/gimbal-no-such-dir"),
    ];
    let mut failures = Vec::new();
    for (out, expect) in &unwritable {
        let commands: Vec<Vec<&str>> = vec![
            vec!["simulate", "--scenario", scenario, "--out", out],
            vec!["simulate", "--scenario", closed, "--out", out],
            vec!["simulate", "--scenario", "paper-pitch", "--controller", "pi", "--out", out],
            vec![
                "simulate",
                "--scenario",
                "paper-pitch",
                "--controller",
                "ftb",
                "--out",
                good,
                "--metrics",
                out,
            ],
            vec!["design", "--out", out],
            vec!["design", "--config", design, "--out", out],
        ];
        failures.extend(commands.iter().filter_map(|args| refusal_problem(args, &[expect])));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    let left: Vec<_> = fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(left, vec![std::ffi::OsString::from("a-file")], "outputs left behind");
}

/// (design JSON file, a substring its error must contain).
const JSON_CASES: &[(&str, &str)] = &[
    ("truncated.json", "truncated"),
    ("empty.json", "the file is empty"),
    ("garbage.json", "not UTF-8 text"),
    ("nan-literal.json", "not valid JSON"),
    ("null-gain.json", "field `gains[0][1][3]`: wrong type: expected a number, found null"),
    ("gain-wrong-shape.json", "gains[0]"),
    ("tampered-gain.json", "certificate.L[0]"),
    ("tampered-certificate.json", "certificate"),
    ("unknown-key.json", "did you mean `gains`?"),
    ("missing-certificate.json", "missing field `certificate`"),
    ("wrong-format.json", "gimbal-desing"),
    ("tampered-vertex.json", "does not match"),
    ("wrong-type-version.json", "field `version`: wrong type"),
    ("trailing-garbage.json", "trailing"),
    ("number-out-of-range.json", "out of range"),
    ("tampered-lambda.json", "certificate"),
    ("negative-inertia.json", "inner.jyy"),
    ("tampered-c2.json", "c2"),
    ("too-few-gains.json", "3 gains for 4 vertices"),
    ("r-not-symmetric.json", "symmetric"),
    // issue #24: every claim the tool prints is re-derived from the matrices
    ("claim-c2-lmi.json", "field `certificate.c2_lmi`: is 1, but the file's own matrices give"),
    ("claim-c2-lyapunov.json", "field `certificate.c2_lyapunov`"),
    ("claim-min-margin.json", "field `certificate.min_margin`"),
    ("claim-tmin.json", "field `tmin`"),
    ("claim-spectra.json", "field `spectra.max_real`"),
];

#[test]
fn bad_design_json_files_are_refused_by_verify() {
    let dir = corpus().join("design-json");
    let out_dir = scratch("design-json");
    let mut failures = Vec::new();
    for (name, expect) in JSON_CASES {
        let file = dir.join(name);
        let out = out_dir.join(format!("{name}.out"));
        let args =
            ["verify", "--design", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--runs", "1"];
        let o = gimbal(&args);
        let p = problems(&o, &[name.to_string(), expect.to_string()], 1);
        if !p.is_empty() {
            failures.push(format!("{name}: {}\n    stderr: {}", p.join("; "), text(&o.stderr).trim_end()));
        }
    }
    let left = files_under(&out_dir);
    assert!(left.is_empty(), "output files written on error: {left:?}");
    assert!(
        failures.is_empty(),
        "{} of {} misbehaved:\n{}",
        failures.len(),
        JSON_CASES.len(),
        failures.join("\n")
    );
    let on_disk = fs::read_dir(&dir).unwrap().count();
    assert_eq!(on_disk, JSON_CASES.len(), "a design-json file without an entry in JSON_CASES");
}

/// The subcommands that write a directory (`sweep`, `verify`, `reproduce`) refuse one they cannot
/// create or write, before any work, with exit 1 and the path; nothing is left behind.
#[test]
fn unwritable_output_directories_are_refused() {
    let dir = scratch("unwritable-dirs");
    let design = dir.join("paper.json");
    let o = gimbal(&["design", "--out", design.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let a_file = dir.join("a-file");
    fs::write(&a_file, "x").unwrap();
    let sweep = workspace().join("examples/sweep-c2.toml");
    let (sweep, design) = (sweep.to_str().unwrap(), design.to_str().unwrap());
    let bad: Vec<(String, &str)> = vec![
        (a_file.to_str().unwrap().to_string(), "a-file"),
        (a_file.join("sub").to_str().unwrap().to_string(), "a-file"),
        ("/proc/gimbal-no-such-dir/out".to_string(), "/proc/gimbal-no-such-dir"),
    ];
    let mut failures = Vec::new();
    for (out, expect) in &bad {
        let commands: Vec<Vec<&str>> = vec![
            vec!["sweep", "--config", sweep, "--out", out],
            vec!["verify", "--design", design, "--out", out, "--runs", "1"],
            vec!["reproduce", "--out", out],
        ];
        failures.extend(commands.iter().filter_map(|args| refusal_problem(args, &[expect])));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    let mut left: Vec<_> = fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    left.sort();
    assert_eq!(left, vec![std::ffi::OsString::from("a-file"), "paper.json".into()], "outputs left behind");
}

/// A snapshot of every file under `dir`: (path, file type, bytes) with links not followed.
fn snapshot(dir: &Path) -> Vec<(PathBuf, String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut entries: Vec<_> = fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    entries.sort();
    for p in entries {
        let ft = fs::symlink_metadata(&p).unwrap().file_type();
        if ft.is_dir() {
            out.push((p.clone(), "dir".into(), Vec::new()));
            out.extend(snapshot(&p));
        } else if ft.is_file() {
            out.push((p.clone(), "file".into(), fs::read(&p).unwrap()));
        } else if ft.is_symlink() {
            out.push((
                p.clone(),
                "link".into(),
                fs::read_link(&p).unwrap().into_os_string().into_encoded_bytes(),
            ));
        } else {
            out.push((p.clone(), format!("{ft:?}"), Vec::new()));
        }
    }
    out
}

/// Output safety (the rule in `gimbal::io`), for every command that writes: outputs that are a
/// FIFO, a device, a directory or a symbolic link, or that are an input of the same run (named
/// directly, through another file, or by a hard link), and two outputs on one path, are refused
/// before any work with exit 1 and one line naming the path; every file is unchanged afterwards.
/// Also the flags that do not apply to a run.
#[cfg(unix)]
#[test]
fn outputs_never_destroy_inputs_or_special_files() {
    use std::os::unix::fs::symlink;
    let dir = scratch("output-safety");
    let w = |name: &str| dir.join(name).to_str().unwrap().to_string();
    // inputs
    for f in [
        "open-loop.toml",
        "closed-loop.toml",
        "custom-gimbal.toml",
        "gimbal-custom.toml",
        "design-paper.toml",
    ] {
        fs::copy(workspace().join("examples").join(f), dir.join(f)).unwrap();
    }
    fs::write(
        dir.join("design-custom.toml"),
        fs::read_to_string(dir.join("design-paper.toml"))
            .unwrap()
            .replace("gimbal = \"paper\"", "gimbal = \"gimbal-custom.toml\""),
    )
    .unwrap();
    let o = gimbal(&["design", "--out", &w("paper.json")]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    fs::hard_link(dir.join("open-loop.toml"), dir.join("hard-link.toml")).unwrap();
    // special outputs
    let fifo = w("a-fifo");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    fs::write(dir.join("link-target.csv"), "keep me").unwrap();
    symlink(dir.join("link-target.csv"), dir.join("link.csv")).unwrap();
    symlink(dir.join("nowhere.csv"), dir.join("dangling.csv")).unwrap();
    fs::create_dir(dir.join("a-dir")).unwrap();
    let before = snapshot(&dir);
    let dev_null_was_device = {
        use std::os::unix::fs::FileTypeExt;
        fs::symlink_metadata("/dev/null").unwrap().file_type().is_char_device()
    };

    let open = w("open-loop.toml");
    let closed = w("closed-loop.toml");
    let custom = w("custom-gimbal.toml");
    let paper_json = w("paper.json");
    let cases: Vec<(Vec<String>, Vec<&str>)> = vec![
        // special files as --out
        (vec!["simulate", "--scenario", &open, "--out", &fifo].map_s(), vec!["a-fifo", "FIFO"]),
        (vec!["simulate", "--scenario", &open, "--out", "/dev/null"].map_s(), vec!["/dev/null", "device"]),
        (vec!["simulate", "--scenario", &open, "--out", &w("a-dir")].map_s(), vec!["a-dir", "directory"]),
        (
            vec!["simulate", "--scenario", &open, "--out", &w("link.csv")].map_s(),
            vec!["link.csv", "symbolic link"],
        ),
        (
            vec!["simulate", "--scenario", &open, "--out", &w("dangling.csv")].map_s(),
            vec!["dangling.csv", "symbolic link"],
        ),
        (vec!["design", "--out", &fifo].map_s(), vec!["a-fifo", "FIFO"]),
        (vec!["design", "--out", "/dev/null"].map_s(), vec!["/dev/null", "device"]),
        (vec!["design", "--out", &w("link.csv")].map_s(), vec!["link.csv", "symbolic link"]),
        (
            vec![
                "simulate",
                "--scenario",
                "paper-pitch",
                "--controller",
                "pi",
                "--out",
                &w("x.csv"),
                "--metrics",
                &fifo,
            ]
            .map_s(),
            vec!["a-fifo", "FIFO"],
        ),
        (vec!["verify", "--design", &paper_json, "--out", &fifo, "--runs", "1"].map_s(), vec!["a-fifo"]),
        (vec!["sweep", "--config", &w("open-loop.toml"), "--out", "/dev/null"].map_s(), vec!["/dev/null"]),
        (vec!["reproduce", "--out", &w("link.csv")].map_s(), vec!["link.csv"]),
        // an input as --out: named directly, through ./, through a hard link, through another file
        (vec!["simulate", "--scenario", &open, "--out", &open].map_s(), vec!["open-loop.toml", "input"]),
        (
            vec![
                "simulate",
                "--scenario",
                &open,
                "--out",
                &format!("{}/./a-dir/../open-loop.toml", dir.display()),
            ]
            .map_s(),
            vec!["open-loop.toml", "input"],
        ),
        (
            vec!["simulate", "--scenario", &open, "--out", &w("hard-link.toml")].map_s(),
            vec!["hard-link.toml", "input"],
        ),
        (
            vec!["simulate", "--scenario", &custom, "--out", &w("gimbal-custom.toml")].map_s(),
            vec!["gimbal-custom.toml", "input"],
        ),
        (
            vec![
                "simulate",
                "--scenario",
                &closed,
                "--controller",
                "ftb",
                "--design",
                &paper_json,
                "--out",
                &paper_json,
            ]
            .map_s(),
            vec!["paper.json", "input"],
        ),
        (
            vec!["simulate", "--scenario", &closed, "--out", &w("x.csv"), "--metrics", &closed].map_s(),
            vec!["closed-loop.toml", "input"],
        ),
        (
            vec!["design", "--config", &w("design-paper.toml"), "--out", &w("design-paper.toml")].map_s(),
            vec!["design-paper.toml", "input"],
        ),
        (
            vec!["design", "--config", &w("design-custom.toml"), "--out", &w("gimbal-custom.toml")].map_s(),
            vec!["gimbal-custom.toml", "input"],
        ),
        // two outputs on one path
        (
            vec!["simulate", "--scenario", &closed, "--out", &w("x.csv"), "--metrics", &w("a-dir/../x.csv")]
                .map_s(),
            vec!["--metrics", "--out", "share a path"],
        ),
        // flags that do not apply
        (
            vec!["simulate", "--scenario", &open, "--out", &w("x.csv"), "--metrics", &w("m.json")].map_s(),
            vec!["error: --metrics: ", "open-loop"],
        ),
        (
            vec!["simulate", "--scenario", &open, "--out", &w("x.csv"), "--design", &paper_json].map_s(),
            vec!["error: --design: ", "open-loop"],
        ),
        (
            vec!["simulate", "--scenario", &open, "--out", &w("x.csv"), "--weights", "paper"].map_s(),
            vec!["error: --weights: ", "open-loop"],
        ),
        (
            vec!["simulate", "--scenario", &open, "--out", &w("x.csv"), "--sample-rate-hz", "1000"].map_s(),
            vec!["error: --sample-rate-hz: ", "open-loop"],
        ),
        (
            vec![
                "simulate",
                "--scenario",
                "paper-pitch",
                "--controller",
                "pi",
                "--design",
                &paper_json,
                "--out",
                &w("x.csv"),
            ]
            .map_s(),
            vec!["error: --design: ", "--controller pi"],
        ),
        (
            vec![
                "simulate",
                "--scenario",
                "paper-pitch",
                "--controller",
                "pi",
                "--weights",
                "exact",
                "--out",
                &w("x.csv"),
            ]
            .map_s(),
            vec!["error: --weights: ", "--controller pi"],
        ),
        // flag values: the flag named, as `error: --flag: ...`
        (
            vec!["verify", "--design", &paper_json, "--out", &w("v"), "--runs", "0"].map_s(),
            vec!["error: --runs: "],
        ),
        (
            vec!["verify", "--design", &paper_json, "--out", &w("v"), "--grid", "0"].map_s(),
            vec!["error: --grid: "],
        ),
        (
            vec!["verify", "--design", &paper_json, "--out", &w("v"), "--theta-grid", "0"].map_s(),
            vec!["error: --theta-grid: "],
        ),
        (
            vec!["verify", "--design", &paper_json, "--out", &w("v"), "--threads", "0"].map_s(),
            vec!["error: --threads: "],
        ),
        (vec!["reproduce", "--out", &w("r"), "--threads", "0"].map_s(), vec!["error: --threads: "]),
    ];
    let failures: Vec<String> =
        cases.iter().filter_map(|(args, expects)| refusal_problem(args, expects)).collect();
    assert!(
        failures.is_empty(),
        "{} of {} misbehaved:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
    // `v` and `r` may have been created as (empty) output directories; nothing else changed
    for d in ["v", "r"] {
        let p = dir.join(d);
        if p.exists() {
            assert_eq!(fs::read_dir(&p).unwrap().count(), 0, "{d} is not empty");
            fs::remove_dir(&p).unwrap();
        }
    }
    assert_eq!(snapshot(&dir), before, "a file changed");
    let dev_null_is_device = {
        use std::os::unix::fs::FileTypeExt;
        fs::symlink_metadata("/dev/null").unwrap().file_type().is_char_device()
    };
    assert_eq!(dev_null_is_device, dev_null_was_device, "/dev/null replaced");
}

/// `--threads` above the available parallelism is capped, with a note saying so, and the run
/// goes on.
#[test]
fn threads_are_capped_at_the_available_parallelism() {
    let dir = scratch("threads");
    let design = dir.join("paper.json");
    let o = gimbal(&["design", "--out", design.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let out = dir.join("v");
    let o = gimbal(&[
        "verify",
        "--design",
        design.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--runs",
        "2",
        "--grid",
        "3",
        "--theta-grid",
        "1",
        "--threads",
        "100000",
    ]);
    let stderr = text(&o.stderr);
    assert!(stderr.contains("note: --threads 100000 capped at"), "{stderr}");
    assert!(o.status.code() == Some(0) || o.status.code() == Some(3), "{stderr}");
}

trait MapS {
    fn map_s(self) -> Vec<String>;
}
impl MapS for Vec<&str> {
    fn map_s(self) -> Vec<String> {
        self.into_iter().map(String::from).collect()
    }
}

/// Values of any size are cut in messages: a 5 MB gimbal name and a 1000x1000 weight matrix give
/// one short line naming the field.
#[test]
fn long_values_are_cut_and_names_bounded() {
    let dir = scratch("long-values");
    let gimbal_file = dir.join("long-name.toml");
    let body = fs::read_to_string(corpus().join("gimbals/zero-inertia.toml"))
        .unwrap()
        .replace("jzz = 0.0", "jzz = 0.6");
    fs::write(&gimbal_file, format!("name = \"{}\"\n{body}", "x".repeat(5_000_000))).unwrap();
    let design_cfg = dir.join("long-name-design.toml");
    fs::write(&design_cfg, "gimbal = \"long-name.toml\"\n").unwrap();
    let row = vec!["1.0"; 1000].join(", ");
    let r = vec![format!("[{row}]"); 1000].join(",\n");
    let big_r = dir.join("big-r.toml");
    fs::write(&big_r, format!("R = [{r}]\n")).unwrap();
    let out = dir.join("out.json");
    let cases: Vec<(Vec<String>, Vec<&str>)> = vec![
        (
            ["design", "--config", design_cfg.to_str().unwrap(), "--out", out.to_str().unwrap()]
                .map(String::from)
                .to_vec(),
            vec!["long-name.toml", "field `name`", "MAX_NAME_CHARS"],
        ),
        (
            ["design", "--config", big_r.to_str().unwrap(), "--out", out.to_str().unwrap()]
                .map(String::from)
                .to_vec(),
            vec!["big-r.toml", "R"],
        ),
    ];
    for (args, expects) in cases {
        let o = gimbal(&args.iter().map(String::as_str).collect::<Vec<_>>());
        let expects: Vec<String> = expects.into_iter().map(String::from).collect();
        let p = problems(&o, &expects, 1);
        assert!(
            p.is_empty(),
            "{args:?}: {}\n    stderr: {}",
            p.join("; "),
            text(&o.stderr).chars().take(2000).collect::<String>()
        );
        assert!(o.stderr.len() < 2000, "{args:?}: a {} byte message", o.stderr.len());
    }
    assert!(!out.exists());
}

/// Plant identity: a design is refused on a plant it was not made for (both named) unless
/// `--plant-mismatch allow`, which the metrics record; `--controller ftb` without `--design` on a
/// user's gimbal is refused; metrics JSON records gimbal, hash, controller, design and scenario.
#[test]
fn designs_run_only_on_their_own_plant() {
    let dir = scratch("plant-identity");
    let w = |name: &str| dir.join(name).to_str().unwrap().to_string();
    let examples = workspace().join("examples");
    for f in ["custom-gimbal.toml", "gimbal-custom.toml", "closed-loop.toml"] {
        fs::copy(examples.join(f), dir.join(f)).unwrap();
    }
    // the custom gimbal's scenario, closed loop
    let custom = fs::read_to_string(dir.join("closed-loop.toml"))
        .unwrap()
        .replace("gimbal = \"paper\"", "gimbal = \"gimbal-custom.toml\"");
    fs::write(dir.join("custom-closed.toml"), custom).unwrap();
    let o = gimbal(&["design", "--out", &w("paper.json")]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let before = snapshot(&dir);
    let refused: Vec<(Vec<String>, Vec<&str>)> = vec![
        (
            vec![
                "simulate",
                "--scenario",
                &w("custom-closed.toml"),
                "--controller",
                "ftb",
                "--design",
                &w("paper.json"),
                "--out",
                &w("x.csv"),
            ]
            .map_s(),
            vec![
                "error: --design: ",
                "paper.json",
                "paper (sha256:",
                "small-seeker (sha256:",
                "--plant-mismatch allow",
            ],
        ),
        (
            vec![
                "simulate",
                "--scenario",
                &w("custom-closed.toml"),
                "--controller",
                "ftb",
                "--out",
                &w("x.csv"),
            ]
            .map_s(),
            vec!["error: --design: ", "eq-48", "small-seeker"],
        ),
        (
            vec![
                "simulate",
                "--scenario",
                &w("custom-closed.toml"),
                "--controller",
                "pi-matched",
                "--out",
                &w("x.csv"),
            ]
            .map_s(),
            vec!["error: --design: ", "eq-48"],
        ),
    ];
    for (args, expects) in &refused {
        assert_eq!(refusal_problem(args, expects), None);
    }
    assert_eq!(snapshot(&dir), before, "a refused run wrote or changed a file");
    // allowed, and recorded
    let o = gimbal(&[
        "simulate",
        "--scenario",
        &w("custom-closed.toml"),
        "--controller",
        "ftb",
        "--design",
        &w("paper.json"),
        "--plant-mismatch",
        "allow",
        "--out",
        &w("x.csv"),
        "--metrics",
        &w("m.json"),
    ]);
    assert!(o.status.code() == Some(0) || o.status.code() == Some(3), "{}", text(&o.stderr));
    if o.status.code() == Some(0) {
        let m: serde_json::Value =
            serde_json::from_str(&fs::read_to_string(dir.join("m.json")).unwrap()).unwrap();
        assert_eq!(m["gimbal"], "small-seeker");
        assert!(m["plant_mismatch"].as_str().unwrap().starts_with("paper (sha256:"), "{m}");
        assert_eq!(m["design"], w("paper.json"));
        assert!(text(&o.stdout).contains("plant mismatch (allowed)"));
    }
    // the paper's run records its identity
    let o = gimbal(&[
        "simulate",
        "--scenario",
        "paper-pitch",
        "--controller",
        "pi",
        "--out",
        &w("p.csv"),
        "--metrics",
        &w("p.json"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let m: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("p.json")).unwrap()).unwrap();
    assert_eq!(m["gimbal"], "paper");
    assert!(m["gimbal_hash"].as_str().unwrap().starts_with("sha256:"));
    assert_eq!(m["controller"], "pi");
    assert_eq!(m["design"], "none");
    assert_eq!(m["scenario"], "paper-pitch");
    assert!(m["plant_mismatch"].is_null());
    assert!(m["ftb"].is_null(), "a PI run carries no FTB check");
    assert!(!text(&o.stdout).contains("FTB check"), "a PI run prints no FTB check");
}
