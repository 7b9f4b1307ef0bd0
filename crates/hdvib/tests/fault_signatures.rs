//! Each fault shows its signature where the features of docs/model.md §13.5 put it, in the
//! housing sensor's channel `sensor.acc` of the exp1 drive: a flexspline tooth's root crack raises
//! the C0 carriers (2n fn, its tooth-pass harmonics) and leaves C− and C+; a circular spline
//! tooth's raises C− and C+ and leaves C0; each bearing defect's envelope spectrum (2-6 kHz, above
//! the housing mode) has its own family at its strongest peak.
//!
//! (`hdvib envelope --auto` does not find these bands on a noise-free record: docs/model.md §9.14.)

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

#[test]
fn each_bearing_defect_has_its_family_at_the_envelope_s_strongest_peak() {
    // A ball's strongest envelope line is its strikes (2 BSF) or the cage's passing of the
    // load zone (twice the cage's speed relative to the cam).
    for (location, expected) in [
        ("outer_race", &[(Family::Bpfo, 1)][..]),
        ("inner_race", &[(Family::Bpfi, 1)][..]),
        ("ball", &[(Family::Bsf, 1), (Family::Cage, 2)][..]),
    ] {
        let (x, c) = sensor_acc(
            &format!("[[faults]]\nkind = \"bearing\"\nlocation = \"{location}\"\ndepth = 1e-7\n"),
            Some(0.6),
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
            harmonics: 3,
            sidebands: 2,
        };
        let features = envelope_features(k, 10)
            .unwrap()
            .with_lines(families.lines(k.input_hz));
        let options = EnvelopeOptions::new(EnvelopeBand::Given {
            low_hz: 2000.0,
            high_hz: 6000.0,
        });
        let a = analyze_envelope(&x, 51_200.0, &options, Some(&features)).unwrap();
        let strongest = a.report.peaks[0].hz;
        let m = a
            .report
            .matched
            .iter()
            .filter(|m| m.family.is_fault())
            .find(|m| (m.measured_hz - strongest).abs() < 1e-9)
            .unwrap_or_else(|| {
                panic!("{location}: the strongest peak {strongest} Hz is no fault line")
            });
        assert!(
            m.k == 0 && expected.contains(&(m.family, m.n)),
            "{location}: {m:?}"
        );
    }
}
