//! Order tracking (`hdvib::signal::{resample_to_angle, order_spectrum, angle_from_*}`) against
//! oracles: at constant speed the order spectrum is the frequency spectrum over fn; a chirp of
//! known phase resamples to pure orders; a tacho pulse train made from a known angle gives it back.

mod common;

use std::f64::consts::PI;

use common::Lcg;
use hdvib::signal::{
    amplitude_spectrum, angle_from_pulse_times, angle_from_speed, angle_from_tacho, find_peaks,
    order_spectrum, resample_to_angle, tacho_edges, Detrend, Direction, OrderOptions, PeakOptions,
    SignalError, Window,
};

/// The run-up of the oracles: 10 → 50 rev/s in 10 s, `φ(t) = 2π (10 t + 2 t²)` (300 revolutions).
fn run_up_angle(t: f64) -> f64 {
    2.0 * PI * (10.0 * t + 2.0 * t * t)
}

#[test]
fn at_constant_speed_the_order_spectrum_is_the_spectrum_over_fn() {
    // Carriers of the 200/202 drive at fn = 50 Hz (orders n and n − (n ± 1)/101), with noise.
    let (fs, fn_hz) = (8192.0, 50.0);
    let lines = [
        (2.0, 1.0),
        (2.0 - 1.0 / 101.0, 0.6),
        (4.0 - 3.0 / 101.0, 0.3),
        (4.0, 0.2),
        (6.0 - 7.0 / 101.0, 0.05),
    ];
    let mut noise = Lcg(7);
    let samples = 8 * 8192;
    let x: Vec<f64> = (0..samples)
        .map(|j| {
            let t = j as f64 / fs;
            lines
                .iter()
                .enumerate()
                .map(|(i, (o, a))| a * (2.0 * PI * o * fn_hz * t + i as f64).sin())
                .sum::<f64>()
                + 1e-4 * noise.next()
        })
        .collect();
    let angle: Vec<f64> = (0..samples)
        .map(|j| 2.0 * PI * fn_hz * j as f64 / fs)
        .collect();
    let options = OrderOptions::new(10.0);
    let resampled = resample_to_angle(&x, &angle, fs, &options).unwrap();
    assert_eq!(resampled.samples_per_rev, 40);
    assert!((resampled.speed_range.0 - fn_hz).abs() < 1e-9);
    assert!((resampled.speed_range.1 - fn_hz).abs() < 1e-9);
    let orders = order_spectrum(&resampled, Window::Hann).unwrap();
    assert!(orders.frequency(orders.len() - 1) <= 10.0);
    let order_peaks = find_peaks(&orders, &PeakOptions::default());
    let hz = amplitude_spectrum(&x, fs, Window::Hann, Detrend::Mean).unwrap();
    let hz_peaks = find_peaks(&hz, &PeakOptions::default());
    assert_eq!(hz_peaks.len(), lines.len());
    assert_eq!(order_peaks.len(), lines.len());
    let (mut worst_order, mut worst_amplitude) = (0.0f64, 0.0f64);
    for p in &hz_peaks {
        let q = order_peaks
            .iter()
            .min_by(|a, b| {
                (a.frequency * fn_hz - p.frequency)
                    .abs()
                    .total_cmp(&(b.frequency * fn_hz - p.frequency).abs())
            })
            .unwrap();
        let d_order = (q.frequency - p.frequency / fn_hz).abs();
        let d_amplitude = (q.amplitude - p.amplitude).abs() / p.amplitude;
        worst_order = worst_order.max(d_order);
        worst_amplitude = worst_amplitude.max(d_amplitude);
        // a tenth of the order spectrum's bin (1/400 order), 0.1 % of the amplitude
        assert!(d_order < 2.5e-4, "{q:?} vs {p:?}");
        assert!(d_amplitude < 1e-3, "{q:?} vs {p:?}");
    }
    println!(
        "constant speed: order spectrum vs spectrum/fn: worst {worst_order:.2e} order, \
         {worst_amplitude:.2e} relative amplitude"
    );
}

