//! The circular-spline-fixed drive (docs/model.md §5.9): its simulated lines fall on the feature
//! frequencies of `hdvib features --fixed circular-spline`, and nowhere else above the floor.

use hdvib::analysis::{analyze, AnalyzeOptions, Speed};
use hdvib::features::Family;
use hdvib::kinematics::FixedPart;
use hdvib::simulate::{no_progress, SimOptions};
use hdvib::{Channel, Model, Preset};

mod common;

fn yf_acc(fixed: FixedPart) -> (Vec<f64>, f64, f64) {
    yf_acc_of(fixed, Preset::Exp1.config().simulation.periods)
}

/// yf.acc of exp1 with `fixed` held, over `periods` response periods.
fn yf_acc_of(fixed: FixedPart, periods: u32) -> (Vec<f64>, f64, f64) {
    let mut c = Preset::Exp1.config();
    c.drive.fixed = fixed;
    c.simulation.periods = periods;
    let (x, fs, synchronous) = common::simulate_channel(&c, "yf.acc");
    assert!(synchronous);
    (x, fs, Model::new(&c).unwrap().kinematics().response_period)
}

fn options(fixed: FixedPart) -> AnalyzeOptions {
    AnalyzeOptions {
        fixed,
        ..AnalyzeOptions::new((200, 202), Speed::Rpm(3000.0))
    }
}

#[test]
fn its_lines_are_the_circular_spline_fixed_features_and_no_others() {
    let (x, fs, period) = yf_acc(FixedPart::CircularSpline);
    // fo = fn (nc − nf)/nf = 0.5 Hz, the response period p/fn = 100/50 = 2 s.
    assert_eq!(period, 2.0);
    let a = analyze(&x, fs, &options(FixedPart::CircularSpline)).unwrap();
    let report = &a.report;
    assert!(report.warnings.is_empty(), "{:?}", report.warnings);
    // Every peak is on a feature line: matched, or within the frequency test of a sideband that
    // stands without a found neighbour or carrier (then not claimed, docs/model.md §9.16: here
    // C− 14 −4 at 704.5 Hz, 1.5e-8 m/s², 80 dB under the carriers).
    for u in &report.unmatched {
        assert!(
            report.rejected.iter().any(|m| m.measured_hz == u.hz),
            "{u:?} is on no feature line"
        );
    }
    assert!(report.rejected.len() <= 1, "{:?}", report.rejected);
    assert!(report.matched.len() > 50, "{}", report.matched.len());
    // The carriers C0 = n fn, C− = n fn + (n − 1) fo, C+ = n fn + (n + 1) fo, n = 2, 4, 6, on
    // their bins (a synchronous record of whole periods).
    for n in [2u32, 4, 6] {
        let nf = n as f64;
        for (family, hz) in [
            (Family::CarrierInput, 50.0 * nf),
            (Family::CarrierMinus, 50.0 * nf + (nf - 1.0) * 0.5),
            (Family::CarrierPlus, 50.0 * nf + (nf + 1.0) * 0.5),
        ] {
            let m = report
                .matched
                .iter()
                .find(|m| m.family == family && m.n == n && m.k == 0)
                .unwrap_or_else(|| panic!("{family:?} n = {n} missing"));
            assert!((m.predicted_hz - hz).abs() < 1e-9, "{m:?}");
            assert!((m.measured_hz - hz).abs() < 1e-6, "{m:?}");
        }
    }
    // Against the flexspline-fixed features the same record leaves peaks unmatched: the test
    // tells the two drives apart.
    let wrong = analyze(&x, fs, &options(FixedPart::Flexspline)).unwrap();
    assert!(
        wrong.report.unmatched.len() > 10,
        "{}",
        wrong.report.unmatched.len()
    );
}

