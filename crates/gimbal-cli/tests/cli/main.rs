//! The `gimbal` binary end to end: each subcommand on the shipped examples, the bad-input corpus,
//! sharded runs merged, `reproduce` with its report, and `export`'s code compiled and replayed.

mod bad_inputs;
mod closed_loop;
mod design;
mod export;
mod reliability;
mod reproduce;
mod scenarios;
mod shard;
mod study;

/// Runs the built `gimbal` binary.
pub fn gimbal(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_gimbal"))
        .args(args)
        .output()
        .expect("cannot run the gimbal binary")
}

/// A path as `&str`, for arguments.
pub fn s(p: &std::path::Path) -> &str {
    p.to_str().unwrap()
}

/// The run succeeded (else its exit code, stdout and stderr are shown).
pub fn ok(o: &std::process::Output) {
    assert!(
        o.status.success(),
        "exit {:?}\nstdout: {}\nstderr: {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Bytes as text, for messages.
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The workspace root (the examples live in `examples/`).
pub fn workspace() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[path = "../../../gimbal/tests/common/scratch.rs"]
mod scratch;
pub use scratch::scratch;

/// The headless browser on PATH (`chromium`, `chromium-browser` or `google-chrome`), or `None`,
/// said on stderr, where none is installed (the caller then skips). Under `CI=true` a missing
/// browser is a failure: `.ci/run` installs Debian's `chromium`.
pub fn chromium() -> Option<&'static str> {
    let found = ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|b| std::process::Command::new(b).arg("--version").output().is_ok_and(|o| o.status.success()));
    if found.is_none() {
        assert!(
            !std::env::var("CI").is_ok_and(|v| v == "true"),
            "CI=true but no chromium on PATH: .ci/run must install it (apt-get install chromium)"
        );
        eprintln!("skipped: no chromium on PATH (apt-get install chromium to run this test)");
    }
    found
}

/// Runs headless `browser` on the file `page` with a fresh profile in `work/profile`, every host
/// unresolvable (a self-contained page needs no network), and the `extra` flags.
pub fn headless(
    browser: &str,
    work: &std::path::Path,
    page: &std::path::Path,
    extra: &[String],
) -> std::process::Output {
    let mut args: Vec<String> = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--host-resolver-rules=MAP * ~NOTFOUND",
    ]
    .map(String::from)
    .to_vec();
    args.push(format!("--user-data-dir={}", work.join("profile").display()));
    args.extend(extra.iter().cloned());
    args.push(format!("file://{}", page.canonicalize().unwrap().display()));
    std::process::Command::new(browser).args(&args).output().expect("chromium runs")
}
