//! The fast kurtogram (Antoni 2007): the spectral kurtosis of a record over the 1/3-binary tree of
//! frequency bands, and the band where it is largest (the band an impulsive fault excites).

use std::collections::HashMap;

use realfft::num_complex::Complex64;
use serde::{Deserialize, Serialize};

use super::error::check_signal;
use super::fft::{complex_fft, RealForward};
use super::hilbert::check_length;
use super::scale::{scale_exponent, times_pow2};
use super::SignalError;

/// The highest level a kurtogram may have: 16 (65 536 bands of `fs / 2^17`).
pub const KURTOGRAM_MAX_LEVEL: u32 = 16;

/// The fewest DFT bins (so envelope samples) a band of a kurtogram may hold: 16. Below it the
/// kurtosis estimate is mostly noise (its standard deviation for Gaussian noise is `2 / √M`).
pub const KURTOGRAM_MIN_BINS: usize = 16;

/// One row of a [`Kurtogram`]: a level of the 1/3-binary tree.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KurtogramLevel {
    /// The level, `log2(bands)`: 0, 1, 1.585 (Antoni's "1.6"), 2, 2.585, 3, ...
    pub level: f64,
    /// Number of bands, `2^k` on level `k` and `3 · 2^(k−1)` on level `k + 0.585`.
    pub bands: usize,
    /// Width of each band, `sample_rate / (2 bands)`, Hz.
    pub band_width_hz: f64,
    /// DFT bins (complex envelope samples) per band, the fewest of the row.
    pub samples: usize,
    /// Spectral kurtosis of each band, lowest band first (dimensionless; 0 for Gaussian noise,
    /// and for a band at or below [`KURTOGRAM_FLOOR`]).
    pub kurtosis: Vec<f64>,
}

/// One band of a [`Kurtogram`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KurtogramBand {
    /// Its level (see [`KurtogramLevel::level`]).
    pub level: f64,
    /// Its index on the level, 0 for the lowest band.
    pub index: usize,
    /// Lower edge, Hz.
    pub low_hz: f64,
    /// Upper edge, Hz.
    pub high_hz: f64,
    /// Centre, Hz.
    pub center_hz: f64,
    /// Its spectral kurtosis.
    pub kurtosis: f64,
}

/// The kurtogram of a record: the spectral kurtosis of every band of every level, and the band
/// where it is largest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Kurtogram {
    /// Sample rate of the record, Hz.
    pub sample_rate: f64,
    /// Samples of the record.
    pub record_length: usize,
    /// The levels, coarsest (level 0, the whole band) first.
    pub levels: Vec<KurtogramLevel>,
    /// The band of largest kurtosis (of two equal ones, the coarser, then the lower).
    pub best: KurtogramBand,
}

impl Kurtogram {
    /// Band `index` of row `row` (of [`Kurtogram::levels`]), `None` outside the grid.
    pub fn band(&self, row: usize, index: usize) -> Option<KurtogramBand> {
        let level = self.levels.get(row)?;
        let kurtosis = *level.kurtosis.get(index)?;
        let low_hz = index as f64 * level.band_width_hz;
        Some(KurtogramBand {
            level: level.level,
            index,
            low_hz,
            high_hz: low_hz + level.band_width_hz,
            center_hz: low_hz + 0.5 * level.band_width_hz,
            kurtosis,
        })
    }
}

impl Kurtogram {
    /// The band of largest kurtosis among those that end at or below `max_hz` (Hz): a search
    /// kept under a sensor's anti-alias cutoff, above which a record holds only what the filter
    /// let through and the ADC's quantisation. `None` if no band ends there.
    pub fn best_below(&self, max_hz: f64) -> Option<KurtogramBand> {
        let mut best: Option<KurtogramBand> = None;
        for (row, level) in self.levels.iter().enumerate() {
            for i in 0..level.kurtosis.len() {
                let band = self.band(row, i)?;
                if band.high_hz <= max_hz * (1.0 + 1e-12)
                    && best.as_ref().is_none_or(|b| band.kurtosis > b.kurtosis)
                {
                    best = Some(band);
                }
            }
        }
        best
    }
}

/// The default highest level for a record of `n` samples: `floor(log2 n) − 7` (Antoni's rule,
/// so the narrowest bands hold at least 64 envelope samples), at least 1 and at most 10.
pub fn default_kurtogram_level(n: usize) -> u32 {
    let log2 = usize::BITS - 1 - n.max(1).leading_zeros();
    log2.saturating_sub(7).clamp(1, 10)
}

