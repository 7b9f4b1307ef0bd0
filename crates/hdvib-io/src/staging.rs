//! Output directories written so that a failed run never leaves a half-written result:
//! everything is written into a staging directory beside the target, which is renamed into place
//! at the end ([`Staging::commit`]); a staging directory that is dropped uncommitted is removed.
//!
//! The staging directory `.NAME.partial-PID` has a lock file `.NAME.partial-PID.lock` beside it,
//! locked while its process lives. A run into the same target removes every staging directory
//! whose lock is free: what a killed process (SIGKILL, a power cut) left behind.
//!
//! `--force` replaces only a directory that holds an hdvib output (a `run.json` written by
//! hdvib); the current directory, or one that contains it, is never a target.

use std::fs::{self, File, OpenOptions};
use std::path::{Path, PathBuf};

use crate::{Error, Result};

/// A directory being written; [`Staging::commit`] moves it to its final name.
#[derive(Debug)]
pub struct Staging {
    target: PathBuf,
    staging: PathBuf,
    lock: Option<(File, PathBuf)>,
    committed: bool,
}

/// `path` with `suffix` appended to its last component (`.x.partial-1` → `.x.partial-1.lock`;
/// `with_extension` would replace `partial-1`).
fn with_suffix(path: &Path, suffix: &str) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(suffix);
    PathBuf::from(s)
}