#[test]
fn two_periods_lose_c0_next_to_c_minus_and_say_so_three_keep_it() {
    let c0_2 = |report: &hdvib::analysis::Report| {
        report
            .matched
            .iter()
            .find(|m| m.family == Family::CarrierInput && m.n == 2 && m.k == 0)
            .map(|m| m.measured_hz)
    };
    // 2 periods (4 s, bins of 0.25 Hz): the lines fo = 0.5 Hz apart are 2 bins apart, the Hann
    // main-lobe half-width, which the Rayleigh rule accepts.
    let (x, fs, _) = yf_acc_of(FixedPart::CircularSpline, 2);
    assert_eq!(x.len(), 204_800);
    let a = analyze(&x, fs, &options(FixedPart::CircularSpline)).unwrap();
    let amp = &a.spectrum.amplitude;
    // C0 (100 Hz, bin 400) and C− (100.5 Hz, bin 402) both spill half their amplitude into bin
    // 401, which holds more than half of C0: C0 stands less than the 6 dB prominence above it.
    assert!((amp[400] - 2.2379e-4).abs() < 1e-7, "{}", amp[400]);
    assert!((amp[402] - 2.6850e-4).abs() < 1e-7, "{}", amp[402]);
    assert!(amp[401] > 0.5 * amp[400], "{} {}", amp[401], amp[400]);
    assert_eq!(c0_2(&a.report), None);
    assert_eq!(a.report.warnings.len(), 1, "{:?}", a.report.warnings);
    let w = &a.report.warnings[0];
    assert!(
        w.starts_with("record of 204800 samples (4 s) puts lines 0.5 Hz apart only 2 bins apart")
            && w.ends_with("a record of at least 307200 samples (6 s) keeps them apart"),
        "{w}"
    );
    // 3 periods (3 bins apart): C0, C− and C+ at n = 2 on their bins, and no warning.
    let (x, fs, _) = yf_acc_of(FixedPart::CircularSpline, 3);
    let a = analyze(&x, fs, &options(FixedPart::CircularSpline)).unwrap();
    assert!(a.report.warnings.is_empty(), "{:?}", a.report.warnings);
    let c0 = c0_2(&a.report).expect("C0 n = 2 at 3 periods");
    assert!((c0 - 100.0).abs() < 1e-6, "{c0}");
    for (family, hz) in [(Family::CarrierMinus, 100.5), (Family::CarrierPlus, 101.5)] {
        let m = a
            .report
            .matched
            .iter()
            .find(|m| m.family == family && m.n == 2 && m.k == 0)
            .unwrap_or_else(|| panic!("{family:?} n = 2 missing"));
        assert!((m.measured_hz - hz).abs() < 1e-6, "{m:?}");
    }
    // The flexspline-fixed drive at 2 periods (lines fc = 0.495 Hz, 2 bins apart) is told the same.
    let (x, fs, _) = yf_acc_of(FixedPart::Flexspline, 2);
    let a = analyze(&x, fs, &options(FixedPart::Flexspline)).unwrap();
    assert_eq!(c0_2(&a.report), None);
    assert!(
        a.report.warnings.len() == 1
            && a.report.warnings[0].ends_with("310272 samples (6.06 s) keeps them apart"),
        "{:?}",
        a.report.warnings
    );
}

#[test]
fn the_flexspline_fixed_default_is_unchanged_and_the_theory_says_what_it_covers() {
    let mut c = Preset::Exp1.config();
    c.drive.fixed = FixedPart::CircularSpline;
    let model = Model::new(&c).unwrap();
    let e = model.theory(&Default::default()).unwrap_err().to_string();
    assert!(e.contains("stated for the flexspline-fixed drive"), "{e}");
    // The load acts on the output, now the flexspline: its static twist moves to tf.
    let mut c = Preset::Exp1.config();
    c.operation.load = hdvib::parameters::LoadKind::Constant;
    c.simulation.duration = Some(0.2);
    c.simulation.settle = 1.0;
    c.simulation.initial = hdvib::parameters::Initial::Static;
    let twist = |fixed| {
        let mut c = c.clone();
        c.drive.fixed = fixed;
        let r = Model::new(&c)
            .unwrap()
            .simulate(
                &SimOptions::from(&c.simulation),
                &Channel::parse_list("tf.disp,tc.disp").unwrap(),
                &mut no_progress,
            )
            .unwrap();
        (
            r.channel("tf.disp").unwrap()[0],
            r.channel("tc.disp").unwrap()[0],
        )
    };
    let (fs_fixed, cs_fixed) = (
        twist(FixedPart::Flexspline),
        twist(FixedPart::CircularSpline),
    );
    assert!(fs_fixed.1.abs() > fs_fixed.0.abs(), "{fs_fixed:?}");
    assert!(cs_fixed.0.abs() > cs_fixed.1.abs(), "{cs_fixed:?}");
}
