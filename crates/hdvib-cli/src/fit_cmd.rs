//! `hdvib fit`: calibrate the model's parameters to records (the library's `hdvib::fit`, the
//! records read by `hdvib_io::fit`; docs/calibration.md).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{bail, Context, Result};
use clap::Args;
use hdvib::fit::problem::LineKind;
use hdvib::fit::result::StartResult;
use hdvib::fit::spec::Base;
use hdvib::fit::{FitEvent, FitOptions, FitProblem, FitResult};
use hdvib::Config;
use hdvib_io::fit::FitInputs;
use hdvib_io::manifest::{file, Manifest, Provenance};
use hdvib_io::staging::Staging;
use hdvib_io::write::write_json;
use serde_json::{json, Value};

use crate::plot::{
    write_matrix_map, write_panels, MatrixMap, Panel, Panels, PointSet, Shape, MAX_PANELS,
};
use crate::progress::DelayedBar;

/// Arguments of `hdvib fit`.
#[derive(Debug, Args)]
pub struct FitArgs {
    /// The fit spec (TOML): base, [[records]], [params], [objective]; the example above, every
    /// key in docs/calibration.md.
    #[arg(value_name = "SPEC")]
    pub spec: PathBuf,
    /// Output directory: fitted.toml, fit.json, run.json and the plots (created; must be empty
    /// or absent unless --force or --resume; written atomically).
    #[arg(long, value_name = "DIR", required_unless_present = "check")]
    pub out: Option<PathBuf>,
    /// Continue the fit in DIR (its fit.json, of the same spec): the starts it completed are
    /// kept, an interrupted one goes on from its best point, the others run; DIR is replaced.
    #[arg(long, conflicts_with = "force")]
    pub resume: bool,
    /// Only read the spec and the records and check them (every validation of a fit), print
    /// what would be fitted and exit: 0 if the fit can run, 2 (with the error) if not. Writes
    /// nothing.
    #[arg(long)]
    pub check: bool,
    /// Replace an existing output of hdvib in DIR (a directory whose run.json lists everything
    /// in it as hdvib's).
    #[arg(long)]
    pub force: bool,
    /// Print fit.json instead of the table.
    #[arg(long, conflicts_with = "quiet")]
    pub json: bool,
    /// Show no progress bar and print nothing on success.
    #[arg(long, short)]
    pub quiet: bool,
}

/// An error of `hdvib fit --check`: the command exits with 2.
#[derive(Debug)]
pub struct CheckFailed(pub String);

impl std::fmt::Display for CheckFailed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for CheckFailed {}

/// The exit code of `hdvib fit --check` for input that cannot be fitted.
pub const CHECK_FAILED: u8 = 2;

/// The spec and its records read, and the problem built: every validation of a fit.
fn problem(spec: &Path) -> Result<(FitProblem, FitInputs)> {
    Ok(hdvib_io::fit::problem(spec)?)
}

/// Runs `hdvib fit`.
pub fn run(args: &FitArgs) -> Result<()> {
    if args.check {
        let (problem, _) =
            problem(&args.spec).map_err(|e| anyhow::Error::new(CheckFailed(format!("{e:#}"))))?;
        return crate::output::print(&format!("{}\n", check_line(&args.spec, &problem)));
    }
    let Some(out) = &args.out else {
        bail!("hdvib fit SPEC --out DIR: name the output directory (or --check)");
    };
    let (problem, inputs) = problem(&args.spec)?;
    let previous = if args.resume {
        previous_starts(out, &args.spec, &inputs.text)?
    } else {
        Vec::new()
    };
    let dir = args.spec.parent().unwrap_or(Path::new(""));
    let mut read: Vec<PathBuf> = vec![args.spec.clone()];
    read.extend(inputs.spec.records.iter().map(|r| dir.join(&r.path)));
    if let Base::File(f) = &inputs.spec.base {
        read.push(dir.join(f));
    }
    let read: Vec<&Path> = read.iter().map(PathBuf::as_path).collect();
    let staging = Staging::reading(out, args.force || args.resume, &read)?;
    if !args.quiet {
        for note in &inputs.notes {
            eprintln!("note: {}: {note}", args.spec.display());
        }
    }
    let result = search(&problem, &previous, args.quiet)?;
    let document = fit_document(&args.spec, &inputs.text, &result)?;
    write_outputs(&staging, args, &problem, &inputs, &result, &document)?;
    // Committed even after an interrupt: the best point so far is the output.
    staging.commit()?;
    if result.interrupted || crate::interrupt::received().is_some() || args.quiet {
        return Ok(());
    }
    if args.json {
        crate::output::print(&format!("{}\n", serde_json::to_string_pretty(&document)?))
    } else {
        crate::output::print(&table(&result, out))
    }
}