#[test]
fn a_run_up_chirp_resamples_to_pure_orders() {
    // sin(3 φ) + 0.5 sin(7.5 φ + 0.4) over the run-up, at 4096 Hz.
    let fs = 4096.0;
    let samples = 10 * 4096;
    let t = |j: usize| j as f64 / fs;
    let x: Vec<f64> = (0..samples)
        .map(|j| {
            let phi = run_up_angle(t(j));
            (3.0 * phi).sin() + 0.5 * (7.5 * phi + 0.4).sin()
        })
        .collect();
    let angle: Vec<f64> = (0..samples).map(|j| run_up_angle(t(j))).collect();
    for direction in [1.0, -1.0] {
        let angle: Vec<f64> = angle.iter().map(|a| direction * a).collect();
        let resampled = resample_to_angle(&x, &angle, fs, &OrderOptions::new(10.0)).unwrap();
        assert_eq!(resampled.reversed, direction < 0.0);
        assert!((resampled.speed_range.0 - 10.0).abs() < 1e-2);
        assert!((resampled.speed_range.1 - 50.0).abs() < 1e-2);
        // The grid is on the angle: sample m at (start + m / N) revolutions; check the signal there.
        let n = resampled.samples_per_rev as f64;
        let mut worst_sample = 0.0f64;
        for (m, y) in resampled.samples.iter().enumerate() {
            let phi = 2.0 * PI * (resampled.start_revolution + m as f64 / n);
            // (reversed, the grid follows −angle, which is φ again)
            let expected = (3.0 * phi).sin() + 0.5 * (7.5 * phi + 0.4).sin();
            worst_sample = worst_sample.max((y - expected).abs());
        }
        assert!(
            worst_sample < 1e-4,
            "resampled samples off by {worst_sample:.2e}"
        );
        let orders = order_spectrum(&resampled, Window::Hann).unwrap();
        let peaks = find_peaks(&orders, &PeakOptions::default());
        let mut found = Vec::new();
        for (order, amplitude) in [(3.0, 1.0), (7.5, 0.5)] {
            let p = peaks
                .iter()
                .find(|p| (p.frequency - order).abs() < 0.01)
                .unwrap_or_else(|| panic!("no peak at order {order}: {peaks:?}"));
            assert!(
                (p.amplitude - amplitude).abs() < 0.01 * amplitude,
                "order {order}: {p:?}"
            );
            found.push((
                (p.frequency - order).abs(),
                (p.amplitude / amplitude - 1.0).abs(),
            ));
        }
        // Nothing else above 1e-5 (-100 dB re the order-3 line) farther than 0.2 order from them
        // and from order 0 (where the Hann-weighted mean of the record is left over after its
        // plain mean is removed).
        let floor = orders
            .frequencies()
            .iter()
            .zip(&orders.amplitude)
            .filter(|(o, _)| **o > 0.2 && (*o - 3.0).abs() > 0.2 && (*o - 7.5).abs() > 0.2)
            .map(|(_, a)| *a)
            .fold(0.0, f64::max);
        assert!(floor < 1e-5, "largest other amplitude {floor:.2e}");
        println!(
            "run-up chirp (direction {direction}): order errors {:.2e}, {:.2e}; amplitude errors \
             {:.2e}, {:.2e}; samples within {worst_sample:.2e}; largest other line {floor:.2e}",
            found[0].0, found[1].0, found[0].1, found[1].1
        );
    }
}

#[test]
fn standing_still_contributes_nothing() {
    // Turn 40 revolutions at 20 rev/s, stand still 1 s (the signal rings at 333 Hz), turn again:
    // the order spectrum holds the order-5 line and not the ringing.
    let fs = 8192.0;
    let mut angle = Vec::new();
    let mut x = Vec::new();
    let mut phi = 0.0;
    for j in 0..(5 * 8192) {
        let t = j as f64 / fs;
        let moving = !(2.0..3.0).contains(&t);
        if moving {
            phi += 2.0 * PI * 20.0 / fs;
        }
        angle.push(phi);
        x.push(
            (5.0 * phi).sin()
                + if moving {
                    0.0
                } else {
                    (2.0 * PI * 333.0 * t).sin()
                },
        );
    }
    let resampled = resample_to_angle(&x, &angle, fs, &OrderOptions::new(10.0)).unwrap();
    assert_eq!(resampled.speed_range.0, 0.0);
    let orders = order_spectrum(&resampled, Window::Hann).unwrap();
    let peaks = find_peaks(&orders, &PeakOptions::default());
    assert!((peaks[0].frequency - 5.0).abs() < 1e-3, "{peaks:?}");
    assert!((peaks[0].amplitude - 1.0).abs() < 1e-3, "{peaks:?}");
    let other = peaks
        .iter()
        .skip(1)
        .map(|p| p.amplitude)
        .fold(0.0, f64::max);
    assert!(other < 1e-3, "{peaks:?}");
}

