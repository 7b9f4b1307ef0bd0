//! Criterion benchmark of [`hdvib::eigenvalues`] against nalgebra's eigenvalue routines on the
//! matrices of the two callers' sizes: the 42-row step recurrence of EABM6's growth check
//! (balanced as the check balances it) and a 36-row state matrix of the modal analysis. Run
//! with `cargo bench -p hdvib --bench eigenvalues`; read the times as ratios within one run.
//!
//! - `hdvib`: [`hdvib::eigenvalues::eigenvalues`], bounded, no Schur vectors;
//! - `nalgebra_schur`: `nalgebra::Schur::try_new` (bounded, forms the Schur vectors) and its
//!   `complex_eigenvalues`;
//! - `nalgebra_unbounded`: nalgebra's `complex_eigenvalues` of the matrix (no vectors, but no
//!   iteration bound: the reason hdvib does not call it).

use criterion::{criterion_group, criterion_main, Criterion};
use hdvib::eigenvalues::{eigenvalues, STEPS_PER_EIGENVALUE};
use hdvib::integrate::eabm6::Eabm6Coefficients;
use nalgebra::DMatrix;

/// A chain of six masses on springs (translational stand-in of the drive: modes of 1-8 kHz,
/// light damping), its linear part `L` and a Jacobian with the mesh spring 30 % stiffer,
/// as `[q, q̇]` systems of 12 states.
fn chain() -> ([[f64; 12]; 12], [[f64; 12]; 12]) {
    let stiffness_over_mass = |mesh: f64| {
        let mut k = [[0.0; 6]; 6];
        for i in 0..6 {
            let spring = if i == 2 { mesh } else { 1.0 }
                * (2.0 * std::f64::consts::PI * 1.5e3).powi(2)
                * (1.0 + i as f64);
            k[i][i] += spring;
            if i + 1 < 6 {
                k[i][i] += spring;
                k[i + 1][i + 1] += spring;
                k[i][i + 1] -= spring;
                k[i + 1][i] -= spring;
            }
        }
        k
    };
    let state = |k: [[f64; 6]; 6]| {
        let mut a = [[0.0; 12]; 12];
        for i in 0..6 {
            a[i][6 + i] = 1.0;
            for j in 0..6 {
                a[6 + i][j] = -k[i][j];
                a[6 + i][6 + j] = -2e-4 * k[i][j].abs().sqrt();
            }
        }
        a
    };
    (
        state(stiffness_over_mass(1.0)),
        state(stiffness_over_mass(1.3)),
    )
}

/// The balanced 42-row recurrence of EABM6's growth check at one step per sample of 51.2 kHz.
fn growth_matrix() -> DMatrix<f64> {
    let (linear, jacobian) = chain();
    let c = Eabm6Coefficients::new(&linear, 1.0 / 51_200.0).unwrap();
    c.recurrence(&jacobian).unwrap()
}

/// A 36-row state matrix `[[0, I], [−A, −C]]` of 18 lightly damped coupled DoFs, scaled as the
/// modal analysis scales it (entries of one size).
fn state_matrix() -> DMatrix<f64> {
    let n = 18;
    let a = DMatrix::from_fn(n, n, |i, j| {
        if i == j {
            1.0 + 0.2 * i as f64
        } else if i.abs_diff(j) == 1 {
            -0.3
        } else {
            0.0
        }
    });
    let mut s = DMatrix::zeros(2 * n, 2 * n);
    s.view_mut((0, n), (n, n)).fill_with_identity();
    s.view_mut((n, 0), (n, n)).copy_from(&(-&a));
    s.view_mut((n, n), (n, n)).copy_from(&(&a * -0.01));
    s
}

fn compare(c: &mut Criterion) {
    for (name, m) in [("growth_42", growth_matrix()), ("modal_36", state_matrix())] {
        let steps = STEPS_PER_EIGENVALUE * m.nrows();
        let mut group = c.benchmark_group(name);
        group.bench_function("hdvib", |b| b.iter(|| eigenvalues(&m, steps).unwrap()));
        group.bench_function("nalgebra_schur", |b| {
            b.iter(|| {
                nalgebra::Schur::try_new(m.clone(), f64::EPSILON, 100_000)
                    .unwrap()
                    .complex_eigenvalues()
            })
        });
        group.bench_function("nalgebra_unbounded", |b| {
            b.iter(|| m.clone().complex_eigenvalues())
        });
        group.finish();
    }
}

criterion_group!(benches, compare);
criterion_main!(benches);
