//! Order analysis: an order spectrum's peaks matched to the drive's families in orders of the
//! input shaft (what `hdvib orders` prints).
//!
//! ## The families in orders
//! Every feature line of [`crate::features`] is a multiple of the input frequency `fn`: with the
//! ratio `i = fn / |f|` ([`Kinematics::ratio`]; `nc / (nc − nf)` with the flexspline fixed, 101
//! for 200/202 teeth, and `nf / (nc − nf)` with the circular spline fixed), the output frequency
//! is `|f| = fn / i`, so that in orders of the input shaft (the line over `fn`)
//!
//! ```text
//! C0 = n,   C− = n − (n − 1) σ / i,   C+ = n − (n + 1) σ / i,   sidebands ± k / i
//! ```
//!
//! for even `n`, with `σ = +1` when the output turns with the input (flexspline fixed) and `−1`
//! otherwise; the odd orders are `n`, the output harmonics `k / i`, the meshing order `nf` (or
//! `nc`). These are exactly the feature lines at `fn = 1 Hz`, which is how [`order_lines`] lists
//! them: one definition of the families for both domains, independent of the speed (a test checks
//! `order · fn` against the lines in Hz, and the formulas above).

use serde::{Deserialize, Serialize};

use super::{check_teeth, match_peaks, AnalysisError};
use crate::features::{feature_lines, Family, FeatureOptions, FeatureSet};
use crate::kinematics::{FixedPart, Kinematics};
use crate::signal::{
    find_peaks, order_spectrum, required_samples, resample_to_angle, AngleSignal, OrderOptions,
    Peak, PeakOptions, SignalError, Spectrum, Window,
};

/// A peak of an order spectrum within the tolerance of one of the drive's lines in orders.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OrderMatch {
    /// The line's family (`C0`, `C-`, `C+`, `odd`, `fc`, `mesh`).
    pub family: Family,
    /// The line's order n of fn (carriers, odd orders), of the output (`fc`) or of the mesh.
    pub n: u32,
    /// The line's sideband index: the line is its carrier `+ k / i` orders.
    pub k: i32,
    /// The line's order, orders of the input shaft.
    pub predicted_order: f64,
    /// The peak's refined order.
    pub measured_order: f64,
    /// The peak's refined amplitude, in the signal's unit.
    pub amplitude: f64,
}

/// A peak of an order spectrum that matches no line.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OrderUnmatched {
    /// Refined order, orders of the input shaft.
    pub order: f64,
    /// Refined amplitude, in the signal's unit.
    pub amplitude: f64,
}

/// The drive's feature lines in orders of the input shaft: [`feature_lines`] at `fn = 1 Hz`, so
/// each line's `hz` field is its order (see the module docs). `options.max_order` is the highest
/// carrier order `n`, `options.sidebands` the `±k / i` sidebands.
pub fn order_lines(teeth: (u32, u32), fixed: FixedPart, options: FeatureOptions) -> FeatureSet {
    feature_lines(&Kinematics::new(teeth.0, teeth.1, fixed, 1.0), options)
}

/// Assigns each peak of an order spectrum (its `frequency` an order) to the nearest line of
/// `lines` ([`order_lines`]) within `tolerance` orders, as [`match_peaks`] does in Hz (of lines at
/// the same order the one of smallest `|k|` is named); the others are unmatched, strongest first.
pub fn match_orders(
    peaks: &[Peak],
    lines: &FeatureSet,
    tolerance: f64,
) -> (Vec<OrderMatch>, Vec<OrderUnmatched>) {
    let (matched, unmatched) = match_peaks(peaks, lines, tolerance);
    (
        matched
            .into_iter()
            .map(|m| OrderMatch {
                family: m.family,
                n: m.n,
                k: m.k,
                predicted_order: m.predicted_hz,
                measured_order: m.measured_hz,
                amplitude: m.amplitude,
            })
            .collect(),
        unmatched
            .into_iter()
            .map(|u| OrderUnmatched {
                order: u.hz,
                amplitude: u.amplitude,
            })
            .collect(),
    )
}

