//! The JSON reports of the commands, as plain values: what `hdvib modes --json` prints (and
//! `modes.json` holds), `theory.json`, `stiffness.json`, and the spectrum and peak table of
//! `hdvib spectrum`. The command line writes them and the Python package returns them, so both
//! give the same content.
//!
//! Every function only assembles JSON from what the library computed; nothing here reads or
//! writes a file.

use hdvib::contact::rollers::{FittedSeries, RollerFit, RollerForm};
use hdvib::contact::without_roundoff;
use hdvib::lines::OneSidedLine;
use hdvib::modal::{LinearModel, Mode};
use hdvib::model::StiffnessReport;
use hdvib::signal::{Peak, Spectrum};
use hdvib::theory::spectra::TheorySpectra;
use hdvib::Config;
use serde_json::{json, Map, Value};

/// A value as JSON; the types serialised here (plain structs of numbers, strings and arrays)
/// always serialise, so a failure is a bug and shows as `null`.
fn to_value(v: &impl serde::Serialize) -> Value {
    serde_json::to_value(v).unwrap_or(Value::Null)
}

/// The modal report of the time-averaged `model` and its `modes`: what `hdvib modes --json`
/// prints and `modes.json` holds. The model's fields (`masses`, `stiffness_over_mass`,
/// `damping_over_mass` as lists of rows, ...), then `hdvib_version`, `dof_names`, `units` (the
/// unit of every field) and `modes` (natural and damped frequency in Hz, damping ratio,
/// eigenvalue, complex shape, energy shares, dominant DoF, description, kind, whirl, residual).
pub fn modes(model: &LinearModel, modes: &[Mode]) -> Value {
    let mut map = match to_value(model) {
        Value::Object(map) => map,
        _ => Map::new(),
    };
    map.insert("hdvib_version".into(), json!(hdvib::VERSION));
    map.insert(
        "dof_names".into(),
        json!(model
            .dofs()
            .iter()
            .map(|d| d.name.as_str())
            .collect::<Vec<_>>()),
    );
    map.insert(
        "units".into(),
        json!({
            "masses": "kg for x and y, kg*m^2 for torsion",
            "stiffness_over_mass": "1/s^2 (mass-normalised stiffness A = <M^-1 K(t)>, rows and columns in dof_names order)",
            "damping_over_mass": "1/s (C = <M^-1 C(t)>)",
            "natural_hz": "Hz, |lambda|/(2 pi)",
            "damped_hz": "Hz, Im(lambda)/(2 pi)",
            "eigenvalues": "1/s, [re, im]",
            "shape": "complex displacement amplitudes [re, im] per DoF (m or rad), the dominant DoF 1 + 0j",
            "energy_share": "m_i |phi_i|^2 / sum, per DoF",
        }),
    );
    map.insert("modes".into(), to_value(&modes));
    Value::Object(map)
}

/// The JSON object of one one-sided line: `hz`, `amplitude`, `phase_rad`, `input_order`,
/// `output_order`, `family`, `n`, `k`.
pub fn line(l: &OneSidedLine) -> Value {
    json!({
        "hz": l.hz,
        "amplitude": l.amplitude,
        "phase_rad": l.phase_rad,
        "input_order": l.origin.input_order,
        "output_order": l.origin.output_order,
        "family": l.label.family.name(),
        "n": l.label.n,
        "k": l.label.k,
    })
}

