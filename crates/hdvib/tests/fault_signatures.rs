//! Each fault shows its signature where the features of docs/model.md §13.5 put it, in the
//! housing sensor's channel `sensor.acc` of the exp1 drive: a flexspline tooth's root crack raises
//! the C0 carriers (2n fn, its tooth-pass harmonics) and leaves C− and C+; a circular spline
//! tooth's raises C− and C+ and leaves C0; each bearing defect's envelope spectrum (2-6 kHz, above
//! the housing mode) has its own family at its strongest fault line, near its strongest peak.
//!
//! `hdvib envelope --auto` names each bearing defect at its strongest envelope line too
//! (docs/model.md §13.3, §13.5).

use hdvib::analysis::{
    analyze_envelope, envelope_features, EnvelopeBand, EnvelopeOptions, FaultFamilies,
};
use hdvib::features::{ChannelKind, Family, FeatureLine, SeenIn};
use hdvib::simulate::{no_progress, SimOptions};
use hdvib::{Channel, Config, Model, Preset};

mod common;

fn sensor_acc(faults: &str, duration: Option<f64>) -> (Vec<f64>, Config) {
    let text = format!(
        "[rollers]\norbit = {{ ball_diameter = 0.00476, pitch_diameter = 0.0548, contact_angle = 0.0 }}\n{faults}"
    );
    let mut c = hdvib::config::load(
        Preset::Exp1,
        Some(hdvib::config::ConfigText {
            name: "faults.toml",
            text: &text,
        }),
        &[],
    )
    .unwrap_or_else(|e| panic!("{e}"));
    match duration {
        Some(d) => c.simulation.duration = Some(d),
        None => c.simulation.periods = 2,
    }
    let model = Model::new(&c).unwrap();
    let r = model
        .simulate(
            &SimOptions::from(&c.simulation),
            &[Channel::parse("sensor.acc").unwrap()],
            &mut no_progress,
        )
        .unwrap();
    (r.channel("sensor.acc").unwrap().to_vec(), c)
}

/// The one-sided amplitude at `hz` of a record of whole response periods (every line on a bin:
/// the rectangular window reads it exactly).
fn line(x: &[f64], hz: f64) -> f64 {
    let n = x.len() as f64;
    let (mut re, mut im) = (0.0, 0.0);
    for (k, v) in x.iter().enumerate() {
        let (s, c) = (std::f64::consts::TAU * hz * k as f64 / 51_200.0).sin_cos();
        re += v * c;
        im -= v * s;
    }
    2.0 * re.hypot(im) / n
}

#[test]
fn tooth_defects_raise_their_own_carrier_families() {
    let (fn_, fc) = (50.0, 100.0 / 202.0);
    let (healthy, _) = sensor_acc("", None);
    let db = |x: &[f64], hz: f64| 20.0 * (line(x, hz) / line(&healthy, hz)).log10();
    let (fs_tooth, _) = sensor_acc(
        "[[faults]]\nkind = \"tooth\"\npart = \"flexspline\"\nstiffness_loss = 0.2\n",
        None,
    );
    let (cs_tooth, _) = sensor_acc(
        "[[faults]]\nkind = \"tooth\"\npart = \"circular_spline\"\nstiffness_loss = 0.2\n",
        None,
    );
    for n in [4.0, 6.0] {
        let (c0, cm, cp) = (n * fn_, n * fn_ - (n - 1.0) * fc, n * fn_ - (n + 1.0) * fc);
        // The flexspline tooth passes the zones at 2 fn: C0 = n fn rises, C− and C+ stay.
        assert!(
            db(&fs_tooth, c0) > 15.0,
            "n = {n}: C0 {:.1} dB",
            db(&fs_tooth, c0)
        );
        assert!(db(&fs_tooth, cm).abs() < 1.5 && db(&fs_tooth, cp).abs() < 1.5);
        // The circular spline tooth at 2 (fn − fc): C− and C+ rise, C0 stays.
        assert!(
            db(&cs_tooth, cm) > 10.0 && db(&cs_tooth, cp) > 20.0,
            "n = {n}"
        );
        assert!(
            db(&cs_tooth, c0).abs() < 1.5,
            "n = {n}: C0 {:.1} dB",
            db(&cs_tooth, c0)
        );
    }
}

