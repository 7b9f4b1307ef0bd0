//! `hdvib theory` (being written).

use anyhow::Result;
use clap::Args;

use crate::config_args::ConfigArgs;

/// Arguments of `hdvib theory`.
#[derive(Debug, Args)]
pub struct TheoryArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
}

/// Runs `hdvib theory`.
pub fn run(args: &TheoryArgs) -> Result<()> {
    let _ = args.config.load()?;
    anyhow::bail!("not implemented yet")
}
