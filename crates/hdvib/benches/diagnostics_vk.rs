//! Criterion benchmarks of the Vold-Kalman filter and the rpm maps (docs/model.md §17.4) on a
//! 60 s record sampled at 50 kHz (3 000 000 samples), the shaft sweeping 10 → 40 rev/s.
//! `cargo bench -p hdvib --bench diagnostics_vk`.
//!
//! - `vk/2_orders_p1`: orders 1 and 2, 1 Hz bandwidth, first differences (12e6 unknowns, the
//!   band storage 9.6e7 values, 768 MB);
//! - `vk/2_orders_p1_30s`: the same over the first 30 s: the baseline of the linear growth
//!   (half the samples);
//! - `vk/1_order_p1_30s`: one order over the first 30 s (a quarter of the band per sample);
//! - `maps/rpm_order`: the rpm-order map to order 20 (16 revolutions a segment);
//! - `maps/rpm_frequency`: the rpm-frequency map (4096-sample segments, 75 % overlap).

use std::f64::consts::PI;

use criterion::{criterion_group, criterion_main, Criterion};
use hdvib::diagnostics::order_maps::{rpm_frequency_map, rpm_order_map, RpmOrderOptions};
use hdvib::diagnostics::vold_kalman::{vold_kalman, VkOptions};
use hdvib::signal::StftOptions;

const FS: f64 = 50_000.0;
const SECONDS: f64 = 60.0;

fn record() -> (Vec<f64>, Vec<f64>) {
    let n = (FS * SECONDS) as usize;
    let angle: Vec<f64> = (0..n)
        .map(|j| {
            let t = j as f64 / FS;
            2.0 * PI * (10.0 * t + 15.0 * t * t / SECONDS)
        })
        .collect();
    let x = angle
        .iter()
        .map(|a| a.cos() + 0.5 * (2.0 * a).cos() + 0.1 * (7.3 * a).sin())
        .collect();
    (x, angle)
}

fn vk(c: &mut Criterion) {
    let (x, angle) = record();
    let options = VkOptions {
        bandwidth_hz: 1.0,
        differences: 1,
    };
    let mut group = c.benchmark_group("vk");
    group.sample_size(10);
    let half = x.len() / 2;
    group.bench_function("1_order_p1_30s", |b| {
        b.iter(|| vold_kalman(&x[..half], &angle[..half], FS, &[1.0], &options).unwrap())
    });
    group.bench_function("2_orders_p1_30s", |b| {
        b.iter(|| vold_kalman(&x[..half], &angle[..half], FS, &[1.0, 2.0], &options).unwrap())
    });
    group.bench_function("2_orders_p1", |b| {
        b.iter(|| vold_kalman(&x, &angle, FS, &[1.0, 2.0], &options).unwrap())
    });
    group.finish();
    let mut group = c.benchmark_group("maps");
    group.sample_size(10);
    group.bench_function("rpm_order", |b| {
        b.iter(|| rpm_order_map(&x, &angle, FS, &RpmOrderOptions::new(20.0)).unwrap())
    });
    let stft = StftOptions {
        overlap: 3072,
        ..StftOptions::new(4096)
    };
    group.bench_function("rpm_frequency", |b| {
        b.iter(|| rpm_frequency_map(&x, &angle, FS, &stft).unwrap())
    });
    group.finish();
}

criterion_group!(benches, vk);
criterion_main!(benches);
