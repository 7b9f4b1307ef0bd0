//! The harmonic-balance steady state (theory::predict) against the time integration: an oracle
//! for both, and the first-order prediction's distance from them.

use hdvib::simulate::{no_progress, SimOptions};
use hdvib::theory::predict::{compare_lines, period_lines, SteadyState, SteadyStateOptions};
use hdvib::{Channel, Config, Dof, Model, Preset, Quantity, Response};

fn one_period(substeps: u32) -> (Config, Response) {
    let mut config = Preset::Exp1.config();
    config.simulation.periods = 1;
    config.simulation.method = hdvib::parameters::Method::Rk4;
    config.simulation.substeps = substeps;
    let channels = Channel::parse_list("yf.disp,yf.acc,xf.acc,xc.acc,yw.acc").unwrap();
    let r = model(&config)
        .simulate(
            &SimOptions::from(&config.simulation),
            &channels,
            &mut no_progress,
        )
        .unwrap();
    (config, r)
}

fn model(config: &Config) -> Model {
    Model::new(config).unwrap()
}

/// Largest difference between the record's channel and the steady-state series, relative to
/// the record's peak.
fn distance(r: &Response, name: &str, series: &[f64], ss: &SteadyState) -> f64 {
    let sim = r.channel(name).unwrap();
    let peak = sim.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let fs = r.plan.sample_rate;
    sim.iter()
        .enumerate()
        .map(|(i, x)| (x - ss.at_grid_time(series, r.plan.t0 + i as f64 / fs)).abs())
        .fold(0.0, f64::max)
        / peak
}

#[test]
fn harmonic_balance_converges_to_a_periodic_solution_of_the_equations() {
    let ss = model(&Preset::Exp1.config())
        .steady_state(&SteadyStateOptions::default())
        .unwrap();
    assert_eq!(ss.points, 103_424); // 51.2 kHz × 2.02 s
    assert!(ss.residual < 1e-10, "residual {:e}", ss.residual);
    assert!(ss.iterations() < 30, "{:?}", ss.history);
    // Each iteration is one more round of the stiffness fluctuations' feedback: it contracts.
    // (Changes below 1e-11 are at the rounding floor of the FFTs.)
    for w in ss.history[2..].windows(2).filter(|w| w[1] > 1e-11) {
        assert!(w[1] < 0.2 * w[0], "{:?}", ss.history);
    }
}

#[test]
fn the_time_integration_converges_to_the_harmonic_balance_at_fourth_order() {
    let (config, coarse) = one_period(8);
    let (_, fine) = one_period(16);
    let ss = model(&config)
        .steady_state(&SteadyStateOptions::default())
        .unwrap();
    let d = |name: &str, r: &Response| {
        let dof = ss.dof(name[..2].parse().unwrap()).unwrap();
        let series = if name.ends_with("disp") {
            &ss.displacement[dof]
        } else {
            &ss.acceleration[dof]
        };
        distance(r, name, series, &ss)
    };
    for name in ["yf.acc", "xf.acc", "xc.acc", "yw.acc"] {
        let (e8, e16) = (d(name, &coarse), d(name, &fine));
        let order = (e8 / e16).log2();
        eprintln!("{name}: 8 substeps {e8:.3e}, 16 substeps {e16:.3e}, order {order:.2}");
        assert!(e16 < 5e-7, "{name}: {e16:e}");
        assert!((3.5..4.5).contains(&order), "{name}: order {order}");
    }
    // Displacements are quasi-static: integrator and balance agree to ~1e-10.
    assert!(d("yf.disp", &fine) < 1e-9);
}

#[test]
fn first_order_lines_against_the_exact_response() {
    let (config, r) = one_period(12);
    let ss = model(&config)
        .steady_state(&SteadyStateOptions::default())
        .unwrap();
    let dof = ss.dof(Dof::Yf).unwrap();
    let sim = r.channel("yf.acc").unwrap();
    let measured = period_lines(sim, ss.period, 1e-6);
    let exact = period_lines(&ss.acceleration[dof], ss.period, 1e-9);
    let first = period_lines(&ss.first_order_acceleration[dof], ss.period, 1e-9);
    let tol = 1e-6;
    let a_exact = compare_lines(&exact, &measured, 60.0, tol);
    let a_first = compare_lines(&first, &measured, 60.0, tol);
    eprintln!(
        "exact: {} lines, median {:.2e} dB, max {:.2e} dB",
        a_exact.lines, a_exact.median_abs_error_db, a_exact.max_abs_error_db
    );
    eprintln!("first: {} lines, median {:.3} dB, max {:.3} dB, within 1 dB {:.3}, 3 dB {:.3}, energy {:.6}", a_first.lines, a_first.median_abs_error_db, a_first.max_abs_error_db, a_first.within_1_db, a_first.within_3_db, a_first.energy_predicted);
    for p in a_first.pairs.iter().take(12) {
        eprintln!(
            "  {:10.4} Hz  first {:.4e}  sim {:.4e}  {:+.2} dB",
            p.hz, p.predicted, p.measured, p.error_db
        );
    }
    assert!(a_exact.max_abs_error_db < 1e-3);
}