/// A 0/1 pulse train of `ppr` pulses per revolution of `angle`, high for the first half of each
/// pulse period: rising edges at angles `2π i / ppr`.
fn ideal_pulses(angle: &[f64], ppr: f64) -> Vec<f64> {
    angle
        .iter()
        .map(|a| {
            let phase = (a * ppr / (2.0 * PI)).rem_euclid(1.0);
            if phase < 0.5 {
                1.0
            } else {
                0.0
            }
        })
        .collect()
}

#[test]
fn a_tacho_pulse_train_gives_back_its_angle() {
    let fs = 10_000.0;
    let samples = 10 * 10_000;
    // Start a quarter pulse in, so the first sample is no edge.
    let offset = 2.0 * PI * 0.3 / 16.0;
    let truth: Vec<f64> = (0..samples)
        .map(|j| run_up_angle(j as f64 / fs) + offset)
        .collect();
    // The angle of the first rising edge: the first pulse boundary after the start.
    let first_edge = 2.0 * PI / 16.0;
    let error_within = |angle: &[f64]| {
        // Samples between the first and last pulse, and outside them.
        let edges_from = truth.iter().position(|a| *a >= first_edge).unwrap();
        let last_edge = (truth[samples - 1] * 16.0 / (2.0 * PI)).floor() * 2.0 * PI / 16.0;
        let edges_to = truth.iter().rposition(|a| *a <= last_edge).unwrap();
        let (mut inside, mut outside) = (0.0f64, 0.0f64);
        for (j, (a, t)) in angle.iter().zip(&truth).enumerate() {
            let e = (a - (t - first_edge)).abs();
            if (edges_from..=edges_to).contains(&j) {
                inside = inside.max(e);
            } else {
                outside = outside.max(e);
            }
        }
        (inside, outside)
    };
    // Ideal 0/1 train, 16 pulses per revolution: edges timed within half a sample, so at the
    // pulses the angle is within π f_max / fs = 0.0157 rad (half a sample at 50 rev/s). Between
    // them the PCHIP slopes come from pulse intervals of 12.5 samples or more with that jitter
    // (8 % at most), which adds up to 2 · 0.148 · 8 % · 12.5 samples = 0.3 samples more: within
    // 1.5 times the half sample everywhere.
    let pulses = ideal_pulses(&truth, 16.0);
    let angle = angle_from_tacho(&pulses, fs, 16).unwrap();
    let (inside, outside) = error_within(&angle);
    let bound = PI * 50.0 / fs;
    assert!(
        inside <= 1.5 * bound,
        "ideal train: {inside:.3e} rad > 1.5 × {bound:.3e}"
    );
    assert!(
        outside <= 1.5 * bound,
        "ideal train, extrapolated: {outside:.3e} rad"
    );
    // TTL-like: 0..5 V, edges rising over 2.9 samples or more (a clipped sine), and 1 % noise.
    let mut noise = Lcg(3);
    let ttl: Vec<f64> = truth
        .iter()
        .map(|a| 2.5 + 2.5 * (1.5 * (16.0 * a).sin()).clamp(-1.0, 1.0) + 0.05 * noise.next())
        .collect();
    let angle = angle_from_tacho(&ttl, fs, 16).unwrap();
    let (ttl_inside, ttl_outside) = error_within(&angle);
    assert!(ttl_inside <= 2e-3, "TTL train: {ttl_inside:.3e} rad");
    assert!(
        ttl_outside <= 2e-3,
        "TTL train, extrapolated: {ttl_outside:.3e} rad"
    );
    println!(
        "tacho: ideal 0/1 train within {inside:.2e} rad (extrapolated {outside:.2e}), bound \
         {bound:.2e}; TTL with 1 % noise within {ttl_inside:.2e} rad (extrapolated {ttl_outside:.2e})"
    );
    // From exact pulse times the interpolation alone is within 1e-6 rad.
    let times: Vec<f64> = (1..=1000)
        .map(|i| {
            // Solve 2π (10 t + 2 t²) = 2π i / 16 for t.
            let revs = i as f64 / 16.0;
            (-10.0 + (100.0 + 8.0 * revs).sqrt()) / 4.0
        })
        .collect();
    let angle = angle_from_pulse_times(&times, 16, samples, fs).unwrap();
    let worst = (0..samples)
        .map(|j| j as f64 / fs)
        .zip(&angle)
        .filter(|(t, _)| *t >= times[0] && *t <= times[999])
        .map(|(t, a)| (a - (run_up_angle(t) - 2.0 * PI / 16.0)).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-6, "PCHIP between exact pulses: {worst:.2e} rad");
    println!("tacho: PCHIP between exact pulse times within {worst:.2e} rad");
}

