//! What a person reads first of an analysis: a summary of its [`Report`] (per family the count
//! and the strongest lines, the strongest matches, and the strong peaks that match no line, each
//! named after the drive's nearest natural frequency where one is within a stated tolerance),
//! and the feature lines with coincident ones merged.
//!
//! Nothing here changes a number of the report: the summary groups, sorts and names.

use serde::{Deserialize, Serialize};

use super::{Match, Report};
use crate::features::{Family, FeatureLine};

/// What [`summarize`] keeps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SummaryOptions {
    /// The strongest matches listed (default 20).
    pub strongest: usize,
    /// The strongest lines listed per family (default 3).
    pub per_family: usize,
    /// The strongest unmatched peaks listed (default 10).
    pub unmatched: usize,
    /// An unmatched peak is *strong* when it is at most this far below the strongest peak of the
    /// record (matched or not), dB of amplitude (default 40 dB: 1 %).
    pub strong_within_db: f64,
    /// A strong unmatched peak is named after the natural frequency nearest to it when it lies
    /// within this fraction of that frequency (default 0.05: ±5 %).
    pub mode_tolerance: f64,
}

impl Default for SummaryOptions {
    fn default() -> Self {
        SummaryOptions {
            strongest: 20,
            per_family: 3,
            unmatched: 10,
            strong_within_db: 40.0,
            mode_tolerance: 0.05,
        }
    }
}

/// A natural frequency of the drive's model: one mode, or a degenerate pair (the forward and
/// backward whirls of an x-y pair share a frequency) listed once.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NaturalFrequency {
    /// Natural frequency, Hz ([`crate::modal::Mode::natural_hz`]).
    pub hz: f64,
    /// The numbers of the modes at it, 1-based in the order of [`crate::modal::LinearModel::modes`]
    /// (increasing frequency), as `hdvib modes` numbers them.
    pub modes: Vec<usize>,
    /// What moves, e.g. `flexspline, x-y whirl` ([`crate::modal::Mode::description`] without
    /// the whirl's sense when a pair is merged).
    pub description: String,
    /// Damping ratio of the (first) mode.
    pub damping_ratio: f64,
}

/// The natural frequencies of a drive's modes, each given as its natural frequency (Hz,
/// [`crate::modal::Mode::natural_hz`]), description ([`crate::modal::Mode::description`]) and
/// damping ratio, by increasing frequency as [`crate::modal::LinearModel::modes`] gives them
/// (the modal analysis sits above this module, so it takes the numbers, not the modes); modes
/// whose frequencies agree to 1e-6 relative are merged into one entry.
pub fn natural_frequencies<'a>(
    modes: impl IntoIterator<Item = (f64, &'a str, f64)>,
) -> Vec<NaturalFrequency> {
    let mut out: Vec<NaturalFrequency> = Vec::new();
    for (i, (hz, description, damping_ratio)) in modes.into_iter().enumerate() {
        if !(hz.is_finite() && hz > 0.0) {
            continue;
        }
        match out.last_mut() {
            Some(last) if (last.hz - hz).abs() <= 1e-6 * hz => {
                last.modes.push(i + 1);
                last.description = merged_description(&last.description, description);
            }
            _ => out.push(NaturalFrequency {
                hz,
                modes: vec![i + 1],
                description: description.to_string(),
                damping_ratio,
            }),
        }
    }
    out
}

/// One description of two modes at one frequency: `flexspline, x-y whirl` of the forward and
/// backward whirls, `cam, x/y` of `cam, x` and `cam, y`; else both, joined by ` / `.
fn merged_description(a: &str, b: &str) -> String {
    if a == b {
        return a.to_string();
    }
    // A whirl pair: `flexspline, x-y whirl (forward)` and `(backward)`.
    if let (Some((x, _)), Some((y, _))) = (a.split_once(" ("), b.split_once(" (")) {
        if x == y {
            return x.to_string();
        }
    }
    // One body in two directions: `cam, x` and `cam, y`.
    if let (Some((x, u)), Some((y, v))) = (a.rsplit_once(", "), b.rsplit_once(", ")) {
        if x == y {
            return format!("{x}, {u}/{v}");
        }
    }
    format!("{a} / {b}")
}