#[test]
fn the_simulated_spectrum_holds_no_strong_line_the_theory_does_not_predict() {
    use hdvib::theory::spectra::TheoryOptions;
    let (config, r) = one_period(12);
    let theory = model(&config).theory(&TheoryOptions::default()).unwrap();
    let predicted: Vec<f64> = [&theory.f1, &theory.f2, &theory.f3]
        .iter()
        .flat_map(|s| s.one_sided())
        .map(|l| l.hz)
        .collect();
    let f1: Vec<f64> = theory.f1.one_sided().iter().map(|l| l.hz).collect();
    let sim = r.channel("yf.acc").unwrap();
    let lines = period_lines(sim, r.plan.duration, 1e-12);
    let largest = lines.iter().map(|l| l.1).fold(0.0, f64::max);
    let has = |set: &[f64], hz: f64| set.iter().any(|p| (p - hz).abs() < 1e-6);
    // The strongest simulated line outside F1 ∪ F2 ∪ F3, and outside F1 alone, in dB.
    let strongest_outside = |set: &[f64]| {
        lines
            .iter()
            .filter(|l| !has(set, l.0))
            .map(|l| 20.0 * (l.1 / largest).log10())
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let (outside_all, outside_f1) = (strongest_outside(&predicted), strongest_outside(&f1));
    // "Strong": within 60 dB of the largest line, the range the agreement figures use. F1 alone
    // misses lines of the fluctuating stiffnesses' feedback (measured: −56 dB); one round of it,
    // F2 and F3, predicts every line down to −85 dB (what remains is the second round).
    assert!(
        outside_f1 > -60.0,
        "F1 alone explains everything down to {outside_f1} dB"
    );
    assert!(
        outside_all < -80.0,
        "a line at {outside_all} dB is outside F1 ∪ F2 ∪ F3"
    );
}

#[test]
fn theory_f1_times_the_frf_is_the_first_order_response() {
    // Without mesh damping the load at rest is exactly F1 on the EFS and −F1 on the CS, so the
    // theory's lines through the averaged model's FRF are the balance's first iterate.
    let mut config = Preset::Exp1.config();
    config.mesh.damping = 0.0;
    let ss = model(&config)
        .steady_state(&SteadyStateOptions::default())
        .unwrap();
    for (dof, quantity) in [
        (Dof::Yf, Quantity::Acceleration),
        (Dof::Xc, Quantity::Displacement),
    ] {
        let d = ss.dof(dof).unwrap();
        let series = match quantity {
            Quantity::Acceleration => &ss.first_order_acceleration[d],
            _ => &ss.first_order_displacement[d],
        };
        // (first_order_lines gives the lines above 0 Hz)
        let balance: Vec<_> = period_lines(series, ss.period, 1e-10)
            .into_iter()
            .filter(|l| l.0 > 0.0)
            .collect();
        let theory = model(&config).first_order_lines(dof, quantity).unwrap();
        let a = compare_lines(&theory, &balance, 120.0, 1e-6);
        eprintln!(
            "{dof}: {} lines, {} missing, max {:.2e} dB",
            a.lines, a.missing, a.max_abs_error_db
        );
        assert!(a.lines > 50);
        assert_eq!(a.missing, 0);
        assert!(
            a.max_abs_error_db < 1e-6,
            "{dof}: {} dB",
            a.max_abs_error_db
        );
    }
    // With the default mesh damping the theory misses its cfc·ė share, cfc ω / kfc ≈ 2.6e-4 at
    // 100 Hz (cfc = 0.1 N·s/m, kfc = 241 890 N/m): hundredths of a dB, no more.
    let config = Preset::Exp1.config();
    let ss = model(&config)
        .steady_state(&SteadyStateOptions::default())
        .unwrap();
    let d = ss.dof(Dof::Yf).unwrap();
    let balance = period_lines(&ss.first_order_acceleration[d], ss.period, 1e-10);
    let theory = model(&config)
        .first_order_lines(Dof::Yf, Quantity::Acceleration)
        .unwrap();
    let a = compare_lines(&theory, &balance, 60.0, 1e-6);
    eprintln!(
        "default damping: median {:.3} dB, max {:.3} dB",
        a.median_abs_error_db, a.max_abs_error_db
    );
    assert!(a.max_abs_error_db > 1e-4 && a.max_abs_error_db < 0.05);
}
