//! `hdvib modes`: modal analysis of the time-averaged model (docs/model.md §5) and a frequency
//! response function, like the paper's Fig. 22a.

use std::path::Path;

use anyhow::{bail, Context, Result};
use clap::Args;
use hdvib::modal::{LinearModel, Mode, ModeKind};
use hdvib::{Channel, Dof, Model};
use hdvib_io::manifest::{file, Manifest, Provenance};
use hdvib_io::write::{write_csv_table, write_json};
use serde_json::json;

use crate::args::{ConfigArgs, MaybeOutArgs};
use crate::output;
use crate::plot::{write_spectrum_plot, Marker, SpectrumPlot};

/// Arguments of `hdvib modes`.
#[derive(Debug, Args)]
pub struct ModesArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    #[command(flatten)]
    pub out: MaybeOutArgs,
    /// DoF the FRF's unit harmonic load acts on: a force of 1 N on xw, yw, xf, yf, xc, yc, a
    /// torque of 1 N·m on tw, tf, tc (w cam, f flexspline, c circular spline; t torsion).
    #[arg(long, value_name = "DOF", default_value = "yf")]
    pub input: String,
    /// The FRF's response, DOF.QUANTITY with QUANTITY disp (m, rad), vel (m/s, rad/s) or acc
    /// (m/s^2, rad/s^2); the FRF is per unit load, e.g. (m/s^2)/N.
    #[arg(long, value_name = "DOF.QUANTITY", default_value = "yf.acc")]
    pub output: String,
    /// Highest frequency of the FRF, Hz (the grid runs from 0 Hz).
    #[arg(
        long,
        value_name = "HZ",
        default_value_t = 35_000.0,
        allow_negative_numbers = true
    )]
    pub max_hz: f64,
    /// Points of the FRF's uniform grid from 0 to --max-hz. The default 35001 gives a 1 Hz step,
    /// a sixteenth of the narrowest half-power band of exp1 (2 ζ fn = 16 Hz, the circular spline's
    /// x-y modes at 6112 Hz, ζ = 1.3e-3); the damped frequencies of the modes are added to the
    /// grid so that no peak falls between points. A warning says when the step is coarser than a
    /// quarter of the narrowest band.
    #[arg(long, value_name = "N", default_value_t = 35_001)]
    pub points: usize,
    /// Print the modes as JSON (what modes.json holds) instead of the table.
    #[arg(long, conflicts_with = "quiet")]
    pub json: bool,
    /// Print nothing on success (no table, no warnings).
    #[arg(long, short)]
    pub quiet: bool,
}

/// Most points the FRF grid may have.
const MAX_POINTS: usize = 10_000_000;

/// The load unit on a DoF.
fn load_unit(dof: Dof) -> &'static str {
    if dof.is_translational() {
        "N"
    } else {
        "N*m"
    }
}

/// The unit of a response per unit load, e.g. `(m/s^2)/N` or `rad/(N*m)`.
fn frf_unit(response: &str, load: &str) -> String {
    let wrap = |u: &str, sep: char| {
        if u.contains(sep) {
            format!("({u})")
        } else {
            u.to_string()
        }
    };
    format!("{}/{}", wrap(response, '/'), wrap(load, '*'))
}

fn parse_input(name: &str) -> Result<Dof> {
    Dof::from_name(name.trim()).with_context(|| {
        format!(
            "--input {name:?}: unknown DoF; valid DoFs are {}",
            Dof::NAMES.join(", ")
        )
    })
}

/// The FRF grid: `points` uniform points from 0 to `max_hz`, with the damped frequencies of the
/// oscillatory modes up to `max_hz` added, ascending, without duplicates.
fn grid(max_hz: f64, points: usize, modes: &[Mode]) -> Vec<f64> {
    let mut hz: Vec<f64> = (0..points)
        .map(|k| max_hz * k as f64 / (points - 1) as f64)
        .collect();
    hz.extend(
        modes
            .iter()
            .filter(|m| m.oscillatory && m.damped_hz > 0.0 && m.damped_hz <= max_hz)
            .map(|m| m.damped_hz),
    );
    hz.sort_by(f64::total_cmp);
    hz.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs().max(1.0));
    hz
}

