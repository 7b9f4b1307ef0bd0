//! `hdvib stiffness`: the contact models' equivalent stiffnesses (paper Sec. 3, MODEL.md §2-§3).

use std::f64::consts::TAU;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use hdvib::contact::{self, mesh, rollers::RollerForm};
use serde_json::json;

use crate::config_args::ConfigArgs;
use crate::output::{self, Staging};
use crate::plot::{write_spectrum_plot, write_stem_plot, SpectrumPlot};

/// Arguments of `hdvib stiffness`.
#[derive(Debug, Args)]
pub struct StiffnessArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    /// Output directory (must be empty or absent unless --force).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Replace a non-empty output directory.
    #[arg(long)]
    pub force: bool,
}

/// Samples of the roller stiffnesses per input revolution in the CSV and the plots.
const SAMPLES_PER_REVOLUTION: usize = 4096;

/// Runs `hdvib stiffness`.
pub fn run(args: &StiffnessArgs) -> Result<()> {
    let config = args.config.load()?;
    let geometry = contact::mesh_geometry(&config);
    let mesh_model =
        mesh::mesh_model(&geometry).context("the meshing force model of the config's geometry")?;
    let set = contact::roller_set(&config);
    let mut forms = serde_json::Map::new();
    for form in [RollerForm::Stiffness, RollerForm::Literal] {
        let mut c = config.clone();
        c.rollers.form = form;
        let fit = contact::fit_rollers_sampled(&c, hdvib::contact::rollers::DEFAULT_SAMPLES)?;
        forms.insert(
            format!("{form:?}").to_lowercase(),
            json!({
                "x": contact::without_roundoff(fit.x.to_series()),
                "y": contact::without_roundoff(fit.y.to_series()),
                "tau": contact::without_roundoff(fit.tau.to_series()),
                "truncation_error": {"x": fit.x.truncation_error, "y": fit.y.truncation_error, "tau": fit.tau.truncation_error},
            }),
        );
    }
    let staging = Staging::new(&args.out, args.force)?;
    let summary = json!({
        "hdvib_version": hdvib::VERSION,
        "mesh": {
            "inputs": geometry,
            "teeth": mesh_model.teeth,
            "force_x": mesh_model.force_x, "force_y": mesh_model.force_y, "moment": mesh_model.moment,
            "stiffness": mesh_model.stiffness, "angle": mesh_model.angle, "radius": mesh_model.radius,
            "tangential_torque": mesh_model.tangential_torque,
            "given": {"stiffness": config.mesh.stiffness, "angle": config.mesh.angle, "radius": config.mesh.radius},
        },
        "rollers": {
            "undeformed_radius": set.undeformed_radius,
            "mean_deflection": set.mean_deflection(),
            "forms": forms,
        },
    });
    output::write_json(&staging.path("stiffness.json"), &summary)?;

    let used = contact::fit_rollers_sampled(&config, hdvib::contact::rollers::DEFAULT_SAMPLES)?;
    // kwfx, kwfy, kwfτ over one input revolution.
    let fin = config.kinematics().input_hz;
    let samples = set.sample(config.rollers.form, TAU, SAMPLES_PER_REVOLUTION);
    let times: Vec<f64> = (0..samples.len())
        .map(|k| k as f64 / (fin * samples.len() as f64))
        .collect();
    let path = staging.path("rollers.csv");
    let mut w = csv::Writer::from_path(&path)
        .with_context(|| format!("cannot create {}", path.display()))?;
    w.write_record(["time", "kwfx", "kwfy", "kwftau"])?;
    for (t, s) in times.iter().zip(&samples) {
        w.write_record([
            format!("{t}"),
            format!("{:e}", s.x),
            format!("{:e}", s.y),
            format!("{:e}", s.tau),
        ])?;
    }
    w.flush()?;
    let mut files = vec![
        json!({"name": "stiffness.json", "holds": "mesh model (inputs, per-tooth forces, Fx1, Fy1, M1, kfc, alpha_fc, r_fc) and, for both roller forms, the Eq. 16 series of x, y, tau (paste into [rollers.x] etc.), the mean deflection and the undeformed radius"}),
        json!({"name": "rollers.csv", "holds": format!("kwfx, kwfy, kwftau (N/m, {:?} form) over one input revolution", config.rollers.form)}),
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
            &staging.path(&format!("{name}_time.png")),
            &staging.path(&format!("{name}_time.svg")),
        )?;
        // The exact (piecewise) fit, not a DFT of the samples: the switching steps would alias
        // into every order (MODEL.md §3).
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
            &staging.path(&format!("{name}_spectrum.png")),
            &staging.path(&format!("{name}_spectrum.svg")),
        )?;
        for f in [format!("{name}_time"), format!("{name}_spectrum")] {
            files.push(json!({"name": format!("{f}.png"), "holds": format!("{name}: {}", if f.ends_with("time") { "against time" } else { "amplitudes of orders 0..14 of fn" })}));
            files.push(json!({"name": format!("{f}.svg"), "holds": "the same as SVG"}));
        }
    }
    // Fig. 4b: the per-tooth force distribution of a meshing zone.
    let teeth: Vec<(f64, f64)> = mesh_model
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
        &staging.path("tooth_forces.png"),
        &staging.path("tooth_forces.svg"),
    )?;
    files.push(json!({"name": "tooth_forces.png", "holds": "per-tooth forces of a meshing zone (Fig. 4b)"}));
    files.push(json!({"name": "tooth_forces.svg", "holds": "the same as SVG"}));
    files.push(json!({"name": "run.json", "holds": "this manifest"}));
    output::write_json(
        &staging.path("run.json"),
        &crate::config_args::manifest(
            "stiffness",
            &args.config,
            &config,
            None,
            json!({"files": files}),
        )?,
    )?;
    staging.commit()
}
