//! Speed profiles (`operation.speed`, docs/model.md §1.1): the model follows the wave
//! generator's angle; a run-up's order spectrum has the drive's carriers at their orders.

use hdvib::analysis::{analyze_orders, OrderAnalysisOptions};
use hdvib::features::Family;
use hdvib::parameters::{Move, MoveShape, Speed};
use hdvib::signal::Direction;
use hdvib::simulate::{no_progress, SimOptions};
use std::f64::consts::TAU;

use hdvib::{Channel, Model, Preset};

fn simulate(speed: Speed, duration: f64) -> (Model, Vec<f64>, Vec<f64>, f64) {
    let mut config = Preset::Exp1.config();
    config.operation.speed = speed;
    config.simulation.duration = Some(duration);
    let model = Model::new(&config).unwrap();
    let options = SimOptions::from(&config.simulation);
    let r = model
        .simulate(
            &options,
            &[Channel::parse("yf.acc").unwrap()],
            &mut no_progress,
        )
        .unwrap();
    let fs = r.plan.sample_rate;
    let angle: Vec<f64> = (0..r.samples())
        .map(|k| model.excitation().input_angle(r.plan.t0 + k as f64 / fs))
        .collect();
    let yf = r.channel("yf.acc").unwrap().to_vec();
    (model, yf, angle, fs)
}

/// The carriers n = 2, 4, 6 of the three families in the order spectrum: `(family, n,
/// predicted order, measured order, amplitude, height over the spectrum's median)`. The
/// measured order is the largest local maximum within ±0.005 order (1.5 bins) of the predicted
/// one. With `check_matcher`, the peak finder and matcher (`report.matched`) must list it too,
/// within 0.01 order.
fn carriers_found(
    x: &[f64],
    angle: &[f64],
    fs: f64,
    options: &OrderAnalysisOptions,
    check_matcher: bool,
) -> Vec<(Family, u32, f64, f64, f64, f64)> {
    let a = analyze_orders(x, angle, fs, options).unwrap();
    let s = &a.spectrum;
    // The median over orders 1 to 7, where the carriers are.
    let mut sorted: Vec<f64> = (0..s.amplitude.len())
        .filter(|&k| (1.0..7.0).contains(&s.frequency(k)))
        .map(|k| s.amplitude[k])
        .collect();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    let ratio = 101.0; // nc / (nc − nf): fc = fn / 101
    let mut found = Vec::new();
    for family in [
        Family::CarrierInput,
        Family::CarrierMinus,
        Family::CarrierPlus,
    ] {
        for n in [2u32, 4, 6] {
            let nf = n as f64;
            let predicted = match family {
                Family::CarrierInput => nf,
                Family::CarrierMinus => nf - (nf - 1.0) / ratio,
                _ => nf - (nf + 1.0) / ratio,
            };
            let k = (1..s.amplitude.len() - 1)
                .filter(|&k| (s.frequency(k) - predicted).abs() <= 0.005)
                .filter(|&k| {
                    s.amplitude[k] >= s.amplitude[k - 1] && s.amplitude[k] >= s.amplitude[k + 1]
                })
                .max_by(|&a, &b| s.amplitude[a].total_cmp(&s.amplitude[b]))
                .unwrap_or_else(|| panic!("{family:?} n = {n}: no local maximum near {predicted}"));
            found.push((
                family,
                n,
                predicted,
                s.frequency(k),
                s.amplitude[k],
                s.amplitude[k] / median,
            ));
            if check_matcher {
                assert!(
                    a.report.matched.iter().any(|m| m.family == family
                        && m.n == n
                        && m.k == 0
                        && (m.measured_order - predicted).abs() < 0.01),
                    "{family:?} n = {n} not matched"
                );
            }
        }
    }
    found
}

fn check(found: &[(Family, u32, f64, f64, f64, f64)]) {
    for &(family, n, predicted, measured, amplitude, height) in found {
        eprintln!(
            "{family:?} n = {n}: predicted {predicted:.5}, measured {measured:.5}, amplitude {amplitude:.3e} m/s^2, {:.1} dB over the median",
            20.0 * height.log10()
        );
        assert!(
            (measured - predicted).abs() < 0.01,
            "{family:?} {n}: {measured} vs {predicted}"
        );
        assert!(
            height > 10.0,
            "{family:?} {n}: only {height} times the median"
        );
    }
}

