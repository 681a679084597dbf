//! Output files: written to a temporary name beside the target and renamed when complete, so an
//! interrupted or failed run leaves the previous file or none, never a truncated one.

use crate::error::{Error, Result};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Checks, before any work starts, that `path` can be created as an output file: its directory
/// exists and is writable, and `path` itself is not a directory.
pub fn check_output_file(path: &Path) -> Result<()> {
    if path.is_dir() {
        return Err(Error::Io {
            path: path.to_path_buf(),
            action: "cannot write output file",
            source: std::io::Error::other("it is a directory"),
        });
    }
    let dir = parent_dir(path);
    probe_dir(&dir, path)
}

/// Checks, before any work starts, that `dir` can hold output files: creates it if missing and
/// proves it writable with a probe file that is removed again.
pub fn check_output_dir(dir: &Path) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(Error::Io {
            path: dir.to_path_buf(),
            action: "cannot use as output directory",
            source: std::io::Error::other("it exists and is not a directory"),
        });
    }
    fs::create_dir_all(dir).map_err(|source| Error::Io {
        path: dir.to_path_buf(),
        action: "cannot create output directory",
        source,
    })?;
    probe_dir(dir, dir)
}

fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

fn probe_dir(dir: &Path, reported: &Path) -> Result<()> {
    let probe = dir.join(format!(".gimbal-probe-{}", std::process::id()));
    match fs::File::create(&probe) {
        Ok(_) => {
            let _ = fs::remove_file(&probe);
            Ok(())
        }
        Err(source) => {
            Err(Error::Io { path: reported.to_path_buf(), action: "output location is not writable", source })
        }
    }
}

/// Writes `bytes` to `path` atomically: a temporary file in the same directory, flushed and
/// synced, then renamed over `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Like [`write_atomic`], but the content is produced by `fill` writing into a buffered writer.
/// If `fill` fails, the temporary file is removed and `path` is left as it was.
pub fn write_atomic_with<F>(path: &Path, fill: F) -> Result<()>
where
    F: FnOnce(&mut dyn Write) -> std::io::Result<()>,
{
    let dir = parent_dir(path);
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let io_err = |action: &'static str| {
        let p = path.to_path_buf();
        move |source| Error::Io { path: p, action, source }
    };
    let result = (|| -> Result<()> {
        let file = fs::File::create(&tmp).map_err(io_err("cannot create output file"))?;
        let mut w = std::io::BufWriter::new(file);
        fill(&mut w).map_err(io_err("cannot write output file"))?;
        let file = w.into_inner().map_err(|e| e.into_error()).map_err(io_err("cannot write output file"))?;
        file.sync_all().map_err(io_err("cannot write output file"))?;
        fs::rename(&tmp, path).map_err(io_err("cannot move output file into place"))?;
        Ok(())
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Checks, before any work starts, that `dir` can be made an output directory by [`write_tree`]
/// without creating anything: it is an existing directory, or a new path whose nearest existing
/// ancestor is a writable directory.
pub fn check_output_tree(dir: &Path) -> Result<()> {
    if dir.exists() {
        if !dir.is_dir() {
            return Err(Error::Io {
                path: dir.to_path_buf(),
                action: "cannot use as output directory",
                source: std::io::Error::other("it exists and is not a directory"),
            });
        }
        return probe_dir(dir, dir);
    }
    let mut ancestor = parent_dir(dir);
    while !ancestor.exists() {
        ancestor = match ancestor.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
    }
    if !ancestor.is_dir() {
        return Err(Error::Io {
            path: dir.to_path_buf(),
            action: "cannot create output directory",
            source: std::io::Error::other(format!("{} is not a directory", ancestor.display())),
        });
    }
    probe_dir(&ancestor, dir)
}

/// Writes a tree of files (paths relative to `dir`). A new `dir` is assembled under a temporary
/// name beside it and renamed into place when complete, so it appears whole or not at all; into an
/// existing directory each file is written atomically ([`write_atomic`]).
pub fn write_tree(dir: &Path, files: &[(PathBuf, &[u8])]) -> Result<()> {
    let write_all = |root: &Path| -> Result<()> {
        for (rel, bytes) in files {
            let path = root.join(rel);
            if let Some(p) = path.parent() {
                fs::create_dir_all(p).map_err(|source| Error::Io {
                    path: p.to_path_buf(),
                    action: "cannot create output directory",
                    source,
                })?;
            }
            write_atomic(&path, bytes)?;
        }
        Ok(())
    };
    if dir.is_dir() {
        return write_all(dir);
    }
    let parent = parent_dir(dir);
    fs::create_dir_all(&parent).map_err(|source| Error::Io {
        path: parent.clone(),
        action: "cannot create output directory",
        source,
    })?;
    let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let staging = parent.join(format!(".{name}.tmp-{}", std::process::id()));
    let _ = fs::remove_dir_all(&staging);
    let result = write_all(&staging).and_then(|()| {
        fs::rename(&staging, dir).map_err(|source| Error::Io {
            path: dir.to_path_buf(),
            action: "cannot move output directory into place",
            source,
        })
    });
    if result.is_err() {
        let _ = fs::remove_dir_all(&staging);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_fill_leaves_previous_file() {
        let dir = std::env::temp_dir().join(format!("gimbal-io-test-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let path = dir.join("out.csv");
        write_atomic(&path, b"old").unwrap();
        let r = write_atomic_with(&path, |w| {
            w.write_all(b"partial")?;
            Err(std::io::Error::other("interrupted"))
        });
        assert!(r.is_err());
        assert_eq!(fs::read(&path).unwrap(), b"old");
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1, "temporary file left behind");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn unwritable_locations_are_refused() {
        assert!(check_output_file(Path::new("/nonexistent-dir/x.csv")).is_err());
        assert!(check_output_file(&std::env::temp_dir()).is_err());
        assert!(check_output_dir(Path::new("/proc/version")).is_err());
    }

    #[test]
    fn tree_appears_whole() {
        let root = std::env::temp_dir().join(format!("gimbal-io-tree-{}", std::process::id()));
        let _ = fs::remove_dir_all(&root);
        let dir = root.join("a/b");
        check_output_tree(&dir).unwrap_or_else(|e| panic!("{e}"));
        assert!(!root.exists(), "the check creates nothing");
        fs::create_dir_all(&root).unwrap();
        let files = [(PathBuf::from("x/y.txt"), &b"1"[..]), (PathBuf::from("z.txt"), &b"2"[..])];
        write_tree(&dir, &files).unwrap();
        assert_eq!(fs::read(dir.join("x/y.txt")).unwrap(), b"1");
        write_tree(&dir, &files[1..]).unwrap();
        assert!(check_output_tree(&dir.join("z.txt")).is_err());
        let names: Vec<_> = fs::read_dir(root.join("a")).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names, vec![std::ffi::OsString::from("b")], "no staging directory left");
        fs::remove_dir_all(&root).unwrap();
    }
}