#[test]
fn tacho_errors_name_the_problem() {
    assert_eq!(
        tacho_edges(&[1.0; 50], 100.0).unwrap_err(),
        SignalError::NoPulses { edges: 0 }
    );
    let one = [0.0, 0.0, 1.0, 1.0, 1.0];
    let e = tacho_edges(&one, 100.0).unwrap_err();
    assert_eq!(
        e.to_string(),
        "the tacho signal has 1 rising edge(s): at least 2 are needed (a 0/1 or TTL-like pulse \
         train; an edge is a rise through the middle of its lowest and highest level)"
    );
    // Hysteresis: a dip to 0.4 between two highs is no new pulse.
    let x = [0.0, 1.0, 0.4, 1.0, 0.0, 1.0, 0.0];
    assert_eq!(tacho_edges(&x, 1.0).unwrap(), vec![0.5, 4.5]);
    let e = angle_from_pulse_times(&[0.0, 0.1], 0, 10, 100.0).unwrap_err();
    assert_eq!(
        e.to_string(),
        "pulses_per_rev = 0: a tacho gives at least 1 pulse per revolution"
    );
    let e = angle_from_pulse_times(&[0.0, 0.2, 0.1], 1, 10, 100.0).unwrap_err();
    assert_eq!(
        e.to_string(),
        "pulse_times = 0.1 at pulse 2: pulse times must be finite and increasing"
    );
    // Two pulses: constant speed.
    let a = angle_from_pulse_times(&[0.1, 0.2], 2, 4, 10.0).unwrap();
    let expected = [-PI, 0.0, PI, 2.0 * PI];
    for (a, e) in a.iter().zip(expected) {
        assert!((a - e).abs() < 1e-12, "{a} vs {e}");
    }
}

#[test]
fn angle_from_speed_integrates_a_ramp_exactly() {
    // 600 → 3000 rpm linearly over 1 s: angle 2π (10 t + 20 t²).
    let fs = 1000.0;
    let rpm: Vec<f64> = (0..=1000).map(|j| 600.0 + 2400.0 * j as f64 / fs).collect();
    let angle = angle_from_speed(&rpm, fs).unwrap();
    for (j, a) in angle.iter().enumerate() {
        let t = j as f64 / fs;
        let exact = 2.0 * PI * (10.0 * t + 20.0 * t * t);
        assert!(
            (a - exact).abs() < 1e-11 * exact.max(1.0),
            "{j}: {a} vs {exact}"
        );
    }
    assert!(matches!(
        angle_from_speed(&[1.0, f64::NAN], fs).unwrap_err(),
        SignalError::NonFinite { index: 1, .. }
    ));
}

