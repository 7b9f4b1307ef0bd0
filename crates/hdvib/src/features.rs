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
    /// A tooth defect passing the meshing zones, `n · 2 (fn − f_part)` (relative to its part):
    /// so in the torsions; in the translations and the housing sensor shifted by the part's
    /// speed, `± f_part` (docs/model.md §13.5).
    #[serde(rename = "tooth")]
    ToothPass,
    /// A flexspline crack passing the zones and the loaded rollers, `n · 2 (fn − f_flexspline)`,
    /// shifted in the translations by `± f_flexspline` as a flexspline tooth's.
    #[serde(rename = "crack")]
    CrackPass,
    /// The ball pass frequency of the bearing's outer race, `n · BPFO`, with sidebands at the
    /// load zone's passing `k · 2 (fn − f_flexspline)`, `|k| ≤ 4`, shifted by the flexspline's
    /// speed (`m`).
    #[serde(rename = "BPFO")]
    Bpfo,
    /// The ball pass frequency of the inner race, `n · BPFI` (the defect stays in its place of
    /// the load zone), shifted by the cam's speed: `± fn` in a spectrum, `0, ± 2 fn` in an
    /// envelope (`m`).
    #[serde(rename = "BPFI")]
    Bpfi,
    /// A ball defect striking both races, `n · 2 BSF`, with sidebands at the ball's passing of
    /// the load zones `k · 2 (fi − fcage)`, `|k| ≤ 4`, shifted by the cage's speed against the
    /// housing (`m`).
    #[serde(rename = "BSF")]
    Bsf,
    /// A ball passing the load zones: even orders `n` of the cage's speed against the cam
    /// `fi − fcage`, shifted in an envelope by `0, ± 2 fcage` (the cage against the housing),
    /// and `2 fcage` itself (n = 0).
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
    /// Sideband index: the line is the carrier `+ k |f|` (0 for the carrier itself); for a
    /// fault's family, `+ k` times its modulation (docs/model.md §13.5).
    pub k: i32,
    /// Order of the rotation against the housing of where a fault's force acts: the line is
    /// shifted by `m` times that speed (docs/model.md §13.5; 0 for every other line, and then
    /// not in the JSON).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub m: i32,
    /// Frequency, Hz.
    pub hz: f64,
    /// Which channels and analyses show the line (a fault's line; [`SeenIn::Any`], the
    /// default, is not in the JSON).
    #[serde(default, skip_serializing_if = "SeenIn::is_any")]
    pub seen_in: SeenIn,
}

/// Whether `m` is 0 (for serde's `skip_serializing_if`).
pub(crate) fn is_zero(m: &i32) -> bool {
    *m == 0
}

/// Which channels, and which analysis of them, show a line (docs/model.md §13.5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SeenIn {
    /// Every channel, in its spectrum and its envelope spectrum (the drive's families).
    #[default]
    Any,
    /// The translations (`xw` … `yc`, in the housing frame) and the housing sensor
    /// (`sensor.acc`), in their spectra and envelope spectra.
    Translation,
    /// The torsions (`tw`, `tf`, `tc`).
    Torsion,
    /// The spectrum (not the envelope) of a translation or the housing sensor.
    TranslationSpectrum,
    /// The envelope spectrum of a translation or the housing sensor.
    TranslationEnvelope,
}

/// What a channel measures, as far as a fault's lines are concerned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChannelKind {
    /// A translation in the housing frame (`x*`, `y*`) or the housing sensor (`sensor.acc`).
    Translation,
    /// A torsion (`tw`, `tf`, `tc`).
    Torsion,
}

impl ChannelKind {
    /// The kind of the channel named `name` (`yf.acc`, `tc.vel`, `sensor.acc`, …); `None` for
    /// a name that is neither (a WAV file's channel, `w.speed`, …): then every line is kept.
    pub fn of_name(name: &str) -> Option<ChannelKind> {
        let dof = name.split('.').next().unwrap_or_default();
        match dof {
            "xw" | "yw" | "xf" | "yf" | "xc" | "yc" | "sensor" => Some(ChannelKind::Translation),
            "tw" | "tf" | "tc" => Some(ChannelKind::Torsion),
            _ => None,
        }
    }
}

impl SeenIn {
    /// Whether it is [`SeenIn::Any`].
    pub fn is_any(&self) -> bool {
        *self == SeenIn::Any
    }

