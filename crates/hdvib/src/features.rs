//! The feature frequencies of a harmonic drive's vibration spectrum (docs/model.md §6, paper Sec. 4.3):
//! the carrier families at even orders of the input frequency, their sidebands at multiples of
//! the output frequency, the odd orders of fn, the output harmonics and the meshing frequency.
//!
//! ## Derivation
//! The installation errors enter the translational response through `e(t) = efc1 − efc2`
//! projected on the mesh direction `u = (cos ψ, sin ψ)`, `ψ = 2π fn t − αfc`. `e` holds odd
//! multiples of the frequencies at which the two eccentric parts turn relative to the wave
//! generator (Eq. 36-37); multiplying by `u` shifts each by `± fn` (Eq. 38).
//!
//! - Flexspline fixed (the paper's case): the eccentric EFS turns at `fn` relative to the wave,
//!   the eccentric CS at `fn − fc`. Odd multiples `m fn` shifted by `± fn` give `C0 = n fn`
//!   (n even); `m (fn − fc) ± fn` gives `n fn − (n − 1) fc` (`C−`, m = n − 1) and
//!   `n fn − (n + 1) fc` (`C+`, m = n + 1).
//! - Circular spline fixed: the CS is still, so the eccentric CS turns at `fn` relative to the
//!   wave and gives `C0 = n fn`; the EFS turns with the output at `fo` opposite to the input, i.e.
//!   at `fn + fo` relative to the wave, and gives `n fn + (n − 1) fo` (`C−`) and
//!   `n fn + (n + 1) fo` (`C+`). Both cases are `n fn − (n ∓ 1) f`, with `f` the *signed* output
//!   frequency (`+fc`, or `−fo`).
//!
//! The cyclic load modulates kfc(t) at multiples of the output frequency (Eq. 8, 34), which puts
//! sidebands `± k |f|` on every carrier (`k` = 1..K). The output harmonics `k |f|` are the `n = 0`
//! members of the families. Odd orders of fn are absent from a centrosymmetric drive (the paper
//! blames measured ones on imperfect centrosymmetry), and so is the meshing frequency (the
//! stiffness has no tooth-passing term); both are listed so that an analysis can look for them.

use serde::{Deserialize, Serialize};

use crate::kinematics::Kinematics;

/// A family of feature lines.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Family {
    /// `n fn`, n even, with sidebands `+ k |f|`.
    #[serde(rename = "C0")]
    CarrierInput,
    /// `n fn − (n − 1) f`, n even, with sidebands.
    #[serde(rename = "C-")]
    CarrierMinus,
    /// `n fn − (n + 1) f`, n even, with sidebands.
    #[serde(rename = "C+")]
    CarrierPlus,
    /// `n fn`, n odd: the signature of imperfect centrosymmetry.
    #[serde(rename = "odd")]
    OddOrder,
    /// `k |f|`: the output frequency and its harmonics.
    #[serde(rename = "fc")]
    OutputHarmonic,
    /// `k fm`: the meshing (tooth-passing) frequency and its harmonics.
    #[serde(rename = "mesh")]
    Mesh,
    /// A tooth defect passing the meshing zones, `n · 2 (fn − f_part)`, with sidebands `± k fn`
    /// (the mesh direction's rotation; docs/model.md §13.5).
    #[serde(rename = "tooth")]
    ToothPass,
    /// A flexspline crack passing the zones and the loaded rollers, `n · 2 (fn − f_flexspline)`,
    /// with sidebands `± k fn`.
    #[serde(rename = "crack")]
    CrackPass,
    /// The ball pass frequency of the bearing's outer race, `n · BPFO`, with sidebands at the
    /// load zone's passing `± k · 2 (fn − f_flexspline)`.
    #[serde(rename = "BPFO")]
    Bpfo,
    /// The ball pass frequency of the inner race, `n · BPFI`, with sidebands `± k fn` (the defect
    /// turns with the cam).
    #[serde(rename = "BPFI")]
    Bpfi,
    /// A ball defect striking both races, `n · 2 BSF`, with sidebands at the cage's speed
    /// relative to the cam `± k fcage`.
    #[serde(rename = "BSF")]
    Bsf,
    /// The cage's speed relative to the cam (the wave), `n fcage`.
    #[serde(rename = "cage")]
    Cage,
}

