//! What an hdvib run's `run.json` tells `analyze`, `envelope`, `indicators` and `orders` of the
//! drive that made the analysed record: its teeth, its fixed part, its speed and its faults,
//! used where the flags leave them out (a flag always wins). One line on stderr says which
//! values came from the run.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use hdvib::kinematics::FixedPart;
use hdvib::parameters::Speed;

use crate::fault_args::FaultArgs;
use crate::features_cmd::{parse_teeth, Fixed};

/// The drive of the run that a signal file is or belongs to.
#[derive(Debug, Clone)]
struct RunDrive {
    /// The run's manifest.
    manifest: PathBuf,
    /// `drive.flexspline_teeth`, `drive.circular_spline_teeth`.
    teeth: (u32, u32),
    /// `drive.fixed`.
    fixed: FixedPart,
    /// The constant input speed, rpm; `None` if `operation.speed` varies.
    rpm: Option<f64>,
    /// How many `[[faults]]` the run had.
    faults: usize,
    /// The channels recorded, when the signal file is the run itself (its directory or
    /// run.json), whose channels a flag can name; empty for a file beside the manifest.
    channels: Vec<String>,
}

/// The flags' defaults from the analysed file's run, and what of them was used.
#[derive(Debug)]
pub struct RunDefaults {
    file: PathBuf,
    run: Option<RunDrive>,
    taken: Vec<String>,
    /// Why what was taken is not used after all (see [`RunDefaults::not_matched`]).
    unused: Option<String>,
}

/// The name of a fixed part as `--fixed` spells it.
fn fixed_name(f: FixedPart) -> &'static str {
    match f {
        FixedPart::Flexspline => "flexspline",
        FixedPart::CircularSpline => "circular-spline",
    }
}

impl RunDefaults {
    /// The defaults of the signal `file`: none unless it is an hdvib run (its directory or
    /// run.json) or a file its run.json lists, and the manifest records a config.
    pub fn of(file: &Path) -> Result<RunDefaults> {
        let mut d = RunDefaults {
            file: file.to_path_buf(),
            run: None,
            taken: Vec::new(),
            unused: None,
        };
        let Some(manifest) = hdvib_io::read::run_manifest(file) else {
            return Ok(d);
        };
        let text = std::fs::read_to_string(&manifest)
            .with_context(|| format!("{}: cannot read", manifest.display()))?;
        let Ok(value) = serde_json::from_str::<serde_json::Value>(&text) else {
            return Ok(d);
        };
        // A manifest written by hand may record channels without a config: no defaults.
        if value.get("config").is_none() {
            return Ok(d);
        }
        let Some(config) = hdvib_io::read::run_config(file)? else {
            return Ok(d);
        };
        let is_run = file.is_dir() || manifest.as_path() == file;
        let channels = match value.get("channels").and_then(|c| c.as_array()) {
            Some(list) if is_run => list
                .iter()
                .filter_map(|c| c.get("name")?.as_str().map(str::to_string))
                .collect(),
            _ => Vec::new(),
        };
        let rpm = match &config.operation.speed {
            Speed::Constant => Some(config.operation.input_speed_rpm),
            s => s.constant_rpm(),
        };
        d.run = Some(RunDrive {
            manifest,
            teeth: (
                config.drive.flexspline_teeth,
                config.drive.circular_spline_teeth,
            ),
            fixed: config.drive.fixed,
            rpm,
            faults: config.faults.len(),
            channels,
        });
        Ok(d)
    }

    /// The tooth counts: `--teeth`'s, else the run's; `None` if neither.
    pub fn teeth(&mut self, flag: Option<&str>) -> Result<Option<(u32, u32)>> {
        if let Some(text) = flag {
            return parse_teeth(text).map(Some);
        }
        Ok(self.run.as_ref().map(|r| r.teeth).inspect(|(nf, nc)| {
            self.taken.push(format!("--teeth {nf},{nc}"));
        }))
    }

    /// The fixed part: `--fixed`'s, else the run's, else the flexspline.
    pub fn fixed(&mut self, flag: Option<Fixed>) -> FixedPart {
        if let Some(f) = flag {
            return FixedPart::from(f);
        }
        match self.run.as_ref().map(|r| r.fixed) {
            Some(f) => {
                self.taken.push(format!("--fixed {}", fixed_name(f)));
                f
            }
            None => FixedPart::Flexspline,
        }
    }

    /// The input speed, rpm: `--rpm`'s, else the run's constant speed; `None` if neither (no
    /// run, or its speed varies).
    pub fn rpm(&mut self, flag: Option<f64>) -> Option<f64> {
        if flag.is_some() {
            return flag;
        }
        self.run.as_ref().and_then(|r| r.rpm).inspect(|rpm| {
            self.taken.push(format!("--rpm {rpm}"));
        })
    }

    /// Why the run gives no value, for an error: its speed varies (`speed` true), or the file
    /// is no run.
    pub fn why_not(&self, speed: bool) -> String {
        match &self.run {
            Some(r) if speed && r.rpm.is_none() => {
                format!("{}'s operation.speed varies", r.manifest.display())
            }
            _ => format!(
                "{} is not an hdvib run whose run.json records its drive",
                self.file.display()
            ),
        }
    }

    /// Notes that the faults' families come from the run (when `--faults` is not given and the
    /// run has faults: [`FaultArgs::families`] reads them).
    pub fn faults(&mut self, args: &FaultArgs) {
        if args.faults.is_some() {
            return;
        }
        if let Some(n) = self.run.as_ref().map(|r| r.faults).filter(|n| *n > 0) {
            self.taken
                .push(format!("{n} fault{}", if n == 1 { "" } else { "s" }));
        }
    }

    /// The run's channel `name`, if the analysed file is the run itself and recorded it.
    pub fn channel(&self, name: &str) -> bool {
        self.run
            .as_ref()
            .is_some_and(|r| r.channels.iter().any(|c| c == name))
    }

    /// Records that `what` (e.g. `--angle-channel w.angle`) came from the run.
    pub fn took(&mut self, what: String) {
        self.taken.push(what);
    }

    /// Records that the drive read from the run is not matched after all, and why (e.g. the
    /// record is too short to resolve its lines).
    pub fn not_matched(&mut self, why: &str) {
        self.unused = Some(why.to_string());
    }

    /// Prints, on one line on stderr, what came from the run (nothing if nothing did).
    pub fn report(&self) {
        if let (Some(r), false) = (&self.run, self.taken.is_empty()) {
            // In one order whichever command asked: the drive, then its speed, then its faults.
            let rank = |t: &String| {
                ["--teeth", "--fixed", "--rpm", "--angle", "--rpm-channel"]
                    .iter()
                    .position(|p| t.starts_with(p))
                    .unwrap_or(9)
            };
            let mut taken = self.taken.clone();
            taken.sort_by_key(rank);
            match &self.unused {
                None => eprintln!(
                    "note: from {}: {} (flags override)",
                    r.manifest.display(),
                    taken.join(", ")
                ),
                Some(why) => eprintln!(
                    "note: the drive of {} ({}) is not matched: {why}",
                    r.manifest.display(),
                    taken.join(", ")
                ),
            }
        }
    }
}
