//! The instantaneous speed of a record without a tachometer (docs/model.md §17.3): an order's
//! ridge followed through the spectrogram with a penalty on jumps, then refined by the phase of
//! a narrow-band demodulation around it.
//!
//! ## Method
//! 1. **Spectrogram.** [`crate::signal::stft`] of the record (Hann, segments of
//!    [`SpeedOptions::segment_length`] samples, 75 % overlap, mean removed per segment), its
//!    calibrated amplitudes `A(s, k)` over the search band.
//! 2. **Ridge.** The path `k(s)` (one bin per segment) that minimises
//!    `Σ_s c(s, k(s)) + λ Σ_s (k(s) − k(s−1))²` with the cost `c(s, k) = −ln(A(s, k) / max_k
//!    A(s, k))` (nepers under the segment's strongest bin, clipped at [`COST_CEILING`]) and `λ`
//!    the jump penalty per bin² ([`SpeedOptions::jump_penalty`]). It is found exactly by
//!    dynamic programming over the time-frequency grid (Viterbi's recursion: the best cost of
//!    each bin of segment `s` from those of segment `s − 1`, then traced back), with jumps of at
//!    most `J = ⌈√(COST_CEILING / λ)⌉` bins per segment: a longer jump costs more than the worst
//!    cell. This is the formulation of ridge trackers such as MATLAB's `tfridge`/`rpmtrack`
//!    (a cost of the map plus a quadratic penalty on the change of bin), written here from that
//!    description. A frequency hint `near_hz` enters as a virtual segment before the first,
//!    at the hint's bin, jumped from with the same penalty. Each segment's bin is refined to a
//!    fraction of a bin by the parabola through the log-amplitudes of its neighbours.
//! 3. **Wrong-harmonic guard.** The failure that the CMMNO 2014 contest debriefing (Antoni et al.,
//!    "Feedback on the Surveillance 8 challenge: Vibration-based diagnosis of a Safran aircraft
//!    engine", MSSP 97, 2017) reports for tacholess trackers is to follow a strong harmonic as
//!    if it were the order asked for. The drive's carriers are the even orders `n fn` (C0,
//!    [`crate::features::Family::CarrierInput`]), the odd orders absent from a centrosymmetric
//!    drive, so a ridge on order 2 has no line at 1/2, 1/3 or 1/4 of its frequency, whereas a
//!    ridge that is really order 4 (or 6, 8) has order 2 at 1/2 (1/3, 1/4) of it. The guard
//!    reads the spectrogram along `q f(s)` for `q = 1/4, 1/3, 1/2` and moves the ridge to the
//!    smallest `q` whose path stands at least [`SpeedOptions::guard_ratio`] of the ridge's
//!    amplitude (median over the segments) and as far over the floor as a ridge must.
//! 4. **Phase refinement.** The record is demodulated by the ridge's phase,
//!    `y(t) = x(t) e^{−i Φ(t)}` with `Φ(t) = 2π ∫ f_r` (`f_r` the ridge after a running median
//!    over 5 segments, which removes single-segment excursions, linear between segment
//!    centres), low-passed by three centred moving averages of `L` samples (a zero-phase
//!    `sinc³` response, −6 dB at the bandwidth `B`: `L = 0.366 fs / B`, side lobes under −40 dB,
//!    nulls at multiples of `fs / L`). The order's instantaneous frequency is `f_r` plus the
//!    derivative of the unwrapped phase of `ȳ`: its sample-to-sample increments
//!    `arg(ȳ_{j+1} ȳ_j*)`, averaged over `L` samples with the weights `|ȳ_{j+1} ȳ_j|`, so that
//!    where two unresolved lines beat to a null (and the phase turns fast and meaninglessly)
//!    they weigh little. Its amplitude is `2 |ȳ|`.
//! 5. **Fades.** Where the followed line's amplitude falls below [`FADE_RATIO`] of its local
//!    median (two unresolved lines beating towards a null), its frequency is bridged linearly
//!    from the values on either side.
//! 6. **Speed.** `rpm = 60 f / K` at each segment centre, `K` the order followed.
//!
//! ## Accuracy
//! The ridge's bin is within half a bin of the line, so the demodulated line lies in the flat
//! part of the low-pass; the refined frequency follows the line within the bandwidth `B` (its
//! changes faster than `B` are smoothed). Lines closer to the order than `B` are not separated
//! and pull the estimate towards their power-weighted centroid: in the harmonic drive the
//! carriers C0 = 2 fn and C− = 2 fn − fc are `fc = fn / i` apart (`i` the ratio), which no record
//! shorter than one output revolution can resolve; their centroid lies within `1 / (2 i)` of
//! order 2 (0.495 % for the exp1 drive's `i = 101`), and the estimate with it. Where the two
//! beat to a null (every `1 / fc` s) the estimate swings further; bridging the fades bounds it
//! to 0.6 % (`yf.acc`) and 1.5 % (`sensor.acc`) in the exp1 run-up of the tests: a known limit
//! of following one order (docs/model.md §17.3).