/// The natural frequency of `frequencies` nearest to `hz` (in Hz) among those within
/// `tolerance` of it (a fraction of the natural frequency), with the offset `hz − natural`, Hz.
pub fn nearest_mode(
    frequencies: &[NaturalFrequency],
    hz: f64,
    tolerance: f64,
) -> Option<(&NaturalFrequency, f64)> {
    frequencies
        .iter()
        .map(|m| (m, hz - m.hz))
        .filter(|(m, d)| d.abs() <= tolerance * m.hz)
        .min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
}

/// One family of a [`Summary`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FamilySummary {
    /// The family.
    pub family: Family,
    /// How many peaks were matched to its lines.
    pub count: usize,
    /// Its strongest matches, strongest first ([`SummaryOptions::per_family`] of them).
    pub strongest: Vec<Match>,
}

/// A strong peak that matches no line, with the natural frequency it lies near.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StrongUnmatched {
    /// Refined frequency, Hz.
    pub hz: f64,
    /// Refined amplitude, in the signal's unit.
    pub amplitude: f64,
    /// The nearest natural frequency within [`Summary::mode_tolerance`], if any.
    pub near_mode: Option<NearMode>,
}

/// A natural frequency near a peak.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NearMode {
    /// The natural frequency, Hz.
    pub hz: f64,
    /// Its modes' numbers (see [`NaturalFrequency::modes`]).
    pub modes: Vec<usize>,
    /// What moves.
    pub description: String,
    /// The peak's offset from it, `peak − natural`, Hz.
    pub offset_hz: f64,
}

/// How many of the strong unmatched peaks lie near one natural frequency.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModeCount {
    /// The natural frequency, Hz.
    pub hz: f64,
    /// Its modes' numbers.
    pub modes: Vec<usize>,
    /// What moves.
    pub description: String,
    /// Strong unmatched peaks within the tolerance of it (and nearer to it than to any other).
    pub peaks: usize,
}

/// The summary of an analysis report ([`summarize`]); `hdvib analyze` prints it and writes it
/// as `summary.json` with `--out`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Peaks matched to feature lines.
    pub matched: usize,
    /// Peaks matching no line.
    pub unmatched: usize,
    /// Per family with at least one match, in the order C0, C−, C+, odd, fc, mesh, then the
    /// faults' families: the count and the strongest matches.
    pub families: Vec<FamilySummary>,
    /// The strongest matches of all families, strongest first.
    pub strongest: Vec<Match>,
    /// How far below the strongest peak a strong unmatched peak may be, dB
    /// ([`SummaryOptions::strong_within_db`]).
    pub strong_within_db: f64,
    /// The amplitude at and above which an unmatched peak counts as strong (the strongest peak
    /// `strong_within_db` down), in the signal's unit; 0 without peaks.
    pub strong_threshold: f64,
    /// How many unmatched peaks are strong.
    pub strong_unmatched_count: usize,
    /// The strongest of them, strongest first, each with its nearest natural frequency.
    pub strong_unmatched: Vec<StrongUnmatched>,
    /// The natural frequencies the peaks were compared with (empty when the drive's model is
    /// not known, e.g. for a record that is not an hdvib run).
    pub natural_frequencies: Vec<NaturalFrequency>,
    /// The tolerance of the comparison, a fraction of the natural frequency.
    pub mode_tolerance: f64,
    /// Per natural frequency with at least one, how many strong unmatched peaks lie near it,
    /// by increasing frequency.
    pub near_modes: Vec<ModeCount>,
}

/// The order families are summarised in: the drive's, then the faults'.
const FAMILY_ORDER: [Family; 12] = [
    Family::CarrierInput,
    Family::CarrierMinus,
    Family::CarrierPlus,
    Family::OddOrder,
    Family::OutputHarmonic,
    Family::Mesh,
    Family::ToothPass,
    Family::CrackPass,
    Family::Bpfo,
    Family::Bpfi,
    Family::Bsf,
    Family::Cage,
];

/// Strongest first; of equal amplitudes the lower frequency first.
fn by_strength(a: &Match, b: &Match) -> std::cmp::Ordering {
    b.amplitude
        .total_cmp(&a.amplitude)
        .then(a.measured_hz.total_cmp(&b.measured_hz))
}

