//! Matching a spectrum's peaks to the feature frequencies of a drive: which detected peaks are
//! carriers, sidebands, odd orders, output harmonics or the meshing frequency; how the spectral
//! energy divides among them; and the input speed estimated from the spectrum.

use serde::{Deserialize, Serialize};

use super::CLOSE_LINES_FACTOR;

use crate::features::{Family, FeatureSet};
use crate::signal::{Peak, Spectrum};

/// A detected peak that lies within the tolerance of a feature line.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Match {
    /// The line's family.
    pub family: Family,
    /// The line's order.
    pub n: u32,
    /// The line's sideband index.
    pub k: i32,
    /// The line's order of its force's rotation (a fault's line; 0, and then not in the JSON,
    /// for every other).
    #[serde(default, skip_serializing_if = "crate::features::is_zero")]
    pub m: i32,
    /// The line's nominal frequency, Hz.
    pub predicted_hz: f64,
    /// The peak's refined frequency, Hz.
    pub measured_hz: f64,
    /// The peak's refined amplitude, in the signal's unit.
    pub amplitude: f64,
    /// The evidence of the match ([`match_with_evidence`]); `None` for a match within a fixed
    /// tolerance ([`match_peaks`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub evidence: Option<Evidence>,
}

/// Why a match holds (docs/model.md §9.16): the frequency error against its uncertainty, and
/// whether the lines the family puts beside it were found too.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Evidence {
    /// Standard deviation of `measured_hz − predicted_hz`, Hz: the peak's, from the noise under
    /// it ([`crate::signal::frequency_sigma_factor`]), and the predicted line's, from the
    /// estimated speed (0 for a given speed), in quadrature.
    pub sigma_hz: f64,
    /// `(measured_hz − predicted_hz) / sigma_hz`.
    pub error_sigmas: f64,
    /// The most `|measured − predicted|` may be, Hz: [`MATCH_SIGMAS`] `sigma_hz`, plus the bias
    /// bound from the other peaks' leakage and a numerical floor.
    pub tolerance_hz: f64,
    /// How many lines the same family lists beside this one (same order, sideband indices
    /// `k ± 1`, or for a family without sidebands its next listed orders below and above),
    /// resolvable from it.
    pub neighbours_predicted: u32,
    /// How many of those were matched as well.
    pub neighbours_found: u32,
    /// For a sideband (`k ≠ 0`) of the carrier families `C0`, `C−`, `C+`: whether a line next to it (`k ± 1`, `fc` away for the
    /// carriers) or its carrier (`k = 0`) matched a peak too (under any name, or in a cluster). The model's sidebands come
    /// in runs (§6), so a sideband passes only with one; `None` for a line with `k = 0`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sideband_neighbour_found: Option<bool>,
}

/// A detected peak that matches no feature line.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Unmatched {
    /// Refined frequency, Hz.
    pub hz: f64,
    /// Refined amplitude, in the signal's unit.
    pub amplitude: f64,
}

/// How many standard deviations a default match may be off (docs/model.md §9.16): 4, so that a
/// true line fails with probability 6e-5 while a peak falls within the tolerance of a line by
/// chance rarely.
pub const MATCH_SIGMAS: f64 = 4.0;

/// One member line of a [`Cluster`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ClusterMember {
    /// The line's family.
    pub family: Family,
    /// Its order.
    pub n: u32,
    /// Its sideband index.
    pub k: i32,
    /// A fault line's rotation order (`FeatureLine::m`; 0, and absent from the JSON, for the
    /// drive's lines).
    #[serde(default, skip_serializing_if = "crate::features::is_zero")]
    pub m: i32,
    /// Its nominal frequency, Hz.
    pub hz: f64,
}

/// A peak that holds several feature lines the record cannot resolve: lines within half its
/// resolution of the peak (docs/model.md §9.16).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cluster {
    /// Its name: the families, orders and sideband ranges of its members, e.g.
    /// `C0 2 k-2..2 + C- 2 k-6..-2`.
    pub name: String,
    /// The member lines, in increasing frequency (coinciding lines once, by smallest `|k|`).
    pub members: Vec<ClusterMember>,
    /// The record's resolution, Hz: the window's main-lobe half-width in bins of the record.
    pub resolution_hz: f64,
    /// The peak's refined frequency, Hz.
    pub measured_hz: f64,
    /// The peak's refined amplitude, in the signal's unit: the combination of its members'
    /// lines (their sum with their phases, through the window), not any one line's amplitude.
    pub amplitude: f64,
}

