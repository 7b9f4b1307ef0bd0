//! What the paper reports, as data: the experiments of Table 5, the spectral peaks of Sec. 6
//! (docs/model.md §8) and the rig's measured resonance (Fig. 22), for setting hdvib's results beside
//! them.
//!
//! The numbers are copied from the paper's text (Sec. 6.1-6.2); docs/model.md §8 notes that the paper
//! prints the third carrier family as "n fn − (n − 1) fc" twice, a typo for `n fn − (n + 1) fc`,
//! which its numbers confirm (197.53 = 4·50 − 5·0.495).

use serde::Serialize;

use crate::features::Family;
use crate::parameters::Preset;

/// One experiment of Table 5.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Experiment {
    /// The preset that models it.
    pub preset: Preset,
    /// Input speed, rpm.
    pub rpm: f64,
    /// Reduction ratio as printed, e.g. "101:1".
    pub ratio: &'static str,
    /// Input frequency fn as printed, Hz.
    pub input_hz: f64,
    /// Output frequency fc as printed, Hz.
    pub output_hz: f64,
    /// Modulation frequency the paper reads off the spectrum, Hz.
    pub modulation_hz: f64,
    /// Where the preset's tooth counts come from: the paper's text (Exp. 1 and 2, the drive of
    /// Sec. 5.1 and 6 with 200 and 202 teeth), or assumed (Exp. 3 and 4: Table 5 gives only
    /// the ratio, docs/model.md §11 assumes the usual two-tooth difference).
    pub teeth_source: &'static str,
    /// True when the paper does not give the tooth counts (Exp. 3 and 4).
    pub teeth_assumed: bool,
}

/// [`Experiment::teeth_source`] of Exp. 1 and 2.
const TEETH_GIVEN: &str = "paper Sec. 5.1 and 6 (200 and 202 teeth)";
/// [`Experiment::teeth_source`] of Exp. 3 and 4.
const TEETH_ASSUMED: &str =
    "assumed: Table 5 gives only the ratio; the usual two-tooth difference (docs/model.md §10)";

/// Table 5 (Sec. 6), with the modulation frequencies of Sec. 6.1-6.2.
pub const EXPERIMENTS: [Experiment; 4] = [
    Experiment {
        preset: Preset::Exp1,
        rpm: 3000.0,
        ratio: "101:1",
        input_hz: 50.00,
        output_hz: 0.4950,
        modulation_hz: 0.495,
        teeth_source: TEETH_GIVEN,
        teeth_assumed: false,
    },
    Experiment {
        preset: Preset::Exp2,
        rpm: 4000.0,
        ratio: "101:1",
        input_hz: 66.67,
        output_hz: 0.6601,
        modulation_hz: 0.66,
        teeth_source: TEETH_GIVEN,
        teeth_assumed: false,
    },
    Experiment {
        preset: Preset::Exp3,
        rpm: 3000.0,
        ratio: "51:1",
        input_hz: 50.00,
        output_hz: 0.9804,
        modulation_hz: 0.98,
        teeth_source: TEETH_ASSUMED,
        teeth_assumed: true,
    },
    Experiment {
        preset: Preset::Exp4,
        rpm: 3000.0,
        ratio: "121:1",
        input_hz: 50.00,
        output_hz: 0.4132,
        modulation_hz: 0.41,
        teeth_source: TEETH_ASSUMED,
        teeth_assumed: true,
    },
];

/// A spectral peak the paper reports from a measurement.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReportedPeak {
    /// The experiment.
    pub preset: Preset,
    /// Carrier family: `C0 = n fn`, `C− = n fn − (n − 1) fc`, `C+ = n fn − (n + 1) fc`.
    pub family: Family,
    /// Order n of fn.
    pub n: u32,
    /// Frequency as printed, Hz.
    pub hz: f64,
}

const fn peak(preset: Preset, family: Family, n: u32, hz: f64) -> ReportedPeak {
    ReportedPeak {
        preset,
        family,
        n,
        hz,
    }
}

/// The carrier peaks of Exp. 1 (Fig. 17) and Exp. 2 (Fig. 18). For Exp. 3 and 4 the paper says
/// only that the carriers are those of Exp. 1 (with modulation 0.98 and 0.41 Hz); they are not
/// repeated here.
pub const REPORTED_PEAKS: [ReportedPeak; 18] = {
    use Family::{CarrierInput as C0, CarrierMinus as Cm, CarrierPlus as Cp};
    use Preset::{Exp1, Exp2};
    [
        peak(Exp1, C0, 4, 200.05),
        peak(Exp1, Cm, 4, 198.52),
        peak(Exp1, Cp, 4, 197.53),
        peak(Exp1, C0, 8, 400.05),
        peak(Exp1, Cm, 8, 396.59),
        peak(Exp1, Cp, 8, 395.60),
        peak(Exp1, C0, 10, 500.05),
        peak(Exp1, Cm, 10, 495.60),
        peak(Exp1, Cp, 10, 494.61),
        peak(Exp2, C0, 4, 266.67),
        peak(Exp2, Cm, 4, 264.69),
        peak(Exp2, Cp, 4, 263.37),
        peak(Exp2, C0, 8, 533.33),
        peak(Exp2, Cm, 8, 528.75),
        peak(Exp2, Cp, 8, 527.43),
        peak(Exp2, C0, 10, 666.67),
        peak(Exp2, Cm, 10, 660.78),
        peak(Exp2, Cp, 10, 659.46),
    ]
};

/// Tolerance for comparing the reported peaks with nominal formulas, Hz: the printed peaks sit
/// up to 0.055 Hz off them (docs/model.md §8; `features`' tests check every one).
pub const PEAK_TOLERANCE_HZ: f64 = 0.06;

/// The resonance of the rig's measured frequency response (Fig. 22), Hz, near which the
/// measured sidebands swell (Fig. 21).
pub const RIG_RESONANCE_HZ: f64 = 1008.0;

/// The meshing frequency of Exp. 1 that the paper finds almost absent from the measurement, Hz.
pub const MESH_HZ_EXP1: f64 = 10_000.0;

/// Fig. 12 (Sec. 5.1, text): the equivalent stiffnesses of EFS-EC at 3000 rpm hold "direct
/// components and harmonics of seven orders whose fundamental frequency is twice the input
/// frequency" within this band, Hz.
pub const ROLLER_BAND_HZ: f64 = 700.0;

/// The number of even orders of fn the text of Sec. 5.1 counts in Fig. 12 below
/// [`ROLLER_BAND_HZ`].
pub const ROLLER_ORDERS_BELOW_BAND: u32 = 7;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_5_matches_the_presets_kinematics() {
        for e in EXPERIMENTS {
            let k = e.preset.config().kinematics();
            assert!((k.input_hz - e.input_hz).abs() < 0.005, "{e:?}");
            assert!((k.output_hz - e.output_hz).abs() < 5e-5, "{e:?}");
            assert!((k.output_hz - e.modulation_hz).abs() < 0.005, "{e:?}");
        }
    }
}