    /// Whether a line seen so shows in a channel of kind `channel` (`None`: unknown, every
    /// kind), in its envelope spectrum if `envelope`, else in its spectrum.
    pub fn shows_in(self, channel: Option<ChannelKind>, envelope: bool) -> bool {
        let translation = channel != Some(ChannelKind::Torsion);
        let torsion = channel != Some(ChannelKind::Translation);
        match self {
            SeenIn::Any => true,
            SeenIn::Translation => translation,
            SeenIn::Torsion => torsion,
            SeenIn::TranslationSpectrum => translation && !envelope,
            SeenIn::TranslationEnvelope => translation && envelope,
        }
    }

    /// Its name in tables: `any`, `translation`, `torsion`, `translation spectrum`,
    /// `translation envelope`.
    pub fn name(self) -> &'static str {
        match self {
            SeenIn::Any => "any",
            SeenIn::Translation => "translation",
            SeenIn::Torsion => "torsion",
            SeenIn::TranslationSpectrum => "translation spectrum",
            SeenIn::TranslationEnvelope => "translation envelope",
        }
    }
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
/// at most [`lines_per_harmonic`] lines, `frequencies × harmonics × 5 (2 min(sidebands, 4) + 1)`,
/// more than [`MAX_LINES`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "fault harmonics {harmonics} and fault sidebands {sidebands} of {frequencies} fault \
     frequencies would list about {} lines, more than the limit of {}: frequencies × harmonics × \
     5 (2 min(sidebands, {ZONE_ORDERS}) + 1) must be at most {}; lower --fault-harmonics or \
     --fault-sidebands",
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
/// load zone's passing and the rotation of the force's direction, only modulate).
pub const FAMILY_FREQUENCIES: [&str; 6] =
    ["tooth_pass", "crack_pass", "bpfo", "bpfi", "bsf", "cage"];

/// The orders of the load zone's passing that a bearing defect's lines carry, at most
/// (docs/model.md §13.5): the loaded rollers' share of the ring, as the Hertzian loss weighs it
/// (`√Δρ⁺` over the elliptical deflection), has its orders 1-4 at 1, 0.33, 0.11, 0.12 of the
/// first and every higher one below 0.07 (exp1); the `--fault-sidebands` cap is applied on top.
pub const ZONE_ORDERS: u32 = 4;

/// The most lines one harmonic of a fault family lists with `sidebands`:
/// `5 (2 min(sidebands, ZONE_ORDERS) + 1)` (the sidebands of the load zone, each shifted by the
/// force's rotation twice in the spectrum and three times in the envelope).
pub fn lines_per_harmonic(sidebands: u32) -> f64 {
    5.0 * (2.0 * f64::from(sidebands.min(ZONE_ORDERS)) + 1.0)
}

