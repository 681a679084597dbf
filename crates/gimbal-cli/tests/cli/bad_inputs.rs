//! The bad-input corpus beyond scenarios: design configs, sweep configs and design JSON files are
//! run through the binary, each must be refused with its exit code and a one-line message naming
//! the field, without a panic and without writing an output file. Also: every subcommand refuses
//! an unwritable `--out` before doing any work, and binary garbage or an empty file is refused
//! wherever a file is read.
//!
//! Corpus format (as in `tests/cli/scenarios.rs` for the top-level scenario files): a TOML file's leading
//! comment lines hold one or more `# expect: <substring>` and optionally `# exit: <code>`
//! (default 1). The subdirectory says which command reads the file:
//!
//! | directory | command |
//! | --- | --- |
//! | `design/` | `gimbal design --config FILE --out OUT.json` |
//! | `sweep/` | `gimbal sweep --config FILE --out DIR` (no file may appear under DIR) |
//!
//! JSON files cannot hold comments: `design-json/` is run through `gimbal verify --design FILE
//! --out DIR` with the expectations of the table [`JSON_CASES`] (the same files are checked through
//! the library loader in `crates/gimbal/tests/robust/design_json.rs`).

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn gimbal(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gimbal")).args(args).output().expect("cannot run the gimbal binary")
}

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad-inputs")
}

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A fresh, empty directory for one test's output.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("bad-inputs-{name}"));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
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
        for args in commands {
            let o = gimbal(&args);
            let p = problems(&o, &[expect.to_string()], 1);
            if !p.is_empty() {
                failures.push(format!(
                    "{args:?}: {}\n    stderr: {}",
                    p.join("; "),
                    text(&o.stderr).trim_end()
                ));
            }
        }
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
        for args in commands {
            let o = gimbal(&args);
            let p = problems(&o, &[expect.to_string()], 1);
            if !p.is_empty() {
                failures.push(format!(
                    "{args:?}: {}\n    stderr: {}",
                    p.join("; "),
                    text(&o.stderr).trim_end()
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    let mut left: Vec<_> = fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    left.sort();
    assert_eq!(left, vec![std::ffi::OsString::from("a-file"), "paper.json".into()], "outputs left behind");
}
