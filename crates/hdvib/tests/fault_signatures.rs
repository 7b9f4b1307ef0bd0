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
use hdvib::features::Family;
use hdvib::simulate::{no_progress, SimOptions};
use hdvib::{Channel, Config, Model, Preset};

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
    };
    let features = envelope_features(k, 10)
        .unwrap()
        .with_lines(families.lines(k.input_hz));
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
    // 6 sidebands, and each harmonic's beat against its modulation): the kurtogram's band holds
    // the impulses of the defect meeting the load zone's edges, and its envelope's strongest line
    // is one of the defect's family. A ball's: the cage's passing of the zone's four edges
    // (cage n = 4, 108.7 Hz) or the strikes' beat against it (BSF n = 2, k = −42, 1.37 Hz).
    for (location, contact, expected) in [
        ("outer_race", "hertz", &[Family::Bpfo][..]),
        ("inner_race", "hertz", &[Family::Bpfi][..]),
        ("ball", "hertz", &[Family::Cage, Family::Bsf][..]),
        ("ball", "linear", &[Family::Cage, Family::Bsf][..]),
    ] {
        let r = bearing_envelope(location, contact, None, None, 5, 6);
        let top = r.peaks[0];
        let m = named(&r, top.hz).unwrap_or_else(|| {
            panic!("{location} ({contact}): the strongest peak {top:?} is unnamed")
        });
        eprintln!(
            "{location} ({contact}): band {:?}, kurtosis {:.1}: strongest {:.4} Hz = {:?} n = {} k = {} ({:.4} Hz)",
            r.band, r.band_kurtosis.unwrap(), top.hz, m.family, m.n, m.k, m.predicted_hz
        );
        assert!(
            expected.contains(&m.family),
            "{location} ({contact}): {m:?}"
        );
        assert!((m.measured_hz - m.predicted_hz).abs() < 0.01, "{m:?}");
    }
}
