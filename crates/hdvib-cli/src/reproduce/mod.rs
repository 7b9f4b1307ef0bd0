//! `hdvib reproduce`: the paper's simulations and experiments (Sec. 4.3-6, Table 5) next to
//! hdvib's, in one self-contained report.
//!
//! The library's [`hdvib::reproduce::reproduce`] runs and compares the experiments; this
//! command shows its progress, stops it at a signal, and writes what it found: `index.html`
//! (figures as SVG files beside it; it opens from disk with no network), the figures and tables
//! of each part, and `summary.json` (every number of the report, with the list of files).

mod html;

use anyhow::{anyhow, Context, Result};
use clap::Args;
use hdvib::reproduce::{
    reproduce, ExperimentFigures, ExperimentResult, Observer, ReproduceOptions, Reproduction,
    Summary, ORDERS,
};
use hdvib::{Channel, Dof, Preset, Quantity};
use hdvib_io::manifest::Provenance;
use hdvib_io::staging::Staging;
use hdvib_io::write::write_json;
use indicatif::ProgressBar;
use serde::Serialize;

use crate::analyze_cmd::{write_outputs, OutputChoice};
use crate::args::{OutArgs, QuietArgs};
use crate::modes_cmd::FrfChoice;
use crate::spectrum_cmd::{plot_both_scales, Decorations};
use crate::theory_cmd::PlotRange;

/// Arguments of `hdvib reproduce`.
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// The report's directory.
    #[command(flatten)]
    pub out: OutArgs,
    /// Shorter records (4 response periods instead of 10) and log-scale figures only.
    #[arg(long)]
    pub quick: bool,
    #[command(flatten)]
    pub quiet: QuietArgs,
}

/// The library's steps on the progress bar; a signal stops the run.
struct BarObserver<'a>(&'a ProgressBar);

impl Observer for BarObserver<'_> {
    fn step(&self, name: &str) {
        self.0.set_message(name.to_string());
    }

    fn advance(&self) {
        self.0.inc(1);
    }

    fn cancelled(&self) -> bool {
        crate::interrupt::received().is_some()
    }
}

/// `summary.json`: the library's summary, then the files of the report.
#[derive(Serialize)]
struct SummaryFile<'a> {
    #[serde(flatten)]
    summary: &'a Summary,
    /// Files of the report and what each holds.
    files: &'a [FileEntry],
}

/// A file of the report.
#[derive(Debug, Clone, Serialize)]
pub struct FileEntry {
    /// Path relative to the report directory.
    pub name: String,
    /// What it holds.
    pub holds: String,
}

/// Runs `hdvib reproduce`.
pub fn run(args: &ReproduceArgs) -> Result<()> {
    let start = std::time::Instant::now();
    let staging = args.out.staging(&[])?;
    // The library's steps, then writing the figures.
    let bar = crate::progress::steps(hdvib::reproduce::steps() + 1, args.quiet.quiet);
    let options = ReproduceOptions { quick: args.quick };
    // Stopped by a signal, it returns an error that `main` reports as the interruption.
    let r = reproduce(&options, &BarObserver(&bar))?;
    crate::interrupt::check()?;
    bar.set_message("figures");
    let both_scales = !args.quick;
    let theory_files = write_figures(&staging, &r, both_scales)?;
    bar.inc(1);

    let mut summary = r.summary;
    let files = report_files(&summary, &theory_files, both_scales);
    summary.wall_time_s = start.elapsed().as_secs_f64();
    write_json(
        &staging.path("summary.json"),
        &serde_json::to_value(SummaryFile {
            summary: &summary,
            files: &files,
        })?,
    )?;
    let page = html::render(&summary, &files, &theory_files, both_scales);
    std::fs::write(staging.path("index.html"), page)
        .with_context(|| format!("cannot write {}", staging.path("index.html").display()))?;
    write_json(
        &staging.path("run.json"),
        &hdvib_io::manifest::Manifest::new("reproduce")
            .set("mode", &summary.mode)
            .set("files", &files)
            .set("wall_time_s", summary.wall_time_s)
            .into_value(),
    )?;
    bar.finish_and_clear();
    crate::interrupt::commit(staging)
}

/// Writes the figures and tables of every part into `staging`: each experiment's (two at a
/// time), the theory's, the stiffnesses' and the modes'. Returns the theory's figure files.
fn write_figures(staging: &Staging, r: &Reproduction, both_scales: bool) -> Result<Vec<String>> {
    let parts: Vec<(&ExperimentResult, &ExperimentFigures)> =
        r.summary.experiments.iter().zip(&r.experiments).collect();
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .clamp(1, 2);
    let chunk = parts.len().div_ceil(workers).max(1);
    std::thread::scope(|scope| {
        let handles: Vec<_> = parts
            .chunks(chunk)
            .map(|part| {
                scope.spawn(move || {
                    part.iter().try_for_each(|(e, f)| {
                        crate::interrupt::check()?;
                        experiment_figures(staging, e, f, both_scales)
                            .with_context(|| format!("reproducing {}", e.preset))
                    })
                })
            })
            .collect();
        handles.into_iter().try_for_each(|h| {
            h.join()
                .map_err(|_| anyhow!("a figure thread failed"))
                .and_then(|r| r)
        })
    })?;

    let exp1 = &r.exp1;
    let provenance = Provenance::preset(Preset::Exp1.name());
    crate::interrupt::check()?;
    let theory_files = crate::theory_cmd::write_dir(
        &staging.subdir("theory")?,
        exp1,
        &provenance,
        &r.theory,
        PlotRange {
            max_hz: 1100.0,
            zoom_order: 4,
        },
    )?;
    crate::interrupt::check()?;
    crate::stiffness_cmd::write_dir(
        &staging.subdir("stiffness")?,
        exp1.config(),
        &provenance,
        &r.stiffness,
    )?;
    crate::interrupt::check()?;
    modal_figures(staging, r, &provenance)?;
    Ok(theory_files)
}

