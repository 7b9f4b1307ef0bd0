//! Analysis of a signal against the feature frequencies of a drive (docs/model.md §6, §8): its
//! spectrum, the peaks, which of them are carriers, sidebands, odd orders, output harmonics or the
//! meshing frequency, how the spectral energy divides among them, and the input speed estimated
//! from the spectrum.
//!
//! - [`analyze`]: the whole pipeline from samples to an [`Analysis`] (what `hdvib analyze` and the
//!   Python package run), with [`AnalyzeOptions`];
//! - [`analyze_spectrum`]: its last step, the matching of a computed spectrum's peaks;
//! - [`spectrum_of`]: the amplitude spectrum of a record, or its Welch average;
//! - [`match_peaks`], [`energy_share`], [`estimate_input_hz`]: the parts (`matching.rs`);
//! - [`analyze_orders`], [`order_lines`], [`match_orders`] (`orders.rs`): the same in the angle
//!   domain, an order spectrum's peaks matched to the drive's families in orders of the input
//!   shaft;
//! - [`analyze_envelope`] (`envelope.rs`): envelope analysis in a band (given, or the kurtogram's),
//!   the envelope spectrum's peaks matched to any [`FeatureSet`], whose lines for a drive
//!   [`envelope_features`] lists;
//! - [`condition_indicators`], [`sideband_ratios`] (`indicators.rs`): RMS, peak, crest factor,
//!   kurtosis, skewness, and the sideband ratio of every carrier of a [`FeatureSet`];
//! - [`summarize`] (`summary.rs`): what a person reads first of a [`Report`], per family the
//!   count and the strongest lines, the strongest matches, the strong unmatched peaks named
//!   after the nearest natural frequency; and [`coincident_lines`], the feature lines with
//!   every frequency once.
//!
//! ```
//! use hdvib::analysis::{analyze, AnalyzeOptions, Speed};
//! // An 8 s record of the n = 4 carrier of a 101:1 drive at 3000 rpm: 200 Hz.
//! let fs = 2048.0;
//! let x: Vec<f64> = (0..16384).map(|k| (std::f64::consts::TAU * 200.0 * k as f64 / fs).sin()).collect();
//! let a = analyze(&x, fs, &AnalyzeOptions::new((200, 202), Speed::Rpm(3000.0))).unwrap();
//! assert_eq!(a.report.matched[0].family.name(), "C0");
//! ```

mod envelope;
mod indicators;
mod matching;
mod orders;
mod summary;

pub use envelope::{
    analyze_envelope, envelope_features, kurtogram_level_for_faults, EnvelopeAnalysis,
    EnvelopeBand, EnvelopeOptions, EnvelopePeak, EnvelopeReport, AUTO_CANDIDATES,
    AUTO_SIGNIFICANCE, ENVELOPE_AMPLITUDE_CONVENTION,
};
pub use indicators::{condition_indicators, sideband_ratios, IndicatorReport, SidebandRatio};

pub use matching::{
    energy_share, estimate_input_hz, find_coincidences, input_sigma_hz, match_peaks,
    match_with_evidence, Cluster, ClusterMember, Coincidence, Comb, EnergyShare, Evidence, Match,
    Matching, Unmatched, MATCH_SIGMAS, MESH_BAND,
};
pub use orders::{
    analyze_orders, match_orders, order_lines, OrderAnalysis, OrderAnalysisOptions, OrderError,
    OrderMatch, OrderReport, OrderUnmatched, ORDER_AMPLITUDE_CONVENTION,
};
pub use summary::{
    coincident_lines, natural_frequencies, nearest_mode, summarize, CoincidentLines, FamilySummary,
    ModeCount, NaturalFrequency, NearMode, StrongUnmatched, Summary, SummaryOptions,
};

use serde::{Deserialize, Serialize};

use crate::features::{feature_lines, FeatureOptions, FeatureSet};
use crate::kinematics::{FixedPart, Kinematics};
use crate::signal::{
    amplitude_spectrum, find_peaks, required_samples, welch_amplitude, Detrend, Peak, PeakOptions,
    SignalError, Spectrum, WelchOptions, Window,
};

