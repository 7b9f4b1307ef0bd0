//! `hdvib modes` (being written).

use anyhow::Result;
use clap::Args;

use crate::config_args::ConfigArgs;

/// Arguments of `hdvib modes`.
#[derive(Debug, Args)]
pub struct ModesArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
}

/// Runs `hdvib modes`.
pub fn run(args: &ModesArgs) -> Result<()> {
    let _ = args.config.load()?;
    anyhow::bail!("not implemented yet")
}
