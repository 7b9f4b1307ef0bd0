//! Fig. 21-22: the sidebands around the carriers swelling near the rig's 1008 Hz resonance,
//! seen in `sensor.acc` (the support forces through the housing mode, docs/model.md §14) against
//! the body channel `yf.acc`.

use super::summary::{HousingGroup, HousingPath};
use crate::model::Model;
use crate::sensor::Adc;
use crate::theory::predict::period_lines;

/// Groups up to this frequency, Hz.
const MAX_HZ: f64 = 2000.0;
/// Lines above this fraction of a record's largest are counted.
const FLOOR: f64 = 1e-9;
/// A group counts as resolved by a 24-bit ADC when it stands this far above its quantisation
/// floor.
const ABOVE_FLOOR: f64 = 10.0;
/// [`HousingPath::lift_split_order`].
const LIFT_SPLIT_ORDER: u32 = 10;

/// Per carrier group `n fn` (the lines within ±fn/2 of it, harmonics of the response period
/// only): the level of `yf` and of `sensor` (the analog `sensor.acc` of a sensor without ADC),
/// their ratio, the housing's |H| there, and whether the paper's 24-bit ADC would resolve it.
pub(super) fn housing_path(
    model: &Model,
    yf: &[f64],
    sensor: &[f64],
    duration: f64,
    response_period: f64,
) -> HousingPath {
    let fnz = model.kinematics().input_hz;
    let groups_of = |x: &[f64]| {
        let mut groups = vec![Vec::new(); (MAX_HZ / fnz) as usize + 1];
        for (hz, a) in period_lines(x, duration, FLOOR) {
            let harmonic = hz * response_period;
            let n = (hz / fnz).round() as usize;
            if (harmonic - harmonic.round()).abs() < 1e-6 && n >= 1 && n < groups.len() {
                groups[n].push(a);
            }
        }
        groups
    };
    let (gy, gs) = (groups_of(yf), groups_of(sensor));
    let rss = |v: &[f64]| v.iter().map(|a| a * a).sum::<f64>().sqrt();
    let sideband_db = |v: &[f64]| {
        let carrier = v.iter().copied().fold(0.0, f64::max);
        let rest = (v.iter().map(|a| a * a).sum::<f64>() - carrier * carrier)
            .max(0.0)
            .sqrt();
        20.0 * (rest / carrier).log10()
    };
    let housing = model.measurement().housing;
    let mut rows: Vec<(u32, f64, f64, f64, f64, f64)> = Vec::new();
    for n in 1..gy.len() {
        let (ly, ls) = (rss(&gy[n]), rss(&gs[n]));
        if ly > 0.0 && ls > 0.0 {
            let hz = n as f64 * fnz;
            rows.push((
                n as u32,
                hz,
                ly,
                ls,
                sideband_db(&gy[n]),
                sideband_db(&gs[n]),
            ));
        }
    }
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
    };
    let gain_median = median(rows.iter().map(|r| r.3 / r.2).collect());
    let frf_median = median(
        rows.iter()
            .map(|r| housing.accelerance(r.1).norm())
            .collect(),
    );
    let top_y = rows.iter().map(|r| r.2).fold(0.0, f64::max);
    let top_s = rows.iter().map(|r| r.3).fold(0.0, f64::max);
    let db = |x: f64| 20.0 * x.log10();
    let groups: Vec<HousingGroup> = rows
        .iter()
        .map(|&(order, hz, ly, ls, sy, ss)| {
            let gain_db = db(ls / ly / gain_median);
            let frf_db = db(housing.accelerance(hz).norm() / frf_median);
            HousingGroup {
                order,
                hz,
                yf_db: db(ly / top_y),
                sensor_db: db(ls / top_s),
                gain_db,
                frf_db,
                lift_minus_frf_db: gain_db - frf_db,
                yf_sideband_db: sy,
                sensor_sideband_db: ss,
                above_floor: true,
            }
        })
        .collect();
    // The ADC's error on a periodic record is periodic: its power (q/S)²/12 spread over the
    // T fs/2 harmonics of 1/T, of which a group holds fn T: a group floor of (q/S) √(fn/(3 fs)),
    // for a 24-bit ADC of the sensor's full scale and sensitivity.
    let fs = yf.len() as f64 / duration;
    let adc = Adc {
        bits: 24,
        ..model.measurement().adc()
    };
    let floor = adc.acceleration_per_count() * (fnz / (3.0 * fs)).sqrt();
    let floor_db = db(floor / top_s);
    let groups: Vec<HousingGroup> = groups
        .into_iter()
        .map(|mut g| {
            g.above_floor = g.sensor_db > floor_db + ABOVE_FLOOR;
            g
        })
        .collect();
    let peak = groups.iter().max_by(|a, b| a.gain_db.total_cmp(&b.gain_db));
    let lift_error = |low: bool| {
        groups
            .iter()
            .filter(|g| (g.order <= LIFT_SPLIT_ORDER) == low)
            .map(|g| g.lift_minus_frf_db.abs())
            .reduce(f64::max)
    };
    HousingPath {
        lift_split_order: LIFT_SPLIT_ORDER,
        lift_error_low_db: lift_error(true),
        lift_error_high_db: lift_error(false),
        adc_floor_db: floor_db,
        housing_hz: housing.frequency,
        damping_ratio: housing.damping_ratio,
        peak_gain_hz: peak.map(|g| g.hz),
        peak_gain_db: peak.map(|g| g.gain_db),
        groups,
    }
}