use std::f64::consts::PI;

use realfft::num_complex::Complex64;
use thiserror::Error;

use crate::error::brief;
use crate::signal::{angle_from_speed, stft, Detrend, SignalError, StftOptions, Window};

/// The order of the input frequency followed when none is given: 2, the carrier C0 with n = 2
/// ([`crate::features::Family::CarrierInput`]). It is the lowest and, in the exp1 drive's
/// translations, the strongest carrier cluster (C0 and C− of n = 2 lead the order spectrum of
/// `yf.acc`), and the one whose neighbours C− and C+ lie closest to it in relative terms
/// (`(n ∓ 1) / (n i)` of its frequency): the smallest bias if they are not resolved.
pub const DEFAULT_ORDER: f64 = 2.0;

/// The ceiling of a spectrogram cell's cost, nepers under the segment's strongest bin: 9.21,
/// `ln 10⁴` (80 dB). Cells weaker than that cost the same, so noise far under the lines does not
/// steer the ridge, and a jump dearer than it is never taken.
pub const COST_CEILING: f64 = 9.210_340_371_976_184;

/// The default jump penalty, nepers per bin² of change between consecutive segments: 1. A one-bin
/// step costs as much as a line 8.7 dB weaker, a three-bin step as one 78 dB weaker; jumps are at
/// most 4 bins per segment (see [`COST_CEILING`]). A run-up moves the ridge far less (the exp1
/// run-up 1500 → 3000 rpm in 4 s: 0.25 bin per segment at order 2).
pub const DEFAULT_JUMP_PENALTY: f64 = 1.0;

/// The default guard ratio: 0.01 (−40 dB). A line at 1/2, 1/3 or 1/4 of the ridge's frequency at
/// least this strong (relative to the ridge), and as far over the floor as a ridge must stand,
/// is taken for the order asked for. 0.1 (−20 dB) was too strict for `sensor.acc` of a drive
/// with a circular-spline tooth chip: its lines at order 4 and above stand more than 20 dB over
/// order 2, and the estimate came out at twice the speed (2400 → 3000 rpm run-up: 4880 rpm at
/// the start); at 0.01 it follows order 2 within 1.5 %.
pub const DEFAULT_GUARD_RATIO: f64 = 0.01;

/// The default least prominence of a ridge over the spectrogram's floor (the median of its
/// segment's band), dB: 15. Noise alone gives paths about 11 dB over its median (the largest of
/// a few thousand Rayleigh amplitudes); a line meant to be followed stands well above.
pub const DEFAULT_MIN_PROMINENCE_DB: f64 = 15.0;

/// The default upper edge of the search band when no hint is given, Hz: 1000 (order 2 of inputs
/// up to 30 000 rpm), kept below structural resonances that would otherwise out-shine the
/// orders of an accelerometer record.
pub const DEFAULT_MAX_HZ: f64 = 1000.0;

/// The ratio of the low-pass's length to `fs / B`: `sinc³(u) = 1/2` at `u = 0.366`.
const LOWPASS_FACTOR: f64 = 0.366;

