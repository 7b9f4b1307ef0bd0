//! The Vold-Kalman order-tracking filter and the rpm maps (docs/model.md §17.4), against
//! oracles: a swept record of known orders, the filter's −3 dB band edge, a dense solve of the
//! same least-squares problem, and the band storage's linear growth.

// The dense reference solves read as their textbook index loops.
#![allow(clippy::needless_range_loop)]

mod common;

use std::f64::consts::{PI, SQRT_2};

use common::Lcg;
use hdvib::diagnostics::order_maps::{rpm_frequency_map, rpm_order_map, RpmOrderOptions};
use hdvib::diagnostics::vold_kalman::{
    response, vold_kalman, weighting, SymmetricBand, VkOptions, MAX_BAND_VALUES,
};
use hdvib::signal::{SignalError, StftOptions};

const FS: f64 = 600.0;

/// A sweep 10 → 40 rev/s over `seconds`: the angle (rad) at every sample at `FS`.
fn sweep_angle(seconds: f64) -> Vec<f64> {
    let n = (seconds * FS) as usize;
    (0..n)
        .map(|j| {
            let t = j as f64 / FS;
            2.0 * PI * (10.0 * t + 15.0 * t * t / seconds)
        })
        .collect()
}

/// `Σ A_i cos(k_i θ + φ_i)` plus Gaussian noise of standard deviation `sigma`.
fn record(angle: &[f64], parts: &[(f64, f64, f64)], sigma: f64, seed: u64) -> Vec<f64> {
    let mut rng = Lcg(seed);
    angle
        .iter()
        .map(|&a| {
            parts
                .iter()
                .map(|(k, amp, ph)| amp * (k * a + ph).cos())
                .sum::<f64>()
                + sigma * rng.gaussian()
        })
        .collect()
}

/// The four orders of the oracle: order, amplitude, phase.
const PARTS: [(f64, f64, f64); 4] = [
    (1.0, 1.0, 0.3),
    (0.5, 0.6, -1.0),
    (SQRT_2, 0.8, 2.0),
    (2.0, 0.5, 0.0),
];

/// A 30 s sweep of the four orders with noise of σ = 0.05 (SNR 26 dB for the weakest order):
/// each order's amplitude within 2 % of the truth at every sample more than 2 s from either end.
///
/// Why 2 %: the envelope's noise is the record's noise in the filter's band, standard deviation
/// `σ √(2 ∫|H|² df / fs)` per quadrature (docs/model.md §17.4): 2.3e-3 for B = 0.5 Hz and
/// p = 1 (∫|H|² = 0.61 Hz), 3.0e-3 for B = 1 Hz and p = 2 (1.04 Hz), so 0.5-0.6 % of the
/// weakest amplitude (0.5) at one standard deviation: the 2 % bound is over three of them over
/// about 70 independent stretches of the envelope (measured: 1.2 % and 1.5 % at worst). Why 2 s: a constant envelope is unbiased up to the ends (it satisfies the
/// structural equation exactly), but there it is estimated from one side only, with twice the
/// variance; 2 s is several correlation times of the filter (0.4 s).
#[test]
fn a_sweep_of_four_orders_is_tracked_within_2_percent() {
    let seconds = 30.0;
    let angle = sweep_angle(seconds);
    let x = record(&angle, &PARTS, 0.05, 7);
    let orders: Vec<f64> = PARTS.iter().map(|p| p.0).collect();
    // p = 2 at 1 Hz: its condition number at 0.5 Hz would be above the limit.
    for (differences, bandwidth_hz) in [(1, 0.5), (2, 1.0)] {
        let options = VkOptions {
            bandwidth_hz,
            differences,
        };
        let vk = vold_kalman(&x, &angle, FS, &orders, &options).unwrap();
        let margin = (2.0 * FS) as usize;
        for (tracked, (k, amp, phase)) in vk.orders.iter().zip(PARTS) {
            assert_eq!(tracked.order, k);
            let middle = margin..x.len() - margin;
            let worst = tracked.amplitude[middle.clone()]
                .iter()
                .map(|a| (a - amp).abs() / amp)
                .fold(0.0, f64::max);
            assert!(
                worst < 0.02,
                "p = {differences}, order {k}: amplitude off by {worst:.4} of {amp}"
            );
            // The phase too, to the same relative noise (0.02 rad).
            let worst_phase = tracked.phase[middle.clone()]
                .iter()
                .map(|p| ((p - phase + PI).rem_euclid(2.0 * PI) - PI).abs())
                .fold(0.0, f64::max);
            assert!(
                worst_phase < 0.02,
                "p = {differences}, order {k}: phase off by {worst_phase:.4} rad"
            );
            // The waveform is the order itself.
            let j = x.len() / 2;
            let truth = amp * (k * angle[j] + phase).cos();
            assert!((tracked.waveform[j] - truth).abs() < 0.02 * amp);
        }
    }
}