/// The matching of a spectrum's peaks to feature lines as a test ([`match_with_evidence`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Matching {
    /// Peaks that pass as one line each.
    pub matched: Vec<Match>,
    /// Peaks that hold several unresolved lines.
    pub clusters: Vec<Cluster>,
    /// Peaks within the frequency tolerance of a sideband neither of whose neighbours was found
    /// ([`Evidence::sideband_neighbour_found`]): not claimed (they are in `unmatched` too).
    pub rejected: Vec<Match>,
    /// The rest, strongest first.
    pub unmatched: Vec<Unmatched>,
}

/// Matches `peaks` of spectrum `s` to `features` as a test that can fail (docs/model.md §9.16).
///
/// Each peak's frequency has the standard deviation its noise gives
/// ([`crate::signal::frequency_sigma_factor`] times floor over amplitude) and each line that of
/// the speed, `(line / fn) · input_sigma_hz`; the peak is matched to its nearest line (of
/// coinciding lines the one of smallest `|k|`) only if it lies within [`MATCH_SIGMAS`] of their
/// combined deviation, plus a bound on the bias that the other peaks' leakage puts on its
/// refinement (`1.2 h ε` bins, `h` the window's main-lobe half-width, `ε` the sum of the other
/// peaks' window responses at this one, and of every peak's negative-frequency image, over its
/// amplitude), plus a numerical floor of 1e-6 bin.
/// Where two or more distinct lines lie within half the record's resolution (`h` bins) of a
/// peak, widened by that tolerance, the peak is a [`Cluster`] of them instead; a cluster of
/// carrier sidebands alone (no `k = 0` line, no other family) only beside a match or an anchored
/// cluster of the same family and order. A carrier family's sideband passes only beside a
/// matched neighbour (`k ± 1`) or its carrier.
pub fn match_with_evidence(
    peaks: &[Peak],
    s: &Spectrum,
    features: &FeatureSet,
    input_sigma_hz: f64,
) -> Matching {
    let bin = s.bin_width();
    let half_width = s.window.main_lobe_half_width();
    let resolution = half_width * bin;
    let factor = crate::signal::frequency_sigma_factor(s);
    let mut sorted: Vec<&crate::features::FeatureLine> = features.lines.iter().collect();
    sorted.sort_by(|a, b| a.hz.total_cmp(&b.hz));
    // Coinciding lines (within 1e-9 Hz of the first of their run) once, by smallest |k|.
    let mut lines: Vec<&crate::features::FeatureLine> = Vec::with_capacity(sorted.len());
    let mut start = 0;
    while start < sorted.len() {
        let end = start
            + sorted[start..]
                .iter()
                .take_while(|l| l.hz - sorted[start].hz <= 1e-9)
                .count();
        let named = sorted[start..end]
            .iter()
            .min_by_key(|l| l.k.unsigned_abs())
            .expect("a run holds a line");
        lines.push(named);
        start = end;
    }
    let within = |lo: f64, hi: f64| {
        let from = lines.partition_point(|l| l.hz < lo);
        let to = lines.partition_point(|l| l.hz <= hi);
        &lines[from..to]
    };
    let mut out = Matching::default();
    // The clusters that are a merger of two lines the peak finder could not keep apart.
    let mut mergers: Vec<usize> = Vec::new();
    for (i, p) in peaks.iter().enumerate() {
        let sigma_peak = if p.amplitude > 0.0 {
            factor * p.floor / p.amplitude
        } else {
            f64::INFINITY
        };
        // Leakage of the other peaks, and of every peak's negative-frequency image (its own
        // included), into this one's bins, relative to its amplitude.
        let response = |offset_hz: f64| {
            if offset_hz.abs() <= 64.0 * bin {
                s.window.relative_response(s.record_length, offset_hz / bin)
            } else {
                0.0
            }
        };
        let leakage: f64 = peaks
            .iter()
            .enumerate()
            .map(|(j, q)| {
                let direct = if j == i {
                    0.0
                } else {
                    response(q.frequency - p.frequency)
                };
                q.amplitude * (direct + response(q.frequency + p.frequency))
            })
            .sum::<f64>()
            / p.amplitude;
        let bias = 1.2 * half_width * leakage * bin + 1e-6 * bin;
        let tolerance_of = |hz: f64| {
            let sigma_line = (hz / features.input_hz).abs() * input_sigma_hz;
            let sigma = sigma_peak.hypot(sigma_line);
            (sigma, MATCH_SIGMAS * sigma + bias)
        };
        let (_, reach_tol) = tolerance_of(p.frequency);
        let reach = 0.5 * resolution + reach_tol;
        let near = within(p.frequency - reach, p.frequency + reach);
        if near.len() >= 2 {
            out.clusters.push(cluster_of(near, resolution, p));
            continue;
        }
        let nearest = near.first().copied().or_else(|| {
            let at = lines.partition_point(|l| l.hz < p.frequency);
            [at.checked_sub(1), Some(at)]
                .into_iter()
                .flatten()
                .filter_map(|j| lines.get(j).copied())
                .min_by(|a, b| {
                    (a.hz - p.frequency)
                        .abs()
                        .total_cmp(&(b.hz - p.frequency).abs())
                })
        });
        match nearest {
            Some(l) => {
                let (sigma, tolerance) = tolerance_of(l.hz);
                let error = p.frequency - l.hz;
                if error.abs() <= tolerance {
                    out.matched.push(Match {
                        family: l.family,
                        n: l.n,
                        k: l.k,
                        m: l.m,
                        predicted_hz: l.hz,
                        measured_hz: p.frequency,
                        amplitude: p.amplitude,
                        evidence: Some(Evidence {
                            sigma_hz: sigma,
                            error_sigmas: error / sigma,
                            tolerance_hz: tolerance,
                            neighbours_predicted: 0,
                            neighbours_found: 0,
                            sideband_neighbour_found: None,
                        }),
                    });
                    continue;
                }
                // A peak between two lines that the peak finder cannot keep apart (closer than
                // CLOSE_LINES_FACTOR main-lobe half-widths, docs/model.md §9.16) and that holds
                // neither at its frequency is their merger: a cluster of the two.
                let other = within(
                    l.hz.min(p.frequency) - CLOSE_LINES_FACTOR * resolution,
                    l.hz.max(p.frequency) + CLOSE_LINES_FACTOR * resolution,
                )
                .iter()
                .copied()
                .filter(|o| (o.hz - l.hz).abs() <= CLOSE_LINES_FACTOR * resolution)
                .filter(|o| (o.hz - p.frequency).signum() == -(l.hz - p.frequency).signum())
                .filter(|o| {
                    !peaks
                        .iter()
                        .any(|q| (q.frequency - o.hz).abs() <= 0.5 * bin)
                })
                .min_by(|a, b| {
                    (a.hz - p.frequency)
                        .abs()
                        .total_cmp(&(b.hz - p.frequency).abs())
                });
                if let Some(o) = other {
                    mergers.push(out.clusters.len());
                    let pair = if o.hz < l.hz { [o, l] } else { [l, o] };
                    out.clusters.push(cluster_of(&pair, resolution, p));
                    continue;
                }
                out.unmatched.push(Unmatched {
                    hz: p.frequency,
                    amplitude: p.amplitude,
                });
            }
            None => out.unmatched.push(Unmatched {
                hz: p.frequency,
                amplitude: p.amplitude,
            }),
        }
    }
    // A merger sits between two lines at neither's frequency, as a peak of a comb among them
    // does: one on a harmonic of a comb of the unmatched peaks is the comb's, not a merger.
    if let Some(comb) = strongest_comb(&out.unmatched) {
        let on_comb = |hz: f64| {
            let harmonic = (hz / comb.hz).round();
            harmonic >= 1.0 && (hz - harmonic * comb.hz).abs() <= 0.005 * comb.hz
        };
        let mut index = 0;
        out.clusters.retain(|c| {
            let keep = !(mergers.contains(&index) && on_comb(c.measured_hz));
            if !keep {
                out.unmatched.push(Unmatched {
                    hz: c.measured_hz,
                    amplitude: c.amplitude,
                });
            }
            index += 1;
            keep
        });
    }
    let is_carrier_family = |f: Family| {
        matches!(
            f,
            Family::CarrierInput | Family::CarrierMinus | Family::CarrierPlus
        )
    };
    // A cluster of carrier sidebands alone (no carrier, no other family) is claimed only beside
    // a match or another cluster of the same family and order; the others are unmatched.
    let anchored = |c: &Cluster| {
        c.members
            .iter()
            .any(|l| l.k == 0 || !is_carrier_family(l.family))
    };
    let keys =
        |c: &Cluster| -> Vec<(Family, u32)> { c.members.iter().map(|l| (l.family, l.n)).collect() };
    let orders_present: Vec<(Family, u32)> = out
        .matched
        .iter()
        .map(|m| (m.family, m.n))
        .chain(out.clusters.iter().filter(|c| anchored(c)).flat_map(keys))
        .collect();
    let (kept, dropped): (Vec<Cluster>, Vec<Cluster>) = std::mem::take(&mut out.clusters)
        .into_iter()
        .partition(|c| anchored(c) || keys(c).iter().any(|key| orders_present.contains(key)));
    out.clusters = kept;
    out.unmatched.extend(dropped.iter().map(|c| Unmatched {
        hz: c.measured_hz,
        amplitude: c.amplitude,
    }));
    // A carrier family's sideband passes only if a line next to it (`k ± 1`) or its carrier
    // (`k = 0`) matched a peak too, or is held by a cluster (the fault families' lines, whose
    // beats reach far from their harmonics, pass on their frequency).
    let line_hz = |family: Family, n: u32, k: i32| {
        features
            .lines
            .iter()
            .find(|l| l.family == family && l.n == n && l.k == k)
            .map(|l| l.hz)
    };
    let in_cluster = |hz: f64| {
        out.clusters
            .iter()
            .any(|c| c.members.iter().any(|l| (l.hz - hz).abs() <= 1e-9))
    };
    let frequency_matched: Vec<f64> = out.matched.iter().map(|m| m.predicted_hz).collect();
    let passing: Vec<bool> = out
        .matched
        .iter()
        .map(|m| {
            m.k == 0
                || !is_carrier_family(m.family)
                || [m.k - 1, m.k + 1, 0]
                    .into_iter()
                    .filter_map(|k| line_hz(m.family, m.n, k))
                    .any(|hz| {
                        in_cluster(hz) || frequency_matched.iter().any(|f| (f - hz).abs() <= 1e-9)
                    })
        })
        .collect();
    for (m, &ok) in out.matched.iter_mut().zip(&passing) {
        if let Some(e) = &mut m.evidence {
            e.sideband_neighbour_found = (m.k != 0).then_some(ok);
        }
    }
    let all = std::mem::take(&mut out.matched);
    for (m, ok) in all.into_iter().zip(passing) {
        if ok {
            out.matched.push(m);
        } else {
            out.unmatched.push(Unmatched {
                hz: m.measured_hz,
                amplitude: m.amplitude,
            });
            out.rejected.push(m);
        }
    }
    // The neighbours of each match: the family's lines beside it, resolvable from it.
    let found: Vec<f64> = out.matched.iter().map(|m| m.predicted_hz).collect();
    let has_sidebands = |family: Family, n: u32| {
        features
            .lines
            .iter()
            .any(|l| l.family == family && l.n == n && l.k != 0)
    };
    for m in out.matched.iter_mut().chain(out.rejected.iter_mut()) {
        let beside: Vec<(u32, i32)> = if has_sidebands(m.family, m.n) {
            vec![(m.n, m.k - 1), (m.n, m.k + 1)]
        } else {
            // The family's next listed orders below and above (odd orders step by 2).
            let orders = features
                .lines
                .iter()
                .filter(|l| l.family == m.family && l.k == m.k)
                .map(|l| l.n);
            let below = orders.clone().filter(|&n| n < m.n).max();
            let above = orders.filter(|&n| n > m.n).min();
            [below, above]
                .into_iter()
                .flatten()
                .map(|n| (n, m.k))
                .collect()
        };
        let (mut predicted, mut present) = (0, 0);
        for (n, k) in beside {
            let Some(hz) = line_hz(m.family, n, k) else {
                continue;
            };
            if (hz - m.predicted_hz).abs() >= resolution {
                predicted += 1;
                if in_cluster(hz) || found.iter().any(|f| (f - hz).abs() <= 1e-9) {
                    present += 1;
                }
            }
        }
        if let Some(e) = &mut m.evidence {
            e.neighbours_predicted = predicted;
            e.neighbours_found = present;
        }
    }
    out.rejected
        .sort_by(|a, b| a.predicted_hz.total_cmp(&b.predicted_hz));
    out.matched
        .sort_by(|a, b| a.predicted_hz.total_cmp(&b.predicted_hz));
    out.unmatched
        .sort_by(|a, b| b.amplitude.total_cmp(&a.amplitude));
    out
}

