//! The short-time Fourier transform: the spectrum of a record segment by segment, for a
//! spectrogram (amplitude against time and frequency).

use realfft::num_complex::Complex64;

use super::error::{check_segments, check_signal};
use super::fft::RealForward;
use super::spectrum::one_sided_factor;
use super::{Detrend, SignalError, Window};

/// The most values (segments × bins) an [`Stft`] may hold: 2^25 = 33 554 432 complex values,
/// 512 MiB. A 20 s record at 51.2 kHz cut into 4096-sample segments at 75 % overlap holds about
/// 2 million.
pub const STFT_MAX_VALUES: usize = 1 << 25;

/// Where the segments of an [`Stft`] lie.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum StftPadding {
    /// Only whole segments inside the record, the first at sample 0 (as [`crate::signal::welch`]
    /// cuts them); samples after the last whole segment are not used. Every segment is a
    /// calibrated spectrum of real samples. Segment `s` is centred at
    /// `(s · hop + segment_length / 2) / sample_rate` s.
    #[default]
    Inside,
    /// As `scipy.signal.stft` by default (`boundary='zeros'`, `padded=True`): `segment_length / 2`
    /// (rounded down) zeros before and after the record, then zeros at the end up to a whole
    /// number of hops. Segment `s` is at `s · hop / sample_rate` s, scipy's time (its centre for
    /// an even segment, half a sample before it for an odd one); the end segments hold zeros and
    /// read less.
    Scipy,
}

/// How [`stft`] cuts and prepares its segments.
///
/// [`StftOptions::new`] and `Default` take the defaults of `scipy.signal.stft` but for the
/// padding: Hann window, half-segment overlap, no detrending; a segment of 256 samples by
/// default, as in scipy. [`StftOptions::scipy`] also pads like scipy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StftOptions {
    /// Samples per segment (scipy `nperseg`), ≥ 1 and at most the record length. Bins are
    /// `sample_rate / segment_length` Hz apart. Default 256.
    pub segment_length: usize,
    /// Samples shared by consecutive segments (scipy `noverlap`), below `segment_length`; the hop
    /// between segment starts is `segment_length - overlap`. Default `segment_length / 2`.
    pub overlap: usize,
    /// Window applied to each segment (periodic form). Default [`Window::Hann`].
    pub window: Window,
    /// Trend removed from each segment before windowing. Default [`Detrend::None`] (scipy's
    /// `detrend=False`).
    pub detrend: Detrend,
    /// Where the segments lie. Default [`StftPadding::Inside`].
    pub padding: StftPadding,
}

impl StftOptions {
    /// Segments of `segment_length` samples, half overlapping, Hann window, no detrending, whole
    /// segments inside the record.
    pub fn new(segment_length: usize) -> Self {
        StftOptions {
            segment_length,
            overlap: segment_length / 2,
            window: Window::Hann,
            detrend: Detrend::None,
            padding: StftPadding::Inside,
        }
    }

    /// `scipy.signal.stft`'s defaults with segments of `segment_length` samples: as
    /// [`StftOptions::new`], padded like scipy ([`StftPadding::Scipy`]).
    pub fn scipy(segment_length: usize) -> Self {
        StftOptions {
            padding: StftPadding::Scipy,
            ..StftOptions::new(segment_length)
        }
    }

    /// Samples between consecutive segment starts, `segment_length - overlap`.
    pub fn hop(&self) -> usize {
        self.segment_length.saturating_sub(self.overlap)
    }
}

impl Default for StftOptions {
    fn default() -> Self {
        StftOptions::new(256)
    }
}

/// A short-time Fourier transform: one one-sided DFT per segment.
///
/// `values[s * bins + k]` is bin `k` (at `k · frequency_step` Hz, `k = 0 ..= segment_length / 2`)
/// of segment `s` (centred at [`Stft::time`]`(s)` s), scaled as `scipy.signal.stft` scales it
/// (`scaling='spectrum'`): the DFT of the windowed segment divided by the window's sum, `X[k] /
/// Σ w`, not doubled. [`Stft::amplitude`] is the calibrated amplitude `c_k |X[k]| / Σ w` (`c_k = 2`
/// except 1 at DC and, for an even segment, Nyquist), as [`crate::signal::amplitude_spectrum`]
/// reads a segment: a sinusoid of amplitude `A` on a bin reads `A`.
#[derive(Debug, Clone, PartialEq)]
pub struct Stft {
    /// The complex values, `segments × bins`, segment by segment (scipy's `Zxx` transposed).
    pub values: Vec<Complex64>,
    /// Number of segments.
    pub segments: usize,
    /// Bins per segment, `segment_length / 2 + 1`.
    pub bins: usize,
    /// Samples per segment.
    pub segment_length: usize,
    /// Samples between segment starts.
    pub hop: usize,
    /// Time of the centre of segment 0, s (0 with [`StftPadding::Scipy`],
    /// `segment_length / 2 / sample_rate` with [`StftPadding::Inside`]).
    pub first_time: f64,
    /// Bin spacing, `sample_rate / segment_length`, Hz.
    pub frequency_step: f64,
    /// Window applied to each segment.
    pub window: Window,
    /// Sample rate of the record, Hz.
    pub sample_rate: f64,
}