/// The amplitude spectrum of `x` (sampled at `sample_rate` Hz) with `window`, mean removed: of
/// the whole record, or Welch-averaged over segments of `welch` samples with 50 % overlap.
pub fn spectrum_of(
    x: &[f64],
    sample_rate: f64,
    window: Window,
    welch: Option<usize>,
) -> Result<Spectrum, SignalError> {
    match welch {
        Some(segment_length) => {
            let options = WelchOptions {
                segment_length,
                overlap: segment_length / 2,
                window,
                detrend: Detrend::Mean,
            };
            welch_amplitude(x, sample_rate, &options)
        }
        None => amplitude_spectrum(x, sample_rate, window, Detrend::Mean),
    }
}

/// How the input speed of an analysed record is known.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Speed {
    /// Given, rpm.
    Rpm(f64),
    /// Estimated from the spectrum's carriers ([`estimate_input_hz`]), searched within ±2 % of
    /// `near_rpm` if given, else over fn in 1..200 Hz.
    Estimate {
        /// Nominal speed, rpm.
        near_rpm: Option<f64>,
    },
}

/// The options of [`analyze`].
#[derive(Debug, Clone, PartialEq)]
pub struct AnalyzeOptions {
    /// Tooth counts `(nf, nc)` of flexspline and circular spline, `0 < nf < nc`.
    pub teeth: (u32, u32),
    /// Which part is fixed (default the flexspline).
    pub fixed: FixedPart,
    /// The input speed, given or estimated.
    pub speed: Speed,
    /// Window of the spectrum (default Hann).
    pub window: Window,
    /// Matching tolerance, Hz (default `None`: each peak's own, from its frequency uncertainty,
    /// [`match_with_evidence`]; a number matches within it, [`match_peaks`]).
    pub tolerance_hz: Option<f64>,
    /// Highest order n of fn of the feature lines (default `None`: from the analysed band, the
    /// even order that covers the highest detected peak, at most [`DEFAULT_MAX_ORDER`], see
    /// [`orders_for_band`]).
    pub orders: Option<u32>,
    /// Sidebands `±k fc` around each carrier (default 6: the simulated spectra of the paper's
    /// drive hold lines to ±6 fc, from kfc(t)'s four orders and their feedback).
    pub sidebands: u32,
    /// The drive's faults, whose families are matched too: their characteristic frequencies
    /// per Hz of fn (`faults::fault_frequencies` of the drive at fn = 1 Hz; every one is
    /// proportional to fn), with the harmonics and sidebands to list (default none).
    pub faults: FaultFamilies,
}

/// The fault families an analysis lists ([`crate::features::fault_lines`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FaultFamilies {
    /// The faults' characteristic frequencies at fn = 1 Hz.
    pub per_input_hz: Vec<crate::features::FaultFrequency>,
    /// Harmonics of each (the command line's default is 5).
    pub harmonics: u32,
    /// Sidebands of each harmonic's modulation, at most the physical
    /// [`crate::features::ZONE_ORDERS`] (the command line's default is 6).
    pub sidebands: u32,
    /// The kind of the analysed channel, if known: its lines are those it shows
    /// ([`crate::features::SeenIn`]); `None` keeps the lines of every kind.
    pub channel: Option<crate::features::ChannelKind>,
}

impl FaultFamilies {
    /// Refuses families that would list more than [`crate::features::MAX_LINES`] lines
    /// ([`crate::features::check_fault_lines`]); [`FaultFamilies::lines`] of families that
    /// pass allocates little.
    pub fn validate(&self) -> Result<(), crate::features::FaultLinesError> {
        crate::features::check_fault_lines(&self.per_input_hz, self.harmonics, self.sidebands)
            .map(|_| ())
    }

    /// Every line of the families at input frequency `input_hz`, in spectra and envelopes of
    /// every channel kind (what `hdvib features --faults` lists; check them first:
    /// [`FaultFamilies::validate`]).
    pub fn all_lines(&self, input_hz: f64) -> Vec<crate::features::FeatureLine> {
        let at: Vec<crate::features::FaultFrequency> = self
            .per_input_hz
            .iter()
            .map(|f| crate::features::FaultFrequency {
                hz: f.hz * input_hz,
                ..f.clone()
            })
            .collect();
        crate::features::fault_lines(&at, self.harmonics, self.sidebands)
    }

    /// The lines a spectrum of the channel (of kind [`FaultFamilies::channel`]) shows, at
    /// input frequency `input_hz`.
    pub fn lines(&self, input_hz: f64) -> Vec<crate::features::FeatureLine> {
        self.shown(input_hz, false)
    }