/// What `theory.json` holds: `fn`, `fc` (Hz), `mesh_angle` (rad), the `direction`, the
/// `convention` of the lines, and `spectra`: for each spectrum (kfc, e, s, xe, f1, kwfy or kwfx,
/// c2, f2, f3) its `unit`, `meaning` and one-sided `lines` ([`line()`]).
pub fn theory(theory: &TheorySpectra) -> Value {
    let mut spectra = Map::new();
    for n in theory.named() {
        let lines = n.spectrum.one_sided();
        spectra.insert(
            n.name.to_string(),
            json!({"unit": n.unit, "meaning": n.meaning, "lines": lines.iter().map(line).collect::<Vec<_>>()}),
        );
    }
    json!({
        "hdvib_version": hdvib::VERSION,
        "fn": theory.input_hz,
        "fc": theory.output_hz,
        "mesh_angle": theory.mesh_angle,
        "direction": theory.direction.name(),
        "convention": "one-sided lines: the signal is the sum of amplitude * cos(2 pi hz t + phase_rad) (amplitude = 2|c| above 0 Hz, |c| at 0 Hz); each line sits at hz = input_order * fn + output_order * fc; family/n/k name it as `hdvib features` does (C0 = n fn + k fc, C- = n fn - (n-1) fc + k fc, C+ = n fn - (n+1) fc + k fc for even n; odd: n fn + k fc; fc: the n-th harmonic of fc)",
        "spectra": spectra,
    })
}

/// One roller form's fitted Eq. 16 series of x, y and tau (N/m; as `[rollers.x]` etc. take
/// them) and their truncation errors.
fn roller_form(fit: &RollerFit) -> Value {
    let series = |s: &FittedSeries| without_roundoff(s.to_series());
    json!({
        "x": series(&fit.x),
        "y": series(&fit.y),
        "tau": series(&fit.tau),
        "truncation_error": {"x": fit.x.truncation_error, "y": fit.y.truncation_error, "tau": fit.tau.truncation_error},
    })
}

/// What `stiffness.json` holds for `config` and its contact models' `report`: `mesh` (the
/// meshing force model's inputs, per-tooth forces, Fx1, Fy1 (N), M1 (N·m), kfc (N/m), alpha_fc
/// (rad), r_fc (m), tangential torque, and the values the config gives) and `rollers` (the
/// undeformed radius and mean deflection (m), and for both roller forms the Eq. 16 series).
pub fn stiffness(config: &Config, report: &StiffnessReport) -> Value {
    let m = &report.mesh;
    let mut forms = Map::new();
    for form in [RollerForm::Stiffness, RollerForm::Literal] {
        forms.insert(
            format!("{form:?}").to_lowercase(),
            roller_form(report.fit(form)),
        );
    }
    json!({
        "hdvib_version": hdvib::VERSION,
        "mesh": {
            "inputs": report.mesh_geometry,
            "teeth": m.teeth,
            "force_x": m.force_x, "force_y": m.force_y, "moment": m.moment,
            "stiffness": m.stiffness, "angle": m.angle, "radius": m.radius,
            "tangential_torque": m.tangential_torque,
            "given": {"stiffness": config.mesh.stiffness, "angle": config.mesh.angle, "radius": config.mesh.radius},
        },
        "rollers": {
            "undeformed_radius": report.rollers.undeformed_radius,
            "mean_deflection": report.mean_deflection,
            "forms": forms,
        },
    })
}

/// The columns of a peak table, as `peaks.csv` of `hdvib spectrum` and `hdvib analyze` holds
/// them (there rounded for print): `frequency_hz` (Hz, refined), `amplitude` (the signal's unit,
/// refined), `floor` (the local noise floor, same unit), `above_floor_db` and `prominence_db`
/// (dB).
pub fn peaks(peaks: &[Peak]) -> Value {
    let column = |f: fn(&Peak) -> f64| peaks.iter().map(f).collect::<Vec<f64>>();
    json!({
        "frequency_hz": column(|p| p.frequency),
        "amplitude": column(|p| p.amplitude),
        "floor": column(|p| p.floor),
        "above_floor_db": column(|p| p.above_floor_db),
        "prominence_db": column(|p| p.prominence_db),
    })
}

