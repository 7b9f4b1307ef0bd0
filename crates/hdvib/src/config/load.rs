//! Building a [`Config`]: a preset, a TOML file laid over it, then the `--set` overrides; where
//! each value came from, for the errors; and the refusal of keys the config's choices leave
//! unused.

use std::collections::BTreeSet;

use toml::{Table, Value};

use super::overrides::apply_override;
use super::validate::validate;
use super::{dotted, lookup, to_table};
use crate::error::ConfigError;
use crate::parameters::{Config, Preset};

/// Where a value in the merged table came from, for error messages.
struct Origins {
    /// Name of the file laid over the preset, if any.
    file: Option<String>,
    /// The preset's name.
    preset: &'static str,
    /// Keys set with `--set`.
    overrides: BTreeSet<String>,
    /// Keys set by the file.
    file_keys: BTreeSet<String>,
}

impl Origins {
    /// Where the user set `key` (or a key above or below it): `--set` or the file; `None` if
    /// the preset's value stands.
    fn user_source(&self, key: &str) -> Option<String> {
        // `a.b` covers `a.b.c` and `a.b[0]`, and is covered by `a`.
        let below = |inner: &str, outer: &str| {
            inner
                .strip_prefix(outer)
                .is_some_and(|rest| rest.starts_with('.') || rest.starts_with('['))
        };
        let covers = |set: &BTreeSet<String>| {
            set.iter()
                .any(|k| key == k || below(key, k) || below(k, key))
        };
        if covers(&self.overrides) {
            Some("--set".to_string())
        } else if let (Some(f), true) = (&self.file, covers(&self.file_keys)) {
            Some(f.clone())
        } else {
            None
        }
    }

    /// Where `key`'s value came from: the user's source, else the file (the config as a whole),
    /// else the preset.
    fn source_of(&self, key: &str) -> String {
        if let Some(s) = self.user_source(key) {
            s
        } else if let Some(f) = &self.file {
            f.clone()
        } else {
            format!("preset {}", self.preset)
        }
    }
}

/// A config file's text and the name to report in errors (usually its path).
#[derive(Debug, Clone, Copy)]
pub struct ConfigText<'a> {
    /// Name used in error messages.
    pub name: &'a str,
    /// TOML text.
    pub text: &'a str,
}

fn parse_table(name: &str, text: &str) -> Result<Table, ConfigError> {
    text.parse::<Table>().map_err(|e| {
        let (line, column) = e
            .span()
            .map(|s| line_column(text, s.start))
            .unwrap_or((1, 1));
        ConfigError::Syntax {
            source_name: name.to_string(),
            line,
            column,
            message: e.message().trim().lines().collect::<Vec<_>>().join("; "),
        }
    })
}

fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

fn merge(base: &mut Table, over: Table, prefix: &str, keys: &mut BTreeSet<String>) {
    for (k, v) in over {
        let path = dotted(prefix, &k);
        match (base.get_mut(&k), v) {
            (Some(Value::Table(b)), Value::Table(o)) => merge(b, o, &path, keys),
            (_, v) => {
                keys.insert(path);
                base.insert(k, v);
            }
        }
    }
}

/// Builds a config: the `preset`, with `file` laid over it (any subset of keys), then each
/// `key=value` of `overrides`, then checks the result ([`validate`]) and that no key the user set
/// is one the config's choices leave unused (a typed roller series with `rollers.source =
/// "model"`, say).
///
/// Errors name the file (or `--set`), the key and what is valid: unknown keys, wrong types,
/// syntax errors, impossible values and ignored keys.
pub fn load(
    preset: Preset,
    file: Option<ConfigText<'_>>,
    overrides: &[String],
) -> Result<Config, ConfigError> {
    let (config, table, origins) = merged(preset, file, overrides)?;
    // An ignored key first: a value the user set for nothing explains more than its check.
    check_unused(&config, &table, &to_table(&preset.config()), &origins)?;
    validate(&config)
        .map_err(|e| e.from_source(|key| origins.user_source(key), |key| origins.source_of(key)))?;
    Ok(config)
}

/// As [`load`], without the value checks of [`validate`] and the check of unused keys.
pub fn load_unvalidated(
    preset: Preset,
    file: Option<ConfigText<'_>>,
    overrides: &[String],
) -> Result<Config, ConfigError> {
    Ok(merged(preset, file, overrides)?.0)
}