/// A comb: unmatched peaks at the harmonics of one frequency ([`find_coincidences`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Comb {
    /// Its fundamental, Hz (fitted to its members).
    pub hz: f64,
    /// How many unmatched peaks are its harmonics.
    pub members: usize,
}

/// A matched peak that is also a harmonic of a [`Comb`] of unmatched peaks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Coincidence {
    /// The peak's frequency, Hz.
    pub hz: f64,
    /// The line it is matched to, e.g. `odd 37 0`.
    pub line: String,
    /// The comb.
    pub comb: Comb,
    /// Which of its harmonics the peak is.
    pub harmonic: u32,
}

/// The matched peaks that are also harmonics of a comb of `unmatched` peaks: a fundamental
/// that at least 5 of the 40 strongest unmatched peaks are harmonics of, each within its
/// match tolerance scaled to the harmonic (the candidates are the spacings of neighbouring
/// strong peaks, the fundamental then fitted to its members by least squares). A matched peak
/// within its own tolerance (its [`Evidence::tolerance_hz`]) of one of the comb's harmonics is
/// a coincidence: the drive line and the comb's harmonic share its frequency.
pub fn find_coincidences(matched: &[Match], unmatched: &[Unmatched]) -> Vec<Coincidence> {
    let Some(comb) = strongest_comb(unmatched) else {
        return Vec::new();
    };
    matched
        .iter()
        .filter_map(|m| {
            let harmonic = (m.measured_hz / comb.hz).round();
            let tolerance = m.evidence.map_or(0.0, |e| e.tolerance_hz) + 0.005 * comb.hz;
            (harmonic >= 1.0 && (m.measured_hz - harmonic * comb.hz).abs() <= tolerance).then(
                || Coincidence {
                    hz: m.measured_hz,
                    line: format!("{} {} {}", m.family.name(), m.n, m.k),
                    comb,
                    harmonic: harmonic as u32,
                },
            )
        })
        .collect()
}

