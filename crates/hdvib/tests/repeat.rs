//! `SimOptions::repeat_period`: one unit of the settled response, repeated, against integrating
//! the whole record.

use hdvib::simulate::{no_progress, Periodicity, SimOptions};
use hdvib::{Channel, Model, Preset, Quantity, SimulateError};

/// Exp. 1's options with RK4, the method docs/model.md §9.10 measures with.
fn options(periods: u32) -> SimOptions {
    let mut config = Preset::Exp1.config();
    config.simulation.method = hdvib::parameters::Method::Rk4;
    SimOptions::from(&config.simulation).with_periods(periods)
}

/// Exp. 1 over three periods: the repeated record against the integrated one.
///
/// The integrated record is not periodic to the bit itself: the excitations' phases `2π f t`
/// are rounded at `ulp(t)`, which grows with `t`, and that noise (1e-12 of a displacement)
/// shows in the channels that weigh high frequencies: up to 1e-6 of `tc.acc`'s peak (its
/// torsional mode aliases to 20.4 kHz) and 3e-9 of `tc.vel`'s, growing from one period to the
/// next. So the oracle is two-fold: the translational displacements and velocities within 1e-9
/// of their peaks of the integration, and every channel within 1e-9 of its peak plus the
/// integration's own drift over the periods it is compared on.
#[test]
fn a_repeated_unit_equals_full_integration_to_1e_9_of_each_peak() {
    let model = Model::new(&Preset::Exp1.config()).unwrap();
    let full = model.simulate(&options(3), &[], &mut no_progress).unwrap();
    let repeat = SimOptions {
        repeat_period: Some(Periodicity::default()),
        ..options(3)
    };
    let repeated = model.simulate(&repeat, &[], &mut no_progress).unwrap();
    let stats = repeated
        .stats
        .repeated
        .clone()
        .expect("a unit was repeated");
    // exp1: T = 2.02 s is 103 424 samples at 51.2 kHz.
    let m = stats.unit_samples;
    assert_eq!((m, stats.unit_periods), (103_424, 1));
    assert_eq!(stats.integrated_samples, 103_425);
    assert!(stats.periodicity_defect <= 1e-9, "{stats:?}");
    assert_eq!(repeated.samples(), full.samples());
    assert_eq!(repeated.samples(), 3 * m);
    for c in Channel::all() {
        let (a, b) = (
            repeated.channel(&c.name()).unwrap(),
            full.channel(&c.name()).unwrap(),
        );
        // The first unit is the integration itself, to the bit.
        assert_eq!(a[..m], b[..m], "{}", c.name());
        // Then the unit, repeated.
        assert_eq!(a[m..2 * m], a[..m], "{}", c.name());
        let peak = b.iter().fold(0.0f64, |acc, v| acc.max(v.abs()));
        let err = a
            .iter()
            .zip(b)
            .fold(0.0f64, |acc, (p, q)| acc.max((p - q).abs()));
        // What the integration itself drifts, period after period.
        let drift: f64 = (1..3)
            .map(|j| (j * m..(j + 1) * m).fold(0.0f64, |acc, k| acc.max((b[k] - b[k - m]).abs())))
            .sum();
        if c.is_translational() && c.quantity != Quantity::Acceleration {
            assert!(
                err <= 1e-9 * peak,
                "{}: {:.3e} of its peak",
                c.name(),
                err / peak
            );
        }
        assert!(
            err <= 1e-9 * peak + drift,
            "{}: {:.3e} of its peak, the integration's own drift {:.3e}",
            c.name(),
            err / peak,
            drift / peak
        );
    }
}

/// Only the channels asked for come out, and the check still sees the state.
#[test]
fn one_channel_repeats_like_all() {
    let model = Model::new(&Preset::Exp1.config()).unwrap();
    let repeat = SimOptions {
        repeat_period: Some(Periodicity::default()),
        ..options(2)
    };
    let yf = [Channel::parse("yf.acc").unwrap()];
    let one = model.simulate(&repeat, &yf, &mut no_progress).unwrap();
    let all = model.simulate(&repeat, &[], &mut no_progress).unwrap();
    assert_eq!(one.channels, yf);
    assert_eq!(one.channel("yf.acc"), all.channel("yf.acc"));
    let (a, b) = (one.stats.repeated.unwrap(), all.stats.repeated.unwrap());
    // Only translation was integrated for yf.acc: its defect is translation's.
    assert!(a.periodicity_defect <= b.periodicity_defect);
    assert!(one.stats.torsional.is_none());
}

#[test]
fn a_response_still_settling_is_refused_naming_the_channel() {
    let model = Model::new(&Preset::Exp1.config()).unwrap();
    let repeat = SimOptions {
        repeat_period: Some(Periodicity::default()),
        ..options(2).with_settle(0.0)
    };
    let e = model.simulate(&repeat, &[], &mut no_progress).unwrap_err();
    assert!(matches!(e, SimulateError::NotPeriodic { .. }), "{e}");
    let message = e.to_string();
    assert!(
        message.starts_with("the response is not periodic after 0 s of settling: "),
        "{message}"
    );
    assert!(message.contains("raise settle"), "{message}");
    let config_view = hdvib::config::explain(&e);
    assert!(
        config_view.contains("raise simulation.settle"),
        "{config_view}"
    );
}

#[test]
fn a_period_off_the_sample_grid_is_refused() {
    let model = Model::new(&Preset::Exp1.config()).unwrap();
    let repeat = SimOptions {
        repeat_period: Some(Periodicity::default()),
        sample_rate: 51_199.0,
        ..options(2)
    };
    let e = model
        .simulate(&repeat, &[], &mut no_progress)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("repeat_period = true: needs a whole number of samples"),
        "{e}"
    );
    let bad = SimOptions {
        repeat_period: Some(Periodicity { tolerance: 0.0 }),
        ..options(2)
    };
    let e = model
        .simulate(&bad, &[], &mut no_progress)
        .unwrap_err()
        .to_string();
    assert_eq!(e, "periodicity_tolerance = 0: must lie in (0, 1)");
}

#[test]
fn a_record_within_one_unit_is_integrated_as_usual() {
    let model = Model::new(&Preset::Exp1.config()).unwrap();
    let short = options(1).with_duration(0.05);
    let repeat = SimOptions {
        repeat_period: Some(Periodicity::default()),
        ..short
    };
    let yf = [Channel::parse("yf.acc").unwrap()];
    let a = model.simulate(&repeat, &yf, &mut no_progress).unwrap();
    let b = model.simulate(&short, &yf, &mut no_progress).unwrap();
    assert_eq!(a.data, b.data);
    assert!(a.stats.repeated.is_none());
}