/// As `hdvib orders --max-order 8 --prominence 1` (the tour's run-up, docs/tour.md). A run-up
/// of 285 revolutions resolves C+ (15 times weaker than C−) 2.9 bins from C−'s first lower
/// sideband, where it stands out by 1-3 dB only.
fn run_up_options() -> OrderAnalysisOptions {
    OrderAnalysisOptions {
        order: hdvib::signal::OrderOptions::new(8.0),
        peaks: hdvib::signal::PeakOptions {
            min_prominence_db: 1.0,
            ..Default::default()
        },
        ..OrderAnalysisOptions::new((200, 202))
    }
}

#[test]
fn a_run_up_has_the_carriers_at_their_orders() {
    let speed = Speed::Ramp {
        rpm: [600.0, 3000.0],
        duration: 10.0,
    };
    let (_, yf, angle, fs) = simulate(speed, 9.5);
    check(&carriers_found(&yf, &angle, fs, &run_up_options(), true));
    // Referred to the top speed (`--speed-power 2`), the carriers are all matched too.
    let referred = OrderAnalysisOptions {
        order: hdvib::signal::OrderOptions {
            speed_power: 2.0,
            ..hdvib::signal::OrderOptions::new(8.0)
        },
        ..run_up_options()
    };
    check(&carriers_found(&yf, &angle, fs, &referred, true));
}

/// A robot-like point-to-point move, 20 s long: S-curve to 3000 rpm at 20 000 rpm/s, 1 s of
/// cruise, a dwell of 0.1 s, repeated (15 strokes, 825 revolutions).
fn point_to_point(return_stroke: bool) -> Move {
    Move {
        cruise_rpm: 3000.0,
        acceleration: 20_000.0,
        deceleration: None,
        cruise: 1.0,
        dwell: 0.1,
        return_stroke,
        shape: MoveShape::SCurve,
    }
}

#[test]
fn a_point_to_point_move_has_the_carriers_at_their_orders() {
    let (_, yf, angle, fs) = simulate(Speed::Move(point_to_point(false)), 20.0);
    // As `hdvib orders --speed-power 2`, with the default peaks and tolerance: every stroke
    // swells and fades each line with the speed squared, and that envelope's sidebands, 1/55
    // order apart, would bury C+; referred to the top speed, it stands 23-29 dB over its floor.
    let options = OrderAnalysisOptions {
        order: hdvib::signal::OrderOptions {
            speed_power: 2.0,
            ..Default::default()
        },
        ..OrderAnalysisOptions::new((200, 202))
    };
    let found = carriers_found(&yf, &angle, fs, &options, true);
    check(&found);
    // As recorded, the C+ lines are 5-18 dB over the local floor: the peaks are local maxima
    // at their orders (checked above), but the default peak finder does not list them all.
    let plain = carriers_found(
        &yf,
        &angle,
        fs,
        &OrderAnalysisOptions::new((200, 202)),
        false,
    );
    check(&plain);
}

#[test]
fn a_move_with_a_return_stroke_has_c0_at_its_orders_in_either_direction() {
    // Forward 57.5 revolutions, back, and again: the output turns 0.57 of a revolution and
    // back, so no analysis can resolve lines 1/101 order apart (C0, C−, C+ and the output
    // sidebands); joined, each direction's strokes put every line on a comb 1/57.5 order apart.
    // C0 = n is a whole number of cycles per stroke (2 · 57.5 = 115), so it stays a line.
    let (_, yf, angle, fs) = simulate(Speed::Move(point_to_point(true)), 10.0);
    for direction in [Direction::Forward, Direction::Reverse] {
        let options = OrderAnalysisOptions {
            order: hdvib::signal::OrderOptions {
                speed_power: 2.0,
                direction,
                ..Default::default()
            },
            ..OrderAnalysisOptions::new((200, 202))
        };
        let a = analyze_orders(&yf, &angle, fs, &options).unwrap();
        assert_eq!(a.report.direction, direction.to_string());
        for n in [2u32, 4, 6] {
            let m = a
                .report
                .matched
                .iter()
                .find(|m| m.family == Family::CarrierInput && m.n == n && m.k == 0)
                .unwrap_or_else(|| panic!("{direction}: C0 n = {n} not matched"));
            eprintln!(
                "{direction}: C0 n = {n} at {:.5}, amplitude {:.3e}",
                m.measured_order, m.amplitude
            );
            assert!((m.measured_order - n as f64).abs() < 0.01, "{m:?}");
        }
    }
    // The whole record turns back, and is refused with the way out named.
    let e = analyze_orders(&yf, &angle, fs, &OrderAnalysisOptions::new((200, 202))).unwrap_err();
    assert!(e.to_string().contains("one direction of motion"), "{e}");
}