/// The preset with the file and the overrides laid over it: the config, its table, and where
/// each set key came from.
fn merged(
    preset: Preset,
    file: Option<ConfigText<'_>>,
    overrides: &[String],
) -> Result<(Config, Table, Origins), ConfigError> {
    let mut table = to_table(&preset.config());
    let mut origins = Origins {
        file: file.map(|f| f.name.to_string()),
        preset: preset.name(),
        overrides: BTreeSet::new(),
        file_keys: BTreeSet::new(),
    };
    if let Some(f) = file {
        let over = parse_table(f.name, f.text)?;
        merge(&mut table, over, "", &mut origins.file_keys);
    }
    for o in overrides {
        let key = apply_override(&mut table, o)?;
        origins.overrides.insert(key);
    }
    let config = serde_path_to_error::deserialize::<_, Config>(Value::Table(table.clone()))
        .map_err(|e| {
            let key = e.path().to_string();
            ConfigError::Key {
                source_name: origins.source_of(&key),
                key,
                // The first line: later ones repeat the path ("in `drive`").
                message: e
                    .into_inner()
                    .to_string()
                    .lines()
                    .next()
                    .unwrap_or_default()
                    .to_string(),
            }
        })?;
    Ok((config, table, origins))
}

/// The keys (dotted prefixes) that the choices of `c` leave unused, each with the choice and
/// what to do instead.
fn unused_keys(c: &Config) -> Vec<(&'static str, &'static str)> {
    use crate::parameters::{MeshSource, Method, RollerSource};
    let mut out = Vec::new();
    let mut add = |keys: &[&'static str], why: &'static str| {
        out.extend(keys.iter().map(|k| (*k, why)));
    };
    // The faults use the roller data and the zone geometry whatever the sources.
    let faults = !c.faults.is_empty();
    let e = &c.installation_error;
    if e.flexspline_eccentricity.is_some() {
        add(
            &[
                "installation_error.flexspline",
                "installation_error.flexspline_phase",
            ],
            "installation_error.flexspline_eccentricity gives the flexspline's error from its \
             eccentricity (paper Eq. 18); remove it to use typed coefficients",
        );
    }
    if e.circular_spline_eccentricity.is_some() {
        add(
            &[
                "installation_error.circular_spline",
                "installation_error.circular_spline_phase",
            ],
            "installation_error.circular_spline_eccentricity gives the circular spline's error \
             from its eccentricity (paper Eq. 18); remove it to use typed coefficients",
        );
    }
    match c.rollers.source {
        RollerSource::Series if faults => {}
        RollerSource::Model => add(
            &["rollers.x", "rollers.y", "rollers.tau"],
            "rollers.source = \"model\" fits the series to the roller model; set \
             rollers.source = \"series\" to use typed series",
        ),
        RollerSource::Series => add(
            &[
                "rollers.count",
                "rollers.first_angle",
                "rollers.contact_stiffness",
                "rollers.friction",
                "rollers.undeformed_radius",
                "rollers.form",
                "rollers.orders",
            ],
            "rollers.source = \"series\" uses the typed series; set rollers.source = \
             \"model\" to fit them to the roller model",
        ),
    }
    match c.mesh.source {
        MeshSource::Given if faults => add(
            &[
                "mesh.tooth_width",
                "mesh.pressure_angle",
                "mesh.reference_deflection",
            ],
            "mesh.source = \"given\" uses the printed kfc, alpha_fc, r_fc (the faults use only \
             the zones' centre and half-width); set mesh.source = \"derived\" to derive them from \
             the zone geometry",
        ),
        MeshSource::Given => add(
            &[
                "mesh.zone_centre",
                "mesh.zone_half_width",
                "mesh.tooth_width",
                "mesh.pressure_angle",
                "mesh.reference_deflection",
            ],
            "mesh.source = \"given\" uses the printed kfc, alpha_fc, r_fc; set mesh.source = \
             \"derived\" to derive them from the zone geometry",
        ),
        MeshSource::Derived => add(
            &["mesh.stiffness", "mesh.angle", "mesh.radius"],
            "mesh.source = \"derived\" replaces them by the meshing force model's; set \
             mesh.source = \"given\" to use them",
        ),
    }
    match c.simulation.method {
        Method::Rk4 => add(
            &[
                "simulation.rtol",
                "simulation.atol",
                "simulation.abm6_substeps",
                "simulation.eabm6_substeps",
            ],
            "simulation.method = \"rk4\" has fixed steps, set by substeps; set method = \
             \"dopri5\" to use tolerances, \"abm6\" or \"eabm6\" to use their substeps",
        ),
        Method::Abm6 => add(
            &[
                "simulation.rtol",
                "simulation.atol",
                "simulation.substeps",
                "simulation.eabm6_substeps",
            ],
            "simulation.method = \"abm6\" has fixed steps, set by abm6_substeps; set method = \
             \"dopri5\" to use tolerances, \"rk4\" or \"eabm6\" to use their substeps",
        ),
        Method::Eabm6 => add(
            &[
                "simulation.rtol",
                "simulation.atol",
                "simulation.substeps",
                "simulation.abm6_substeps",
            ],
            "simulation.method = \"eabm6\" has fixed steps, set by eabm6_substeps; set method = \
             \"dopri5\" to use tolerances, \"rk4\" or \"abm6\" to use their substeps",
        ),
        Method::Dopri5 => add(
            &[
                "simulation.substeps",
                "simulation.abm6_substeps",
                "simulation.eabm6_substeps",
            ],
            "simulation.method = \"dopri5\" chooses its steps; set method = \"rk4\", \
             \"abm6\" or \"eabm6\" to use fixed steps",
        ),
    }
    if c.simulation.duration.is_some() {
        add(
            &["simulation.periods"],
            "simulation.duration sets the record length; remove it to use periods",
        );
    }
    out
}

/// Refuses a key the user set (in the file or with `--set`) to a value other than the preset's
/// when the config's choices leave it unused: a silent no-op would mislead.
fn check_unused(
    config: &Config,
    table: &Table,
    preset: &Table,
    origins: &Origins,
) -> Result<(), ConfigError> {
    let unused = unused_keys(config);
    for key in origins.file_keys.iter().chain(&origins.overrides) {
        let Some((_, why)) = unused
            .iter()
            .find(|(k, _)| key == k || key.starts_with(&format!("{k}.")))
        else {
            continue;
        };
        if lookup(table, key) != lookup(preset, key) {
            return Err(ConfigError::Key {
                source_name: origins.source_of(key),
                key: key.clone(),
                message: format!("is ignored: {why}"),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parameters::{LoadKind, Method};

    #[test]
    fn file_over_preset_then_overrides() {
        let file = "[operation]\ninput_speed_rpm = 4000\n[simulation]\nmethod = \"dopri5\"\n";
        let c = load(
            Preset::Exp3,
            Some(ConfigText {
                name: "my.toml",
                text: file,
            }),
            &[
                "operation.load=none".into(),
                "mesh.series=[1.0]".into(),
                "mesh.series_phase=[]".into(),
            ],
        )
        .unwrap();
        assert_eq!(c.drive.flexspline_teeth, 100);
        assert_eq!(c.operation.input_speed_rpm, 4000.0);
        assert_eq!(c.operation.load, LoadKind::None);
        assert_eq!(c.simulation.method, Method::Dopri5);
        assert_eq!(c.mesh.series, vec![1.0]);
    }

    fn load_err(file: Option<&str>, sets: &[&str]) -> String {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        load(
            Preset::Exp1,
            file.map(|text| ConfigText {
                name: "bad.toml",
                text,
            }),
            &sets,
        )
        .unwrap_err()
        .to_string()
    }

    #[test]
    fn errors_name_file_key_and_what_is_valid() {
        let e = load_err(Some("[mesh]\nstifness = 3e5\n"), &[]);
        assert!(
            e.starts_with(
                "bad.toml: key `mesh.stifness`: unknown field `stifness`, expected one of"
            ),
            "{e}"
        );
        let e = load_err(Some("[mesh]\nstiffness = \"big\"\n"), &[]);
        assert!(
            e.starts_with(
                "bad.toml: key `mesh.stiffness`: invalid type: string \"big\", expected f64"
            ),
            "{e}"
        );
        let e = load_err(Some("[simulation]\nperiods = 2.5\n"), &[]);
        assert!(
            e.contains(
                "key `simulation.periods`: invalid type: floating point `2.5`, expected u32"
            ),
            "{e}"
        );
        let e = load_err(Some("[mesh\nstiffness = 1"), &[]);
        assert!(
            e.starts_with("bad.toml: TOML syntax error at line 1, column"),
            "{e}"
        );
        assert!(!e.contains('\n'), "one line: {e}");
        let e = load_err(None, &["operation.load=sometimes"]);
        assert!(e.starts_with("--set: key `operation.load`: unknown variant `sometimes`, expected one of `cyclic`, `constant`, `none`"), "{e}");
        let e = load_err(None, &["cam.mass"]);
        assert!(
            e.starts_with("--set \"cam.mass\": expected key=value"),
            "{e}"
        );
        let e = load_err(None, &["cam.mass.x=1"]);
        assert!(e.contains("cam.mass is a value, not a section"), "{e}");
        let e = load_err(None, &["nonsense.key=1"]);
        assert!(
            e.starts_with("--set: key `nonsense`: unknown field `nonsense`"),
            "{e}"
        );
        // Value errors name where the value came from, and print numbers short.
        let e = load_err(None, &["cam.mass=-2"]);
        assert_eq!(e, "--set: cam.mass = -2: must be > 0 (kg)");
        let e = load_err(Some("[cam]\nmass = -1e300\n"), &[]);
        assert_eq!(e, "bad.toml: cam.mass = -1e300: must be > 0 (kg)");
        let e = load_err(None, &["cam.support_stiffness=[1, 2]"]);
        assert!(
            e.contains(
                "key `cam.support_stiffness`: invalid length 2, expected an array of length 3"
            ),
            "{e}"
        );
        // A check that compares two keys names the source of the one the user set (found by
        // the fuzz suite: a --set mean was reported as the preset's amplitudes).
        let e = load_err(None, &["rollers.source=series", "rollers.x.mean=1e-254"]);
        assert!(
            e.starts_with("--set: rollers.x.even_orders = [29030000.0]: amplitudes sum to 2.903e7")
                && e.ends_with("below the mean rollers.x.mean = 1e-254 N/m"),
            "{e}"
        );
        let e = load_err(None, &["drive.minor_semi_axis=0.04"]);
        assert!(
            e.starts_with(
                "--set: drive.major_semi_axis = 0.031: must exceed drive.minor_semi_axis = 0.04"
            ),
            "{e}"
        );
        let e = load_err(None, &["drive.flexspline_teeth=300"]);
        assert!(
            e.starts_with("--set: drive.circular_spline_teeth = 202"),
            "{e}"
        );
        // A value inside a list the user set is theirs too.
        let e = load_err(None, &["rollers.tau.phases=[[1]]"]);
        assert!(e.starts_with("--set: key `rollers.tau.phases[0]`"), "{e}");
    }

    #[test]
    fn keys_the_choices_leave_unused_are_refused_when_changed() {
        let e = load_err(None, &["rollers.x.mean=9e7"]);
        assert!(
            e.starts_with("--set: key `rollers.x.mean`: is ignored: rollers.source = \"model\""),
            "{e}"
        );
        let e = load_err(Some("[mesh]\nzone_centre = 0.3\n"), &[]);
        assert!(
            e.starts_with("bad.toml: key `mesh.zone_centre`: is ignored: mesh.source = \"given\""),
            "{e}"
        );
        let e = load_err(None, &["simulation.rtol=1e-6"]);
        assert!(
            e.contains("simulation.method = \"eabm6\" has fixed steps"),
            "{e}"
        );
        let e = load_err(None, &["simulation.duration=1.0", "simulation.periods=3"]);
        assert!(e.contains("key `simulation.periods`: is ignored"), "{e}");
        // Used once the choice is made, and silent when the value is the preset's.
        let ok = |sets: &[&str]| {
            let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
            load(Preset::Exp1, None, &sets).unwrap()
        };
        let c = ok(&["rollers.source=series", "rollers.x.mean=9e7"]);
        assert_eq!(c.rollers.x.mean, 9e7);
        ok(&["rollers.x.mean=5.004e7", "simulation.rtol=1e-9"]);
        ok(&["mesh.source=derived", "mesh.zone_centre=0.2"]);
        ok(&["simulation.method=dopri5", "simulation.rtol=1e-6"]);
    }
}
