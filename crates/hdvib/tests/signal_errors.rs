//! Bad input to `hdvib::signal`: every `SignalError` variant is returned (never a panic), with a
//! one-line message; arbitrary input never panics.

use hdvib::signal::{
    amplitude_spectrum, check_resolution, find_peaks, required_samples, welch, welch_amplitude,
    zoom_spectrum, Detrend, PeakOptions, SignalError, WelchOptions, Window,
};
use proptest::prelude::*;

fn one_line(e: &SignalError) -> String {
    let s = e.to_string();
    assert!(!s.contains('\n') && !s.is_empty(), "{s:?}");
    s
}

#[test]
fn empty_signal() {
    let hann = Window::Hann;
    let e = amplitude_spectrum(&[], 100.0, hann, Detrend::Mean).unwrap_err();
    assert_eq!(e, SignalError::Empty);
    assert_eq!(one_line(&e), "empty signal: at least one sample is needed");
    assert_eq!(
        welch(&[], 100.0, &WelchOptions::new(4)).unwrap_err(),
        SignalError::Empty
    );
    assert_eq!(
        zoom_spectrum(&[], 100.0, 1.0, 2.0, 3, hann, Detrend::None).unwrap_err(),
        SignalError::Empty
    );
}

#[test]
fn non_finite_sample_names_its_index() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let x = [0.0, 1.0, 2.0, bad, 4.0, bad];
        let e = amplitude_spectrum(&x, 10.0, Window::Hann, Detrend::None).unwrap_err();
        assert!(
            matches!(e, SignalError::NonFinite { index: 3, .. }),
            "{e:?}"
        );
        let e = welch(&x, 10.0, &WelchOptions::new(4)).unwrap_err();
        assert!(
            matches!(e, SignalError::NonFinite { index: 3, .. }),
            "{e:?}"
        );
        let e = zoom_spectrum(&x, 10.0, 0.0, 5.0, 3, Window::Hann, Detrend::None).unwrap_err();
        assert!(
            matches!(e, SignalError::NonFinite { index: 3, .. }),
            "{e:?}"
        );
    }
    let e = amplitude_spectrum(&[1.0, f64::NAN], 10.0, Window::Hann, Detrend::None).unwrap_err();
    assert_eq!(
        one_line(&e),
        "sample 1 is not finite (NaN): every sample must be a finite number"
    );
}

#[test]
fn non_positive_sample_rate() {
    let x = [1.0; 16];
    for fs in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = amplitude_spectrum(&x, fs, Window::Hann, Detrend::None).unwrap_err();
        assert!(matches!(e, SignalError::SampleRate(_)), "{e:?}");
        assert!(matches!(
            welch(&x, fs, &WelchOptions::new(8)).unwrap_err(),
            SignalError::SampleRate(_)
        ));
        assert!(matches!(
            zoom_spectrum(&x, fs, 0.0, 1.0, 3, Window::Hann, Detrend::None).unwrap_err(),
            SignalError::SampleRate(_)
        ));
        assert!(matches!(
            required_samples(Window::Hann, fs, 1.0).unwrap_err(),
            SignalError::SampleRate(_)
        ));
    }
    assert_eq!(
        one_line(&SignalError::SampleRate(-1.0)),
        "sample rate -1 Hz is not valid: it must be a finite number > 0"
    );
}

#[test]
fn band_outside_zero_to_nyquist() {
    let x = [1.0, 2.0, 0.5, -1.0];
    for (low, high) in [
        (-1.0, 10.0),
        (0.0, 50.1),
        (10.0, 10.0),
        (20.0, 10.0),
        (f64::NAN, 10.0),
        (0.0, f64::INFINITY),
    ] {
        let e = zoom_spectrum(&x, 100.0, low, high, 10, Window::Hann, Detrend::None).unwrap_err();
        assert!(
            matches!(e, SignalError::Band { nyquist, .. } if nyquist == 50.0),
            "[{low}, {high}]: {e:?}"
        );
    }
    // The edges themselves are fine.
    assert!(zoom_spectrum(&x, 100.0, 0.0, 50.0, 10, Window::Hann, Detrend::None).is_ok());
    let e = zoom_spectrum(&x, 100.0, 0.0, 60.0, 10, Window::Hann, Detrend::None).unwrap_err();
    assert_eq!(
        one_line(&e),
        "band [0, 60] Hz is not valid: it must satisfy 0 <= low < high <= 50 Hz (half the sample \
         rate)"
    );
}