impl Family {
    /// The short name used in tables and JSON: `C0`, `C-`, `C+`, `odd`, `fc`, `mesh`.
    pub fn name(self) -> &'static str {
        match self {
            Family::CarrierInput => "C0",
            Family::CarrierMinus => "C-",
            Family::CarrierPlus => "C+",
            Family::OddOrder => "odd",
            Family::OutputHarmonic => "fc",
            Family::Mesh => "mesh",
            Family::ToothPass => "tooth",
            Family::CrackPass => "crack",
            Family::Bpfo => "BPFO",
            Family::Bpfi => "BPFI",
            Family::Bsf => "BSF",
            Family::Cage => "cage",
        }
    }

    /// Whether it is a fault's family (docs/model.md §13.5).
    pub fn is_fault(self) -> bool {
        matches!(
            self,
            Family::ToothPass
                | Family::CrackPass
                | Family::Bpfo
                | Family::Bpfi
                | Family::Bsf
                | Family::Cage
        )
    }
}

/// One feature line.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FeatureLine {
    /// Its family.
    pub family: Family,
    /// Order of fn (carriers, odd orders), of the output frequency (`fc` family) or of the
    /// meshing frequency (`mesh`).
    pub n: u32,
    /// Sideband index: the line is the carrier `+ k |f|` (0 for the carrier itself).
    pub k: i32,
    /// Frequency, Hz.
    pub hz: f64,
}

/// What to list.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FeatureOptions {
    /// Highest order n of fn for the carriers and the odd orders (default 10).
    pub max_order: u32,
    /// Sidebands `k = −K..=K` around each carrier, and output harmonics `1..=K` (default 4).
    pub sidebands: u32,
    /// Harmonics of the meshing frequency (default 2).
    pub mesh_harmonics: u32,
}

/// Most lines a feature set may hold: far more than any spectrum resolves, and little memory.
pub const MAX_LINES: f64 = 1e6;

/// Feature options that would list too many lines.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "orders {max_order}, sidebands {sidebands} and mesh harmonics {mesh_harmonics} would list \
     about {} lines, more than the limit of {}; lower the orders or the sidebands",
    crate::error::approx(*lines),
    crate::error::number(MAX_LINES)
)]
pub struct FeatureError {
    /// The options' highest order.
    pub max_order: u32,
    /// Their sidebands.
    pub sidebands: u32,
    /// Their mesh harmonics.
    pub mesh_harmonics: u32,
    /// The lines they would list.
    pub lines: f64,
}

/// Fault families that would list too many lines: every fault frequency's harmonics, each with
/// its sidebands and beat, `frequencies × harmonics × (2 sidebands + 2)`, more than
/// [`MAX_LINES`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "fault harmonics {harmonics} and fault sidebands {sidebands} of {frequencies} fault \
     frequencies would list about {} lines, more than the limit of {}: frequencies × harmonics × \
     (2 sidebands + 2) must be at most {}; lower --fault-harmonics or --fault-sidebands",
    crate::error::approx(*lines),
    crate::error::number(MAX_LINES),
    crate::error::number(MAX_LINES)
)]
pub struct FaultLinesError {
    /// The fault frequencies that head a family.
    pub frequencies: usize,
    /// Harmonics of each.
    pub harmonics: u32,
    /// Sidebands of each harmonic.
    pub sidebands: u32,
    /// The lines they would list, at most.
    pub lines: f64,
}

/// The names of the fault frequencies that head a family of [`fault_lines`] (the others, the
/// load zone's passing, only modulate).
pub const FAMILY_FREQUENCIES: [&str; 6] =
    ["tooth_pass", "crack_pass", "bpfo", "bpfi", "bsf", "cage"];

/// The most lines [`fault_lines`] lists for `faults` with `harmonics` and `sidebands`:
/// `frequencies × harmonics × (2 sidebands + 2)` (each harmonic's sidebands, itself and its beat),
/// refused above [`MAX_LINES`] before anything is allocated.
pub fn check_fault_lines(
    faults: &[FaultFrequency],
    harmonics: u32,
    sidebands: u32,
) -> Result<f64, FaultLinesError> {
    let frequencies = faults
        .iter()
        .filter(|f| FAMILY_FREQUENCIES.contains(&f.name.as_str()))
        .count();
    let lines = frequencies as f64 * f64::from(harmonics) * (2.0 * f64::from(sidebands) + 2.0);
    if lines > MAX_LINES {
        return Err(FaultLinesError {
            frequencies,
            harmonics,
            sidebands,
            lines,
        });
    }
    Ok(lines)
}