/// The envelope report of `sensor.acc` with a bearing defect at `location` (depth 0.1 µm, the
/// `contact` law) over `duration` s (`None`: two response periods, 4.04 s), in `band` (`None`:
/// the kurtogram's, as `hdvib envelope --auto` chooses it for a run's `sensor.acc`: below the
/// anti-alias cutoff, the finest bands fitting the faults), with the drive's and the fault's
/// families (`harmonics`, `sidebands`) matched.
fn bearing_envelope(
    location: &str,
    contact: &str,
    duration: Option<f64>,
    band: Option<(f64, f64)>,
    harmonics: u32,
    sidebands: u32,
) -> hdvib::analysis::EnvelopeReport {
    let (x, c) = sensor_acc(
        &format!(
            "[[faults]]\nkind = \"bearing\"\nlocation = \"{location}\"\ndepth = 1e-7\ncontact = \"{contact}\"\n"
        ),
        duration,
    );
    let model = Model::new(&c).unwrap();
    let k = model.kinematics();
    let unit = hdvib::kinematics::Kinematics::new(200, 202, c.drive.fixed, 1.0);
    let families = FaultFamilies {
        per_input_hz: hdvib::faults::fault_frequencies(
            &c.faults,
            c.rollers.orbit.as_ref(),
            c.rollers.count,
            &unit,
        ),
        harmonics,
        sidebands,
        channel: Some(hdvib::features::ChannelKind::Translation),
    };
    let features = envelope_features(k, 10)
        .unwrap()
        .with_lines(families.envelope_lines(k.input_hz));
    let band = match band {
        Some((low_hz, high_hz)) => EnvelopeBand::Given { low_hz, high_hz },
        None => EnvelopeBand::Auto {
            max_level: hdvib::analysis::kurtogram_level_for_faults(&features, 51_200.0),
            max_hz: Some(c.sensor.antialias_cutoff * 51_200.0),
        },
    };
    analyze_envelope(&x, 51_200.0, &EnvelopeOptions::new(band), Some(&features))
        .unwrap()
        .report
}

/// The line matched to the peak of `report` at `hz`, if any.
/// The line the peak at `hz` is matched to or, for a peak that holds several unresolved lines
/// (a cluster), the member nearest it (as a match without evidence).
fn named(report: &hdvib::analysis::EnvelopeReport, hz: f64) -> Option<hdvib::analysis::Match> {
    if let Some(m) = report
        .matched
        .iter()
        .find(|m| (m.measured_hz - hz).abs() < 1e-9)
    {
        return Some(*m);
    }
    let c = report
        .clusters
        .iter()
        .find(|c| (c.measured_hz - hz).abs() < 1e-9)?;
    let l = c
        .members
        .iter()
        .min_by(|a, b| (a.hz - hz).abs().total_cmp(&(b.hz - hz).abs()))?;
    Some(hdvib::analysis::Match {
        family: l.family,
        n: l.n,
        k: l.k,
        m: l.m,
        predicted_hz: l.hz,
        measured_hz: c.measured_hz,
        amplitude: c.amplitude,
        evidence: None,
    })
}

#[test]
fn each_bearing_defect_has_its_family_among_the_envelope_s_strongest_peaks() {
    // In 2-6 kHz (above the housing mode) each defect's own line is its strongest fault line,
    // within 1.5 dB of the strongest peak: BPFO, BPFI, and for a ball the cage's passing of the
    // load zone (twice the cage's speed relative to the cam). The outer race's strongest peak
    // is the load zone's passing of the defect itself, at 2 fn, which is also C0's n = 2.
    for (location, expected) in [
        ("outer_race", (Family::Bpfo, 1)),
        ("inner_race", (Family::Bpfi, 1)),
        ("ball", (Family::Cage, 2)),
    ] {
        let r = bearing_envelope(location, "hertz", Some(0.6), Some((2000.0, 6000.0)), 3, 2);
        let top = r.peaks[0];
        let fault = r
            .peaks
            .iter()
            .find_map(|p| named(&r, p.hz).filter(|m| m.family.is_fault()))
            .unwrap_or_else(|| panic!("{location}: no fault line among the peaks"));
        eprintln!(
            "{location}: strongest peak {:.3} Hz ({:?}), strongest fault line {:?} at {:.2} of it",
            top.hz,
            named(&r, top.hz).map(|m| (m.family, m.n, m.k)),
            (fault.family, fault.n, fault.k),
            fault.amplitude / top.amplitude
        );
        assert_eq!(
            (fault.family, fault.n, fault.k),
            (expected.0, expected.1, 0)
        );
        assert!(
            fault.amplitude > 0.84 * top.amplitude,
            "{location}: {fault:?} vs {top:?}"
        );
        if location == "outer_race" {
            assert!((top.hz - 100.0).abs() < 2.0, "{top:?}");
        } else {
            assert_eq!(fault.measured_hz, top.hz);
        }
    }
}