#[test]
fn a_constant_table_is_the_constant_speed_to_the_bit() {
    let short = |speed: Speed| {
        let mut c = Preset::Exp1.config();
        c.operation.speed = speed;
        c.simulation.duration = Some(0.05);
        c.simulation.settle = 0.01;
        let m = Model::new(&c).unwrap();
        m.simulate(&SimOptions::from(&c.simulation), &[], &mut no_progress)
            .unwrap()
            .data
    };
    assert_eq!(
        short(Speed::Table(vec![[0.0, 3000.0], [5.0, 3000.0]])),
        short(Speed::Constant)
    );
}

#[test]
fn a_ramp_to_a_steady_speed_matches_the_constant_speed_run() {
    // A profile that reaches 3000 rpm at 0.2 s and holds it is the constant run once the
    // transients have decayed, up to the phase of the wave (the angle it reached): compare the
    // RMS over one response period (2.02 s), which does not depend on that phase.
    let mut c = Preset::Exp1.config();
    c.simulation.duration = Some(2.02);
    c.simulation.settle = 1.0;
    let constant = Model::new(&c).unwrap();
    c.operation.speed = Speed::Table(vec![[0.0, 2000.0], [0.2, 3000.0], [5.0, 3000.0]]);
    let ramped = Model::new(&c).unwrap();
    let yf = [Channel::parse("yf.acc").unwrap()];
    let o = SimOptions::from(&c.simulation);
    let a = constant.simulate(&o, &yf, &mut no_progress).unwrap();
    let b = ramped.simulate(&o, &yf, &mut no_progress).unwrap();
    let rms = |x: &[f64]| (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
    let (ra, rb) = (
        rms(a.channel("yf.acc").unwrap()),
        rms(b.channel("yf.acc").unwrap()),
    );
    assert!((ra - rb).abs() < 1e-3 * ra, "{ra} vs {rb}");
}

#[test]
fn profiles_that_do_not_fit_the_record_are_refused() {
    let mut c = Preset::Exp1.config();
    c.operation.speed = Speed::Ramp {
        rpm: [600.0, 3000.0],
        duration: 10.0,
    };
    let m = Model::new(&c).unwrap();
    let e = m
        .plan(&SimOptions::from(&c.simulation))
        .unwrap_err()
        .to_string();
    assert!(e.contains("counts periods of a constant speed"), "{e}");
    c.simulation.duration = Some(12.0);
    let m = Model::new(&c).unwrap();
    let e = m
        .plan(&SimOptions::from(&c.simulation))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("ends at 10 s, before the record's end at 12.5 s"),
        "{e}"
    );
    let e = hdvib::config::explain(&m.plan(&SimOptions::from(&c.simulation)).unwrap_err());
    assert!(
        e.starts_with("simulation.duration = 12: the speed profile"),
        "{e}"
    );
}

#[test]
fn the_wave_generators_channels_follow_the_profile() {
    let mut c = Preset::Exp1.config();
    c.operation.speed = Speed::Ramp {
        rpm: [600.0, 3000.0],
        duration: 2.0,
    };
    c.simulation.duration = Some(1.0);
    c.simulation.settle = 0.5;
    c.simulation.tacho_ppr = 4;
    let model = Model::new(&c).unwrap();
    let channels = Channel::parse_list("w.angle,w.speed,tacho").unwrap();
    let r = model
        .simulate(
            &SimOptions::from(&c.simulation),
            &channels,
            &mut no_progress,
        )
        .unwrap();
    // Nothing but them: only the (cheaper) translation was integrated, for the grid.
    assert!(r.stats.torsional.is_none());
    let (angle, rpm, tacho) = (
        r.channel("w.angle").unwrap(),
        r.channel("w.speed").unwrap(),
        r.channel("tacho").unwrap(),
    );
    let fs = r.plan.sample_rate;
    for k in [0, 1000, r.samples() - 1] {
        let t = r.plan.t0 + k as f64 / fs;
        // 600 → 3000 rpm over 2 s: 1200 rpm/s; φ = 2π (10 t + 10 t²) rad.
        assert!((rpm[k] - (600.0 + 1200.0 * t)).abs() < 1e-9, "{}", rpm[k]);
        let exact = TAU * (10.0 * t + 10.0 * t * t);
        assert!(
            (angle[k] - exact).abs() < 1e-9 * exact,
            "{} vs {exact}",
            angle[k]
        );
    }
    // 4 pulses per revolution: rising edges = 4 × revolutions turned, to one.
    let edges = tacho
        .windows(2)
        .filter(|w| w[0] == 0.0 && w[1] == 1.0)
        .count() as f64;
    let turns = (angle[angle.len() - 1] - angle[0]) / TAU;
    assert!(
        (edges - 4.0 * turns).abs() <= 1.0,
        "{edges} edges, {turns} turns"
    );
    assert!(tacho.iter().all(|&v| v == 0.0 || v == 1.0));
    // The names and units as written in run.json.
    let infos: Vec<(String, String)> = channels
        .iter()
        .map(|c| (c.name(), c.unit().to_string()))
        .collect();
    assert_eq!(
        infos,
        [("w.angle", "rad"), ("w.speed", "rpm"), ("tacho", "1")]
            .map(|(a, b)| (a.to_string(), b.to_string()))
    );
}