impl FeatureOptions {
    /// The number of lines these options list, about (before lines at or below 0 Hz are left out).
    pub fn line_count(&self) -> f64 {
        let even = f64::from(self.max_order / 2);
        let odd = f64::from(self.max_order.div_ceil(2));
        let k = f64::from(self.sidebands);
        3.0 * even * (2.0 * k + 1.0) + odd + k + f64::from(self.mesh_harmonics)
    }

    /// Refuses options that would list more than [`MAX_LINES`] lines.
    pub fn validate(&self) -> Result<(), FeatureError> {
        let lines = self.line_count();
        if lines > MAX_LINES {
            return Err(FeatureError {
                max_order: self.max_order,
                sidebands: self.sidebands,
                mesh_harmonics: self.mesh_harmonics,
                lines,
            });
        }
        Ok(())
    }
}

impl Default for FeatureOptions {
    fn default() -> Self {
        FeatureOptions {
            max_order: 10,
            sidebands: 4,
            mesh_harmonics: 2,
        }
    }
}

/// The feature lines of a drive at one speed, in the JSON shape of `hdvib features --json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FeatureSet {
    /// Input frequency fn, Hz.
    #[serde(rename = "fn")]
    pub input_hz: f64,
    /// Output frequency |f|, Hz (fc with the flexspline fixed, fo with the circular spline fixed).
    #[serde(rename = "fc")]
    pub output_hz: f64,
    /// Meshing frequency, Hz.
    pub mesh_hz: f64,
    /// The lines, by family, then order, then sideband.
    pub lines: Vec<FeatureLine>,
}

/// The feature lines of a drive with kinematics `k` (see the module docs for the derivation).
/// Lines at or below 0 Hz are left out.
pub fn feature_lines(k: &Kinematics, options: FeatureOptions) -> FeatureSet {
    let f_in = k.input_hz;
    let f_out = k.output_hz;
    let signed_out = if k.output_same_direction {
        f_out
    } else {
        -f_out
    };
    let kk = options.sidebands as i32;
    let mut lines = Vec::new();
    // C0 = n fn; C∓ = n fn − (n ∓ 1) f with f the signed output frequency.
    let carriers = [
        (Family::CarrierInput, None),
        (Family::CarrierMinus, Some(-1.0)),
        (Family::CarrierPlus, Some(1.0)),
    ];
    for (family, shift) in carriers {
        for n in (2..=options.max_order).step_by(2) {
            let n_hz = n as f64 * f_in;
            let carrier = shift.map_or(n_hz, |s| n_hz - (n as f64 + s) * signed_out);
            for k in -kk..=kk {
                let hz = carrier + k as f64 * f_out;
                if hz > 0.0 {
                    lines.push(FeatureLine { family, n, k, hz });
                }
            }
        }
    }
    for n in (1..=options.max_order).step_by(2) {
        lines.push(FeatureLine {
            family: Family::OddOrder,
            n,
            k: 0,
            hz: n as f64 * f_in,
        });
    }
    for n in 1..=options.sidebands {
        lines.push(FeatureLine {
            family: Family::OutputHarmonic,
            n,
            k: 0,
            hz: n as f64 * f_out,
        });
    }
    for n in 1..=options.mesh_harmonics {
        lines.push(FeatureLine {
            family: Family::Mesh,
            n,
            k: 0,
            hz: n as f64 * k.mesh_hz,
        });
    }
    FeatureSet {
        input_hz: f_in,
        output_hz: f_out,
        mesh_hz: k.mesh_hz,
        lines,
    }
}

/// One characteristic frequency of a fault, Hz (docs/model.md §13.5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FaultFrequency {
    /// Index of the fault in the `[[faults]]` list.
    pub fault: usize,
    /// Its kind: `tooth`, `crack`, `bearing`.
    pub kind: String,
    /// What the frequency is: `tooth_pass` (a zone meets the defect: `2 (fn − f_part)`),
    /// `crack_pass` (likewise for the crack), `bpfo`, `bpfi`, `bsf`, `cage` (relative to the cam),
    /// and the modulation `load_zone` (the elliptical load zone passing the defect).
    pub name: String,
    /// Frequency, Hz.
    pub hz: f64,
}