/// The one line `--check` prints: the records, the parameters and each record's lines.
fn check_line(spec: &Path, problem: &FitProblem) -> String {
    let keys: Vec<&str> = problem.params.iter().map(|p| p.spec.key.as_str()).collect();
    let records: Vec<String> = problem
        .records
        .iter()
        .map(|r| {
            let values = r.lines.iter().filter(|l| l.kind == LineKind::Value).count();
            format!(
                "records[{}] {} rpm: {values}/{}/{}",
                r.index,
                r.rpm,
                r.lines.len() - values,
                r.unresolved.len()
            )
        })
        .collect();
    format!(
        "{}: fits {} parameters ({}) to {} records, {} starts; lines (values/bounds/unresolved): {}",
        spec.display(),
        keys.len(),
        keys.join(", "),
        problem.records.len(),
        problem.spec.starts,
        records.join(", ")
    )
}

/// The starts of the fit in `out` (its fit.json), which must be of the spec `text`.
fn previous_starts(out: &Path, spec: &Path, text: &str) -> Result<Vec<StartResult>> {
    let path = out.join("fit.json");
    let doc: Value = std::fs::read_to_string(&path)
        .map_err(anyhow::Error::from)
        .and_then(|t| Ok(serde_json::from_str(&t)?))
        .with_context(|| format!("--resume: cannot read {}", path.display()))?;
    if doc.get("spec").and_then(Value::as_str) != Some(text) {
        bail!(
            "--resume: {} is the fit of another spec ({}), not of {}: resume with that spec, or \
             fit anew with --force",
            path.display(),
            doc.get("spec_file").and_then(Value::as_str).unwrap_or("?"),
            spec.display()
        );
    }
    let starts = doc.get("starts").and_then(Value::as_array);
    let starts = starts.with_context(|| format!("--resume: {} has no starts", path.display()))?;
    starts
        .iter()
        .map(|s| {
            // A start never begun has an infinite cost, which JSON writes as null.
            let mut s = s.clone();
            let cost = s.get("cost").and_then(Value::as_f64);
            s["cost"] = json!(0.0);
            let mut start: StartResult = serde_json::from_value(s)
                .with_context(|| format!("--resume: {}: starts", path.display()))?;
            start.cost = cost.unwrap_or(f64::INFINITY);
            Ok(start)
        })
        .collect()
}

/// The fit, with its progress on standard error and the interrupt as its stop.
fn search(problem: &FitProblem, previous: &[StartResult], quiet: bool) -> Result<FitResult> {
    let bar = Mutex::new(DelayedBar::with_message("fitting", quiet));
    let (starts, most) = (problem.spec.starts, problem.spec.max_evaluations.max(1));
    let observe = |e: FitEvent| {
        let Ok(mut b) = bar.lock() else { return };
        match e {
            FitEvent::Start { index, of } => {
                b.message(format!("start {}/{of}", index + 1));
                b.update((index * most) as u64, (starts * most) as u64);
            }
            FitEvent::Evaluation {
                start,
                evaluation,
                best_cost,
                ..
            } => {
                b.message(format!(
                    "start {}/{starts}: {evaluation} evaluations, best cost {best_cost:.4e}",
                    start + 1
                ));
                let done = start * most + evaluation.min(most);
                b.update(done as u64, (starts * most) as u64);
            }
            FitEvent::Statistics => b.message("the statistics at the optimum".into()),
        }
    };
    let stop = || crate::interrupt::received().is_some();
    let result = problem.fit(&FitOptions::default(), previous, &observe, &stop);
    if let Ok(b) = bar.lock() {
        b.finish();
    }
    Ok(result?)
}

/// fit.json: the spec's file name and text, then the result.
fn fit_document(spec: &Path, text: &str, result: &FitResult) -> Result<Value> {
    let mut doc = json!({"spec_file": spec.display().to_string(), "spec": text});
    if let (Value::Object(d), Value::Object(r)) = (&mut doc, serde_json::to_value(result)?) {
        d.extend(r);
    }
    Ok(doc)
}

