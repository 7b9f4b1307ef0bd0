//! Criterion benchmarks of the simulator. `cargo bench -p hdvib` runs both groups;
//! `cargo bench -p hdvib -- short` only the CI-sized one.
//!
//! - `short/exp1_one_period_yf_acc`: one response period (2.02 s) of one channel, translation only.
//! - `full/exp1_default_all_channels`: the default exp1 run (20.2 s record, 27 channels), in
//!   memory; `bench/bench.py` times the same run end to end with the npy written.

use std::ops::ControlFlow;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use hdvib::parameters::Preset;
use hdvib::simulate::{simulate, Channel};

fn short(c: &mut Criterion) {
    let mut config = Preset::Exp1.config();
    config.simulation.periods = 1;
    let channels = Channel::parse_list("yf.acc").unwrap();
    let mut group = c.benchmark_group("short");
    group.sample_size(10);
    group.throughput(Throughput::Elements(103_424));
    group.bench_function("exp1_one_period_yf_acc", |b| {
        b.iter(|| simulate(&config, &channels, &mut |_| ControlFlow::Continue(())).unwrap())
    });
    group.finish();
}

fn full(c: &mut Criterion) {
    let config = Preset::Exp1.config();
    let mut group = c.benchmark_group("full");
    group.sample_size(10);
    group.throughput(Throughput::Elements(1_034_240));
    group.bench_function("exp1_default_all_channels", |b| {
        b.iter(|| simulate(&config, &[], &mut |_| ControlFlow::Continue(())).unwrap())
    });
    group.finish();
}

criterion_group!(benches, short, full);
criterion_main!(benches);