/// The comb of `unmatched` peaks with the most members, if any ([`find_coincidences`]).
fn strongest_comb(unmatched: &[Unmatched]) -> Option<Comb> {
    let mut strong: Vec<&Unmatched> = unmatched.iter().take(40).collect();
    strong.sort_by(|a, b| a.hz.total_cmp(&b.hz));
    let mut best: Option<Comb> = None;
    for pair in strong.windows(2) {
        let candidate = pair[1].hz - pair[0].hz;
        if candidate.is_nan() || candidate <= 0.0 {
            continue;
        }
        // Members: strong peaks within 0.5 % of the spacing of a harmonic.
        let members: Vec<(f64, f64)> = strong
            .iter()
            .map(|u| (u.hz, (u.hz / candidate).round()))
            .filter(|&(hz, m)| m >= 1.0 && (hz - m * candidate).abs() <= 0.005 * candidate)
            .collect();
        if members.len() < 5 {
            continue;
        }
        let fitted = members.iter().map(|(hz, m)| hz * m).sum::<f64>()
            / members.iter().map(|(_, m)| m * m).sum::<f64>();
        if best.is_none_or(|b| members.len() > b.members) {
            best = Some(Comb {
                hz: fitted,
                members: members.len(),
            });
        }
    }
    best
}

