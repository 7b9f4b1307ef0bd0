//! Matching a spectrum's peaks to the feature frequencies of a drive: which detected peaks are
//! carriers, sidebands, odd orders, output harmonics or the meshing frequency; how the spectral
//! energy divides among them; and the input speed estimated from the spectrum.

use serde::{Deserialize, Serialize};

use crate::features::{Family, FeatureSet};
use crate::signal::{Peak, Spectrum};

/// A detected peak that lies within the tolerance of a feature line.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Match {
    /// The line's family.
    pub family: Family,
    /// The line's order.
    pub n: u32,
    /// The line's sideband index.
    pub k: i32,
    /// The line's order of its force's rotation (a fault's line; 0, and then not in the JSON,
    /// for every other).
    #[serde(default, skip_serializing_if = "crate::features::is_zero")]
    pub m: i32,
    /// The line's nominal frequency, Hz.
    pub predicted_hz: f64,
    /// The peak's refined frequency, Hz.
    pub measured_hz: f64,
    /// The peak's refined amplitude, in the signal's unit.
    pub amplitude: f64,
}

/// A detected peak that matches no feature line.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Unmatched {
    /// Refined frequency, Hz.
    pub hz: f64,
    /// Refined amplitude, in the signal's unit.
    pub amplitude: f64,
}

/// Shares of the spectral energy (sum of squared amplitudes over the bins, DC left out), each in
/// [0, 1], summing to 1: bins within the tolerance of a line go to its group, bins within
/// [`MESH_BAND`] of a meshing harmonic to `mesh_band`, the rest to `other`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct EnergyShare {
    /// The even-order carrier families `C0`, `C−`, `C+` with their sidebands.
    pub carriers: f64,
    /// Odd orders of fn.
    pub odd_orders: f64,
    /// Harmonics of the output frequency.
    pub output_harmonics: f64,
    /// The meshing frequency's band(s).
    pub mesh_band: f64,
    /// The faults' families (docs/model.md §13.5; 0 when none is listed).
    #[serde(default)]
    pub faults: f64,
    /// Everything else.
    pub other: f64,
}

/// Half-width of the meshing band, as a fraction of the meshing frequency (1 %).
pub const MESH_BAND: f64 = 0.01;

/// Assigns each peak to the nearest feature line within `tolerance_hz`; the others are
/// unmatched (strongest first).
///
/// The families overlap: `C−` is the `−(n − 1)` sideband of `C0`, `C+` the `−2` sideband of `C−`.
/// Of lines at the same frequency (within 1e-9 Hz) the one with the smallest `|k|` is named,
/// so a carrier is reported as a carrier.
pub fn match_peaks(
    peaks: &[Peak],
    features: &FeatureSet,
    tolerance_hz: f64,
) -> (Vec<Match>, Vec<Unmatched>) {
    let mut matched = Vec::new();
    let mut unmatched = Vec::new();
    for p in peaks {
        let distance = |hz: f64| (hz - p.frequency).abs();
        let closest = features
            .lines
            .iter()
            .map(|l| distance(l.hz))
            .fold(f64::INFINITY, f64::min);
        let nearest = features
            .lines
            .iter()
            .filter(|l| distance(l.hz) <= closest + 1e-9)
            .min_by_key(|l| l.k.unsigned_abs())
            .map(|l| (l, distance(l.hz)));
        match nearest {
            Some((l, d)) if d <= tolerance_hz => matched.push(Match {
                family: l.family,
                n: l.n,
                k: l.k,
                m: l.m,
                predicted_hz: l.hz,
                measured_hz: p.frequency,
                amplitude: p.amplitude,
            }),
            _ => unmatched.push(Unmatched {
                hz: p.frequency,
                amplitude: p.amplitude,
            }),
        }
    }
    matched.sort_by(|a, b| a.predicted_hz.total_cmp(&b.predicted_hz));
    unmatched.sort_by(|a, b| b.amplitude.total_cmp(&a.amplitude));
    (matched, unmatched)
}

