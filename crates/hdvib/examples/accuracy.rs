//! Accuracy of a run against a converged reference: `cargo run --release --example accuracy --
//! PRESET SUBSTEPS [REFERENCE_SUBSTEPS]`; prints, per translational channel, max |x − x_ref| / max |x_ref|.
//! The reference is RK4 with REFERENCE_SUBSTEPS (4 × SUBSTEPS); the run under test is RK4 with
//! SUBSTEPS, or with `METHOD=abm6` (`METHOD=eabm6`) ABM6 (EABM6) with `abm6_substeps`
//! (`eabm6_substeps`) `= SUBSTEPS` (0: chosen per subsystem), or with `RTOL=...` Dormand-Prince.
//! `CHANNELS=all` compares all 27 channels; `THREADS`, `SETTLE`, `PERIODS` set those keys.

use hdvib::parameters::Preset;
use hdvib::simulate::{no_progress, SimOptions};
use hdvib::{Channel, Model};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let preset = Preset::from_name(&args[1]).expect("preset");
    let substeps: u32 = args[2].parse().expect("substeps");
    let reference: u32 = args
        .get(3)
        .map_or(4 * substeps, |s| s.parse().expect("reference substeps"));
    let all = std::env::var("CHANNELS").as_deref() == Ok("all");
    let channels: Vec<Channel> = Channel::all()
        .into_iter()
        .filter(|c| all || c.is_translational())
        .collect();
    let method = std::env::var("METHOD").unwrap_or_default();
    let with_substeps = |s: u32, test: bool| {
        let mut c = preset.config();
        c.simulation.method = hdvib::parameters::Method::Rk4;
        c.simulation.substeps = s;
        if test && method == "abm6" {
            c.simulation.method = hdvib::parameters::Method::Abm6;
            c.simulation.abm6_substeps = s;
        }
        if test && method == "eabm6" {
            c.simulation.method = hdvib::parameters::Method::Eabm6;
            c.simulation.eabm6_substeps = s;
        }
        if test {
            if let Ok(v) = std::env::var("RTOL") {
                c.simulation.method = hdvib::parameters::Method::Dopri5;
                c.simulation.rtol = v.parse().unwrap();
                c.simulation.atol = std::env::var("ATOL").map_or(1e-15, |a| a.parse().unwrap());
            }
        }
        if let Ok(v) = std::env::var("SETTLE") {
            c.simulation.settle = v.parse().unwrap();
        }
        if let Ok(v) = std::env::var("THREADS") {
            c.simulation.threads = v.parse().unwrap();
        }
        if let Ok(v) = std::env::var("PERIODS") {
            c.simulation.periods = v.parse().unwrap();
        }
        Model::new(&c)
            .expect("model")
            .simulate(
                &SimOptions::from(&c.simulation),
                &channels,
                &mut no_progress,
            )
            .expect("simulate")
    };
    let start = std::time::Instant::now();
    let a = with_substeps(substeps, true);
    println!(
        "test run: {:.3} s, {:?}",
        start.elapsed().as_secs_f64(),
        a.stats.translational
    );
    let b = with_substeps(reference.max(1), false);
    let mut worst: f64 = 0.0;
    for c in &channels {
        let (x, r) = (a.channel(&c.name()).unwrap(), b.channel(&c.name()).unwrap());
        let peak = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let err = x
            .iter()
            .zip(r)
            .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
        worst = worst.max(err / peak);
        println!(
            "{:8} peak {:.4e}  max err / peak {:.3e}",
            c.name(),
            peak,
            err / peak
        );
    }
    println!("worst {worst:.3e} (substeps {substeps} vs {reference})");
}