/// The cluster of the feature `lines` (in increasing frequency) that the peak `p` holds, at the
/// record's `resolution` (Hz).
fn cluster_of(lines: &[&crate::features::FeatureLine], resolution: f64, p: &Peak) -> Cluster {
    Cluster {
        name: cluster_name(lines),
        members: lines
            .iter()
            .map(|l| ClusterMember {
                family: l.family,
                n: l.n,
                k: l.k,
                m: l.m,
                hz: l.hz,
            })
            .collect(),
        resolution_hz: resolution,
        measured_hz: p.frequency,
        amplitude: p.amplitude,
    }
}

/// The name of a cluster of `lines` (in increasing frequency): each family and order with the
/// range of its sideband indices, e.g. `C0 2 k-2..2 + C- 2 k-6..-2`.
fn cluster_name(lines: &[&crate::features::FeatureLine]) -> String {
    let mut groups: Vec<(Family, u32, i32, i32)> = Vec::new();
    for l in lines {
        match groups.iter_mut().find(|g| g.0 == l.family && g.1 == l.n) {
            Some(g) => {
                g.2 = g.2.min(l.k);
                g.3 = g.3.max(l.k);
            }
            None => groups.push((l.family, l.n, l.k, l.k)),
        }
    }
    groups
        .iter()
        .map(|&(family, n, lo, hi)| {
            if lo == hi {
                format!("{} {n} {lo}", family.name())
            } else {
                format!("{} {n} k{lo}..{hi}", family.name())
            }
        })
        .collect::<Vec<_>>()
        .join(" + ")
}

/// Shares of the spectral energy (sum of squared amplitudes over the bins, DC left out), each in
/// [0, 1], summing to 1: bins within the tolerance of a line go to its group, bins within
/// [`MESH_BAND`] of a meshing harmonic to `mesh_band`, the rest to `other`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct EnergyShare {
    /// The even-order carrier families `C0`, `C−`, `C+` with their sidebands.
    pub carriers: f64,
    /// Odd orders of fn.
    pub odd_orders: f64,
    /// Harmonics of the output frequency.
    pub output_harmonics: f64,
    /// The meshing frequency's band(s).
    pub mesh_band: f64,
    /// The faults' families (docs/model.md §13.5; 0 when none is listed).
    #[serde(default)]
    pub faults: f64,
    /// Everything else.
    pub other: f64,
}

/// Half-width of the meshing band, as a fraction of the meshing frequency (1 %).
pub const MESH_BAND: f64 = 0.01;