/// The summary of `report`: its matches grouped by family and ranked by amplitude, and its
/// strong unmatched peaks named after the nearest of `natural_frequencies`
/// ([`natural_frequencies`] of the drive's modes; empty if unknown). Every match of the report
/// is counted.
pub fn summarize(
    report: &Report,
    natural_frequencies: &[NaturalFrequency],
    options: &SummaryOptions,
) -> Summary {
    let mut ranked: Vec<&Match> = report.matched.iter().collect();
    ranked.sort_by(|a, b| by_strength(a, b));
    let families = FAMILY_ORDER
        .iter()
        .filter_map(|&family| {
            let of: Vec<&Match> = ranked
                .iter()
                .copied()
                .filter(|m| m.family == family)
                .collect();
            (!of.is_empty()).then(|| FamilySummary {
                family,
                count: of.len(),
                strongest: of
                    .iter()
                    .copied()
                    .take(options.per_family)
                    .cloned()
                    .collect(),
            })
        })
        .collect();
    let strongest = ranked
        .iter()
        .copied()
        .take(options.strongest)
        .cloned()
        .collect();
    let top = report
        .matched
        .iter()
        .map(|m| m.amplitude)
        .chain(report.unmatched.iter().map(|u| u.amplitude))
        .filter(|a| a.is_finite())
        .fold(0.0, f64::max);
    let strong_threshold = top * 10f64.powf(-options.strong_within_db / 20.0);
    let mut strong: Vec<_> = report
        .unmatched
        .iter()
        .filter(|u| top > 0.0 && u.amplitude >= strong_threshold)
        .collect();
    strong.sort_by(|a, b| {
        b.amplitude
            .total_cmp(&a.amplitude)
            .then(a.hz.total_cmp(&b.hz))
    });
    let near = |hz: f64| nearest_mode(natural_frequencies, hz, options.mode_tolerance);
    let strong_unmatched = strong
        .iter()
        .take(options.unmatched)
        .map(|u| StrongUnmatched {
            hz: u.hz,
            amplitude: u.amplitude,
            near_mode: near(u.hz).map(|(m, d)| NearMode {
                hz: m.hz,
                modes: m.modes.clone(),
                description: m.description.clone(),
                offset_hz: d,
            }),
        })
        .collect();
    let near_modes = natural_frequencies
        .iter()
        .filter_map(|m| {
            let peaks = strong
                .iter()
                .filter(|u| near(u.hz).is_some_and(|(n, _)| std::ptr::eq(n, m)))
                .count();
            (peaks > 0).then(|| ModeCount {
                hz: m.hz,
                modes: m.modes.clone(),
                description: m.description.clone(),
                peaks,
            })
        })
        .collect();
    Summary {
        matched: report.matched.len(),
        unmatched: report.unmatched.len(),
        families,
        strongest,
        strong_within_db: options.strong_within_db,
        strong_threshold,
        strong_unmatched_count: strong.len(),
        strong_unmatched,
        natural_frequencies: natural_frequencies.to_vec(),
        mode_tolerance: options.mode_tolerance,
        near_modes,
    }
}

/// Feature lines at one frequency: every name a frequency carries ([`coincident_lines`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CoincidentLines {
    /// The frequency, Hz: that of the first line of `lines`.
    pub hz: f64,
    /// The lines within the tolerance of it, the one the matching names first (the smallest
    /// `|k|`, then the family order of [`Family`]'s declaration, then `n`).
    pub lines: Vec<FeatureLine>,
}