/// What `--json` prints and modes.json holds.
fn report(model: &LinearModel, modes: &[Mode]) -> serde_json::Value {
    hdvib_io::report::modes(model, modes)
}

fn table(model: &LinearModel, modes: &[Mode], preset: &str) -> String {
    use std::fmt::Write;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "{} modes of the time-averaged model ({preset}): {} translational, {} torsional",
        modes.len(),
        modes
            .iter()
            .filter(|m| m.kind == ModeKind::Translational)
            .count(),
        modes
            .iter()
            .filter(|m| m.kind == ModeKind::Torsional)
            .count(),
    );
    let _ = writeln!(
        t,
        "{:>4} {:>12} {:>12} {:>13}  {:<43} energy shares",
        "mode", "natural Hz", "damped Hz", "damping ratio", "dominant DoF"
    );
    for (k, m) in modes.iter().enumerate() {
        let mut order: Vec<usize> = (0..m.energy_share.len()).collect();
        order.sort_by(|&a, &b| m.energy_share[b].total_cmp(&m.energy_share[a]));
        let shares: Vec<String> = order
            .iter()
            .take(3)
            .filter(|&&i| m.energy_share[i] >= 1e-3)
            .map(|&i| format!("{} {:.3}", model.dofs()[i].name, m.energy_share[i]))
            .collect();
        let _ = writeln!(
            t,
            "{:>4} {:>12.3} {:>12.3} {:>13.4e}  {:<43} {}",
            k + 1,
            m.natural_hz,
            m.damped_hz,
            m.damping_ratio,
            format!("{:<3} {}", m.dominant, m.description),
            shares.join(", ")
        );
    }
    t
}

fn write_modes_csv(path: &Path, model: &LinearModel, modes: &[Mode]) -> Result<()> {
    let names: Vec<&str> = model.dofs().iter().map(|d| d.name.as_str()).collect();
    let mut header: Vec<String> = [
        "mode",
        "natural_hz",
        "damped_hz",
        "damping_ratio",
        "kind",
        "whirl",
        "dominant",
        "description",
        "residual",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    header.extend(names.iter().map(|n| format!("share_{n}")));
    header.extend(names.iter().map(|n| format!("shape_re_{n}")));
    header.extend(names.iter().map(|n| format!("shape_im_{n}")));
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let rows = modes.iter().enumerate().map(|(k, m)| {
        let mut row = vec![
            (k + 1).to_string(),
            format!("{}", m.natural_hz),
            format!("{}", m.damped_hz),
            format!("{:e}", m.damping_ratio),
            format!("{:?}", m.kind).to_lowercase(),
            m.whirl.map_or(String::new(), |w| w.name().to_string()),
            m.dominant.clone(),
            m.description.clone(),
            format!("{:e}", m.residual),
        ];
        row.extend(m.energy_share.iter().map(|s| format!("{s:e}")));
        row.extend(m.shape.iter().map(|p| format!("{:e}", p.re)));
        row.extend(m.shape.iter().map(|p| format!("{:e}", p.im)));
        row
    });
    Ok(write_csv_table(path, &header, rows)?)
}

/// The FRF that `hdvib modes` writes: a unit load on `input` to `output`, on a uniform grid of
/// `points` from 0 to `max_hz` Hz plus the damped frequencies of the modes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrfChoice {
    /// The DoF the load acts on.
    pub input: Dof,
    /// The response.
    pub output: Channel,
    /// Highest frequency, Hz.
    pub max_hz: f64,
    /// Points of the uniform grid.
    pub points: usize,
}