#[test]
fn segment_longer_than_record() {
    let x = [0.5; 100];
    let e = welch(&x, 10.0, &WelchOptions::new(101)).unwrap_err();
    assert_eq!(
        e,
        SignalError::SegmentTooLong {
            segment: 101,
            record: 100
        }
    );
    assert_eq!(
        one_line(&e),
        "segment of 101 samples is longer than the record of 100 samples"
    );
    assert!(welch_amplitude(&x, 10.0, &WelchOptions::new(100)).is_ok());
}

#[test]
fn record_too_short_to_resolve() {
    // Flat top (5 bins half-width) at 1 kHz, lines 2 Hz apart: 2500 samples (2.5 s).
    let e = check_resolution(1000, 1000.0, Window::FlatTop, 2.0).unwrap_err();
    assert_eq!(
        e,
        SignalError::TooShort {
            samples: 1000,
            duration: 1.0,
            spacing: 2.0,
            required: 2500.0,
            required_duration: 2.5
        }
    );
    assert_eq!(
        one_line(&e),
        "record of 1000 samples (1 s) cannot resolve lines 2 Hz apart: it must be at least 2500 \
         samples (2.5 s) long"
    );
    assert!(check_resolution(2500, 1000.0, Window::FlatTop, 2.0).is_ok());
    assert!(check_resolution(1000, 1000.0, Window::Rectangular, 1.0).is_ok());
}

#[test]
fn unknown_window_and_other_parameters() {
    let e = "Hann".parse::<Window>().unwrap_err();
    assert!(matches!(e, SignalError::UnknownWindow { .. }));
    assert!(one_line(&e).ends_with("rectangular, hann, hamming, blackman-harris, flat-top"));

    let x = [0.0; 64];
    let overlap = WelchOptions {
        overlap: 16,
        ..WelchOptions::new(16)
    };
    let e = welch(&x, 1.0, &overlap).unwrap_err();
    assert!(matches!(
        e,
        SignalError::Parameter {
            name: "overlap",
            ..
        }
    ));
    assert_eq!(
        one_line(&e),
        "overlap = 16: the overlap must be below the segment length (16 samples)"
    );
    let e = welch(&x, 1.0, &WelchOptions::new(0)).unwrap_err();
    assert!(matches!(
        e,
        SignalError::Parameter {
            name: "segment_length",
            ..
        }
    ));
    let e = zoom_spectrum(&x, 1.0, 0.0, 0.5, 1, Window::Hann, Detrend::None).unwrap_err();
    assert!(matches!(e, SignalError::Parameter { name: "points", .. }));
    for spacing in [0.0, -1.0, f64::NAN] {
        let e = required_samples(Window::Hann, 1.0, spacing).unwrap_err();
        assert!(matches!(
            e,
            SignalError::Parameter {
                name: "spacing",
                ..
            }
        ));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Any finite record and any parameters give a result or an error, never a panic, and results
    /// have the promised lengths and are finite.
    #[test]
    fn arbitrary_input_never_panics(
        x in proptest::collection::vec(-1e6f64..1e6, 0..300),
        segment in 0usize..400,
        overlap in 0usize..400,
        window in 0usize..5,
        low in -10.0f64..600.0,
        width in -10.0f64..600.0,
        points in 0usize..50,
    ) {
        let fs = 1000.0;
        let window = Window::ALL[window];
        if let Ok(s) = amplitude_spectrum(&x, fs, window, Detrend::Linear) {
            prop_assert_eq!(s.len(), x.len() / 2 + 1);
            prop_assert!(s.amplitude.iter().all(|v| v.is_finite()));
            let _ = find_peaks(&s, &PeakOptions::default());
        }
        let options = WelchOptions { segment_length: segment, overlap, window, detrend: Detrend::Mean };
        if let Ok(p) = welch(&x, fs, &options) {
            prop_assert_eq!(p.len(), segment / 2 + 1);
            prop_assert!(p.density.iter().all(|v| v.is_finite() && *v >= 0.0));
            let _ = find_peaks(&p.amplitude(), &PeakOptions::default());
        }
        if let Ok(z) = zoom_spectrum(&x, fs, low, low + width, points, window, Detrend::Mean) {
            prop_assert_eq!(z.len(), points);
            prop_assert!(z.amplitude.iter().all(|v| v.is_finite()));
            let _ = find_peaks(&z, &PeakOptions::default());
        }
    }
}