/// How the speed is tracked. `Default` takes every default below.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SpeedOptions {
    /// The order `K` of the input frequency that the ridge follows (its frequency is `K · rpm /
    /// 60` Hz). Default [`DEFAULT_ORDER`] (2: the carrier C0 with n = 2).
    pub order: Option<f64>,
    /// A frequency near which the followed order starts (Hz, at the record's start). Default
    /// none: the strongest path in the search band.
    pub near_hz: Option<f64>,
    /// The search band's lower edge, Hz. Default `near_hz / 4` with a hint, else 2 bins.
    pub min_hz: Option<f64>,
    /// The search band's upper edge, Hz. Default `4 · near_hz` with a hint, else
    /// [`DEFAULT_MAX_HZ`]; at most half the sample rate.
    pub max_hz: Option<f64>,
    /// Samples per STFT segment. Default the largest power of two not above 0.2 s of the record
    /// (8192 at 50 kHz, 0.164 s, bins 6.1 Hz): a line sweeping at `r` Hz/s stays within a bin
    /// over a segment of `T` s while `r T² < 1` (up to 37 Hz/s at 0.164 s), and bins of a few Hz
    /// separate the drive's carriers (2 fn apart) down to a few hundred rpm.
    pub segment_length: Option<usize>,
    /// The jump penalty λ, nepers per bin² (> 0). Default [`DEFAULT_JUMP_PENALTY`].
    pub jump_penalty: Option<f64>,
    /// The demodulation's bandwidth `B`, Hz: the −6 dB frequency of its low-pass. Default one bin
    /// of the STFT, `fs / segment_length`: the ridge is within half a bin of the line (so the line
    /// passes at full gain) and the speed's changes over a segment pass with it.
    pub bandwidth_hz: Option<f64>,
    /// The wrong-harmonic guard's ratio (see the module docs); `Some(0)` or a negative value
    /// turns the guard off. Default [`DEFAULT_GUARD_RATIO`].
    pub guard_ratio: Option<f64>,
    /// The least median prominence of the ridge over its segments' floor, dB. Default
    /// [`DEFAULT_MIN_PROMINENCE_DB`].
    pub min_prominence_db: Option<f64>,
    /// The STFT's window. Default Hann.
    pub window: Option<Window>,
}

/// Why a speed could not be estimated. Each renders as one line naming the problem and what would
/// be valid.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SpeedError {
    /// The record or its sample rate is not valid (empty, non-finite sample, bad rate).
    #[error("{0}")]
    Signal(#[from] SignalError),
    /// The record is shorter than the STFT needs.
    #[error(
        "the record of {samples} samples ({} s) is too short for the speed tracker's spectrogram: \
         it needs at least {needed} samples ({} s; two segments of {segment} samples), or a \
         shorter segment",
        brief(*samples as f64 / *sample_rate),
        brief(*needed as f64 / *sample_rate)
    )]
    TooShort {
        /// Record length, samples.
        samples: usize,
        /// Samples needed.
        needed: usize,
        /// Segment length, samples.
        segment: usize,
        /// Sample rate, Hz.
        sample_rate: f64,
    },
    /// A frequency asked for (the hint, the band, the ridge and its demodulation band) at or
    /// above half the sample rate.
    #[error(
        "{what} = {} Hz is at or above the Nyquist frequency {} Hz (half the sample rate): the \
         followed order must lie below it (give a lower --order or --near, or a record sampled \
         faster)",
        brief(*hz),
        brief(*nyquist)
    )]
    AboveNyquist {
        /// What: `near_hz`, `max_hz`, or the ridge with its demodulation band.
        what: &'static str,
        /// The frequency, Hz.
        hz: f64,
        /// Half the sample rate, Hz.
        nyquist: f64,
    },
    /// No ridge stands out of the spectrogram.
    #[error(
        "no ridge found in {} to {} Hz: the strongest path stands {} dB over the spectrogram's \
         floor, less than the {} dB a line needs (give --near HZ near the order's frequency, a \
         wider band, or a longer segment)",
        brief(*low_hz),
        brief(*high_hz),
        brief((*prominence_db * 10.0).round() / 10.0),
        brief(*needed_db)
    )]
    NoRidge {
        /// Search band's lower edge, Hz.
        low_hz: f64,
        /// Search band's upper edge, Hz.
        high_hz: f64,
        /// Median prominence of the best path, dB.
        prominence_db: f64,
        /// The least prominence asked for, dB.
        needed_db: f64,
    },
    /// An option out of its range.
    #[error("{name} = {value}: {expected}")]
    Parameter {
        /// The option's name, e.g. `order`.
        name: &'static str,
        /// The value, as text.
        value: String,
        /// What would be valid.
        expected: String,
    },
}

