//! `hdvib simulate`.

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{anyhow, bail, Result};
use clap::{Args, ValueEnum};
use hdvib::simulate::{simulate, Channel, Progress};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::json;

use crate::config_args::ConfigArgs;
use crate::output::{self, Staging};

/// Data file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// response.npy: float64, shape (samples, channels).
    Npy,
    /// response.csv: a header `time,<channels>`, one row per sample.
    Csv,
}

/// Arguments of `hdvib simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    /// Output directory (created; must be empty or absent unless --force).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Channels to record, comma separated (default: all 27), e.g. yf.acc,xf.disp.
    #[arg(long, value_name = "LIST")]
    pub channels: Option<String>,
    /// Data file format.
    #[arg(long, value_enum, default_value_t = Format::Npy)]
    pub format: Format,
    /// Also write this channel as 32-bit float WAV at the sample rate (e.g. yf.acc).
    #[arg(long, value_name = "CHANNEL")]
    pub wav: Option<String>,
    /// Replace a non-empty output directory.
    #[arg(long)]
    pub force: bool,
    /// Show no progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Runs `hdvib simulate`.
pub fn run(args: &SimulateArgs) -> Result<()> {
    let config = args.config.load()?;
    let channels = match &args.channels {
        Some(list) => Channel::parse_list(list).map_err(|e| anyhow!("--channels: {e}"))?,
        None => Channel::all(),
    };
    let wav = match &args.wav {
        Some(name) => {
            let c = Channel::parse(name).map_err(|e| anyhow!("--wav: {e}"))?;
            let Some(j) = channels.iter().position(|x| *x == c) else {
                bail!("--wav {name}: not among the recorded --channels; add it there");
            };
            if config.simulation.sample_rate.fract() != 0.0 {
                bail!(
                    "--wav: WAV needs an integer sample rate, and simulation.sample_rate = {}",
                    config.simulation.sample_rate
                );
            }
            Some((c, j))
        }
        None => None,
    };
    let staging = Staging::new(&args.out, args.force)?;

    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} simulating [{bar:40}] {percent:>3}% {elapsed}<{eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    let start = Instant::now();
    let mut shown = false;
    let quiet = args.quiet;
    let mut on_progress = |p: Progress| {
        if !quiet && !shown && start.elapsed() > Duration::from_secs(1) {
            bar.set_length(p.total);
            bar.set_draw_target(ProgressDrawTarget::stderr());
            shown = true;
        }
        bar.set_position(p.done);
        ControlFlow::Continue(())
    };
    let response = simulate(&config, &channels, &mut on_progress)?;
    let wall = start.elapsed().as_secs_f64();
    bar.finish_and_clear();

    let names: Vec<String> = channels.iter().map(Channel::name).collect();
    let plan = response.plan;
    let mut files = Vec::new();
    let data_name = match args.format {
        Format::Npy => {
            output::write_npy(
                &staging.path("response.npy"),
                &response.data,
                channels.len(),
            )?;
            files.push(json!({"name": "response.npy", "holds": format!(
                "float64 array of shape ({}, {}): row k is the sample at t0 + k/sample_rate, columns are `channels` in order",
                plan.samples, channels.len())}));
            "response.npy"
        }
        Format::Csv => {
            output::write_csv(
                &staging.path("response.csv"),
                &names,
                &response.data,
                plan.t0,
                plan.sample_rate,
            )?;
            files.push(json!({"name": "response.csv", "holds": format!(
                "{} rows after a header: column `time` (s), then `channels` in order", plan.samples)}));
            "response.csv"
        }
    };
    let mut wav_entry = serde_json::Value::Null;
    if let Some((c, j)) = wav {
        let file = format!("{}.wav", c.name());
        let width = channels.len();
        output::write_wav(
            &staging.path(&file),
            response.data.iter().skip(j).step_by(width).copied(),
            plan.sample_rate,
        )?;
        files.push(json!({"name": file, "holds": format!(
            "channel {} ({}) as mono 32-bit float WAV at {} Hz, unscaled", c.name(), c.unit(), plan.sample_rate)}));
        wav_entry = json!({"file": file, "channel": c.name(), "sample_format": "float32"});
    }
    files.push(json!({"name": "run.json", "holds": "this manifest"}));
    let kin = config.kinematics();
    // The coefficients the run used (derived mesh values and fitted roller series, if chosen).
    let resolved = &response.resolved;
    let manifest = crate::config_args::manifest(
        "simulate",
        &args.config,
        &config,
        Some(resolved),
        json!({
        "sample_rate": plan.sample_rate,
        "t0": plan.t0,
        "samples": plan.samples,
        "duration": plan.duration,
        "response_period": plan.response_period,
        "synchronous": plan.synchronous,
        "kinematics": kin,
        "channels": channels.iter().map(Channel::info).collect::<Vec<_>>(),
        "data": data_name,
        "format": match args.format { Format::Npy => "npy", Format::Csv => "csv" },
        "wav": wav_entry,
        "files": files,
        "stats": response.stats,
        "wall_time_s": wall,
        }),
    )?;
    output::write_json(&staging.path("run.json"), &manifest)?;
    staging.commit()
}