/// Assigns each peak to the nearest feature line within `tolerance_hz`; the others are
/// unmatched (strongest first).
///
/// The families overlap: `C−` is the `−(n − 1)` sideband of `C0`, `C+` the `−2` sideband of `C−`.
/// Of lines at the same frequency (within 1e-9 Hz) the one with the smallest `|k|` is named,
/// so a carrier is reported as a carrier.
pub fn match_peaks(
    peaks: &[Peak],
    features: &FeatureSet,
    tolerance_hz: f64,
) -> (Vec<Match>, Vec<Unmatched>) {
    let mut matched = Vec::new();
    let mut unmatched = Vec::new();
    for p in peaks {
        let distance = |hz: f64| (hz - p.frequency).abs();
        let closest = features
            .lines
            .iter()
            .map(|l| distance(l.hz))
            .fold(f64::INFINITY, f64::min);
        let nearest = features
            .lines
            .iter()
            .filter(|l| distance(l.hz) <= closest + 1e-9)
            .min_by_key(|l| l.k.unsigned_abs())
            .map(|l| (l, distance(l.hz)));
        match nearest {
            Some((l, d)) if d <= tolerance_hz => matched.push(Match {
                family: l.family,
                n: l.n,
                k: l.k,
                m: l.m,
                predicted_hz: l.hz,
                measured_hz: p.frequency,
                amplitude: p.amplitude,
                evidence: None,
            }),
            _ => unmatched.push(Unmatched {
                hz: p.frequency,
                amplitude: p.amplitude,
            }),
        }
    }
    matched.sort_by(|a, b| a.predicted_hz.total_cmp(&b.predicted_hz));
    unmatched.sort_by(|a, b| b.amplitude.total_cmp(&a.amplitude));
    (matched, unmatched)
}

/// How the energy of `spectrum` divides among the feature groups (see [`EnergyShare`]).
pub fn energy_share(spectrum: &Spectrum, features: &FeatureSet, tolerance_hz: f64) -> EnergyShare {
    let mut lines: Vec<(f64, Family)> = features.lines.iter().map(|l| (l.hz, l.family)).collect();
    lines.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mesh: Vec<f64> = features
        .lines
        .iter()
        .filter(|l| l.family == Family::Mesh)
        .map(|l| l.hz)
        .collect();
    let mut share = EnergyShare::default();
    let mut total = 0.0;
    // The first line at or above the bin's frequency: the bins rise, so it only moves up (what
    // `lines.partition_point(|l| l.0 < f)` finds, without a search per bin).
    let mut at = 0;
    // Amplitudes far from 1 (beyond 2^±200) are scaled by a power of two, exactly, so that their
    // squares neither overflow nor underflow: the shares are ratios.
    let largest = spectrum
        .amplitude
        .iter()
        .skip(1)
        .fold(0.0f64, |m, a| m.max(a.abs()));
    let k = crate::signal::scale_exponent(largest);
    for (i, a) in spectrum.amplitude.iter().enumerate().skip(1) {
        let f = spectrum.frequency(i);
        let a = k.map_or(*a, |k| crate::signal::times_pow2(*a, k));
        let e = a * a;
        total += e;
        while at < lines.len() && lines[at].0 < f {
            at += 1;
        }
        let near = [at.checked_sub(1), Some(at)]
            .into_iter()
            .flatten()
            .filter_map(|j| lines.get(j))
            .map(|l| ((l.0 - f).abs(), l.1))
            .filter(|(d, _)| *d <= tolerance_hz)
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let slot = match near.map(|n| n.1) {
            Some(Family::CarrierInput | Family::CarrierMinus | Family::CarrierPlus) => {
                &mut share.carriers
            }
            Some(Family::OddOrder) => &mut share.odd_orders,
            Some(Family::OutputHarmonic) => &mut share.output_harmonics,
            Some(Family::Mesh) => &mut share.mesh_band,
            Some(f) if f.is_fault() => &mut share.faults,
            Some(_) => &mut share.other,
            None if mesh.iter().any(|m| (f - m).abs() <= MESH_BAND * m) => &mut share.mesh_band,
            None => &mut share.other,
        };
        *slot += e;
    }
    if total > 0.0 {
        for v in [
            &mut share.carriers,
            &mut share.odd_orders,
            &mut share.output_harmonics,
            &mut share.mesh_band,
            &mut share.faults,
            &mut share.other,
        ] {
            *v /= total;
        }
    }
    share
}

/// The carriers `C0`, `C−`, `C+` of orders 2..=`max_order` as multiples of fn: `n`,
/// `n − (n − 1) r`, `n − (n + 1) r` with `r = ±1/ratio` (+ when the output turns with the input).
fn carrier_multiples(ratio: f64, same_direction: bool, max_order: u32) -> Vec<f64> {
    let r = if same_direction {
        1.0 / ratio
    } else {
        -1.0 / ratio
    };
    (2..=max_order)
        .step_by(2)
        .flat_map(|n| {
            let n = n as f64;
            [n, n - (n - 1.0) * r, n - (n + 1.0) * r]
        })
        .collect()
}

