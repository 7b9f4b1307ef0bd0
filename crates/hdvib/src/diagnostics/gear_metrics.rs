//! Gear condition indicators of a time-synchronous average (docs/model.md §17.2).
//!
//! Each is computed from one revolution of the TSA and its derived signals
//! ([`super::tsa::derived_signals`]): `x` the TSA, `r` the residual, `d` the difference, `N`
//! points per revolution, a bar the mean over the revolution.
//!
//! - **FM0** (Stewart 1977, as Zakrajsek 1993, NASA TM-105950, states it):
//!   `PP(x) / Σ_h A_h`, the TSA's peak-to-peak over the sum of the amplitudes of the meshing
//!   harmonics (here the mesh and carrier harmonics of [`RegularOrders::meshing`]).
//! - **FM4** (Stewart 1977; Zakrajsek 1993): `N Σ (d − d̄)⁴ / [Σ (d − d̄)²]²`, the kurtosis of the
//!   difference signal: 3 for Gaussian noise, 1.5 for a sinusoid.
//! - **M6A**, **M8A** (Martin 1989; Zakrajsek 1993): `N² Σ (d − d̄)⁶ / [Σ (d − d̄)²]³` and
//!   `N³ Σ (d − d̄)⁸ / [Σ (d − d̄)²]⁴`: 15 and 105 for Gaussian noise.
//! - **NA4** (Zakrajsek, Townsend & Decker 1993; NASA TM-105950):
//!   `N Σ (r_M − r̄_M)⁴ / [(1/M) Σ_{j=1}^{M} Σ_i (r_ij − r̄_j)²]²`: the kurtosis of the residual of
//!   the current record `M`, over the mean variance of the residuals of the records `1 ..= M`
//!   of the run so far (the run ensemble), so that it keeps rising as the damage spreads.
//! - **NB4** (Zakrajsek, Handschuh & Decker 1994): NA4's formula on the envelope `E` (the
//!   magnitude of the analytic signal) of the TSA band-passed about the mesh order.
//! - **ER**, the energy ratio (Swansson 1980; Lebold et al. 2000): `RMS(d) / RMS(regular)`.
//! - **Sideband index** (Lebold et al. 2000): the mean amplitude of the two first-order
//!   sidebands of the fundamental mesh order, `(A_{m−1} + A_{m+1}) / 2`.
//! - **Sideband level factor** (Lebold et al. 2000): their sum over the TSA's standard
//!   deviation, `(A_{m−1} + A_{m+1}) / σ(x)`.
//! - Zero-order figures of the TSA: RMS, peak, peak-to-peak, crest factor, kurtosis
//!   ([`crate::signal::indicators`]).
//!
//! An amplitude `A_o` is that of order `o` in the TSA, `2 |X_o| / N` (`X` its DFT): a cosine of
//! amplitude `a` at a whole order reads `a`.

use realfft::num_complex::Complex64;
use serde::{Deserialize, Serialize};

use super::tsa::{
    check_revolution, derived_signals, from_spectrum, spectrum_of, RegularOrders, TsaError,
};

fn parameter(name: &'static str, value: impl ToString, expected: impl Into<String>) -> TsaError {
    TsaError::Parameter {
        name,
        value: value.to_string(),
        expected: expected.into(),
    }
}

/// `r`'s value, or `None` with a note of why.
fn noted(notes: &mut Vec<String>, r: Result<f64, TsaError>, what: &str) -> Option<f64> {
    match r {
        Ok(v) => Some(v),
        Err(e) => {
            notes.push(format!("{what}: {e}"));
            None
        }
    }
}

/// The normalised moment `N^{k/2−1} Σ (d − d̄)^k / [Σ (d − d̄)²]^{k/2}` of `d` (k even).
fn normalised_moment(d: &[f64], k: i32, name: &'static str) -> Result<f64, TsaError> {
    check_revolution(d, name)?;
    let n = d.len() as f64;
    let mean = d.iter().sum::<f64>() / n;
    let scale = d.iter().map(|v| (v - mean).abs()).fold(0.0, f64::max);
    if scale == 0.0 || !scale.is_finite() {
        return Err(parameter(
            name,
            "a constant signal",
            "the signal has no variance, so its normalised moments are undefined",
        ));
    }
    // Scaled by the largest deviation: the sums neither overflow nor underflow.
    let (mut m2, mut mk) = (0.0, 0.0);
    for v in d {
        let u = (v - mean) / scale;
        m2 += u * u;
        mk += u.powi(k);
    }
    Ok(n.powi(k / 2 - 1) * mk / m2.powi(k / 2))
}

