//! Output files, one rule for every command.
//!
//! **The rule.** An output is a regular file or a new path; an output directory is a directory or
//! a new path. Everything else is refused before any work starts, naming the path and what it is:
//!
//! - a FIFO, a character or block device, a socket, or a directory where a file is wanted: writing
//!   there would block, replace a device node (as root: the system's) or fail late;
//! - a **symbolic link** as the output file itself (the last component), dangling or not: renaming
//!   over it would silently replace the link, writing through it would let a link send the output
//!   anywhere. Give the link's target instead. Symbolic links in the *directories* of a path,
//!   including an output directory given as a link to a directory, are followed as usual: the
//!   files written inside are then held to the same rule;
//! - a path that is also an **input** of the same run, whether named on the command line or
//!   through another file (a gimbal file named by a scenario, a design, a sweep): every file read
//!   through `config::read_text` is noted with [`note_input`], and writes compare
//!   canonical paths (and, on Unix, device and inode, so a hard link counts too);
//! - two outputs of one run on the same path ([`check_distinct`]).
//!
//! Files are written to a fresh temporary name beside the target (created exclusively, so a
//! planted link there is not followed), synced and renamed when complete, so an interrupted or
//! failed run leaves the previous file or none, never a truncated one. [`write_atomic_with`]
//! applies the rule again at the moment of writing, so no caller can bypass it.

use crate::error::{Error, Result};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// One input file of this process: its canonical path and, on Unix, its device and inode.
#[derive(Debug, Clone, PartialEq, Eq)]
struct FileId {
    canonical: PathBuf,
    dev_ino: Option<(u64, u64)>,
}

static INPUTS: Mutex<Vec<FileId>> = Mutex::new(Vec::new());

fn file_id(path: &Path) -> Option<FileId> {
    let canonical = path.canonicalize().ok()?;
    let dev_ino = {
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt;
            fs::metadata(&canonical).ok().map(|m| (m.dev(), m.ino()))
        }
        #[cfg(not(unix))]
        {
            None
        }
    };
    Some(FileId { canonical, dev_ino })
}

/// Notes `path` as an input of this process: no output is written onto it afterwards (see the
/// module documentation). `config::read_text` calls it for every file it reads.
pub fn note_input(path: &Path) {
    if let Some(id) = file_id(path) {
        let mut inputs = INPUTS.lock().unwrap_or_else(|e| e.into_inner());
        if !inputs.contains(&id) {
            inputs.push(id);
        }
    }
}

/// Forgets the inputs noted so far, for a long-lived program that reads and later rewrites a
/// file on purpose (the command line never calls it).
pub fn forget_inputs() {
    INPUTS.lock().unwrap_or_else(|e| e.into_inner()).clear();
}

/// Whether `path` names a file noted with [`note_input`].
pub(crate) fn is_input(path: &Path) -> bool {
    let Some(id) = file_id(path) else { return false };
    let inputs = INPUTS.lock().unwrap_or_else(|e| e.into_inner());
    inputs.iter().any(|i| {
        i.canonical == id.canonical
            || (i.dev_ino.is_some()
                && i.dev_ino == id.dev_ino
                // an inode is the input's only while the input's path still names it: a deleted
                // input's inode number can be given to a new file
                && file_id(&i.canonical).is_some_and(|now| now.dev_ino == i.dev_ino))
    })
}

fn refused(path: &Path, action: &'static str, why: impl Into<String>) -> Error {
    Error::Io { path: path.to_path_buf(), action, source: std::io::Error::other(why.into()) }
}

/// What a non-regular file is, in words.
fn kind_of(ft: &fs::FileType) -> &'static str {
    if ft.is_dir() {
        return "it is a directory";
    }
    if ft.is_symlink() {
        return "it is a symbolic link (outputs are never written through or over a link: give its target)";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if ft.is_fifo() {
            return "it is a FIFO (named pipe)";
        }
        if ft.is_char_device() || ft.is_block_device() {
            return "it is a device";
        }
        if ft.is_socket() {
            return "it is a socket";
        }
    }
    "it is not a regular file"
}