/// The options of [`analyze_orders`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrderAnalysisOptions {
    /// Tooth counts `(nf, nc)`, `0 < nf < nc <= 10000`.
    pub teeth: (u32, u32),
    /// Which part is fixed (default the flexspline).
    pub fixed: FixedPart,
    /// The angle grid and the highest order (default [`OrderOptions::default`]: orders to 20,
    /// 80 samples per revolution). Carriers are listed for even `n` up to this order.
    pub order: OrderOptions,
    /// Window of the order spectrum (default Hann).
    pub window: Window,
    /// Matching tolerance, orders (default `None`: two bins of the order spectrum,
    /// `2 / revolutions`).
    pub tolerance: Option<f64>,
    /// Sidebands `±k / i` around each carrier (default 6, as [`super::DEFAULT_SIDEBANDS`]).
    pub sidebands: u32,
    /// How peaks are found in the order spectrum (default [`PeakOptions::default`]: 15 dB
    /// above the floor, 6 dB of prominence). A run-up broadens its lines, so a weak carrier
    /// next to a strong sideband may need less prominence (`hdvib orders --prominence`).
    pub peaks: PeakOptions,
}

impl OrderAnalysisOptions {
    /// The defaults for a drive of `teeth`.
    pub fn new(teeth: (u32, u32)) -> Self {
        OrderAnalysisOptions {
            teeth,
            fixed: FixedPart::Flexspline,
            order: OrderOptions::default(),
            window: Window::Hann,
            tolerance: None,
            sidebands: super::DEFAULT_SIDEBANDS,
            peaks: PeakOptions::default(),
        }
    }
}

/// Why an order analysis failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OrderError {
    /// The signal or the angle cannot be resampled (see [`resample_to_angle`]).
    #[error(transparent)]
    Signal(#[from] SignalError),
    /// An option out of range (teeth, tolerance, sidebands).
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
    /// The resampled record is too short to resolve the output sidebands `1 / i` orders apart.
    #[error(
        "the record turns {} revolutions of the input shaft, too few to resolve its lines {} \
         orders apart (1 / ratio): it must turn at least {} revolutions",
        crate::error::brief(*revolutions),
        crate::error::brief(*spacing),
        crate::error::brief(*required)
    )]
    TooFewRevolutions {
        /// Revolutions of the resampled record.
        revolutions: f64,
        /// The line spacing to resolve, orders.
        spacing: f64,
        /// The revolutions needed (Rayleigh criterion with the window's main lobe).
        required: f64,
    },
}

/// What the amplitudes of an [`OrderReport`] are.
pub const ORDER_AMPLITUDE_CONVENTION: &str = "peak amplitude of the one-sided order spectrum, \
     window gain corrected: an order component of amplitude A reads A";

/// [`ORDER_AMPLITUDE_CONVENTION`], with the reference to the top speed when the amplitudes are
/// referred to it.
fn convention(order: &OrderOptions, top_rpm: f64) -> String {
    if order.speed_power > 0.0 {
        format!(
            "{ORDER_AMPLITUDE_CONVENTION}, referred to the top speed of {top_rpm:.1} rpm: each \
             sample multiplied by (top speed / speed)^{}, samples below {} of the top speed left \
             out",
            crate::error::brief(order.speed_power),
            crate::error::brief(order.min_speed_fraction)
        )
    } else {
        ORDER_AMPLITUDE_CONVENTION.to_string()
    }
}

/// The result of an order analysis, as `hdvib orders --json` prints it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrderReport {
    /// Reduction ratio `i` (`fn / |f|`).
    pub ratio: f64,
    /// The output's order `1 / i`: the spacing of the sidebands.
    pub output_order: f64,
    /// Revolutions of the input shaft in the resampled record.
    pub revolutions: f64,
    /// Samples per revolution of the angle grid.
    pub samples_per_rev: usize,
    /// Highest order analysed.
    pub max_order: f64,
    /// Lowest input speed over the record, rpm.
    pub min_rpm: f64,
    /// Highest input speed over the record, rpm.
    pub max_rpm: f64,
    /// Matching tolerance, orders.
    pub tolerance_order: f64,
    /// The motion followed: `"monotone"` (the whole record), `"forward"` or `"reverse"` (one
    /// direction's strokes, joined; see [`resample_to_angle`]).
    pub direction: String,
    /// The power `P` of the speed the amplitudes are referred to the top speed by (see
    /// [`OrderOptions::speed_power`]); 0: as recorded.
    pub speed_power: f64,
    /// Peaks matched to lines, by predicted order.
    pub matched: Vec<OrderMatch>,
    /// Peaks matching no line, strongest first.
    pub unmatched: Vec<OrderUnmatched>,
    /// The unit of the amplitudes, where the caller knows it.
    pub amplitude_unit: Option<String>,
    /// What the amplitudes are ([`ORDER_AMPLITUDE_CONVENTION`]).
    pub amplitude_convention: String,
}

