//! Value checks of a [`Config`]: impossible or inconsistent values become one-line errors that
//! name the key, the value and what would be valid.

use crate::checks;
use crate::error::ConfigError;
use crate::limits;
use crate::parameters::{Body, Config, StiffnessSeries};

fn finite(key: &str, v: f64) -> Result<f64, ConfigError> {
    checks::finite(v).map_err(|e| e.at(key))
}

fn positive(key: &str, v: f64, unit: &str) -> Result<(), ConfigError> {
    checks::positive(v, unit).map_err(|e| e.at(key))
}

/// Ok if the speed `rpm` is at least [`limits::MIN_SPEED_RPM`].
fn slowest(key: &str, rpm: f64) -> Result<(), ConfigError> {
    if rpm < limits::MIN_SPEED_RPM {
        return Err(ConfigError::invalid(
            key,
            rpm,
            format!(
                "must be at least {} rpm (slower, the response period p/fn is beyond any record)",
                limits::MIN_SPEED_RPM
            ),
        ));
    }
    Ok(())
}

fn non_negative(key: &str, v: f64, unit: &str) -> Result<(), ConfigError> {
    checks::non_negative(v, unit).map_err(|e| e.at(key))
}

/// Ok if `|v| <= limit` (`unit` names the unit in the message).
fn at_most(key: &str, v: f64, limit: f64, unit: &str) -> Result<(), ConfigError> {
    if finite(key, v)?.abs() <= limit {
        Ok(())
    } else {
        Err(ConfigError::invalid(
            key,
            v,
            format!(
                "must be at most {} {unit} in magnitude (beyond any harmonic drive this model describes)",
                crate::error::number(limit)
            ),
        ))
    }
}

/// Ok if a list holds at most `max` values.
fn length_at_most(key: &str, values: &[f64], max: usize) -> Result<(), ConfigError> {
    if values.len() <= max {
        Ok(())
    } else {
        Err(ConfigError::invalid(
            key,
            format!("[{} values]", values.len()),
            format!("must hold at most {max} values (orders)"),
        ))
    }
}

fn all_finite(key: &str, values: &[f64]) -> Result<(), ConfigError> {
    for (i, &v) in values.iter().enumerate() {
        finite(&format!("{key}[{i}]"), v)?;
    }
    Ok(())
}

fn list(values: &[f64]) -> String {
    let items: Vec<String> = values.iter().map(|v| format!("{v:?}")).collect();
    format!("[{}]", items.join(", "))
}

fn same_length(key: &str, values: &[f64], expected: usize, of: &str) -> Result<(), ConfigError> {
    if values.len() == expected {
        Ok(())
    } else {
        Err(ConfigError::invalid(
            key,
            list(values),
            format!(
                "must hold {expected} values (one per order of {of}), not {}",
                values.len()
            ),
        )
        .involving(&[of.split_whitespace().next().unwrap_or(of)]))
    }
}

fn body(name: &str, b: &Body) -> Result<(), ConfigError> {
    for (key, v, unit) in [("mass", b.mass, "kg"), ("inertia", b.inertia, "kg·m²")] {
        let key = format!("{name}.{key}");
        positive(&key, v, unit)?;
        at_most(&key, v, limits::MASS, unit)?;
    }
    let units = ["N/m", "N/m", "N·m/rad"];
    for (i, &k) in b.support_stiffness.iter().enumerate() {
        let key = format!("{name}.support_stiffness[{i}]");
        positive(&key, k, units[i])?;
        at_most(&key, k, limits::STIFFNESS, units[i])?;
    }
    let units = ["N·s/m", "N·s/m", "N·m·s/rad"];
    for (i, &c) in b.support_damping.iter().enumerate() {
        let key = format!("{name}.support_damping[{i}]");
        non_negative(&key, c, units[i])?;
        at_most(&key, c, limits::DAMPING, units[i])?;
    }
    Ok(())
}