/// Runs `hdvib modes`.
pub fn run(args: &ModesArgs) -> Result<()> {
    let input = parse_input(&args.input)?;
    let output = Channel::parse(&args.output).map_err(|e| anyhow::anyhow!("--output: {e}"))?;
    if output.is_kinematic() {
        bail!(
            "--output {}: the wave generator's motion is not a response of the model; give a \
             channel DOF.QUANTITY like yf.acc",
            output.name()
        );
    }
    if !(args.max_hz.is_finite() && args.max_hz > 0.0) {
        bail!(
            "--max-hz {}: must be a finite number of Hz > 0",
            args.max_hz
        );
    }
    if !(2..=MAX_POINTS).contains(&args.points) {
        bail!(
            "--points {}: must lie in 2..={MAX_POINTS} (the grid runs from 0 to --max-hz)",
            args.points
        );
    }
    let model = args.config.model()?;
    let linear = model.linear_model()?;
    let modes = linear.modes();
    let staging = args.out.staging(&args.config.inputs())?;
    let frf = FrfChoice {
        input,
        output,
        max_hz: args.max_hz,
        points: args.points,
    };
    if !args.quiet {
        if args.json {
            output::print(&format!(
                "{}\n",
                serde_json::to_string_pretty(&report(&linear, &modes))?
            ))?;
        } else {
            output::print(&table(&linear, &modes, &args.config.preset))?;
        }
        if staging.is_some() {
            for w in warnings(&modes, &frf) {
                eprintln!("warning: {w}");
            }
        }
    }
    let Some(staging) = staging else {
        return Ok(());
    };
    write_dir(
        staging.dir(),
        &model,
        &args.config.provenance(),
        &linear,
        &modes,
        &frf,
    )?;
    crate::interrupt::commit(staging)
}

/// What is worth a warning about an FRF: a grid too coarse for the narrowest resonance, or a
/// pair of DoFs that translation and torsion decouple.
fn warnings(modes: &[Mode], frf: &FrfChoice) -> Vec<String> {
    let mut out = Vec::new();
    let step = frf.max_hz / (frf.points - 1) as f64;
    let narrowest = modes
        .iter()
        .filter(|m| m.oscillatory && m.natural_hz <= frf.max_hz)
        .map(|m| (2.0 * m.damping_ratio * m.natural_hz, m.natural_hz))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    if let Some((width, at)) = narrowest {
        if step > 0.25 * width {
            out.push(format!(
                "--points {} gives a {step:.4} Hz step, coarser than a quarter of the \
                 narrowest half-power band ({width:.3} Hz at {at:.1} Hz); the damped frequencies \
                 are on the grid, but the peaks' shapes are not resolved",
                frf.points
            ));
        }
    }
    if frf.input.is_translational() != frf.output.is_translational() {
        out.push(format!(
            "the FRF from {} to {} is identically zero: translation and torsion \
             decouple (docs/model.md §5)",
            frf.input,
            frf.output.name()
        ));
    }
    out
}

