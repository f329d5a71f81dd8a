//! Output files and directories.
//!
//! * Every file is written to a temporary sibling and renamed into place
//!   ([`write_atomic`]), so a reader never sees a half-written file.
//! * An output directory has one writer: [`OutputDir::lock`] takes an exclusive
//!   advisory lock on `DIR/.flexarm.lock` (flock on Unix, LockFileEx on Windows) for the
//!   whole run; the operating system releases it when the process ends, killed or not.
//!   A second writer fails at once, naming the directory.
//! * A result set is all-or-nothing: [`OutputDir::stage`] opens a hidden sibling
//!   directory `.NAME.flexarm-new-PID`, the command writes its files there, and
//!   [`OutputDir::commit`] swaps it with `DIR` in one atomic exchange (`renameat2`
//!   `RENAME_EXCHANGE` on Linux; elsewhere two renames, with a moment in which `DIR` is
//!   absent). After any interruption `DIR` holds the previous complete set or the new
//!   one. Leftover siblings of a killed run are removed by the next writer.

use anyhow::{Context, Result, bail};
use std::fs::{self, File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// The lock file in every output directory (an empty file, or the writer's process id).
pub const LOCK_FILE: &str = ".flexarm.lock";

/// The temporary sibling of `path` used while writing it.
fn temporary_path(path: &Path) -> PathBuf {
    let mut name = path
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    name.push(format!(".{}.tmp", std::process::id()));
    path.with_file_name(name)
}

/// Writes `bytes` to `path` atomically (temporary file, fsync, rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        fs::create_dir_all(parent)
            .with_context(|| format!("cannot create directory {}", parent.display()))?;
    }
    let tmp = temporary_path(path);
    let result = (|| -> Result<()> {
        let mut file =
            fs::File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
        file.write_all(bytes)
            .with_context(|| format!("cannot write {}", tmp.display()))?;
        file.sync_all().ok();
        fs::rename(&tmp, path).with_context(|| format!("cannot rename into {}", path.display()))
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// An output directory locked by this process (module docs).
#[derive(Debug)]
pub struct OutputDir {
    /// The path as given (for messages).
    shown: PathBuf,
    /// The canonical path.
    path: PathBuf,
    /// The locked file; the lock lasts as long as the handle.
    lock: File,
}

/// A result set being written beside its output directory.
#[derive(Debug)]
pub struct Staging {
    path: PathBuf,
    lock: File,
    committed: bool,
}

impl Staging {
    /// The directory to write the new result set into.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        // A run that fails before its commit leaves the previous set as it was.
        if !self.committed {
            let _ = fs::remove_dir_all(&self.path);
        }
    }
}

impl OutputDir {
    /// Creates `dir` if needed and takes its lock. Fails at once when another process
    /// holds it, or when `dir` is not a directory.
    pub fn lock(dir: &Path) -> Result<Self> {
        fs::create_dir_all(dir)
            .with_context(|| format!("cannot create output directory {}", dir.display()))?;
        if !dir.is_dir() {
            bail!("output path {} is not a directory", dir.display());
        }
        // A writer that committed just before we opened the lock file has swapped the
        // directory: the file we locked is then no longer at the path; try again.
        for _ in 0..8 {
            let path = fs::canonicalize(dir)
                .with_context(|| format!("cannot resolve output directory {}", dir.display()))?;
            let lock_path = path.join(LOCK_FILE);
            let lock = open_lock(&lock_path)?;
            match fs4::FileExt::try_lock(&lock) {
                Ok(()) => {}
                Err(fs4::TryLockError::WouldBlock) => {
                    let by = holder(&lock).map_or(String::new(), |p| format!(" (process {p})"));
                    bail!(
                        "output directory {} is in use by another flexarm run{by}, which holds \
                         its lock {LOCK_FILE}: one writer per directory; wait for it to end or \
                         choose another --out",
                        dir.display()
                    );
                }
                Err(fs4::TryLockError::Error(e)) => {
                    return Err(e).with_context(|| format!("cannot lock {}", lock_path.display()));
                }
            }
            if !still_at(&lock, &lock_path) {
                continue;
            }
            let _ = write_pid(&lock);
            let out = Self {
                shown: dir.to_path_buf(),
                path,
                lock,
            };
            out.remove_leftovers();
            return Ok(out);
        }
        bail!(
            "output directory {} keeps being replaced by another process; try again",
            dir.display()
        )
    }

    /// The hidden siblings of this directory: `.NAME.flexarm-new-PID` and `-old-PID`.
    fn sibling(&self, what: &str) -> Result<PathBuf> {
        let (Some(parent), Some(name)) = (self.path.parent(), self.path.file_name()) else {
            bail!(
                "output directory {} cannot be replaced as a whole (it is a root); choose a \
                 subdirectory",
                self.shown.display()
            );
        };
        Ok(parent.join(format!(
            ".{}.flexarm-{what}-{}",
            name.to_string_lossy(),
            std::process::id()
        )))
    }

    /// Removes what killed runs left: staging directories beside this one, and
    /// temporary files of [`write_atomic`] (`NAME.PID.tmp`) in it.
    fn remove_leftovers(&self) {
        if let Ok(entries) = fs::read_dir(&self.path) {
            for e in entries.flatten() {
                let name = e.file_name().to_string_lossy().into_owned();
                let temporary = name.strip_suffix(".tmp").and_then(|n| n.rsplit_once('.'));
                if temporary.is_some_and(|(_, pid)| pid.bytes().all(|b| b.is_ascii_digit()))
                    && e.file_type().is_ok_and(|t| t.is_file())
                {
                    let _ = fs::remove_file(e.path());
                }
            }
        }
        let (Some(parent), Some(name)) = (self.path.parent(), self.path.file_name()) else {
            return;
        };
        let prefix = format!(".{}.flexarm-", name.to_string_lossy());
        let Ok(entries) = fs::read_dir(parent) else {
            return;
        };
        for e in entries.flatten() {
            if e.file_name().to_string_lossy().starts_with(&prefix) {
                let _ = fs::remove_dir_all(e.path());
            }
        }
    }

    /// Opens an empty staging directory for a new result set made of the files `own`
    /// (names in the directory). Refuses when the directory holds anything else — it
    /// is replaced as a whole — or is the current directory or one of its parents.
    pub fn stage(&self, command: &str, own: &[String]) -> Result<Staging> {
        if std::env::current_dir()
            .ok()
            .and_then(|d| fs::canonicalize(d).ok())
            .is_some_and(|d| d.starts_with(&self.path))
        {
            bail!(
                "output directory {} is the current directory or contains it: `flexarm \
                 {command}` replaces its output directory as a whole; choose a subdirectory",
                self.shown.display()
            );
        }
        let entries = fs::read_dir(&self.path)
            .with_context(|| format!("cannot list {}", self.shown.display()))?;
        let mut foreign: Vec<String> = entries
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n != LOCK_FILE && !n.ends_with(".tmp") && !own.contains(n))
            .collect();
        if !foreign.is_empty() {
            foreign.sort();
            let more = foreign.len().saturating_sub(3);
            foreign.truncate(3);
            let more = if more > 0 {
                format!(" and {more} more")
            } else {
                String::new()
            };
            bail!(
                "output directory {} holds files that `flexarm {command}` does not write ({}{more}); \
                 it replaces its output directory as a whole: choose an empty or new --out",
                self.shown.display(),
                foreign.join(", ")
            );
        }
        let path = self.sibling("new")?;
        if path.exists() {
            fs::remove_dir_all(&path)
                .with_context(|| format!("cannot remove {}", path.display()))?;
        }
        fs::create_dir(&path).with_context(|| format!("cannot create {}", path.display()))?;
        if let Ok(m) = fs::metadata(&self.path) {
            let _ = fs::set_permissions(&path, m.permissions());
        }
        // Locked before the swap makes it the output directory.
        let lock = open_lock(&path.join(LOCK_FILE))?;
        fs4::FileExt::try_lock(&lock)
            .map_err(std::io::Error::from)
            .with_context(|| format!("cannot lock {}", path.display()))?;
        let _ = write_pid(&lock);
        Ok(Staging {
            path,
            lock,
            committed: false,
        })
    }

    /// Swaps the staged result set in for the directory's contents, atomically, and
    /// removes the previous set.
    pub fn commit(&mut self, mut staging: Staging) -> Result<()> {
        let cannot = || format!("cannot replace output directory {}", self.shown.display());
        let old = if exchange(&staging.path, &self.path).with_context(cannot)? {
            staging.path.clone()
        } else {
            let old = self.sibling("old")?;
            fs::rename(&self.path, &old).with_context(cannot)?;
            if let Err(e) = fs::rename(&staging.path, &self.path) {
                let _ = fs::rename(&old, &self.path);
                return Err(e).with_context(cannot);
            }
            old
        };
        staging.committed = true;
        // The new directory's lock is this process's now; the old one goes with its set.
        std::mem::swap(&mut self.lock, &mut staging.lock);
        let _ = fs::remove_dir_all(&old);
        Ok(())
    }
}