#[test]
fn envelope_auto_names_each_bearing_defect_at_its_strongest_peak() {
    // As `hdvib envelope RUN --channel sensor.acc --auto` with the run's faults (5 harmonics,
    // 6 sidebands, at most the load zone's 4 orders): the kurtogram's band holds the impulses of
    // the defect meeting the load zone's edges, and its envelope's strongest line is one of the
    // defect's family: a ball's (Hertzian contact) the cage's passing of the zones (cage n = 4,
    // 108.7 Hz). With the linear contact's force steps, the strongest line is the strikes' slow
    // beat against the zones (2 · 2 BSF − 21 · 2 (fi − fcage) = 1.370 Hz), a 21st order of the
    // zone's passing that no family lists (`None`): it must not be named a fault's.
    for (location, contact, expected) in [
        ("outer_race", "hertz", Some(Family::Bpfo)),
        ("inner_race", "hertz", Some(Family::Bpfi)),
        ("ball", "hertz", Some(Family::Cage)),
        ("ball", "linear", None),
    ] {
        let r = bearing_envelope(location, contact, None, None, 5, 6);
        let top = r.peaks[0];
        let m = named(&r, top.hz);
        eprintln!(
            "{location} ({contact}): band {:?}, kurtosis {:.1}: strongest {:.4} Hz = {m:?}",
            r.band,
            r.band_kurtosis.unwrap(),
            top.hz
        );
        match expected {
            Some(family) => {
                let m = m.unwrap_or_else(|| {
                    panic!("{location} ({contact}): the strongest peak {top:?} is unnamed")
                });
                assert_eq!(m.family, family, "{location} ({contact}): {m:?}");
                assert!((m.measured_hz - m.predicted_hz).abs() < 0.01, "{m:?}");
            }
            None => {
                assert!((top.hz - 1.370).abs() < 0.01, "{top:?}");
                assert!(m.is_none_or(|m| !m.family.is_fault()), "{m:?}");
            }
        }
    }
}

