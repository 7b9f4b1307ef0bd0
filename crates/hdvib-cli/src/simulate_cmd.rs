//! `hdvib simulate`.

use anyhow::{anyhow, Result};
use clap::{Args, ValueEnum};
use hdvib::simulate::{Progress, SimOptions};
use hdvib::Channel;
use hdvib_io::run::{simulate_run, DataFormat, Dtype, RunError, RunFiles};

use crate::args::{ConfigArgs, OutArgs, QuietArgs};
use crate::progress::DelayedBar;

/// Data file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// response.npy: float64, shape (samples, channels).
    Npy,
    /// response.csv: a header `time,<channels>`, one row per sample.
    Csv,
}

/// Precision of the data file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DtypeArg {
    /// float64: the samples as computed.
    F64,
    /// float32: rounded to float (relative error < 6e-8), half the bytes of an npy.
    F32,
}

/// Arguments of `hdvib simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    #[command(flatten)]
    pub out: OutArgs,
    /// Channels to record, comma separated (default: the 27 DOF.QUANTITY channels), e.g.
    /// yf.acc,xf.disp; w.angle, w.speed, tacho and sensor.acc only when listed.
    #[arg(long, value_name = "LIST")]
    pub channels: Option<String>,
    /// Data file format.
    #[arg(long, value_enum, default_value_t = Format::Npy)]
    pub format: Format,
    /// Precision of the data file's numbers (the manifest's `dtype`).
    #[arg(long, value_enum, default_value_t = DtypeArg::F64)]
    pub dtype: DtypeArg,
    /// Also write this channel as a mono WAV at the sample rate (e.g. yf.acc): 32-bit float,
    /// unscaled; for sensor.acc the ADC's codes as int16 or int24 PCM (sensor.adc_bits = 16 or
    /// 24; 0, no ADC: float), run.json's `wav` giving the m/s^2 per count.
    #[arg(long, value_name = "CHANNEL")]
    pub wav: Option<String>,
    /// Refuse a run estimated to take more integration steps than this (settling included; the
    /// default exp1 run takes 1.3e7). The output is written as the run goes, so its length needs
    /// no memory, but time and disk space grow with it.
    #[arg(long, value_name = "STEPS", default_value_t = 1e10)]
    pub max_steps: f64,
    #[command(flatten)]
    pub quiet: QuietArgs,
}

/// A simulation error in the terms of the config that set it up.
pub fn explained(e: hdvib::SimulateError) -> anyhow::Error {
    anyhow!(hdvib::config::explain(&e))
}

/// A run's error: the simulation's in the terms of its config, or the file's.
pub fn run_error(e: RunError) -> anyhow::Error {
    anyhow!(e.explain())
}

/// Runs `hdvib simulate`.
pub fn run(args: &SimulateArgs) -> Result<()> {
    let model = args.config.model()?;
    let channels = match &args.channels {
        Some(list) => Channel::parse_list(list).map_err(|e| anyhow!("--channels: {e}"))?,
        None => Channel::all(),
    };
    let files = RunFiles {
        format: match args.format {
            Format::Npy => DataFormat::Npy,
            Format::Csv => DataFormat::Csv,
        },
        wav: args
            .wav
            .as_deref()
            .map(Channel::parse)
            .transpose()
            .map_err(|e| anyhow!("--wav: {e}"))?,
        dtype: match args.dtype {
            DtypeArg::F64 => Dtype::F64,
            DtypeArg::F32 => Dtype::F32,
        },
        adc: None,
    }
    .with_adc_of(&model);
    let mut options = SimOptions::from(&model.config().simulation);
    options.limits.max_steps = args.max_steps;
    files.check(&channels, options.sample_rate)?;
    model.plan(&options).map_err(explained)?;
    let staging = args.out.staging(&args.config.inputs())?;
    let mut bar = DelayedBar::new("simulating", args.quiet.quiet);
    let mut on_progress = |p: Progress| {
        bar.update(p.done, p.total);
        crate::interrupt::progress(p)
    };
    let run = simulate_run(
        staging.dir(),
        &model,
        &args.config.provenance(),
        &options,
        &channels,
        &files,
        None,
        &mut on_progress,
    )
    .map_err(run_error)?;
    bar.finish();
    if let Some(line) = clipping_warning(&run, &model.config().sensor) {
        // Printed with --quiet too: it is about the data, not the progress.
        eprintln!("{line}");
    }
    crate::interrupt::commit(staging)
}

/// The warning for a run whose `sensor.acc` the ADC clipped (`run.json`'s
/// `stats.sensor.clipped_samples` and `clipped_fraction`), or `None` when nothing clipped.
fn clipping_warning(
    run: &hdvib::simulate::RunSummary,
    sensor: &hdvib::parameters::Sensor,
) -> Option<String> {
    let s = run.stats.sensor.as_ref()?;
    (s.clipped_samples > 0).then(|| {
        format!(
            "warning: sensor.acc: {} of {} samples ({:.3} %) clipped at the ADC's full scale \
             ±{} V (stats.sensor.clipped_fraction in run.json); lower sensor.sensitivity \
             ({} V/(m/s²)) or raise sensor.adc_full_scale",
            s.clipped_samples,
            run.plan.samples,
            100.0 * s.clipped_fraction,
            sensor.adc_full_scale,
            sensor.sensitivity,
        )
    })
}
