//! One experiment of Table 5 re-run: the simulation of `yf.acc`, its spectrum matched to the
//! feature lines, the first-order theory and the exact periodic solution against it, the lines
//! the theory says are absent, the housing path; and the decoupling check of exp1.

use std::ops::ControlFlow;
use std::time::Instant;

use super::housing::housing_path;
use super::summary::*;
use super::{
    BandLines, ExperimentFigures, Observer, ReproduceError, COMPARE_RANGE_DB, ORDERS, SIDEBANDS,
};
use crate::analysis::{analyze_spectrum, spectrum_of, Analysis};
use crate::dof::{Channel, Dof, Quantity};
use crate::features::{Family, FeatureOptions};
use crate::modal::ModeKind;
use crate::model::Model;
use crate::paper::{self, REPORTED_PEAKS};
use crate::parameters::Preset;
use crate::signal::{find_peaks, PeakOptions, Window};
use crate::simulate::{Progress, SimOptions};
use crate::theory::predict::{compare_lines, period_lines, SteadyStateOptions};

/// A simulation's progress callback that stops it when `observer` asks to.
fn stop_at(observer: &dyn Observer) -> impl FnMut(Progress) -> ControlFlow<()> + '_ {
    move |_| {
        if observer.cancelled() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
}

/// Simulates, analyses and predicts one experiment of `periods` response periods: its numbers
/// and what its figures draw.
pub(super) fn experiment(
    e: &paper::Experiment,
    model: &Model,
    periods: u32,
    observer: &dyn Observer,
) -> Result<(ExperimentResult, ExperimentFigures), ReproduceError> {
    let name = e.preset.name();
    let fail = |e: &dyn std::fmt::Display| ReproduceError::step("experiment", name, e);
    let config = model.config();
    let k = *model.kinematics();
    let options = SimOptions::from(&config.simulation).with_periods(periods);
    let t = Instant::now();
    let (yf_acc, xf_acc) = (
        Channel::new(Dof::Yf, Quantity::Acceleration),
        Channel::new(Dof::Xf, Quantity::Acceleration),
    );
    // sensor.acc leaves the other channels as they are, to the bit (docs/model.md §14).
    let response = model
        .simulate(
            &options,
            &[yf_acc, xf_acc, Channel::SENSOR],
            &mut stop_at(observer),
        )
        .map_err(|e| fail(&crate::config::explain(&e)))?;
    let simulate_s = t.elapsed().as_secs_f64();
    let plan = response.plan;
    let missing = |c: Channel| fail(&format!("{c} missing"));
    let xf = response.get(xf_acc).ok_or_else(|| missing(xf_acc))?;
    let yf = response.get(yf_acc).ok_or_else(|| missing(yf_acc))?;
    let sensor = response
        .get(Channel::SENSOR)
        .ok_or_else(|| missing(Channel::SENSOR))?;
    // A synchronous record has every line on a bin: the rectangular window reads them exactly.
    let window = if plan.synchronous {
        Window::Rectangular
    } else {
        Window::Hann
    };
    let s = spectrum_of(yf, plan.sample_rate, window, None).map_err(|e| fail(&e))?;
    let peaks = find_peaks(&s, &PeakOptions::default());
    let analysis = analyze_spectrum(
        s,
        peaks,
        yf.len(),
        plan.sample_rate,
        window,
        &k,
        FeatureOptions {
            max_order: ORDERS,
            sidebands: SIDEBANDS,
            mesh_harmonics: 2,
        },
        &[],
        None,
        0.0,
    )
    .map_err(|e| fail(&e))?;

    // Theory weighted by the model.
    let t = Instant::now();
    let ss = model
        .steady_state(&SteadyStateOptions {
            sample_rate: plan.sample_rate,
            ..SteadyStateOptions::default()
        })
        .map_err(|e| fail(&e))?;
    let balance_s = t.elapsed().as_secs_f64();
    let dof = ss.dof(Dof::Yf).ok_or_else(|| fail(&"yf missing"))?;
    let measured = period_lines(yf, plan.duration, 1e-9);
    let exact = period_lines(&ss.acceleration[dof], ss.period, 1e-12);
    let first = period_lines(&ss.first_order_acceleration[dof], ss.period, 1e-12);
    let tolerance = 1e-6 * k.input_hz;
    let mut first_order = compare_lines(&first, &measured, COMPARE_RANGE_DB, tolerance);
    let f1_lines = model
        .first_order_lines(Dof::Yf, Quantity::Acceleration)
        .map_err(|e| fail(&e))?;
    let mut f1_frf = compare_lines(&f1_lines, &measured, COMPARE_RANGE_DB, tolerance);
    f1_frf.pairs.truncate(30);
    let mut exact_agreement = compare_lines(&exact, &measured, COMPARE_RANGE_DB, tolerance);
    let diff = |series: &[f64]| {
        let peak = yf.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        yf.iter()
            .enumerate()
            .map(|(i, x)| {
                let t = plan.t0 + i as f64 / plan.sample_rate;
                (x - ss.at_grid_time(series, t)).abs()
            })
            .fold(0.0, f64::max)
            / peak
    };
    let time_domain_difference = diff(&ss.acceleration[dof]);
    let first_order_time_difference = diff(&ss.first_order_acceleration[dof]);
    // Fig. 17's band around n = 4: the simulated lines with both predictions over them.
    let n4: Vec<f64> = [Family::CarrierInput, Family::CarrierPlus]
        .iter()
        .filter_map(|f| analysis.features.find(*f, 4, 0).map(|l| l.hz))
        .collect();
    let n4 = match n4[..] {
        [c0, cplus] => {
            let band = |lines: &[(f64, f64)]| -> Vec<(f64, f64)> {
                lines
                    .iter()
                    .copied()
                    .filter(|l| l.0 >= cplus - 6.5 * k.output_hz && l.0 <= c0 + 6.5 * k.output_hz)
                    .collect()
            };
            Some(BandLines {
                simulated: band(&measured),
                f1_frf: band(&f1_lines),
                exact: band(&exact),
            })
        }
        _ => None,
    };
    first_order.pairs.truncate(30);
    exact_agreement.pairs.truncate(30);

    let largest = measured
        .iter()
        .copied()
        .fold((0.0, 0.0), |m, l| if l.1 > m.1 { l } else { m });
    let rel_db = |a: f64| 20.0 * (a / largest.1).log10();
    let at = |hz: f64| -> f64 {
        analysis
            .spectrum
            .nearest_index(hz)
            .map_or(0.0, |i| analysis.spectrum.amplitude[i])
    };
    let odd = (1..=15)
        .step_by(2)
        .map(|n| at(n as f64 * k.input_hz))
        .fold(0.0, f64::max);
    let db_or_zero = |a: f64| (a > 0.0).then(|| rel_db(a));
    let nyquist = plan.sample_rate / 2.0;
    let below_nyquist = |hz: f64| (hz < nyquist).then(|| at(hz)).and_then(db_or_zero);
    let absent_lines = AbsentLines {
        mesh_db: below_nyquist(k.mesh_hz),
        mesh_above_nyquist: k.mesh_hz >= nyquist,
        mesh2_db: below_nyquist(2.0 * k.mesh_hz),
        mesh2_above_nyquist: 2.0 * k.mesh_hz >= nyquist,
        odd_order_db: db_or_zero(odd),
        largest: (largest.1, largest.0),
    };
    let resonant_band = resonant_band(model, &measured, largest.1).map_err(|e| fail(&e))?;
    let housing = housing_path(model, yf, sensor, plan.duration, plan.response_period);

    let xy_shared = shared_lines(&measured, xf, plan.duration, 40);
    let carriers = carrier_rows(e.preset, &analysis, largest.1);
    let speed_fit = speed_fit(&carriers, k.input_hz);
    let result = ExperimentResult {
        preset: name.to_string(),
        rpm: e.rpm,
        teeth: (
            config.drive.flexspline_teeth,
            config.drive.circular_spline_teeth,
        ),
        ratio: e.ratio.to_string(),
        teeth_assumed: e.teeth_assumed,
        teeth_source: e.teeth_source.to_string(),
        input_hz: k.input_hz,
        output_hz: k.output_hz,
        mesh_hz: k.mesh_hz,
        paper_input_hz: e.input_hz,
        paper_output_hz: e.output_hz,
        record: Record {
            periods,
            samples: plan.samples,
            duration_s: plan.duration,
            sample_rate: plan.sample_rate,
            settle_s: plan.t0,
            window: window.to_string(),
            synchronous: plan.synchronous,
        },
        simulate_s,
        balance_s,
        peaks: analysis.peaks.len(),
        matched: analysis.report.matched.len(),
        rejected: analysis.report.rejected.len(),
        unmatched: analysis
            .report
            .unmatched
            .iter()
            .take(10)
            .map(|u| (u.hz, rel_db(u.amplitude)))
            .collect(),
        energy_share: analysis.report.energy_share,
        strongest: strongest_lines(&analysis, 12),
        carriers,
        speed_fit,
        absent_lines,
        resonant_band,
        housing,
        theory: TheoryAgreement {
            f1_frf,
            first_order,
            exact: exact_agreement,
            iterations: ss.iterations(),
            time_domain_difference,
            first_order_time_difference,
        },
        xy_shared,
    };
    Ok((result, ExperimentFigures { analysis, n4 }))
}