    /// The lines an envelope spectrum of the channel shows, at input frequency `input_hz`.
    pub fn envelope_lines(&self, input_hz: f64) -> Vec<crate::features::FeatureLine> {
        self.shown(input_hz, true)
    }

    fn shown(&self, input_hz: f64, envelope: bool) -> Vec<crate::features::FeatureLine> {
        let mut lines = self.all_lines(input_hz);
        lines.retain(|l| l.seen_in.shows_in(self.channel, envelope));
        lines
    }
}

/// The default sidebands of [`AnalyzeOptions`].
pub const DEFAULT_SIDEBANDS: u32 = 6;

/// The most orders of fn an analysis searches by default (docs/model.md §9.16): the paper's
/// spectra hold even orders to 14 (700 Hz at 3000 rpm, Sec. 4.2) and fall with the order; a
/// peak further up is more likely anything else than a carrier (`--orders` widens it).
pub const DEFAULT_MAX_ORDER: u32 = 20;

/// The default highest order of an analysis: the even order `n` with `n fn` at or above the
/// highest detected peak (meshing bands aside), at least 10, at most [`DEFAULT_MAX_ORDER`].
pub fn orders_for_band(peaks: &[Peak], input_hz: f64, mesh_hz: f64) -> u32 {
    let near_mesh = |f: f64| {
        let m = (f / mesh_hz).round();
        m >= 1.0 && (f - m * mesh_hz).abs() <= MESH_BAND * m * mesh_hz
    };
    let top = peaks
        .iter()
        .filter(|p| !near_mesh(p.frequency))
        .map(|p| p.frequency)
        .fold(0.0, f64::max);
    let n = (top / input_hz)
        .ceil()
        .clamp(10.0, f64::from(DEFAULT_MAX_ORDER)) as u32;
    n + n % 2
}

impl AnalyzeOptions {
    /// The defaults for a drive of `teeth` at `speed`.
    pub fn new(teeth: (u32, u32), speed: Speed) -> Self {
        AnalyzeOptions {
            teeth,
            fixed: FixedPart::Flexspline,
            speed,
            window: Window::Hann,
            tolerance_hz: None,
            orders: None,
            sidebands: DEFAULT_SIDEBANDS,
            faults: FaultFamilies::default(),
        }
    }

    /// The feature lines an analysis at input frequency `input_hz` matches against, given the
    /// record's `peaks`.
    pub fn features(&self, peaks: &[Peak], input_hz: f64) -> FeatureOptions {
        let k = Kinematics::new(self.teeth.0, self.teeth.1, self.fixed, input_hz);
        FeatureOptions {
            max_order: self
                .orders
                .unwrap_or_else(|| orders_for_band(peaks, input_hz, k.mesh_hz)),
            sidebands: self.sidebands,
            mesh_harmonics: 2,
        }
    }
}

