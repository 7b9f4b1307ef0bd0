//! `hdvib::signal::find_peaks`: detection against the noise floor, and the accuracy of the
//! frequency and amplitude refinement on off-bin sinusoids (8192 samples at 51.2 kHz, bins of
//! 6.25 Hz). The measured worst errors are printed (`-- --nocapture`).

use std::f64::consts::PI;

use hdvib::signal::{
    amplitude_spectrum, find_peaks, noise_floor, refine_peak, to_db, zoom_spectrum, Detrend,
    NoiseFloor, Peak, PeakOptions, Refinement, Spectrum, Window,
};

const FS: f64 = 51200.0;
const N: usize = 8192;

mod common;
use common::Lcg;

fn tone(amplitude: f64, bins: f64, phase: f64) -> impl Fn(usize) -> f64 {
    let f = bins * FS / N as f64;
    move |k| amplitude * (2.0 * PI * f * k as f64 / FS + phase).cos()
}

/// Worst (frequency error in bins, relative amplitude error) over bins k0 + δ, δ = 0 .. 0.5,
/// several phases, for one window and refinement, single tone.
fn worst_errors(window: Window, refinement: Refinement) -> (f64, f64) {
    let amplitude = 1.3;
    let (mut df, mut da) = (0.0f64, 0.0f64);
    for k0 in [200usize, 537, 1500, 3001] {
        for delta in [0.0, 0.1, 0.2, 0.25, 0.3, 0.4, 0.5] {
            for phase in [0.0, 0.9, 2.2] {
                let bins = k0 as f64 + delta;
                let t = tone(amplitude, bins, phase);
                let x: Vec<f64> = (0..N).map(t).collect();
                let s = amplitude_spectrum(&x, FS, window, Detrend::Mean).unwrap();
                let options = PeakOptions {
                    refinement,
                    ..PeakOptions::default()
                };
                let peaks = find_peaks(&s, &options);
                assert_eq!(peaks.len(), 1, "{window} {refinement:?} {bins}: {peaks:?}");
                let p = peaks[0];
                df = df.max((p.frequency / s.bin_width() - bins).abs());
                da = da.max((p.amplitude / amplitude - 1.0).abs());
            }
        }
    }
    (df, da)
}

#[test]
fn hann_window_kernel_refinement_is_within_a_thousandth_of_a_bin() {
    let (df, da) = worst_errors(Window::Hann, Refinement::WindowKernel);
    println!("hann, window-kernel: worst frequency error {df:.2e} bin, amplitude {da:.2e}");
    assert!(df < 1e-3, "{df}");
    assert!(da < 1e-3, "{da}");
}

#[test]
fn flat_top_amplitude_within_a_thousandth() {
    let (df, da) = worst_errors(Window::FlatTop, Refinement::WindowKernel);
    println!("flat-top, window-kernel: worst frequency error {df:.2e} bin, amplitude {da:.2e}");
    assert!(da < 1e-3, "{da}");
    assert!(df < 1e-2, "{df}");
    // Unrefined: the grid point's own reading (the window's scalloping, 0.1125 % at 0.5 bin).
    let (df, da) = worst_errors(Window::FlatTop, Refinement::None);
    println!("flat-top, none: worst frequency error {df:.2e} bin, amplitude {da:.2e}");
    assert!(da < 1.15e-3, "{da}");
    assert!(df <= 0.5 + 1e-9, "{df}");
}

#[test]
fn other_windows_and_the_parabolic_estimator() {
    for window in [Window::Rectangular, Window::Hamming, Window::BlackmanHarris] {
        let (df, da) = worst_errors(window, Refinement::WindowKernel);
        println!("{window}, window-kernel: worst frequency error {df:.2e} bin, amplitude {da:.2e}");
        // The rectangular window's slow side-lobe decay lets the negative-frequency image leak.
        let bound = if window == Window::Rectangular {
            1e-2
        } else {
            1e-3
        };
        assert!(df < bound && da < bound, "{window}: {df} {da}");
    }
    // The classical estimator, for comparison: clearly worse, but within its known bias.
    let (df, da) = worst_errors(Window::Hann, Refinement::ParabolicLog);
    println!("hann, parabolic-log: worst frequency error {df:.2e} bin, amplitude {da:.2e}");
    assert!(df < 0.02 && da < 0.04, "{df} {da}");
    assert!(
        df > 1e-3,
        "the kernel fit should be the better estimator: {df}"
    );
    let (df, da) = worst_errors(Window::FlatTop, Refinement::ParabolicLog);
    println!("flat-top, parabolic-log: worst frequency error {df:.2e} bin, amplitude {da:.2e}");
}