/// The rule for one output file, without touching the disk: `path` is new, or a regular file
/// (not a link) that is no input of this run.
fn check_target(path: &Path) -> Result<()> {
    match fs::symlink_metadata(path) {
        Err(_) => Ok(()), // a new path (a missing or unreadable directory is reported by the probe)
        Ok(meta) if meta.file_type().is_file() => {
            if is_input(path) {
                Err(refused(
                    path,
                    "refusing to overwrite an input file",
                    "the output is the same file as an input of this run",
                ))
            } else {
                Ok(())
            }
        }
        Ok(meta) => Err(refused(path, "cannot write output file", kind_of(&meta.file_type()))),
    }
}

/// Checks, before any work starts, that `path` can be written as an output file (the module's
/// rule): its directory exists and is writable, and `path` is new or a regular file that is no
/// input of this run.
pub fn check_output_file(path: &Path) -> Result<()> {
    check_target(path)?;
    let dir = parent_dir(path);
    probe_dir(&dir, path)
}

/// Prepares `path` as an output file before any work starts: creates its directory if missing,
/// then [`check_output_file`].
pub fn prepare_output_file(path: &Path) -> Result<()> {
    check_target(path)?;
    check_output_dir(&parent_dir(path))?;
    check_output_file(path)
}

/// Checks, before any work starts, that `dir` can hold output files: a directory (a link to one
/// is followed) or a new path, which is created; proved writable with a probe file that is removed
/// again.
pub fn check_output_dir(dir: &Path) -> Result<()> {
    match fs::metadata(dir) {
        Ok(m) if m.is_dir() => {}
        Ok(m) => {
            let why = if m.is_file() { "it exists and is not a directory" } else { kind_of(&m.file_type()) };
            return Err(refused(dir, "cannot use as output directory", why));
        }
        Err(_) => {
            if fs::symlink_metadata(dir).is_ok() {
                return Err(refused(dir, "cannot use as output directory", "it is a dangling symbolic link"));
            }
        }
    }
    fs::create_dir_all(dir).map_err(|source| Error::Io {
        path: dir.to_path_buf(),
        action: "cannot create output directory",
        source,
    })?;
    probe_dir(dir, dir)
}

