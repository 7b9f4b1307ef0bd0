//! `hdvib stiffness`: the contact models' equivalent stiffnesses (paper Sec. 3, docs/model.md
//! §2-§3).

use std::f64::consts::TAU;
use std::path::Path;

use anyhow::Result;
use clap::Args;
use hdvib::model::{stiffness_report, StiffnessReport};
use hdvib::Config;
use hdvib_io::manifest::{file, Manifest, Provenance};
use hdvib_io::write::{write_csv_table, write_json};

use crate::args::{ConfigArgs, OutArgs};
use crate::plot::{write_spectrum_plot, write_stem_plot, SpectrumPlot};

/// Arguments of `hdvib stiffness`.
#[derive(Debug, Args)]
pub struct StiffnessArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    #[command(flatten)]
    pub out: OutArgs,
}

/// Samples of the roller stiffnesses per input revolution in the CSV and the plots.
const SAMPLES_PER_REVOLUTION: usize = 4096;

/// Runs `hdvib stiffness`.
pub fn run(args: &StiffnessArgs) -> Result<()> {
    let config = args.config.load()?;
    let report = stiffness_report(&config)?;
    let staging = args.out.staging(&args.config.inputs())?;
    write_dir(staging.dir(), &config, &args.config.provenance(), &report)?;
    crate::interrupt::commit(staging)
}

/// Writes what `hdvib stiffness` writes into the existing directory `dir`: stiffness.json,
/// rollers.csv, the plots like the paper's Fig. 12 and Fig. 4b, and run.json.
pub fn write_dir(
    dir: &Path,
    config: &Config,
    provenance: &Provenance,
    report: &StiffnessReport,
) -> Result<()> {
    let m = &report.mesh;
    let summary = hdvib_io::report::stiffness(config, report);
    write_json(&dir.join("stiffness.json"), &summary)?;

    let used = report.fit(config.rollers.form);
    // kwfx, kwfy, kwfτ over one input revolution.
    let fin = config.kinematics().input_hz;
    let samples = report
        .rollers
        .sample(config.rollers.form, TAU, SAMPLES_PER_REVOLUTION);
    let times: Vec<f64> = (0..samples.len())
        .map(|k| k as f64 / (fin * samples.len() as f64))
        .collect();
    write_csv_table(
        &dir.join("rollers.csv"),
        &["time", "kwfx", "kwfy", "kwftau"],
        times.iter().zip(&samples).map(|(t, s)| {
            [
                format!("{t}"),
                format!("{:e}", s.x),
                format!("{:e}", s.y),
                format!("{:e}", s.tau),
            ]
        }),
    )?;
    let mut files = vec![
        file("stiffness.json", "mesh model (inputs, per-tooth forces, Fx1, Fy1, M1, kfc, alpha_fc, r_fc) and, for both roller forms, the Eq. 16 series of x, y, tau (paste into [rollers.x] etc.), the mean deflection and the undeformed radius"),
        file("rollers.csv", &format!("kwfx, kwfy, kwftau (N/m, {:?} form) over one input revolution", config.rollers.form)),
    ];
    // Fig. 12: each stiffness against time, and its spectrum up to 14 fn with the orders labelled.
    for (name, pick) in [("kwfx", 0usize), ("kwfy", 1), ("kwftau", 2)] {
        let values: Vec<f64> = samples.iter().map(|s| [s.x, s.y, s.tau][pick]).collect();
        let plot = SpectrumPlot {
            title: &format!("{name} over one input revolution"),
            x_label: "time [s]",
            y_label: &format!("{name} [N/m]"),
            frequencies: &times,
            amplitudes: &values,
            log_y: false,
            band: None,
            markers: &[],
            legend: &[],
        };
        write_spectrum_plot(
            &plot,
            &dir.join(format!("{name}_time.png")),
            &dir.join(format!("{name}_time.svg")),
        )?;
        // The exact (piecewise) fit, not a DFT of the samples: the switching steps would alias
        // into every order (docs/model.md §3).
        let series = [&used.x, &used.y, &used.tau][pick];
        let mut lines = vec![(0.0, series.mean)];
        lines.extend(
            series
                .even_orders
                .iter()
                .enumerate()
                .map(|(j, a)| (2.0 * (j + 1) as f64, *a)),
        );
        write_stem_plot(
            &format!("{name}: mean and even orders of fn = {fin} Hz (exact fit)"),
            "order of fn",
            &format!("{name} amplitude [N/m]"),
            &lines,
            true,
            &dir.join(format!("{name}_spectrum.png")),
            &dir.join(format!("{name}_spectrum.svg")),
        )?;
        for f in [format!("{name}_time"), format!("{name}_spectrum")] {
            let holds = format!(
                "{name}: {}",
                if f.ends_with("time") {
                    "against time"
                } else {
                    "amplitudes of orders 0..14 of fn"
                }
            );
            files.push(file(&format!("{f}.png"), &holds));
            files.push(file(&format!("{f}.svg"), "the same as SVG"));
        }
    }
    // Fig. 4b: the per-tooth force distribution of a meshing zone.
    let teeth: Vec<(f64, f64)> = m
        .teeth
        .iter()
        .map(|t| (t.start_angle.to_degrees(), t.force))
        .collect();
    write_stem_plot(
        "tooth forces f_i of one meshing zone (Eq. 3)",
        "tooth start angle [deg]",
        "force [N]",
        &teeth,
        false,
        &dir.join("tooth_forces.png"),
        &dir.join("tooth_forces.svg"),
    )?;
    files.push(file(
        "tooth_forces.png",
        "per-tooth forces of a meshing zone (Fig. 4b)",
    ));
    files.push(file("tooth_forces.svg", "the same as SVG"));
    files.push(file("run.json", "this manifest"));
    write_json(
        &dir.join("run.json"),
        &Manifest::new("stiffness")
            .config(provenance, config)
            .set("files", files)
            .into_value(),
    )?;
    Ok(())
}