/// Two orders 0.5 Hz apart inside each other's 2 Hz band are told apart when tracked together,
/// and not when tracked one at a time: the joint problem separates close and crossing orders.
#[test]
fn close_orders_are_separated_by_the_joint_problem() {
    let n = (20.0 * FS) as usize;
    let angle: Vec<f64> = (0..n).map(|j| 2.0 * PI * 10.0 * j as f64 / FS).collect();
    let parts = [(1.0, 1.0, 0.0), (1.05, 0.5, 1.0)];
    let x = record(&angle, &parts, 0.0, 1);
    let options = VkOptions {
        bandwidth_hz: 2.0,
        differences: 1,
    };
    let joint = vold_kalman(&x, &angle, FS, &[1.0, 1.05], &options).unwrap();
    let middle = (3.0 * FS) as usize..n - (3.0 * FS) as usize;
    for (tracked, (_, amp, _)) in joint.orders.iter().zip(parts) {
        let worst = tracked.amplitude[middle.clone()]
            .iter()
            .map(|a| (a - amp).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-3 * amp, "order {}: {worst}", tracked.order);
    }
    // Alone, order 1 lets its neighbour in: its envelope beats by about H(0.5 Hz) × 0.5.
    let alone = vold_kalman(&x, &angle, FS, &[1.0], &options).unwrap();
    let a = &alone.orders[0].amplitude[middle];
    let (lo, hi) = a
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), v| (l.min(*v), h.max(*v)));
    let beat = 0.5 * response(0.5, 2.0, FS, 1);
    assert!(
        (hi - 1.0 - beat).abs() < 0.02 && (1.0 - lo - beat).abs() < 0.02,
        "{lo}..{hi}, beat {beat}"
    );
}

/// The band edge: a tone B/2 from the tracked order passes at 1/√2 of its amplitude (−3 dB),
/// and one on the order at 1, within 0.2 % (what remains of the tone's image at twice the order
/// frequency, H(41 Hz) ≈ 1.5e-3 for p = 1).
#[test]
fn the_band_edge_passes_at_one_over_root_2() {
    let n = (20.0 * FS) as usize;
    let angle: Vec<f64> = (0..n).map(|j| 2.0 * PI * 20.0 * j as f64 / FS).collect();
    let bandwidth = 2.0;
    for differences in [1, 2] {
        let options = VkOptions {
            bandwidth_hz: bandwidth,
            differences,
        };
        for (offset, gain) in [(bandwidth / 2.0, 1.0 / SQRT_2), (0.0, 1.0)] {
            let x: Vec<f64> = (0..n)
                .map(|j| (2.0 * PI * (20.0 + offset) * j as f64 / FS).cos())
                .collect();
            let vk = vold_kalman(&x, &angle, FS, &[1.0], &options).unwrap();
            let middle = &vk.orders[0].amplitude[n / 4..3 * n / 4];
            let mean = middle.iter().sum::<f64>() / middle.len() as f64;
            assert!(
                (mean - gain).abs() < 2e-3 * gain,
                "p = {differences}, offset {offset} Hz: gain {mean}, expected {gain}"
            );
        }
    }
}

/// A dense symmetric positive definite solve by Cholesky (the reference).
fn dense_solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
    let n = b.len();
    for j in 0..n {
        let mut d = a[j][j];
        for k in 0..j {
            d -= a[j][k] * a[j][k];
        }
        let d = d.sqrt();
        a[j][j] = d;
        for i in j + 1..n {
            let mut s = a[i][j];
            for k in 0..j {
                s -= a[i][k] * a[j][k];
            }
            a[i][j] = s / d;
        }
    }
    for i in 0..n {
        for k in 0..i {
            b[i] -= a[i][k] * b[k];
        }
        b[i] /= a[i][i];
    }
    for i in (0..n).rev() {
        for k in i + 1..n {
            b[i] -= a[k][i] * b[k];
        }
        b[i] /= a[i][i];
    }
    b
}

/// The banded `LDLᵀ` equals a dense Cholesky on a random band matrix, to 1e-12.
#[test]
fn the_band_solver_equals_a_dense_solve() {
    let (n, m) = (30, 5);
    let mut rng = Lcg(3);
    let mut band = SymmetricBand::zeros(n, m).unwrap();
    let mut dense = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in i.saturating_sub(m)..=i {
            let v = if i == j {
                2.0 * m as f64 + rng.next()
            } else {
                rng.next()
            };
            band.add(i, j, v);
            dense[i][j] = v;
            dense[j][i] = v;
        }
    }
    assert_eq!(band.stored(), n * (m + 1));
    let b: Vec<f64> = (0..n).map(|_| rng.next()).collect();
    let reference = dense_solve(dense, b.clone());
    let mut x = b;
    band.factor().unwrap();
    band.solve(&mut x);
    for (u, v) in x.iter().zip(&reference) {
        assert!((u - v).abs() < 1e-12, "{u} vs {v}");
    }
}

