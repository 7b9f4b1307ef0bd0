//! Output directories written so that a failed run never leaves a half-written result:
//! everything is written into a staging directory beside the target, which is renamed into place
//! at the end ([`Staging::commit`]); a staging directory that is dropped uncommitted is removed.
//!
//! The staging directory `.NAME.partial-PID` has a lock file `.NAME.partial-PID.lock` beside it,
//! which holds hdvib's marker line ([`MARKER`] and the PID) and is locked while its process
//! lives. A run into the same target removes the staging directories that a killed process
//! (SIGKILL, a power cut) left behind: those whose lock file holds the marker and is not locked.
//! A directory of that name without the marker is never removed.
//!
//! `--force` replaces only a directory whose every entry its `run.json` lists as an hdvib output
//! ([`check_replaceable`]); the current directory, one that contains it, and one that is or
//! contains an input of the command ([`refuse_inputs`]) are never a target.

use std::fs::{self, File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::{Error, Result};

/// The first word of the lock file of a staging directory, followed by its process id: what
/// proves that a `.NAME.partial-PID` directory is hdvib's.
pub const MARKER: &str = "hdvib staging directory, process";

/// A directory being written; [`Staging::commit`] moves it to its final name.
#[derive(Debug)]
pub struct Staging {
    target: PathBuf,
    staging: PathBuf,
    lock: Option<(File, PathBuf)>,
    /// Whether an existing target is to be replaced (checked again at commit).
    replace: bool,
    committed: bool,
}

/// `path` with `suffix` appended to its last component (`.x.partial-1` → `.x.partial-1.lock`;
/// `with_extension` would replace `partial-1`).
fn with_suffix(path: &Path, suffix: &str) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(suffix);
    PathBuf::from(s)
}

