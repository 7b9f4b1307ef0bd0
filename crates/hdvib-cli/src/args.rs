//! The argument groups that commands share: how a configuration is chosen (`--preset`,
//! `--config`, `--set`), where the outputs go (`--out`, `--force`), and `--quiet`; and the
//! `config show` and `config list` commands.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;
use hdvib::config::{self, ConfigText};
use hdvib::{Config, Model, Preset};
use hdvib_io::manifest::Provenance;
use hdvib_io::staging::Staging;

/// How a configuration is chosen: a preset, a TOML file laid over it, then single-key overrides.
#[derive(Debug, Clone, Args)]
pub struct ConfigArgs {
    /// Built-in preset to start from: exp1 (default; the paper's Sec. 5 drive at 3000 rpm), exp2
    /// (4000 rpm), exp3 (51:1), exp4 (121:1). See `hdvib config list`.
    #[arg(long, value_name = "P", default_value = "exp1")]
    pub preset: String,
    /// TOML config laid over the preset; any subset of the keys of `hdvib config show`.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Override one key, e.g. --set mesh.stiffness=3e5 --set operation.load=constant (repeatable;
    /// applied after --config).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
}

impl ConfigArgs {
    /// The preset named by `--preset`.
    pub fn preset(&self) -> Result<Preset> {
        Ok(Preset::from_name(&self.preset)?)
    }

    /// Loads and validates the configuration.
    pub fn load(&self) -> Result<Config> {
        let preset = self.preset()?;
        let text = match &self.config {
            Some(path) => Some(
                hdvib_io::text::read_text(path, hdvib_io::text::CONFIG_TEXT_LIMIT)
                    .with_context(|| format!("cannot read config file {}", path.display()))?,
            ),
            None => None,
        };
        let name = self.config.as_ref().map(|p| p.display().to_string());
        let file = match (&name, &text) {
            (Some(name), Some(text)) => Some(ConfigText { name, text }),
            _ => None,
        };
        let mut config = config::load(preset, file, &self.overrides)?;
        hdvib_io::read::resolve_speed_file(&mut config)?;
        Ok(config)
    }

    /// Loads the configuration and builds its model (validated, contact models resolved).
    pub fn model(&self) -> Result<Model> {
        Ok(Model::new(&self.load()?)?)
    }

    /// The files the configuration is read from (the `--config` file), which `--out` must not
    /// replace.
    pub fn inputs(&self) -> Vec<&Path> {
        self.config.iter().map(PathBuf::as_path).collect()
    }

    /// Where the configuration came from, as a manifest records it.
    pub fn provenance(&self) -> Provenance {
        Provenance {
            preset: self.preset.clone(),
            config_file: self.config.as_ref().map(|p| p.display().to_string()),
            overrides: self.overrides.clone(),
        }
    }
}

/// A required output directory.
#[derive(Debug, Clone, Args)]
pub struct OutArgs {
    /// Output directory (created; must be empty or absent unless --force; written atomically).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Replace an existing output of hdvib (a directory whose run.json lists everything in it as
    /// hdvib's); any other non-empty directory, the current directory, and a directory that is
    /// or holds an input of the command are refused.
    #[arg(long)]
    pub force: bool,
}

/// The input paths of a command that are given (`None` for an option left out), for
/// [`OutArgs::staging`] and [`MaybeOutArgs::staging`].
pub fn given<'a>(paths: impl IntoIterator<Item = Option<&'a Path>>) -> Vec<&'a Path> {
    paths.into_iter().flatten().collect()
}

impl OutArgs {
    /// Prepares the output directory of a command that reads `inputs` (refused if it is, or
    /// contains, one of them).
    pub fn staging(&self, inputs: &[&Path]) -> Result<Staging> {
        Ok(Staging::reading(&self.out, self.force, inputs)?)
    }
}

/// An optional output directory.
#[derive(Debug, Clone, Args)]
pub struct MaybeOutArgs {
    /// Also write the results into DIR (created; must be empty or absent unless --force; written
    /// atomically).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Replace an existing output of hdvib (a directory whose run.json lists everything in it as
    /// hdvib's); any other non-empty directory, the current directory, and a directory that is
    /// or holds an input of the command are refused.
    #[arg(long)]
    pub force: bool,
}

impl MaybeOutArgs {
    /// Prepares the output directory, if one is asked for, of a command that reads `inputs`
    /// (refused if it is, or contains, one of them).
    pub fn staging(&self, inputs: &[&Path]) -> Result<Option<Staging>> {
        Ok(self
            .out
            .as_ref()
            .map(|d| Staging::reading(d, self.force, inputs))
            .transpose()?)
    }
}

/// `--quiet`.
#[derive(Debug, Clone, Copy, Args)]
pub struct QuietArgs {
    /// Show no progress bar and print nothing on success.
    #[arg(long, short)]
    pub quiet: bool,
}

/// `hdvib config show`.
pub fn show(args: &ConfigArgs) -> Result<()> {
    let config = args.load()?;
    let preset = args.preset()?;
    let config_file = args.config.as_ref().map(|p| p.display().to_string());
    let header = config::show_header(preset, config_file.as_deref(), &args.overrides);
    crate::output::print(&config::render_commented(&config, &header))
}

/// `hdvib config list`.
pub fn list() -> Result<()> {
    let text: String = Preset::ALL
        .iter()
        .map(|p| format!("{:6} {}\n", p.name(), p.description()))
        .collect();
    crate::output::print(&text)
}