/// The base config of the fit (preset, config file, the spec's `set`).
fn base_config(problem: &FitProblem) -> Result<Config> {
    Ok(problem.base_table.clone().try_into()?)
}

fn write_outputs(
    staging: &Staging,
    args: &FitArgs,
    problem: &FitProblem,
    inputs: &FitInputs,
    result: &FitResult,
    document: &Value,
) -> Result<()> {
    let dir = staging.dir();
    let values: Vec<f64> = result.params.iter().map(|p| p.value).collect();
    let fitted = problem
        .fitted_config(&values)
        .map_err(|e| anyhow::anyhow!("the fitted config: {e}"))?;
    let spec_name = args.spec.display();
    let (preset, config_file) = match &inputs.spec.base {
        Base::Preset(p) => (p.name().to_string(), None),
        Base::File(f) => ("exp1".to_string(), Some(f.clone())),
    };
    let keys: Vec<&str> = result.params.iter().map(|p| p.key.as_str()).collect();
    let header = format!(
        "hdvib {} fit of {spec_name}{}: the base model ({}{})\nwith the fitted values of {}.\n\n\
         Run it with `hdvib simulate --config fitted.toml`. Units are SI. 'Default' is the exp1 \
         value.",
        hdvib::VERSION,
        if result.interrupted {
            " (interrupted: the best point so far)"
        } else {
            ""
        },
        config_file.as_deref().unwrap_or(&preset),
        if inputs.spec.set.is_empty() {
            ""
        } else {
            " with the spec's set"
        },
        keys.join(", "),
    );
    std::fs::write(
        dir.join("fitted.toml"),
        hdvib::config::render_commented(&fitted, &header),
    )
    .context("cannot write fitted.toml")?;
    write_json(&dir.join("fit.json"), document)?;
    let mut files = vec![
        file("fitted.toml", "the base config with the fitted values, complete and commented: hdvib simulate --config takes it"),
        file("fit.json", "the fit: spec_file and spec (its text), params (value, std_error, interval_95, verdict, reason), correlation, singular values, records (each line's measured, start and fitted level), starts, history, interrupted (docs/calibration.md)"),
    ];
    files.extend(write_plots(dir, &spec_name.to_string(), result)?);
    files.push(file("run.json", "this manifest"));
    let provenance = Provenance {
        preset,
        config_file,
        overrides: inputs
            .spec
            .set
            .iter()
            .map(|(k, v)| hdvib::sweep::override_string(k, v))
            .collect(),
    };
    let manifest = Manifest::new("fit")
        .config(&provenance, &base_config(problem)?)
        .extend(json!({
            "spec": args.spec.display().to_string(),
            "records": inputs.spec.records.iter().map(|r| &r.path).collect::<Vec<_>>(),
            "resumed": args.resume,
            "interrupted": result.interrupted,
            "cost": result.cost,
            "evaluations": result.evaluations,
            "files": files,
        }));
    write_json(&dir.join("run.json"), &manifest.into_value())?;
    Ok(())
}