/// `dir/run.json` as JSON, if it is a manifest hdvib wrote (a JSON object with
/// `hdvib_version`).
pub(crate) fn hdvib_manifest(dir: &Path) -> Option<Value> {
    fs::read_to_string(dir.join("run.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<Value>(&t).ok())
        .filter(|v| v.get("hdvib_version").is_some())
}

/// The names a manifest's `files` lists (`None` without a list of `{"name": ...}` entries).
pub(crate) fn listed_names(manifest: &Value) -> Option<Vec<String>> {
    manifest
        .get("files")?
        .as_array()?
        .iter()
        .map(|f| f.get("name")?.as_str().map(str::to_string))
        .collect()
}

/// The entries of `dir` by name, in order (so that "the first foreign file" is always the same).
pub(crate) fn sorted_entries(dir: &Path) -> Result<Vec<fs::DirEntry>> {
    let mut entries = fs::read_dir(dir)
        .and_then(|d| d.collect::<std::io::Result<Vec<_>>>())
        .map_err(|e| Error::Write(format!("cannot read {}: {e}", dir.display())))?;
    entries.sort_by_key(|e| e.file_name());
    Ok(entries)
}

/// The first entry of `dir` (its path relative to `dir`) that `names` does not list: a file is
/// listed by its name, a directory by `NAME/` (all of it) or by the names `NAME/...` of what it
/// holds; a directory with a `run.json` of its own is held to that list too. Symbolic links are entries
/// like files (removing one removes the link, not what it points to).
pub(crate) fn first_unlisted(dir: &Path, names: &[String]) -> Result<Option<PathBuf>> {
    for entry in sorted_entries(dir)? {
        let os_name = entry.file_name();
        let Some(name) = os_name.to_str() else {
            return Ok(Some(PathBuf::from(os_name)));
        };
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        if !is_dir {
            if names.iter().any(|n| n == name) {
                continue;
            }
            return Ok(Some(PathBuf::from(name)));
        }
        let path = entry.path();
        let whole = format!("{name}/");
        let inner = if names.contains(&whole) {
            // Listed whole; a run directory of its own is held to its own list.
            match hdvib_manifest(&path).as_ref().and_then(listed_names) {
                Some(own) => first_unlisted(&path, &own)?,
                None => None,
            }
        } else {
            let mut below: Vec<String> = names
                .iter()
                .filter_map(|n| n.strip_prefix(&whole))
                .filter(|n| !n.is_empty())
                .map(str::to_string)
                .collect();
            if below.is_empty() {
                return Ok(Some(PathBuf::from(name)));
            }
            // Named files of a run directory of its own: what its own run.json lists is hdvib's
            // too.
            if let Some(own) = hdvib_manifest(&path).as_ref().and_then(listed_names) {
                below.extend(own);
            }
            first_unlisted(&path, &below)?
        };
        if let Some(inner) = inner {
            return Ok(Some(Path::new(name).join(inner)));
        }
    }
    Ok(None)
}

/// Checks that `--force` may replace the non-empty directory `dir`: its `run.json` was written
/// by hdvib and lists every entry of the directory as one of hdvib's outputs (a sweep's:
/// its definition, index, run.json, lock and the case directories its definition names, each
/// holding only what its own records list). A `run.json` without a `files` list (an older
/// hdvib's, or not hdvib's) proves nothing: then only a directory holding nothing but
/// `run.json` may be replaced. The error names the first entry that is not hdvib's.
pub fn check_replaceable(dir: &Path) -> Result<()> {
    let shown = dir.display();
    let Some(manifest) = hdvib_manifest(dir) else {
        return Err(Error::Write(format!(
            "--out {shown}: holds files that are not an hdvib output (no run.json written by \
             hdvib), so --force will not replace it; choose another directory"
        )));
    };
    let (foreign, why) = if manifest.get("command").and_then(Value::as_str) == Some("sweep") {
        (
            crate::sweep::first_foreign(dir)?,
            "is not part of the sweep hdvib wrote there",
        )
    } else if let Some(names) = listed_names(&manifest) {
        (
            first_unlisted(dir, &names)?,
            "is not among the files its run.json lists as hdvib's outputs",
        )
    } else {
        (
            first_unlisted(dir, &["run.json".to_string()])?,
            "cannot be shown to be hdvib's: its run.json lists no files (an older hdvib's, or \
             not hdvib's)",
        )
    };
    match foreign {
        None => Ok(()),
        Some(f) => Err(Error::Write(format!(
            "--out {shown}: {} {why}, so --force will not replace the directory; move it out, or \
             choose another --out",
            dir.join(f).display()
        ))),
    }
}

/// Refuses the output directory `target` when it is, or contains, one of `inputs` (compared
/// as canonical paths, so `./r`, `r/` and a link to `r` are the same): writing the output would
/// replace what the command reads. Inputs that do not exist are skipped (reading them fails).
pub fn refuse_inputs(target: &Path, inputs: &[&Path]) -> Result<()> {
    let Ok(out) = target.canonicalize() else {
        // A target that does not exist yet holds nothing.
        return Ok(());
    };
    for input in inputs {
        if let Ok(i) = input.canonicalize() {
            if i.starts_with(&out) {
                return Err(Error::Write(format!(
                    "--out {}: is, or contains, the input {}, which writing the output would \
                     replace; name another output directory",
                    target.display(),
                    input.display()
                )));
            }
        }
    }
    Ok(())
}

/// What the lock file of a staging directory of process `pid` holds.
fn marker_text(pid: &str) -> String {
    format!("{MARKER} {pid}\n")
}

/// The process id that ends the name of a staging directory, its `.old` or its lock file:
/// `rest` is what follows `.NAME.partial-` (`PID`, `PID.old` or `PID.lock`).
fn pid_of(rest: &str) -> Option<&str> {
    let pid = rest
        .strip_suffix(".old")
        .or_else(|| rest.strip_suffix(".lock"))
        .unwrap_or(rest);
    (!pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit())).then_some(pid)
}

/// The staging directory (`.NAME.partial-PID`) and process id that `parent/name` belongs to,
/// if `name` is a staging directory, its `.old` or its lock file.
fn staging_stem(parent: &Path, name: &str) -> Option<(PathBuf, String)> {
    let (head, rest) = name.rsplit_once(".partial-")?;
    if !head.starts_with('.') {
        return None;
    }
    let pid = pid_of(rest)?;
    Some((
        parent.join(format!("{head}.partial-{pid}")),
        pid.to_string(),
    ))
}

/// Whether the lock file of the staging directory `stem` of process `pid` holds hdvib's marker
/// and nobody holds the lock: the directory is what a killed hdvib run left. A lock that cannot
/// be tried (a file system without locks) counts as held: nothing is removed on a guess.
fn is_stale_staging(stem: &Path, pid: &str) -> bool {
    let lock_path = with_suffix(stem, ".lock");
    let marked = fs::read_to_string(&lock_path).is_ok_and(|t| t == marker_text(pid));
    marked
        && File::open(&lock_path)
            .map(|f| f.try_lock().is_ok())
            .unwrap_or(false)
}

/// Whether `parent/name` is part of what a killed hdvib run left: a staging directory, its
/// `.old` or its lock file, whose lock file holds hdvib's marker and is not locked.
pub(crate) fn is_stale_leftover(parent: &Path, name: &str) -> bool {
    staging_stem(parent, name).is_some_and(|(stem, pid)| is_stale_staging(&stem, &pid))
}

/// Removes the staging directories of `name` in `parent` that a killed hdvib run left (their
/// lock file holds the marker and is not locked), with their `.old` and lock file.
fn remove_stale(parent: &Path, name: &str) {
    let prefix = format!(".{name}.partial-");
    let Ok(entries) = fs::read_dir(parent) else {
        return;
    };
    for entry in entries.flatten() {
        let file_name = entry.file_name().to_string_lossy().to_string();
        let Some(pid) = file_name.strip_prefix(&prefix).and_then(pid_of) else {
            continue;
        };
        let stem = parent.join(format!("{prefix}{pid}"));
        if is_stale_staging(&stem, pid) {
            fs::remove_dir_all(&stem).ok();
            fs::remove_dir_all(with_suffix(&stem, ".old")).ok();
            fs::remove_file(with_suffix(&stem, ".lock")).ok();
        }
    }
}

impl Staging {
    /// Prepares to write `target`. Fails if `target` exists and is not an empty directory, unless
    /// `force` and everything in it is an hdvib output ([`check_replaceable`]; then it is
    /// replaced on commit); fails for the current directory or one containing it. Removes what
    /// killed hdvib runs into `target` left behind.
    pub fn new(target: &Path, force: bool) -> Result<Self> {
        Self::reading(target, force, &[])
    }

    /// [`Staging::new`] for a command that reads `inputs`: fails too when `target` is, or
    /// contains, one of them ([`refuse_inputs`]).
    pub fn reading(target: &Path, force: bool, inputs: &[&Path]) -> Result<Self> {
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
        refuse_inputs(target, inputs)?;
        let mut replace = false;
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
            if non_empty {
                check_replaceable(target)?;
                replace = true;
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
        let pid = std::process::id().to_string();
        let staging = parent.join(format!(".{name}.partial-{pid}"));
        if fs::symlink_metadata(&staging).is_ok() {
            // Not a dead hdvib run's (remove_stale would have removed it): another thread of
            // this process writing the same target, or not hdvib's at all.
            return Err(Error::Write(format!(
                "--out {shown}: {} exists and is not what a finished hdvib run left; another \
                 run in this process may be writing {shown}: wait for it, or remove that \
                 directory if it is not in use",
                staging.display()
            )));
        }
        // The lock that says this staging directory is hdvib's and alive (best effort: on a
        // file system without locks the marker is written but the directory is never taken
        // for stale; a failed run still removes its own).
        let lock_path = with_suffix(&staging, ".lock");
        let lock = OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&lock_path)
            .ok()
            .filter(|f| f.try_lock().is_ok())
            .and_then(|mut f| {
                f.set_len(0).ok()?;
                f.write_all(marker_text(&pid).as_bytes()).ok()?;
                Some(f)
            })
            .map(|f| (f, lock_path));
        fs::create_dir(&staging)
            .map_err(|e| Error::Write(format!("cannot create {}: {e}", staging.display())))?;
        Ok(Staging {
            target: target.to_path_buf(),
            staging,
            lock,
            replace,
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

    /// Moves the staging directory to the target, replacing what was there (checked again
    /// first: a file put into the target while the command ran is not lost with it).
    pub fn commit(mut self) -> Result<()> {
        let moved = |e: std::io::Error| {
            Error::Write(format!(
                "cannot move results to {}: {e}",
                self.target.display()
            ))
        };
        let non_empty = fs::read_dir(&self.target).is_ok_and(|mut d| d.next().is_some());
        if non_empty && !self.replace {
            return Err(Error::Write(format!(
                "--out {}: files appeared in it while hdvib ran; choose another or pass --force \
                 to replace it",
                self.target.display()
            )));
        }
        if non_empty {
            check_replaceable(&self.target)?;
        }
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

    /// A manifest hdvib would write, listing `names`.
    fn manifest(names: &[&str]) -> String {
        let files: Vec<Value> = names
            .iter()
            .map(|n| crate::manifest::file(n, "x"))
            .collect();
        serde_json::json!({"hdvib_version": "1", "command": "theory", "files": files}).to_string()
    }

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
        fs::write(s.path("run.json"), manifest(&["new.txt", "run.json"])).unwrap();
        s.commit().unwrap();
        assert!(out.join("new.txt").exists());
        assert!(fs::read_to_string(out.join("run.json"))
            .unwrap()
            .contains("new.txt"));
        Staging::new(&out, true).unwrap();
        // What a killed run left (a staging directory, its .old, a marked lock nobody holds) is
        // removed by the next run into the same target; a live one's is not.
        let dead = tmp.path().join(".out.partial-999999999");
        fs::create_dir(&dead).unwrap();
        fs::create_dir(with_suffix(&dead, ".old")).unwrap();
        fs::write(with_suffix(&dead, ".lock"), marker_text("999999999")).unwrap();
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

    #[test]
    fn force_replaces_only_what_the_manifest_lists() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("p");
        fs::create_dir(&out).unwrap();
        // A forged or older run.json (no files list) with the user's files beside it.
        fs::write(out.join("run.json"), r#"{"hdvib_version": "x"}"#).unwrap();
        fs::write(out.join("notes.txt"), "keep").unwrap();
        fs::create_dir(out.join("sub")).unwrap();
        fs::write(out.join("sub/data.txt"), "keep").unwrap();
        let e = Staging::new(&out, true).unwrap_err().to_string();
        assert!(
            e.contains("notes.txt") && e.contains("lists no files"),
            "{e}"
        );
        assert_eq!(e.lines().count(), 1);
        // A listed output with an unlisted file, directory, or file in a listed directory.
        let listed = ["run.json", "a.csv", "theory/t.csv", "stiffness/", "exp1/"];
        fs::write(out.join("run.json"), manifest(&listed)).unwrap();
        fs::remove_file(out.join("notes.txt")).unwrap();
        fs::write(out.join("a.csv"), "1").unwrap();
        let e = Staging::new(&out, true).unwrap_err().to_string();
        assert!(
            e.contains("sub") && e.contains("not among the files"),
            "{e}"
        );
        fs::remove_dir_all(out.join("sub")).unwrap();
        fs::create_dir_all(out.join("theory")).unwrap();
        fs::write(out.join("theory/t.csv"), "1").unwrap();
        fs::write(out.join("theory/mine.csv"), "keep").unwrap();
        let e = Staging::new(&out, true).unwrap_err().to_string();
        assert!(e.contains("theory/mine.csv"), "{e}");
        fs::remove_file(out.join("theory/mine.csv")).unwrap();
        // A directory listed whole is held to its own run.json, if it has one.
        fs::create_dir_all(out.join("stiffness")).unwrap();
        fs::write(
            out.join("stiffness/run.json"),
            manifest(&["run.json", "k.csv"]),
        )
        .unwrap();
        fs::write(out.join("stiffness/k.csv"), "1").unwrap();
        fs::write(out.join("stiffness/mine.txt"), "keep").unwrap();
        fs::create_dir_all(out.join("exp1")).unwrap();
        fs::write(out.join("exp1/spectrum.npy"), "1").unwrap();
        let e = Staging::new(&out, true).unwrap_err().to_string();
        assert!(e.contains("stiffness/mine.txt"), "{e}");
        fs::remove_file(out.join("stiffness/mine.txt")).unwrap();
        // Everything listed: replaced.
        let s = Staging::new(&out, true).unwrap();
        // ... unless a file of the user's appears while the command runs.
        fs::write(out.join("late.txt"), "keep").unwrap();
        let e = s.commit().unwrap_err().to_string();
        assert!(e.contains("late.txt"), "{e}");
        assert_eq!(fs::read_to_string(out.join("late.txt")).unwrap(), "keep");
        fs::remove_file(out.join("late.txt")).unwrap();
        let s = Staging::new(&out, true).unwrap();
        fs::write(s.path("run.json"), manifest(&["run.json"])).unwrap();
        s.commit().unwrap();
        assert!(!out.join("a.csv").exists() && out.join("run.json").exists());
        // Files appearing in an empty target are not lost either.
        let empty = tmp.path().join("e");
        fs::create_dir(&empty).unwrap();
        let s = Staging::new(&empty, false).unwrap();
        fs::write(empty.join("late.txt"), "keep").unwrap();
        assert!(s.commit().is_err());
        assert!(empty.join("late.txt").exists());
    }

    #[test]
    fn only_a_marked_staging_directory_of_a_dead_run_is_removed() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("out");
        // The user's own directory of that shape, with and without a lock file of theirs.
        let mine = tmp.path().join(".out.partial-123");
        fs::create_dir(&mine).unwrap();
        fs::write(mine.join("data.txt"), "keep").unwrap();
        let theirs = tmp.path().join(".out.partial-124");
        fs::create_dir(&theirs).unwrap();
        fs::write(with_suffix(&theirs, ".lock"), "").unwrap();
        let forged = tmp.path().join(".out.partial-125");
        fs::create_dir(&forged).unwrap();
        fs::write(with_suffix(&forged, ".lock"), marker_text("999")).unwrap();
        // A marked one whose owner lives (its lock held).
        let live = tmp.path().join(".out.partial-126");
        fs::create_dir(&live).unwrap();
        fs::write(with_suffix(&live, ".lock"), marker_text("126")).unwrap();
        let held = File::open(with_suffix(&live, ".lock")).unwrap();
        held.lock().unwrap();
        // A marked one whose owner is gone.
        let dead = tmp.path().join(".out.partial-127");
        fs::create_dir(&dead).unwrap();
        fs::write(with_suffix(&dead, ".lock"), marker_text("127")).unwrap();
        drop(Staging::new(&out, false).unwrap());
        assert!(!dead.exists() && !with_suffix(&dead, ".lock").exists());
        for kept in [&mine, &theirs, &forged, &live] {
            assert!(kept.exists(), "{}", kept.display());
        }
        assert_eq!(fs::read_to_string(mine.join("data.txt")).unwrap(), "keep");
        // A directory with this process's name that is not a dead run's is refused, not removed.
        let own = tmp
            .path()
            .join(format!(".out.partial-{}", std::process::id()));
        fs::create_dir(&own).unwrap();
        fs::write(own.join("data.txt"), "keep").unwrap();
        let e = Staging::new(&out, false).unwrap_err().to_string();
        assert!(
            e.contains("exists and is not what a finished hdvib run left"),
            "{e}"
        );
        assert!(own.join("data.txt").exists());
    }

    #[test]
    fn an_output_that_is_or_holds_an_input_is_refused() {
        let tmp = tempfile::tempdir().unwrap();
        let run = tmp.path().join("r");
        fs::create_dir(&run).unwrap();
        fs::write(
            run.join("run.json"),
            manifest(&["run.json", "response.npy"]),
        )
        .unwrap();
        fs::write(run.join("response.npy"), "data").unwrap();
        let dotted = tmp.path().join(".").join("r");
        for input in [run.clone(), run.join("response.npy"), run.join("run.json")] {
            for target in [&run, &dotted] {
                let e = Staging::reading(target, true, &[&input])
                    .unwrap_err()
                    .to_string();
                assert!(e.contains("is, or contains, the input"), "{e}");
            }
        }
        #[cfg(unix)]
        {
            let link = tmp.path().join("link");
            std::os::unix::fs::symlink(&run, &link).unwrap();
            assert!(Staging::reading(&link, true, &[&run.join("response.npy")]).is_err());
            assert!(Staging::reading(&run, true, &[&link.join("response.npy")]).is_err());
        }
        assert_eq!(
            fs::read_to_string(run.join("response.npy")).unwrap(),
            "data"
        );
        // An output beside, or inside, the input is fine.
        let beside = tmp.path().join("s");
        drop(Staging::reading(&beside, false, &[&run]).unwrap());
        drop(Staging::reading(&run.join("s"), false, &[&run.join("response.npy")]).unwrap());
    }
}