/// A speed estimated from a record ([`estimate_speed_profile`]): one value per STFT segment, at
/// its centre.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedProfile {
    /// Time of each value from the record's first sample, s (the segment centres).
    pub time_s: Vec<f64>,
    /// The input speed, revolutions per minute: `60 · order_hz / order`.
    pub rpm: Vec<f64>,
    /// The order followed, of the input frequency (after the guard, the one asked for).
    pub order: f64,
    /// The followed order's instantaneous frequency (phase-refined), Hz.
    pub order_hz: Vec<f64>,
    /// The followed order's amplitude (peak, the record's unit) from the demodulation.
    pub amplitude: Vec<f64>,
    /// The ridge's frequency before the phase refinement, Hz (parabola-refined bins).
    pub ridge_hz: Vec<f64>,
    /// Median prominence of the ridge over its segments' floor, dB.
    pub prominence_db: f64,
    /// The fraction of the first ridge's frequency the guard moved the ridge to (1/2, 1/3,
    /// 1/4), or `None` if it stayed.
    pub guard_moved: Option<f64>,
    /// The STFT segment used, samples.
    pub segment_length: usize,
    /// The STFT hop (time step of the values), samples.
    pub hop: usize,
    /// The jump penalty used, nepers per bin².
    pub jump_penalty: f64,
    /// The demodulation bandwidth used, Hz.
    pub bandwidth_hz: f64,
    /// The search band used, Hz.
    pub band_hz: [f64; 2],
    /// The sample rate of the record, Hz.
    pub sample_rate: f64,
}

impl SpeedProfile {
    /// The speed at every one of `samples` samples at `sample_rate` Hz, rpm: linear between the
    /// values, held before the first and after the last.
    pub fn rpm_at_samples(&self, samples: usize, sample_rate: f64) -> Vec<f64> {
        let mut out = Vec::with_capacity(samples);
        let mut i = 0;
        for j in 0..samples {
            let t = j as f64 / sample_rate;
            while i + 1 < self.time_s.len() && self.time_s[i + 1] <= t {
                i += 1;
            }
            out.push(interpolate(&self.time_s, &self.rpm, i, t));
        }
        out
    }

    /// The input shaft's angle at every one of `samples` samples at `sample_rate` Hz, rad, 0 at
    /// the first: [`crate::signal::angle_from_speed`] of [`SpeedProfile::rpm_at_samples`], for
    /// order tracking or time-synchronous averaging of a record without a tachometer.
    ///
    /// Errors: those of `angle_from_speed` (no samples, a bad rate).
    pub fn angle(&self, samples: usize, sample_rate: f64) -> Result<Vec<f64>, SignalError> {
        angle_from_speed(&self.rpm_at_samples(samples, sample_rate), sample_rate)
    }
}

/// `y` linear in `x` at `t`, between points `i` and `i + 1` (held outside).
fn interpolate(x: &[f64], y: &[f64], i: usize, t: f64) -> f64 {
    if x.len() == 1 || t <= x[0] {
        return y[0];
    }
    if i + 1 >= x.len() {
        return y[x.len() - 1];
    }
    let u = ((t - x[i]) / (x[i + 1] - x[i])).clamp(0.0, 1.0);
    y[i] + u * (y[i + 1] - y[i])
}

/// The default STFT segment at `sample_rate` Hz: the largest power of two not above 0.2 s (at
/// least 16 samples).
pub fn default_segment_length(sample_rate: f64) -> usize {
    let limit = (0.2 * sample_rate).max(16.0);
    let mut n = 16usize;
    while ((n * 2) as f64) <= limit {
        n *= 2;
    }
    n
}

fn parameter(name: &'static str, value: f64, expected: &str) -> SpeedError {
    SpeedError::Parameter {
        name,
        value: brief(value),
        expected: expected.into(),
    }
}

