//! Spectral analysis of sampled signals (pure: no I/O).
//!
//! Every function takes a record as `&[f64]` with its sample rate in Hz and returns values in the
//! signal's own unit (amplitudes) or its square per Hz (densities); bad input is a
//! [`SignalError`], never a panic.
//!
//! - [`Window`] (`window.rs`): rectangular, Hann, Hamming, 4-term Blackman-Harris and flat top,
//!   periodic (DFT-even) like scipy's `get_window`; coherent gain, ENBW, exact window spectrum;
//! - [`Detrend`] (`detrend.rs`): nothing, mean or least-squares line removed before windowing;
//! - [`amplitude_spectrum`], [`Spectrum`] (`spectrum.rs`): one-sided amplitude spectrum where a
//!   sinusoid of amplitude `A` on a bin reads `A`; [`to_db`]; [`required_samples`] and
//!   [`check_resolution`] (record length needed to resolve two lines);
//! - [`welch`], [`Psd`] (`welch.rs`): Welch-averaged PSD as `scipy.signal.welch` computes it, and
//!   its amplitude form [`welch_amplitude`];
//! - [`stft`], [`Stft`] (`stft.rs`): the short-time Fourier transform, as `scipy.signal.stft`
//!   scales it and as calibrated amplitudes;
//! - [`resample_to_angle`], [`order_spectrum`] (`order.rs`): computed order tracking, the record
//!   resampled to uniform shaft angle by an angle-domain windowed sinc, and its amplitude
//!   spectrum against orders;
//! - [`angle_from_tacho`], [`angle_from_pulse_times`], [`angle_from_speed`] (`tacho.rs`): the shaft
//!   angle at every sample from a tacho pulse train or a speed;
//! - [`zoom_spectrum`] (`zoom.rs`): the spectrum on a fine grid over a band (chirp-z transform);
//! - [`find_peaks`] (`peaks.rs`): peaks above a median noise floor, with frequency and amplitude
//!   refined by the window's exact spectrum;
//! - [`SignalError`] (`error.rs`).
//!
//! ```
//! use hdvib::signal::{amplitude_spectrum, find_peaks, Detrend, PeakOptions, Window};
//! let fs = 51200.0;
//! // 0.3 V at 1003.7 Hz, between the 6.25 Hz bins of 8192 samples
//! let x: Vec<f64> = (0..8192)
//!     .map(|k| 0.3 * (2.0 * std::f64::consts::PI * 1003.7 * k as f64 / fs).sin())
//!     .collect();
//! let spectrum = amplitude_spectrum(&x, fs, Window::Hann, Detrend::Mean).unwrap();
//! let peaks = find_peaks(&spectrum, &PeakOptions::default());
//! assert_eq!(peaks.len(), 1);
//! assert!((peaks[0].frequency - 1003.7).abs() < 1e-3);
//! assert!((peaks[0].amplitude - 0.3).abs() < 1e-4);
//! ```

mod detrend;
mod error;
mod fft;
mod order;
mod peaks;
mod spectrum;
mod stft;
mod tacho;
mod welch;
mod window;
mod zoom;

pub use detrend::Detrend;
pub use error::SignalError;
pub use order::{order_spectrum, resample_to_angle, AngleSignal, OrderOptions, MAX_ANGLE_SAMPLES};
pub use peaks::{find_peaks, noise_floor, refine_peak, NoiseFloor, Peak, PeakOptions, Refinement};
pub use spectrum::{amplitude_spectrum, check_resolution, required_samples, to_db, Spectrum};
pub use stft::{stft, stft_segments, Stft, StftOptions, StftPadding, STFT_MAX_VALUES};
pub use tacho::{angle_from_pulse_times, angle_from_speed, angle_from_tacho, tacho_edges};
pub use welch::{welch, welch_amplitude, Psd, WelchOptions};
pub use window::Window;
pub use zoom::zoom_spectrum;