/// FM4 of a difference signal `d` (one revolution): `N Σ (d − d̄)⁴ / [Σ (d − d̄)²]²` (Stewart
/// 1977; Zakrajsek 1993, NASA TM-105950). Errors for fewer than 8 points, a non-finite point or
/// no variance.
pub fn fm4(d: &[f64]) -> Result<f64, TsaError> {
    normalised_moment(d, 4, "difference")
}

/// M6A of a difference signal: `N² Σ (d − d̄)⁶ / [Σ (d − d̄)²]³` (Martin 1989; Zakrajsek 1993).
/// Errors as [`fm4`].
pub fn m6a(d: &[f64]) -> Result<f64, TsaError> {
    normalised_moment(d, 6, "difference")
}

/// M8A of a difference signal: `N³ Σ (d − d̄)⁸ / [Σ (d − d̄)²]⁴` (Martin 1989; Zakrajsek 1993).
/// Errors as [`fm4`].
pub fn m8a(d: &[f64]) -> Result<f64, TsaError> {
    normalised_moment(d, 8, "difference")
}

/// NA4's (and NB4's) run-ensemble kurtosis of the last signal of `signals` (the records so far,
/// oldest first, the current one last; each one revolution of the same length `N`):
/// `N Σ (s_M − s̄_M)⁴ / [(1/M) Σ_j Σ_i (s_ij − s̄_j)²]²` (Zakrajsek, Townsend & Decker 1993).
/// With one record it is the record's kurtosis.
///
/// Errors: no records, records of different lengths, fewer than 8 points, not finite, a run
/// without variance.
pub fn run_ensemble_kurtosis(signals: &[&[f64]], name: &'static str) -> Result<f64, TsaError> {
    let Some(last) = signals.last() else {
        return Err(parameter(
            name,
            "no records",
            "at least the current record is needed",
        ));
    };
    let n = last.len();
    let mut variance_sum = 0.0;
    for (j, s) in signals.iter().enumerate() {
        check_revolution(s, name)?;
        if s.len() != n {
            return Err(parameter(
                name,
                format!("record {} of {} points", j + 1, s.len()),
                format!(
                    "every record of the run must have the current one's {n} points per revolution"
                ),
            ));
        }
        let mean = s.iter().sum::<f64>() / n as f64;
        variance_sum += s.iter().map(|v| (v - mean).powi(2)).sum::<f64>();
    }
    let mean_variance = variance_sum / signals.len() as f64;
    if mean_variance <= 0.0 {
        return Err(parameter(
            name,
            "constant signals",
            "the run's signals have no variance, so the ratio is undefined",
        ));
    }
    let mean = last.iter().sum::<f64>() / n as f64;
    let m4: f64 = last.iter().map(|v| (v - mean).powi(4)).sum();
    Ok(n as f64 * m4 / (mean_variance * mean_variance))
}

/// NA4 of the current record: [`run_ensemble_kurtosis`] of the residual signals of the run's
/// records so far, the current one last (Zakrajsek, Townsend & Decker 1993).
pub fn na4(residuals: &[&[f64]]) -> Result<f64, TsaError> {
    run_ensemble_kurtosis(residuals, "residual")
}

/// The envelope (magnitude of the analytic signal) of one revolution `x` band-passed to the
/// whole orders `centre − half_width ..= centre + half_width` (an ideal band-pass on the DFT
/// bins; orders outside `1 ..= N/2 − 1` are left out). Errors for a revolution
/// [`derived_signals`] refuses or a band holding no order.
pub fn band_envelope(x: &[f64], centre: f64, half_width: f64) -> Result<Vec<f64>, TsaError> {
    check_revolution(x, "average")?;
    let n = x.len();
    let lo = (centre - half_width).ceil().max(1.0);
    let hi = (centre + half_width)
        .floor()
        .min((n as f64 / 2.0).ceil() - 1.0);
    if !(half_width.is_finite() && half_width >= 0.0 && centre.is_finite() && lo <= hi) {
        return Err(parameter(
            "band",
            format!("order {centre} ± {half_width}"),
            format!(
                "the band must hold a whole order from 1 to {} (half the points per revolution)",
                (n as f64 / 2.0).ceil() - 1.0
            ),
        ));
    }
    let (lo, hi) = (lo as usize, hi as usize);
    let spectrum = spectrum_of(x);
    // The analytic signal's spectrum: twice the positive orders, none negative; by the complex
    // inverse of a real FFT's pair: real and imaginary parts are the inverses of X and −iX.
    let band: Vec<Complex64> = (0..spectrum.len())
        .map(|k| {
            if (lo..=hi).contains(&k) {
                spectrum[k]
            } else {
                Complex64::new(0.0, 0.0)
            }
        })
        .collect();
    let real = from_spectrum(&band, n);
    let quadrature: Vec<Complex64> = band.iter().map(|c| Complex64::new(c.im, -c.re)).collect();
    let imag = from_spectrum(&quadrature, n);
    Ok(real.iter().zip(&imag).map(|(r, i)| r.hypot(*i)).collect())
}