/// `channels` of the exp1 drive with `fixed` held and `faults` (TOML), over one response period
/// (every line on a bin of [`line`]).
fn record(fixed: &str, faults: &str, channels: &[&str]) -> (Vec<Vec<f64>>, Config) {
    let text = format!("[drive]\nfixed = \"{fixed}\"\n[simulation]\nperiods = 1\n{faults}");
    let c = hdvib::config::load(
        Preset::Exp1,
        Some(hdvib::config::ConfigText {
            name: "tooth.toml",
            text: &text,
        }),
        &[],
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let channels: Vec<Channel> = channels
        .iter()
        .map(|c| Channel::parse(c).unwrap())
        .collect();
    let r = Model::new(&c)
        .unwrap()
        .simulate(
            &SimOptions::from(&c.simulation),
            &channels,
            &mut no_progress,
        )
        .unwrap();
    let x = channels
        .iter()
        .map(|ch| r.channel(&ch.to_string()).unwrap().to_vec())
        .collect();
    (x, c)
}

/// The fault lines of `c`'s faults that a spectrum of a channel of kind `kind` shows.
fn fault_lines_of(c: &Config, kind: ChannelKind) -> Vec<FeatureLine> {
    let families = hdvib::faults::families(
        &c.faults,
        c.rollers.orbit.as_ref(),
        c.rollers.count,
        (
            (c.drive.flexspline_teeth, c.drive.circular_spline_teeth),
            c.drive.fixed,
        ),
        3,
        6,
    );
    FaultFamilies {
        channel: Some(kind),
        ..families
    }
    .lines(50.0)
}

/// docs/model.md §13.5: a tooth defect on either part, with either part fixed (stiffness loss
/// 0.3): every tooth line the families list for a translation (`yf.acc`) and a torsion
/// (`tc.acc`) is raised over the healthy drive by more than 5 dB there, the torsion's lines of
/// a turning part stay as they are in the translation, and the lines of the listing before
/// (`2j fr ± fn`) hold nothing but rounding, healthy or faulty.
#[test]
fn tooth_families_are_the_lines_a_tooth_defect_raises_in_each_channel_kind() {
    let fc = 100.0 / 202.0;
    for (fixed, part, part_hz) in [
        ("flexspline", "flexspline", 0.0),
        ("flexspline", "circular_spline", fc),
        ("circular_spline", "flexspline", -0.5),
        ("circular_spline", "circular_spline", 0.0),
    ] {
        let (healthy, _) = record(fixed, "", &["yf.acc", "tc.acc"]);
        let (faulty, c) = record(
            fixed,
            &format!("[[faults]]\nkind = \"tooth\"\npart = \"{part}\"\nstiffness_loss = 0.3\n"),
            &["yf.acc", "tc.acc"],
        );
        let fr: f64 = 50.0 - part_hz;
        let case = format!("{part} tooth, {fixed} fixed");
        for (i, kind) in [ChannelKind::Translation, ChannelKind::Torsion]
            .into_iter()
            .enumerate()
        {
            let lines = fault_lines_of(&c, kind);
            let tooth: Vec<&FeatureLine> = lines
                .iter()
                .filter(|l| l.family == Family::ToothPass)
                .collect();
            // A fixed part: one line per harmonic, in both; a turning one: two in translation,
            // one in torsion.
            let per = match (part_hz == 0.0, kind) {
                (true, _) | (false, ChannelKind::Torsion) => 1,
                (false, ChannelKind::Translation) => 2,
            };
            assert_eq!(tooth.len(), 3 * per, "{case}: {tooth:?}");
            for l in &tooth {
                let (before, after) = (line(&healthy[i], l.hz), line(&faulty[i], l.hz));
                eprintln!(
                    "{case}, {kind:?}: n = {} k = {:+} {:.4} Hz: {before:.2e} -> {after:.2e}",
                    l.n, l.k, l.hz
                );
                assert!(
                    after > 1.8 * before,
                    "{case}, {kind:?}: {l:?}: {before:.3e} -> {after:.3e}"
                );
            }
            for j in 1..=3 {
                let pass = f64::from(2 * j) * fr;
                for old in [pass - 50.0, pass + 50.0] {
                    let a = line(&faulty[i], old.abs());
                    assert!(a < 1e-12, "{case}, {kind:?}: {old} Hz holds {a:.3e}");
                }
                if part_hz != 0.0 && kind == ChannelKind::Translation {
                    let (before, after) = (line(&healthy[i], pass), line(&faulty[i], pass));
                    let db = 20.0 * (after / before).log10();
                    assert!(db.abs() < 1.5, "{case}: {pass} Hz in yf.acc {db:.2} dB");
                }
            }
        }
    }
}

/// Issue 24 item 2, docs/model.md §13.5: exp1 with a ball defect (width 1 mm, depth 0.1 µm),
/// two periods, the envelope of `yf.acc` in 5-7.5 kHz: the line at twice the cage's speed
/// against the housing (45.65 Hz, the |projection| of the ball's force on the sensor's axis) is
/// the cage family's (n = 0, m = 2), and the strongest line, the strikes' slow beat against the
/// load zone at 1.37 Hz (2 · 2 BSF − 21 · 2 (fi − fcage)), is no fault family's: the zone's
/// window holds its orders 1-4, not a 21st.
#[test]
fn a_ball_defect_s_envelope_names_the_cage_against_the_housing_and_no_beat() {
    let text = "[rollers]\norbit = { ball_diameter = 0.00476, pitch_diameter = 0.0548, contact_angle = 0.0 }\n\
                [simulation]\nperiods = 2\n\
                [[faults]]\nkind = \"bearing\"\nlocation = \"ball\"\nwidth = 1e-3\ndepth = 1e-7\n";
    let c = hdvib::config::load(
        Preset::Exp1,
        Some(hdvib::config::ConfigText {
            name: "ball.toml",
            text,
        }),
        &[],
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let (x, fs, _) = common::simulate_channel(&c, "yf.acc");
    let families = FaultFamilies {
        channel: ChannelKind::of_name("yf.acc"),
        ..hdvib::faults::families(
            &c.faults,
            c.rollers.orbit.as_ref(),
            c.rollers.count,
            ((200, 202), c.drive.fixed),
            5,
            6,
        )
    };
    let features = envelope_features(&c.kinematics(), 10)
        .unwrap()
        .with_lines(families.envelope_lines(50.0));
    let band = EnvelopeBand::Given {
        low_hz: 5000.0,
        high_hz: 7500.0,
    };
    let report = analyze_envelope(&x, fs, &EnvelopeOptions::new(band), Some(&features))
        .unwrap()
        .report;
    let near = |hz: f64| {
        report
            .peaks
            .iter()
            .find(|p| (p.hz - hz).abs() < 0.05)
            .unwrap_or_else(|| panic!("no peak near {hz} Hz: {:?}", &report.peaks[..10]))
            .hz
    };
    let twice_cage = near(45.65);
    let m = named(&report, twice_cage).expect("45.65 Hz matched");
    assert_eq!((m.family, m.n, m.k, m.m), (Family::Cage, 0, 0, 2), "{m:?}");
    let g = 4.76 / 54.8;
    assert!((m.predicted_hz - 50.0 * (1.0 - g)).abs() < 1e-9);
    // The strongest line: the beat, named by no fault family.
    let beat = report.peaks[0].hz;
    assert!((beat - 1.370).abs() < 0.01, "{:?}", report.peaks[0]);
    if let Some(m) = named(&report, beat) {
        assert!(!m.family.is_fault(), "1.37 Hz named {m:?}");
    }
    // Every fault line the envelope lists is one the physics gives: |k| ≤ 4, m ∈ {0, ±2}.
    assert!(features
        .lines
        .iter()
        .filter(|l| l.family.is_fault())
        .all(|l| l.k.abs() <= 4
            && [-2, 0, 2].contains(&l.m)
            && l.seen_in == SeenIn::TranslationEnvelope));
}
