//! The one scratch-directory helper of the test binaries: each binary that writes files includes
//! this file (`#[path = ...] mod scratch;`), so that there is one rule for where a test writes.

/// A fresh, empty directory for one test's output: `CARGO_TARGET_TMPDIR/<calling file>-<name>`,
/// so that the test modules' directories never collide.
#[track_caller]
pub fn scratch(name: &str) -> std::path::PathBuf {
    let file = std::path::Path::new(std::panic::Location::caller().file());
    let module = file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("{module}-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