/// The instantaneous input speed of the record `x` (sampled at `sample_rate` Hz), from the ridge
/// of the order `options.order` (module docs, docs/model.md §17.3).
///
/// Errors: [`SpeedError::Signal`] (empty record, non-finite sample, bad rate),
/// [`SpeedError::TooShort`] (fewer than two segments), [`SpeedError::AboveNyquist`] (a hint or
/// band at or above half the sample rate, or the ridge's demodulation band reaching it),
/// [`SpeedError::NoRidge`], [`SpeedError::Parameter`] (order, penalty, bandwidth, band or segment
/// out of range).
pub fn estimate_speed_profile(
    x: &[f64],
    sample_rate: f64,
    options: &SpeedOptions,
) -> Result<SpeedProfile, SpeedError> {
    if !(sample_rate.is_finite() && sample_rate > 0.0) {
        return Err(SignalError::SampleRate(sample_rate).into());
    }
    if x.is_empty() {
        return Err(SignalError::Empty.into());
    }
    if let Some((index, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(SignalError::NonFinite { index, value }.into());
    }
    let nyquist = sample_rate / 2.0;
    let order = options.order.unwrap_or(DEFAULT_ORDER);
    if !(order.is_finite() && order > 0.0) {
        return Err(parameter(
            "order",
            order,
            "the order must be a finite number > 0",
        ));
    }
    let segment = options
        .segment_length
        .unwrap_or_else(|| default_segment_length(sample_rate));
    if segment < 16 {
        return Err(SpeedError::Parameter {
            name: "segment_length",
            value: segment.to_string(),
            expected: "a segment needs at least 16 samples".into(),
        });
    }
    if x.len() < 2 * segment {
        return Err(SpeedError::TooShort {
            samples: x.len(),
            needed: 2 * segment,
            segment,
            sample_rate,
        });
    }
    let df = sample_rate / segment as f64;
    let penalty = options.jump_penalty.unwrap_or(DEFAULT_JUMP_PENALTY);
    if !(penalty.is_finite() && penalty > 0.0) {
        return Err(parameter(
            "jump_penalty",
            penalty,
            "the jump penalty must be a finite number > 0 (nepers per bin²)",
        ));
    }
    let bandwidth = options.bandwidth_hz.unwrap_or(df);
    if !(bandwidth.is_finite() && bandwidth > 0.0 && bandwidth < nyquist) {
        return Err(parameter(
            "bandwidth_hz",
            bandwidth,
            &format!(
                "the demodulation bandwidth must be > 0 and below {} Hz (half the sample rate)",
                brief(nyquist)
            ),
        ));
    }
    if let Some(near) = options.near_hz {
        if !(near.is_finite() && near > 0.0) {
            return Err(parameter(
                "near_hz",
                near,
                "the hint must be a frequency > 0 Hz",
            ));
        }
        if near >= nyquist {
            return Err(SpeedError::AboveNyquist {
                what: "near_hz",
                hz: near,
                nyquist,
            });
        }
    }
    let low = options
        .min_hz
        .unwrap_or_else(|| options.near_hz.map_or(2.0 * df, |n| n / 4.0));
    let high = match options.max_hz {
        Some(h) if h > nyquist => {
            return Err(SpeedError::AboveNyquist {
                what: "max_hz",
                hz: h,
                nyquist,
            })
        }
        Some(h) => h,
        None => options
            .near_hz
            .map_or(DEFAULT_MAX_HZ, |n| 4.0 * n)
            .min(nyquist),
    };
    if !(low.is_finite() && low >= 0.0 && high.is_finite() && high - low >= 2.0 * df) {
        return Err(SpeedError::Parameter {
            name: "band",
            value: format!("[{}, {}] Hz", brief(low), brief(high)),
            expected: format!(
                "the search band must be at least two bins ({} Hz) wide, within [0, {}] Hz",
                brief(2.0 * df),
                brief(nyquist)
            ),
        });
    }
    let guard = options.guard_ratio.unwrap_or(DEFAULT_GUARD_RATIO);
    let min_prominence = options
        .min_prominence_db
        .unwrap_or(DEFAULT_MIN_PROMINENCE_DB);

    // 1. The spectrogram over the band.
    let stft_options = StftOptions {
        overlap: segment - segment / 4,
        detrend: Detrend::Mean,
        window: options.window.unwrap_or(Window::Hann),
        ..StftOptions::new(segment)
    };
    let s = stft(x, sample_rate, &stft_options)?;
    let k_low = ((low / df).ceil() as usize).max(1);
    let k_high = ((high / df).floor() as usize).min(s.bins - 1);
    let width = k_high + 1 - k_low;
    let map: Vec<f64> = (0..s.segments)
        .flat_map(|seg| (k_low..=k_high).map(move |k| (seg, k)))
        .map(|(seg, k)| s.amplitude(seg, k))
        .collect();
    let floor: Vec<f64> = map.chunks(width).map(median).collect();

    // 2. The ridge.
    let near_bin = options.near_hz.map(|n| n / df - k_low as f64);
    let path = ridge(&map, width, penalty, near_bin);
    let mut ridge_hz: Vec<f64> = path
        .iter()
        .enumerate()
        .map(|(seg, &k)| (k_low as f64 + refine_bin(&map[seg * width..][..width], k)) * df)
        .collect();
    let along = |hz: &[f64]| -> (f64, Vec<f64>) {
        // The amplitude along a path (the strongest of the nearest bin and its neighbours) and
        // its median prominence over the floor, dB.
        let amplitude: Vec<f64> = hz
            .iter()
            .enumerate()
            .map(|(seg, &f)| {
                let k = (f / df).round() as isize;
                (k - 1..=k + 1)
                    .filter(|&k| k >= 0 && (k as usize) < s.bins)
                    .map(|k| s.amplitude(seg, k as usize))
                    .fold(0.0, f64::max)
            })
            .collect();
        let ratios: Vec<f64> = amplitude
            .iter()
            .zip(&floor)
            .map(|(a, f)| a / f.max(f64::MIN_POSITIVE))
            .collect();
        (
            20.0 * median(&ratios).max(f64::MIN_POSITIVE).log10(),
            amplitude,
        )
    };
    let (prominence_db, ridge_amplitude) = along(&ridge_hz);
    if prominence_db.is_nan() || prominence_db < min_prominence {
        return Err(SpeedError::NoRidge {
            low_hz: k_low as f64 * df,
            high_hz: k_high as f64 * df,
            prominence_db,
            needed_db: min_prominence,
        });
    }

    // 3. The wrong-harmonic guard.
    let mut guard_moved = None;
    let mut prominence_db = prominence_db;
    if guard > 0.0 {
        for q in [0.25, 1.0 / 3.0, 0.5] {
            let below: Vec<f64> = ridge_hz.iter().map(|f| f * q).collect();
            if below.iter().any(|&f| f < df) {
                continue;
            }
            let (p, a) = along(&below);
            let ratios: Vec<f64> = a.iter().zip(&ridge_amplitude).map(|(a, r)| a / r).collect();
            if p >= min_prominence && median(&ratios) >= guard {
                // Re-centre on the line's own peak near the scaled ridge.
                ridge_hz = below
                    .iter()
                    .enumerate()
                    .map(|(seg, &f)| {
                        let row = &s.values[seg * s.bins..][..s.bins];
                        let k = (f / df).round() as usize;
                        let best = (k.saturating_sub(1)..=(k + 1).min(s.bins - 1))
                            .max_by(|&a, &b| row[a].norm().total_cmp(&row[b].norm()))
                            .unwrap_or(k);
                        let amps: Vec<f64> = row.iter().map(|v| v.norm()).collect();
                        refine_bin(&amps, best) * df
                    })
                    .collect();
                guard_moved = Some(q);
                prominence_db = p;
                break;
            }
        }
    }

    // 4. The phase refinement.
    let top = ridge_hz.iter().fold(0.0, |m: f64, &f| m.max(f)) + 1.5 * bandwidth;
    if top >= nyquist {
        return Err(SpeedError::AboveNyquist {
            what: "the ridge with its demodulation band",
            hz: top,
            nyquist,
        });
    }
    let times = s.times();
    let reference: Vec<f64> = (0..ridge_hz.len())
        .map(|i| median(&ridge_hz[i.saturating_sub(2)..(i + 3).min(ridge_hz.len())]))
        .collect();
    let (mut order_hz, amplitude) = demodulate(x, sample_rate, &times, &reference, bandwidth);
    bridge_fades(&mut order_hz, &amplitude);
    let rpm = order_hz.iter().map(|f| 60.0 * f / order).collect();
    Ok(SpeedProfile {
        time_s: times,
        rpm,
        order,
        order_hz,
        amplitude,
        ridge_hz,
        prominence_db,
        guard_moved,
        segment_length: segment,
        hop: s.hop,
        jump_penalty: penalty,
        bandwidth_hz: bandwidth,
        band_hz: [k_low as f64 * df, k_high as f64 * df],
        sample_rate,
    })
}

/// The median of `v` (0 for an empty slice).
fn median(v: &[f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let mut sorted = v.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    if n % 2 == 1 {
        sorted[n / 2]
    } else {
        0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
    }
}

/// The bin `k` of `row` refined by the parabola through the log-amplitudes of `k − 1, k, k + 1`
/// (the vertex, within half a bin), as a fractional bin.
fn refine_bin(row: &[f64], k: usize) -> f64 {
    if k == 0 || k + 1 >= row.len() {
        return k as f64;
    }
    let ln = |v: f64| v.max(f64::MIN_POSITIVE).ln();
    let (a, b, c) = (ln(row[k - 1]), ln(row[k]), ln(row[k + 1]));
    let denominator = a - 2.0 * b + c;
    if denominator >= 0.0 {
        return k as f64;
    }
    k as f64 + (0.5 * (a - c) / denominator).clamp(-0.5, 0.5)
}

/// The minimum-cost path through `map` (segments × `width` amplitudes): dynamic programming of
/// the cost `−ln(A / max)` (clipped at [`COST_CEILING`]) plus `penalty · jump²`, jumps of at
/// most `⌈√(COST_CEILING / penalty)⌉` bins; `near` (a fractional bin) a virtual start.
fn ridge(map: &[f64], width: usize, penalty: f64, near: Option<f64>) -> Vec<usize> {
    let segments = map.len() / width;
    let reach = ((COST_CEILING / penalty).sqrt().ceil() as usize).max(1);
    let cost_row = |seg: usize| -> Vec<f64> {
        let row = &map[seg * width..][..width];
        let top = row.iter().fold(0.0, |m: f64, &v| m.max(v));
        row.iter()
            .map(|&v| {
                if top > 0.0 && v > 0.0 {
                    (-(v / top).ln()).min(COST_CEILING)
                } else {
                    COST_CEILING
                }
            })
            .collect()
    };
    let mut total = cost_row(0);
    if let Some(n) = near {
        for (k, c) in total.iter_mut().enumerate() {
            *c += penalty * (k as f64 - n).powi(2);
        }
    }
    let mut from = vec![0u32; segments * width];
    let mut next = vec![0.0; width];
    for seg in 1..segments {
        let cost = cost_row(seg);
        for k in 0..width {
            let lo = k.saturating_sub(reach);
            let hi = (k + reach).min(width - 1);
            let mut best = f64::INFINITY;
            let mut arg = k;
            for (j, &t) in total.iter().enumerate().take(hi + 1).skip(lo) {
                let d = j as f64 - k as f64;
                let c = t + penalty * d * d;
                if c < best {
                    best = c;
                    arg = j;
                }
            }
            next[k] = best + cost[k];
            from[seg * width + k] = arg as u32;
        }
        std::mem::swap(&mut total, &mut next);
    }
    let mut k = (0..width)
        .min_by(|&a, &b| total[a].total_cmp(&total[b]))
        .unwrap_or(0);
    let mut path = vec![0; segments];
    for seg in (0..segments).rev() {
        path[seg] = k;
        if seg > 0 {
            k = from[seg * width + k] as usize;
        }
    }
    path
}

/// The frequency (Hz) and amplitude of the line near the ridge `ridge_hz` (at `times` s) at each
/// of those times: the record demodulated by the ridge's phase, low-passed to `bandwidth` Hz, the
/// derivative of the total unwrapped phase.
/// A value whose amplitude is below this fraction of the median amplitude of the values within
/// [`FADE_HALF_WIDTH`] of it has faded (−8 dB): there two unresolved lines beat towards a null
/// and the phase's turns mean little. Measured on the exp1 run-up of the tests: 0.2 (−14 dB)
/// left a 1.0 % excursion of `yf.acc` beside a null, 0.4 none beyond 0.6 %.
pub const FADE_RATIO: f64 = 0.4;
/// Values either side of one over which the local median amplitude of [`FADE_RATIO`] is taken.
pub const FADE_HALF_WIDTH: usize = 12;

/// Where the followed line fades (its amplitude below [`FADE_RATIO`] of the local median), its
/// frequency is bridged linearly from the nearest values on either side that have not faded
/// (held at the record's ends): the speed of a shaft does not jump where a line's amplitude
/// dips. Returns how many values were bridged.
fn bridge_fades(frequency: &mut [f64], amplitude: &[f64]) -> usize {
    let n = frequency.len();
    let faded: Vec<bool> = (0..n)
        .map(|i| {
            let lo = i.saturating_sub(FADE_HALF_WIDTH);
            let hi = (i + FADE_HALF_WIDTH + 1).min(n);
            amplitude[i] < FADE_RATIO * median(&amplitude[lo..hi])
        })
        .collect();
    let good: Vec<usize> = (0..n).filter(|&i| !faded[i]).collect();
    if good.is_empty() {
        return 0;
    }
    let mut bridged = 0;
    for i in (0..n).filter(|&i| faded[i]) {
        let after = good.partition_point(|&g| g < i);
        let f = match (after.checked_sub(1).map(|k| good[k]), good.get(after)) {
            (Some(a), Some(&b)) => {
                let w = (i - a) as f64 / (b - a) as f64;
                frequency[a] * (1.0 - w) + frequency[b] * w
            }
            (Some(a), None) => frequency[a],
            (None, Some(&b)) => frequency[b],
            (None, None) => continue,
        };
        frequency[i] = f;
        bridged += 1;
    }
    bridged
}

fn demodulate(
    x: &[f64],
    sample_rate: f64,
    times: &[f64],
    ridge_hz: &[f64],
    bandwidth: f64,
) -> (Vec<f64>, Vec<f64>) {
    let n = x.len();
    // The reference phase Φ at every sample (rad): the ridge linear between segment centres.
    let mut phase = Vec::with_capacity(n);
    let mut total = 0.0;
    let mut i = 0;
    let mut previous = ridge_hz[0];
    for j in 0..n {
        let t = j as f64 / sample_rate;
        while i + 1 < times.len() && times[i + 1] <= t {
            i += 1;
        }
        let f = interpolate(times, ridge_hz, i, t);
        if j > 0 {
            total += PI * (previous + f) / sample_rate;
        }
        previous = f;
        phase.push(total);
    }
    let mut y: Vec<Complex64> = x
        .iter()
        .zip(&phase)
        .map(|(&v, &p)| Complex64::from_polar(v, -p))
        .collect();
    let length = ((LOWPASS_FACTOR * sample_rate / bandwidth).round() as usize).clamp(1, n);
    for _ in 0..3 {
        moving_average(&mut y, length);
    }
    // The phase increments of ȳ weighted by |ȳ_j ȳ_{j+1}| (the power), averaged over the
    // low-pass's length: near a null of ȳ (two unresolved lines beating) the increments, which
    // are then large and meaningless, weigh little.
    let window = length;
    let mut pw = vec![0.0; n + 1];
    let mut pd = vec![0.0; n + 1];
    for j in 0..n {
        let (d, w) = if j + 1 < n {
            let z = y[j + 1] * y[j].conj();
            let w = z.norm();
            (w * z.arg(), w)
        } else {
            (0.0, 0.0)
        };
        pw[j + 1] = pw[j] + w;
        pd[j + 1] = pd[j] + d;
    }
    let mut frequency = Vec::with_capacity(times.len());
    let mut amplitude = Vec::with_capacity(times.len());
    for &t in times {
        let j = ((t * sample_rate).round() as usize).min(n - 1);
        let a = j.saturating_sub(window / 2);
        let b = (j + window - window / 2).min(n - 1).max(a + 1);
        let k = times.partition_point(|&u| u <= t).saturating_sub(1);
        let f = interpolate(times, ridge_hz, k, t)
            + (pd[b] - pd[a]) / (pw[b] - pw[a]).max(f64::MIN_POSITIVE) * sample_rate / (2.0 * PI);
        frequency.push(f);
        amplitude.push(2.0 * y[j].norm());
    }
    (frequency, amplitude)
}

/// A centred moving average of `length` samples over `y`, in place; near the ends the average
/// of the samples inside the record.
fn moving_average(y: &mut [Complex64], length: usize) {
    let n = y.len();
    let mut prefix = Vec::with_capacity(n + 1);
    let mut sum = Complex64::new(0.0, 0.0);
    prefix.push(sum);
    for v in y.iter() {
        sum += v;
        prefix.push(sum);
    }
    let before = length / 2;
    let after = length - 1 - before;
    for (j, v) in y.iter_mut().enumerate() {
        let a = j.saturating_sub(before);
        let b = (j + after).min(n - 1);
        *v = (prefix[b + 1] - prefix[a]) / (b + 1 - a) as f64;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ridge_follows_a_stepless_line_and_ignores_a_single_spike() {
        // 5 segments × 8 bins: a line at bin 3, then 4; one segment with a louder spike at 7.
        let mut map = vec![1e-3; 40];
        for (seg, k) in [(0, 3), (1, 3), (2, 4), (3, 4), (4, 4)] {
            map[seg * 8 + k] = 1.0;
        }
        map[2 * 8 + 7] = 2.0;
        assert_eq!(ridge(&map, 8, 1.0, None), vec![3, 3, 4, 4, 4]);
        // Without a penalty worth the name the spike is taken.
        assert_eq!(ridge(&map, 8, 1e-6, None)[2], 7);
    }

    #[test]
    fn the_parabola_finds_the_vertex_of_a_gaussian_peak() {
        let row: Vec<f64> = (0..9).map(|k| (-(k as f64 - 4.3).powi(2)).exp()).collect();
        assert!((refine_bin(&row, 4) - 4.3).abs() < 1e-12);
    }

    #[test]
    fn the_default_segment_is_a_power_of_two_under_a_fifth_of_a_second() {
        assert_eq!(default_segment_length(50_000.0), 8192);
        assert_eq!(default_segment_length(51_200.0), 8192);
        assert_eq!(default_segment_length(600.0), 64);
        assert_eq!(default_segment_length(10.0), 16);
    }
}
