//! `hdvib::signal::welch` against `scipy.signal.welch` (fixtures from
//! `tests/fixtures/gen_signal_fixtures.py`), and the amplitude form's calibration.

mod common;

use common::{fixture, floats};
use std::f64::consts::PI;

use hdvib::signal::{welch, welch_amplitude, Detrend, WelchOptions, Window};

#[test]
fn matches_scipy_welch_density() {
    let fixture = fixture("welch_scipy.json");
    let fs = fixture["sample_rate"].as_f64().unwrap();
    let x = floats(&fixture["signal"]);
    assert_eq!(x.len(), 4096);
    let cases = fixture["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 6);
    let mut worst = 0.0f64;
    for case in cases {
        let options = WelchOptions {
            segment_length: case["nperseg"].as_u64().unwrap() as usize,
            overlap: case["noverlap"].as_u64().unwrap() as usize,
            window: case["window"].as_str().unwrap().parse().unwrap(),
            detrend: match case["detrend"].as_str().unwrap() {
                "constant" => Detrend::Mean,
                "linear" => Detrend::Linear,
                "none" => Detrend::None,
                other => panic!("detrend {other}"),
            },
        };
        let expected = floats(&case["psd"]);
        let psd = welch(&x, fs, &options).unwrap();
        let step = options.segment_length - options.overlap;
        assert_eq!(psd.segments, (x.len() - options.segment_length) / step + 1);
        assert_eq!(psd.len(), expected.len(), "{options:?}");
        assert_eq!(psd.frequency_step, fs / options.segment_length as f64);
        for (k, (p, e)) in psd.density.iter().zip(&expected).enumerate() {
            let rel = (p - e).abs() / e.abs();
            worst = worst.max(rel);
            assert!(rel <= 1e-10, "{options:?} bin {k}: {p} vs scipy {e}");
        }
    }
    println!("welch vs scipy: worst relative difference {worst:.2e}");
}

#[test]
fn rectangular_single_segment_is_parseval() {
    let x: Vec<f64> = (0..1000).map(|k| ((k * 37 % 101) as f64).sin()).collect();
    let options = WelchOptions {
        segment_length: 1000,
        overlap: 0,
        window: Window::Rectangular,
        detrend: Detrend::None,
    };
    let psd = welch(&x, 2000.0, &options).unwrap();
    let mean_square = x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64;
    assert!((psd.mean_square() - mean_square).abs() < 1e-12 * mean_square);
}

#[test]
fn amplitude_form_reads_sinusoid_amplitude() {
    // 0.4 at bin 64 of 1024-sample segments, plus 0.1 at the Nyquist frequency: every window.
    let fs = 8192.0;
    let f = 64.0 * fs / 1024.0;
    let x: Vec<f64> = (0..16384)
        .map(|k| {
            0.4 * (2.0 * PI * f * k as f64 / fs + 0.7).sin()
                + 0.1 * if k % 2 == 0 { 1.0 } else { -1.0 }
        })
        .collect();
    for window in Window::ALL {
        let options = WelchOptions {
            window,
            ..WelchOptions::new(1024)
        };
        let a = welch_amplitude(&x, fs, &options).unwrap();
        assert_eq!(a.record_length, 1024);
        assert!(
            (a.amplitude[64] - 0.4).abs() < 1e-12,
            "{window}: {}",
            a.amplitude[64]
        );
        assert!(
            (a.amplitude[512] - 0.1).abs() < 1e-12,
            "{window}: {}",
            a.amplitude[512]
        );
        // The same as the RMS average of the segments' amplitude spectra.
        let step = 512;
        let segments = (x.len() - 1024) / step + 1;
        let mut mean_square = vec![0.0; 513];
        for s in 0..segments {
            let spec = hdvib::signal::amplitude_spectrum(
                &x[s * step..s * step + 1024],
                fs,
                window,
                Detrend::Mean,
            )
            .unwrap();
            for (m, v) in mean_square.iter_mut().zip(&spec.amplitude) {
                *m += v * v / segments as f64;
            }
        }
        for (k, (m, v)) in mean_square.iter().zip(&a.amplitude).enumerate() {
            assert!((m.sqrt() - v).abs() <= 1e-12 * 0.4, "{window} bin {k}");
        }
    }
}

#[test]
fn defaults_are_scipys() {
    let o = WelchOptions::default();
    assert_eq!(o.segment_length, 256);
    assert_eq!(o.overlap, 128);
    assert_eq!(o.window, Window::Hann);
    assert_eq!(o.detrend, Detrend::Mean);
}
