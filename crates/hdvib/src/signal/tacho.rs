//! The shaft angle at every sample of a record, for order tracking: from a tacho pulse train (or
//! its pulse times), or from a sampled speed.

use std::f64::consts::PI;

use super::error::check_signal;
use super::SignalError;

/// The times of the rising edges of a tacho pulse train `pulses` (sampled at `sample_rate` Hz),
/// s from the first sample, increasing.
///
/// The train is a 0/1, TTL-like or any two-level signal. With `lo` and `hi` its lowest and
/// highest sample, an edge is a rise through the mid level `(lo + hi) / 2`, timed by linear
/// interpolation between the two samples around the crossing (to a fraction of a sample; for an
/// ideal 0/1 train, whose edges fall between samples, the crossing is placed half-way, so the
/// time is within half a sample of the true edge). A hysteresis keeps noise on a level from
/// counting twice: after an edge, the next one counts only once the signal has fallen below
/// `lo + (hi − lo) / 4`.
///
/// Errors: [`SignalError::SampleRate`], [`SignalError::Empty`], [`SignalError::NonFinite`];
/// [`SignalError::NoPulses`] if fewer than 2 edges are found (a constant signal has none).
pub fn tacho_edges(pulses: &[f64], sample_rate: f64) -> Result<Vec<f64>, SignalError> {
    check_signal(pulses, sample_rate)?;
    let (lo, hi) = pulses
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let mid = 0.5 * (lo + hi);
    let rearm = lo + 0.25 * (hi - lo);
    let mut edges = Vec::new();
    if hi > lo {
        let mut armed = pulses[0] < mid;
        for (j, w) in pulses.windows(2).enumerate() {
            if armed && w[0] < mid && w[1] >= mid {
                let fraction = (mid - w[0]) / (w[1] - w[0]);
                edges.push((j as f64 + fraction) / sample_rate);
                armed = false;
            }
            if w[1] < rearm {
                armed = true;
            }
        }
    }
    if edges.len() < 2 {
        return Err(SignalError::NoPulses { edges: edges.len() });
    }
    Ok(edges)
}

/// The shaft angle at each of `samples` samples (at `sample_rate` Hz, from `t = 0`), rad, from
/// the times of the tacho pulses `pulse_times` (s, increasing) at `pulses_per_rev` pulses per
/// revolution.
///
/// Pulse `i` is at angle `2π i / pulses_per_rev` (angle 0 at the first pulse). Between pulses
/// the angle is the monotone piecewise-cubic Hermite interpolant of these points (PCHIP:
/// Fritsch–Carlson, the slopes at the pulses the weighted harmonic means of the adjacent mean
/// speeds, as scipy's `PchipInterpolator` takes them): it is continuous with a continuous speed,
/// never turns back, and follows a smoothly varying speed to third order in the pulse spacing.
/// Before the first pulse and after the last the angle is extrapolated at the end speed. With 2
/// pulses the angle is linear (constant speed).
///
/// Errors: [`SignalError::SampleRate`]; [`SignalError::Empty`] for `samples = 0`;
/// [`SignalError::Parameter`] for `pulses_per_rev = 0` or pulse times not finite and increasing;
/// [`SignalError::NoPulses`] for fewer than 2 pulses.
pub fn angle_from_pulse_times(
    pulse_times: &[f64],
    pulses_per_rev: u32,
    samples: usize,
    sample_rate: f64,
) -> Result<Vec<f64>, SignalError> {
    if !(sample_rate.is_finite() && sample_rate > 0.0) {
        return Err(SignalError::SampleRate(sample_rate));
    }
    if pulses_per_rev == 0 {
        return Err(SignalError::Parameter {
            name: "pulses_per_rev",
            value: "0".into(),
            expected: "a tacho gives at least 1 pulse per revolution".into(),
        });
    }
    if samples == 0 {
        return Err(SignalError::Empty);
    }
    let t = pulse_times;
    if t.len() < 2 {
        return Err(SignalError::NoPulses { edges: t.len() });
    }
    if let Some(i) = (0..t.len()).find(|&i| !t[i].is_finite() || (i > 0 && t[i] <= t[i - 1])) {
        return Err(SignalError::Parameter {
            name: "pulse_times",
            value: format!("{} at pulse {i}", t[i]),
            expected: "pulse times must be finite and increasing".into(),
        });
    }
    let step = 2.0 * PI / f64::from(pulses_per_rev);
    let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let secant: Vec<f64> = h.iter().map(|h| step / h).collect();
    let slopes = pchip_slopes(&h, &secant);
    let last = t.len() - 1;
    let angle = (0..samples)
        .map(|j| {
            let time = j as f64 / sample_rate;
            if time <= t[0] {
                return slopes[0] * (time - t[0]);
            }
            if time >= t[last] {
                return last as f64 * step + slopes[last] * (time - t[last]);
            }
            // The interval [t[i], t[i + 1]] holding `time`.
            let i = t.partition_point(|&p| p <= time) - 1;
            let u = (time - t[i]) / h[i];
            let (h00, h10, h01, h11) = (
                (1.0 + 2.0 * u) * (1.0 - u) * (1.0 - u),
                u * (1.0 - u) * (1.0 - u),
                u * u * (3.0 - 2.0 * u),
                u * u * (u - 1.0),
            );
            i as f64 * step * h00
                + h10 * h[i] * slopes[i]
                + h01 * (i + 1) as f64 * step
                + h11 * h[i] * slopes[i + 1]
        })
        .collect();
    Ok(angle)
}