/// Why an analysis failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// The signal cannot be analysed (too short to resolve fc, not finite, ...).
    #[error(transparent)]
    Signal(#[from] SignalError),
    /// An option out of range.
    #[error("{option} = {value}: {expected}")]
    Option {
        /// The option: `teeth`, `rpm`, `rpm_near` or `tolerance_hz`.
        option: &'static str,
        /// The value given.
        value: String,
        /// What would be valid.
        expected: &'static str,
    },
    /// The feature options would list too many lines.
    #[error(transparent)]
    Features(#[from] crate::features::FeatureError),
    /// The fault families would list too many lines.
    #[error(transparent)]
    FaultLines(#[from] crate::features::FaultLinesError),
    /// The record resolves no line of the drive's families from another: not even the orders
    /// of fn (the message says how long a record would, docs/model.md §9.16).
    #[error("{message}")]
    Unresolvable {
        /// What the record resolves, and the record lengths that resolve the orders of fn and
        /// every line.
        message: String,
    },
    /// The speed estimate found no carrier.
    #[error("no carrier found in the spectrum between {low_hz:.3} and {high_hz:.3} Hz")]
    NoCarrier {
        /// Lower end of the search, Hz.
        low_hz: f64,
        /// Upper end, Hz.
        high_hz: f64,
    },
}

/// The result of an analysis, as `hdvib analyze --json` prints it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// Input frequency used, Hz.
    #[serde(rename = "fn")]
    pub input_hz: f64,
    /// Output frequency, Hz.
    #[serde(rename = "fc")]
    pub output_hz: f64,
    /// Whether fn was estimated from the spectrum.
    pub speed_estimated: bool,
    /// Peaks matched to feature lines.
    pub matched: Vec<Match>,
    /// Peaks matching no feature line, strongest first.
    pub unmatched: Vec<Unmatched>,
    /// Shares of the spectral energy.
    pub energy_share: EnergyShare,
    /// The unit of the amplitudes, where the caller knows it (e.g. `m/s^2`).
    pub amplitude_unit: Option<String>,
    /// What the amplitudes are.
    pub amplitude_convention: String,
    /// Peaks that hold several feature lines the record cannot resolve (each with its members;
    /// its amplitude is their combination). Empty (and absent from the JSON) when there are none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub clusters: Vec<Cluster>,
    /// Peaks within the frequency tolerance of a sideband neither of whose neighbours was found
    /// ([`Evidence::sideband_neighbour_found`]), with their evidence: not claimed, and in `unmatched` too.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub rejected: Vec<Match>,
    /// Matched peaks that are also harmonics of a comb of unmatched peaks (e.g. a 37 Hz
    /// impact train whose 50th harmonic is 37 fn at 1850 Hz): the match holds by frequency, but
    /// the peak may be the comb's ([`find_coincidences`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub coincidences: Vec<Coincidence>,
    /// What the record resolves.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resolution: Option<Resolution>,
    /// What may be missing from `matched`, one sentence each, with what would fix it: e.g. a
    /// record long enough by the Rayleigh criterion but too short for the peak finder to keep
    /// two neighbouring lines apart ([`close_lines_warning`]). Empty (and absent from the JSON)
    /// when there is nothing to say.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

/// What a record resolves ([`Report::resolution`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Resolution {
    /// Its resolution, Hz: the window's main-lobe half-width in bins of the record (the
    /// Rayleigh criterion, [`crate::signal::required_samples`]).
    pub resolution_hz: f64,
    /// Its length, s.
    pub record_s: f64,
    /// The record length that resolves every line (the fc sidebands), s.
    pub full_resolution_s: f64,
    /// Standard deviation of the input frequency, Hz (0 for a given speed; for an estimated one
    /// from its carriers' uncertainties, [`input_sigma_hz`]).
    pub input_sigma_hz: f64,
    /// How many standard deviations a match may be off ([`MATCH_SIGMAS`]); `None` when a fixed
    /// tolerance was given.
    pub match_sigmas: Option<f64>,
}

/// What the amplitudes of a [`Report`] are.
pub const AMPLITUDE_CONVENTION: &str =
    "peak amplitude of the one-sided spectrum, window gain corrected: a sinusoid of amplitude A reads A";

/// A spectrum, its peaks and their match to a drive's feature lines.
#[derive(Debug, Clone)]
pub struct Analysis {
    /// The report.
    pub report: Report,
    /// The amplitude spectrum (one-sided: a sinusoid of amplitude A reads A).
    pub spectrum: Spectrum,
    /// Its peaks.
    pub peaks: Vec<Peak>,
    /// The feature lines matched against.
    pub features: FeatureSet,
    /// The options they were listed with.
    pub feature_options: FeatureOptions,
    /// Matching tolerance used, Hz.
    pub tolerance: f64,
}

fn positive_rpm(option: &'static str, rpm: f64) -> Result<f64, AnalysisError> {
    if !(rpm.is_finite() && rpm > 0.0 && rpm <= crate::limits::SPEED_RPM) {
        return Err(AnalysisError::Option {
            option,
            value: crate::error::number(rpm),
            expected: "must be a positive number of revolutions per minute, at most 1e6",
        });
    }
    Ok(rpm)
}

/// The matching tolerance on spectrum `s`: `tolerance_hz`, default two grid steps; refused
/// unless a positive number of Hz.
fn matching_tolerance(tolerance_hz: Option<f64>, s: &Spectrum) -> Result<f64, AnalysisError> {
    let tolerance = tolerance_hz.unwrap_or(2.0 * s.frequency_step);
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(AnalysisError::Option {
            option: "tolerance_hz",
            value: crate::error::number(tolerance),
            expected: "must be a positive number of Hz",
        });
    }
    Ok(tolerance)
}