/// The band counts of the rows of a kurtogram up to level `max_level`: 1, 2, 3, 4, 6, 8, 12, ...
/// `2^max_level` (the 1/3-binary tree: each level `k >= 1` is followed by `3 · 2^(k−1)` bands,
/// except the last), `2 max_level` rows.
fn row_bands(max_level: u32) -> Vec<usize> {
    let mut rows = vec![1];
    for k in 1..=max_level {
        rows.push(1 << k);
        if k < max_level {
            rows.push(3 << (k - 1));
        }
    }
    rows
}

/// The fast kurtogram of `x` (sampled at `sample_rate` Hz) up to level `max_level` (default
/// [`default_kurtogram_level`]).
///
/// The bands are those of Antoni's 1/3-binary filter-bank tree ("Fast computation of the
/// kurtogram for the detection of transient faults", MSSP 21, 2007): on a level of `B` bands, band
/// `i` is `[i, i + 1] · sample_rate / (2 B)`, for `B = 1, 2, 3, 4, 6, 8, 12, ... 2^max_level`.
/// Each band's complex envelope is computed in the DFT domain instead of by the tree's
/// quasi-analytic FIR filters: the record's mean is removed, its ends tapered (a half cosine over
/// 2 % of the record at each end, so that the record's periodic extension has no jump, whose
/// leakage next to a strong tone would read as one huge transient), its one-sided DFT taken once,
/// and the bins of the band's filter are weighted by its gain and inverse transformed on their
/// own, which is the band's analytic signal shifted to base band and decimated to the filter's
/// width. The filter is band `i`'s nominal bins (bin `k` at `k · sample_rate / N` Hz belongs to
/// band `floor(2 B k / N)`, the Nyquist bin to the last) with raised-cosine edges
/// [`KURTOGRAM_TRANSITION`] of the band wide, centred on its inner edges (the −6 dB points), as
/// Antoni's filters have transitions: a steady line at or near an edge enters the band as an
/// attenuated steady tone (kurtosis −1), where an ideal band-pass would cut the skirt of its
/// leakage and spread it over the record as `1 / t` tails that read as transients (a tone of 5 on
/// the 1000 Hz edge in unit noise gave the band 950–1000 Hz kurtosis 7.9). Its spectral kurtosis,
/// over the envelope samples past the tapers and the filter's reach `1 / transition` from them,
/// is `K = mean |z|^4 / (mean |z|^2)^2 − 2`: 0 for (circular) Gaussian noise (estimated with a
/// standard error of about `2 / √M` from a band of `M` bins), −1 for a pure tone, large and
/// positive for a band of repeated transients. A band whose RMS is at most [`KURTOGRAM_FLOOR`]
/// of the record's holds only round-off and leakage (a noise-free simulation's high bands) and
/// gets kurtosis 0. The cost is one DFT of the record per row, `2 max_level` rows.
///
/// Errors: [`SignalError::SampleRate`], [`SignalError::Empty`], [`SignalError::NonFinite`],
/// [`SignalError::TooLarge`] beyond [`crate::signal::ANALYTIC_MAX_SAMPLES`], and
/// [`SignalError::Parameter`] if `max_level` is 0, above [`KURTOGRAM_MAX_LEVEL`], or leaves the
/// narrowest bands fewer than [`KURTOGRAM_MIN_BINS`] bins (a record shorter than 64 samples has
/// no kurtogram).
pub fn kurtogram(
    x: &[f64],
    sample_rate: f64,
    max_level: Option<u32>,
) -> Result<Kurtogram, SignalError> {
    check_signal(x, sample_rate)?;
    check_length(x.len())?;
    // The kurtosis has no unit: a record far from 1 in magnitude (near 1e200, whose fourth
    // powers overflow, or 1e-310, whose squares underflow) is brought near 1 by an exact power
    // of two first (`super::scale`); an ordinary record is not touched.
    let max_abs = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if let Some(k) = scale_exponent(max_abs) {
        let scaled: Vec<f64> = x.iter().map(|&v| times_pow2(v, k)).collect();
        return kurtogram(&scaled, sample_rate, max_level);
    }
    let n = x.len();
    let max_level = max_level.unwrap_or_else(|| default_kurtogram_level(n));
    let half = n / 2 + 1;
    if max_level == 0
        || max_level > KURTOGRAM_MAX_LEVEL
        || (n / 2) >> max_level < KURTOGRAM_MIN_BINS
    {
        let most = (1..=KURTOGRAM_MAX_LEVEL)
            .take_while(|l| (n / 2) >> l >= KURTOGRAM_MIN_BINS)
            .last();
        return Err(SignalError::Parameter {
            name: "levels",
            value: max_level.to_string(),
            expected: match most {
                Some(most) => format!(
                    "the kurtogram of {n} samples has levels 1 to {most} (each band at least \
                     {KURTOGRAM_MIN_BINS} DFT bins)"
                ),
                None => format!(
                    "a record of {n} samples is too short for a kurtogram: it needs at least {} \
                     samples",
                    4 * KURTOGRAM_MIN_BINS
                ),
            },
        });
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let edge = n / KURTOGRAM_EDGE;
    let mut forward = RealForward::new(n);
    for (j, (slot, v)) in forward.input().iter_mut().zip(x).enumerate() {
        *slot = (v - mean) * end_taper(j, n, edge);
    }
    let mut spectrum: Vec<Complex64> = forward.run().to_vec();
    // The tapers change the mean: remove it again.
    spectrum[0] = Complex64::new(0.0, 0.0);
    drop(forward);
    // The record's RMS (its spectrum's, by Parseval): the reference of the numerical floor.
    let total_power: f64 = spectrum.iter().map(|v| v.norm_sqr()).sum();
    let mut plans: HashMap<usize, RealForward> = HashMap::new();
    let mut levels = Vec::new();
    let bin_hz = sample_rate / n as f64;
    for bands in row_bands(max_level) {
        // Band i nominally holds the bins k with floor(2 B k / N) = i, i.e. k from
        // ceil(i N / (2 B)); its filter reaches half a transition beyond each inner edge.
        let start = |i: usize| (i * n).div_ceil(2 * bands).min(half);
        let width_hz = sample_rate / (2 * bands) as f64;
        let transition_hz = KURTOGRAM_TRANSITION * width_hz;
        let reach = ((0.5 * transition_hz / bin_hz).floor() as usize).min(half);
        // Envelope samples within the filter's reach of a tapered end (1 / transition) are left
        // out with the tapers' own, in record samples.
        let margin = edge + (sample_rate / transition_hz).ceil() as usize;
        let mut kurtosis = Vec::with_capacity(bands);
        let mut fewest = usize::MAX;
        for i in 0..bands {
            let (lo, hi) = (start(i), if i + 1 == bands { half } else { start(i + 1) });
            fewest = fewest.min(hi - lo);
            let (from, to) = (lo.saturating_sub(reach), (hi + reach).min(half));
            let (low_hz, high_hz) = (i as f64 * width_hz, (i + 1) as f64 * width_hz);
            let mut z: Vec<Complex64> = (from..to)
                .map(|k| {
                    let f = k as f64 * bin_hz;
                    let lower = if i == 0 {
                        1.0
                    } else {
                        raised_edge((f - low_hz) / transition_hz)
                    };
                    let upper = if i + 1 == bands {
                        1.0
                    } else {
                        raised_edge((high_hz - f) / transition_hz)
                    };
                    spectrum[k] * (lower * upper)
                })
                .collect();
            let band_power: f64 = z.iter().map(|v| v.norm_sqr()).sum();
            if band_power <= KURTOGRAM_FLOOR * KURTOGRAM_FLOOR * total_power {
                // Nothing above the record's numerical floor: no kurtosis to judge.
                kurtosis.push(0.0);
                continue;
            }
            let plan = plans
                .entry(z.len())
                .or_insert_with(|| RealForward::new(z.len()));
            complex_fft(&mut z, plan, true);
            // Envelope sample j is at sample j N / M of the record: keep those past the tapers
            // and the filter's reach from them.
            let m = z.len();
            let first = (margin * m).div_ceil(n).min(m - 1);
            let last = (n.saturating_sub(margin) * m / n).max(first + 1).min(m);
            kurtosis.push(spectral_kurtosis(&z[first..last]));
        }
        plans.clear();
        levels.push(KurtogramLevel {
            level: (bands as f64).log2(),
            bands,
            band_width_hz: width_hz,
            samples: fewest,
            kurtosis,
        });
    }
    let mut best = (0, 0, f64::NEG_INFINITY);
    for (row, level) in levels.iter().enumerate() {
        for (i, &k) in level.kurtosis.iter().enumerate() {
            if k > best.2 {
                best = (row, i, k);
            }
        }
    }
    let mut gram = Kurtogram {
        sample_rate,
        record_length: n,
        levels,
        best: KurtogramBand {
            level: 0.0,
            index: 0,
            low_hz: 0.0,
            high_hz: sample_rate / 2.0,
            center_hz: sample_rate / 4.0,
            kurtosis: 0.0,
        },
    };
    if let Some(band) = gram.band(best.0, best.1) {
        gram.best = band;
    }
    Ok(gram)
}

/// The width of each inner edge's raised-cosine transition of a kurtogram's band filter, as a
/// fraction of the band's width: 0.5. The band's −6 dB points are its nominal edges, so the
/// filters of a row add up to 1 (the record is split without loss), and a band's filter reaches a
/// quarter of its width into each neighbour. A steady line near an edge then enters the band as a
/// steady (attenuated) tone, whose kurtosis is −1, instead of as the edge-cut skirt of its
/// leakage, which an ideal band-pass spreads over the record as `1 / t` tails that read as
/// transients (docs/model.md §9.14).
pub const KURTOGRAM_TRANSITION: f64 = 0.5;

/// The floor of a kurtogram: a band whose RMS is at most `1e-7` of the record's (140 dB below it,
/// under the step of a 24-bit ADC recording it at full scale, so never a measured band) holds only
/// round-off and the end tapers' leakage of lines outside it (a noise-free simulation's high
/// bands), and is given kurtosis 0 instead of that of its round-off.
pub const KURTOGRAM_FLOOR: f64 = 1e-7;

/// The raised-cosine edge of a band filter at `u` transition widths inside its −6 dB point: 0 for
/// `u <= −1/2`, `(1 + sin(π u)) / 2` between, 1 for `u >= 1/2`.
fn raised_edge(u: f64) -> f64 {
    if u <= -0.5 {
        0.0
    } else if u >= 0.5 {
        1.0
    } else {
        0.5 * (1.0 + (std::f64::consts::PI * u).sin())
    }
}

/// The record's ends are tapered over `1 / KURTOGRAM_EDGE` of its length each (2 %).
const KURTOGRAM_EDGE: usize = 50;

/// The end taper of sample `j` of `n`: a half cosine from 0 to 1 over the first `edge` samples,
/// and back to 0 over the last `edge`; 1 between.
fn end_taper(j: usize, n: usize, edge: usize) -> f64 {
    let from_end = j.min(n - 1 - j);
    if from_end >= edge {
        1.0
    } else {
        0.5 * (1.0 - (std::f64::consts::PI * (from_end as f64 + 0.5) / edge as f64).cos())
    }
}

/// `mean |z|^4 / (mean |z|^2)^2 − 2` (0 for no energy).
fn spectral_kurtosis(z: &[Complex64]) -> f64 {
    let (mut m2, mut m4) = (0.0, 0.0);
    for v in z {
        let p = v.norm_sqr();
        m2 += p;
        m4 += p * p;
    }
    if m2 <= 0.0 {
        return 0.0;
    }
    let m = z.len() as f64;
    (m4 / m) / (m2 / m).powi(2) - 2.0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seeded uniform noise on [−0.5, 0.5) (a 64-bit LCG), `n` samples.
    fn uniform_noise(seed: u64, n: usize) -> Vec<f64> {
        let mut state = seed;
        (0..n)
            .map(|_| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect()
    }

    #[test]
    fn the_best_band_below_a_frequency_is_the_largest_of_those_that_end_there() {
        let fs = 1024.0;
        let x: Vec<f64> = uniform_noise(7, 4096)
            .iter()
            .enumerate()
            .map(|(j, u)| {
                // Impulses every 256 samples, ringing at 400 Hz, over noise.
                let t = (j % 256) as f64 / fs;
                u + 20.0 * (-t * 200.0).exp() * (std::f64::consts::TAU * 400.0 * t).sin()
            })
            .collect();
        let k = kurtogram(&x, fs, Some(3)).unwrap();
        assert!(k.best.high_hz > 256.0, "{:?}", k.best);
        let below = k.best_below(256.0).unwrap();
        assert!(below.high_hz <= 256.0);
        for (row, level) in k.levels.iter().enumerate() {
            for i in 0..level.kurtosis.len() {
                let band = k.band(row, i).unwrap();
                if band.high_hz <= 256.0 {
                    assert!(band.kurtosis <= below.kurtosis);
                }
            }
        }
        assert_eq!(k.best_below(k.sample_rate / 2.0), Some(k.best));
        assert!(k.best_below(1.0).is_none());
    }

    #[test]
    fn the_tree_has_antonis_rows() {
        assert_eq!(row_bands(3), vec![1, 2, 3, 4, 6, 8]);
        assert_eq!(row_bands(1), vec![1, 2]);
        assert_eq!(default_kurtogram_level(65536), 9);
        assert_eq!(default_kurtogram_level(100), 1);
        assert_eq!(default_kurtogram_level(1 << 24), 10);
    }

    #[test]
    fn a_tone_in_noise_has_kurtosis_minus_one_in_its_band_and_the_noise_zero() {
        let fs = 1024.0;
        let x: Vec<f64> = uniform_noise(1, 4096)
            .iter()
            .enumerate()
            .map(|(j, u)| (std::f64::consts::TAU * 300.37 * j as f64 / fs).cos() + 0.1 * u)
            .collect();
        let k = kurtogram(&x, fs, Some(3)).unwrap();
        // Level 3: bands of 64 Hz; 300 Hz is in band 4 (256..320 Hz).
        let row = &k.levels[5];
        assert_eq!((row.bands, row.band_width_hz, row.samples), (8, 64.0, 256));
        assert!((row.kurtosis[4] + 1.0).abs() < 1e-3, "{:?}", row.kurtosis);
        // With noise power r (relative to the tone's) in its band, K = −1 / (1 + r)², r ≈ 2e-4.
        // The other bands hold the noise (and the tone's leakage, far below it): K within 5
        // standard errors (2 / √256) of 0.
        for (i, v) in row.kurtosis.iter().enumerate().filter(|(i, _)| *i != 4) {
            assert!(v.abs() < 5.0 * 2.0 / 16.0, "band {i}: {:?}", row.kurtosis);
        }
        assert_eq!(
            k.best.kurtosis,
            k.levels
                .iter()
                .flat_map(|l| l.kurtosis.iter().copied())
                .fold(f64::MIN, f64::max)
        );
    }

    #[test]
    fn huge_and_tiny_records_have_the_kurtogram_of_ordinary_ones() {
        // Impulses ringing at 300 Hz every 50 ms in noise: a kurtogram with a clear best band.
        let fs = 1024.0;
        let x: Vec<f64> = uniform_noise(3, 4096)
            .iter()
            .enumerate()
            .map(|(j, u)| {
                let t = (j % 51) as f64 / fs;
                3.0 * (-60.0 * t).exp() * (std::f64::consts::TAU * 300.0 * t).sin() + 0.2 * u
            })
            .collect();
        let want = kurtogram(&x, fs, Some(4)).unwrap();
        // Scaled by exact powers of two: the same kurtogram to the bit (before the scaling,
        // 2^700 overflowed the fourth powers and 2^-1040 underflowed the squares).
        for k in [700, 1000, -700, -1040] {
            let y: Vec<f64> = x.iter().map(|&v| times_pow2(v, k)).collect();
            let got = kurtogram(&y, fs, Some(4)).unwrap();
            if k >= -1022 {
                assert_eq!(got, want, "2^{k}");
            } else {
                // 2^-1040 leaves the samples subnormal, with fewer bits: the same best band.
                assert_eq!(
                    (got.best.level, got.best.index),
                    (want.best.level, want.best.index)
                );
            }
        }
        // By 1e200 and 1e-310 (not powers of two, so rounded): the same best band, kurtosis
        // within round-off.
        for scale in [1e200, 1e-310] {
            let y: Vec<f64> = x.iter().map(|&v| v * scale).collect();
            let got = kurtogram(&y, fs, Some(4)).unwrap();
            assert_eq!(
                (got.best.level, got.best.index),
                (want.best.level, want.best.index)
            );
            assert!(
                (got.best.kurtosis - want.best.kurtosis).abs() < 1e-9 * want.best.kurtosis.abs(),
                "{scale:e}"
            );
        }
    }

    #[test]
    fn bad_levels_say_which_are_valid() {
        let x = [1.0, 2.0, 0.5, 3.0].repeat(64);
        let e = kurtogram(&x, 100.0, Some(4)).unwrap_err().to_string();
        assert_eq!(
            e,
            "levels = 4: the kurtogram of 256 samples has levels 1 to 3 (each band at least 16 \
             DFT bins)"
        );
        let e = kurtogram(&x[..40], 100.0, None).unwrap_err().to_string();
        assert!(e.contains("too short for a kurtogram"), "{e}");
        assert!(kurtogram(&x, 100.0, Some(0)).is_err());
    }
}