/// The filter equals the dense least-squares solution of its definition (data rows and
/// structural rows written out, normal equations formed densely), to 1e-10.
#[test]
fn the_filter_equals_the_dense_least_squares_solution() {
    let n = 40;
    let mut rng = Lcg(11);
    let mut at = 0.0;
    let angle: Vec<f64> = (0..n)
        .map(|_| {
            at += 0.3 + 0.2 * rng.next();
            at
        })
        .collect();
    let x: Vec<f64> = (0..n).map(|_| rng.next()).collect();
    let orders = [1.0, 2.5];
    for differences in [1u32, 2] {
        let bandwidth = 40.0;
        let vk = vold_kalman(
            &x,
            &angle,
            FS,
            &orders,
            &VkOptions {
                bandwidth_hz: bandwidth,
                differences,
            },
        )
        .unwrap();
        let r = weighting(bandwidth, FS, differences);
        let unknowns = 4 * n;
        // The rows of the least-squares problem: data then r·(differences).
        let mut rows: Vec<(Vec<f64>, f64)> = Vec::new();
        for j in 0..n {
            let mut row = vec![0.0; unknowns];
            for (c, k) in orders.iter().enumerate() {
                row[4 * j + 2 * c] = (k * angle[j]).cos();
                row[4 * j + 2 * c + 1] = -(k * angle[j]).sin();
            }
            rows.push((row, x[j]));
        }
        let coef: &[f64] = if differences == 1 {
            &[1.0, -1.0]
        } else {
            &[1.0, -2.0, 1.0]
        };
        for j in differences as usize..n {
            for c in 0..4 {
                let mut row = vec![0.0; unknowns];
                for (q, cq) in coef.iter().enumerate() {
                    row[4 * (j - q) + c] = r * cq;
                }
                rows.push((row, 0.0));
            }
        }
        let mut a = vec![vec![0.0; unknowns]; unknowns];
        let mut b = vec![0.0; unknowns];
        for (row, y) in &rows {
            for i in 0..unknowns {
                b[i] += row[i] * y;
                for j in 0..unknowns {
                    a[i][j] += row[i] * row[j];
                }
            }
        }
        let u = dense_solve(a, b);
        for (c, tracked) in vk.orders.iter().enumerate() {
            for j in 0..n {
                let (re, im) = (u[4 * j + 2 * c], u[4 * j + 2 * c + 1]);
                let scale = 1.0 + re.hypot(im);
                assert!(
                    (tracked.amplitude[j] - re.hypot(im)).abs() < 1e-10 * scale,
                    "p = {differences}, order {c}, sample {j}"
                );
                let (s, co) = (orders[c] * angle[j]).sin_cos();
                assert!((tracked.waveform[j] - (re * co - im * s)).abs() < 1e-10 * scale);
            }
        }
    }
}

/// The cost is linear: the band storage holds 4 K² (p + 1) values per sample, whatever the
/// record's length.
#[test]
fn the_band_storage_grows_linearly() {
    let orders = [1.0, 2.0];
    for differences in [1u32, 2] {
        let options = VkOptions {
            bandwidth_hz: 2.0,
            differences,
        };
        for n in [1000usize, 2000, 4000] {
            let angle: Vec<f64> = (0..n).map(|j| 0.2 * j as f64).collect();
            let x: Vec<f64> = angle.iter().map(|a| a.cos()).collect();
            let vk = vold_kalman(&x, &angle, FS, &orders, &options).unwrap();
            assert_eq!(vk.unknowns, 4 * n);
            assert_eq!(vk.band_width, 4 * (differences as usize + 1));
            assert_eq!(
                vk.band_values,
                16 * (differences as usize + 1) * n,
                "p = {differences}, {n} samples"
            );
        }
    }
}

fn parameter_name(e: SignalError) -> &'static str {
    match e {
        SignalError::Parameter { name, .. } => name,
        other => panic!("expected a parameter error, got {other}"),
    }
}