/// Lines closer than this many main-lobe half-widths of the window are not kept apart by
/// [`find_peaks`] ([`close_lines_warning`] says why): 1.5. A peak between two such lines that
/// matches neither is their merger, a [`Cluster`] ([`match_with_evidence`]).
pub const CLOSE_LINES_FACTOR: f64 = 1.5;

/// The warning of a record of `samples` samples at `sample_rate` Hz, windowed by `window`, that
/// puts lines `spacing` Hz apart (the drive's fc or fo) fewer than [`CLOSE_LINES_FACTOR`] main-lobe half-widths
/// apart ([`Window::main_lobe_half_width`], bins of `sample_rate / samples`), or `None`.
///
/// [`crate::signal::check_resolution`] passes such a record (the Rayleigh criterion: each line on the other's
/// first null), but its lines are not kept apart by [`find_peaks`]: two Hann lines of a record of
/// whole periods 2 bins apart both spill into the bin between them (half of each line's
/// amplitude, with its phase), so that bin holds `|a1 + a2| / 2`, and the smaller line stands
/// the 6 dB prominence above it only when the two phases nearly oppose. At 3 bins each bin between
/// holds one line's half and the smaller stands 6.02 dB above it. The exp1 drive at 2 response
/// periods is the case: C0 at n = 2 (100 Hz, 2.24e-4 m/s²) 2 bins from C− (100.5 Hz) for the
/// circular-spline-fixed drive, 1.74e-4 m/s² between them (2.2 dB).
pub fn close_lines_warning(
    samples: usize,
    sample_rate: f64,
    window: Window,
    spacing: f64,
) -> Option<String> {
    let half_width = window.main_lobe_half_width();
    let bins = spacing * samples as f64 / sample_rate;
    let needed_bins = CLOSE_LINES_FACTOR * half_width;
    // A record of exactly 1.5 half-widths (3 response periods, Hann) passes despite rounding.
    if !(bins.is_finite() && bins < needed_bins * (1.0 - 1e-9)) {
        return None;
    }
    let needed = (needed_bins * sample_rate / spacing * (1.0 - 1e-12)).ceil();
    Some(format!(
        "record of {samples} samples ({} s) puts lines {} Hz apart only {} bins apart, less than \
         1.5 times the {window} window's main-lobe half-width ({} bins): the bins between two \
         such lines hold both, and the smaller is lost to the peak finder for most phases; a \
         record of at least {} samples ({} s) keeps them apart",
        crate::error::brief(samples as f64 / sample_rate),
        crate::error::brief(spacing),
        crate::error::brief(bins),
        crate::error::brief(half_width),
        crate::error::brief(needed),
        crate::error::brief(needed / sample_rate),
    ))
}

/// The warning of a record shorter than full resolution needs ([`Resolution`]), with `clusters`
/// peaks matched as clusters, for a drive of output frequency `output_hz`.
pub fn short_record_warning(r: &Resolution, clusters: usize, output_hz: f64) -> String {
    let brief = crate::error::brief;
    format!(
        "record of {} s resolves lines {} Hz apart: {clusters} peaks hold lines closer than that \
         and are reported as clusters (their amplitude is the members' combination, not one \
         line's); resolving every line (fc = {} Hz apart) needs a record of at least {} s",
        brief(r.record_s),
        brief(r.resolution_hz),
        brief(output_hz),
        brief(r.full_resolution_s),
    )
}

/// Refuses tooth counts `(nf, nc)` unless `0 < nf < nc <= 10000`.
fn check_teeth((nf, nc): (u32, u32)) -> Result<(), AnalysisError> {
    if nf == 0 || nc <= nf || nc > crate::limits::TEETH {
        return Err(AnalysisError::Option {
            option: "teeth",
            value: format!("{nf},{nc}"),
            expected: "must be NF,NC with 0 < NF < NC <= 10000, e.g. 200,202",
        });
    }
    Ok(())
}