/// How the energy of `spectrum` divides among the feature groups (see [`EnergyShare`]).
pub fn energy_share(spectrum: &Spectrum, features: &FeatureSet, tolerance_hz: f64) -> EnergyShare {
    let mut lines: Vec<(f64, Family)> = features.lines.iter().map(|l| (l.hz, l.family)).collect();
    lines.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mesh: Vec<f64> = features
        .lines
        .iter()
        .filter(|l| l.family == Family::Mesh)
        .map(|l| l.hz)
        .collect();
    let mut share = EnergyShare::default();
    let mut total = 0.0;
    // The first line at or above the bin's frequency: the bins rise, so it only moves up (what
    // `lines.partition_point(|l| l.0 < f)` finds, without a search per bin).
    let mut at = 0;
    // Amplitudes far from 1 (beyond 2^±200) are scaled by a power of two, exactly, so that their
    // squares neither overflow nor underflow: the shares are ratios.
    let largest = spectrum
        .amplitude
        .iter()
        .skip(1)
        .fold(0.0f64, |m, a| m.max(a.abs()));
    let k = crate::signal::scale_exponent(largest);
    for (i, a) in spectrum.amplitude.iter().enumerate().skip(1) {
        let f = spectrum.frequency(i);
        let a = k.map_or(*a, |k| crate::signal::times_pow2(*a, k));
        let e = a * a;
        total += e;
        while at < lines.len() && lines[at].0 < f {
            at += 1;
        }
        let near = [at.checked_sub(1), Some(at)]
            .into_iter()
            .flatten()
            .filter_map(|j| lines.get(j))
            .map(|l| ((l.0 - f).abs(), l.1))
            .filter(|(d, _)| *d <= tolerance_hz)
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let slot = match near.map(|n| n.1) {
            Some(Family::CarrierInput | Family::CarrierMinus | Family::CarrierPlus) => {
                &mut share.carriers
            }
            Some(Family::OddOrder) => &mut share.odd_orders,
            Some(Family::OutputHarmonic) => &mut share.output_harmonics,
            Some(Family::Mesh) => &mut share.mesh_band,
            Some(f) if f.is_fault() => &mut share.faults,
            Some(_) => &mut share.other,
            None if mesh.iter().any(|m| (f - m).abs() <= MESH_BAND * m) => &mut share.mesh_band,
            None => &mut share.other,
        };
        *slot += e;
    }
    if total > 0.0 {
        for v in [
            &mut share.carriers,
            &mut share.odd_orders,
            &mut share.output_harmonics,
            &mut share.mesh_band,
            &mut share.faults,
            &mut share.other,
        ] {
            *v /= total;
        }
    }
    share
}