#[test]
fn bad_input_is_refused() {
    let n = 600;
    let angle: Vec<f64> = (0..n).map(|j| 2.0 * PI * 20.0 * j as f64 / FS).collect();
    let x: Vec<f64> = angle.iter().map(|a| a.cos()).collect();
    let ok = VkOptions::default();
    let err = |orders: &[f64], o: VkOptions| vold_kalman(&x, &angle, FS, orders, &o).unwrap_err();
    // Order 15 at 20 rev/s is 300 Hz: half the sample rate.
    let e = err(&[1.0, 15.0], ok);
    assert!(e.to_string().contains("half the sample rate"), "{e}");
    assert_eq!(parameter_name(e), "orders");
    assert_eq!(parameter_name(err(&[], ok)), "orders");
    assert_eq!(parameter_name(err(&[1.0, -1.0], ok)), "orders");
    assert_eq!(parameter_name(err(&[0.0], ok)), "orders");
    for b in [0.0, -1.0, f64::NAN, 300.0] {
        let o = VkOptions {
            bandwidth_hz: b,
            ..ok
        };
        assert_eq!(parameter_name(err(&[1.0], o)), "bandwidth_hz");
    }
    let o = VkOptions {
        differences: 3,
        ..ok
    };
    assert_eq!(parameter_name(err(&[1.0], o)), "differences");
    // Too narrow a band for p = 2 at this rate: refused as ill-conditioned.
    let o = VkOptions {
        bandwidth_hz: 0.01,
        differences: 2,
    };
    let e = err(&[1.0], o);
    assert!(e.to_string().contains("ill-conditioned"), "{e}");
    // An angle of another length.
    let e = vold_kalman(&x, &angle[1..], FS, &[1.0], &ok).unwrap_err();
    assert_eq!(parameter_name(e), "angle");
    // Too large for the band storage: refused before allocating.
    let big = 40_000;
    let angle: Vec<f64> = (0..big).map(|j| 1e-3 * j as f64).collect();
    let x = vec![0.0; big];
    let orders: Vec<f64> = (1..=32).map(f64::from).collect();
    match vold_kalman(&x, &angle, FS, &orders, &ok) {
        Err(SignalError::TooLarge { count, limit, .. }) => {
            assert!(count > limit && limit == MAX_BAND_VALUES as f64)
        }
        other => panic!("expected TooLarge, got {other:?}"),
    }
}

/// The rpm-order map of the sweep: order 1 reads its amplitude in every column, each column at
/// the sweep's mean speed over its revolutions.
#[test]
fn the_rpm_order_map_holds_the_orders_at_their_speeds() {
    let seconds = 30.0;
    let angle = sweep_angle(seconds);
    let x = record(&angle, &PARTS, 0.0, 5);
    // 10 samples per revolution: at 40 rev/s the kernel's band then ends at order 6, 240 Hz.
    let options = RpmOrderOptions {
        samples_per_rev: 10,
        ..RpmOrderOptions::new(4.0)
    };
    let map = rpm_order_map(&x, &angle, FS, &options).unwrap();
    let rows = map.rows.len();
    assert!((map.rows[1] - 1.0 / 16.0).abs() < 1e-12);
    let one = 16; // order 1 on bin 16 (bins 1/16 order apart)
    let two = 32;
    assert!(map.rpm.len() > 10);
    for (c, (&rpm, &t)) in map.rpm.iter().zip(&map.time_s).enumerate() {
        // The sweep's speed at the segment's centre, within its change over 8 revolutions.
        let truth = 60.0 * (10.0 + 30.0 * t / seconds);
        assert!(
            (rpm - truth).abs() < 2e-3 * truth,
            "column {c}: {rpm} vs {truth}"
        );
        let column = &map.values[c * rows..(c + 1) * rows];
        assert!(
            (column[one] - 1.0).abs() < 0.01,
            "column {c}: {}",
            column[one]
        );
        assert!(
            (column[two] - 0.5).abs() < 0.01,
            "column {c}: {}",
            column[two]
        );
    }
    // Increasing speed along the columns, 600 to 2400 rpm.
    assert!(map.rpm.windows(2).all(|w| w[1] > w[0]));
    assert!(map.rpm[0] > 600.0 && *map.rpm.last().unwrap() < 2400.0);
}

/// The rpm-frequency map: each segment at its mean speed, order 1 at the column's peak
/// frequency (within a bin).
#[test]
fn the_rpm_frequency_map_follows_the_speed() {
    let angle: Vec<f64> = (0..6000)
        .map(|j| {
            let t = j as f64 / FS;
            2.0 * PI * (10.0 * t + 1.0 * t * t)
        })
        .collect();
    let x: Vec<f64> = angle.iter().map(|a| a.cos()).collect();
    let map = rpm_frequency_map(&x, &angle, FS, &StftOptions::new(256)).unwrap();
    let rows = map.rows.len();
    let step = FS / 256.0;
    for (c, (&rpm, &t)) in map.rpm.iter().zip(&map.time_s).enumerate() {
        let truth = 60.0 * (10.0 + 2.0 * t);
        assert!(
            (rpm - truth).abs() < 1e-6 * truth,
            "column {c}: {rpm} vs {truth}"
        );
        let column = &map.values[c * rows..(c + 1) * rows];
        let peak = (0..rows)
            .max_by(|&a, &b| column[a].total_cmp(&column[b]))
            .unwrap();
        assert!((map.rows[peak] - rpm / 60.0).abs() <= step, "column {c}");
    }
}