/// The lines of the faults whose characteristic frequencies are `faults`
/// (`faults::fault_frequencies`) on a drive turning at `input_hz`: harmonics
/// `n = 1..=harmonics` of each, with sidebands `k = −sidebands..=sidebands` of its modulation
/// (see [`Family`]); a sideband below 0 Hz is listed at `|hz|` (a real signal's line at `−f` is
/// its line at `f`), one at 0 Hz is left out. Each harmonic's sideband nearest 0 Hz,
/// `k = −round(n f / f_mod)`, is listed as well when it lies beyond `±sidebands` (and
/// `sidebands > 0`: without sidebands only the harmonics are listed): impulses at the
/// rate `f` that a window repeating at `f_mod` lets through make every line `n f + k f_mod`, and
/// when the window has sharp edges (a ball crossing the load zone's edge, docs/model.md §13.3)
/// the strongest envelope line is this slow beat of the impulses' phase against the window.
pub fn fault_lines(
    faults: &[FaultFrequency],
    input_hz: f64,
    harmonics: u32,
    sidebands: u32,
) -> Vec<FeatureLine> {
    let find = |fault: usize, name: &str| {
        faults
            .iter()
            .find(|f| f.fault == fault && f.name == name)
            .map(|f| f.hz)
    };
    let mut lines = Vec::new();
    for f in faults {
        let (family, fundamental, modulation) = match f.name.as_str() {
            "tooth_pass" => (Family::ToothPass, f.hz, input_hz),
            "crack_pass" => (Family::CrackPass, f.hz, input_hz),
            "bpfo" => (
                Family::Bpfo,
                f.hz,
                find(f.fault, "load_zone").unwrap_or(0.0),
            ),
            "bpfi" => (Family::Bpfi, f.hz, input_hz),
            "bsf" => (
                Family::Bsf,
                2.0 * f.hz,
                find(f.fault, "cage").unwrap_or(0.0),
            ),
            "cage" => (Family::Cage, f.hz, 0.0),
            _ => continue,
        };
        let kk = if modulation > 0.0 {
            sidebands as i32
        } else {
            0
        };
        for n in 1..=harmonics {
            let carrier = f64::from(n) * fundamental;
            // The sideband nearest 0 Hz, the harmonic's beat against the modulation, listed too
            // when it lies beyond the others (see the docs above).
            let beat = if modulation > 0.0 && carrier / modulation < 1e6 {
                Some(-(carrier / modulation).round() as i32).filter(|k| kk > 0 && k.abs() > kk)
            } else {
                None
            };
            for k in (-kk..=kk).chain(beat) {
                // A sideband below 0 Hz folds: cos(−2π f t) = cos(2π f t).
                let hz = (carrier + f64::from(k) * modulation).abs();
                if hz > 0.0 {
                    lines.push(FeatureLine { family, n, k, hz });
                }
            }
        }
    }
    lines
}

impl FeatureSet {
    /// This set with `lines` added (the faults' lines, [`fault_lines`]).
    pub fn with_lines(mut self, lines: Vec<FeatureLine>) -> Self {
        self.lines.extend(lines);
        self
    }

