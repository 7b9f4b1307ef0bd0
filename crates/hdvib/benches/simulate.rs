//! Criterion benchmarks of the simulator. `cargo bench -p hdvib` runs both groups;
//! `cargo bench -p hdvib -- short` only the CI-sized one.
//!
//! - `short/exp1_one_period_yf_acc`: one response period (2.02 s) of one channel, translation only.
//! - `full/exp1_default_all_channels`: the default exp1 run (20.2 s record, 27 channels), in
//!   memory, the model built outside the loop; `bench/bench.py` times the same run end to end with the npy written.
//! - `balance/exp1_periodic_steady_state`: the exact periodic state of exp1 by harmonic balance
//!   (`Model::steady_state`), next to `balance/exp1_one_period_after_settling`: the
//!   time integration of the same period (0.5 s settle + 2.02 s, translation only), its
//!   baseline in the same run.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use hdvib::parameters::Preset;
use hdvib::simulate::{no_progress, SimOptions};
use hdvib::{Channel, Model};

/// The exp1 model, built once outside the timed loops.
fn exp1() -> Model {
    Model::new(&Preset::Exp1.config()).unwrap()
}

fn short(c: &mut Criterion) {
    let (model, options) = (exp1(), SimOptions::default().with_periods(1));
    let channels = Channel::parse_list("yf.acc").unwrap();
    let mut group = c.benchmark_group("short");
    group.sample_size(10);
    group.throughput(Throughput::Elements(103_424));
    group.bench_function("exp1_one_period_yf_acc", |b| {
        b.iter(|| {
            model
                .simulate(&options, &channels, &mut no_progress)
                .unwrap()
        })
    });
    group.finish();
}

fn full(c: &mut Criterion) {
    let (model, options) = (exp1(), SimOptions::default());
    let mut group = c.benchmark_group("full");
    group.sample_size(10);
    group.throughput(Throughput::Elements(1_034_240));
    group.bench_function("exp1_default_all_channels", |b| {
        b.iter(|| model.simulate(&options, &[], &mut no_progress).unwrap())
    });
    group.finish();
}

fn balance(c: &mut Criterion) {
    use hdvib::theory::predict::SteadyStateOptions;
    let (model, options) = (exp1(), SimOptions::default().with_periods(1));
    let channels = Channel::parse_list("yf.acc,yf.disp,xf.acc").unwrap();
    let mut group = c.benchmark_group("balance");
    group.sample_size(10);
    group.bench_function("exp1_one_period_after_settling", |b| {
        b.iter(|| {
            model
                .simulate(&options, &channels, &mut no_progress)
                .unwrap()
        })
    });
    group.bench_function("exp1_periodic_steady_state", |b| {
        b.iter(|| model.steady_state(&SteadyStateOptions::default()).unwrap())
    });
    group.finish();
}

criterion_group!(benches, short, full, balance);
criterion_main!(benches);
