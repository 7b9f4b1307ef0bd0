//! The error type of the signal-analysis functions, and the input checks they share.

use thiserror::Error;

use crate::error::brief;

/// Why a signal-analysis function refused its input.
///
/// Every variant renders as one line that says what is wrong and what would be valid. The
/// functions of [`crate::signal`] return these instead of panicking.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SignalError {
    /// The signal has no samples.
    #[error("empty signal: at least one sample is needed")]
    Empty,
    /// A sample is NaN or infinite.
    #[error("sample {index} is not finite ({value}): every sample must be a finite number")]
    NonFinite {
        /// 0-based index of the first non-finite sample.
        index: usize,
        /// Its value (NaN, inf or -inf).
        value: f64,
    },
    /// The sample rate is zero, negative or not finite.
    #[error("sample rate {0} Hz is not valid: it must be a finite number > 0")]
    SampleRate(f64),
    /// A frequency band that is empty or not inside `[0, sample_rate / 2]`.
    #[error("band [{low}, {high}] Hz is not valid: it must satisfy 0 <= low < high <= {nyquist} Hz (half the sample rate)")]
    Band {
        /// Lower edge asked for, Hz.
        low: f64,
        /// Upper edge asked for, Hz.
        high: f64,
        /// Half the sample rate, Hz.
        nyquist: f64,
    },
    /// A Welch segment longer than the record it is cut from.
    #[error("segment of {segment} samples is longer than the record of {record} samples")]
    SegmentTooLong {
        /// Segment length asked for, samples.
        segment: usize,
        /// Record length, samples.
        record: usize,
    },
    /// A record too short for its window to separate two lines `spacing` apart (Rayleigh
    /// criterion: each line on the first null of the other).
    #[error(
        "record of {samples} samples ({} s) cannot resolve lines {} Hz apart: it must be at least \
         {} samples ({} s) long",
        brief(*duration),
        brief(*spacing),
        brief(*required),
        brief(*required_duration)
    )]
    TooShort {
        /// Record length, samples.
        samples: usize,
        /// Record length, s.
        duration: f64,
        /// Line spacing to resolve, Hz.
        spacing: f64,
        /// Shortest record that resolves it, samples (a float: it can be beyond any integer).
        required: f64,
        /// Shortest record that resolves it, s.
        required_duration: f64,
    },
    /// An unknown window name (see [`crate::signal::Window`]'s `FromStr`).
    #[error("unknown window {name:?}: valid windows are {valid}")]
    UnknownWindow {
        /// The name asked for.
        name: String,
        /// The valid names, comma separated.
        valid: String,
    },
    /// An output that would be too large to allocate (checked before anything is allocated).
    #[error("{what} would hold {count:.0} values, more than the limit of {limit:.0}: {hint}")]
    TooLarge {
        /// What would be allocated, e.g. `the STFT (segments × bins)`.
        what: &'static str,
        /// How many values it would hold (a float: it can be beyond any integer).
        count: f64,
        /// The most allowed.
        limit: f64,
        /// How to ask for less.
        hint: &'static str,
    },
    /// A shaft angle that turns back: order tracking needs it monotone.
    #[error(
        "the shaft angle turns back at sample {index} ({} s): it must be monotone (increasing or \
         decreasing, standing still allowed), or only one direction of motion followed (forward \
         or reverse)",
        brief(*time)
    )]
    AngleNotMonotone {
        /// 0-based index of the first sample that goes against the direction of the record.
        index: usize,
        /// Its time from the first sample, s.
        time: f64,
    },
    /// A tacho signal with too few rising edges to give a speed.
    #[error(
        "the tacho signal has {edges} rising edge(s): at least 2 are needed (a 0/1 or TTL-like \
         pulse train; an edge is a rise through the middle of its lowest and highest level)"
    )]
    NoPulses {
        /// Rising edges found.
        edges: usize,
    },
    /// A record whose samples are all equal, where a statistic needs variance.
    #[error("every sample equals {value}: a constant record has no kurtosis or skewness")]
    Constant {
        /// The value of every sample.
        value: f64,
    },
    /// Any other parameter out of its range (segment length, overlap, number of points ...).
    #[error("{name} = {value}: {expected}")]
    Parameter {
        /// The parameter's name, e.g. `overlap`.
        name: &'static str,
        /// The offending value, as text.
        value: String,
        /// What would be valid.
        expected: String,
    },
}

/// Check a signal and its sample rate: non-empty, every sample finite, rate finite and positive.
pub(crate) fn check_signal(x: &[f64], sample_rate: f64) -> Result<(), SignalError> {
    if !(sample_rate.is_finite() && sample_rate > 0.0) {
        return Err(SignalError::SampleRate(sample_rate));
    }
    check_samples(x)
}

/// Check the samples of a signal: non-empty, every sample finite.
pub(crate) fn check_samples(x: &[f64]) -> Result<(), SignalError> {
    if x.is_empty() {
        return Err(SignalError::Empty);
    }
    if let Some((index, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(SignalError::NonFinite { index, value });
    }
    Ok(())
}

/// Check a band `[low, high]` Hz against a sample rate: `0 <= low < high <= sample_rate / 2`.
pub(crate) fn check_band(low: f64, high: f64, sample_rate: f64) -> Result<(), SignalError> {
    let nyquist = sample_rate / 2.0;
    if !(low >= 0.0 && low < high && high <= nyquist) {
        return Err(SignalError::Band { low, high, nyquist });
    }
    Ok(())
}

/// Check segments of `segment` samples overlapping by `overlap` cut from a record of `record`
/// samples (Welch, STFT): at least 1 sample, overlap below it, no longer than the record.
pub(crate) fn check_segments(
    segment: usize,
    overlap: usize,
    record: usize,
) -> Result<(), SignalError> {
    if segment == 0 {
        return Err(SignalError::Parameter {
            name: "segment_length",
            value: "0".into(),
            expected: "a segment needs at least 1 sample".into(),
        });
    }
    if overlap >= segment {
        return Err(SignalError::Parameter {
            name: "overlap",
            value: overlap.to_string(),
            expected: format!("the overlap must be below the segment length ({segment} samples)"),
        });
    }
    if segment > record {
        return Err(SignalError::SegmentTooLong { segment, record });
    }
    Ok(())
}
