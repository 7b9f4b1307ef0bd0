//! What the model says the carriers come from: exp1's exact periodic yf acceleration (the
//! harmonic balance, docs/model.md §6.4) with sources of excitation removed one at a time, its
//! lines sorted into the carrier families and the rest.

use super::summary::CarrierOrigin;
use super::{Observer, ReproduceError};
use crate::dof::Dof;
use crate::features::{feature_lines, Family, FeatureOptions};
use crate::model::Model;
use crate::parameters::Config;
use crate::theory::predict::{period_lines, SteadyStateOptions};

/// Carriers up to this order of fn are sorted (the simulated spectra's visible lines).
const MAX_ORDER: u32 = 14;
/// Lines below this fraction of the full model's largest line are rounding (−240 dB).
const FLOOR: f64 = 1e-12;

/// The cases: a name, what changes, and the change.
type Case = (&'static str, &'static str, fn(&mut Config));

fn constant_kfc(c: &mut Config) {
    // The same mean (the printed series' s0 = 1/2), no ripple: a constant load.
    let mean = c.mesh.series.first().copied().unwrap_or(1.0);
    c.mesh.series = vec![mean];
    c.mesh.series_phase.clear();
}

fn no_cs_eccentricity(c: &mut Config) {
    c.installation_error
        .circular_spline
        .iter_mut()
        .for_each(|e| *e = 0.0);
}

fn no_fs_eccentricity(c: &mut Config) {
    c.installation_error
        .flexspline
        .iter_mut()
        .for_each(|e| *e = 0.0);
}

const CASES: [Case; 4] = [
    (
        "exp1",
        "all sources (the cyclic kfc(t), both eccentricities)",
        |_| {},
    ),
    (
        "constant kfc",
        "kfc constant at its mean (mesh.series = [s0])",
        constant_kfc,
    ),
    (
        "constant kfc, no CS eccentricity",
        "kfc constant, installation_error.circular_spline = 0",
        |c| {
            constant_kfc(c);
            no_cs_eccentricity(c);
        },
    ),
    (
        "constant kfc, no FS eccentricity",
        "kfc constant, installation_error.flexspline = 0",
        |c| {
            constant_kfc(c);
            no_fs_eccentricity(c);
        },
    ),
];

/// The carriers' origin cases of `exp1`, each with its strongest line per family relative to the
/// full model's largest line (dB; `None`: no line above the rounding floor). Stops with
/// [`ReproduceError::Cancelled`] before a case when `observer` asks to.
pub(super) fn carrier_origins(
    exp1: &Model,
    observer: &dyn Observer,
) -> Result<Vec<CarrierOrigin>, ReproduceError> {
    let kinematics = *exp1.kinematics();
    let carriers = feature_lines(
        &kinematics,
        FeatureOptions {
            max_order: MAX_ORDER,
            sidebands: 0,
            mesh_harmonics: 0,
        },
    );
    let tolerance = 1e-6 * kinematics.input_hz;
    let family_of = |hz: f64| {
        carriers
            .lines
            .iter()
            .find(|l| (l.hz - hz).abs() <= tolerance)
            .map(|l| l.family)
    };
    let mut reference = None;
    let mut out = Vec::new();
    for (case, changes, change) in CASES {
        super::check(observer)?;
        let fail = |e: &dyn std::fmt::Display| ReproduceError::step("carrier origins", case, e);
        let mut config = exp1.config().clone();
        change(&mut config);
        let model = Model::new(&config).map_err(|e| fail(&e))?;
        let ss = model
            .steady_state(&SteadyStateOptions::default())
            .map_err(|e| fail(&e))?;
        let dof = ss.dof(Dof::Yf).ok_or_else(|| fail(&"yf missing"))?;
        let lines = period_lines(&ss.acceleration[dof], ss.period, 0.0);
        let largest = lines.iter().map(|l| l.1).fold(0.0, f64::max);
        let reference = *reference.get_or_insert(largest);
        let mut strongest = [0.0f64; 4];
        for &(hz, amplitude) in &lines {
            if hz <= 0.0 || amplitude <= FLOOR * reference {
                continue;
            }
            let slot = match family_of(hz) {
                Some(Family::CarrierInput) => 0,
                Some(Family::CarrierMinus) => 1,
                Some(Family::CarrierPlus) => 2,
                _ => 3,
            };
            strongest[slot] = strongest[slot].max(amplitude);
        }
        let db = |a: f64| (a > 0.0).then(|| 20.0 * (a / reference).log10());
        out.push(CarrierOrigin {
            case: case.to_string(),
            changes: changes.to_string(),
            c0_db: db(strongest[0]),
            c_minus_db: db(strongest[1]),
            c_plus_db: db(strongest[2]),
            other_db: db(strongest[3]),
        });
    }
    Ok(out)
}