/// The input frequency fn that best explains the carrier families of `peaks`, searched over
/// `[low_hz, high_hz]`, for a drive whose output turns at `fn / ratio` (`same_direction`: with
/// the input, as when the flexspline is fixed).
///
/// Two stages: a comb search scores each candidate fn (on a grid finer than the spectrum's bin
/// divided by twice the highest order) by the summed spectrum amplitude at its predicted
/// carriers `C0`, `C−`, `C+` of orders 2..=`max_order`; then every peak within two bins of a
/// predicted carrier gives its own estimate (its frequency over the carrier's multiple of fn), and
/// these are averaged with weights `(multiple · amplitude)²`, since a higher order and a stronger
/// line pin fn more tightly. Returns `None` if no carrier is found.
pub fn estimate_input_hz(
    spectrum: &Spectrum,
    peaks: &[Peak],
    ratio: f64,
    same_direction: bool,
    (low_hz, high_hz): (f64, f64),
    max_order: u32,
) -> Option<f64> {
    let r = if same_direction {
        1.0 / ratio
    } else {
        -1.0 / ratio
    };
    // Each carrier is fn times a multiple: n, n − (n − 1) r, n − (n + 1) r.
    let multiples: Vec<f64> = (2..=max_order)
        .step_by(2)
        .flat_map(|n| {
            let n = n as f64;
            [n, n - (n - 1.0) * r, n - (n + 1.0) * r]
        })
        .collect();
    let top = multiples.iter().cloned().fold(1.0, f64::max);
    let amplitude_at = |f: f64| -> f64 {
        let x = (f - spectrum.start_frequency) / spectrum.frequency_step;
        let i = x.floor();
        if i < 0.0 || i as usize + 1 >= spectrum.len() {
            return 0.0;
        }
        let (i, w) = (i as usize, x - i);
        spectrum.amplitude[i] * (1.0 - w) + spectrum.amplitude[i + 1] * w
    };
    let step = spectrum.frequency_step / (2.0 * top);
    let count = ((high_hz - low_hz) / step).ceil().max(1.0) as usize;
    let (mut best, mut best_score) = (None, 0.0);
    for j in 0..=count {
        let f = low_hz + j as f64 * step;
        let score: f64 = multiples.iter().map(|m| amplitude_at(m * f)).sum();
        if score > best_score {
            (best, best_score) = (Some(f), score);
        }
    }
    let coarse = best?;
    let window = 2.0 * spectrum.frequency_step;
    let (mut sum, mut weights) = (0.0, 0.0);
    for m in &multiples {
        let predicted = m * coarse;
        let nearest = peaks
            .iter()
            .filter(|p| (p.frequency - predicted).abs() <= window)
            .max_by(|a, b| a.amplitude.total_cmp(&b.amplitude));
        if let Some(p) = nearest {
            let w = (m * p.amplitude).powi(2);
            sum += w * p.frequency / m;
            weights += w;
        }
    }
    Some(if weights > 0.0 { sum / weights } else { coarse })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::features::{feature_lines, FeatureOptions};
    use crate::kinematics::{FixedPart, Kinematics};
    use crate::signal::{amplitude_spectrum, find_peaks, Detrend, PeakOptions, Window};

    /// A signal built from the carrier families at `fn_hz` (200/202 teeth), plus white noise.
    fn carriers(fn_hz: f64, seconds: f64, noise: f64) -> (Vec<f64>, f64) {
        let fs = 51200.0;
        let fc = fn_hz * 2.0 / 202.0;
        let n_samples = (seconds * fs) as usize;
        let mut state = 12345u64;
        let mut lines = Vec::new();
        for n in (2..=10).step_by(2) {
            let n = n as f64;
            let a = 1.0 / n;
            lines.push((n * fn_hz, a));
            lines.push((n * fn_hz - (n - 1.0) * fc, 1.3 * a));
            lines.push((n * fn_hz - (n + 1.0) * fc, 0.2 * a));
            lines.push((n * fn_hz + fc, 0.05 * a));
        }
        let x = (0..n_samples)
            .map(|k| {
                let t = k as f64 / fs;
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let u = (state >> 11) as f64 / (1u64 << 52) as f64 - 1.0;
                lines
                    .iter()
                    .enumerate()
                    .map(|(i, (f, a))| a * (std::f64::consts::TAU * f * t + i as f64).sin())
                    .sum::<f64>()
                    + noise * u
            })
            .collect();
        (x, fs)
    }

    #[test]
    fn estimates_an_off_nominal_input_speed_from_the_spectrum_alone() {
        // The paper's rig ran at 200.05 Hz where 200 Hz was nominal: fn off by 0.0125 Hz.
        for true_fn in [50.0125, 49.993] {
            let (x, fs) = carriers(true_fn, 20.0, 0.05);
            let s = amplitude_spectrum(&x, fs, Window::Hann, Detrend::Mean).unwrap();
            let peaks = find_peaks(&s, &PeakOptions::default());
            let est = estimate_input_hz(&s, &peaks, 101.0, true, (49.0, 51.0), 10).unwrap();
            eprintln!(
                "fn {true_fn}: estimated {est}, error {:.2e} Hz",
                est - true_fn
            );
            assert!(
                (est - true_fn).abs() < 0.005,
                "estimated {est} for {true_fn}"
            );
            assert!(
                (est - true_fn).abs() < 5e-4,
                "estimated {est} for {true_fn}: worse than expected"
            );
        }
    }

    #[test]
    fn matches_carriers_and_shares_energy() {
        let (x, fs) = carriers(50.0, 20.2, 1e-4);
        let s = amplitude_spectrum(&x, fs, Window::Hann, Detrend::Mean).unwrap();
        let peaks = find_peaks(&s, &PeakOptions::default());
        let k = Kinematics::new(200, 202, FixedPart::Flexspline, 50.0);
        let features = feature_lines(&k, FeatureOptions::default());
        let (matched, unmatched) = match_peaks(&peaks, &features, 2.0 * s.frequency_step);
        for n in [4, 8, 10] {
            for family in [
                Family::CarrierInput,
                Family::CarrierMinus,
                Family::CarrierPlus,
            ] {
                let m = matched
                    .iter()
                    .find(|m| m.family == family && m.n == n && m.k == 0);
                let m = m.unwrap_or_else(|| panic!("{} n = {n} not matched", family.name()));
                assert!((m.measured_hz - m.predicted_hz).abs() < 1e-3, "{m:?}");
            }
        }
        assert!(unmatched.is_empty(), "{unmatched:?}");
        let e = energy_share(&s, &features, 2.0 * s.frequency_step);
        assert!(e.carriers > 0.99, "{e:?}");
        let sum = e.carriers + e.odd_orders + e.output_harmonics + e.mesh_band + e.other;
        assert!((sum - 1.0).abs() < 1e-12);
        // The spectrum 2^±700 times as large (its squares overflow or underflow: the shares
        // were NaN or 0/0): the same shares, bit for bit; 1e200 times, within round-off.
        for k in [700, -700] {
            let mut big = s.clone();
            big.amplitude
                .iter_mut()
                .for_each(|a| *a = crate::signal::times_pow2(*a, k));
            let b = energy_share(&big, &features, 2.0 * s.frequency_step);
            assert_eq!(b, e, "2^{k}");
        }
        let mut big = s.clone();
        big.amplitude.iter_mut().for_each(|a| *a *= 1e200);
        let b = energy_share(&big, &features, 2.0 * s.frequency_step);
        assert!((b.carriers - e.carriers).abs() < 1e-12, "{b:?}");
    }
}