/// The lines of `lines` grouped by frequency, ascending: lines within `tolerance_hz` of a
/// group's lowest line join it, so each frequency appears once with all the names it carries
/// (the families overlap: `C−` of order n is the `−(n − 1)` sideband of `C0`, `C+` the `−2`
/// sideband of `C−`, docs/model.md §6). A non-finite line is left out.
pub fn coincident_lines(lines: &[FeatureLine], tolerance_hz: f64) -> Vec<CoincidentLines> {
    let mut sorted: Vec<&FeatureLine> = lines.iter().filter(|l| l.hz.is_finite()).collect();
    sorted.sort_by(|a, b| a.hz.total_cmp(&b.hz));
    let mut groups: Vec<Vec<FeatureLine>> = Vec::new();
    let mut start = f64::NEG_INFINITY;
    for l in sorted {
        match groups.last_mut() {
            Some(g) if l.hz - start <= tolerance_hz => g.push(*l),
            _ => {
                start = l.hz;
                groups.push(vec![*l]);
            }
        }
    }
    let rank = |f: Family| {
        FAMILY_ORDER
            .iter()
            .position(|&g| g == f)
            .unwrap_or(usize::MAX)
    };
    groups
        .into_iter()
        .map(|mut g| {
            g.sort_by_key(|l| (l.k.unsigned_abs(), rank(l.family), l.n));
            CoincidentLines {
                hz: g[0].hz,
                lines: g,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::{EnergyShare, Unmatched};

    fn m(family: Family, n: u32, k: i32, hz: f64, amplitude: f64) -> Match {
        Match {
            family,
            n,
            k,
            m: 0,
            predicted_hz: hz,
            measured_hz: hz,
            amplitude,
            evidence: None,
        }
    }

    fn natural(hz: f64, modes: Vec<usize>, description: &str) -> NaturalFrequency {
        NaturalFrequency {
            hz,
            modes,
            description: description.to_string(),
            damping_ratio: 0.01,
        }
    }

    fn report(matched: Vec<Match>, unmatched: Vec<Unmatched>) -> Report {
        Report {
            input_hz: 50.0,
            output_hz: 0.5,
            speed_estimated: false,
            matched,
            unmatched,
            energy_share: EnergyShare::default(),
            amplitude_unit: None,
            amplitude_convention: String::new(),
            clusters: Vec::new(),
            rejected: Vec::new(),
            coincidences: Vec::new(),
            resolution: None,
            warnings: Vec::new(),
        }
    }

    #[test]
    fn groups_ranks_and_names_the_nearest_mode() {
        let r = report(
            vec![
                m(Family::CarrierInput, 2, 0, 100.0, 1e-5),
                m(Family::CarrierMinus, 2, 0, 99.5, 3e-4),
                m(Family::CarrierInput, 4, 0, 200.0, 2e-4),
                m(Family::CarrierInput, 6, 0, 300.0, 5e-5),
                m(Family::Bpfo, 1, 0, 479.4, 3e-6),
                m(Family::Mesh, 1, 0, 10000.0, 1e-9),
            ],
            vec![
                Unmatched {
                    hz: 8100.0,
                    amplitude: 5e-4,
                },
                Unmatched {
                    hz: 7000.0,
                    amplitude: 1e-4,
                },
                Unmatched {
                    hz: 8000.0,
                    amplitude: 4e-6, // 42 dB below 5e-4: not strong
                },
            ],
        );
        let modes = [
            natural(6112.0, vec![2, 3], "circular spline, x-y whirl"),
            natural(8016.0, vec![6, 7], "flexspline, x-y whirl"),
        ];
        let options = SummaryOptions {
            strongest: 4,
            per_family: 2,
            ..SummaryOptions::default()
        };
        let s = summarize(&r, &modes, &options);
        assert_eq!((s.matched, s.unmatched), (6, 3));
        let names: Vec<(&str, usize)> = s
            .families
            .iter()
            .map(|f| (f.family.name(), f.count))
            .collect();
        assert_eq!(
            names,
            [("C0", 3), ("C-", 1), ("mesh", 1), ("BPFO", 1)],
            "the drive's families first, in their order, then the faults'"
        );
        let c0: Vec<f64> = s.families[0]
            .strongest
            .iter()
            .map(|m| m.amplitude)
            .collect();
        assert_eq!(c0, [2e-4, 5e-5]);
        let top: Vec<f64> = s.strongest.iter().map(|m| m.amplitude).collect();
        assert_eq!(top, [3e-4, 2e-4, 5e-5, 1e-5]);
        assert_eq!(s.strong_threshold, 5e-4 * 0.01);
        assert_eq!(s.strong_unmatched_count, 2);
        let u = &s.strong_unmatched;
        assert_eq!((u[0].hz, u[1].hz), (8100.0, 7000.0));
        let near = u[0].near_mode.as_ref().unwrap();
        assert_eq!((near.hz, near.offset_hz), (8016.0, 84.0));
        assert_eq!(near.modes, [6, 7]);
        // 7000 Hz is 12.7 % above 6112 Hz and 12.7 % below 8016 Hz: no mode within 5 %.
        assert_eq!(u[1].near_mode, None);
        assert_eq!(s.near_modes.len(), 1);
        assert_eq!((s.near_modes[0].hz, s.near_modes[0].peaks), (8016.0, 1));
        // Without modes nothing is named; with a 15 % tolerance 7000 Hz is within it of both
        // (14.5 % of 6112 Hz, 12.7 % of 8016 Hz) and named after the nearer, 888 Hz away.
        let s = summarize(&r, &[], &options);
        assert!(s.strong_unmatched.iter().all(|u| u.near_mode.is_none()));
        let wide = SummaryOptions {
            mode_tolerance: 0.15,
            ..options
        };
        let s = summarize(&r, &modes, &wide);
        let near = s.strong_unmatched[1].near_mode.as_ref().unwrap();
        assert_eq!((near.hz, near.offset_hz), (6112.0, 888.0));
        let counts: Vec<(f64, usize)> = s.near_modes.iter().map(|m| (m.hz, m.peaks)).collect();
        assert_eq!(counts, [(6112.0, 1), (8016.0, 1)]);
    }

    #[test]
    fn the_exp1_drive_has_six_natural_frequencies() {
        let model = crate::Model::new(&crate::Preset::Exp1.config()).unwrap();
        let modes = model.modes().unwrap();
        let f = natural_frequencies(
            modes
                .iter()
                .map(|m| (m.natural_hz, m.description.as_str(), m.damping_ratio)),
        );
        let named: Vec<(Vec<usize>, &str)> = f
            .iter()
            .map(|n| (n.modes.clone(), n.description.as_str()))
            .collect();
        assert_eq!(
            named,
            [
                (vec![1], "cam, torsion"),
                (vec![2, 3], "circular spline, x-y whirl"),
                (vec![4, 5], "cam, x-y whirl"),
                (vec![6, 7], "flexspline, x-y whirl"),
                (vec![8], "flexspline, torsion"),
                (vec![9], "circular spline, torsion"),
            ]
        );
        assert!((f[3].hz - 8016.44).abs() < 0.01, "{}", f[3].hz);
        // The bearing run of the tour has the cam's pair as two lines, x and y.
        assert_eq!(merged_description("cam, x", "cam, y"), "cam, x/y");
        assert_eq!(merged_description("cam, x", "cam, x"), "cam, x");
        assert_eq!(
            merged_description("cam, x", "flexspline"),
            "cam, x / flexspline"
        );
    }

    #[test]
    fn an_empty_report_summarises_to_nothing() {
        let s = summarize(&report(vec![], vec![]), &[], &SummaryOptions::default());
        assert!(s.families.is_empty() && s.strongest.is_empty());
        assert_eq!((s.strong_threshold, s.strong_unmatched_count), (0.0, 0));
    }

    #[test]
    fn coincident_lines_carry_every_name_once() {
        let l = |family, n, k, hz| FeatureLine {
            family,
            n,
            k,
            m: 0,
            hz,
            seen_in: crate::features::SeenIn::Any,
        };
        // C−(2) = C0(2)−1 at 99.50495 Hz (C0(2)−1 by way of C+(2)+2: equal to round-off), C0(2)
        // alone at 100 Hz.
        let fc = 100.0 / 202.0;
        let lines = [
            l(Family::CarrierInput, 2, -1, (100.0 - 3.0 * fc) + 2.0 * fc),
            l(Family::CarrierInput, 2, 0, 100.0),
            l(Family::CarrierMinus, 2, 0, 100.0 - fc),
            l(Family::OddOrder, 1, 0, f64::NAN),
        ];
        let g = coincident_lines(&lines, 1e-6);
        assert_eq!(g.len(), 2);
        assert_eq!(g[0].lines.len(), 2);
        assert_eq!(g[0].lines[0].family, Family::CarrierMinus, "k = 0 first");
        assert_eq!(g[0].hz, g[0].lines[0].hz);
        assert_eq!(g[1].lines, [lines[1]]);
        // A tolerance of 1 Hz puts all three in one group.
        assert_eq!(coincident_lines(&lines, 1.0).len(), 1);
    }
}
