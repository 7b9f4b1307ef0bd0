//! `hdvib features`.

use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use hdvib::analysis::coincident_lines;
use hdvib::error::number;
use hdvib::features::{feature_lines, FeatureOptions};
use hdvib::kinematics::{FixedPart, Kinematics};
use hdvib::limits;

use crate::fault_args::FaultArgs;
use crate::run_defaults::RunDefaults;

/// Which part of the drive is held fixed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Fixed {
    /// Flexspline fixed, circular spline output (the paper's rig).
    Flexspline,
    /// Circular spline fixed, flexspline output.
    CircularSpline,
}

impl From<Fixed> for FixedPart {
    fn from(f: Fixed) -> Self {
        match f {
            Fixed::Flexspline => FixedPart::Flexspline,
            Fixed::CircularSpline => FixedPart::CircularSpline,
        }
    }
}

/// The drive whose families are matched or drawn (`orders`, `spectrogram`): its teeth and which
/// part is fixed.
#[derive(Debug, Clone, Args)]
pub struct DriveArgs {
    /// Tooth counts of flexspline and circular spline (default: an hdvib run's, from its
    /// run.json, else the built-in drive's 200,202).
    #[arg(long, value_name = "NF,NC")]
    pub teeth: Option<String>,
    /// Which part is fixed (default: an hdvib run's, else flexspline).
    #[arg(long, value_enum)]
    pub fixed: Option<Fixed>,
}

impl DriveArgs {
    /// The tooth counts, checked: --teeth, else the run's, else 200,202.
    pub fn teeth(&self, run: &mut RunDefaults) -> Result<(u32, u32)> {
        Ok(run.teeth(self.teeth.as_deref())?.unwrap_or((200, 202)))
    }

    /// The fixed part: --fixed, else the run's, else the flexspline.
    pub fn fixed(&self, run: &mut RunDefaults) -> FixedPart {
        run.fixed(self.fixed)
    }
}

/// Arguments of `hdvib features`.
#[derive(Debug, Args)]
pub struct FeaturesArgs {
    /// Input (wave generator) speed, rpm.
    #[arg(long, value_name = "R")]
    pub rpm: f64,
    /// Tooth counts of flexspline and circular spline, e.g. 200,202.
    #[arg(long, value_name = "NF,NC")]
    pub teeth: String,
    /// Which part is fixed.
    #[arg(long, value_enum, default_value_t = Fixed::Flexspline)]
    pub fixed: Fixed,
    /// Highest order n of fn for the carriers and the odd orders.
    #[arg(long, value_name = "N", default_value_t = 10)]
    pub orders: u32,
    /// Sidebands ±k·fc (k = 1..K) around each carrier, and output harmonics 1..K (the default
    /// is `analyze`'s).
    #[arg(long, value_name = "K", default_value_t = hdvib::analysis::DEFAULT_SIDEBANDS)]
    pub sidebands: u32,
    /// Harmonics of the meshing frequency.
    #[arg(long, value_name = "M", default_value_t = 2)]
    pub mesh_harmonics: u32,
    /// Print JSON: {"fn", "fc", "mesh_hz", "lines": [{"family", "n", "k", "hz"}]} (a fault's
    /// line also "m", its force's rotation order, when not 0, and "seen_in", where it shows).
    #[arg(long)]
    pub json: bool,
    /// Print every line on its own row, by family (default: each frequency once, with every
    /// line at it).
    #[arg(long)]
    pub all: bool,
    #[command(flatten)]
    pub faults: FaultArgs,
}

pub fn parse_teeth(text: &str) -> Result<(u32, u32)> {
    let bad = || {
        format!(
            "--teeth {text:?}: expected NF,NC with 0 < NF < NC <= {}, e.g. 200,202",
            limits::TEETH
        )
    };
    let (a, b) = text.split_once(',').with_context(bad)?;
    let nf: u32 = a.trim().parse().ok().with_context(bad)?;
    let nc: u32 = b.trim().parse().ok().with_context(bad)?;
    if nf == 0 || nc <= nf || nc > limits::TEETH {
        bail!(bad());
    }
    Ok((nf, nc))
}

/// Checks a speed given on the command line: positive, at most the config's limit.
pub fn positive_rpm(flag: &str, rpm: f64) -> Result<f64> {
    if !(rpm.is_finite() && rpm > 0.0 && rpm <= limits::SPEED_RPM) {
        bail!(
            "{flag} {}: must be a positive number of revolutions per minute, at most {}",
            number(rpm),
            number(limits::SPEED_RPM)
        );
    }
    Ok(rpm)
}