/// Checks that no two outputs of one run share a path: `outputs` are `(flag, path)` pairs, e.g.
/// `("--out", ...)`, `("--metrics", ...)`. Paths are compared after resolving their directories,
/// so `out.csv` and `./sub/../out.csv` are the same.
pub fn check_distinct(outputs: &[(&str, &Path)]) -> Result<()> {
    let resolved: Vec<PathBuf> = outputs.iter().map(|(_, p)| resolve(p)).collect();
    for i in 0..outputs.len() {
        for j in 0..i {
            if resolved[i] == resolved[j] {
                return Err(Error::input(
                    None,
                    outputs[i].0,
                    format!(
                        "{} is also the path of {}: two outputs of one run never share a path",
                        outputs[i].1.display(),
                        outputs[j].0
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// `path` with its directory made canonical where it exists (the file itself may be new).
fn resolve(path: &Path) -> PathBuf {
    if let Ok(c) = path.canonicalize() {
        return c;
    }
    let dir = parent_dir(path);
    match (dir.canonicalize(), path.file_name()) {
        (Ok(d), Some(name)) => d.join(name),
        _ => std::env::current_dir().map(|c| c.join(path)).unwrap_or_else(|_| path.to_path_buf()),
    }
}

fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

fn probe_dir(dir: &Path, reported: &Path) -> Result<()> {
    let probe = dir.join(format!(".gimbal-probe-{}", std::process::id()));
    match fs::OpenOptions::new().write(true).create_new(true).open(&probe) {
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
/// synced, then renamed over `path`. The module's rule is checked first.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Like [`write_atomic`], but the content is produced by `fill` writing into a buffered writer.
/// If `fill` fails, the temporary file is removed and `path` is left as it was.
pub fn write_atomic_with<F>(path: &Path, fill: F) -> Result<()>
where
    F: FnOnce(&mut dyn Write) -> std::io::Result<()>,
{
    check_target(path)?;
    let dir = parent_dir(path);
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let io_err = |action: &'static str| {
        let p = path.to_path_buf();
        move |source| Error::Io { path: p, action, source }
    };
    let mut created = false;
    let result = (|| -> Result<()> {
        let _ = fs::remove_file(&tmp); // a stale temporary of an earlier, killed run of this PID
        let file = create_temporary(&tmp, |t| fs::OpenOptions::new().write(true).create_new(true).open(t))
            .map_err(io_err("cannot create output file"))?;
        created = true;
        let mut w = std::io::BufWriter::new(file);
        fill(&mut w).map_err(io_err("cannot write output file"))?;
        let file = w.into_inner().map_err(|e| e.into_error()).map_err(io_err("cannot write output file"))?;
        file.sync_all().map_err(io_err("cannot write output file"))?;
        // The target may have changed while the content was produced.
        check_target(path)?;
        fs::rename(&tmp, path).map_err(io_err("cannot move output file into place"))?;
        Ok(())
    })();
    if result.is_err() && created {
        let _ = fs::remove_file(&tmp);
    }
    if created {
        forget_temporary(&tmp);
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

/// Writes a tree of files (paths relative to `dir`) as one unit ([`OutputDir`]): a new `dir`
/// appears whole or not at all; into an existing directory the files are moved into place when all
/// are written, and files an earlier run of gimbal wrote there that this one does not are removed.
pub fn write_tree(dir: &Path, files: &[(PathBuf, &[u8])]) -> Result<()> {
    let out = OutputDir::create(dir)?;
    for (rel, bytes) in files {
        let path = out.path().join(rel);
        if let Some(p) = path.parent() {
            fs::create_dir_all(p).map_err(|source| Error::Io {
                path: p.to_path_buf(),
                action: "cannot create output directory",
                source,
            })?;
        }
        write_atomic(&path, bytes)?;
    }
    out.commit().map(|_| ())
}

// ---- temporaries, interruption, output directories as one unit ----

/// Every temporary file and directory of this process that is not yet moved into place.
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
/// Set by [`remove_temporaries`]: no new temporary is created after it.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);
/// Held while a finished output directory is moved into place, so that an interruption never
/// leaves it half moved (the signal handler waits for it).
static COMMIT: Mutex<()> = Mutex::new(());
/// Tells the staging directories of one process apart.
static STAGING_COUNT: AtomicUsize = AtomicUsize::new(0);

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

fn interrupted_error(path: &Path) -> std::io::Error {
    let _ = path;
    std::io::Error::other("the run was interrupted")
}

/// Creates the temporary `path` with `create` and notes it, both under one lock, so that
/// [`remove_temporaries`] sees every temporary that exists (and none is created after it ran).
fn create_temporary<T>(path: &Path, create: impl FnOnce(&Path) -> std::io::Result<T>) -> std::io::Result<T> {
    let mut list = lock(&TEMPORARIES);
    if INTERRUPTED.load(Ordering::SeqCst) {
        return Err(interrupted_error(path));
    }
    let made = create(path)?;
    list.push(path.to_path_buf());
    Ok(made)
}

fn forget_temporary(path: &Path) {
    lock(&TEMPORARIES).retain(|p| p != path);
}

/// For a signal handler (SIGINT, SIGTERM): stops every output of this process. Waits for an output
/// directory being moved into place, then removes every temporary file and staging directory, and
/// refuses new ones. Returns how many were removed. The caller then exits.
pub fn remove_temporaries() -> usize {
    INTERRUPTED.store(true, Ordering::SeqCst);
    // an output directory being moved into place is let finish: it is then whole
    let commit = lock(&COMMIT);
    let list = std::mem::take(&mut *lock(&TEMPORARIES));
    for p in &list {
        match fs::symlink_metadata(p) {
            Ok(m) if m.is_dir() => {
                // a worker may still add a file while it goes: try again
                for _ in 0..5 {
                    if fs::remove_dir_all(p).is_ok() || !p.exists() {
                        break;
                    }
                }
            }
            Ok(_) => {
                let _ = fs::remove_file(p);
            }
            Err(_) => {}
        }
    }
    // never released: the process ends, and no commit may start
    std::mem::forget(commit);
    list.len()
}

/// Whether [`remove_temporaries`] has run (the process is being interrupted).
pub(crate) fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// The file in an output directory that lists what gimbal wrote there (one relative path a line),
/// so that a later run into the same directory removes its own stale files and keeps all others.
pub(crate) const OWNED_LIST: &str = ".gimbal-outputs";

/// An output directory written as one unit. Files are written into [`OutputDir::path`], a staging
/// directory; [`OutputDir::commit`] moves them into place when all are written:
///
/// - a **new** directory is staged beside it (at its nearest existing ancestor) and renamed into
///   place whole: it appears complete or not at all;
/// - an **existing** directory is staged inside (`DIR/.gimbal-staging-PID-N`, on the same file
///   system): every file is checked by the module's rule, then moved over its target; the files
///   that the previous gimbal run listed in `OWNED_LIST` and this one did not write are removed
///   (a full run's summary beside a shard's new rows, a sweep's old figure); files gimbal did not
///   write are kept.
///
/// A run that fails (the value is dropped without commit) or is interrupted
/// ([`remove_temporaries`]) removes the staging directory and leaves the target as it was.
#[derive(Debug)]
pub struct OutputDir {
    target: PathBuf,
    staging: PathBuf,
    fresh: bool,
    done: bool,
}

impl OutputDir {
    /// Checks `target` as an output directory ([`check_output_tree`]: nothing is created there)
    /// and creates the staging directory.
    pub fn create(target: &Path) -> Result<OutputDir> {
        check_output_tree(target)?;
        let fresh = !target.exists();
        let base = if fresh { nearest_existing_ancestor(target) } else { target.to_path_buf() };
        let n = STAGING_COUNT.fetch_add(1, Ordering::SeqCst);
        let staging = base.join(format!(".gimbal-staging-{}-{n}", std::process::id()));
        let _ = fs::remove_dir_all(&staging); // a stale one of an earlier, killed run of this PID
        create_temporary(&staging, |p| fs::create_dir(p)).map_err(|source| Error::Io {
            path: target.to_path_buf(),
            action: "cannot create output directory",
            source,
        })?;
        Ok(OutputDir { target: target.to_path_buf(), staging, fresh, done: false })
    }

    /// Where the files are written until [`OutputDir::commit`].
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// The directory the files end up in.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Moves every file written into [`OutputDir::path`] into place (see the type's
    /// documentation). Returns their paths in the target, sorted.
    pub fn commit(mut self) -> Result<Vec<PathBuf>> {
        let io = |path: &Path, action: &'static str| {
            let path = path.to_path_buf();
            move |source| Error::Io { path, action, source }
        };
        let mut files = Vec::new();
        list_files(&self.staging, Path::new(""), &mut files)
            .map_err(io(&self.target, "cannot list output files"))?;
        files.sort();
        let guard = lock(&COMMIT);
        if interrupted() {
            return Err(Error::Io {
                path: self.target.clone(),
                action: "cannot write output directory",
                source: interrupted_error(&self.target),
            });
        }
        for f in &files {
            check_target(&self.target.join(f))?;
        }
        let listing: String = files.iter().map(|f| format!("{}\n", f.display())).collect();
        if self.fresh {
            write_atomic(&self.staging.join(OWNED_LIST), listing.as_bytes())?;
            if let Some(parent) = self.target.parent().filter(|p| !p.as_os_str().is_empty()) {
                fs::create_dir_all(parent).map_err(io(parent, "cannot create output directory"))?;
            }
            fs::rename(&self.staging, &self.target)
                .map_err(io(&self.target, "cannot move output directory into place"))?;
        } else {
            let old = fs::read_to_string(self.target.join(OWNED_LIST)).unwrap_or_default();
            for f in &files {
                let to = self.target.join(f);
                if let Some(parent) = to.parent() {
                    fs::create_dir_all(parent).map_err(io(parent, "cannot create output directory"))?;
                }
                fs::rename(self.staging.join(f), &to)
                    .map_err(io(&to, "cannot move output file into place"))?;
            }
            for stale in old.lines().filter_map(owned_entry) {
                if files.iter().all(|f| *f != stale) {
                    let p = self.target.join(&stale);
                    if fs::symlink_metadata(&p).is_ok_and(|m| m.is_file()) {
                        let _ = fs::remove_file(&p);
                    }
                }
            }
            let _ = fs::remove_dir_all(&self.staging);
            write_atomic(&self.target.join(OWNED_LIST), listing.as_bytes())?;
        }
        forget_temporary(&self.staging);
        self.done = true;
        drop(guard);
        Ok(files.iter().map(|f| self.target.join(f)).collect())
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if !self.done {
            let _ = fs::remove_dir_all(&self.staging);
            forget_temporary(&self.staging);
        }
    }
}

/// A relative path of [`OWNED_LIST`], if it is a plain one inside the directory (an edited list
/// never sends a removal outside it).
fn owned_entry(line: &str) -> Option<PathBuf> {
    let p = Path::new(line.trim_end());
    let plain = !line.trim().is_empty()
        && p.components().all(|c| matches!(c, std::path::Component::Normal(_)))
        && p != Path::new(OWNED_LIST);
    plain.then(|| p.to_path_buf())
}

/// The regular files under `dir` (relative to it, prefixed by `rel`), recursively.
fn list_files(dir: &Path, rel: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
    for entry in fs::read_dir(dir)? {
        let entry = entry?;
        let name = rel.join(entry.file_name());
        let ft = entry.file_type()?;
        if ft.is_dir() {
            list_files(&entry.path(), &name, out)?;
        } else if ft.is_file() && name != Path::new(OWNED_LIST) {
            out.push(name);
        }
    }
    Ok(())
}

fn nearest_existing_ancestor(dir: &Path) -> PathBuf {
    let mut ancestor = parent_dir(dir);
    while !ancestor.exists() {
        ancestor = match ancestor.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
    }
    ancestor
}

/// The longest file name most file systems accept, in bytes.
pub(crate) const MAX_FILE_NAME_BYTES: usize = 255;

/// Every file a command will write into its output directory, known before any work, with what
/// writes it (`the run of paper-pitch with pi`): two outputs on one name are refused naming both,
/// names are checked (see `OutputPlan::add`), and [`OutputPlan::check`] refuses an output that
/// would overwrite an input of the run.
#[derive(Debug, Clone, Default)]
pub struct OutputPlan {
    entries: Vec<(String, String)>,
}

impl OutputPlan {
    /// An empty plan.
    pub(crate) fn new() -> Self {
        Self::default()
    }

    /// Adds the file `name` (relative, `/`-separated) written by `source`. Refuses a name that is
    /// already planned (naming both sources), and a name that is not a plain relative path of
    /// letters, digits, `-`, `_` and `.` with components of at most [`MAX_FILE_NAME_BYTES`] bytes.
    pub(crate) fn add(&mut self, name: &str, source: impl Into<String>) -> Result<()> {
        let source = source.into();
        let bad = |why: String| {
            Error::input(
                None,
                "output",
                format!("{source} would write `{}`: {why}", crate::error::cut(name, 80)),
            )
        };
        for part in name.split('/') {
            if part.is_empty() || part == "." || part == ".." {
                return Err(bad("not a plain relative file name".into()));
            }
            if part.len() > MAX_FILE_NAME_BYTES {
                return Err(bad(format!(
                    "a file name of {} bytes, more than the {MAX_FILE_NAME_BYTES} file systems accept; use shorter names",
                    part.len()
                )));
            }
            if let Some(c) =
                part.chars().find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.')))
            {
                return Err(bad(format!(
                    "the character {c:?} is not allowed in an output file name (letters, digits, `-`, `_`, `.`)"
                )));
            }
        }
        if let Some((_, first)) = self.entries.iter().find(|(n, _)| n == name) {
            return Err(Error::input(
                None,
                "output",
                format!(
                    "two outputs of this run are named `{name}`: {first}, and {source}; one would silently \
                     replace the other: give them different names"
                ),
            ));
        }
        self.entries.push((name.to_string(), source));
        Ok(())
    }

    /// The planned names, in the order added.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.entries.iter().map(|(n, _)| n.as_str())
    }

    /// Checks every planned file in `dir` by the module's rule before any work: none is an input
    /// of this run (the study file, a scenario or design it names), a directory, a link or a
    /// special file.
    pub fn check(&self, dir: &Path) -> Result<()> {
        for (name, _) in &self.entries {
            check_target(&dir.join(name))?;
        }
        Ok(())
    }
}

/// A fresh, empty directory for one unit test's files, named after the calling file, the process
/// and `name` (the library's one scratch helper; the test binaries share `tests/common/scratch.rs`).
#[cfg(test)]
#[track_caller]
pub(crate) fn scratch(name: &str) -> PathBuf {
    let file = Path::new(std::panic::Location::caller().file());
    let module = file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let dir = std::env::temp_dir().join(format!("gimbal-{module}-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_fill_leaves_previous_file() {
        let dir = scratch("fill");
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
        let e = check_output_file(Path::new("/dev/null")).unwrap_err().to_string();
        assert!(e.contains("it is a device"), "{e}");
        assert!(write_atomic(Path::new("/dev/null"), b"x").is_err());
    }

    #[cfg(unix)]
    #[test]
    fn links_fifos_and_inputs_are_refused() {
        let dir = scratch("rule");
        let target = dir.join("target.csv");
        fs::write(&target, "keep").unwrap();
        let link = dir.join("link.csv");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        let e = check_output_file(&link).unwrap_err().to_string();
        assert!(e.contains("symbolic link"), "{e}");
        assert!(write_atomic(&link, b"x").is_err());
        assert!(fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
        // an output directory given as a link to a directory is followed
        let sub = dir.join("sub");
        fs::create_dir(&sub).unwrap();
        let dlink = dir.join("dlink");
        std::os::unix::fs::symlink(&sub, &dlink).unwrap();
        check_output_dir(&dlink).unwrap();

        let input = dir.join("input.toml");
        fs::write(&input, "x = 1").unwrap();
        note_input(&input);
        let e = write_atomic(&dir.join("./input.toml"), b"y").unwrap_err().to_string();
        assert!(e.contains("input"), "{e}");
        let hard = dir.join("hard.toml");
        fs::hard_link(&input, &hard).unwrap();
        assert!(check_output_file(&hard).is_err(), "a hard link of an input");
        assert_eq!(fs::read(&input).unwrap(), b"x = 1");
        assert_eq!(fs::read(&target).unwrap(), b"keep");

        let a = dir.join("a.csv");
        let same = dir.join("sub/../a.csv");
        let e = check_distinct(&[("--out", &a), ("--metrics", &same)]).unwrap_err().to_string();
        assert!(e.contains("--metrics") && e.contains("--out"), "{e}");
        check_distinct(&[("--out", &a), ("--metrics", &dir.join("b.json"))]).unwrap();
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn tree_appears_whole() {
        let root = scratch("tree").join("root");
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