#[test]
fn finds_exactly_the_planted_lines_in_noise() {
    // Three lines 0 dB, -20 dB, -40 dB plus uniform noise of ±1e-3 (about -90 dB per bin).
    let lines = [(1.0, 321.37), (0.1, 1000.81), (0.01, 2500.5)];
    let mut g = Lcg(99);
    let x: Vec<f64> = (0..N)
        .map(|k| {
            lines
                .iter()
                .map(|&(a, b)| tone(a, b, 0.3 * b)(k))
                .sum::<f64>()
                + 1e-3 * g.next()
        })
        .collect();
    for window in [Window::Hann, Window::BlackmanHarris, Window::FlatTop] {
        let s = amplitude_spectrum(&x, FS, window, Detrend::Mean).unwrap();
        let peaks = find_peaks(&s, &PeakOptions::default());
        assert_eq!(peaks.len(), 3, "{window}: {peaks:?}");
        // The flat top passes the most noise (ENBW 3.77 bins) and its flat main lobe makes its
        // frequency estimate the noisiest: at the -40 dB line noise is 2.5e-3 of the amplitude.
        let (bound_f, bound_a) = if window == Window::FlatTop {
            (0.05, 5e-3)
        } else {
            (5e-3, 2e-3)
        };
        let (mut worst_f, mut worst_a) = (0.0f64, 0.0f64);
        for (p, (a, b)) in peaks.iter().zip(lines) {
            let df = (p.frequency / s.bin_width() - b).abs();
            let da = (p.amplitude / a - 1.0).abs();
            worst_f = worst_f.max(df);
            worst_a = worst_a.max(da);
            assert!(
                df < bound_f && da < bound_a,
                "{window}: {p:?} vs ({a}, {b})"
            );
            assert!(p.above_floor_db > 40.0 && p.prominence_db > 40.0, "{p:?}");
        }
        println!("{window}, 3 lines in noise: worst {worst_f:.2e} bin, amplitude {worst_a:.2e}");
        // Raising the floor threshold drops the weakest line; a limit below the largest too.
        let strict = PeakOptions {
            min_above_floor_db: peaks[2].above_floor_db + 1.0,
            ..PeakOptions::default()
        };
        assert_eq!(find_peaks(&s, &strict).len(), 2);
        let near_top = PeakOptions {
            max_below_largest_db: Some(30.0),
            ..PeakOptions::default()
        };
        assert_eq!(find_peaks(&s, &near_top).len(), 2);
    }
}

#[test]
fn noise_floor_is_a_median() {
    let a: Vec<f64> = (0..101).map(|k| k as f64).collect();
    assert_eq!(noise_floor(&a, NoiseFloor::Global), vec![50.0; 101]);
    let f = noise_floor(&a, NoiseFloor::Sliding { half_width: 5 });
    assert_eq!(f[0], 5.0); // run slid inwards: 0 ..= 10
    assert_eq!(f[50], 50.0);
    assert_eq!(f[100], 95.0);
    // Longer run than the spectrum: the global median; even count: mean of the middle two.
    assert_eq!(
        noise_floor(
            &[4.0, 1.0, 3.0, 2.0],
            NoiseFloor::Sliding { half_width: 10 }
        ),
        vec![2.5; 4]
    );
    // A line does not lift it.
    let mut b = vec![1.0; 65];
    b[32] = 1e6;
    b[33] = 1e5;
    assert_eq!(noise_floor(&b, NoiseFloor::default())[32], 1.0);
    assert!(noise_floor(&[], NoiseFloor::Global).is_empty());
}

#[test]
fn the_sliding_noise_floor_is_the_median_of_each_window_to_the_bit() {
    // Oracle: sort each window afresh (the window held inside the spectrum at its ends).
    let naive = |a: &[f64], half_width: usize| -> Vec<f64> {
        let width = 2 * half_width + 1;
        (0..a.len())
            .map(|i| {
                let start = i.saturating_sub(half_width).min(a.len() - width);
                let mut w = a[start..start + width].to_vec();
                w.sort_by(f64::total_cmp);
                w[half_width]
            })
            .collect()
    };
    let mut rng = Lcg(7);
    for (n, half_width, signed) in [
        (3, 1, false),
        (10, 4, false),
        (1000, 32, false),
        (5000, 7, false),
        (2000, 32, true),
    ] {
        // Noise, with ties (a quantised stretch) and exact zeros, as spectra have; and any
        // order `total_cmp` knows: negative values, −0 against +0, infinities.
        let a: Vec<f64> = (0..n)
            .map(|k| {
                let x = if signed { rng.next() } else { rng.next().abs() };
                match k % 5 {
                    0 => (x * 8.0).floor() / 8.0,
                    1 if signed && k % 3 == 0 => -0.0,
                    1 => 0.0,
                    2 if signed && k % 7 == 0 => f64::INFINITY,
                    3 if signed && k % 7 == 0 => f64::NEG_INFINITY,
                    _ => x,
                }
            })
            .collect();
        let f = noise_floor(&a, NoiseFloor::Sliding { half_width });
        let oracle = naive(&a, half_width);
        assert!(
            f.iter()
                .zip(&oracle)
                .all(|(x, y)| x.to_bits() == y.to_bits()),
            "n = {n}, half width {half_width}"
        );
    }
}

