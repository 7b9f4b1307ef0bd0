//! A sweep's records: one `case.json` per case (in its directory), the index `cases.csv`, and
//! the definition `sweep.json`.

use std::fs;
use std::path::Path;

use hdvib::error::number;
use hdvib::sweep::{summary, Sweep};
use serde_json::{json, Map, Value};

use crate::{write_error, Error, Result};

/// What became of a case.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Simulated; its directory is a normal run directory.
    Ok,
    /// Failed (an invalid value, a failed integration, a file that could not be written): the
    /// error is recorded and the sweep goes on.
    Error,
    /// Not run yet (an interrupted sweep, another shard's case).
    Pending,
}

impl Status {
    /// `ok`, `error` or `pending`.
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Error => "error",
            Status::Pending => "pending",
        }
    }
}

/// One row of `cases.csv`: a case and what became of it.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The case's name (its index, zero-padded), e.g. `0007`.
    pub case: String,
    /// Its position in the case list.
    pub index: usize,
    /// What became of it.
    pub status: Status,
    /// The error of a failed case (one line), else empty.
    pub error: String,
    /// Wall time of the case, s (0 for a pending one).
    pub wall_s: f64,
    /// The summary, in the order of [`summary::columns`] (empty unless `ok`).
    pub summary: Vec<f64>,
}

impl Row {
    /// The row of a case not run yet.
    pub fn pending(sweep: &Sweep, index: usize) -> Row {
        Row {
            case: sweep.cases[index].name.clone(),
            index,
            status: Status::Pending,
            error: String::new(),
            wall_s: 0.0,
            summary: Vec::new(),
        }
    }

    /// The row as `case.json` holds it.
    pub fn to_json(&self, sweep: &Sweep) -> Value {
        let case = &sweep.cases[self.index];
        let mut values = Map::new();
        for (k, v) in &case.values {
            values.insert(k.clone(), json!(v));
        }
        let mut s = Map::new();
        for (name, v) in summary::columns(&sweep.channels).iter().zip(&self.summary) {
            s.insert(name.clone(), json!(v));
        }
        json!({
            "case": self.case,
            "index": self.index,
            "values": values,
            "overrides": sweep.overrides(case),
            "status": self.status.name(),
            "error": self.error,
            "wall_s": self.wall_s,
            "summary": s,
        })
    }

    /// Reads the row of case `index` from `case_dir/case.json`; `None` if absent or not that
    /// case's (a record from another sweep is never taken for this one's).
    pub fn read(sweep: &Sweep, index: usize, case_dir: &Path) -> Option<Row> {
        let text = fs::read_to_string(case_dir.join("case.json")).ok()?;
        let v: Value = serde_json::from_str(&text).ok()?;
        let case = &sweep.cases[index];
        if v.get("case")?.as_str()? != case.name
            || v.get("overrides")? != &json!(sweep.overrides(case))
        {
            return None;
        }
        let status = match v.get("status")?.as_str()? {
            "ok" => Status::Ok,
            "error" => Status::Error,
            _ => return None,
        };
        let columns = summary::columns(&sweep.channels);
        let summary = if status == Status::Ok {
            let s = v.get("summary")?;
            columns
                .iter()
                // NaN is written as null.
                .map(|c| s.get(c).map(|x| x.as_f64().unwrap_or(f64::NAN)))
                .collect::<Option<Vec<f64>>>()?
        } else {
            Vec::new()
        };
        Some(Row {
            case: case.name.clone(),
            index,
            status,
            error: v.get("error")?.as_str()?.to_string(),
            wall_s: v.get("wall_s")?.as_f64()?,
            summary,
        })
    }
}

/// The rows of `rows` with `status`.
pub fn count(rows: &[Row], status: Status) -> usize {
    rows.iter().filter(|r| r.status == status).count()
}

