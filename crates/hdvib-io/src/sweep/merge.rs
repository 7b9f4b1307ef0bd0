//! `hdvib sweep merge`: the indexes of a sweep's shards, run into separate directories, joined
//! into one.

use std::path::{Path, PathBuf};

use serde_json::{json, Value};

use super::index::{read_definition, same_sweep, write_cases_csv};
use super::{case_dir, open, Row, Status};
use crate::write::write_json;
use crate::{Error, Result};

/// What a merge found.
#[derive(Debug, Clone, PartialEq)]
pub struct Merged {
    /// Every case's row, in case order (pending where no directory holds it).
    pub rows: Vec<Row>,
    /// The directory holding each case, in case order (`None` for a pending case).
    pub dirs: Vec<Option<PathBuf>>,
}

/// `to` relative to `from` where one is inside the other's parent chain, else `to` itself.
fn relative(from: &Path, to: &Path) -> String {
    let (Ok(f), Ok(t)) = (from.canonicalize(), to.canonicalize()) else {
        return to.display().to_string();
    };
    let common = f
        .components()
        .zip(t.components())
        .take_while(|(a, b)| a == b)
        .count();
    let ups = f.components().count() - common;
    let mut p = PathBuf::new();
    for _ in 0..ups {
        p.push("..");
    }
    for c in t.components().skip(common) {
        p.push(c);
    }
    p.display().to_string()
}

/// Merges the sweep directories `dirs` (shards of one sweep, or a sweep and its resumption
/// elsewhere) into `out`: `out/sweep.json` (the definition, with each case's directory relative
/// to `out`), `out/cases.csv` (every case, as one uninterrupted sweep writes it) and
/// `out/run.json`. Every directory must hold the same sweep; a case finished in two of them is
/// an error, one finished in none is pending. `out` must be new, empty or an earlier merge's.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Merged> {
    let first = dirs
        .first()
        .ok_or_else(|| Error::Read("sweep merge: name the sweep directories to merge".into()))?;
    let sweep = open(first)?;
    let def = read_definition(first)?;
    for d in &dirs[1..] {
        let other = read_definition(d)?;
        if !same_sweep(&def, &other) {
            return Err(Error::Read(format!(
                "{} and {} hold different sweeps (another spec, config or case list); merge the \
                 shards of one sweep",
                first.display(),
                d.display()
            )));
        }
    }
    let canonical = |p: &Path| p.canonicalize().ok();
    if let Some(o) = canonical(out) {
        if dirs.iter().any(|d| canonical(d).as_ref() == Some(&o)) {
            return Err(Error::Write(format!(
                "--out {}: is one of the directories merged; name a new one",
                out.display()
            )));
        }
        let earlier_merge = std::fs::read_to_string(out.join("run.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<Value>(&t).ok())
            .is_some_and(|v| v.get("command") == Some(&json!("sweep merge")));
        let empty = std::fs::read_dir(out).is_ok_and(|mut d| d.next().is_none());
        if !empty && !earlier_merge {
            return Err(Error::Write(format!(
                "--out {}: is not empty and not an earlier merge's; name a new directory",
                out.display()
            )));
        }
    }
    let mut rows = Vec::with_capacity(sweep.cases.len());
    let mut held = Vec::with_capacity(sweep.cases.len());
    for i in 0..sweep.cases.len() {
        let mut found: Option<(Row, PathBuf)> = None;
        for d in dirs {
            let cd = case_dir(d, &sweep, i);
            if let Some(row) = Row::read(&sweep, i, &cd) {
                if let Some((_, before)) = &found {
                    return Err(Error::Read(format!(
                        "case {} is in both {} and {}: merge each case's directory once",
                        sweep.cases[i].name,
                        before.display(),
                        cd.display()
                    )));
                }
                found = Some((row, cd));
            }
        }
        match found {
            Some((row, cd)) => {
                rows.push(row);
                held.push(Some(cd));
            }
            None => {
                rows.push(Row::pending(&sweep, i));
                held.push(None);
            }
        }
    }
    std::fs::create_dir_all(out)
        .map_err(|e| Error::Write(format!("cannot create {}: {e}", out.display())))?;
    let mut merged_def = def.clone();
    if let Some(cases) = merged_def.get_mut("cases").and_then(Value::as_array_mut) {
        for (c, d) in cases.iter_mut().zip(&held) {
            c["dir"] = json!(d.as_ref().map(|d| relative(out, d)));
        }
    }
    write_json(&out.join("sweep.json"), &merged_def)?;
    let refs: Vec<&Row> = rows.iter().collect();
    write_cases_csv(&out.join("cases.csv"), &sweep, &refs)?;
    let count = |s: Status| super::count(&rows, s);
    let manifest = crate::manifest::Manifest::new("sweep merge").extend(json!({
        "merged": dirs.iter().map(|d| d.display().to_string()).collect::<Vec<_>>(),
        "cases": rows.len(),
        "ok": count(Status::Ok),
        "error": count(Status::Error),
        "pending": count(Status::Pending),
        "files": [
            crate::manifest::file("sweep.json", "the sweep's definition, each case with `dir`: its run directory relative to this one (null if no merged directory holds it)"),
            crate::manifest::file("cases.csv", "one row per case, as an uninterrupted sweep writes it"),
            crate::manifest::file("run.json", "this manifest"),
        ],
    }));
    write_json(&out.join("run.json"), &manifest.into_value())?;
    Ok(Merged { rows, dirs: held })
}
