//! The 9-DoF model against the laws it must obey: exact decoupling of translation and torsion
//! (docs/model.md §5, Eq. 30), the sign structure of Eq. 32, determinism, and the line spectrum of
//! docs/model.md §6 in a synchronous record of exp1.

use std::ops::ControlFlow;

use hdvib::dynamics::Coupled;
use hdvib::integrate::{Integrator, Rk4, SampleGrid};
use hdvib::parameters::{Initial, LoadKind, RollerSource};
use hdvib::simulate::{no_progress, SimOptions};
use hdvib::{Channel, Config, Dof, Model, Preset, Response};

fn run(config: &Config, channels: &str) -> Response {
    let channels = if channels.is_empty() {
        vec![]
    } else {
        Channel::parse_list(channels).unwrap()
    };
    let options = SimOptions::from(&config.simulation);
    Model::new(config)
        .unwrap()
        .simulate(&options, &channels, &mut no_progress)
        .unwrap()
}

/// Integrates the coupled 18-state system and returns every sampled state.
fn coupled_states(config: &Config, samples: usize) -> Vec<[f64; 18]> {
    let model = Model::new(config).unwrap();
    let grid = SampleGrid {
        sample_rate: config.simulation.sample_rate,
        first: 0,
        samples,
    };
    let mut out = Vec::new();
    Rk4 { substeps: 12 }
        .integrate(
            &Coupled(model.drive()),
            [0.0; 18],
            grid,
            &mut |_, _, y: &[f64; 18], _: &[f64; 18]| {
                out.push(*y);
                ControlFlow::Continue(())
            },
        )
        .unwrap();
    out
}

fn only_orders(amplitudes: &mut [f64], keep: impl Fn(usize) -> bool) {
    for (n, a) in amplitudes.iter_mut().enumerate() {
        if !keep(n) {
            *a = 0.0;
        }
    }
}

fn max_abs(states: &[[f64; 18]], dofs: &[Dof]) -> f64 {
    states
        .iter()
        .flat_map(|y| {
            dofs.iter().flat_map(move |&dof| {
                let (disp, vel) = Coupled::state_index(dof);
                [y[disp], y[vel]]
            })
        })
        .fold(0.0, |m, v| m.max(v.abs()))
}

#[test]
fn torsional_excitation_alone_leaves_translation_exactly_zero() {
    // Even orders of the installation errors (and the mean) only: efc1 − efc2 ≡ 0 exactly, while
    // the cyclic load and efc1 + efc2 drive torsion.
    let mut c = Preset::Exp1.config();
    only_orders(&mut c.installation_error.flexspline, |n| n % 2 == 0);
    only_orders(&mut c.installation_error.circular_spline, |n| n % 2 == 0);
    let states = coupled_states(&c, 5120);
    assert_eq!(max_abs(&states, &Dof::TRANSLATIONAL), 0.0);
    assert!(max_abs(&states, &Dof::TORSIONAL) > 1e-9);
}

#[test]
fn translational_excitation_alone_leaves_torsion_exactly_zero() {
    // Odd orders only, no mean, no load: efc1 + efc2 ≡ 0 exactly; efc1 − efc2 drives translation.
    let mut c = Preset::Exp1.config();
    only_orders(&mut c.installation_error.flexspline, |n| n % 2 == 1);
    only_orders(&mut c.installation_error.circular_spline, |n| n % 2 == 1);
    c.operation.load = LoadKind::None;
    let states = coupled_states(&c, 5120);
    assert_eq!(max_abs(&states, &Dof::TORSIONAL), 0.0);
    assert!(max_abs(&states, &Dof::TRANSLATIONAL) > 1e-12);
}

#[test]
fn without_installation_errors_translation_stays_exactly_zero() {
    let mut c = Preset::Exp1.config();
    c.installation_error.flexspline.fill(0.0);
    c.installation_error.circular_spline.fill(0.0);
    let states = coupled_states(&c, 5120);
    assert_eq!(max_abs(&states, &Dof::TRANSLATIONAL), 0.0);
    assert!(
        max_abs(&states, &Dof::TORSIONAL) > 1e-9,
        "the cyclic load still drives torsion"
    );
}

#[test]
fn coupled_and_split_integration_agree_to_the_bit() {
    let mut c = Preset::Exp1.config();
    c.simulation.duration = Some(0.05);
    c.simulation.settle = 0.01;
    c.simulation.threads = 1;
    let both = run(&c, ""); // all 27 channels on one thread: the coupled 18-state system
    c.simulation.threads = 2;
    let parallel = run(&c, ""); // the two subsystems on two threads
    assert_eq!(both.data, parallel.data);
    let names: Vec<String> = Channel::all()
        .iter()
        .filter(|c| c.is_translational())
        .map(Channel::name)
        .collect();
    let trans = run(&c, &names.join(","));
    let tors_names: Vec<String> = Channel::all()
        .iter()
        .filter(|c| !c.is_translational())
        .map(Channel::name)
        .collect();
    let tors = run(&c, &tors_names.join(","));
    for n in &names {
        assert_eq!(both.channel(n), trans.channel(n), "{n}");
    }
    for n in &tors_names {
        assert_eq!(both.channel(n), tors.channel(n), "{n}");
    }
}