    /// The line of `family` with order `n` and sideband `k`, if listed.
    pub fn find(&self, family: Family, n: u32, k: i32) -> Option<&FeatureLine> {
        self.lines
            .iter()
            .find(|l| l.family == family && l.n == n && l.k == k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::FixedPart;

    fn set(rpm: f64, nf: u32, nc: u32, fixed: FixedPart) -> FeatureSet {
        feature_lines(
            &Kinematics::new(nf, nc, fixed, rpm / 60.0),
            FeatureOptions::default(),
        )
    }

    /// docs/model.md §8: the paper's reported peaks lie within 0.06 Hz of the nominal carriers.
    #[test]
    fn reproduces_the_nominal_carriers_of_table5() {
        for p in crate::paper::REPORTED_PEAKS {
            let s = feature_lines(&p.preset.config().kinematics(), FeatureOptions::default());
            let line = s.find(p.family, p.n, 0).unwrap();
            assert!(
                (line.hz - p.hz).abs() <= crate::paper::PEAK_TOLERANCE_HZ,
                "{} {} n = {}: {} vs paper {}",
                p.preset.name(),
                p.family.name(),
                p.n,
                line.hz,
                p.hz
            );
        }
        // Exact nominal values for Exp. 1: 4 fn − 3 fc and 4 fn − 5 fc, fc = 50·2/202.
        let s = set(3000.0, 200, 202, FixedPart::Flexspline);
        let fc = 100.0 / 202.0;
        assert_eq!(
            s.find(Family::CarrierMinus, 4, 0).unwrap().hz,
            200.0 - 3.0 * fc
        );
        assert_eq!(
            s.find(Family::CarrierPlus, 4, 0).unwrap().hz,
            200.0 - 5.0 * fc
        );
        assert_eq!(
            s.find(Family::CarrierInput, 8, 2).unwrap().hz,
            400.0 + 2.0 * fc
        );
        assert_eq!(s.mesh_hz, 10_000.0);
        // Exp. 3 and 4: the same carriers of fn, modulation 0.98 and 0.41 Hz.
        for (nf, nc, fc) in [(100, 102, 0.9804), (240, 242, 0.4132)] {
            let s = set(3000.0, nf, nc, FixedPart::Flexspline);
            assert!((s.output_hz - fc).abs() < 1e-4);
            assert_eq!(s.find(Family::CarrierInput, 4, 0).unwrap().hz, 200.0);
        }
    }

    /// Independent construction: odd multiples of each eccentric part's relative frequency,
    /// shifted by ± fn, are exactly the carrier families, for both arrangements.
    #[test]
    fn carriers_equal_the_convolution_of_the_error_lines_with_the_mesh_rotation() {
        for fixed in [FixedPart::Flexspline, FixedPart::CircularSpline] {
            let k = Kinematics::new(200, 202, fixed, 50.0);
            let (f_in, f_out) = (k.input_hz, k.output_hz);
            // Relative rotation frequencies of the eccentric EFS and CS seen by the wave.
            let (efs, cs) = match fixed {
                FixedPart::Flexspline => (f_in, f_in - f_out),
                FixedPart::CircularSpline => (f_in + f_out, f_in),
            };
            let mut constructed: Vec<f64> = Vec::new();
            for m in (1..=11).step_by(2) {
                for base in [efs, cs] {
                    for shift in [-f_in, f_in] {
                        let hz = m as f64 * base + shift;
                        if hz > 1.0 && hz < 10.5 * f_in {
                            constructed.push(hz);
                        }
                    }
                }
            }
            let s = feature_lines(
                &k,
                FeatureOptions {
                    max_order: 10,
                    sidebands: 0,
                    mesh_harmonics: 0,
                },
            );
            let mut carriers: Vec<f64> = s
                .lines
                .iter()
                .filter(|l| {
                    matches!(
                        l.family,
                        Family::CarrierInput | Family::CarrierMinus | Family::CarrierPlus
                    )
                })
                .map(|l| l.hz)
                .collect();
            let sort = |v: &mut Vec<f64>| {
                v.sort_by(f64::total_cmp);
                v.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
            };
            sort(&mut constructed);
            sort(&mut carriers);
            assert_eq!(
                constructed.len(),
                carriers.len(),
                "{fixed:?}: {constructed:?} vs {carriers:?}"
            );
            for (a, b) in constructed.iter().zip(&carriers) {
                assert!((a - b).abs() < 1e-9, "{fixed:?}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn sidebands_odd_orders_output_and_mesh_lines() {
        let s = set(3000.0, 200, 202, FixedPart::Flexspline);
        let fc = s.output_hz;
        for k in -4..=4 {
            let l = s.find(Family::CarrierPlus, 10, k).unwrap();
            assert!((l.hz - (500.0 - 11.0 * fc + k as f64 * fc)).abs() < 1e-12);
        }
        assert!(s.find(Family::CarrierInput, 4, 5).is_none());
        assert_eq!(s.find(Family::OddOrder, 3, 0).unwrap().hz, 150.0);
        assert!((s.find(Family::OutputHarmonic, 2, 0).unwrap().hz - 2.0 * fc).abs() < 1e-15);
        assert_eq!(s.find(Family::Mesh, 2, 0).unwrap().hz, 20_000.0);
        let cs = set(3000.0, 200, 202, FixedPart::CircularSpline);
        assert_eq!(cs.mesh_hz, 10_100.0);
        assert!(
            (cs.find(Family::CarrierMinus, 4, 0).unwrap().hz - (200.0 + 3.0 * 0.5)).abs() < 1e-12
        );
        let json = serde_json::to_value(&s).unwrap();
        assert_eq!(json["fn"], 50.0);
        assert_eq!(json["lines"][0]["family"], "C0");
    }

    /// 64 outer-race faults (each with its BPFO and the load zone's passing that modulates it)
    /// and a ball fault.
    fn many_faults(count: usize) -> Vec<FaultFrequency> {
        let f = |fault: usize, name: &str, hz: f64| FaultFrequency {
            fault,
            kind: "bearing".into(),
            name: name.into(),
            hz,
        };
        let mut out = Vec::new();
        for i in 0..count {
            out.push(f(i, "bpfo", 5.3 + 0.01 * i as f64));
            out.push(f(i, "load_zone", 2.0));
        }
        out.extend([f(count, "bsf", 2.85), f(count, "cage", 0.27)]);
        out
    }

    #[test]
    fn the_product_of_faults_harmonics_and_sidebands_is_bounded_before_listing() {
        // Each flag within its limit of 1000, 64 faults: 66 families × 1000 × 2002 lines (3.2 GB
        // of lines once), refused by the count alone.
        let e = check_fault_lines(&many_faults(64), 1000, 1000).unwrap_err();
        assert_eq!(e.frequencies, 66);
        assert_eq!(
            e.to_string(),
            "fault harmonics 1000 and fault sidebands 1000 of 66 fault frequencies would list \
             about 1.32e8 lines, more than the limit of 1e6: frequencies × harmonics × \
             (2 sidebands + 2) must be at most 1e6; lower --fault-harmonics or --fault-sidebands"
        );
        // The defaults pass, and the count bounds what is listed.
        for (faults, h, k) in [(64, 5, 6), (3, 40, 30), (0, 100, 1000), (1, 1000, 100)] {
            let frequencies = many_faults(faults);
            let bound = check_fault_lines(&frequencies, h, k).unwrap();
            let listed = fault_lines(&frequencies, 50.0, h, k).len() as f64;
            assert!(
                listed <= bound && bound <= MAX_LINES,
                "{faults} {h} {k}: {listed} {bound}"
            );
        }
    }

    #[test]
    fn fault_families_list_each_harmonic_s_beat_against_its_modulation() {
        // exp1's ball defect: strikes at 2 BSF = 571.287 Hz, the cage at 27.1715 Hz relative to
        // the cam; 2 BSF − 21 · 27.1715 = 0.685 Hz, 4 BSF − 42 · 27.1715 = 1.370 Hz.
        let (bsf, cage) = (285.643_593_2, 27.171_532_8);
        let faults = [
            FaultFrequency {
                fault: 0,
                kind: "bearing".into(),
                name: "bsf".into(),
                hz: bsf,
            },
            FaultFrequency {
                fault: 0,
                kind: "bearing".into(),
                name: "cage".into(),
                hz: cage,
            },
        ];
        let lines = fault_lines(&faults, 50.0, 2, 6);
        let find = |n: u32, k: i32| {
            lines
                .iter()
                .find(|l| l.family == Family::Bsf && l.n == n && l.k == k)
                .map(|l| l.hz)
        };
        assert!((find(1, -21).unwrap() - (2.0 * bsf - 21.0 * cage)).abs() < 1e-12);
        assert!((find(2, -42).unwrap() - 1.369_993).abs() < 1e-5);
        // Each harmonic: 13 sidebands and its beat; the cage's harmonics have no modulation.
        let bsf_lines = lines.iter().filter(|l| l.family == Family::Bsf).count();
        assert_eq!(bsf_lines, 2 * (13 + 1));
        assert_eq!(lines.iter().filter(|l| l.family == Family::Cage).count(), 2);
        // Without sidebands, no beat; with enough of them, the beat is one of them (not twice).
        assert!(fault_lines(&faults, 50.0, 2, 0).iter().all(|l| l.k == 0));
        let wide = fault_lines(&faults, 50.0, 1, 30);
        assert_eq!(
            wide.iter()
                .filter(|l| l.family == Family::Bsf && l.k == -21)
                .count(),
            1
        );
        assert_eq!(wide.iter().filter(|l| l.family == Family::Bsf).count(), 61);
    }
}