/// How [`gear_metrics`] computes NB4.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct GearMetricsOptions {
    /// Half-width of NB4's band about its centre, orders; `None`: a tenth of the centre order,
    /// at least 1.
    pub nb4_half_width: Option<f64>,
}

/// The gear condition indicators of one record's TSA, in the JSON of
/// `hdvib indicators --shaft` (the keys `fm0` … `sideband_level_factor` are part of the
/// contract). A figure that is undefined for the record (no meshing component in the TSA's
/// band, a signal without variance) is `None` (JSON null) and `notes` says why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GearMetrics {
    /// FM0, dimensionless.
    pub fm0: Option<f64>,
    /// FM4, dimensionless (3 for Gaussian noise).
    pub fm4: Option<f64>,
    /// M6A, dimensionless (15 for Gaussian noise).
    pub m6a: Option<f64>,
    /// M8A, dimensionless (105 for Gaussian noise).
    pub m8a: Option<f64>,
    /// NA4 over the run's records so far, dimensionless (3 for Gaussian noise).
    pub na4: Option<f64>,
    /// NB4 over the run's records so far, dimensionless.
    pub nb4: Option<f64>,
    /// Energy ratio `RMS(d) / RMS(regular)`, dimensionless.
    pub er: Option<f64>,
    /// Sideband index, the record's unit.
    pub sideband_index: Option<f64>,
    /// Sideband level factor, dimensionless.
    pub sideband_level_factor: Option<f64>,
    /// RMS of the TSA (mean included), the record's unit.
    pub rms: f64,
    /// Kurtosis of the TSA (3 for Gaussian noise).
    pub kurtosis: f64,
    /// Crest factor of the TSA, peak over RMS.
    pub crest_factor: f64,
    /// Peak of the TSA, `max |x|`, the record's unit.
    pub peak: f64,
    /// Peak-to-peak of the TSA, the record's unit.
    pub peak_to_peak: f64,
    /// The order whose first-order sidebands the sideband figures take (the mesh order when
    /// it is a whole order inside the TSA's band, else the carrier order).
    pub sideband_order: Option<usize>,
    /// NB4's band, orders `[low, high]`, about the same order.
    pub nb4_band: Option<[f64; 2]>,
    /// Records NA4 and NB4 were normalised over (the history and the current one).
    pub records: usize,
    /// Why a figure is null, one line each.
    pub notes: Vec<String>,
}

