//! The batch runs: verification of a design (grid and Monte Carlo) and parameter sweeps, single and
//! sharded.

mod paper;
mod shards;
mod sweep_shards;
mod sweep_tradeoff;

/// A fresh, empty directory for one test's output, in the system's temporary directory and named
/// after the calling file, the process and `name`, so that test modules never collide.
#[track_caller]
pub fn tmp(name: &str) -> std::path::PathBuf {
    let file = std::path::Path::new(std::panic::Location::caller().file());
    let module = file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let d = std::env::temp_dir().join(format!("gimbal-{module}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}