/// An order analysis: the report, and what it was made from.
#[derive(Debug, Clone)]
pub struct OrderAnalysis {
    /// The report.
    pub report: OrderReport,
    /// The record resampled to uniform angle.
    pub resampled: AngleSignal,
    /// Its order spectrum (frequencies are orders; see [`order_spectrum`]).
    pub spectrum: Spectrum,
    /// The spectrum's peaks (default peak options; `frequency` is the order).
    pub peaks: Vec<Peak>,
    /// The lines matched against, in orders (`hz` is the order).
    pub lines: FeatureSet,
}

/// Order analysis of the record `x` (at `sample_rate` Hz) with the input shaft's angle `angle`
/// (rad, at every sample, monotone): resampled to uniform angle ([`resample_to_angle`]), its
/// order spectrum ([`order_spectrum`]) and peaks ([`find_peaks`], default options), matched to
/// the drive's lines in orders ([`order_lines`], carriers of even `n` up to the highest order,
/// [`match_orders`]). Refuses a record too short to resolve the sidebands `1 / i` apart.
pub fn analyze_orders(
    x: &[f64],
    angle: &[f64],
    sample_rate: f64,
    options: &OrderAnalysisOptions,
) -> Result<OrderAnalysis, OrderError> {
    check_teeth(options.teeth)?;
    let features = FeatureOptions {
        max_order: options.order.max_order.clamp(0.0, 1e6) as u32,
        sidebands: options.sidebands,
        mesh_harmonics: 2,
    };
    features.validate().map_err(AnalysisError::from)?;
    if let Some(t) = options.tolerance {
        if !(t.is_finite() && t > 0.0) {
            return Err(AnalysisError::Option {
                option: "tolerance_order",
                value: crate::error::number(t),
                expected: "must be a positive number of orders",
            }
            .into());
        }
    }
    let resampled = resample_to_angle(x, angle, sample_rate, &options.order)?;
    let lines = order_lines(options.teeth, options.fixed, features);
    let ratio = Kinematics::new(options.teeth.0, options.teeth.1, options.fixed, 1.0).ratio;
    let spacing = lines.output_hz;
    let spr = resampled.samples_per_rev as f64;
    let required = required_samples(options.window, spr, spacing)?;
    if resampled.samples.len() < required {
        return Err(OrderError::TooFewRevolutions {
            revolutions: resampled.revolutions(),
            spacing,
            required: required as f64 / spr,
        });
    }
    let spectrum = order_spectrum(&resampled, options.window)?;
    let peaks = find_peaks(&spectrum, &options.peaks);
    let tolerance = options.tolerance.unwrap_or(2.0 * spectrum.frequency_step);
    let (matched, unmatched) = match_orders(&peaks, &lines, tolerance);
    let report = OrderReport {
        ratio,
        output_order: spacing,
        revolutions: resampled.revolutions(),
        samples_per_rev: resampled.samples_per_rev,
        max_order: resampled.max_order,
        min_rpm: 60.0 * resampled.speed_range.0,
        max_rpm: 60.0 * resampled.speed_range.1,
        tolerance_order: tolerance,
        direction: options.order.direction.to_string(),
        speed_power: options.order.speed_power,
        matched,
        unmatched,
        amplitude_unit: None,
        amplitude_convention: convention(&options.order, 60.0 * resampled.speed_range.1),
    };
    Ok(OrderAnalysis {
        report,
        resampled,
        spectrum,
        peaks,
        lines,
    })
}