#[test]
fn prominences_are_those_of_a_scan_to_the_nearest_higher_point() {
    // Oracle: on each side, scan from the maximum to the nearest strictly higher point (or the
    // end), keeping the lowest value; the base is the higher of the two.
    let naive_base = |a: &[f64], i: usize| {
        let mut left = a[i];
        for j in (0..i).rev() {
            if a[j] > a[i] {
                break;
            }
            left = left.min(a[j]);
        }
        let mut right = a[i];
        for &v in &a[i + 1..] {
            if v > a[i] {
                break;
            }
            right = right.min(v);
        }
        left.max(right)
    };
    let mut rng = Lcg(11);
    // Noise under lines of many heights, plateaus and a quantised stretch: every maximum kept.
    let mut x: Vec<f64> = (0..N)
        .map(|k| tone(0.3, 100.25, 0.0)(k) + 1e-3 * rng.next())
        .collect();
    for (j, bins) in [410.0, 900.5, 1333.3, 2048.0, 3000.7].iter().enumerate() {
        let t = tone(0.05 * (j + 1) as f64, *bins, 0.3 * j as f64);
        for (k, v) in x.iter_mut().enumerate() {
            *v += t(k);
        }
    }
    let mut spectrum = amplitude_spectrum(&x, FS, Window::Hann, Detrend::Mean).unwrap();
    for v in &mut spectrum.amplitude[2000..2100] {
        *v = (*v * 1e4).round() / 1e4;
    }
    let options = PeakOptions {
        min_above_floor_db: f64::NEG_INFINITY,
        min_prominence_db: f64::NEG_INFINITY,
        max_below_largest_db: None,
        min_separation_bins: Some(0.0),
        ..PeakOptions::default()
    };
    let peaks = find_peaks(&spectrum, &options);
    assert!(peaks.len() > 500, "{}", peaks.len());
    let a = &spectrum.amplitude;
    for p in &peaks {
        let oracle = hdvib::signal::to_db(a[p.index], naive_base(a, p.index));
        assert_eq!(
            p.prominence_db.to_bits(),
            oracle.to_bits(),
            "peak at {}",
            p.index
        );
    }
}

/// `find_peaks` as its definition reads, the oracle of the test below: the floor at every
/// point ([`noise_floor`]), each maximum's bases by a scan to the nearest strictly higher
/// point, then the same filters, separation and refinement.
fn reference_peaks(s: &Spectrum, o: &PeakOptions) -> Vec<Peak> {
    let a = &s.amplitude;
    if a.len() < 3 {
        return Vec::new();
    }
    let floor = noise_floor(a, o.floor);
    let scan = |i: usize, side: &mut dyn Iterator<Item = usize>| {
        let mut low = a[i];
        for j in side {
            if a[j] > a[i] {
                break;
            }
            low = low.min(a[j]);
        }
        low
    };
    let mut candidates: Vec<(usize, f64)> = (1..a.len() - 1)
        .filter(|&i| a[i] > a[i - 1] && a[i] >= a[i + 1])
        .filter(|&i| to_db(a[i], floor[i]) >= o.min_above_floor_db)
        .map(|i| {
            let base = scan(i, &mut (0..i).rev()).max(scan(i, &mut (i + 1..a.len())));
            (i, to_db(a[i], base))
        })
        .filter(|&(_, prominence)| prominence >= o.min_prominence_db)
        .collect();
    let largest = candidates.iter().map(|&(i, _)| a[i]).fold(0.0, f64::max);
    if let Some(below) = o.max_below_largest_db {
        candidates.retain(|&(i, _)| to_db(a[i], largest) >= -below);
    }
    candidates.sort_by(|&(i, _), &(j, _)| a[j].total_cmp(&a[i]).then(i.cmp(&j)));
    let separation = o
        .min_separation_bins
        .unwrap_or_else(|| s.window.main_lobe_half_width())
        / s.step_in_bins();
    let mut kept: Vec<(usize, f64)> = Vec::new();
    for (i, prominence) in candidates {
        if kept
            .iter()
            .all(|&(j, _)| (i as f64 - j as f64).abs() >= separation)
        {
            kept.push((i, prominence));
        }
    }
    kept.sort_unstable_by_key(|&(i, _)| i);
    kept.into_iter()
        .map(|(index, prominence_db)| {
            let (frequency, amplitude) = refine_peak(s, index, o.refinement);
            Peak {
                index,
                frequency,
                amplitude,
                floor: floor[index],
                above_floor_db: to_db(a[index], floor[index]),
                prominence_db,
            }
        })
        .collect()
}

