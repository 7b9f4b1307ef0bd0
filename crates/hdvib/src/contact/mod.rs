//! Contact mechanics (paper Sec. 3, MODEL.md §2-§3): the tooth meshing force model and the
//! thin-wall bearing roller model, from which the model's equivalent stiffnesses come.
//!
//! [`resolve`] turns a config's `mesh.source = "derived"` and `rollers.source = "model"` into the
//! numbers the dynamic model uses: kfc, αfc, rfc from [`mesh::mesh_model`], and the Eq. 16
//! series of kwfx, kwfy, kwfτ fitted (exactly, piecewise between the rollers' switching angles)
//! to [`rollers::RollerSet`].

pub mod mesh;
pub mod rollers;

use crate::error::ConfigError;
use crate::parameters::{Config, MeshSource, RollerSource};

/// The meshing geometry of a config (used by `mesh.source = "derived"`).
pub fn mesh_geometry(c: &Config) -> mesh::MeshGeometry {
    mesh::MeshGeometry {
        torque: c.operation.load_torque,
        zone_centre: c.mesh.zone_centre,
        zone_half_width: c.mesh.zone_half_width,
        tooth_width: c.mesh.tooth_width,
        pitch_diameter: c.drive.pitch_diameter,
        pressure_angle: c.mesh.pressure_angle,
        semi_major: c.drive.major_semi_axis,
        semi_minor: c.drive.minor_semi_axis,
        flexspline_teeth: c.drive.flexspline_teeth,
        reference_deflection: c.mesh.reference_deflection,
    }
}

/// The roller set of a config (used by `rollers.source = "model"`).
pub fn roller_set(c: &Config) -> rollers::RollerSet {
    let (a, b) = (c.drive.major_semi_axis, c.drive.minor_semi_axis);
    rollers::RollerSet {
        semi_major: a,
        semi_minor: b,
        count: c.rollers.count as usize,
        first_angle: c.rollers.first_angle,
        contact_stiffness: c.rollers.contact_stiffness,
        friction: c.rollers.friction,
        undeformed_radius: c
            .rollers
            .undeformed_radius
            .unwrap_or_else(|| rollers::perimeter_preserving_radius(a, b)),
        effective_radius: c.rollers.effective_radius,
    }
}

/// Samples over which the simulator's fit measures its truncation error (the coefficients are
/// exact whatever it is; `hdvib stiffness` reports the error at [`rollers::DEFAULT_SAMPLES`]).
const SIMULATOR_FIT_SAMPLES: usize = 4096;

/// The roller model's fit of a config, exact (piecewise), with `rollers.orders` even orders and
/// its truncation error measured over `samples` points of a period.
pub fn fit_rollers_sampled(c: &Config, samples: usize) -> Result<rollers::RollerFit, ConfigError> {
    roller_set(c)
        .fit_piecewise(c.rollers.form, c.rollers.orders as usize, samples)
        .map_err(|e| ConfigError::invalid("rollers.source", "\"model\"", e.to_string()))
}

/// Relative size below which a fitted amplitude is the round-off of an exact zero: the exact
/// (piecewise) fit of evenly spaced rollers leaves orders that the model does not hold at about
/// 1e-16 of the mean (MODEL.md §3: ripple only at orders k with Nr dividing k ± 2).
pub const ROUNDOFF: f64 = 1e-12;

/// `series` with amplitudes below [`ROUNDOFF`] of its mean set to exactly 0 (and their phases),
/// so the simulator skips them.
pub fn without_roundoff(
    mut series: crate::parameters::StiffnessSeries,
) -> crate::parameters::StiffnessSeries {
    let floor = ROUNDOFF * series.mean.abs();
    for (a, p) in series.even_orders.iter_mut().zip(series.phases.iter_mut()) {
        if a.abs() < floor {
            (*a, *p) = (0.0, 0.0);
        }
    }
    series
}

/// `config` with the derived mesh values and the fitted roller series in place (unchanged where
/// the sources are `given` and `series`): the numbers the simulator uses, which a run records.
pub fn resolve(config: &Config) -> Result<Config, ConfigError> {
    let mut c = config.clone();
    if c.mesh.source == MeshSource::Derived {
        if c.operation.load_torque <= 0.0 {
            return Err(ConfigError::invalid(
                "operation.load_torque",
                c.operation.load_torque,
                "mesh.source = \"derived\" needs a load torque > 0 N·m (the mesh force scales with it)",
            ));
        }
        let m = mesh::mesh_model(&mesh_geometry(&c))
            .map_err(|e| ConfigError::invalid("mesh.source", "\"derived\"", e.to_string()))?;
        (c.mesh.stiffness, c.mesh.angle, c.mesh.radius) = (m.stiffness, m.angle, m.radius);
    }
    if c.rollers.source == RollerSource::Model {
        let fit = fit_rollers_sampled(&c, SIMULATOR_FIT_SAMPLES)?;
        for (name, series) in [("x", &fit.x), ("y", &fit.y), ("tau", &fit.tau)] {
            let ripple: f64 = series.even_orders.iter().map(|a| a.abs()).sum();
            if !(series.mean > 0.0 && ripple < series.mean) {
                return Err(ConfigError::invalid(
                    "rollers.form",
                    format!("{:?}", c.rollers.form).to_lowercase(),
                    format!(
                        "the fitted kwf{name} has mean {:e} N/m and ripple {ripple:e} N/m: not a usable stiffness \
                         (the literal composition degenerates, MODEL.md §3); use \"stiffness\"",
                        series.mean
                    ),
                ));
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

#[cfg(test)]
mod tests {
    use super::*;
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
        let exact = fit_rollers_sampled(&c, rollers::DEFAULT_SAMPLES).unwrap();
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
        c.rollers.form = rollers::RollerForm::Literal;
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
