//! The digital twin of the calibration tests and of `examples/fit_coverage.rs`: records of
//! `sensor.acc` simulated from the exp1 drive with five parameters moved off their defaults, at
//! three speeds, and their fit from the defaults.
#![allow(dead_code)] // each user takes a subset

use hdvib::fit::{FitProblem, FitResult, FitSpec, RecordData};
use hdvib::parameters::Preset;

/// The moved parameters: (key, default, true value).
pub const TRUTH: [(&str, f64, f64); 5] = [
    ("mesh.stiffness", 241_890.0, 302_362.5),    // +25 %
    ("rollers.contact_stiffness", 1.0e7, 8.0e6), // −20 %
    ("housing.damping_ratio", 0.03, 0.04),       // +33 %
    ("installation_error.flexspline[1]", 5.0e-6, 6.5e-6), // +30 %
    ("housing.frequency", 1008.0, 856.8),        // −15 %
];
pub const SPEEDS_RPM: [f64; 3] = [3000.0, 2400.0, 1800.0];

/// A record of `sensor.acc` of the moved drive at `rpm`, two response periods after 0.3 s of
/// settling, with the sensor's noise of `noise` m/s²/√Hz (seed `seed`).
pub fn twin_record(rpm: f64, noise: f64, seed: u64) -> RecordData {
    let sets = vec![
        format!("mesh.stiffness={}", TRUTH[0].2),
        format!("rollers.contact_stiffness={:e}", TRUTH[1].2),
        format!("housing.damping_ratio={}", TRUTH[2].2),
        format!(
            "installation_error.flexspline=[1e-4, {:e}, 2.5e-6, 1.25e-6, 6.25e-7, 3.125e-7, \
             1.563e-7, 7.813e-8, 3.91e-8, 1.95e-8, 9.8e-9]",
            TRUTH[3].2
        ),
        format!("housing.frequency={}", TRUTH[4].2),
        format!("operation.input_speed_rpm={rpm}"),
        format!("sensor.noise_density={noise:e}"),
        format!("sensor.seed={seed}"),
        "simulation.settle=0.3".into(),
        "simulation.periods=2".into(),
    ];
    let c = hdvib::config::load(Preset::Exp1, None, &sets).unwrap();
    let (samples, sample_rate, _) = {
        let r = hdvib::Model::new(&c)
            .unwrap()
            .simulate(
                &hdvib::simulate::SimOptions::from(&c.simulation),
                &[hdvib::Channel::parse("sensor.acc").unwrap()],
                &mut hdvib::simulate::no_progress,
            )
            .unwrap();
        (
            r.channel("sensor.acc").unwrap().to_vec(),
            r.plan.sample_rate,
            (),
        )
    };
    RecordData {
        samples,
        sample_rate,
    }
}

pub fn spec(params: &str, starts: usize) -> FitSpec {
    let mut text = format!("base = \"exp1\"\nstarts = {starts}\n");
    for rpm in SPEEDS_RPM {
        text.push_str(&format!(
            "[[records]]\npath = \"{rpm}.wav\"\nchannel = \"sensor.acc\"\nrpm = {rpm:.1}\n"
        ));
    }
    text.push_str("[params]\n");
    text.push_str(params);
    FitSpec::parse("twin.toml", &text).unwrap()
}

pub const ALL_FIVE: &str = r#""mesh.stiffness" = { min = 1e5, max = 1e6 }
"rollers.contact_stiffness" = { min = 1e6, max = 1e8 }
"housing.damping_ratio" = { min = 0.01, max = 0.1 }
"installation_error.flexspline[1]" = { min = 2e-6, max = 2e-5 }
"housing.frequency" = { min = 600.0, max = 1500.0 }
"#;

pub fn fit(params: &str, starts: usize, noise: f64, seed: u64) -> FitResult {
    let records = SPEEDS_RPM
        .iter()
        .map(|rpm| twin_record(*rpm, noise, seed))
        .collect();
    let problem = FitProblem::new(spec(params, starts), None, records).unwrap();
    problem
        .fit(&Default::default(), &[], &|_| {}, &|| false)
        .unwrap()
}