#[test]
fn peaks_are_those_of_the_floor_at_every_point_and_a_scan_to_the_bit() {
    // Lengths about the block sizes of the walk (64, 64², 64³), spectra falling with frequency
    // (a strong line's right walk then runs to the end), lines of many heights, plateaus, zeros.
    let mut rng = Lcg(23);
    let every = PeakOptions {
        min_above_floor_db: f64::NEG_INFINITY,
        min_prominence_db: f64::NEG_INFINITY,
        max_below_largest_db: None,
        min_separation_bins: Some(0.0),
        ..PeakOptions::default()
    };
    let options = [
        PeakOptions::default(),
        every,
        PeakOptions {
            min_above_floor_db: 3.0,
            min_prominence_db: 1.0,
            floor: NoiseFloor::Sliding { half_width: 3 },
            ..PeakOptions::default()
        },
        PeakOptions {
            floor: NoiseFloor::Global,
            min_above_floor_db: 6.0,
            ..PeakOptions::default()
        },
        PeakOptions {
            min_above_floor_db: -3.0,
            max_below_largest_db: None,
            ..PeakOptions::default()
        },
    ];
    let mut checked = 0;
    for n in [
        3, 4, 5, 63, 64, 65, 66, 127, 128, 129, 200, 4095, 4096, 4097, 4161, 262_145,
    ] {
        let mut a: Vec<f64> = (0..n)
            .map(|k| {
                let trend = 1.0 / (1.0 + k as f64 / 50.0);
                let v = trend * (1.0 + 0.5 * rng.next());
                match k % 7 {
                    0 => (v * 4.0).round() / 4.0,
                    3 if k % 5 == 0 => 0.0,
                    _ => v,
                }
            })
            .collect();
        for line in 0..n / 40 {
            let at = (rng.next().abs() * n as f64) as usize % n;
            a[at] += 10f64.powf(3.0 * rng.next()) * (1.0 + line as f64 % 3.0);
        }
        let s = Spectrum {
            start_frequency: 0.0,
            frequency_step: 1.0,
            amplitude: a,
            window: Window::Hann,
            record_length: 2 * n,
            sample_rate: 2.0 * n as f64,
        };
        for (k, o) in options.iter().enumerate() {
            if n > 5000 && ![0, 3].contains(&k) {
                continue; // the oracle's scans from most maxima: quadratic on a falling spectrum
            }
            let got = find_peaks(&s, o);
            let want = reference_peaks(&s, o);
            let bits = |p: &Peak| {
                (
                    p.index,
                    p.frequency.to_bits(),
                    p.amplitude.to_bits(),
                    p.floor.to_bits(),
                    p.above_floor_db.to_bits(),
                    p.prominence_db.to_bits(),
                )
            };
            assert_eq!(
                got.iter().map(bits).collect::<Vec<_>>(),
                want.iter().map(bits).collect::<Vec<_>>(),
                "n = {n}, options {k}"
            );
            checked += want.len();
        }
    }
    assert!(checked > 5000, "{checked} peaks checked");
}

#[test]
fn refinement_on_a_zoom_grid() {
    // The kernel fit works on a grid finer than the bins too (here 1/4 bin).
    let bins = 1234.37;
    let x: Vec<f64> = (0..N).map(tone(0.5, bins, 1.0)).collect();
    let f = bins * FS / N as f64;
    let quarter = FS / N as f64 / 4.0;
    let (low, high) = (f - 19.3 * quarter, f + 18.7 * quarter);
    let z = zoom_spectrum(&x, FS, low, high, 39, Window::Hann, Detrend::Mean).unwrap();
    assert!((z.step_in_bins() - 0.25).abs() < 1e-12);
    let peaks = find_peaks(&z, &PeakOptions::default());
    assert_eq!(peaks.len(), 1, "{peaks:?}");
    assert!((peaks[0].frequency - f).abs() < 1e-4 * z.bin_width());
    assert!((peaks[0].amplitude - 0.5).abs() < 1e-4);
    let (fp, _) = refine_peak(&z, peaks[0].index, Refinement::None);
    assert_eq!(fp, z.frequency(peaks[0].index));
}