/// The most lines [`fault_lines`] lists for `faults` with `harmonics` and `sidebands`:
/// `frequencies × harmonics × lines_per_harmonic(sidebands)`, refused above [`MAX_LINES`] before
/// anything is allocated.
pub fn check_fault_lines(
    faults: &[FaultFrequency],
    harmonics: u32,
    sidebands: u32,
) -> Result<f64, FaultLinesError> {
    let frequencies = faults
        .iter()
        .filter(|f| FAMILY_FREQUENCIES.contains(&f.name.as_str()))
        .count();
    let lines = frequencies as f64 * f64::from(harmonics) * lines_per_harmonic(sidebands);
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
                    lines.push(FeatureLine {
                        family,
                        n,
                        k,
                        m: 0,
                        hz,
                        seen_in: SeenIn::Any,
                    });
                }
            }
        }
    }
    for n in (1..=options.max_order).step_by(2) {
        lines.push(FeatureLine {
            family: Family::OddOrder,
            n,
            k: 0,
            m: 0,
            hz: n as f64 * f_in,
            seen_in: SeenIn::Any,
        });
    }
    for n in 1..=options.sidebands {
        lines.push(FeatureLine {
            family: Family::OutputHarmonic,
            n,
            k: 0,
            m: 0,
            hz: n as f64 * f_out,
            seen_in: SeenIn::Any,
        });
    }
    for n in 1..=options.mesh_harmonics {
        lines.push(FeatureLine {
            family: Family::Mesh,
            n,
            k: 0,
            m: 0,
            hz: n as f64 * k.mesh_hz,
            seen_in: SeenIn::Any,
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
    /// What the frequency is: `tooth_pass` (a zone meets the defect: `2 |fn − f_part|`, relative
    /// to the defective part), `crack_pass` (likewise for the crack), `bpfo`, `bpfi`, `bsf`,
    /// `cage` (the cage against the cam, `|fi − fcage|`), and the modulations: `load_zone` (the
    /// load zone passing the defect, or a ball passing the load zones) and `rotation` (the speed
    /// against the housing of where the defect's force acts: its part's, 0 if fixed; a ball's
    /// cage `fcage`).
    pub name: String,
    /// Frequency, Hz.
    pub hz: f64,
}

/// The lines of the faults whose characteristic frequencies are `faults`
/// (`faults::fault_frequencies`): harmonics `n = 1..=harmonics` of each family's frequency `F`,
/// with the lines its physics gives (docs/model.md §13.5), each tagged with where it shows
/// ([`SeenIn`]):
///
/// - `tooth`, `crack` (a defect on a part that the wave passes at `fr`, `F = 2 fr`): in the
///   torsions `n F`; in the translations and the housing sensor `n F ± fP` (`k = ±1`, `fP` the
///   part's speed against the housing), one line `n F` when the part is fixed;
/// - `BPFO`, `BSF`: `n F + k M` with the load zone's passing `M`, `|k| ≤ min(sidebands,`
///   [`ZONE_ORDERS`]`)`; `BPFI` (a defect that stays in its place of the load zone): `n F`;
///   each shifted by the rotation `R` of the force's direction, `m = ±1` in a translation's
///   spectrum and `m = 0, ±2` in its envelope (one line `m = 0` when `R = 0`);
/// - `cage` (a ball through the load zones): `n |fi − fcage| + m fcage` with `n` even to
///   `2 ZONE_ORDERS` and `m = 0, ±2`, and `2 fcage` (n = 0), in a translation's envelope.
///
/// A line below 0 Hz is listed at `|hz|` (a real signal's line at `−f` is its line at `f`), one
/// at 0 Hz is left out.
pub fn fault_lines(faults: &[FaultFrequency], harmonics: u32, sidebands: u32) -> Vec<FeatureLine> {
    let find = |fault: usize, name: &str| {
        faults
            .iter()
            .find(|f| f.fault == fault && f.name == name)
            .map_or(0.0, |f| f.hz)
    };
    let zone = sidebands.min(ZONE_ORDERS) as i32;
    let mut lines = Vec::new();
    let mut push = |family, n, k, m, hz: f64, seen_in| {
        let hz = hz.abs();
        if hz > 0.0 {
            lines.push(FeatureLine {
                family,
                n,
                k,
                m,
                hz,
                seen_in,
            });
        }
    };
    // A bearing line `base` shifted by the force's rotation `r`.
    let rotated = |push: &mut dyn FnMut(Family, u32, i32, i32, f64, SeenIn),
                   family: Family,
                   n: u32,
                   k: i32,
                   base: f64,
                   r: f64| {
        if r == 0.0 {
            push(family, n, k, 0, base, SeenIn::Translation);
            return;
        }
        for m in [-1, 1] {
            push(
                family,
                n,
                k,
                m,
                base + f64::from(m) * r,
                SeenIn::TranslationSpectrum,
            );
        }
        for m in [-2, 0, 2] {
            push(
                family,
                n,
                k,
                m,
                base + f64::from(m) * r,
                SeenIn::TranslationEnvelope,
            );
        }
    };
    for f in faults {
        let rotation = find(f.fault, "rotation");
        let load_zone = find(f.fault, "load_zone");
        match f.name.as_str() {
            name @ ("tooth_pass" | "crack_pass") => {
                let family = if name == "tooth_pass" {
                    Family::ToothPass
                } else {
                    Family::CrackPass
                };
                for n in 1..=harmonics {
                    let carrier = f64::from(n) * f.hz;
                    if rotation == 0.0 {
                        push(family, n, 0, 0, carrier, SeenIn::Any);
                        continue;
                    }
                    push(family, n, 0, 0, carrier, SeenIn::Torsion);
                    for k in [-1, 1] {
                        push(
                            family,
                            n,
                            k,
                            0,
                            carrier + f64::from(k) * rotation,
                            SeenIn::Translation,
                        );
                    }
                }
            }
            name @ ("bpfo" | "bpfi" | "bsf") => {
                let (family, fundamental, kk) = match name {
                    "bpfo" => (Family::Bpfo, f.hz, zone),
                    "bpfi" => (Family::Bpfi, f.hz, 0),
                    _ => (Family::Bsf, 2.0 * f.hz, zone),
                };
                let kk = if load_zone > 0.0 { kk } else { 0 };
                for n in 1..=harmonics {
                    for k in -kk..=kk {
                        let base = f64::from(n) * fundamental + f64::from(k) * load_zone;
                        rotated(&mut push, family, n, k, base, rotation);
                    }
                }
            }
            "cage" => {
                // The ball's loss weighted by the load zones (two per turn of the cage against
                // the cam: even orders of it), its direction's |projection| at 2 fcage.
                push(
                    Family::Cage,
                    0,
                    0,
                    2,
                    2.0 * rotation,
                    SeenIn::TranslationEnvelope,
                );
                for j in 1..=harmonics.min(ZONE_ORDERS) {
                    let n = 2 * j;
                    for m in [-2, 0, 2] {
                        push(
                            Family::Cage,
                            n,
                            0,
                            m,
                            f64::from(n) * f.hz + f64::from(m) * rotation,
                            SeenIn::TranslationEnvelope,
                        );
                    }
                }
            }
            _ => {}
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
        // Each flag within its limit of 1000, 64 faults: 66 families × 1000 harmonics × 45
        // lines, refused by the count alone.
        let e = check_fault_lines(&many_faults(64), 1000, 1000).unwrap_err();
        assert_eq!(e.frequencies, 66);
        assert_eq!(
            e.to_string(),
            "fault harmonics 1000 and fault sidebands 1000 of 66 fault frequencies would list \
             about 2.97e6 lines, more than the limit of 1e6: frequencies × harmonics × \
             5 (2 min(sidebands, 4) + 1) must be at most 1e6; lower --fault-harmonics or \
             --fault-sidebands"
        );
        // The defaults pass, and the count bounds what is listed.
        for (faults, h, k) in [(64, 5, 6), (3, 40, 30), (0, 100, 1000), (1, 1000, 100)] {
            let frequencies = many_faults(faults);
            let bound = check_fault_lines(&frequencies, h, k).unwrap();
            let listed = fault_lines(&frequencies, h, k).len() as f64;
            assert!(
                listed <= bound && bound <= MAX_LINES,
                "{faults} {h} {k}: {listed} {bound}"
            );
        }
    }

    fn frequency(name: &str, hz: f64) -> FaultFrequency {
        FaultFrequency {
            fault: 0,
            kind: "bearing".into(),
            name: name.into(),
            hz,
        }
    }

    /// exp1's ball defect (fn = 50 Hz, 21 balls, d/D = 4.76/54.8): the cage at 22.828 Hz
    /// against the housing and 27.172 Hz against the cam, strikes at 2 BSF = 571.287 Hz.
    fn ball() -> Vec<FaultFrequency> {
        let g = 4.76 / 54.8;
        let cage = 25.0 * (1.0 - g);
        let bsf = 54.8 / (2.0 * 4.76) * (1.0 - g * g) * 50.0;
        vec![
            frequency("bsf", bsf),
            frequency("cage", 50.0 - cage),
            frequency("load_zone", 2.0 * (50.0 - cage)),
            frequency("rotation", cage),
        ]
    }

    #[test]
    fn a_ball_defect_s_families_hold_the_load_zone_s_few_orders_and_the_cage_s_rotation() {
        let g = 4.76 / 54.8;
        let (cage, relative) = (25.0 * (1.0 - g), 25.0 * (1.0 + g));
        let lines = fault_lines(&ball(), 5, 6);
        let bsf: Vec<&FeatureLine> = lines.iter().filter(|l| l.family == Family::Bsf).collect();
        // |k| ≤ 4 (not the 6 asked for), no beat line: nothing within 20 Hz of 0.
        assert!(bsf.iter().all(|l| l.k.abs() <= 4 && l.hz > 20.0), "{bsf:?}");
        // Each harmonic: 9 orders of the zone, each twice in a spectrum (m = ±1) and three
        // times in an envelope (m = 0, ±2).
        assert_eq!(bsf.len(), 5 * 9 * 5);
        let at = |family, n, k, m| {
            lines
                .iter()
                .find(|l| l.family == family && l.n == n && l.k == k && l.m == m)
                .copied()
                .unwrap_or_else(|| panic!("{family:?} {n} {k} {m}: not listed"))
        };
        let l = at(Family::Bsf, 1, -2, 1);
        assert!((l.hz - (ball()[0].hz * 2.0 - 4.0 * relative + cage)).abs() < 1e-9);
        assert_eq!(l.seen_in, SeenIn::TranslationSpectrum);
        assert_eq!(
            at(Family::Bsf, 2, 0, 0).seen_in,
            SeenIn::TranslationEnvelope
        );
        // Twice the cage's speed against the housing (45.657 Hz), and the zones' passing with it.
        let twice = at(Family::Cage, 0, 0, 2);
        assert!((twice.hz - 45.656_934).abs() < 1e-5, "{twice:?}");
        assert!((at(Family::Cage, 2, 0, 0).hz - 54.343_066).abs() < 1e-5);
        assert!((at(Family::Cage, 2, 0, -2).hz - 8.686_131).abs() < 1e-5);
        assert!((at(Family::Cage, 2, 0, 2).hz - 100.0).abs() < 1e-9);
        // No odd order of the cage against the cam: one ball meets two zones alike.
        assert!(lines
            .iter()
            .filter(|l| l.family == Family::Cage)
            .all(|l| l.n % 2 == 0 && l.seen_in == SeenIn::TranslationEnvelope));
        // Fewer sidebands asked for, fewer listed; none, only the harmonics.
        assert!(fault_lines(&ball(), 2, 0).iter().all(|l| l.k == 0));
        assert!(fault_lines(&ball(), 2, 2).iter().all(|l| l.k.abs() <= 2));
    }

    #[test]
    fn a_tooth_on_a_turning_part_is_shifted_by_its_speed_in_the_translations_only() {
        let fc = 100.0 / 202.0;
        let tooth = |rotation: f64| {
            let faults = [
                FaultFrequency {
                    fault: 0,
                    kind: "tooth".into(),
                    name: "tooth_pass".into(),
                    hz: 2.0 * (50.0 - rotation),
                },
                FaultFrequency {
                    fault: 0,
                    kind: "tooth".into(),
                    name: "rotation".into(),
                    hz: rotation,
                },
            ];
            fault_lines(&faults, 3, 6)
        };
        // A circular spline tooth with the flexspline fixed: 2j (fn − fc) in the torsions,
        // 2j (fn − fc) ± fc in the translations, nothing at ± fn.
        let cs = tooth(fc);
        assert_eq!(cs.len(), 9);
        for j in 1..=3u32 {
            let pass = f64::from(2 * j) * (50.0 - fc);
            let has = |hz: f64, seen: SeenIn| {
                cs.iter()
                    .any(|l| (l.hz - hz).abs() < 1e-9 && l.seen_in == seen && l.n == j)
            };
            assert!(has(pass, SeenIn::Torsion));
            assert!(has(pass - fc, SeenIn::Translation) && has(pass + fc, SeenIn::Translation));
            assert!(cs.iter().all(|l| (l.hz - (pass - 50.0)).abs() > 1.0));
        }
        // The fixed part's tooth: one line 2j fn in every channel.
        let fs = tooth(0.0);
        assert_eq!(fs.len(), 3);
        assert!(fs.iter().all(|l| l.seen_in == SeenIn::Any && l.k == 0));
        assert_eq!(fs[1].hz, 200.0);
    }

    #[test]
    fn what_each_channel_kind_shows() {
        use ChannelKind::*;
        assert_eq!(ChannelKind::of_name("yf.acc"), Some(Translation));
        assert_eq!(ChannelKind::of_name("sensor.acc"), Some(Translation));
        assert_eq!(ChannelKind::of_name("tc.acc"), Some(Torsion));
        assert_eq!(ChannelKind::of_name("tacho"), None);
        assert_eq!(ChannelKind::of_name("w.speed"), None);
        assert!(SeenIn::Translation.shows_in(Some(Translation), true));
        assert!(!SeenIn::Translation.shows_in(Some(Torsion), false));
        assert!(SeenIn::Torsion.shows_in(None, false));
        assert!(!SeenIn::TranslationSpectrum.shows_in(Some(Translation), true));
        assert!(!SeenIn::TranslationEnvelope.shows_in(None, false));
        assert!(SeenIn::TranslationEnvelope.shows_in(None, true));
    }
}