#[test]
fn an_output_inertia_adds_its_torque_at_a_varying_speed() {
    // A constant acceleration: 600 → 3000 rpm over 10 s is 240 rpm/s at the input, so the
    // output (1/101 of it, same direction) accelerates at 2π·4/101 rad/s². J = 2 kg·m² then
    // loads the output with −J α_out, which is what a constant load of that torque does.
    let alpha_out = TAU * (240.0 / 60.0) / 101.0;
    let j = 2.0;
    let run = |inertia: f64, load: hdvib::parameters::LoadKind, torque: f64| {
        let mut c = Preset::Exp1.config();
        c.operation.speed = Speed::Ramp {
            rpm: [600.0, 3000.0],
            duration: 10.0,
        };
        c.operation.output_inertia = inertia;
        c.operation.load = load;
        c.operation.load_torque = torque;
        c.simulation.duration = Some(0.2);
        let m = Model::new(&c).unwrap();
        m.simulate(
            &SimOptions::from(&c.simulation),
            &Channel::parse_list("tc.disp,tf.disp").unwrap(),
            &mut no_progress,
        )
        .unwrap()
        .data
    };
    use hdvib::parameters::LoadKind;
    let with_inertia = run(j, LoadKind::None, 80.0);
    let as_a_load = run(0.0, LoadKind::Constant, -j * alpha_out);
    let without = run(0.0, LoadKind::None, 80.0);
    let peak = as_a_load.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let worst = with_inertia
        .iter()
        .zip(&as_a_load)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(worst <= 1e-12 * peak, "{worst:e} of {peak:e}");
    assert!(with_inertia != without);
}

#[test]
fn a_load_table_adds_its_torque_over_time() {
    use hdvib::parameters::LoadKind;
    let run = |load: LoadKind, table: Vec<[f64; 2]>| {
        let mut c = Preset::Exp1.config();
        c.operation.load = load;
        c.operation.load_table = table;
        c.simulation.duration = Some(0.05);
        c.simulation.settle = 0.01;
        let m = Model::new(&c).unwrap();
        m.simulate(&SimOptions::from(&c.simulation), &[], &mut no_progress)
            .unwrap()
            .data
    };
    // A table holding 80 N·m is the constant load of 80 N·m, to the bit.
    assert_eq!(
        run(LoadKind::None, vec![[0.0, 80.0], [1.0, 80.0]]),
        run(LoadKind::Constant, vec![])
    );
    // A step in it moves the torsion.
    assert_ne!(
        run(LoadKind::None, vec![[0.0, 0.0], [0.03, 80.0]]),
        run(LoadKind::None, vec![])
    );
    // It is not periodic: no repeated period, no line-spectrum theory, no harmonic balance.
    let mut c = Preset::Exp1.config();
    c.operation.load_table = vec![[0.0, 0.0], [1.0, 10.0]];
    c.simulation.repeat_period = true;
    let m = Model::new(&c).unwrap();
    let e = m
        .plan(&SimOptions::from(&c.simulation))
        .unwrap_err()
        .to_string();
    assert!(e.contains("an operation.load_table"), "{e}");
    assert!(m.theory(&Default::default()).is_err());
    assert!(m.steady_state(&Default::default()).is_err());
    // A table that does not start at 0 is refused in one line naming the key.
    c.operation.load_table = vec![[1.0, 0.0], [2.0, 10.0]];
    let e = Model::new(&c).unwrap_err().to_string();
    assert!(
        e.starts_with("operation.load_table = [[t, N·m], ...]: must start at time 0"),
        "{e}"
    );
}