/// Opens (creating) a lock file for reading and writing.
fn open_lock(path: &Path) -> Result<File> {
    OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .with_context(|| format!("cannot open lock file {}", path.display()))
}

/// The process id a held lock file names, if it names one.
fn holder(lock: &File) -> Option<u32> {
    let mut text = String::new();
    let mut reader = lock;
    reader.seek(SeekFrom::Start(0)).ok()?;
    reader.take(32).read_to_string(&mut text).ok()?;
    text.trim().parse().ok()
}

/// Records this process's id in the lock file it holds.
fn write_pid(mut lock: &File) -> std::io::Result<()> {
    lock.set_len(0)?;
    lock.seek(SeekFrom::Start(0))?;
    writeln!(lock, "{}", std::process::id())
}

/// Whether the open `file` is the file at `path` (the same inode on Unix).
fn still_at(file: &File, path: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (file.metadata(), fs::metadata(path)) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = file;
        path.exists()
    }
}

/// Exchanges the directories `a` and `b` atomically; Ok(false) when the system cannot.
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<bool> {
    use rustix::fs::{CWD, RenameFlags, renameat_with};
    use rustix::io::Errno;
    match renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE) {
        Ok(()) => Ok(true),
        Err(e) if e == Errno::INVAL || e == Errno::NOSYS || e == Errno::NOTSUP => Ok(false),
        Err(e) => Err(e.into()),
    }
}

