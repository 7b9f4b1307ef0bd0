//! Times a simulation of a preset: `cargo run --release --example timing -- exp1 [substeps] [method]`.
use std::time::Instant;

use hdvib::parameters::{Method, Preset};
use hdvib::simulate::{no_progress, SimOptions};
use hdvib::{Channel, Model};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let preset = Preset::from_name(args.get(1).map_or("exp1", |s| s)).expect("preset");
    let mut config = preset.config();
    if let Some(s) = args.get(2) {
        config.simulation.substeps = s.parse().expect("substeps");
    }
    if args.get(3).map(|s| s.as_str()) == Some("dopri5") {
        config.simulation.method = Method::Dopri5;
    }
    if let Ok(n) = std::env::var("ORDERS") {
        // Keep orders 0..=n of the installation errors (a cost probe).
        let n: usize = n.parse().expect("ORDERS");
        let e = &mut config.installation_error;
        for (a, p) in [
            (&mut e.flexspline, &mut e.flexspline_phase),
            (&mut e.circular_spline, &mut e.circular_spline_phase),
        ] {
            a.truncate(n + 1);
            p.truncate(n);
        }
    }
    let start = Instant::now();
    let r = Model::new(&config)
        .expect("model")
        .simulate(
            &SimOptions::from(&config.simulation),
            &channels(),
            &mut no_progress,
        )
        .expect("simulate");
    let wall = start.elapsed().as_secs_f64();
    println!(
        "{} samples, record {:.3} s, wall {:.3} s, real-time factor {:.1}, stats {:?}",
        r.samples(),
        r.plan.duration,
        wall,
        (r.plan.duration + r.plan.t0) / wall,
        r.stats
    );
}

/// `CHANNELS=translational|torsional` restricts the run to one subsystem.
fn channels() -> Vec<Channel> {
    let which = std::env::var("CHANNELS").unwrap_or_default();
    Channel::all()
        .into_iter()
        .filter(|c| match which.as_str() {
            "translational" => c.is_translational(),
            "torsional" => !c.is_translational(),
            _ => true,
        })
        .collect()
}
