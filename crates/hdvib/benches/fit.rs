//! Criterion benchmarks of calibration (`hdvib fit`). `cargo bench -p hdvib --bench fit`.
//!
//! - `fit/forward_one_record`: one forward evaluation, the steady state's lines of `sensor.acc`
//!   for one record of the digital twin (exp1 at 3000 rpm, lines to 1 kHz): the unit every
//!   fit is made of, and the baseline of the group.
//! - `fit/twin_5_params_3_records`: the whole fit of `tests/fit_twin.rs`: five parameters from
//!   three records (3000, 2400, 1800 rpm), two starts, with the statistics at the optimum
//!   (the records are simulated outside the loop). Its time over the first's is the number of
//!   forward evaluations the fit costs, at the two cores' parallelism.

#[path = "../tests/common/twin.rs"]
mod twin;

use criterion::{criterion_group, criterion_main, Criterion};
use hdvib::fit::FitProblem;

fn fit(c: &mut Criterion) {
    let records: Vec<_> = twin::SPEEDS_RPM
        .iter()
        .map(|rpm| twin::twin_record(*rpm, 1e-9, 1))
        .collect();
    let problem = FitProblem::new(twin::spec(twin::ALL_FIVE, 2), None, records).unwrap();
    let start = problem.start_values();
    let mut group = c.benchmark_group("fit");
    group.sample_size(10);
    group.bench_function("forward_one_record", |b| {
        b.iter(|| problem.record_lines(0, &start).unwrap())
    });
    group.bench_function("twin_5_params_3_records", |b| {
        b.iter(|| {
            problem
                .fit(&Default::default(), &[], &|_| {}, &|| false)
                .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, fit);
criterion_main!(benches);