/// Writes what `hdvib modes --out DIR` writes into the existing directory `dir`: modes.json,
/// modes.csv, the FRF as frf.csv, frf.png and frf.svg, and run.json.
pub fn write_dir(
    dir: &Path,
    model: &Model,
    provenance: &Provenance,
    linear: &LinearModel,
    modes: &[Mode],
    frf: &FrfChoice,
) -> Result<()> {
    let (input, output) = (frf.input, frf.output);
    write_json(&dir.join("modes.json"), &report(linear, modes))?;
    write_modes_csv(&dir.join("modes.csv"), linear, modes)?;

    let hz = grid(frf.max_hz, frf.points, modes);
    let h = linear.frf(input.index(), output.dof.index(), output.quantity, &hz);
    write_csv_table(
        &dir.join("frf.csv"),
        &["hz", "magnitude", "phase_rad", "real", "imag"],
        hz.iter().zip(&h).map(|(f, v)| {
            // An exact zero (0 Hz velocity or acceleration, a decoupled pair) as +0 with phase 0.
            let v = if v.norm() == 0.0 {
                hdvib::modal::Complex::new(0.0, 0.0)
            } else {
                *v
            };
            [
                format!("{f}"),
                format!("{:e}", v.norm()),
                format!("{:e}", v.arg()),
                format!("{:e}", v.re),
                format!("{:e}", v.im),
            ]
        }),
    )?;

    let frf_unit = frf_unit(output.unit(), load_unit(input));
    let magnitudes: Vec<f64> = h.iter().map(|v| v.norm()).collect();
    let mut markers: Vec<Marker> = Vec::new();
    for m in modes.iter().filter(|m| m.natural_hz <= frf.max_hz) {
        if markers.iter().any(|k| (k.hz - m.natural_hz).abs() < 0.5) {
            continue;
        }
        markers.push(Marker {
            hz: m.natural_hz,
            label: format!("{:.0} Hz {}", m.natural_hz, m.dominant),
            group: usize::from(m.kind != ModeKind::Translational),
        });
    }
    let title = format!(
        "FRF {} per unit {} at {} ({}, averaged model)",
        output.name(),
        if input.is_translational() {
            "force"
        } else {
            "torque"
        },
        input,
        provenance.preset
    );
    let legend = [
        (0usize, "translational mode (natural frequency)"),
        (1, "torsional mode"),
    ];
    write_spectrum_plot(
        &SpectrumPlot {
            title: &title,
            x_label: "frequency [Hz]",
            y_label: &format!("|H| [{frf_unit}]"),
            frequencies: &hz,
            amplitudes: &magnitudes,
            log_y: true,
            band: Some((0.0, frf.max_hz)),
            markers: &markers,
            legend: &legend,
        },
        &dir.join("frf.png"),
        &dir.join("frf.svg"),
    )?;

    let files = vec![
        file("modes.json", "what --json prints: the DoF names, masses (kg, kg*m^2), the mass-normalised stiffness A (1/s^2) and damping C (1/s) as lists of rows, and the modes (natural_hz, damped_hz, damping_ratio, eigenvalues, shape, energy_share, dominant, description, kind, whirl, residual)"),
        file("modes.csv", "one row per mode: mode, natural_hz, damped_hz, damping_ratio, kind, whirl, dominant, description, residual, then share_<dof>, shape_re_<dof>, shape_im_<dof> for each DoF"),
        file("frf.csv", &format!("the FRF of {} per unit load at {input}: hz, magnitude ({frf_unit}), phase_rad, real, imag; {} uniform points from 0 to {} Hz plus the damped frequencies of the modes", output.name(), frf.points, frf.max_hz)),
        file("frf.png", "|FRF| on a log axis against frequency, the natural frequencies marked (like the paper's Fig. 22a)"),
        file("frf.svg", "the same as SVG"),
        file("run.json", "this manifest"),
    ];
    let step = frf.max_hz / (frf.points - 1) as f64;
    let manifest = Manifest::new("modes").model(provenance, model).extend(json!({
        "frf": {
            "input": input.name(),
            "input_load": format!("1 {} harmonic {}", load_unit(input), if input.is_translational() { "force" } else { "torque" }),
            "output": output.name(),
            "unit": frf_unit,
            "definition": "H(w) = (A - w^2 I + j w C)^-1 M^-1, times 1, j w or -w^2 for disp, vel, acc",
            "max_hz": frf.max_hz,
            "uniform_points": frf.points,
            "step_hz": step,
            "grid_points": hz.len(),
        },
        "natural_frequencies_hz": modes.iter().map(|m| m.natural_hz).collect::<Vec<_>>(),
        "files": files,
    }));
    write_json(&dir.join("run.json"), &manifest.into_value())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_holds_the_damped_frequencies() {
        let model = Model::new(&hdvib::Preset::Exp1.config())
            .unwrap()
            .linear_model()
            .unwrap();
        let modes = model.modes();
        let hz = grid(35_000.0, 35_001, &modes);
        assert!(hz.windows(2).all(|w| w[0] < w[1]));
        for m in &modes {
            assert!(
                hz.iter().any(|f| (f - m.damped_hz).abs() < 1e-6),
                "{}",
                m.damped_hz
            );
        }
        assert_eq!(hz[0], 0.0);
        assert_eq!(*hz.last().unwrap(), 35_000.0);
    }

    #[test]
    fn dof_names_are_checked() {
        assert_eq!(parse_input("yf").unwrap(), Dof::Yf);
        let e = parse_input("zz").unwrap_err().to_string();
        assert_eq!(
            e,
            "--input \"zz\": unknown DoF; valid DoFs are xw, yw, tw, xf, yf, tf, xc, yc, tc"
        );
    }
}