/// The strongest matched peaks with their labels.
fn strongest_lines(a: &Analysis, count: usize) -> Vec<StrongLine> {
    let mut m: Vec<_> = a.report.matched.iter().collect();
    m.sort_by(|x, y| y.amplitude.total_cmp(&x.amplitude));
    m.into_iter()
        .take(count)
        .map(|m| StrongLine {
            hz: m.measured_hz,
            amplitude: m.amplitude,
            label: label(m.family, m.n, m.k),
        })
        .collect()
}

fn label(family: Family, n: u32, k: i32) -> String {
    if k == 0 {
        format!("{}({n})", family.name())
    } else {
        format!("{}({n}){k:+}", family.name())
    }
}

/// The carriers of n = 4, 8, 10: the paper's peaks where it reports them, the nominal formula,
/// and the simulated peak nearest it.
fn carrier_rows(preset: Preset, a: &Analysis, largest: f64) -> Vec<CarrierRow> {
    let mut rows = Vec::new();
    for n in [4u32, 8, 10] {
        for family in [
            Family::CarrierInput,
            Family::CarrierMinus,
            Family::CarrierPlus,
        ] {
            let Some(line) = a.features.find(family, n, 0) else {
                continue;
            };
            let paper_hz = REPORTED_PEAKS
                .iter()
                .find(|p| p.preset == preset && p.family == family && p.n == n)
                .map(|p| p.hz);
            let peak = a
                .peaks
                .iter()
                .filter(|p| (p.frequency - line.hz).abs() <= a.tolerance)
                .min_by(|x, y| {
                    (x.frequency - line.hz)
                        .abs()
                        .total_cmp(&(y.frequency - line.hz).abs())
                });
            rows.push(CarrierRow {
                family: family.name().to_string(),
                n,
                paper_hz,
                nominal_hz: line.hz,
                simulated_hz: peak.map(|p| p.frequency),
                simulated_amplitude: peak.map(|p| p.amplitude),
                simulated_relative_db: peak.map(|p| 20.0 * (p.amplitude / largest).log10()),
            });
        }
    }
    rows
}

