//! The arguments that choose a configuration (`--preset`, `--config`, `--set`) and `config show`.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use hdvib::config::{self, ConfigText};
use hdvib::parameters::{Config, Preset};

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
                std::fs::read_to_string(path)
                    .with_context(|| format!("cannot read config file {}", path.display()))?,
            ),
            None => None,
        };
        let name = self.config.as_ref().map(|p| p.display().to_string());
        let file = match (&name, &text) {
            (Some(name), Some(text)) => Some(ConfigText { name, text }),
            _ => None,
        };
        Ok(config::load(preset, file, &self.overrides)?)
    }
}

/// A `run.json` manifest: hdvib's version, the command, what configuration ran (preset, config
/// file, overrides, the full config and, given `resolved`, the contact-model coefficients it
/// resolved to: derived mesh values, fitted roller series), then the fields of `rest` (an
/// object; anything else is ignored).
pub fn manifest(
    command: &str,
    args: &ConfigArgs,
    config: &Config,
    resolved: Option<&Config>,
    rest: serde_json::Value,
) -> Result<serde_json::Value> {
    use serde_json::{json, Value};
    let mut m = serde_json::Map::new();
    m.insert("hdvib_version".into(), json!(hdvib::VERSION));
    m.insert("command".into(), json!(command));
    m.insert("preset".into(), json!(args.preset));
    m.insert(
        "config_file".into(),
        json!(args.config.as_ref().map(|p| p.display().to_string())),
    );
    m.insert("overrides".into(), json!(args.overrides));
    m.insert("config".into(), serde_json::to_value(config)?);
    if let Some(r) = resolved {
        m.insert(
            "resolved".into(),
            json!({
                "mesh": {
                    "source": config.mesh.source,
                    "stiffness": r.mesh.stiffness,
                    "angle": r.mesh.angle,
                    "radius": r.mesh.radius,
                },
                "rollers": {
                    "source": config.rollers.source,
                    "x": r.rollers.x,
                    "y": r.rollers.y,
                    "tau": r.rollers.tau,
                },
            }),
        );
    }
    if let Value::Object(rest) = rest {
        m.extend(rest);
    }
    Ok(Value::Object(m))
}

/// `hdvib config show`.
pub fn show(args: &ConfigArgs) -> Result<()> {
    let config = args.load()?;
    let preset = args.preset()?;
    let mut header = format!(
        "hdvib {} configuration, from preset {} ({})",
        hdvib::VERSION,
        preset.name(),
        preset.description()
    );
    if let Some(path) = &args.config {
        header.push_str(&format!("\nwith {} laid over it", path.display()));
    }
    for o in &args.overrides {
        header.push_str(&format!("\nwith --set {o}"));
    }
    header.push_str(
        "\n\nEvery key is optional in a file passed with --config: a missing key keeps the preset's value.\
         \nUnits are SI. 'Default' is the exp1 value.",
    );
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