/// Analyses the record `x` sampled at `sample_rate` Hz: its spectrum and peaks (default peak
/// options), the input speed (given, or estimated from the carriers), and the match of the peaks
/// to the drive's feature lines ([`analyze_spectrum`]).
pub fn analyze(
    x: &[f64],
    sample_rate: f64,
    options: &AnalyzeOptions,
) -> Result<Analysis, AnalysisError> {
    let (nf, nc) = options.teeth;
    if let Some(n) = options.orders {
        FeatureOptions {
            max_order: n,
            sidebands: options.sidebands,
            mesh_harmonics: 2,
        }
        .validate()?;
    }
    check_teeth(options.teeth)?;
    let s = spectrum_of(x, sample_rate, options.window, None)?;
    let peaks = find_peaks(&s, &PeakOptions::default());
    let unit = Kinematics::new(nf, nc, options.fixed, 1.0);
    let input_hz = match options.speed {
        Speed::Rpm(rpm) => Kinematics::rpm_to_hz(positive_rpm("rpm", rpm)?),
        Speed::Estimate { near_rpm } => {
            let (low_hz, high_hz) = match near_rpm {
                Some(r) => {
                    let f = Kinematics::rpm_to_hz(positive_rpm("rpm_near", r)?);
                    (0.98 * f, 1.02 * f)
                }
                None => (1.0, 200.0),
            };
            estimate_input_hz(
                &s,
                &peaks,
                unit.ratio,
                unit.output_same_direction,
                (low_hz, high_hz),
                options.orders.unwrap_or(10),
            )
            .ok_or(AnalysisError::NoCarrier { low_hz, high_hz })?
        }
    };
    let input_sigma = match options.speed {
        Speed::Rpm(_) => 0.0,
        Speed::Estimate { .. } => input_sigma_hz(
            &s,
            &peaks,
            unit.ratio,
            unit.output_same_direction,
            input_hz,
            options.orders.unwrap_or(10),
        ),
    };
    let k = Kinematics::new(nf, nc, options.fixed, input_hz);
    let features = options.features(&peaks, input_hz);
    features.validate()?;
    options.faults.validate()?;
    let mut analysis = analyze_spectrum(
        s,
        peaks,
        x.len(),
        sample_rate,
        options.window,
        &k,
        features,
        &options.faults.lines(input_hz),
        options.tolerance_hz,
        input_sigma,
    )?;
    analysis.report.speed_estimated = matches!(options.speed, Speed::Estimate { .. });
    if let Speed::Estimate { near_rpm: None } = options.speed {
        if let Some(w) = octave_warning(&analysis, options, input_sigma) {
            analysis.report.warnings.push(w);
        }
    }
    Ok(analysis)
}

/// The warning of a speed estimated over the whole range (no `near_rpm`) that twice its value
/// explains the peaks as well: the carriers of fn at orders 2, 4, 8 are those of 2 fn at 1, 2, 4,
/// and a carrier search cannot tell which (an odd order of 2 fn is an even one of fn). `None`
/// when the matched amplitude at 2 fn is below 0.9 times that at fn, or 2 fn is above 200 Hz.
fn octave_warning(a: &Analysis, options: &AnalyzeOptions, input_sigma: f64) -> Option<String> {
    let f = a.report.input_hz;
    let double = 2.0 * f;
    if double > 200.0 {
        return None;
    }
    let k = Kinematics::new(options.teeth.0, options.teeth.1, options.fixed, double);
    let features = options.features(&a.peaks, double);
    features.validate().ok()?;
    let set = feature_lines(&k, features).with_lines(options.faults.lines(double));
    let at_double = match_with_evidence(&a.peaks, &a.spectrum, &set, 2.0 * input_sigma);
    let sum = |m: &[Match], c: &[Cluster]| {
        m.iter().map(|m| m.amplitude).sum::<f64>() + c.iter().map(|c| c.amplitude).sum::<f64>()
    };
    let here = sum(&a.report.matched, &a.report.clusters);
    let there = sum(&at_double.matched, &at_double.clusters);
    (here > 0.0 && there >= 0.9 * here).then(|| {
        format!(
            "the estimated speed is ambiguous: fn = {} Hz and twice it, {} Hz, explain the peaks \
             alike (matched amplitude {} and {}); --rpm-near (rpm_near) picks the nominal one",
            crate::error::brief(f),
            crate::error::brief(double),
            crate::error::brief(here),
            crate::error::brief(there),
        )
    })
}