impl Stft {
    /// Centre of segment `s`, s from the first sample: `first_time + s · hop / sample_rate`.
    pub fn time(&self, s: usize) -> f64 {
        self.first_time + (s * self.hop) as f64 / self.sample_rate
    }

    /// The centre of every segment, s.
    pub fn times(&self) -> Vec<f64> {
        (0..self.segments).map(|s| self.time(s)).collect()
    }

    /// Frequency of bin `k`, Hz.
    pub fn frequency(&self, k: usize) -> f64 {
        k as f64 * self.frequency_step
    }

    /// The frequency of every bin, Hz.
    pub fn frequencies(&self) -> Vec<f64> {
        (0..self.bins).map(|k| self.frequency(k)).collect()
    }

    /// The scipy-scaled value of bin `k` of segment `s`, `X[k] / Σ w` (signal unit).
    pub fn value(&self, s: usize, k: usize) -> Complex64 {
        self.values[s * self.bins + k]
    }

    /// The peak amplitude of bin `k` of segment `s`, `c_k |X[k]| / Σ w`, in the signal's unit.
    pub fn amplitude(&self, s: usize, k: usize) -> f64 {
        one_sided_factor(k, self.segment_length) * self.value(s, k).norm()
    }

    /// Every amplitude, `segments × bins`, segment by segment.
    pub fn amplitudes(&self) -> Vec<f64> {
        (0..self.segments)
            .flat_map(|s| (0..self.bins).map(move |k| (s, k)))
            .map(|(s, k)| self.amplitude(s, k))
            .collect()
    }
}

/// The number of segments `options` cut from a record of `samples` samples (`segment_length`
/// at most `samples`, hop ≥ 1): whole segments inside it, or, padded like scipy, of the padded
/// record.
pub fn stft_segments(samples: usize, options: &StftOptions) -> usize {
    let (n, hop) = (options.segment_length, options.hop().max(1));
    match options.padding {
        StftPadding::Inside => (samples.saturating_sub(n)) / hop + 1,
        StftPadding::Scipy => {
            let padded = samples + 2 * (n / 2);
            // scipy: nadd = (-(padded - n) % hop) % n, with Python's non-negative modulo.
            let extra = ((hop - (padded - n) % hop) % hop) % n;
            (padded + extra - n) / hop + 1
        }
    }
}

/// The short-time Fourier transform of `x` (sampled at `sample_rate` Hz).
///
/// Segments of `segment_length` samples start every `hop = segment_length - overlap` samples
/// (placed as [`StftOptions::padding`] says); each is detrended, multiplied by the window and
/// transformed with a real FFT (realfft) of its length. The values are `X[k] / Σ w`, which is
/// what `scipy.signal.stft(x, fs, window, nperseg, noverlap)` returns (transposed) with
/// [`StftOptions::scipy`]; [`Stft::amplitude`] reads them as peak amplitudes.
///
/// The size is checked before anything is allocated: at most [`STFT_MAX_VALUES`] values.
///
/// Errors: [`SignalError::SampleRate`], [`SignalError::Empty`], [`SignalError::NonFinite`],
/// [`SignalError::Parameter`] (zero segment length, overlap not below it),
/// [`SignalError::SegmentTooLong`], [`SignalError::TooLarge`].
pub fn stft(x: &[f64], sample_rate: f64, options: &StftOptions) -> Result<Stft, SignalError> {
    check_signal(x, sample_rate)?;
    let n = options.segment_length;
    check_segments(n, options.overlap, x.len())?;
    let hop = options.hop();
    let segments = stft_segments(x.len(), options);
    let bins = n / 2 + 1;
    let count = segments as f64 * bins as f64;
    if count > STFT_MAX_VALUES as f64 {
        return Err(SignalError::TooLarge {
            what: "the STFT (segments × bins)",
            count,
            limit: STFT_MAX_VALUES as f64,
            hint: "use a longer hop (less overlap) or shorter segments",
        });
    }
    // Sample `i` of the (possibly padded) record; zero outside `x`.
    let lead = match options.padding {
        StftPadding::Inside => 0,
        StftPadding::Scipy => n / 2,
    };
    let w = options.window.coefficients(n);
    let scale = 1.0 / w.iter().sum::<f64>();
    let mut fft = RealForward::new(n);
    let mut values = Vec::with_capacity(segments * bins);
    for s in 0..segments {
        let input = fft.input();
        for (j, slot) in input.iter_mut().enumerate() {
            let i = (s * hop + j).checked_sub(lead);
            *slot = i.and_then(|i| x.get(i)).copied().unwrap_or(0.0);
        }
        options.detrend.apply_in_place(input);
        input.iter_mut().zip(&w).for_each(|(v, wk)| *v *= wk);
        values.extend(fft.run().iter().map(|v| v * scale));
    }
    let first_time = match options.padding {
        StftPadding::Inside => n as f64 / 2.0 / sample_rate,
        StftPadding::Scipy => 0.0,
    };
    Ok(Stft {
        values,
        segments,
        bins,
        segment_length: n,
        hop,
        first_time,
        frequency_step: sample_rate / n as f64,
        window: options.window,
        sample_rate,
    })
}