/// The spectrum `s` and its `peaks` as `hdvib spectrum` writes them (`spectrum.npy`: columns
/// `frequency_hz` and `amplitude`; `peaks.csv`), with the bin spacing `frequency_step` (Hz) and
/// the amplitude convention (a sinusoid of amplitude A reads A).
pub fn spectrum(s: &Spectrum, peak_list: &[Peak]) -> Value {
    json!({
        "frequency_hz": s.frequencies(),
        "amplitude": s.amplitude,
        "frequency_step": s.frequency_step,
        "amplitude_convention": hdvib::analysis::AMPLITUDE_CONVENTION,
        "peaks": with_widths(peaks(peak_list), s, peak_list),
    })
}

/// `table` (the [`peaks`] of `s`) with `width_bins` (each peak's full width at half amplitude,
/// bins, NaN where it cannot be read) and `wider_than_one_line` (true for a peak more than 1.25
/// times one line's width: lines the record does not resolve, read as one).
fn with_widths(mut table: Value, s: &Spectrum, peak_list: &[Peak]) -> Value {
    table["width_bins"] = json!(peak_list
        .iter()
        .map(|p| hdvib::signal::peak_width_bins(s, p).unwrap_or(f64::NAN))
        .collect::<Vec<f64>>());
    table["wider_than_one_line"] = json!(peak_list
        .iter()
        .map(|p| hdvib::signal::wider_than_one_line(s, p))
        .collect::<Vec<bool>>());
    table
}

/// The report of `hdvib indicators --shaft --json` (and of `hdvib.indicators(..., shaft=...)`):
/// the record's `indicators` with, at the top level, the gear metrics' contract keys `fm0`,
/// `fm4`, `m6a`, `m8a`, `na4`, `nb4`, `er`, `sideband_index`, `sideband_level_factor` (null
/// where undefined), and under `tsa` the average's own figures (`shaft`, `revolutions`,
/// `points_per_rev`, `rms`, `kurtosis`, `crest_factor`, `peak`, `peak_to_peak`,
/// `sideband_order`, `nb4_band`, `records`, `notes`), which would collide with the record's.
pub fn gear_indicators(
    indicators: &hdvib::analysis::IndicatorReport,
    average: &hdvib::diagnostics::tsa::ShaftTsa,
    m: &hdvib::diagnostics::gear_metrics::GearMetrics,
) -> Value {
    let mut value = to_value(indicators);
    if let Value::Object(map) = &mut value {
        for (key, v) in [
            ("fm0", m.fm0),
            ("fm4", m.fm4),
            ("m6a", m.m6a),
            ("m8a", m.m8a),
            ("na4", m.na4),
            ("nb4", m.nb4),
            ("er", m.er),
            ("sideband_index", m.sideband_index),
            ("sideband_level_factor", m.sideband_level_factor),
        ] {
            map.insert(key.to_string(), to_value(&v));
        }
        map.insert(
            "tsa".to_string(),
            json!({
                "shaft": average.shaft,
                "revolutions": average.tsa.revolutions,
                "points_per_rev": average.tsa.points_per_rev,
                "rms": m.rms,
                "kurtosis": m.kurtosis,
                "crest_factor": m.crest_factor,
                "peak": m.peak,
                "peak_to_peak": m.peak_to_peak,
                "sideband_order": m.sideband_order,
                "nb4_band": m.nb4_band,
                "records": m.records,
                "notes": m.notes,
            }),
        );
    }
    value
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reports_of_exp1_have_their_fields() {
        let config = hdvib::Preset::Exp1.config();
        let model = hdvib::Model::new(&config).unwrap();
        let linear = model.linear_model().unwrap();
        let m = modes(&linear, &linear.modes());
        assert_eq!(m["dof_names"].as_array().unwrap().len(), 9);
        assert!(!m["modes"].as_array().unwrap().is_empty());
        let t = theory(&model.theory(&Default::default()).unwrap());
        assert!(t["spectra"]["f1"]["lines"].as_array().unwrap().len() > 10);
        let s = stiffness(&config, &hdvib::model::stiffness_report(&config).unwrap());
        assert!(s["rollers"]["forms"]["stiffness"]["x"].is_object());
    }
}