/// The standard deviation, Hz, of an input frequency `input_hz` estimated from the carriers of
/// `peaks` ([`estimate_input_hz`], same `ratio`, `same_direction`, `max_order`): each carrier
/// found within two bins of its prediction `m fn` gives fn with the deviation of its frequency
/// over `m` ([`crate::signal::frequency_sigma_factor`]); their inverse-variance combination's
/// (docs/model.md §9.16). Infinite if none is found.
pub fn input_sigma_hz(
    spectrum: &Spectrum,
    peaks: &[Peak],
    ratio: f64,
    same_direction: bool,
    input_hz: f64,
    max_order: u32,
) -> f64 {
    let factor = crate::signal::frequency_sigma_factor(spectrum);
    let window = 2.0 * spectrum.frequency_step;
    let mut information = 0.0;
    for m in carrier_multiples(ratio, same_direction, max_order) {
        let nearest = peaks
            .iter()
            .filter(|p| (p.frequency - m * input_hz).abs() <= window)
            .max_by(|a, b| a.amplitude.total_cmp(&b.amplitude));
        if let Some(p) = nearest.filter(|p| p.amplitude > 0.0) {
            let sigma = factor * p.floor / p.amplitude / m;
            if sigma > 0.0 {
                information += 1.0 / (sigma * sigma);
            }
        }
    }
    1.0 / information.sqrt()
}