fn stiffness_series(key: &str, s: &StiffnessSeries) -> Result<(), ConfigError> {
    positive(&format!("{key}.mean"), s.mean, "N/m")?;
    at_most(&format!("{key}.mean"), s.mean, limits::STIFFNESS, "N/m")?;
    length_at_most(
        &format!("{key}.even_orders"),
        &s.even_orders,
        limits::ORDERS,
    )?;
    all_finite(&format!("{key}.even_orders"), &s.even_orders)?;
    all_finite(&format!("{key}.phases"), &s.phases)?;
    same_length(
        &format!("{key}.phases"),
        &s.phases,
        s.even_orders.len(),
        &format!("{key}.even_orders"),
    )?;
    let ripple: f64 = s.even_orders.iter().map(|a| a.abs()).sum();
    if ripple >= s.mean {
        return Err(ConfigError::invalid(
            &format!("{key}.even_orders"),
            list(&s.even_orders),
            format!(
                "amplitudes sum to {} N/m, which lets the stiffness go negative; keep their sum \
                 below the mean {key}.mean = {} N/m",
                crate::error::number(ripple),
                crate::error::number(s.mean)
            ),
        )
        .involving(&[&format!("{key}.mean")]));
    }
    Ok(())
}

/// Checks the sections of the physical model (every section but `[simulation]`).
pub(crate) fn model(c: &Config) -> Result<(), ConfigError> {
    // [drive]
    let d = &c.drive;
    if d.flexspline_teeth == 0 {
        return Err(ConfigError::invalid(
            "drive.flexspline_teeth",
            0,
            "must be >= 1",
        ));
    }
    if d.circular_spline_teeth > limits::TEETH {
        return Err(ConfigError::invalid(
            "drive.circular_spline_teeth",
            d.circular_spline_teeth,
            format!(
                "must be at most {} (the response period, and the work of averaging over it, grow with the tooth count)",
                limits::TEETH
            ),
        ));
    }
    if d.circular_spline_teeth <= d.flexspline_teeth {
        return Err(ConfigError::invalid(
            "drive.circular_spline_teeth",
            d.circular_spline_teeth,
            format!(
                "must exceed drive.flexspline_teeth = {} (a harmonic drive's circular spline has more teeth)",
                d.flexspline_teeth
            ),
        )
        .involving(&["drive.flexspline_teeth"]));
    }
    for (key, v) in [
        ("drive.pitch_diameter", d.pitch_diameter),
        ("drive.minor_semi_axis", d.minor_semi_axis),
        ("drive.major_semi_axis", d.major_semi_axis),
    ] {
        positive(key, v, "m")?;
        at_most(key, v, limits::LENGTH, "m")?;
    }
    if d.major_semi_axis <= d.minor_semi_axis {
        return Err(ConfigError::invalid(
            "drive.major_semi_axis",
            d.major_semi_axis,
            format!(
                "must exceed drive.minor_semi_axis = {} m (the wave generator's major axis a > b)",
                d.minor_semi_axis
            ),
        )
        .involving(&["drive.minor_semi_axis"]));
    }

    // [operation]
    let o = &c.operation;
    positive("operation.input_speed_rpm", o.input_speed_rpm, "rpm")?;
    slowest("operation.input_speed_rpm", o.input_speed_rpm)?;
    at_most(
        "operation.input_speed_rpm",
        o.input_speed_rpm,
        limits::SPEED_RPM,
        "rpm",
    )?;
    for (key, v) in [
        ("operation.load_torque", o.load_torque),
        ("operation.input_torque", o.input_torque),
    ] {
        finite(key, v)?;
        at_most(key, v, limits::TORQUE, "N·m")?;
    }
    non_negative("operation.output_inertia", o.output_inertia, "kg·m²")?;
    if !o.load_table.is_empty() {
        let points: Vec<(f64, f64)> = o.load_table.iter().map(|p| (p[0], p[1])).collect();
        crate::excitation::TimeTable::new(&points)
            .map_err(|e| ConfigError::invalid("operation.load_table", "[[t, N·m], ...]", e))?;
        for p in &o.load_table {
            at_most("operation.load_table", p[1], limits::TORQUE, "N·m")?;
        }
    }
    at_most("operation.output_inertia", o.output_inertia, 1e6, "kg·m²")?;
    // The speed profile's own checks (a table that rises, finite speeds, a move's times); a
    // table file is checked when it is read.
    if !matches!(o.speed, super::Speed::TableFile(_)) {
        o.speed.profile()?;
    }
    if let Some(rpm) = o.speed.constant_rpm() {
        positive("operation.speed", rpm, "rpm")?;
        slowest("operation.speed", rpm)?;
    }

    // bodies
    body("cam", &c.cam)?;
    body("flexspline", &c.flexspline)?;
    body("circular_spline", &c.circular_spline)?;

    // [mesh]
    let m = &c.mesh;
    positive("mesh.stiffness", m.stiffness, "N/m")?;
    at_most("mesh.stiffness", m.stiffness, limits::STIFFNESS, "N/m")?;
    finite("mesh.angle", m.angle)?;
    positive("mesh.radius", m.radius, "m")?;
    at_most("mesh.radius", m.radius, limits::LENGTH, "m")?;
    non_negative("mesh.damping", m.damping, "N·s/m, or a ratio")?;
    at_most("mesh.damping", m.damping, limits::DAMPING, "N·s/m")?;
    length_at_most("mesh.series", &m.series, limits::ORDERS + 1)?;
    if m.series.is_empty() {
        return Err(ConfigError::invalid(
            "mesh.series",
            "[]",
            "must hold at least the mean factor, e.g. [1.0] for a constant kfc",
        ));
    }
    all_finite("mesh.series", &m.series)?;
    all_finite("mesh.series_phase", &m.series_phase)?;
    same_length(
        "mesh.series_phase",
        &m.series_phase,
        m.series.len() - 1,
        "mesh.series after the mean",
    )?;
    let ripple: f64 = m.series[1..].iter().map(|a| a.abs()).sum();
    if m.series[0] <= ripple {
        return Err(ConfigError::invalid(
            "mesh.series",
            list(&m.series),
            format!(
                "the mean factor {} must exceed the sum of the harmonic factors {} so that kfc(t) stays positive",
                crate::error::number(m.series[0]),
                crate::error::number(ripple)
            ),
        ));
    }

    // [rollers]
    let r = &c.rollers;
    positive("rollers.effective_radius", r.effective_radius, "m")?;
    at_most(
        "rollers.effective_radius",
        r.effective_radius,
        limits::LENGTH,
        "m",
    )?;
    for (i, &cd) in r.damping.iter().enumerate() {
        let key = format!("rollers.damping[{i}]");
        non_negative(&key, cd, "N·s/m")?;
        at_most(&key, cd, limits::DAMPING, "N·s/m")?;
    }
    if r.count > limits::ROLLERS {
        return Err(ConfigError::invalid(
            "rollers.count",
            r.count,
            format!(
                "must be at most {} (a thin-wall bearing has tens of rollers)",
                limits::ROLLERS
            ),
        ));
    }
    if r.orders as usize > limits::ORDERS {
        return Err(ConfigError::invalid(
            "rollers.orders",
            r.orders,
            format!("must be at most {}", limits::ORDERS),
        ));
    }
    at_most(
        "rollers.contact_stiffness",
        r.contact_stiffness,
        limits::STIFFNESS,
        "N/m",
    )?;
    stiffness_series("rollers.x", &r.x)?;
    stiffness_series("rollers.y", &r.y)?;
    stiffness_series("rollers.tau", &r.tau)?;

    // [installation_error]
    let e = &c.installation_error;
    for (key, amps, phases) in [
        (
            "installation_error.flexspline",
            &e.flexspline,
            &e.flexspline_phase,
        ),
        (
            "installation_error.circular_spline",
            &e.circular_spline,
            &e.circular_spline_phase,
        ),
    ] {
        length_at_most(key, amps, limits::ORDERS + 1)?;
        all_finite(key, amps)?;
        for (i, &a) in amps.iter().enumerate() {
            at_most(&format!("{key}[{i}]"), a, limits::ERROR, "m")?;
        }
        let phase_key = format!("{key}_phase");
        all_finite(&phase_key, phases)?;
        same_length(
            &phase_key,
            phases,
            amps.len().saturating_sub(1),
            &format!("{key} after order 0"),
        )?;
    }
    finite("installation_error.asymmetry", e.asymmetry)?;
    for (key, ecc) in [
        (
            "installation_error.flexspline_eccentricity",
            &e.flexspline_eccentricity,
        ),
        (
            "installation_error.circular_spline_eccentricity",
            &e.circular_spline_eccentricity,
        ),
    ] {
        if let Some([ecc, theta0]) = *ecc {
            if !(ecc.is_finite() && (0.0..=limits::ERROR).contains(&ecc)) {
                return Err(ConfigError::invalid(
                    key,
                    ecc,
                    format!("[e, theta0] with e in [0, {}] m", limits::ERROR),
                ));
            }
            finite(key, theta0)?;
        }
    }

    // rollers.orbit and [[faults]]
    if let Some(orbit) = &r.orbit {
        crate::faults::validate_orbit(orbit)?;
    }
    if c.faults.len() > limits::FAULTS {
        return Err(ConfigError::invalid(
            "faults",
            c.faults.len(),
            format!("at most {} faults", limits::FAULTS),
        ));
    }
    for (i, fault) in c.faults.iter().enumerate() {
        fault.validate(i, r.orbit.as_ref())?;
    }
    crate::faults::validate_zones(&c.faults, m.zone_half_width, m.zone_centre)?;

    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parameters::Preset;

    fn err(mut f: impl FnMut(&mut Config)) -> String {
        let mut c = Config::default();
        f(&mut c);
        c.validate_model().unwrap_err().to_string()
    }

    #[test]
    fn presets_are_valid() {
        for p in Preset::ALL {
            p.config().validate_model().unwrap();
        }
    }

    #[test]
    fn impossible_values_name_key_value_and_valid_range() {
        assert_eq!(
            err(|c| c.cam.mass = -1.0),
            "cam.mass = -1: must be > 0 (kg)"
        );
        assert_eq!(
            err(|c| c.flexspline.inertia = 0.0),
            "flexspline.inertia = 0: must be > 0 (kg·m²)"
        );
        assert_eq!(
            err(|c| c.circular_spline.support_stiffness[2] = 0.0),
            "circular_spline.support_stiffness[2] = 0: must be > 0 (N·m/rad)"
        );
        assert_eq!(
            err(|c| c.cam.support_damping[0] = -3.0),
            "cam.support_damping[0] = -3: must be >= 0 (N·s/m)"
        );
        assert!(err(|c| c.drive.major_semi_axis = 0.0285)
            .starts_with("drive.major_semi_axis = 0.0285: must exceed"));
        assert!(err(|c| c.drive.circular_spline_teeth = 200)
            .starts_with("drive.circular_spline_teeth = 200: must exceed"));
        assert_eq!(
            err(|c| c.mesh.damping = -0.1),
            "mesh.damping = -0.1: must be >= 0 (N·s/m, or a ratio)"
        );
        assert_eq!(
            err(|c| c.rollers.damping[2] = -1.0),
            "rollers.damping[2] = -1: must be >= 0 (N·s/m)"
        );
        assert_eq!(
            err(|c| c.mesh.stiffness = f64::NAN),
            "mesh.stiffness = NaN: must be a finite number"
        );
        assert!(err(|c| c.mesh.series_phase.pop().map(|_| ()).unwrap())
            .starts_with("mesh.series_phase = [0.0, 0.0, 0.0]: must hold 4 values"));
        assert!(
            err(|c| c.rollers.y.even_orders[0] = 6e7).contains("lets the stiffness go negative")
        );
        assert!(
            err(|c| c.mesh.series = vec![0.1, 0.25, 0.125, 0.0625, 0.03125])
                .contains("must exceed the sum")
        );
    }
}
