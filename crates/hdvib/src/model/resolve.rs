//! Resolving a config's contact models (docs/model.md §2-§3): `mesh.source = "derived"` takes
//! kfc, αfc, rfc from the meshing force model, `rollers.source = "model"` fits the Eq. 16 series
//! of kwfx, kwfy, kwfτ to the roller model. The result is the config with those numbers in place:
//! what the simulator uses, and what a run records.

use serde::Serialize;

use crate::contact::rollers::{RollerFit, RollerForm};
use crate::contact::{mesh, without_roundoff};
use crate::error::ConfigError;
use crate::parameters::{Config, InstallationError, MeshSource, RollerSource};
use crate::series::StiffnessSeries;

/// Samples over which the model's roller fit measures its truncation error (the coefficients are
/// exact whatever it is; `hdvib stiffness` reports the error at
/// [`crate::contact::rollers::DEFAULT_SAMPLES`]).
const MODEL_FIT_SAMPLES: usize = 4096;

/// The roller model of `config` (its roller set and `rollers.orders`) fitted exactly, piecewise,
/// in `form`, with the truncation error measured over `samples` points of a period.
pub fn fit_rollers(
    config: &Config,
    form: RollerForm,
    samples: usize,
) -> Result<RollerFit, ConfigError> {
    config
        .roller_set()
        .fit_piecewise(form, config.rollers.orders as usize, samples)
        .map_err(|e| ConfigError::invalid("rollers.source", "\"model\"", e.to_string()))
}

/// `config` with the derived mesh values and the fitted roller series in place (unchanged where
/// the sources are `given` and `series`): the numbers the simulator uses. [`crate::Model::new`]
/// calls it once; it is public so that a resolution can be checked on its own.
pub fn resolve(config: &Config) -> Result<Config, ConfigError> {
    let mut c = config.clone();
    let e = &mut c.installation_error;
    if let Some(ecc) = e.flexspline_eccentricity {
        (e.flexspline, e.flexspline_phase) = InstallationError::from_eccentricity(ecc);
    }
    if let Some(ecc) = e.circular_spline_eccentricity {
        (e.circular_spline, e.circular_spline_phase) = InstallationError::from_eccentricity(ecc);
    }
    if c.mesh.source == MeshSource::Derived {
        if c.operation.load_torque <= 0.0 {
            return Err(ConfigError::invalid(
                "operation.load_torque",
                c.operation.load_torque,
                "mesh.source = \"derived\" needs a load torque > 0 N·m (the mesh force scales with it)",
            ));
        }
        let m = mesh::mesh_model(&c.mesh_geometry())
            .map_err(|e| ConfigError::invalid("mesh.source", "\"derived\"", e.to_string()))?;
        (c.mesh.stiffness, c.mesh.angle, c.mesh.radius) = (m.stiffness, m.angle, m.radius);
    }
    if c.rollers.source == RollerSource::Model {
        let fit = fit_rollers(&c, c.rollers.form, MODEL_FIT_SAMPLES)?;
        for (name, series) in [("x", &fit.x), ("y", &fit.y), ("tau", &fit.tau)] {
            let ripple: f64 = series.even_orders.iter().map(|a| a.abs()).sum();
            if !(series.mean > 0.0 && ripple < series.mean) {
                let fitted = format!(
                    "the fitted kwf{name} has mean {} N/m and ripple {} N/m: not a usable \
                     stiffness",
                    crate::error::number(series.mean),
                    crate::error::number(ripple)
                );
                return Err(match c.rollers.form {
                    RollerForm::Literal => ConfigError::invalid(
                        "rollers.form",
                        "literal",
                        format!(
                            "{fitted} (the literal composition degenerates, docs/model.md §3); \
                             use \"stiffness\""
                        ),
                    ),
                    // The spring form degenerates only for a geometry that leaves the rollers
                    // unloaded: the geometry's keys are at fault, not the form.
                    RollerForm::Stiffness => ConfigError::invalid(
                        "drive.minor_semi_axis",
                        c.drive.minor_semi_axis,
                        format!(
                            "{fitted} (with drive.major_semi_axis = {} m and rollers.count = {} \
                             the rollers barely touch over part of a turn); check these and \
                             rollers.undeformed_radius",
                            crate::error::number(c.drive.major_semi_axis),
                            c.rollers.count
                        ),
                    )
                    .involving(&[
                        "drive.major_semi_axis",
                        "rollers.count",
                        "rollers.undeformed_radius",
                    ]),
                });
            }
        }
        (c.rollers.x, c.rollers.y, c.rollers.tau) = (
            without_roundoff(fit.x.to_series()),
            without_roundoff(fit.y.to_series()),
            without_roundoff(fit.tau.to_series()),
        );
    }
    Ok(c)
}