#[test]
fn bad_angles_and_grids_are_errors_naming_the_valid_range() {
    let fs = 1000.0;
    let x = vec![0.0; 2000];
    let turning: Vec<f64> = (0..2000).map(|j| 2.0 * PI * 10.0 * j as f64 / fs).collect();
    let options = OrderOptions::new(10.0);
    // Turns back at sample 1000.
    let mut back = turning.clone();
    back[1000] = back[999] - 1e-3;
    let e = resample_to_angle(&x, &back, fs, &options).unwrap_err();
    assert_eq!(
        e,
        SignalError::AngleNotMonotone {
            index: 1000,
            time: 1.0
        }
    );
    assert_eq!(
        e.to_string(),
        "the shaft angle turns back at sample 1000 (1 s): it must be monotone (increasing or \
         decreasing, standing still allowed), or only one direction of motion followed (forward \
         or reverse)"
    );
    let message = |angle: &[f64], options: &OrderOptions| {
        resample_to_angle(&x, angle, fs, options)
            .unwrap_err()
            .to_string()
    };
    assert_eq!(
        message(&turning[..10], &options),
        "angle = 10 samples: the shaft angle needs one value per sample of the record (2000)"
    );
    assert_eq!(
        message(&vec![1.0; 2000], &options),
        "angle = constant: the shaft must turn during the record"
    );
    assert_eq!(
        message(
            &turning,
            &OrderOptions {
                samples_per_rev: 20,
                max_order: 10.0,
                ..OrderOptions::new(10.0)
            }
        ),
        "samples_per_rev = 20: must be above twice the highest order 10 (at least 21)"
    );
    assert_eq!(
        message(
            &turning,
            &OrderOptions {
                samples_per_rev: 40,
                max_order: f64::NAN,
                ..OrderOptions::new(10.0)
            }
        ),
        "max_order = NaN: the highest order must be a finite number > 0"
    );
    // 10 rev/s at 1 kHz: order 50 is the record's Nyquist; a grid of 100 per revolution for
    // order 10 would reach order 90.
    assert_eq!(
        message(
            &turning,
            &OrderOptions {
                samples_per_rev: 100,
                max_order: 10.0,
                ..OrderOptions::new(10.0)
            }
        ),
        "samples_per_rev = 100: at the record's top speed of 10 rev/s the resampling reaches \
         order 90 at 900 Hz, above half the sample rate (500 Hz): use at most 60 samples per \
         revolution"
    );
    assert_eq!(
        message(&turning, &OrderOptions::new(60.0)),
        "samples_per_rev = 240: the highest order 60 is above the record's highest order at its \
         top speed of 10 rev/s, 50 (half the sample rate over the speed): lower the highest order"
    );
    // Too short: 0.2 revolutions.
    assert_eq!(
        message(
            &turning[..20]
                .iter()
                .chain(&[turning[20]; 1980])
                .copied()
                .collect::<Vec<_>>(),
            &options
        ),
        "angle = 0.2 revolutions: the record must turn more than 0.425 revolutions, the \
         resampling kernel's length plus two samples at 40 per revolution"
    );
}

/// The largest difference between `resampled` and `f(φ)` at its grid angles `φ` (rad).
fn worst_against(resampled: &hdvib::signal::AngleSignal, f: impl Fn(f64) -> f64) -> f64 {
    let n = resampled.samples_per_rev as f64;
    resampled
        .samples
        .iter()
        .enumerate()
        .map(|(m, y)| (y - f(2.0 * PI * (resampled.start_revolution + m as f64 / n))).abs())
        .fold(0.0, f64::max)
}