/// PCHIP slopes at the nodes of intervals `h` with secants `secant` (all positive here).
fn pchip_slopes(h: &[f64], secant: &[f64]) -> Vec<f64> {
    let n = h.len();
    if n == 1 {
        return vec![secant[0]; 2];
    }
    let mut d = vec![0.0; n + 1];
    for i in 1..n {
        let (w1, w2) = (2.0 * h[i] + h[i - 1], h[i] + 2.0 * h[i - 1]);
        d[i] = (w1 + w2) / (w1 / secant[i - 1] + w2 / secant[i]);
    }
    d[0] = edge_slope(h[0], h[1], secant[0], secant[1]);
    d[n] = edge_slope(h[n - 1], h[n - 2], secant[n - 1], secant[n - 2]);
    d
}

/// The one-sided three-point end slope of PCHIP, kept shape preserving (scipy's `_edge_case`).
fn edge_slope(h0: f64, h1: f64, m0: f64, m1: f64) -> f64 {
    let d = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
    if d.signum() != m0.signum() {
        0.0
    } else if m0.signum() != m1.signum() && d.abs() > 3.0 * m0.abs() {
        3.0 * m0
    } else {
        d
    }
}

/// The shaft angle at every sample of a tacho pulse train `pulses` (sampled at `sample_rate` Hz)
/// with `pulses_per_rev` pulses per revolution, rad: [`tacho_edges`], then
/// [`angle_from_pulse_times`] (angle 0 at the first rising edge).
///
/// For an ideal 0/1 train the edge times are within half a sample, so the angle is within
/// `π f_max / sample_rate` rad (half a sample at the top speed `f_max` rev/s) at the pulses, and
/// within 1.5 times that between them (the interpolant's slopes come from the jittered pulse
/// intervals; 1.1 times in the tests). Edges that rise over a few samples are timed far better
/// (1e-3 rad in the tests, with 1 % noise on the levels).
///
/// Errors: those of the two.
pub fn angle_from_tacho(
    pulses: &[f64],
    sample_rate: f64,
    pulses_per_rev: u32,
) -> Result<Vec<f64>, SignalError> {
    let edges = tacho_edges(pulses, sample_rate)?;
    angle_from_pulse_times(&edges, pulses_per_rev, pulses.len(), sample_rate)
}

/// The shaft angle at each of `samples` samples (at `sample_rate` Hz) of a shaft turning at the
/// constant speed `rpm` (revolutions per minute), rad: `2π · rpm/60 · j / sample_rate`, 0 at the
/// first sample. The caller checks the speed (finite, nonzero).
pub fn angle_at_constant_speed(rpm: f64, samples: usize, sample_rate: f64) -> Vec<f64> {
    (0..samples)
        .map(|j| 2.0 * PI * rpm / 60.0 * j as f64 / sample_rate)
        .collect()
}

/// The shaft angle at every sample of a sampled speed `rpm` (revolutions per minute, sampled at
/// `sample_rate` Hz), rad: the trapezoidal integral of `2π · rpm / 60` from 0 at the first
/// sample (exact for a speed linear between samples).
///
/// Errors: [`SignalError::SampleRate`], [`SignalError::Empty`], [`SignalError::NonFinite`].
pub fn angle_from_speed(rpm: &[f64], sample_rate: f64) -> Result<Vec<f64>, SignalError> {
    check_signal(rpm, sample_rate)?;
    let scale = 2.0 * PI / 60.0 / sample_rate / 2.0;
    let mut angle = Vec::with_capacity(rpm.len());
    let mut total = 0.0;
    angle.push(total);
    for w in rpm.windows(2) {
        total += (w[0] + w[1]) * scale;
        angle.push(total);
    }
    Ok(angle)
}
