//! Rpm maps of a record whose shaft speed varies (docs/model.md §17.4): the rpm-order map (the
//! order spectrum of short angle segments against their speed) and the rpm-frequency map (the
//! STFT's amplitude against each segment's speed).
//!
//! The rpm-order map resamples the record to uniform shaft angle once
//! ([`resample_to_angle`], the angle-domain kernel of docs/model.md §9.13), then cuts the
//! resampled record into segments of a fixed number of revolutions and takes the STFT of the
//! angle-domain samples ([`stft`] with the samples per revolution as the "sample rate"): each
//! column is the calibrated order spectrum of one segment (an order component of amplitude `A` on
//! a bin reads `A`), its bins `1 / revolutions` orders apart, at the segment's mean speed (its
//! revolutions over the time it took, from the angle). An order is a horizontal line of the map,
//! a resonance a hyperbola `order = 60 f / rpm`.
//!
//! The rpm-frequency map is the STFT of the record in time, each segment at its mean speed: an
//! order is a ray `f = order · rpm / 60`, a resonance a horizontal line.

use std::f64::consts::PI;

use super::vold_kalman::{check_angle, parameter};
use crate::error::brief;
use crate::signal::{
    resample_to_angle, stft, Detrend, OrderOptions, SignalError, StftOptions, StftPadding, Window,
};

/// A map of amplitudes: one column per segment (at its mean speed and time), one row per bin.
#[derive(Debug, Clone, PartialEq)]
pub struct RpmMap {
    /// Each segment's mean shaft speed, rpm (a magnitude).
    pub rpm: Vec<f64>,
    /// Each segment's centre in time, s from the first sample.
    pub time_s: Vec<f64>,
    /// The rows: orders (cycles per revolution) of an rpm-order map, Hz of an rpm-frequency map.
    pub rows: Vec<f64>,
    /// The amplitudes, `rpm.len() × rows.len()`, segment by segment: `values[c * rows.len() +
    /// r]`, the record's unit (a component of amplitude `A` on a bin reads `A`).
    pub values: Vec<f64>,
}

/// How [`rpm_order_map`] cuts the angle-domain record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RpmOrderOptions {
    /// Highest order of the map, > 0; default 20.
    pub max_order: f64,
    /// Samples per revolution of the angle grid (above `2 · max_order`); default
    /// `4 · ceil(max_order)`, at least 8 ([`OrderOptions::new`]).
    pub samples_per_rev: usize,
    /// Revolutions per segment, > 0: bins `1 / revolutions` orders apart. Default 16.
    pub revolutions: f64,
    /// Overlap of consecutive segments, a fraction in `[0, 1)`; default 0.5.
    pub overlap: f64,
    /// Window of each segment; default Hann.
    pub window: Window,
}

impl RpmOrderOptions {
    /// The defaults for orders up to `max_order`.
    pub fn new(max_order: f64) -> Self {
        RpmOrderOptions {
            max_order,
            samples_per_rev: OrderOptions::new(max_order).samples_per_rev,
            revolutions: 16.0,
            overlap: 0.5,
            window: Window::Hann,
        }
    }
}

impl Default for RpmOrderOptions {
    fn default() -> Self {
        RpmOrderOptions::new(20.0)
    }
}

/// The time at which the monotone `revs` (revolutions at each sample, non-decreasing) reaches
/// `rho`, s, by linear interpolation (clamped to the record).
fn time_at(revs: &[f64], rho: f64, sample_rate: f64) -> f64 {
    let i = revs.partition_point(|&r| r < rho);
    if i == 0 {
        return 0.0;
    }
    if i >= revs.len() {
        return (revs.len() - 1) as f64 / sample_rate;
    }
    let (a, b) = (revs[i - 1], revs[i]);
    let f = if b > a { (rho - a) / (b - a) } else { 0.0 };
    (i as f64 - 1.0 + f) / sample_rate
}