#[test]
fn speed_power_refers_a_run_ups_amplitude_to_the_top_speed() {
    // An acceleration-like record over the run-up: sin(3 φ) with an amplitude growing as the
    // speed squared, (f / 50)² with f = 10 + 4t rev/s. With speed power 2 it resamples to the
    // pure order of amplitude 1 (to the kernel's accuracy, as the plain chirp above, and the
    // top speed's half-step offset, 2e-5); with 0 it keeps its envelope.
    let fs = 4096.0;
    let samples = 10 * 4096;
    let t = |j: usize| j as f64 / fs;
    let speed = |t: f64| 10.0 + 4.0 * t;
    let x: Vec<f64> = (0..samples)
        .map(|j| (speed(t(j)) / 50.0).powi(2) * (3.0 * run_up_angle(t(j))).sin())
        .collect();
    let angle: Vec<f64> = (0..samples).map(|j| run_up_angle(t(j))).collect();
    let referred = OrderOptions {
        speed_power: 2.0,
        ..OrderOptions::new(10.0)
    };
    let r = resample_to_angle(&x, &angle, fs, &referred).unwrap();
    let worst = worst_against(&r, |phi| (3.0 * phi).sin());
    assert!(
        worst < 1e-4,
        "referred to the top speed: off by {worst:.2e}"
    );
    let peaks = find_peaks(
        &order_spectrum(&r, Window::Hann).unwrap(),
        &PeakOptions::default(),
    );
    assert_eq!(peaks.len(), 1, "{peaks:?}");
    assert!((peaks[0].frequency - 3.0).abs() < 1e-3, "{peaks:?}");
    assert!((peaks[0].amplitude - 1.0).abs() < 1e-3, "{peaks:?}");
    // As recorded: the envelope stays, sample for sample (φ = 2π (10t + 2t²), so f² = 100 + 8φ/2π).
    let plain = resample_to_angle(&x, &angle, fs, &OrderOptions::new(10.0)).unwrap();
    let worst = worst_against(&plain, |phi| {
        (100.0 + 8.0 * phi / (2.0 * PI)) / 2500.0 * (3.0 * phi).sin()
    });
    assert!(worst < 1e-4, "as recorded: off by {worst:.2e}");
    // Power 1 on a velocity-like record (amplitude ∝ f) gives the pure order too.
    let v: Vec<f64> = (0..samples)
        .map(|j| speed(t(j)) / 50.0 * (3.0 * run_up_angle(t(j))).sin())
        .collect();
    let r = resample_to_angle(
        &v,
        &angle,
        fs,
        &OrderOptions {
            speed_power: 1.0,
            ..OrderOptions::new(10.0)
        },
    )
    .unwrap();
    let worst = worst_against(&r, |phi| (3.0 * phi).sin());
    assert!(worst < 1e-4, "power 1: off by {worst:.2e}");
}

/// A reciprocating shaft: `A = 20` revolutions forward and back every 4 s, smoothly
/// (`θ = 2π A (1 − cos(2π t / 4)) / 2`, top speed 15.7 rev/s), at 4096 Hz for 12 s.
fn reciprocating() -> (Vec<f64>, f64) {
    let fs = 4096.0;
    let angle = (0..12 * 4096)
        .map(|j| {
            let t = j as f64 / fs;
            2.0 * PI * 20.0 * (1.0 - (2.0 * PI * t / 4.0).cos()) / 2.0
        })
        .collect();
    (angle, fs)
}

#[test]
fn one_direction_of_a_reciprocating_motion_resamples_to_its_orders() {
    // sin(4θ) of the shaft's own angle. Each stroke is 20 revolutions, a whole number of the
    // line's periods, so the joined strokes of either direction hold the pure order 4: forward
    // the travel u is θ (mod 20 revolutions), in reverse it is −θ, so the line reads sin(4u)
    // and −sin(4u).
    let (angle, fs) = reciprocating();
    let x: Vec<f64> = angle.iter().map(|a| (4.0 * a).sin()).collect();
    let forward = OrderOptions {
        direction: Direction::Forward,
        ..OrderOptions::new(10.0)
    };
    let f = resample_to_angle(&x, &angle, fs, &forward).unwrap();
    assert!(!f.reversed);
    assert!((f.revolutions() - 60.0).abs() < 0.5, "{}", f.revolutions());
    let worst = worst_against(&f, |u| (4.0 * u).sin());
    assert!(worst < 1e-4, "forward: off by {worst:.2e}");
    let reverse = OrderOptions {
        direction: Direction::Reverse,
        ..forward
    };
    let r = resample_to_angle(&x, &angle, fs, &reverse).unwrap();
    assert!(r.reversed);
    assert!((r.revolutions() - 60.0).abs() < 0.5, "{}", r.revolutions());
    let worst = worst_against(&r, |u| -(4.0 * u).sin());
    assert!(worst < 1e-4, "reverse: off by {worst:.2e}");
    // Its order spectrum: the one line, at its amplitude.
    let peaks = find_peaks(
        &order_spectrum(&f, Window::Hann).unwrap(),
        &PeakOptions::default(),
    );
    assert_eq!(peaks.len(), 1, "{peaks:?}");
    assert!((peaks[0].frequency - 4.0).abs() < 1e-3, "{peaks:?}");
    assert!((peaks[0].amplitude - 1.0).abs() < 1e-3, "{peaks:?}");
    // The whole record is refused, with the way out named.
    let e = resample_to_angle(&x, &angle, fs, &OrderOptions::new(10.0)).unwrap_err();
    assert!(matches!(e, SignalError::AngleNotMonotone { .. }), "{e}");
    // A stroke of 20.1 revolutions is not a whole number of periods: the joins spread the line
    // onto a comb 1/20.1 orders apart, and the strongest tooth stays within half of that.
    let long: Vec<f64> = angle.iter().map(|a| a * 20.1 / 20.0).collect();
    let x: Vec<f64> = long.iter().map(|a| (4.0 * a).sin()).collect();
    let f = resample_to_angle(&x, &long, fs, &forward).unwrap();
    let spectrum = order_spectrum(&f, Window::Hann).unwrap();
    let peaks = find_peaks(&spectrum, &PeakOptions::default());
    assert!(peaks.len() > 1, "{peaks:?}");
    let strongest = peaks
        .iter()
        .max_by(|a, b| a.amplitude.total_cmp(&b.amplitude))
        .unwrap();
    assert!(
        (strongest.frequency - 4.0).abs() < 0.5 / 20.1,
        "{strongest:?}"
    );
}