/// Runs `hdvib features`.
pub fn run(args: &FeaturesArgs) -> Result<()> {
    let rpm = positive_rpm("--rpm", args.rpm)?;
    let (nf, nc) = parse_teeth(&args.teeth)?;
    let fixed = FixedPart::from(args.fixed);
    let k = Kinematics::new(nf, nc, fixed, Kinematics::rpm_to_hz(rpm));
    let options = FeatureOptions {
        max_order: args.orders,
        sidebands: args.sidebands,
        mesh_harmonics: args.mesh_harmonics,
    };
    options.validate()?;
    let families = args.faults.families(None, (nf, nc), fixed)?;
    let set = feature_lines(&k, options).with_lines(families.all_lines(k.input_hz));
    if args.json {
        return crate::output::print(&format!("{}\n", serde_json::to_string_pretty(&set)?));
    }
    let fixed_name = match fixed {
        FixedPart::Flexspline => "flexspline fixed, output fc",
        FixedPart::CircularSpline => "circular spline fixed, output fo (opposite direction)",
    };
    let mut text = format!(
        "fn = {:.6} Hz, output = {:.6} Hz ({fixed_name}, ratio {}:1), mesh = {:.3} Hz\n",
        set.input_hz, set.output_hz, k.ratio, set.mesh_hz
    );
    let faults = set.lines.iter().any(|l| l.family.is_fault());
    if !args.all {
        text.push_str(&merged_table(&set.lines));
        if faults {
            text.push_str(FAULT_LEGEND);
        }
        return crate::output::print(&text);
    }
    if faults {
        text.push_str(&format!(
            "{:<6} {:>4} {:>4} {:>3} {:>14}  {}\n",
            "family", "n", "k", "m", "Hz", "seen in"
        ));
    } else {
        text.push_str(&format!(
            "{:<6} {:>4} {:>4} {:>14}\n",
            "family", "n", "k", "Hz"
        ));
    }
    for l in &set.lines {
        if faults {
            text.push_str(&format!(
                "{:<6} {:>4} {:>4} {:>3} {:>14.6}  {}\n",
                l.family.name(),
                l.n,
                l.k,
                l.m,
                l.hz,
                l.seen_in.name()
            ));
        } else {
            text.push_str(&format!(
                "{:<6} {:>4} {:>4} {:>14.6}\n",
                l.family.name(),
                l.n,
                l.k,
                l.hz
            ));
        }
    }
    if faults {
        text.push_str(FAULT_LEGEND);
    }
    crate::output::print(&text)
}

/// What the fault lines' `m` and "seen in" mean, under a table that lists fault lines.
const FAULT_LEGEND: &str = "seen in: translation = x*, y* and sensor.acc (spectrum and envelope); \
     torsion = tw, tf, tc; translation spectrum / envelope = only there; m: order of the rotation \
     of the fault's force against the housing (docs/model.md §13.5)\n";

/// Lines whose frequencies agree within this are one row of `features` (Hz): the table's last
/// printed digit. Coincident lines of the families agree to round-off (about 1e-13 Hz).
pub const COINCIDENT_HZ: f64 = 1e-6;

/// The table of `features`: each frequency once, with every line at it, the name `analyze`
/// gives it first.
fn merged_table(lines: &[hdvib::features::FeatureLine]) -> String {
    use std::fmt::Write;
    let rows = coincident_lines(lines, COINCIDENT_HZ);
    let mut t = String::new();
    let _ = writeln!(
        t,
        "{} lines at {} frequencies (lines within {:e} Hz on one row, the name analyze gives first; --all lists each line)",
        lines.len(),
        rows.len(),
        COINCIDENT_HZ
    );
    let _ = writeln!(t, "{:>14}  lines", "Hz");
    for row in &rows {
        let names: Vec<String> = row
            .lines
            .iter()
            .map(|l| {
                let mut name = crate::analyze_cmd::line_label(l.family, l.n, l.k);
                if l.m != 0 {
                    name.push_str(&format!("m{:+}", l.m));
                }
                if l.seen_in != hdvib::features::SeenIn::Any {
                    name.push_str(&format!("[{}]", l.seen_in.name().replace(' ', "_")));
                }
                name
            })
            .collect();
        let _ = writeln!(t, "{:>14.6}  {}", row.hz, names.join(" "));
    }
    t
}