#[test]
fn eq32_signs_restoring_mesh_and_equal_opposite_loads() {
    // Paper Eq. 32 (docs/model.md §5): for yf alone, the mesh adds (cos 2ψ − 1) kfc yf and the rollers
    // kwfy (yw − yf); the circular spline feels the opposite mesh force.
    let mut c = Preset::Exp1.config();
    c.mesh.damping = 0.0;
    c.rollers.source = RollerSource::Series;
    let built = Model::new(&c).unwrap();
    let model = built.drive();
    let (mf, mc) = (c.flexspline.mass, c.circular_spline.mass);
    for i in 0..20 {
        let t = 0.0031 * i as f64;
        let e = model.excitation.at(t);
        let yf = 1e-6;
        let a = model.translational_accelerations(&e, &[0.0, 0.0, 0.0, yf, 0.0, 0.0], &[0.0; 6]);
        let psi = std::f64::consts::TAU * 50.0 * t - 0.025;
        let kfc = e.mesh_stiffness;
        let mesh_y = ((2.0 * psi).cos() - 1.0) * kfc * yf + kfc * e.errors.difference * psi.sin();
        let roller_y = e.roller_stiffness[1] * (0.0 - yf);
        let expected_f = mesh_y + roller_y - c.flexspline.support_stiffness[1] * yf;
        assert!(
            (a[3] * mf - expected_f).abs() <= 1e-9 * expected_f.abs(),
            "t = {t}"
        );
        assert!(
            (a[5] * mc + mesh_y).abs() <= 1e-9 * mesh_y.abs(),
            "CS gets −(mesh force)"
        );
        // xf − xc coupling of Eq. 32: −kfc sin 2ψ (xf − xc) on yf.
        let ax = model.translational_accelerations(&e, &[0.0, 0.0, yf, 0.0, 0.0, 0.0], &[0.0; 6]);
        let expected = -kfc * (2.0 * psi).sin() * yf + kfc * e.errors.difference * psi.sin();
        assert!(
            (ax[3] * mf - expected).abs() <= 1e-9 * expected.abs().max(1e-12),
            "t = {t}"
        );
    }
}

#[test]
fn two_runs_are_bit_identical() {
    let mut c = Preset::Exp2.config();
    c.simulation.duration = Some(0.05);
    assert_eq!(run(&c, "").data, run(&c, "").data);
}

#[test]
fn rk4_step_beyond_stability_is_refused_with_the_substeps_needed() {
    let mut c = Preset::Exp1.config();
    c.simulation.method = hdvib::parameters::Method::Rk4;
    c.simulation.substeps = 1;
    c.simulation.duration = Some(0.01);
    let error = Model::new(&c)
        .unwrap()
        .simulate(&SimOptions::from(&c.simulation), &[], &mut no_progress)
        .unwrap_err();
    // In the integrator's terms, and in the config's.
    assert!(
        error.to_string().contains("use 2 or more steps per sample"),
        "{error}"
    );
    let err = hdvib::config::explain(&error);
    assert!(
        err.starts_with("simulation.substeps = 1: RK4 with step"),
        "{err}"
    );
    assert!(
        err.contains("30820 Hz") && err.contains("use substeps >= 2"),
        "{err}"
    );
}

#[test]
fn static_initial_state_is_the_equilibrium_of_a_time_invariant_torsion() {
    // Constant load, constant kfc, mean error only: torsion is time invariant, so starting at the
    // static state it must stay there (up to rounding).
    let mut c = Preset::Exp1.config();
    c.operation.load = LoadKind::Constant;
    c.mesh.series = vec![1.0];
    c.mesh.series_phase = vec![];
    only_orders(&mut c.installation_error.flexspline, |n| n == 0);
    only_orders(&mut c.installation_error.circular_spline, |n| n == 0);
    c.simulation.initial = Initial::Static;
    c.simulation.settle = 0.0;
    c.simulation.duration = Some(0.02);
    let r = run(&c, "tc.disp,tf.disp,tc.vel");
    let tc = r.channel("tc.disp").unwrap();
    assert!(tc[0].abs() > 1e-9, "a static twist exists: {}", tc[0]);
    for v in tc {
        assert!(
            (v - tc[0]).abs() <= 1e-12 * tc[0].abs(),
            "drifted: {v} vs {}",
            tc[0]
        );
    }
    assert!(r.channel("tc.vel").unwrap().iter().all(|v| v.abs() < 1e-12));
    // The static state is placed right in the coupled layout too: one thread (coupled system)
    // and two threads (the subsystems) agree to the bit, translation included.
    let mut c = Preset::Exp1.config();
    c.simulation.initial = Initial::Static;
    c.simulation.settle = 0.0;
    c.simulation.duration = Some(0.01);
    c.simulation.threads = 1;
    let coupled = run(&c, "");
    c.simulation.threads = 2;
    let split = run(&c, "");
    assert_eq!(coupled.data, split.data);
    assert!(
        coupled.channel("yf.disp").unwrap()[0] != 0.0,
        "translation starts displaced"
    );
}