/// Fraction of the `count` strongest of the lines `a` (within 120 dB of their largest) that are
/// lines of the record `b` too (within 80 dB of b's largest).
fn shared_lines(a: &[(f64, f64)], b: &[f64], duration: f64, count: usize) -> f64 {
    let largest = a.iter().map(|l| l.1).fold(0.0, f64::max);
    let mut la: Vec<(f64, f64)> = a.iter().copied().filter(|l| l.1 > 1e-6 * largest).collect();
    la.sort_by(|x, y| y.1.total_cmp(&x.1));
    la.truncate(count);
    let lb = period_lines(b, duration, 1e-4);
    let shared = la
        .iter()
        .filter(|l| lb.iter().any(|m| (m.0 - l.0).abs() < 1e-9 * l.0.max(1.0)))
        .count();
    shared as f64 / la.len().max(1) as f64
}

/// One period of exp1 integrated as the coupled 18-state system and as the translational one.
pub(super) fn decoupling_check(
    exp1: &Model,
    observer: &dyn Observer,
) -> Result<Decoupling, ReproduceError> {
    let fail = |e: crate::SimulateError| {
        ReproduceError::step("decoupling", "exp1", &crate::config::explain(&e))
    };
    let mut options = SimOptions::from(&exp1.config().simulation).with_periods(1);
    options.threads = 1;
    let (yf, tf) = (
        Channel::new(Dof::Yf, Quantity::Acceleration),
        Channel::new(Dof::Tf, Quantity::Acceleration),
    );
    let both = exp1
        .simulate(&options, &[yf, tf], &mut stop_at(observer))
        .map_err(fail)?;
    let alone = exp1
        .simulate(&options, &[yf], &mut stop_at(observer))
        .map_err(fail)?;
    let (a, b) = (
        both.get(yf).unwrap_or_default(),
        alone.get(yf).unwrap_or_default(),
    );
    Ok(Decoupling {
        coupled_vs_translational: a
            .iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max),
        peak: b.iter().fold(0.0, |m, x| m.max(x.abs())),
    })
}

