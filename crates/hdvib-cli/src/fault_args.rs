//! `--faults FILE`: the drive's faults, whose families `features`, `analyze` and `envelope` list.

use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::Args;
use hdvib::analysis::FaultFamilies;
use hdvib::kinematics::FixedPart;

/// Where the fault families come from.
#[derive(Debug, Clone, Args)]
pub struct FaultArgs {
    /// The drive's faults: an hdvib config TOML (laid over exp1) or run (its directory or
    /// run.json) whose [[faults]] and rollers.orbit add the faults' families (tooth, crack, BPFO,
    /// BPFI, BSF, cage), each line with the channels that show it. Default: the analysed signal's own run, if it is one.
    #[arg(long, value_name = "FILE")]
    pub faults: Option<PathBuf>,
    /// Harmonics of each fault frequency listed.
    #[arg(long, value_name = "N", default_value_t = 5)]
    pub fault_harmonics: u32,
    /// Sidebands of each bearing fault harmonic's load-zone modulation, at most the 4 orders
    /// the load zone holds (docs/model.md §13.5); tooth and crack lines have none.
    #[arg(long, value_name = "K", default_value_t = 6)]
    pub fault_sidebands: u32,
}

/// Most harmonics or sidebands of the fault families.
const MOST: u32 = 1000;

impl FaultArgs {
    /// The families of the faults of `--faults` (else of the run `signal`, if it is one) on a
    /// drive of `teeth` with `fixed`; none if neither names faults.
    pub fn families(
        &self,
        signal: Option<&Path>,
        teeth: (u32, u32),
        fixed: FixedPart,
    ) -> Result<FaultFamilies> {
        for (flag, n) in [
            ("--fault-harmonics", self.fault_harmonics),
            ("--fault-sidebands", self.fault_sidebands),
        ] {
            if n > MOST {
                anyhow::bail!("{flag} {n}: at most {MOST}");
            }
        }
        let config = match (&self.faults, signal) {
            (Some(path), _) => Some(hdvib_io::read::config_of(path)?),
            (None, Some(path)) => hdvib_io::read::run_config(path)?,
            (None, None) => None,
        };
        let families = match config {
            Some(c) => hdvib::faults::families(
                &c.faults,
                c.rollers.orbit.as_ref(),
                c.rollers.count,
                (teeth, fixed),
                self.fault_harmonics,
                self.fault_sidebands,
            ),
            None => FaultFamilies::default(),
        };
        // Each flag within its limit can still multiply into too many lines, with many faults.
        families.validate()?;
        Ok(families)
    }
}
