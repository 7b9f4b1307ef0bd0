//! The accuracy bar of the integrators (docs/model.md §9.3, §9.12, §9.15): on one steady period of
//! each of Exp. 1-4, every translational channel within 1e-6 of its peak against a converged run
//! (RK4 with 48 substeps, itself within 5e-9 of one with 96).

use hdvib::integrate::{Abm6, Eabm6, Rk4, Solver};
use hdvib::simulate::{no_progress, SimOptions};
use hdvib::{Channel, Model, Preset};

/// Worst `max |x − x_ref| / max |x_ref|` over `channels`.
fn worst(model: &Model, options: SimOptions, channels: &[Channel], substeps: u32) -> f64 {
    let reference = SimOptions {
        solver: Solver::Rk4(Rk4 { substeps }),
        ..options
    };
    let a = model
        .simulate(&options, channels, &mut no_progress)
        .unwrap();
    let b = model
        .simulate(&reference, channels, &mut no_progress)
        .unwrap();
    channels
        .iter()
        .map(|c| {
            let (x, r) = (a.channel(&c.name()).unwrap(), b.channel(&c.name()).unwrap());
            let peak = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            x.iter()
                .zip(r)
                .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()))
                / peak
        })
        .fold(0.0, f64::max)
}

/// The 18 translational channels.
fn translational() -> Vec<Channel> {
    Channel::all()
        .into_iter()
        .filter(Channel::is_translational)
        .collect()
}

#[test]
fn abm6_meets_the_bar_on_exp1_to_exp4_with_25_times_to_spare() {
    let translational = translational();
    for preset in [Preset::Exp1, Preset::Exp2, Preset::Exp3, Preset::Exp4] {
        let config = preset.config();
        let model = Model::new(&config).unwrap();
        let options = SimOptions {
            solver: Solver::Abm6(Abm6 { substeps: None }),
            ..SimOptions::from(&config.simulation).with_periods(1)
        };
        let e = worst(&model, options, &translational, 48);
        // Measured 2.1e-8 to 2.4e-8; RK4 with 12 substeps: 6.2e-7.
        assert!(e < 4e-8, "{preset:?}: {e:.3e}");
    }
}

#[test]
fn eabm6_the_default_meets_the_bar_on_exp1_to_exp4_at_one_step_per_sample() {
    assert!(matches!(
        SimOptions::default().solver,
        Solver::Eabm6(Eabm6 { substeps: None })
    ));
    let translational = translational();
    for preset in [Preset::Exp1, Preset::Exp2, Preset::Exp3, Preset::Exp4] {
        let config = preset.config();
        let model = Model::new(&config).unwrap();
        let options = SimOptions::from(&config.simulation).with_periods(1);
        let run = model
            .simulate(&options, &translational, &mut no_progress)
            .unwrap();
        assert_eq!(
            run.stats.translational.and_then(|s| s.steps_per_sample),
            Some(1),
            "{preset:?}"
        );
        let e = worst(&model, options, &translational, 48);
        // Measured 3.2e-8 (exp1), 8.8e-8 (exp2, 4000 rpm), 3.1e-8, 3.3e-8.
        assert!(e < 1.5e-7, "{preset:?}: {e:.3e}");
    }
}