/// What the contact models resolved to, as a run manifest records it (`resolved` in `run.json`):
/// the mesh values and the roller series the model uses, with the sources they came from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Resolution {
    /// The mesh spring.
    pub mesh: ResolvedMesh,
    /// The roller springs.
    pub rollers: ResolvedRollers,
}

/// The mesh spring of a [`Resolution`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResolvedMesh {
    /// `mesh.source`.
    pub source: MeshSource,
    /// kfc, N/m.
    pub stiffness: f64,
    /// αfc, rad.
    pub angle: f64,
    /// rfc, m.
    pub radius: f64,
}

/// The roller springs of a [`Resolution`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResolvedRollers {
    /// `rollers.source`.
    pub source: RollerSource,
    /// kwfx(t), N/m.
    pub x: StiffnessSeries,
    /// kwfy(t), N/m.
    pub y: StiffnessSeries,
    /// kwfτ(t), N/m.
    pub tau: StiffnessSeries,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::rollers::DEFAULT_SAMPLES;
    use crate::parameters::Preset;

    #[test]
    fn the_model_default_reproduces_the_typed_series_to_their_digits() {
        let c = Preset::Exp1.config();
        let r = resolve(&c).unwrap();
        // The simulator issue's series were given to 4 digits: 5.004e7, 2.903e7, 1.438e5.
        let close4 = |a: f64, b: f64| (a - b).abs() <= 0.5e-3 * b.abs();
        assert!(close4(r.rollers.x.mean, 5.004e7) && close4(r.rollers.y.mean, 5.004e7));
        assert!(
            close4(r.rollers.x.even_orders[0], 2.903e7)
                && close4(r.rollers.y.even_orders[0], 2.903e7)
        );
        assert!(
            (r.rollers.x.phases[0].abs() - std::f64::consts::PI).abs() < 1e-9
                && r.rollers.y.phases[0].abs() < 1e-9
        );
        assert!(close4(r.rollers.tau.mean, 1.438e5));
        assert_eq!(r.rollers.x.even_orders.len(), 7);
        // Orders 4..14 are absent from 21 evenly spaced rollers: exact zeros after round-off.
        assert!(
            r.rollers.x.even_orders[1..].iter().all(|a| *a == 0.0),
            "{:?}",
            r.rollers.x.even_orders
        );
        let exact = fit_rollers(&c, c.rollers.form, DEFAULT_SAMPLES).unwrap();
        assert!(exact.x.even_orders[1..]
            .iter()
            .all(|a| a.abs() < 1e-15 * exact.x.mean));
        // Mesh stays as given unless derived.
        assert_eq!(r.mesh.stiffness, 241_890.0);
    }

    #[test]
    fn derived_mesh_and_literal_rollers() {
        let mut c = Preset::Exp1.config();
        c.mesh.source = MeshSource::Derived;
        let r = resolve(&c).unwrap();
        assert!(
            (r.mesh.radius - 0.030).abs() < 0.0015,
            "rfc {}",
            r.mesh.radius
        );
        assert!(r.mesh.stiffness > 1e6, "kfc {}", r.mesh.stiffness);
        c.operation.load_torque = 0.0;
        assert!(resolve(&c)
            .unwrap_err()
            .to_string()
            .starts_with("operation.load_torque = 0: mesh.source = \"derived\" needs"));
        let mut c = Preset::Exp1.config();
        c.rollers.form = RollerForm::Literal;
        let e = resolve(&c).unwrap_err().to_string();
        assert!(
            e.starts_with("rollers.form = literal: the fitted kwfx has mean"),
            "{e}"
        );
        let mut c = Preset::Exp1.config();
        c.rollers.count = 0;
        assert!(resolve(&c)
            .unwrap_err()
            .to_string()
            .contains("rollers.count: need at least 1 roller"));
        c.rollers.count = 21;
        c.rollers.undeformed_radius = Some(0.04);
        assert!(resolve(&c)
            .unwrap_err()
            .to_string()
            .contains("rollers.undeformed_radius: need R in [b, a]"));
        c.rollers.undeformed_radius = None;
        c.rollers.friction = -0.1;
        assert!(resolve(&c)
            .unwrap_err()
            .to_string()
            .contains("rollers.friction"));
        let mut c = Preset::Exp1.config();
        c.mesh.source = MeshSource::Derived;
        c.mesh.zone_half_width = 2.0;
        assert!(resolve(&c)
            .unwrap_err()
            .to_string()
            .starts_with("mesh.source = \"derived\":"));
    }
}
