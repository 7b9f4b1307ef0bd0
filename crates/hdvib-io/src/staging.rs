//! Output directories written so that a failed run never leaves a half-written result:
//! everything is written into a staging directory beside the target, which is renamed into place
//! at the end ([`Staging::commit`]); a staging directory that is dropped uncommitted is removed.

use std::fs;
use std::path::{Path, PathBuf};

use crate::{Error, Result};

/// A directory being written; [`Staging::commit`] moves it to its final name.
#[derive(Debug)]
pub struct Staging {
    target: PathBuf,
    staging: PathBuf,
    committed: bool,
}

impl Staging {
    /// Prepares to write `target`. Fails if `target` exists and is not an empty directory,
    /// unless `force` (then it is replaced on commit).
    pub fn new(target: &Path, force: bool) -> Result<Self> {
        let shown = target.display();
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
        let staging = parent.join(format!(".{name}.partial-{}", std::process::id()));
        if staging.exists() {
            fs::remove_dir_all(&staging).ok();
        }
        fs::create_dir(&staging)
            .map_err(|e| Error::Write(format!("cannot create {}: {e}", staging.display())))?;
        Ok(Staging {
            target: target.to_path_buf(),
            staging,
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
            let old = self.staging.with_extension("old");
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
    }
}