/// The rpm-order map of the record `x` (sampled at `sample_rate` Hz) whose shaft angle at every
/// sample is `angle` (rad, unwrapped, monotone), as the module docs describe.
///
/// Errors: those of [`resample_to_angle`] (for the angle, `max_order`, `samples_per_rev`);
/// [`SignalError::Parameter`] for `revolutions` not positive or longer than the resampled record,
/// or an `overlap` outside `[0, 1)`; [`SignalError::TooLarge`] from [`stft`].
pub fn rpm_order_map(
    x: &[f64],
    angle: &[f64],
    sample_rate: f64,
    options: &RpmOrderOptions,
) -> Result<RpmMap, SignalError> {
    let f = options.overlap;
    if !(f.is_finite() && (0.0..1.0).contains(&f)) {
        return Err(parameter(
            "overlap",
            brief(f),
            "the overlap must be a fraction of the segment in [0, 1)".into(),
        ));
    }
    let revolutions = options.revolutions;
    if !(revolutions.is_finite() && revolutions > 0.0) {
        return Err(parameter(
            "revolutions",
            brief(revolutions),
            "the segments must be a finite number of revolutions > 0".into(),
        ));
    }
    let mut order = OrderOptions::new(options.max_order);
    order.samples_per_rev = options.samples_per_rev;
    let resampled = resample_to_angle(x, angle, sample_rate, &order)?;
    let spr = resampled.samples_per_rev;
    let length = (revolutions * spr as f64).round();
    if length < 2.0 || length > resampled.samples.len() as f64 {
        return Err(parameter(
            "revolutions",
            brief(revolutions),
            format!(
                "a segment must hold 2 samples to the {} revolutions of the resampled record",
                brief(resampled.revolutions())
            ),
        ));
    }
    let length = length as usize;
    let overlap = ((f * length as f64).round() as usize).min(length - 1);
    let z = stft(
        &resampled.samples,
        spr as f64,
        &StftOptions {
            segment_length: length,
            overlap,
            window: options.window,
            detrend: Detrend::Mean,
            padding: StftPadding::Inside,
        },
    )?;
    let bins = ((options.max_order / z.frequency_step).floor() as usize + 1).min(z.bins);
    let direction = if angle[angle.len() - 1] >= angle[0] {
        1.0
    } else {
        -1.0
    };
    let revs: Vec<f64> = angle.iter().map(|a| direction * a / (2.0 * PI)).collect();
    let mut rpm = Vec::with_capacity(z.segments);
    let mut time_s = Vec::with_capacity(z.segments);
    for s in 0..z.segments {
        let first = resampled.start_revolution + (s * z.hop) as f64 / spr as f64;
        let last = first + (length - 1) as f64 / spr as f64;
        let (ta, tb) = (
            time_at(&revs, first, sample_rate),
            time_at(&revs, last, sample_rate),
        );
        rpm.push(if tb > ta {
            60.0 * (last - first) / (tb - ta)
        } else {
            0.0
        });
        time_s.push(0.5 * (ta + tb));
    }
    let values = (0..z.segments)
        .flat_map(|s| (0..bins).map(move |k| (s, k)))
        .map(|(s, k)| z.amplitude(s, k))
        .collect();
    Ok(RpmMap {
        rpm,
        time_s,
        rows: (0..bins).map(|k| z.frequency(k)).collect(),
        values,
    })
}

/// The rpm-frequency map of the record `x` (sampled at `sample_rate` Hz) whose shaft angle at
/// every sample is `angle` (rad): the [`stft`] with `options` (amplitudes, rows in Hz up to
/// half the sample rate), each segment at its mean speed `60 |θ(end) − θ(start)| / (2π ·
/// duration)` rpm, from its first sample to the one after its last.
///
/// Errors: those of [`stft`]; [`SignalError::Parameter`] for an angle of another length or not
/// finite.
pub fn rpm_frequency_map(
    x: &[f64],
    angle: &[f64],
    sample_rate: f64,
    options: &StftOptions,
) -> Result<RpmMap, SignalError> {
    check_angle(x, angle)?;
    let z = stft(x, sample_rate, options)?;
    let lead = match options.padding {
        StftPadding::Inside => 0isize,
        StftPadding::Scipy => (z.segment_length / 2) as isize,
    };
    let last = x.len() as isize - 1;
    let (rpm, time_s) = (0..z.segments)
        .map(|s| {
            // From the segment's first sample to the one after its last (its last at the
            // record's end): centred on the segment, as its time is.
            let a = (s as isize * z.hop as isize - lead).clamp(0, last) as usize;
            let b = (s as isize * z.hop as isize - lead + z.segment_length as isize).clamp(0, last)
                as usize;
            let rpm = if b > a {
                60.0 * (angle[b] - angle[a]).abs() * sample_rate / (2.0 * PI * (b - a) as f64)
            } else {
                0.0
            };
            (rpm, z.time(s))
        })
        .unzip();
    Ok(RpmMap {
        rpm,
        time_s,
        rows: z.frequencies(),
        values: z.amplitudes(),
    })
}