/// One experiment's figures into `<preset>/`: the spectrum with the carriers, zooms at n = 4,
/// 8, 10, up past the mesh, and the theory against the simulation around n = 4.
fn experiment_figures(
    staging: &Staging,
    e: &ExperimentResult,
    f: &ExperimentFigures,
    both_scales: bool,
) -> Result<()> {
    let name = &e.preset;
    let unit = Some(Channel::new(Dof::Yf, Quantity::Acceleration).unit());
    let sub = staging.subdir(name)?;
    let title = format!(
        "{name} simulated yf.acc: {} rpm, fn = {:.4} Hz, fc = {:.4} Hz",
        e.rpm, e.input_hz, e.output_hz
    );
    write_outputs(
        &sub,
        &title,
        unit,
        &f.analysis,
        OutputChoice {
            orders: ORDERS,
            both_scales,
            spectrum_csv: false,
        },
    )?;
    let mesh_marker = [crate::plot::Marker {
        hz: e.mesh_hz,
        label: "fm".to_string(),
        group: 5,
    }];
    plot_both_scales(
        &sub,
        "spectrum_wide",
        &title,
        unit,
        &f.analysis.spectrum,
        &Decorations {
            band: Some((0.0, 1.2 * e.mesh_hz)),
            markers: &mesh_marker,
            legend: &[(5, "meshing frequency nf fn")],
            log_only: true,
            x_label: None,
        },
    )?;
    if let Some(band) = &f.n4 {
        crate::plot::write_stem_comparison(
            &format!("{name}: simulated yf.acc lines around n = 4, with the theory's predictions"),
            "frequency [Hz]",
            "amplitude [m/s^2]",
            &band.simulated,
            &[
                ("F1 x FRF (first order)", &band.f1_frf),
                ("exact periodic solution", &band.exact),
            ],
            true,
            &sub.join("theory_vs_simulation_n4.png"),
            &sub.join("theory_vs_simulation_n4.svg"),
        )?;
    }
    Ok(())
}

/// The modal table and FRF of exp1 into `modes/` as `hdvib modes` writes them, and the FRF
/// against the rig's resonance (`frf_rig`).
fn modal_figures(staging: &Staging, r: &Reproduction, provenance: &Provenance) -> Result<()> {
    let m = &r.modal;
    crate::modes_cmd::write_dir(
        &staging.subdir("modes")?,
        &r.exp1,
        provenance,
        &m.linear,
        &m.modes,
        &FrfChoice {
            input: Dof::Yf,
            output: Channel::new(Dof::Yf, Quantity::Acceleration),
            max_hz: 35_000.0,
            points: 35_001,
        },
    )?;
    let modes = &r.summary.modes;
    let rig = modes.rig_resonance_hz;
    let mut markers: Vec<crate::plot::Marker> = modes
        .modes
        .iter()
        .filter(|m| m.natural_hz < 12_000.0)
        .map(|m| crate::plot::Marker {
            hz: m.natural_hz,
            label: format!("{:.0} Hz", m.natural_hz),
            group: 0,
        })
        .collect();
    markers.push(crate::plot::Marker {
        hz: rig,
        label: format!("rig {rig:.0} Hz"),
        group: 2,
    });
    crate::plot::write_spectrum_plot(
        &crate::plot::SpectrumPlot {
            title: "exp1 averaged model: yf acceleration per unit force at yf",
            x_label: "frequency [Hz]",
            y_label: "|H| [(m/s^2)/N]",
            frequencies: &m.frf_hz,
            amplitudes: &m.frf,
            log_y: true,
            band: None,
            markers: &markers,
            legend: &[
                (0, "modes of the model"),
                (2, "the rig's measured resonance (Fig. 22)"),
            ],
        },
        &staging.path("frf_rig.png"),
        &staging.path("frf_rig.svg"),
    )?;
    Ok(())
}

/// The files of the report.
fn report_files(s: &Summary, theory: &[String], both_scales: bool) -> Vec<FileEntry> {
    let f = |name: String, holds: &str| FileEntry {
        name,
        holds: holds.to_string(),
    };
    let mut files = vec![
        f(
            "index.html".into(),
            "the report (open in a browser; no network needed)",
        ),
        f("summary.json".into(), "every number of the report"),
        f("run.json".into(), "this run's manifest"),
        f(
            "frf_rig.png".into(),
            "the model's yf receptance against the rig's measured resonance (Fig. 22)",
        ),
        f("frf_rig.svg".into(), "the same as SVG"),
    ];
    for t in theory {
        files.push(f(
            format!("theory/{t}"),
            "a theory line spectrum (Fig. 10-11)",
        ));
    }
    files.push(f(
        "stiffness/".into(),
        "the contact stiffnesses (Fig. 12), as `hdvib stiffness` writes them",
    ));
    files.push(f(
        "modes/".into(),
        "the modal table and FRF (Fig. 22a), as `hdvib modes` writes them",
    ));
    for e in &s.experiments {
        files.push(f(
            format!("{}/", e.preset),
            if both_scales {
                "the simulated spectrum of yf.acc (spectrum.npy), its peaks (peaks.csv), plots in linear and log scale with zooms at n = 4, 8, 10, the theory against the simulation around n = 4 (PNG and SVG)"
            } else {
                "the simulated spectrum of yf.acc (spectrum.npy), its peaks (peaks.csv), log-scale plots with zooms at n = 4, 8, 10, the theory against the simulation around n = 4 (PNG and SVG)"
            },
        ));
    }
    files
}