/// The input frequency fn that best explains the carrier families of `peaks`, searched over
/// `[low_hz, high_hz]`, for a drive whose output turns at `fn / ratio` (`same_direction`: with
/// the input, as when the flexspline is fixed).
///
/// Two stages: a comb search scores each candidate fn (on a grid finer than the spectrum's bin
/// divided by twice the highest order) by the summed spectrum amplitude at its predicted
/// carriers `C0`, `C−`, `C+` of orders 2..=`max_order`; then every peak within two bins of a
/// predicted carrier that the record resolves from the other carriers (at least the window's
/// main-lobe half-width away from each) gives its own estimate (its frequency over the carrier's multiple of fn), and
/// these are averaged with weights `(multiple · amplitude)²`, since a higher order and a stronger
/// line pin fn more tightly. Returns `None` if no carrier is found.
pub fn estimate_input_hz(
    spectrum: &Spectrum,
    peaks: &[Peak],
    ratio: f64,
    same_direction: bool,
    (low_hz, high_hz): (f64, f64),
    max_order: u32,
) -> Option<f64> {
    let multiples = carrier_multiples(ratio, same_direction, max_order);
    let top = multiples.iter().cloned().fold(1.0, f64::max);
    let amplitude_at = |f: f64| -> f64 {
        let x = (f - spectrum.start_frequency) / spectrum.frequency_step;
        let i = x.floor();
        if i < 0.0 || i as usize + 1 >= spectrum.len() {
            return 0.0;
        }
        let (i, w) = (i as usize, x - i);
        spectrum.amplitude[i] * (1.0 - w) + spectrum.amplitude[i + 1] * w
    };
    let step = spectrum.frequency_step / (2.0 * top);
    let count = ((high_hz - low_hz) / step).ceil().max(1.0) as usize;
    let (mut best, mut best_score) = (None, 0.0);
    for j in 0..=count {
        let f = low_hz + j as f64 * step;
        let score: f64 = multiples.iter().map(|m| amplitude_at(m * f)).sum();
        if score > best_score {
            (best, best_score) = (Some(f), score);
        }
    }
    let coarse = best?;
    let window = 2.0 * spectrum.frequency_step;
    // Only carriers the record resolves from every other carrier give their own estimate: on a
    // short record C0 and C− of one order share a peak, which is neither's frequency.
    let resolution = spectrum.window.main_lobe_half_width() * spectrum.bin_width();
    let isolated = |m: f64| {
        multiples
            .iter()
            .all(|&o| o == m || ((o - m) * coarse).abs() >= resolution)
    };
    let (mut sum, mut weights) = (0.0, 0.0);
    for m in multiples.iter().filter(|&&m| isolated(m)) {
        let predicted = m * coarse;
        let nearest = peaks
            .iter()
            .filter(|p| (p.frequency - predicted).abs() <= window)
            .max_by(|a, b| a.amplitude.total_cmp(&b.amplitude));
        if let Some(p) = nearest {
            let w = (m * p.amplitude).powi(2);
            sum += w * p.frequency / m;
            weights += w;
        }
    }
    Some(if weights > 0.0 { sum / weights } else { coarse })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::features::{feature_lines, FeatureOptions};
    use crate::kinematics::{FixedPart, Kinematics};
    use crate::signal::{amplitude_spectrum, find_peaks, Detrend, PeakOptions, Window};

    /// A signal built from the carrier families at `fn_hz` (200/202 teeth), plus white noise.
    fn carriers(fn_hz: f64, seconds: f64, noise: f64) -> (Vec<f64>, f64) {
        let fs = 51200.0;
        let fc = fn_hz * 2.0 / 202.0;
        let n_samples = (seconds * fs) as usize;
        let mut state = 12345u64;
        let mut lines = Vec::new();
        for n in (2..=10).step_by(2) {
            let n = n as f64;
            let a = 1.0 / n;
            lines.push((n * fn_hz, a));
            lines.push((n * fn_hz - (n - 1.0) * fc, 1.3 * a));
            lines.push((n * fn_hz - (n + 1.0) * fc, 0.2 * a));
            lines.push((n * fn_hz + fc, 0.05 * a));
        }
        let x = (0..n_samples)
            .map(|k| {
                let t = k as f64 / fs;
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let u = (state >> 11) as f64 / (1u64 << 52) as f64 - 1.0;
                lines
                    .iter()
                    .enumerate()
                    .map(|(i, (f, a))| a * (std::f64::consts::TAU * f * t + i as f64).sin())
                    .sum::<f64>()
                    + noise * u
            })
            .collect();
        (x, fs)
    }

    #[test]
    fn estimates_an_off_nominal_input_speed_from_the_spectrum_alone() {
        // The paper's rig ran at 200.05 Hz where 200 Hz was nominal: fn off by 0.0125 Hz.
        for true_fn in [50.0125, 49.993] {
            let (x, fs) = carriers(true_fn, 20.0, 0.05);
            let s = amplitude_spectrum(&x, fs, Window::Hann, Detrend::Mean).unwrap();
            let peaks = find_peaks(&s, &PeakOptions::default());
            let est = estimate_input_hz(&s, &peaks, 101.0, true, (49.0, 51.0), 10).unwrap();
            eprintln!(
                "fn {true_fn}: estimated {est}, error {:.2e} Hz",
                est - true_fn
            );
            assert!(
                (est - true_fn).abs() < 0.005,
                "estimated {est} for {true_fn}"
            );
            assert!(
                (est - true_fn).abs() < 5e-4,
                "estimated {est} for {true_fn}: worse than expected"
            );
        }
    }

    #[test]
    fn matches_carriers_and_shares_energy() {
        let (x, fs) = carriers(50.0, 20.2, 1e-4);
        let s = amplitude_spectrum(&x, fs, Window::Hann, Detrend::Mean).unwrap();
        let peaks = find_peaks(&s, &PeakOptions::default());
        let k = Kinematics::new(200, 202, FixedPart::Flexspline, 50.0);
        let features = feature_lines(&k, FeatureOptions::default());
        let (matched, unmatched) = match_peaks(&peaks, &features, 2.0 * s.frequency_step);
        for n in [4, 8, 10] {
            for family in [
                Family::CarrierInput,
                Family::CarrierMinus,
                Family::CarrierPlus,
            ] {
                let m = matched
                    .iter()
                    .find(|m| m.family == family && m.n == n && m.k == 0);
                let m = m.unwrap_or_else(|| panic!("{} n = {n} not matched", family.name()));
                assert!((m.measured_hz - m.predicted_hz).abs() < 1e-3, "{m:?}");
            }
        }
        assert!(unmatched.is_empty(), "{unmatched:?}");
        let e = energy_share(&s, &features, 2.0 * s.frequency_step);
        assert!(e.carriers > 0.99, "{e:?}");
        let sum = e.carriers + e.odd_orders + e.output_harmonics + e.mesh_band + e.other;
        assert!((sum - 1.0).abs() < 1e-12);
        // The spectrum 2^±700 times as large (its squares overflow or underflow: the shares
        // were NaN or 0/0): the same shares, bit for bit; 1e200 times, within round-off.
        for k in [700, -700] {
            let mut big = s.clone();
            big.amplitude
                .iter_mut()
                .for_each(|a| *a = crate::signal::times_pow2(*a, k));
            let b = energy_share(&big, &features, 2.0 * s.frequency_step);
            assert_eq!(b, e, "2^{k}");
        }
        let mut big = s.clone();
        big.amplitude.iter_mut().for_each(|a| *a *= 1e200);
        let b = energy_share(&big, &features, 2.0 * s.frequency_step);
        assert!((b.carriers - e.carriers).abs() < 1e-12, "{b:?}");
    }
}