/// Exchanges the directories `a` and `b` atomically; Ok(false) when the system cannot.
#[cfg(not(target_os = "linux"))]
fn exchange(_a: &Path, _b: &Path) -> std::io::Result<bool> {
    Ok(false)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("flexarm-output-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn atomic_write_replaces_and_leaves_no_temporary() {
        let dir = scratch("atomic");
        let path = dir.join("a/b.txt");
        write_atomic(&path, b"one").unwrap();
        write_atomic(&path, b"two").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"two");
        let leftovers: Vec<_> = fs::read_dir(path.parent().unwrap())
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
            .collect();
        assert!(leftovers.is_empty());
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_locked_directory_refuses_a_second_writer_and_is_free_after() {
        let dir = scratch("lock").join("out");
        let first = OutputDir::lock(&dir).unwrap();
        let e = OutputDir::lock(&dir).unwrap_err().to_string();
        assert!(e.contains("is in use by another flexarm run"), "{e}");
        assert!(e.contains(&dir.display().to_string()), "{e}");
        assert!(
            e.contains(&format!("(process {})", std::process::id())),
            "{e}"
        );
        drop(first);
        OutputDir::lock(&dir).unwrap();
        fs::remove_dir_all(dir.parent().unwrap()).unwrap();
    }

    #[test]
    fn a_committed_set_replaces_the_previous_one_whole_and_stays_locked() {
        let root = scratch("commit");
        let dir = root.join("out");
        let own = ["a.txt".to_string(), "b.txt".to_string()];
        for (round, files) in [(1, &own[..]), (2, &own[..1])] {
            let mut out = OutputDir::lock(&dir).unwrap();
            let staging = out.stage("test", &own).unwrap();
            for f in files {
                write_atomic(&staging.path().join(f), format!("{round}").as_bytes()).unwrap();
            }
            out.commit(staging).unwrap();
            // Still this process's: a second writer is refused.
            assert!(OutputDir::lock(&dir).is_err());
            let mut names: Vec<String> = fs::read_dir(&dir)
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            names.sort();
            let mut expected: Vec<String> = files.to_vec();
            expected.insert(0, LOCK_FILE.into());
            assert_eq!(names, expected, "round {round}");
            assert_eq!(
                fs::read(dir.join("a.txt")).unwrap(),
                format!("{round}").as_bytes()
            );
        }
        // Nothing left beside it.
        let siblings: Vec<_> = fs::read_dir(&root).unwrap().collect();
        assert_eq!(siblings.len(), 1);

        // Foreign files are never replaced.
        fs::write(dir.join("notes.txt"), "mine").unwrap();
        let out = OutputDir::lock(&dir).unwrap();
        let e = out.stage("test", &own).unwrap_err().to_string();
        assert!(e.contains("does not write (notes.txt)"), "{e}");
        fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn an_abandoned_staging_directory_leaves_the_set_and_is_cleaned_up() {
        let root = scratch("abandon");
        let dir = root.join("out");
        let out = OutputDir::lock(&dir).unwrap();
        let staging = out.stage("test", &[]).unwrap();
        fs::write(staging.path().join("x"), "1").unwrap();
        std::mem::forget(staging);
        drop(out);
        assert_eq!(fs::read_dir(&root).unwrap().count(), 2);
        let _out = OutputDir::lock(&dir).unwrap();
        assert_eq!(fs::read_dir(&root).unwrap().count(), 1);
        fs::remove_dir_all(&root).unwrap();
    }
}
