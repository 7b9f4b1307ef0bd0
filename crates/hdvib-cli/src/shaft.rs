//! How `orders`, `spectrogram`, `tsa` and `indicators --shaft` know the input shaft's angle at
//! every sample: an angle channel, a speed channel, a tacho pulse train (a channel or a file), a
//! constant speed, or the speed estimated from the record itself.

use std::path::Path;

use anyhow::{anyhow, bail, Result};
use clap::Args;
use hdvib::diagnostics::speed_track::{estimate_speed_profile, SpeedOptions};
use hdvib::signal::{angle_at_constant_speed, angle_from_speed, angle_from_tacho};
use hdvib_io::read::{read_signal, Signal};

use crate::run_defaults::RunDefaults;
use crate::spectrum_cmd::SignalArgs;

/// The input shaft's angle: one of four sources.
#[derive(Debug, Clone, Args)]
pub struct ShaftArgs {
    /// Channel of FILE holding the input shaft's angle, rad, unwrapped (e.g. w.angle of a run; a
    /// column name or index of a CSV or npy).
    #[arg(long, value_name = "C", conflicts_with_all = ["rpm_channel", "tacho", "rpm"])]
    pub angle_channel: Option<String>,
    /// Channel of FILE holding the input speed, rpm (e.g. w.speed); integrated to the angle
    /// (trapezoid).
    #[arg(long, value_name = "C", conflicts_with_all = ["tacho", "rpm"])]
    pub rpm_channel: Option<String>,
    /// Tacho pulse train (0/1 or TTL-like): a channel of FILE (e.g. tacho), or a file of its own
    /// (.npy, .csv, .wav, run) with the same samples. Rising edges through the mid level, angle
    /// interpolated between them (monotone cubic). Needs --ppr.
    #[arg(
        long,
        value_name = "FILE_OR_CHANNEL",
        requires = "ppr",
        conflicts_with = "rpm"
    )]
    pub tacho: Option<String>,
    /// Tacho pulses per revolution of the input shaft.
    #[arg(long, value_name = "N", requires = "tacho")]
    pub ppr: Option<u32>,
    /// Constant input speed, rpm: the angle is 2π·R/60·t.
    #[arg(long, value_name = "R")]
    pub rpm: Option<f64>,
    /// Without a tachometer: the input speed estimated from the record itself (the ridge of its
    /// order 2 through the spectrogram, refined by its phase: `hdvib speed`), integrated to the
    /// angle.
    #[arg(long, conflicts_with_all = ["angle_channel", "rpm_channel", "tacho", "rpm"])]
    pub estimate_speed: bool,
}

/// The shaft's angle at every sample, and the flag it came from (for messages).
pub struct Shaft {
    /// rad, one per sample of the signal.
    pub angle: Vec<f64>,
    /// e.g. `--angle-channel w.angle`.
    pub source: String,
}

impl ShaftArgs {
    /// True if any source is given.
    pub fn given(&self) -> bool {
        self.angle_channel.is_some()
            || self.rpm_channel.is_some()
            || self.tacho.is_some()
            || self.rpm.is_some()
            || self.estimate_speed
    }

    /// These sources, or where none is given, the run's (`run`): its recorded `w.angle`, else
    /// `w.speed`, else its constant speed; none if the run gives none either.
    pub fn or_run(&self, run: &mut RunDefaults) -> ShaftArgs {
        let mut s = self.clone();
        if self.given() {
            return s;
        }
        if run.channel("w.angle") {
            s.angle_channel = Some("w.angle".to_string());
            run.took("--angle-channel w.angle".to_string());
        } else if run.channel("w.speed") {
            s.rpm_channel = Some("w.speed".to_string());
            run.took("--rpm-channel w.speed".to_string());
        } else {
            s.rpm = run.rpm(None);
        }
        s
    }

    /// The flag and value the angle comes from.
    fn source(&self) -> String {
        if let Some(c) = &self.angle_channel {
            format!("--angle-channel {c}")
        } else if let Some(c) = &self.rpm_channel {
            format!("--rpm-channel {c}")
        } else if let Some(t) = &self.tacho {
            format!("--tacho {t}")
        } else if self.estimate_speed {
            // Before --rpm: `indicators` takes --rpm for the drive as well.
            "--estimate-speed".to_string()
        } else {
            format!("--rpm {}", self.rpm.unwrap_or(f64::NAN))
        }
    }

    /// The angle at every sample of `signal` (read by `args`), or an error naming the flag.
    pub fn angle(&self, args: &SignalArgs, signal: &Signal) -> Result<Shaft> {
        let source = self.source();
        let fs = signal.sample_rate;
        let n = signal.samples.len();
        let same_record = |other: &Signal, what: &str| -> Result<()> {
            if other.samples.len() != n || (other.sample_rate - fs).abs() > 1e-9 * fs {
                bail!(
                    "{what}: {} samples at {} Hz, but the signal has {n} samples at {fs} Hz; \
                     they must be sampled together",
                    other.samples.len(),
                    other.sample_rate
                );
            }
            Ok(())
        };
        let channel = |name: &str| -> Result<Signal> {
            let s = read_signal(&args.file, Some(name), args.fs)
                .map_err(|e| anyhow!("{source}: {e}"))?;
            same_record(&s, &source)?;
            Ok(s)
        };
        let angle = if let Some(c) = &self.angle_channel {
            channel(c)?.samples
        } else if let Some(c) = &self.rpm_channel {
            angle_from_speed(&channel(c)?.samples, fs).map_err(|e| anyhow!("{source}: {e}"))?
        } else if let Some(t) = &self.tacho {
            let ppr = self.ppr.unwrap_or(0);
            if ppr == 0 || ppr > 1_000_000 {
                bail!("--ppr {ppr}: must be a whole number of pulses per revolution, 1 to 1000000");
            }
            let path = Path::new(t);
            let pulses = if path.exists() {
                let s = read_signal(path, None, Some(fs)).map_err(|e| anyhow!("{source}: {e}"))?;
                same_record(&s, &source)?;
                s
            } else {
                channel(t)?
            };
            angle_from_tacho(&pulses.samples, fs, ppr).map_err(|e| anyhow!("{source}: {e}"))?
        } else if self.estimate_speed {
            let profile = estimate_speed_profile(&signal.samples, fs, &SpeedOptions::default())
                .map_err(|e| anyhow!("{source}: {e}"))?;
            profile.angle(n, fs).map_err(|e| anyhow!("{source}: {e}"))?
        } else if let Some(rpm) = self.rpm {
            if !(rpm.is_finite() && rpm != 0.0 && rpm.abs() <= hdvib::limits::SPEED_RPM) {
                bail!("--rpm {rpm}: must be a nonzero number of revolutions per minute, at most 1e6 in size");
            }
            angle_at_constant_speed(rpm, n, fs)
        } else {
            bail!(
                "the input shaft's angle is needed: give --angle-channel C, --rpm-channel C, \
                 --tacho FILE_OR_CHANNEL --ppr N, or --rpm R (or --estimate-speed to estimate it \
                 from the record)"
            );
        };
        Ok(Shaft { angle, source })
    }
}
