//! Helpers shared by the integration tests.
#![allow(dead_code)] // each test file uses a subset

/// A tiny deterministic generator (64-bit LCG, Knuth's MMIX constants): uniform in [-1, 1).
pub struct Lcg(pub u64);

impl Lcg {
    /// The next value, uniform in [-1, 1).
    #[allow(clippy::should_implement_trait)]
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    /// The next standard Gaussian value (mean 0, variance 1), by Box-Muller from two uniforms.
    pub fn gaussian(&mut self) -> f64 {
        let u1 = 0.5 * (self.next() + 1.0);
        let u2 = 0.5 * (self.next() + 1.0);
        (-2.0 * (1.0 - u1).ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// A JSON fixture of `tests/fixtures/`, parsed.
pub fn fixture(name: &str) -> serde_json::Value {
    let path = format!("{}/tests/fixtures/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).expect("fixture present");
    serde_json::from_str(&text).expect("fixture is JSON")
}

/// A JSON array of numbers.
pub fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

/// The proptest configuration of a property test: `PROPTEST_CASES` cases if set, else
/// `default_cases`; failures not persisted (the seed is proptest's fixed default, so a failure
/// reproduces without a file).
pub fn proptest_config(default_cases: u32) -> proptest::test_runner::Config {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default_cases);
    proptest::test_runner::Config {
        cases,
        failure_persistence: None,
        ..proptest::test_runner::Config::default()
    }
}

/// The channel `name` (e.g. `yf.acc`) of the model of `c` simulated as `c.simulation` says, with
/// the record's sample rate (Hz) and whether the record is synchronous (whole response periods
/// on the sample grid).
pub fn simulate_channel(c: &hdvib::Config, name: &str) -> (Vec<f64>, f64, bool) {
    let r = hdvib::Model::new(c)
        .unwrap()
        .simulate(
            &hdvib::simulate::SimOptions::from(&c.simulation),
            &[hdvib::Channel::parse(name).unwrap()],
            &mut hdvib::simulate::no_progress,
        )
        .unwrap();
    let x = r.channel(name).unwrap().to_vec();
    (x, r.plan.sample_rate, r.plan.synchronous)
}
