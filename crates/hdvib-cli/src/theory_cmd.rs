//! `hdvib theory`: the paper's line-spectrum theory of the vibration (Sec. 4.3, Eq. 33-43,
//! Fig. 10-11; docs/model.md §6) for the config's drive, as JSON, CSV tables and stem plots.

use std::path::Path;

use anyhow::{bail, Result};
use clap::{Args, ValueEnum};
use hdvib::lines::OneSidedLine;
use hdvib::theory::spectra::{Direction, TheoryOptions, TheorySpectra};
use hdvib::Model;
use hdvib_io::manifest::{Manifest, Provenance};
use hdvib_io::write::{write_csv_table, write_json};
use serde_json::json;

use crate::args::{ConfigArgs, OutArgs, QuietArgs};
use crate::plot::write_stem_plot;

/// Direction of the projection of the mesh force.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DirectionArg {
    /// sin(psi), cos(2 psi) - 1 and kwfy (the paper's Eq. 31-32; the accelerometer's axis).
    Y,
    /// cos(psi), -(cos(2 psi) + 1) and kwfx (same frequencies, other amplitudes).
    X,
}

impl From<DirectionArg> for Direction {
    fn from(d: DirectionArg) -> Self {
        match d {
            DirectionArg::Y => Direction::Y,
            DirectionArg::X => Direction::X,
        }
    }
}

/// Default upper frequency of the plots, Hz: above every line of the default (exp1) spectra
/// (F2 and F3 reach 12 fn = 600 Hz; Table 2 stops at order 10) and the rig's 1008 Hz resonance.
const DEFAULT_MAX_HZ: f64 = 1100.0;

/// Arguments of `hdvib theory`.
#[derive(Debug, Args)]
pub struct TheoryArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    #[command(flatten)]
    pub out: OutArgs,
    /// Direction of the projection: y (default; the paper's analysis and the accelerometer's
    /// axis) or x. With x the roller spectrum is kwfx and its files are kwfx.*.
    #[arg(long, value_enum, default_value = "y")]
    pub direction: DirectionArg,
    /// Highest frequency shown in the plots, Hz (default 1100: every line of the exp1 spectra).
    /// The JSON and CSV files always hold every line.
    #[arg(long, value_name = "HZ", default_value_t = DEFAULT_MAX_HZ)]
    pub max_hz: f64,
    /// Also plot Xe, F1, F2, F3 around the carriers of this even order n of fn, from
    /// n fn - (n + 12) fc to n fn + 9 fc (C+ with F2's furthest sidebands to C0's), as
    /// NAME_nN.png/svg (e.g. f1_n4.png): the sidebands of the three carriers, like the paper's Fig. 17
    /// (default 4: 200, 198.5, 197.5 Hz for exp1; 0 = no zoomed plots).
    #[arg(long, value_name = "N", default_value_t = 4)]
    pub zoom_order: u32,
    #[command(flatten)]
    pub quiet: QuietArgs,
}

/// What the plots of `hdvib theory` show.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlotRange {
    /// Highest frequency shown, Hz.
    pub max_hz: f64,
    /// The even order whose carriers get zoomed plots (0: none).
    pub zoom_order: u32,
}

/// The spectra plotted, with the paper's panel and whether the amplitude axis is logarithmic
/// (log where the lines span decades: the error orders halve, the sidebands fall by halves).
const PLOTS: [(&str, &str, bool); 7] = [
    ("kfc", "Fig. 10a", false),
    ("e", "Fig. 10b", true),
    ("xe", "Fig. 10c", true),
    ("f1", "Fig. 10d", true),
    ("kwf", "Fig. 11a", false),
    ("f2", "Fig. 11b", true),
    ("f3", "Fig. 11c", true),
];

fn write_lines_csv(path: &Path, lines: &[OneSidedLine]) -> Result<()> {
    Ok(write_csv_table(
        path,
        &[
            "hz",
            "amplitude",
            "phase_rad",
            "input_order",
            "output_order",
            "family",
            "n",
            "k",
        ],
        lines.iter().map(|l| {
            [
                format!("{}", l.hz),
                format!("{:e}", l.amplitude),
                format!("{}", l.phase_rad),
                l.origin.input_order.to_string(),
                l.origin.output_order.to_string(),
                l.label.family.name().to_string(),
                l.label.n.to_string(),
                l.label.k.to_string(),
            ]
        }),
    )?)
}

/// Runs `hdvib theory`.
pub fn run(args: &TheoryArgs) -> Result<()> {
    if !(args.max_hz.is_finite() && args.max_hz > 0.0) {
        bail!("--max-hz {}: must be a frequency > 0 Hz", args.max_hz);
    }
    if !args.zoom_order.is_multiple_of(2) {
        bail!(
            "--zoom-order {}: the carriers sit at even orders of fn; give an even order, or 0 for no zoomed plots",
            args.zoom_order
        );
    }
    // Nothing is printed on success, with or without --quiet.
    let _ = args.quiet;
    let model = args.config.model()?;
    let options = TheoryOptions {
        direction: args.direction.into(),
        ..TheoryOptions::default()
    };
    let theory = model.theory(&options)?;
    let staging = args.out.staging(&args.config.inputs())?;
    let range = PlotRange {
        max_hz: args.max_hz,
        zoom_order: args.zoom_order,
    };
    write_dir(
        staging.dir(),
        &model,
        &args.config.provenance(),
        &theory,
        range,
    )?;
    crate::interrupt::commit(staging)
}