/// The least-squares input frequency of the paper's reported peaks (each carrier is a fixed
/// multiple of fn, fc = fn / ratio), and how far the peaks sit from it; `None` where the paper
/// reports no peaks.
fn speed_fit(carriers: &[CarrierRow], input_hz: f64) -> Option<SpeedFit> {
    let reported: Vec<(f64, f64)> = carriers
        .iter()
        .filter_map(|c| {
            c.paper_hz
                .map(|p| (c.nominal_hz / input_hz, p - c.nominal_hz))
        })
        .collect();
    if reported.is_empty() {
        return None;
    }
    let lo = reported.iter().map(|r| r.1).fold(f64::INFINITY, f64::min);
    let hi = reported
        .iter()
        .map(|r| r.1)
        .fold(f64::NEG_INFINITY, f64::max);
    // paper = multiple · fitted, in the least-squares sense.
    let paper = |(m, offset): (f64, f64)| m * input_hz + offset;
    let fitted = reported.iter().map(|&r| r.0 * paper(r)).sum::<f64>()
        / reported.iter().map(|r| r.0 * r.0).sum::<f64>();
    let residual = reported
        .iter()
        .map(|&r| (paper(r) - r.0 * fitted).abs())
        .fold(0.0, f64::max);
    Some(SpeedFit {
        offsets_hz: (lo, hi),
        fitted_input_hz: fitted,
        change_percent: 100.0 * (fitted / input_hz - 1.0),
        residual_hz: residual,
        explains: residual <= 0.01,
    })
}

/// The strongest of the simulated `lines` (Hz, amplitude) between 0.9 times the lowest and 1.1
/// times the highest translational mode of `model`, relative to `largest` (dB).
fn resonant_band(
    model: &Model,
    lines: &[(f64, f64)],
    largest: f64,
) -> Result<ResonantBand, crate::modal::LinearModelError> {
    let modes = model.modes()?;
    let translational = modes
        .iter()
        .filter(|m| m.kind == ModeKind::Translational)
        .map(|m| m.natural_hz);
    let lo = translational.clone().fold(f64::INFINITY, f64::min);
    let hi = translational.fold(0.0, f64::max);
    let band_hz = (0.9 * lo, 1.1 * hi);
    let strongest = lines
        .iter()
        .filter(|l| l.0 >= band_hz.0 && l.0 <= band_hz.1 && l.1 > 0.0)
        .max_by(|a, b| a.1.total_cmp(&b.1));
    Ok(ResonantBand {
        band_hz,
        strongest_hz: strongest.map(|l| l.0),
        strongest_db: strongest.map(|l| 20.0 * (l.1 / largest).log10()),
    })
}