/// True when `dir/run.json` is a manifest hdvib wrote (a JSON object with `hdvib_version`).
fn is_hdvib_output(dir: &Path) -> bool {
    fs::read_to_string(dir.join("run.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .is_some_and(|v| v.get("hdvib_version").is_some())
}

/// Removes the staging directories of `name` in `parent` whose process is gone: their lock file
/// is not locked (or missing).
fn remove_stale(parent: &Path, name: &str) {
    let prefix = format!(".{name}.partial-");
    let Ok(entries) = fs::read_dir(parent) else {
        return;
    };
    for entry in entries.flatten() {
        let file_name = entry.file_name().to_string_lossy().to_string();
        let Some(rest) = file_name.strip_prefix(&prefix) else {
            continue;
        };
        // `.NAME.partial-PID`, `.NAME.partial-PID.old` and `.NAME.partial-PID.lock` belong to one
        // run, identified by PID.
        let pid = rest.split('.').next().unwrap_or_default();
        if pid.is_empty() || !pid.bytes().all(|b| b.is_ascii_digit()) {
            continue;
        }
        let stem = parent.join(format!("{prefix}{pid}"));
        let lock_path = with_suffix(&stem, ".lock");
        let alive = File::open(&lock_path)
            .map(|f| f.try_lock().is_err())
            .unwrap_or(false);
        if !alive {
            fs::remove_dir_all(&stem).ok();
            fs::remove_dir_all(with_suffix(&stem, ".old")).ok();
            fs::remove_file(&lock_path).ok();
        }
    }
}

impl Staging {
    /// Prepares to write `target`. Fails if `target` exists and is not an empty directory, unless
    /// `force` and it holds an hdvib output (then it is replaced on commit); fails for the current
    /// directory or one containing it. Removes what killed runs into `target` left behind.
    pub fn new(target: &Path, force: bool) -> Result<Self> {
        let shown = target.display();
        let cwd = std::env::current_dir()
            .ok()
            .and_then(|d| d.canonicalize().ok());
        if let (Some(cwd), Ok(t)) = (&cwd, target.canonicalize()) {
            if cwd.starts_with(&t) {
                return Err(Error::Write(format!(
                    "--out {shown}: is the current directory, or contains it; hdvib writes into a \
                     directory of its own: name a new one"
                )));
            }
        }
        if target.exists() {
            if !target.is_dir() {
                return Err(Error::Write(format!(
                    "--out {shown}: exists and is not a directory"
                )));
            }
            let non_empty = fs::read_dir(target)
                .map_err(|e| Error::Write(format!("cannot read --out directory {shown}: {e}")))?
                .next()
                .is_some();
            if non_empty && !force {
                return Err(Error::Write(format!(
                    "--out {shown}: directory is not empty; choose another or pass --force to replace it"
                )));
            }
            if non_empty && !is_hdvib_output(target) {
                return Err(Error::Write(format!(
                    "--out {shown}: holds files that are not an hdvib output (no run.json written by \
                     hdvib), so --force will not replace it; choose another directory"
                )));
            }
        }
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        fs::create_dir_all(&parent)
            .map_err(|e| Error::Write(format!("cannot create {}: {e}", parent.display())))?;
        let name = target
            .file_name()
            .ok_or_else(|| Error::Write(format!("--out {shown}: not a directory name")))?
            .to_string_lossy()
            .to_string();
        remove_stale(&parent, &name);
        let staging = parent.join(format!(".{name}.partial-{}", std::process::id()));
        // The lock that says this staging directory is alive (best effort: a file system without
        // locks still gets a staging directory, which the next run then removes as stale).
        let lock_path = with_suffix(&staging, ".lock");
        let lock = OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&lock_path)
            .ok()
            .filter(|f| f.try_lock().is_ok())
            .map(|f| (f, lock_path));
        if staging.exists() {
            fs::remove_dir_all(&staging).ok();
        }
        fs::create_dir(&staging)
            .map_err(|e| Error::Write(format!("cannot create {}: {e}", staging.display())))?;
        Ok(Staging {
            target: target.to_path_buf(),
            staging,
            lock,
            committed: false,
        })
    }

    /// The staging directory itself.
    pub fn dir(&self) -> &Path {
        &self.staging
    }

    /// Path of file `name` inside the staging directory.
    pub fn path(&self, name: &str) -> PathBuf {
        self.staging.join(name)
    }

    /// Creates the subdirectory `name` of the staging directory and returns its path.
    pub fn subdir(&self, name: &str) -> Result<PathBuf> {
        let dir = self.path(name);
        fs::create_dir(&dir)
            .map_err(|e| Error::Write(format!("cannot create {}: {e}", dir.display())))?;
        Ok(dir)
    }

    /// Moves the staging directory to the target, replacing what was there.
    pub fn commit(mut self) -> Result<()> {
        let moved = |e: std::io::Error| {
            Error::Write(format!(
                "cannot move results to {}: {e}",
                self.target.display()
            ))
        };
        if self.target.exists() {
            let old = with_suffix(&self.staging, ".old");
            fs::rename(&self.target, &old).map_err(|e| {
                Error::Write(format!(
                    "cannot move old {} aside: {e}",
                    self.target.display()
                ))
            })?;
            fs::rename(&self.staging, &self.target).map_err(moved)?;
            fs::remove_dir_all(&old).ok();
        } else {
            fs::rename(&self.staging, &self.target).map_err(moved)?;
        }
        self.committed = true;
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            fs::remove_dir_all(&self.staging).ok();
        }
        if let Some((_, path)) = self.lock.take() {
            fs::remove_file(path).ok();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn force_replaces_only_an_hdvib_output_and_stale_staging_goes() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("out");
        // A directory of the user's: refused with or without --force, and left as it was.
        fs::create_dir(&out).unwrap();
        fs::write(out.join("notes.txt"), "keep").unwrap();
        for force in [false, true] {
            assert!(Staging::new(&out, force).is_err());
        }
        assert_eq!(fs::read_to_string(out.join("notes.txt")).unwrap(), "keep");
        // An hdvib output is replaced with --force.
        fs::remove_file(out.join("notes.txt")).unwrap();
        fs::write(out.join("run.json"), r#"{"hdvib_version": "0"}"#).unwrap();
        let s = Staging::new(&out, true).unwrap();
        fs::write(s.path("new.txt"), "x").unwrap();
        fs::write(s.path("run.json"), r#"{"hdvib_version": "1"}"#).unwrap();
        s.commit().unwrap();
        assert!(out.join("new.txt").exists());
        assert!(fs::read_to_string(out.join("run.json"))
            .unwrap()
            .contains('1'));
        // What a killed run left (a staging directory, its .old, a lock nobody holds) is removed
        // by the next run into the same target; a live one's is not.
        let dead = tmp.path().join(".out.partial-999999999");
        fs::create_dir(&dead).unwrap();
        fs::create_dir(with_suffix(&dead, ".old")).unwrap();
        fs::write(with_suffix(&dead, ".lock"), "").unwrap();
        let live = Staging::new(&tmp.path().join("out2"), false).unwrap();
        let other = Staging::new(&out, true).unwrap();
        assert!(!dead.exists() && !with_suffix(&dead, ".old").exists());
        assert!(!with_suffix(&dead, ".lock").exists());
        assert!(live.dir().exists() && other.dir().exists());
        drop(other);
        // A dropped staging directory and its lock are gone.
        let names: Vec<String> = fs::read_dir(tmp.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into())
            .filter(|n: &String| n.starts_with(".out."))
            .collect();
        assert!(names.is_empty(), "{names:?}");
    }
}