/// Writes what `hdvib theory` writes into the existing directory `dir`; returns the names of the
/// stem plots written (PNG and SVG), in the order of the paper's panels.
pub fn write_dir(
    dir: &Path,
    model: &Model,
    provenance: &Provenance,
    theory: &TheorySpectra,
    range: PlotRange,
) -> Result<Vec<String>> {
    let named = theory.named();
    let mut files = vec![
        json!({"name": "theory.json", "holds": "every spectrum's one-sided lines (hz, amplitude, phase_rad, input_order, output_order, family, n, k), with fn, fc, alpha_fc, the direction and each spectrum's unit and meaning"}),
    ];

    let one_sided: Vec<_> = named.iter().map(|n| (n, n.spectrum.one_sided())).collect();
    write_json(&dir.join("theory.json"), &hdvib_io::report::theory(theory))?;

    for (n, lines) in &one_sided {
        let file = format!("{}.csv", n.name);
        write_lines_csv(&dir.join(&file), lines)?;
        files.push(json!({"name": file, "holds": format!("{} [{}]: one-sided lines, columns hz, amplitude, phase_rad, input_order, output_order, family, n, k", n.meaning, n.unit)}));
    }

    let mut skipped = Vec::new();
    let mut svgs = Vec::new();
    for (key, panel, log_y) in PLOTS {
        let Some((n, lines)) = one_sided
            .iter()
            .find(|(n, _)| n.name == key || (key == "kwf" && n.name.starts_with("kwf")))
        else {
            continue;
        };
        let points: Vec<(f64, f64)> = lines
            .iter()
            .filter(|l| l.hz <= range.max_hz)
            .map(|l| (l.hz, l.amplitude))
            .collect();
        if points.is_empty() {
            skipped.push(n.name.to_string());
            continue;
        }
        let short = n.meaning.split(" (").next().unwrap_or(n.meaning);
        let title = if matches!(key, "kfc" | "e") {
            format!("{short} ({panel})")
        } else {
            format!("{short} ({panel}; {} direction)", theory.direction.name())
        };
        let y_label = format!(
            "amplitude [{}]{}",
            n.unit,
            if log_y { ", log scale" } else { "" }
        );
        write_stem_plot(
            &title,
            "frequency [Hz]",
            &y_label,
            &points,
            log_y,
            &dir.join(format!("{}.png", n.name)),
            &dir.join(format!("{}.svg", n.name)),
        )?;
        files.push(json!({"name": format!("{}.png", n.name), "holds": format!(
            "stem plot of {} up to {} Hz, {} amplitude ({panel})", n.name, range.max_hz, if log_y { "log" } else { "linear" })}));
        files.push(json!({"name": format!("{}.svg", n.name), "holds": "the same as SVG"}));
        svgs.push(format!("{}.svg", n.name));
        if range.zoom_order > 0 && matches!(key, "xe" | "f1" | "f2" | "f3") {
            let order = f64::from(range.zoom_order);
            let (fin, fout) = (theory.input_hz, theory.output_hz);
            let (lo, hi) = (
                order * fin - (order + 12.0) * fout,
                order * fin + 9.0 * fout,
            );
            let band: Vec<(f64, f64)> = lines
                .iter()
                .filter(|l| (lo..=hi).contains(&l.hz))
                .map(|l| (l.hz, l.amplitude))
                .collect();
            let stem = format!("{}_n{}", n.name, range.zoom_order);
            if band.is_empty() {
                skipped.push(stem);
                continue;
            }
            write_stem_plot(
                &format!(
                    "{short} around n = {} ({} direction)",
                    range.zoom_order,
                    theory.direction.name()
                ),
                "frequency [Hz]",
                &y_label,
                &band,
                log_y,
                &dir.join(format!("{stem}.png")),
                &dir.join(format!("{stem}.svg")),
            )?;
            files.push(json!({"name": format!("{stem}.png"), "holds": format!(
                "stem plot of {} from {lo:.3} to {hi:.3} Hz: the carriers of n = {} with their sidebands", n.name, range.zoom_order)}));
            files.push(json!({"name": format!("{stem}.svg"), "holds": "the same as SVG"}));
            svgs.push(format!("{stem}.svg"));
        }
    }
    files.push(json!({"name": "run.json", "holds": "this manifest"}));
    write_json(
        &dir.join("run.json"),
        &Manifest::new("theory")
            .model(provenance, model)
            .extend(json!({
                "direction": theory.direction.name(),
                "max_hz": range.max_hz,
                "plots_skipped": skipped,
                "files": files,
            }))
            .into_value(),
    )?;
    Ok(svgs)
}