#[test]
fn bad_directions_and_speed_powers_are_errors_naming_the_valid_range() {
    let (angle, fs) = reciprocating();
    let x = vec![0.0; angle.len()];
    let message = |angle: &[f64], options: OrderOptions| {
        resample_to_angle(&x, angle, fs, &options)
            .unwrap_err()
            .to_string()
    };
    let falling: Vec<f64> = (0..angle.len()).map(|j| -0.01 * j as f64).collect();
    assert_eq!(
        message(
            &falling,
            OrderOptions {
                direction: Direction::Forward,
                ..OrderOptions::new(10.0)
            }
        ),
        "angle = no travel: the shaft never turns forward (increasing angle) during the record"
    );
    for p in [-1.0, 4.5, f64::NAN, f64::INFINITY] {
        assert!(
            message(
                &angle,
                OrderOptions {
                    speed_power: p,
                    direction: Direction::Forward,
                    ..OrderOptions::new(10.0)
                }
            )
            .starts_with(&format!(
                "speed_power = {}: must be a number from 0 to 4",
                hdvib::error::brief(p)
            )),
            "{p}"
        );
    }
    for gate in [0.0, 1.0, -0.1, f64::NAN] {
        assert_eq!(
            message(
                &angle,
                OrderOptions {
                    speed_power: 2.0,
                    min_speed_fraction: gate,
                    direction: Direction::Forward,
                    ..OrderOptions::new(10.0)
                }
            ),
            format!(
                "min_speed_fraction = {}: must be a fraction of the top speed between 0 and 1 \
                 (exclusive)",
                hdvib::error::brief(gate)
            )
        );
    }
}

#[test]
fn the_families_in_orders_are_the_lines_in_hz_over_fn() {
    use hdvib::analysis::order_lines;
    use hdvib::features::{feature_lines, Family, FeatureOptions};
    use hdvib::kinematics::{FixedPart, Kinematics};
    let options = FeatureOptions {
        max_order: 10,
        sidebands: 6,
        mesh_harmonics: 2,
    };
    for fixed in [FixedPart::Flexspline, FixedPart::CircularSpline] {
        for fn_hz in [50.0, 10.0 / 3.0, 123.456] {
            let hz = feature_lines(&Kinematics::new(200, 202, fixed, fn_hz), options);
            let orders = order_lines((200, 202), fixed, options);
            assert_eq!(hz.lines.len(), orders.lines.len());
            for (h, o) in hz.lines.iter().zip(&orders.lines) {
                assert_eq!((h.family, h.n, h.k), (o.family, o.n, o.k));
                assert!(
                    (o.hz * fn_hz - h.hz).abs() <= 1e-12 * h.hz,
                    "{fixed:?} {h:?}: order {} × fn {fn_hz}",
                    o.hz
                );
            }
        }
    }
    // The formulas: flexspline fixed, i = nc / (nc − nf) = 101, output with the input.
    let i = 101.0;
    let orders = order_lines((200, 202), FixedPart::Flexspline, options);
    for n in (2..=10).step_by(2) {
        let nn = n as f64;
        for k in -6..=6 {
            let sideband = k as f64 / i;
            for (family, carrier) in [
                (Family::CarrierInput, nn),
                (Family::CarrierMinus, nn - (nn - 1.0) / i),
                (Family::CarrierPlus, nn - (nn + 1.0) / i),
            ] {
                let line = orders.find(family, n, k).unwrap();
                assert!((line.hz - (carrier + sideband)).abs() < 1e-13, "{line:?}");
            }
        }
    }
    // Circular spline fixed: i = nf / (nc − nf) = 100, output against the input.
    let orders = order_lines((200, 202), FixedPart::CircularSpline, options);
    let line = orders.find(Family::CarrierMinus, 4, 0).unwrap();
    assert!((line.hz - (4.0 + 3.0 / 100.0)).abs() < 1e-13);
}

