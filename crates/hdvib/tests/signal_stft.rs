//! `hdvib::signal::stft` against `scipy.signal.stft` (fixture from
//! `tests/fixtures/make_stft_fixture.py`), the amplitude calibration, and the input checks.

mod common;

use common::{fixture, floats};
use std::f64::consts::PI;

use hdvib::signal::{
    amplitude_spectrum, stft, stft_segments, Detrend, SignalError, StftOptions, StftPadding,
    Window, STFT_MAX_VALUES,
};

#[test]
fn matches_scipy_stft_values_times_and_peak() {
    let fixture = fixture("stft_scipy.json");
    let fs = fixture["sample_rate"].as_f64().unwrap();
    let x = floats(&fixture["signal"]);
    assert_eq!(x.len(), 256);
    let cases = fixture["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 2);
    let mut worst = 0.0f64;
    for case in cases {
        let options = StftOptions {
            overlap: case["noverlap"].as_u64().unwrap() as usize,
            window: case["window"].as_str().unwrap().parse().unwrap(),
            ..StftOptions::scipy(case["nperseg"].as_u64().unwrap() as usize)
        };
        let z = stft(&x, fs, &options).unwrap();
        let expected = case["stft"].as_array().unwrap();
        assert_eq!(z.segments, expected.len(), "{options:?}");
        assert_eq!(z.segments, stft_segments(x.len(), &options));
        assert_eq!(z.times(), floats(&case["times"]), "{options:?}");
        // The largest scipy value, for a relative measure that a near-zero bin cannot inflate.
        let scale = expected
            .iter()
            .flat_map(|row| row.as_array().unwrap())
            .map(|v| floats(v).iter().map(|c| c * c).sum::<f64>().sqrt())
            .fold(0.0, f64::max);
        for (s, row) in expected.iter().enumerate() {
            let row = row.as_array().unwrap();
            assert_eq!(row.len(), z.bins);
            for (k, v) in row.iter().enumerate() {
                let v = floats(v);
                let ours = z.value(s, k);
                let diff = ((ours.re - v[0]).powi(2) + (ours.im - v[1]).powi(2)).sqrt();
                worst = worst.max(diff / scale);
                assert!(
                    diff <= 1e-12 * scale,
                    "{options:?} segment {s} bin {k}: {ours} vs scipy {v:?}"
                );
            }
            // The peak of each segment is in the same bin as scipy's, with the same amplitude.
            let scipy_peak = row
                .iter()
                .map(|v| floats(v).iter().map(|c| c * c).sum::<f64>().sqrt())
                .enumerate()
                .skip(1)
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap();
            let ours_peak = (1..z.bins)
                .max_by(|&a, &b| z.amplitude(s, a).total_cmp(&z.amplitude(s, b)))
                .unwrap();
            assert_eq!(ours_peak, scipy_peak.0, "{options:?} segment {s}");
            let scipy_amplitude = 2.0 * scipy_peak.1;
            assert!((z.amplitude(s, ours_peak) - scipy_amplitude).abs() <= 1e-12 * scipy_amplitude);
        }
    }
    println!("stft vs scipy: worst difference {worst:.2e} of the largest value");
}

#[test]
fn a_sinusoid_on_a_bin_reads_its_amplitude_in_every_segment() {
    // 0.7 at bin 12 of 128-sample segments, 0.2 at DC: every window, inside segments.
    let fs = 2048.0;
    let f = 12.0 * fs / 128.0;
    let x: Vec<f64> = (0..2000)
        .map(|k| 0.2 + 0.7 * (2.0 * PI * f * k as f64 / fs + 1.1).cos())
        .collect();
    for window in Window::ALL {
        let options = StftOptions {
            overlap: 96,
            window,
            ..StftOptions::new(128)
        };
        let z = stft(&x, fs, &options).unwrap();
        assert_eq!(z.segments, (2000 - 128) / 32 + 1);
        assert_eq!(z.time(0), 64.0 / fs);
        assert_eq!(z.frequency(12), f);
        for s in 0..z.segments {
            assert!(
                (z.amplitude(s, 12) - 0.7).abs() < 1e-12,
                "{window} segment {s}"
            );
            // each segment reads as amplitude_spectrum reads it
            let start = s * 32;
            let a = amplitude_spectrum(&x[start..start + 128], fs, window, Detrend::None).unwrap();
            for k in 0..z.bins {
                assert!(
                    (a.amplitude[k] - z.amplitude(s, k)).abs() < 1e-13,
                    "{window} {s} {k}"
                );
            }
        }
        let amplitudes = z.amplitudes();
        assert_eq!(amplitudes.len(), z.segments * z.bins);
        assert_eq!(amplitudes[z.bins + 12], z.amplitude(1, 12));
    }
}

#[test]
fn a_chirp_peak_follows_its_frequency() {
    // f(t) = 100 + 400 t Hz over 1 s: each segment's peak is the bin of its centre frequency.
    let fs = 4096.0;
    let x: Vec<f64> = (0..4096)
        .map(|k| {
            let t = k as f64 / fs;
            (2.0 * PI * (100.0 * t + 200.0 * t * t)).sin()
        })
        .collect();
    let z = stft(&x, fs, &StftOptions::new(256)).unwrap();
    for s in 0..z.segments {
        let expected = 100.0 + 400.0 * z.time(s);
        let peak = (0..z.bins)
            .max_by(|&a, &b| z.amplitude(s, a).total_cmp(&z.amplitude(s, b)))
            .unwrap();
        assert!(
            (z.frequency(peak) - expected).abs() <= z.frequency_step / 2.0 + 1e-9,
            "segment {s}: peak at {} Hz, expected {expected} Hz",
            z.frequency(peak)
        );
    }
}

#[test]
fn bad_input_is_an_error_with_the_valid_range() {
    let x = vec![0.0; 100];
    let err = |options: StftOptions| stft(&x, 100.0, &options).unwrap_err();
    assert_eq!(
        err(StftOptions::new(0)),
        SignalError::Parameter {
            name: "segment_length",
            value: "0".into(),
            expected: "a segment needs at least 1 sample".into()
        }
    );
    assert_eq!(
        err(StftOptions {
            overlap: 10,
            ..StftOptions::new(10)
        })
        .to_string(),
        "overlap = 10: the overlap must be below the segment length (10 samples)"
    );
    assert_eq!(
        err(StftOptions::new(101)),
        SignalError::SegmentTooLong {
            segment: 101,
            record: 100
        }
    );
    assert_eq!(
        stft(&[], 100.0, &StftOptions::new(1)).unwrap_err(),
        SignalError::Empty
    );
    assert!(matches!(
        stft(&[1.0, f64::NAN], 100.0, &StftOptions::new(1)).unwrap_err(),
        SignalError::NonFinite { index: 1, .. }
    ));
    assert!(matches!(
        stft(&x, 0.0, &StftOptions::new(10)).unwrap_err(),
        SignalError::SampleRate(_)
    ));
}

#[test]
fn the_size_is_checked_before_allocating() {
    // 2^21 samples in segments of 16 with a hop of 1: 2^21 - 15 segments × 9 bins > 2^25.
    let x = vec![0.0; 1 << 22];
    let options = StftOptions {
        overlap: 15,
        ..StftOptions::new(16)
    };
    let segments = stft_segments(x.len(), &options);
    assert!((segments * 9) > STFT_MAX_VALUES);
    let e = stft(&x, 1.0, &options).unwrap_err();
    assert!(matches!(e, SignalError::TooLarge { .. }), "{e:?}");
    assert_eq!(
        e.to_string(),
        format!(
            "the STFT (segments × bins) would hold {} values, more than the limit of 33554432: use \
             a longer hop (less overlap) or shorter segments",
            segments * 9
        )
    );
    // Scipy padding counts the padded record: 100 samples, 10 per segment, hop 3.
    let scipy = StftOptions {
        overlap: 7,
        ..StftOptions::scipy(10)
    };
    assert_eq!(stft_segments(100, &scipy), 35);
    assert_eq!(stft(&x[..100], 1.0, &scipy).unwrap().segments, 35);
    assert_eq!(StftOptions::default().padding, StftPadding::Inside);
}