/// The gear condition indicators of the TSA `average` (one revolution) with the regular
/// orders `orders`; `history` holds the TSAs of the run's earlier records (oldest first, same
/// points per revolution) for NA4 and NB4's run-ensemble normalisation (empty: the current
/// record alone).
///
/// Errors: an average or history entry of fewer than 8 points, not finite, or of another
/// length; an average without variance.
pub fn gear_metrics(
    average: &[f64],
    orders: &RegularOrders,
    history: &[&[f64]],
    options: &GearMetricsOptions,
) -> Result<GearMetrics, TsaError> {
    check_revolution(average, "average")?;
    let n = average.len();
    for (j, h) in history.iter().enumerate() {
        if h.len() != n {
            return Err(parameter(
                "history",
                format!("record {} of {} points", j + 1, h.len()),
                format!("every record must have the current one's {n} points per revolution"),
            ));
        }
    }
    let zero = crate::signal::indicators(average).map_err(TsaError::Signal)?;
    let mut notes = Vec::new();
    let derived = derived_signals(average, orders)?;
    let (lo, hi) = average
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    let spectrum = spectrum_of(average);
    let top = n / 2;
    let amplitude = |o: usize| {
        let a = 2.0 * spectrum[o].norm() / n as f64;
        if 2 * o == n {
            a / 2.0
        } else {
            a
        }
    };
    let fm4 = noted(&mut notes, fm4(&derived.difference), "fm4");
    let m6a = noted(&mut notes, m6a(&derived.difference), "m6a");
    let m8a = noted(&mut notes, m8a(&derived.difference), "m8a");
    let mut residuals: Vec<Vec<f64>> = Vec::with_capacity(history.len() + 1);
    for h in history {
        residuals.push(derived_signals(h, orders)?.residual);
    }
    residuals.push(derived.residual.clone());
    let refs: Vec<&[f64]> = residuals.iter().map(Vec::as_slice).collect();
    let na4 = noted(&mut notes, na4(&refs), "na4");
    let meshing = orders.meshing(top + 1);
    let mesh_sum: f64 = meshing.iter().map(|&o| amplitude(o)).sum();
    let fm0 = if meshing.is_empty() {
        notes.push("fm0: no mesh or carrier harmonic in the TSA's band".into());
        None
    } else if mesh_sum > 0.0 {
        Some((hi - lo) / mesh_sum)
    } else {
        notes.push("fm0: the meshing harmonics have no amplitude".into());
        None
    };
    let rms = |x: &[f64]| (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
    let regular_rms = rms(&derived.regular);
    let er = if regular_rms > 0.0 {
        Some(rms(&derived.difference) / regular_rms)
    } else {
        notes.push("er: the regular signal is zero".into());
        None
    };
    let sideband_order = orders
        .mesh
        .filter(|&m| m + 1 < top)
        .or(orders.carrier.filter(|&c| c + 1 < top));
    let (sideband_index, sideband_level_factor) = match sideband_order {
        Some(m) => {
            let pair = amplitude(m - 1) + amplitude(m + 1);
            let mean = average.iter().sum::<f64>() / n as f64;
            let sd = (average.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
            (Some(pair / 2.0), (sd > 0.0).then(|| pair / sd))
        }
        None => {
            notes.push(
                "sideband_index, sideband_level_factor: no mesh or carrier order with both \
                 sidebands in the TSA's band"
                    .into(),
            );
            (None, None)
        }
    };
    let mut nb4_band = None;
    let nb4 = match sideband_order {
        Some(m) => {
            let half = options.nb4_half_width.unwrap_or((m as f64 / 10.0).max(1.0));
            nb4_band = Some([m as f64 - half, m as f64 + half]);
            let mut envelopes = Vec::with_capacity(history.len() + 1);
            let mut failed = None;
            for x in history.iter().copied().chain(std::iter::once(average)) {
                match band_envelope(x, m as f64, half) {
                    Ok(e) => envelopes.push(e),
                    Err(e) => {
                        failed = Some(e);
                        break;
                    }
                }
            }
            match failed {
                Some(e) => noted(&mut notes, Err(e), "nb4"),
                None => {
                    let refs: Vec<&[f64]> = envelopes.iter().map(Vec::as_slice).collect();
                    noted(&mut notes, run_ensemble_kurtosis(&refs, "envelope"), "nb4")
                }
            }
        }
        None => {
            notes.push("nb4: no mesh or carrier order in the TSA's band".into());
            None
        }
    };
    Ok(GearMetrics {
        fm0,
        fm4,
        m6a,
        m8a,
        na4,
        nb4,
        er,
        sideband_index,
        sideband_level_factor,
        rms: zero.rms,
        kurtosis: zero.kurtosis,
        crest_factor: zero.crest_factor,
        peak: zero.peak,
        peak_to_peak: hi - lo,
        sideband_order,
        nb4_band,
        records: history.len() + 1,
        notes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn a_tone_has_fm4_one_and_a_half() {
        let x: Vec<f64> = (0..256)
            .map(|p| (TAU * 7.0 * p as f64 / 256.0 + 0.3).cos())
            .collect();
        // Σ cos⁴ / N = 3/8, (Σ cos² / N)² = 1/4: FM4 = 1.5; cos⁶: 5/16 / (1/8) = 2.5;
        // cos⁸: 35/128 / (1/16) = 4.375.
        assert!((fm4(&x).unwrap() - 1.5).abs() < 1e-12);
        assert!((m6a(&x).unwrap() - 2.5).abs() < 1e-12);
        assert!((m8a(&x).unwrap() - 4.375).abs() < 1e-12);
    }

    #[test]
    fn the_envelope_of_a_modulated_carrier_is_its_modulation() {
        let n = 512;
        let x: Vec<f64> = (0..n)
            .map(|p| {
                let t = TAU * p as f64 / n as f64;
                (1.0 + 0.5 * (3.0 * t).cos()) * (100.0 * t).cos()
            })
            .collect();
        let e = band_envelope(&x, 100.0, 10.0).unwrap();
        for (p, v) in e.iter().enumerate() {
            let t = TAU * p as f64 / n as f64;
            assert!((v - (1.0 + 0.5 * (3.0 * t).cos())).abs() < 1e-12);
        }
    }
}