#[test]
fn an_order_analysis_of_a_run_up_matches_the_carriers() {
    use hdvib::analysis::{analyze_orders, OrderAnalysisOptions, OrderError};
    // The C0, C-, C+ carriers n = 2, 4, 6 of the 200/202 drive (i = 101) over a 600 → 3000 rpm
    // run-up in 20 s (600 revolutions: the lines 1/101 order apart are 6 bins apart), amplitude
    // 1/n, plus 1e-3 noise (fixed seed).
    let i = 101.0;
    let fs = 4096.0;
    let mut carriers = Vec::new();
    for n in [2.0, 4.0, 6.0] {
        carriers.push((n, 1.0 / n));
        carriers.push((n - (n - 1.0) / i, 0.8 / n));
        carriers.push((n - (n + 1.0) / i, 0.3 / n));
    }
    let mut noise = Lcg(11);
    let angle: Vec<f64> = (0..(20 * 4096))
        .map(|j| {
            let t = j as f64 / fs;
            2.0 * PI * (10.0 * t + t * t)
        })
        .collect();
    let x: Vec<f64> = angle
        .iter()
        .map(|phi| {
            carriers
                .iter()
                .enumerate()
                .map(|(m, (o, a))| a * (o * phi + m as f64).sin())
                .sum::<f64>()
                + 1e-3 * noise.next()
        })
        .collect();
    let options = OrderAnalysisOptions {
        order: hdvib::signal::OrderOptions::new(8.0),
        ..OrderAnalysisOptions::new((200, 202))
    };
    let a = analyze_orders(&x, &angle, fs, &options).unwrap();
    assert_eq!(a.report.ratio, 101.0);
    assert!((a.report.min_rpm - 600.0).abs() < 1.0 && (a.report.max_rpm - 3000.0).abs() < 1.0);
    let mut worst = 0.0f64;
    for (family, n) in ["C0", "C-", "C+"]
        .iter()
        .flat_map(|f| [2, 4, 6].map(|n| (*f, n)))
    {
        let m = a
            .report
            .matched
            .iter()
            .find(|m| m.family.name() == family && m.n == n && m.k == 0)
            .unwrap_or_else(|| panic!("{family} n = {n} not matched: {:?}", a.report));
        worst = worst.max((m.measured_order - m.predicted_order).abs());
        assert!((m.measured_order - m.predicted_order).abs() < 0.01, "{m:?}");
    }
    assert!(a.report.unmatched.is_empty(), "{:?}", a.report.unmatched);
    println!("run-up carriers: worst order error {worst:.2e}");
    // Two seconds (24 revolutions) cannot resolve lines 1/101 order apart.
    let e = analyze_orders(&x[..8192], &angle[..8192], fs, &options).unwrap_err();
    assert!(matches!(e, OrderError::TooFewRevolutions { .. }), "{e:?}");
    assert!(
        e.to_string()
            .ends_with("it must turn at least 202 revolutions"),
        "{e}"
    );
    let e = analyze_orders(&x, &angle, fs, &OrderAnalysisOptions::new((202, 200))).unwrap_err();
    assert_eq!(
        e.to_string(),
        "teeth = 202,200: must be NF,NC with 0 < NF < NC <= 10000, e.g. 200,202"
    );
}