mod spectrum {
    use super::*;
    use realfft::RealFftPlanner;

    /// One-sided amplitude spectrum of a synchronous record (lines on bins; no window needed).
    fn amplitudes(x: &[f64]) -> Vec<f64> {
        let n = x.len();
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
        let mut input = x.to_vec();
        let mut out = fft.make_output_vec();
        fft.process(&mut input, &mut out).unwrap();
        out.iter().map(|c| 2.0 * c.norm() / n as f64).collect()
    }

    #[test]
    fn exp1_yf_holds_the_carrier_families_and_nothing_at_odd_orders_or_the_mesh_frequency() {
        let mut c = Preset::Exp1.config();
        c.simulation.periods = 1;
        c.simulation.settle = 1.0; // steady state: the start-up transient decays as e^{-t/19.6 ms}
        let r = run(&c, "yf.disp,xf.disp,yf.acc");
        assert!(r.plan.synchronous);
        // One response period: bin k is k / 2.02 s; fn = bin 101, fc = bin 1 (docs/model.md §1).
        let (fn_bin, fc_bin) = (101usize, 1usize);
        for name in ["yf.disp", "yf.acc"] {
            let a = amplitudes(r.channel(name).unwrap());
            let largest = a[1..].iter().cloned().fold(0.0, f64::max);
            for n in (2..=10).step_by(2) {
                let carriers = [
                    n * fn_bin,
                    n * fn_bin - (n - 1) * fc_bin,
                    n * fn_bin - (n + 1) * fc_bin,
                ];
                for (family, bin) in ["C0", "C-", "C+"].iter().zip(carriers) {
                    assert!(
                        a[bin] > 1e-7 * largest,
                        "{name}: {family} n = {n} at bin {bin}: {:e} vs largest {largest:e}",
                        a[bin]
                    );
                    for k in 1..=3 {
                        for side in [bin - k * fc_bin, bin + k * fc_bin] {
                            assert!(
                                a[side] > 1e-9 * largest,
                                "{name}: sideband {k} fc of {family} n = {n}: {:e}",
                                a[side]
                            );
                        }
                    }
                }
            }
            for n in (1..=9).step_by(2) {
                assert!(
                    a[n * fn_bin] < 1e-8 * largest,
                    "{name}: odd order {n} fn: {:e} vs {largest:e}",
                    a[n * fn_bin]
                );
            }
            let mesh_bin = 200 * fn_bin;
            assert!(
                a[mesh_bin] < 1e-8 * largest,
                "{name}: mesh frequency: {:e} vs {largest:e}",
                a[mesh_bin]
            );
        }
        // x and y carry the same lines (different amplitudes): the 40 strongest of each are
        // present in the other at no less than 1e-6 of its largest line.
        let (ax, ay) = (
            amplitudes(r.channel("xf.disp").unwrap()),
            amplitudes(r.channel("yf.disp").unwrap()),
        );
        for (a, b, label) in [(&ay, &ax, "y in x"), (&ax, &ay, "x in y")] {
            let mut order: Vec<usize> = (1..a.len()).collect();
            order.sort_by(|&i, &j| a[j].total_cmp(&a[i]));
            let b_largest = b[1..].iter().cloned().fold(0.0, f64::max);
            for &bin in &order[..40] {
                assert!(
                    b[bin] > 1e-6 * b_largest,
                    "{label}: bin {bin} ({:.3} Hz) {:e}",
                    bin as f64 / r.plan.duration,
                    b[bin]
                );
            }
        }
    }
}

#[test]
fn a_run_fed_by_the_roller_model_equals_one_fed_by_its_fitted_series_typed_in() {
    let mut c = Preset::Exp1.config();
    c.simulation.duration = Some(0.02);
    c.simulation.settle = 0.01;
    assert_eq!(c.rollers.source, RollerSource::Model);
    let resolved = hdvib::model::resolve(&c).unwrap();
    let mut typed = c.clone();
    typed.rollers.source = RollerSource::Series;
    typed.rollers.x = resolved.rollers.x.clone();
    typed.rollers.y = resolved.rollers.y.clone();
    typed.rollers.tau = resolved.rollers.tau.clone();
    let fed_by_model = run(&c, "");
    assert_eq!(
        Model::new(&c).unwrap().resolved(),
        &resolved,
        "the model reports the coefficients it used"
    );
    assert_eq!(fed_by_model.data, run(&typed, "").data);
    // And through the TOML a user would paste: the series survive the round trip exactly.
    let text = hdvib::config::render_commented(&typed, "");
    let back = hdvib::config::load(
        Preset::Exp1,
        Some(hdvib::config::ConfigText {
            name: "typed.toml",
            text: &text,
        }),
        &[],
    )
    .unwrap();
    assert_eq!(back, typed);
}