/// A config value as a CSV cell: numbers in short form, strings as they are, anything else in
/// TOML syntax.
fn cell(value: &toml::Value) -> String {
    match value {
        toml::Value::Float(x) => number(*x),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// Whether the sweep varies or sets `faults`: then `cases.csv` labels each case with its fault
/// and severity (`hdvib::faults::label`).
fn labelled(sweep: &Sweep) -> bool {
    sweep.varied_keys().iter().any(|k| k == "faults")
        || sweep.spec.set.iter().any(|(k, _)| k == "faults")
}

/// The header of `cases.csv`: `case`, the varied keys, the labels `fault` and `severity` when
/// the sweep varies or sets `faults`, `status`, `error`, `wall_s`, then the summary columns.
pub fn header(sweep: &Sweep) -> Vec<String> {
    let mut h = vec!["case".to_string()];
    h.extend(sweep.varied_keys());
    if labelled(sweep) {
        h.extend(["fault", "severity"].map(String::from));
    }
    h.extend(["status", "error", "wall_s"].map(String::from));
    h.extend(summary::columns(&sweep.channels));
    h
}

/// Writes `rows` as `path` (a CSV with [`header`]), atomically: into a temporary file beside
/// it, then renamed, so a reader never sees half an index.
pub fn write_cases_csv(path: &Path, sweep: &Sweep, rows: &[&Row]) -> Result<()> {
    let tmp = path.with_file_name(format!(
        ".{}.tmp-{}",
        path.file_name()
            .map_or("cases.csv".into(), |n| n.to_string_lossy()),
        std::process::id()
    ));
    {
        let mut w = csv::Writer::from_path(&tmp).map_err(|e| write_error(&tmp, e))?;
        w.write_record(header(sweep))
            .map_err(|e| write_error(&tmp, e))?;
        for row in rows {
            let case = &sweep.cases[row.index];
            let mut record = vec![row.case.clone()];
            record.extend(case.values.iter().map(|(_, v)| cell(v)));
            if labelled(sweep) {
                match sweep.case_config(case) {
                    Ok(c) => {
                        let (name, severity) = hdvib::faults::label(&c.faults);
                        record.push(name);
                        record.push(number(severity));
                    }
                    Err(_) => record.extend([String::new(), String::new()]),
                }
            }
            record.push(row.status.name().to_string());
            record.push(row.error.clone());
            record.push(if row.status == Status::Pending {
                String::new()
            } else {
                format!("{:.3}", row.wall_s)
            });
            let columns = summary::columns(&sweep.channels).len();
            for j in 0..columns {
                record.push(match row.summary.get(j) {
                    Some(x) if x.is_finite() => number(*x),
                    _ => String::new(),
                });
            }
            w.write_record(&record).map_err(|e| write_error(&tmp, e))?;
        }
        w.flush().map_err(|e| write_error(&tmp, e))?;
    }
    fs::rename(&tmp, path).map_err(|e| {
        fs::remove_file(&tmp).ok();
        write_error(path, e)
    })
}

/// The definition of `sweep` as `sweep.json` holds it: the hdvib version, the spec (its text,
/// and as JSON), the config file's text, the channels, the summary columns and the case list.
/// Two sweeps with equal definitions have the same cases.
pub fn definition(sweep: &Sweep, spec_text: &str) -> Value {
    let cases: Vec<Value> = sweep
        .cases
        .iter()
        .map(|c| {
            let mut values = Map::new();
            for (k, v) in &c.values {
                values.insert(k.clone(), json!(v));
            }
            json!({"case": c.name, "values": values, "overrides": sweep.overrides(c)})
        })
        .collect();
    json!({
        "hdvib_version": hdvib::VERSION,
        "command": "sweep",
        "spec_file": sweep.spec.source_name,
        "spec_text": spec_text,
        "spec": sweep.spec.to_json(),
        "config": sweep.config_text.as_ref().map(|(name, text)| json!({"file": name, "text": text})),
        "channels": sweep.channels.iter().map(|c| c.name()).collect::<Vec<_>>(),
        "varied": sweep.varied_keys(),
        "summary_columns": summary::columns(&sweep.channels),
        "cases": cases,
    })
}

/// The part of a definition that decides the cases: everything but the version and the spec's
/// text and file name (a reformatted or moved spec is the same sweep).
pub fn same_sweep(a: &Value, b: &Value) -> bool {
    ["spec", "config", "channels", "cases"]
        .iter()
        .all(|k| a.get(k) == b.get(k))
}

/// Reads `dir/sweep.json`.
pub fn read_definition(dir: &Path) -> Result<Value> {
    let path = dir.join("sweep.json");
    let text = fs::read_to_string(&path)
        .map_err(|e| Error::Read(format!("cannot read {}: {e}", path.display())))?;
    let v: Value = serde_json::from_str(&text)
        .map_err(|e| Error::Read(format!("{}: not JSON: {e}", path.display())))?;
    if v.get("command").and_then(Value::as_str) != Some("sweep") || v.get("cases").is_none() {
        return Err(Error::Read(format!(
            "{}: not a sweep definition written by hdvib sweep",
            path.display()
        )));
    }
    Ok(v)
}
