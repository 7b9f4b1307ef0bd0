//! The circular-spline-fixed drive (docs/model.md §5.9): its simulated lines fall on the feature
//! frequencies of `hdvib features --fixed circular-spline`, and nowhere else above the floor.

use hdvib::analysis::{analyze, AnalyzeOptions, Speed};
use hdvib::features::Family;
use hdvib::kinematics::FixedPart;
use hdvib::simulate::{no_progress, SimOptions};
use hdvib::{Channel, Model, Preset};

fn yf_acc(fixed: FixedPart) -> (Vec<f64>, f64, f64) {
    let mut c = Preset::Exp1.config();
    c.drive.fixed = fixed;
    let model = Model::new(&c).unwrap();
    let r = model
        .simulate(
            &SimOptions::from(&c.simulation),
            &[Channel::parse("yf.acc").unwrap()],
            &mut no_progress,
        )
        .unwrap();
    assert!(r.plan.synchronous);
    (
        r.channel("yf.acc").unwrap().to_vec(),
        r.plan.sample_rate,
        model.kinematics().response_period,
    )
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
    assert!(report.unmatched.is_empty(), "{:?}", report.unmatched);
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