/// fit_lines, fit_residuals and fit_correlation (PNG and SVG); their manifest entries.
fn write_plots(dir: &Path, spec: &str, result: &FitResult) -> Result<Vec<Value>> {
    let set = |name: &str, points: Vec<(f64, f64)>, shape, group| PointSet {
        name: name.to_string(),
        points,
        shape,
        group,
    };
    let more = if result.records.len() > MAX_PANELS {
        format!(
            " (the first {MAX_PANELS} of {} records)",
            result.records.len()
        )
    } else {
        String::new()
    };
    let mut levels = Vec::new();
    let mut residuals = Vec::new();
    for r in &result.records {
        let title = format!(
            "records[{}] {} ({}, {:.0} rpm)",
            r.index, r.path, r.channel, r.rpm
        );
        let of = |kind: LineKind, f: fn(&hdvib::fit::result::LineResult) -> f64| {
            r.lines
                .iter()
                .filter(|l| l.kind == kind)
                .map(|l| (l.hz, f(l)))
                .collect::<Vec<_>>()
        };
        let band = |f: fn(&hdvib::fit::result::BandResult) -> f64| {
            r.bands
                .iter()
                .map(|b| (0.5 * (b.low_hz + b.high_hz), f(b)))
                .collect::<Vec<_>>()
        };
        let all = |f: fn(&hdvib::fit::result::LineResult) -> f64| {
            r.lines.iter().map(|l| (l.hz, f(l))).collect::<Vec<_>>()
        };
        let mut sets = vec![
            set(
                "measured",
                of(LineKind::Value, |l| l.measured_db),
                Shape::Dot,
                None,
            ),
            set(
                "bound (below the noise)",
                of(LineKind::UpperBound, |l| l.target_db),
                Shape::Triangle,
                Some(2),
            ),
            set("start", all(|l| l.start_db), Shape::Cross, Some(6)),
            set("fitted", all(|l| l.fitted_db), Shape::Ring, Some(0)),
        ];
        if !r.bands.is_empty() {
            sets.push(set(
                "band measured",
                band(|b| b.measured_db),
                Shape::Square,
                None,
            ));
            sets.push(set(
                "band fitted",
                band(|b| b.fitted_db),
                Shape::Square,
                Some(0),
            ));
        }
        levels.push(Panel {
            title: title.clone(),
            sets,
        });
        let mut sets = vec![
            set(
                "line",
                of(LineKind::Value, |l| l.residual),
                Shape::Dot,
                None,
            ),
            set(
                "bound",
                of(LineKind::UpperBound, |l| l.residual),
                Shape::Triangle,
                Some(2),
            ),
        ];
        if !r.bands.is_empty() {
            sets.push(set("band", band(|b| b.residual), Shape::Square, Some(0)));
        }
        residuals.push(Panel { title, sets });
    }
    let png = |n: &str| dir.join(format!("{n}.png"));
    let svg = |n: &str| dir.join(format!("{n}.svg"));
    let title = format!("{spec}: line levels, measured, at the start and fitted{more}");
    let figure = Panels {
        title: &title,
        x_label: "frequency [Hz]",
        y_label: "level [dB re 1 unit]",
        panels: &levels,
        zero_line: false,
    };
    write_panels(&figure, &png("fit_lines"), &svg("fit_lines"))?;
    let title = format!("{spec}: weighted residuals (fitted − target)/σ{more}");
    let figure = Panels {
        title: &title,
        x_label: "frequency [Hz]",
        y_label: "residual [σ]",
        panels: &residuals,
        zero_line: true,
    };
    write_panels(&figure, &png("fit_residuals"), &svg("fit_residuals"))?;
    let names: Vec<String> = result.params.iter().map(|p| p.key.clone()).collect();
    let title = format!("{spec}: correlation of the fitted parameters");
    let map = MatrixMap {
        title: &title,
        value_label: "correlation",
        names: &names,
        values: &result.correlation,
        range: (-1.0, 1.0),
    };
    write_matrix_map(&map, &png("fit_correlation"), &svg("fit_correlation"))?;
    Ok(vec![
        file("fit_lines.png", "per record, each line's level in dB against Hz: measured (dots), upper bounds of lines below the noise (triangles), the model at the start (crosses) and fitted (rings)"),
        file("fit_lines.svg", "the same as SVG"),
        file("fit_residuals.png", "per record, each line's weighted residual (fitted − target)/σ against Hz; a bound's only where the model exceeds it"),
        file("fit_residuals.svg", "the same as SVG"),
        file("fit_correlation.png", "the correlation matrix of the fitted parameters (grey, null: a parameter the records do not bound)"),
        file("fit_correlation.svg", "the same as SVG"),
    ])
}

/// The table printed on success: each parameter's value, standard error and verdict.
fn table(result: &FitResult, out: &Path) -> String {
    let width = result
        .params
        .iter()
        .map(|p| p.key.len())
        .max()
        .unwrap_or(0)
        .max(9);
    let mut t = String::new();
    let _ = writeln!(
        t,
        "{:width$}  {:>12}  {:>24}  verdict",
        "parameter", "value", "± std error (relative)"
    );
    for p in &result.params {
        let error = match (p.std_error, p.relative_std_error) {
            (Some(e), Some(r)) => format!("± {e:.3e} ({:.2} %)", 100.0 * r),
            _ => "(unbounded)".to_string(),
        };
        let _ = writeln!(
            t,
            "{:width$}  {:>12.5e}  {:>24}  {}",
            p.key,
            p.value,
            error,
            p.verdict.name()
        );
    }
    let _ = writeln!(
        t,
        "cost {:.4e} over {} residuals ({} degrees of freedom), the best of {} starts; written to {} \
         (fitted.toml, fit.json, fit_*.png)",
        result.cost,
        result.residuals,
        result.degrees_of_freedom,
        result.starts.len(),
        out.display()
    );
    t
}