/// Matches the `peaks` of spectrum `s` of a record of `samples` samples at `sample_rate` Hz
/// (windowed by `window`) to the feature lines `features` of kinematics `k` and the faults'
/// `fault_lines`: within `tolerance_hz` if given ([`match_peaks`]), else each peak as a test of
/// its frequency uncertainty, with lines the record cannot resolve matched as clusters
/// ([`match_with_evidence`]; `input_sigma_hz` is the standard deviation of `k.input_hz`, 0 for
/// a given speed). Refuses a record that resolves no line of the drive from another
/// ([`AnalysisError::Unresolvable`]: not even the orders of fn).
#[allow(clippy::too_many_arguments)]
pub fn analyze_spectrum(
    s: Spectrum,
    peaks: Vec<Peak>,
    samples: usize,
    sample_rate: f64,
    window: Window,
    k: &Kinematics,
    features: FeatureOptions,
    fault_lines: &[crate::features::FeatureLine],
    tolerance_hz: Option<f64>,
    input_sigma_hz: f64,
) -> Result<Analysis, AnalysisError> {
    let full = required_samples(window, sample_rate, k.output_hz)?;
    let resolution = Resolution {
        resolution_hz: window.main_lobe_half_width() * sample_rate / samples as f64,
        record_s: samples as f64 / sample_rate,
        full_resolution_s: full as f64 / sample_rate,
        input_sigma_hz,
        match_sigmas: tolerance_hz.is_none().then_some(MATCH_SIGMAS),
    };
    let orders = required_samples(window, sample_rate, k.input_hz)?;
    if samples < orders {
        let brief = crate::error::brief;
        return Err(AnalysisError::Unresolvable {
            message: format!(
                "record of {samples} samples ({} s) resolves only lines {} Hz apart, not even the \
                 orders of fn = {} Hz: no line of the drive can be told from another; a record \
                 of at least {} s resolves the orders of fn, {} s every line (fc = {} Hz \
                 apart); `hdvib spectrum` shows what this one holds",
                brief(resolution.record_s),
                brief(resolution.resolution_hz),
                brief(k.input_hz),
                brief(orders as f64 / sample_rate),
                brief(resolution.full_resolution_s),
                brief(k.output_hz),
            ),
        });
    }
    // Below full resolution the short-record warning (below) says it all.
    let mut warnings: Vec<String> = close_lines_warning(samples, sample_rate, window, k.output_hz)
        .filter(|_| samples >= full)
        .into_iter()
        .collect();
    let feature_options = features;
    let features = feature_lines(k, features).with_lines(fault_lines.to_vec());
    let tolerance = matching_tolerance(tolerance_hz, &s)?;
    let (matched, clusters, rejected, unmatched) = match tolerance_hz {
        Some(_) => {
            let (m, u) = match_peaks(&peaks, &features, tolerance);
            (m, Vec::new(), Vec::new(), u)
        }
        None => {
            let m = match_with_evidence(&peaks, &s, &features, input_sigma_hz);
            (m.matched, m.clusters, m.rejected, m.unmatched)
        }
    };
    let coincidences = match tolerance_hz {
        Some(_) => Vec::new(),
        None => find_coincidences(&matched, &unmatched),
    };
    if samples < full {
        warnings.push(short_record_warning(
            &resolution,
            clusters.len(),
            k.output_hz,
        ));
    }
    let report = Report {
        input_hz: k.input_hz,
        output_hz: k.output_hz,
        speed_estimated: false,
        matched,
        unmatched,
        energy_share: energy_share(&s, &features, tolerance),
        amplitude_unit: None,
        amplitude_convention: AMPLITUDE_CONVENTION.to_string(),
        coincidences,
        clusters,
        rejected,
        resolution: Some(resolution),
        warnings,
    };
    Ok(Analysis {
        report,
        spectrum: s,
        peaks,
        features,
        feature_options,
        tolerance,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn close_lines_warning_below_one_and_a_half_half_widths() {
        // 1 Hz lines at 1 kHz: Hann needs 3 bins (3000 samples), Blackman-Harris 6 (6000).
        assert!(close_lines_warning(2999, 1000.0, Window::Hann, 1.0).is_some());
        assert_eq!(close_lines_warning(3000, 1000.0, Window::Hann, 1.0), None);
        let w = close_lines_warning(4000, 1000.0, Window::BlackmanHarris, 1.0).unwrap();
        assert!(
            w.contains("only 4 bins apart")
                && w.ends_with("at least 6000 samples (6 s) keeps them apart"),
            "{w}"
        );
        assert_eq!(
            close_lines_warning(6000, 1000.0, Window::BlackmanHarris, 1.0),
            None
        );
    }
}
