//! `hdvib::eigenvalues` against oracles: matrices of known spectrum (an orthogonal similarity of
//! a block-diagonal matrix, companion matrices of known roots, cyclic permutations), the trace
//! and determinant laws, nalgebra's Schur form on random matrices, and its bound.

use hdvib::eigenvalues::{eigenvalues, spectral_radius, STEPS_PER_EIGENVALUE};
use nalgebra::{Complex, DMatrix};
use proptest::prelude::*;

type C64 = Complex<f64>;

/// A seeded generator of uniform numbers in [-0.5, 0.5).
fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
}

fn bound(n: usize) -> usize {
    STEPS_PER_EIGENVALUE * n.max(1)
}

/// The largest distance from an eigenvalue of `got` to its partner in `want`, paired greedily
/// (nearest unused first), both of one length.
fn distance(got: &[C64], want: &[C64]) -> f64 {
    assert_eq!(got.len(), want.len());
    let mut unused: Vec<C64> = want.to_vec();
    let mut worst = 0.0f64;
    for g in got {
        let (i, d) = unused
            .iter()
            .enumerate()
            .map(|(i, w)| (i, (g - w).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        worst = worst.max(d);
        unused.swap_remove(i);
    }
    worst
}

/// A random orthogonal matrix: the Q of a random matrix's QR factorisation.
fn orthogonal(n: usize, next: &mut impl FnMut() -> f64) -> DMatrix<f64> {
    DMatrix::from_fn(n, n, |_, _| next()).qr().q()
}

/// `Q B Qᵀ` for the block-diagonal `B` of the given real eigenvalues and complex pairs
/// (`a ± ib` as `[[a, b], [−b, a]]`), and its spectrum. A normal matrix: every eigenvalue's
/// condition number is 1.
fn known_spectrum(
    reals: &[f64],
    pairs: &[(f64, f64)],
    next: &mut impl FnMut() -> f64,
) -> (DMatrix<f64>, Vec<C64>) {
    let n = reals.len() + 2 * pairs.len();
    let mut b = DMatrix::zeros(n, n);
    let mut spectrum = Vec::new();
    for (i, &r) in reals.iter().enumerate() {
        b[(i, i)] = r;
        spectrum.push(C64::new(r, 0.0));
    }
    for (j, &(re, im)) in pairs.iter().enumerate() {
        let i = reals.len() + 2 * j;
        b[(i, i)] = re;
        b[(i + 1, i + 1)] = re;
        b[(i, i + 1)] = im;
        b[(i + 1, i)] = -im;
        spectrum.push(C64::new(re, im));
        spectrum.push(C64::new(re, -im));
    }
    let q = orthogonal(n, next);
    (&q * b * q.transpose(), spectrum)
}

#[test]
fn normal_matrices_of_known_spectrum() {
    let mut next = uniform(0x2545_f491_4f6c_dd1d);
    for n_real in [0usize, 1, 2, 5, 12] {
        for n_pairs in [0usize, 1, 3, 15] {
            if n_real + 2 * n_pairs == 0 {
                continue;
            }
            let reals: Vec<f64> = (0..n_real).map(|_| 10.0 * next()).collect();
            let pairs: Vec<(f64, f64)> = (0..n_pairs)
                .map(|_| (10.0 * next(), 0.1 + 10.0 * next().abs()))
                .collect();
            let (m, want) = known_spectrum(&reals, &pairs, &mut next);
            let got = eigenvalues(&m, bound(m.nrows())).expect("converges");
            let err = distance(&got, &want);
            // Backward stable and condition 1: about n ε ‖m‖ (‖m‖ ≤ 10 here).
            assert!(err < 1e-12, "{n_real} real, {n_pairs} pairs: error {err:e}");
        }
    }
}

#[test]
fn a_step_recurrence_like_the_growth_check_s() {
    // Moduli spread as those of a stable stepper's recurrence (0.2 .. 1 − 1e-6), n = 42.
    let mut next = uniform(7);
    let pairs: Vec<(f64, f64)> = (0..21)
        .map(|k| {
            let (r, angle) = (1.0 - 10f64.powf(-0.3 * k as f64 - 0.7), 3.0 * next());
            (r * angle.cos(), r * angle.sin().abs().max(1e-3))
        })
        .collect();
    let (m, want) = known_spectrum(&[], &pairs, &mut next);
    let got = eigenvalues(&m, bound(42)).unwrap();
    assert!(distance(&got, &want) < 1e-13);
    let radius = want.iter().map(|z| z.norm()).fold(0.0, f64::max);
    assert!((spectral_radius(&m, bound(42)).unwrap() - radius).abs() < 1e-13);
}

#[test]
fn companion_matrices_give_their_polynomial_s_roots() {
    // (x − 1)(x − 2)…(x − 6), and x⁴ + 1 (the roots e^{±iπ/4}, e^{±3iπ/4}).
    let roots: Vec<f64> = (1..=6).map(f64::from).collect();
    let mut coefficients = vec![1.0]; // highest power first
    for r in &roots {
        let mut next = coefficients.clone();
        next.push(0.0);
        for i in 1..next.len() {
            next[i] -= r * coefficients[i - 1];
        }
        coefficients = next;
    }
    let companion = |c: &[f64]| {
        let n = c.len() - 1;
        DMatrix::from_fn(n, n, |i, j| {
            if i == 0 {
                -c[j + 1] / c[0]
            } else if i == j + 1 {
                1.0
            } else {
                0.0
            }
        })
    };
    let got = eigenvalues(&companion(&coefficients), bound(6)).unwrap();
    let want: Vec<C64> = roots.iter().map(|&r| C64::new(r, 0.0)).collect();
    // The roots of this polynomial are ill-conditioned (Wilkinson's example in small): about
    // 1e4 ε.
    assert!(distance(&got, &want) < 1e-10, "{got:?}");
    let got = eigenvalues(&companion(&[1.0, 0.0, 0.0, 0.0, 1.0]), bound(4)).unwrap();
    let want: Vec<C64> = [1.0f64, 3.0, 5.0, 7.0]
        .iter()
        .map(|k| C64::from_polar(1.0, k * std::f64::consts::FRAC_PI_4))
        .collect();
    assert!(distance(&got, &want) < 1e-14, "{got:?}");
}

#[test]
fn cyclic_permutations_need_the_exceptional_shift_and_converge() {
    // The standard shifts of a cyclic permutation are zero and the plain iteration stands still
    // (its QR factor is itself); the eigenvalues are the n-th roots of unity.
    for n in 3..=12 {
        let m = DMatrix::from_fn(n, n, |i, j| f64::from(u8::from(i == (j + 1) % n)));
        let got = eigenvalues(&m, bound(n)).unwrap_or_else(|| panic!("n = {n}"));
        let want: Vec<C64> = (0..n)
            .map(|k| C64::from_polar(1.0, std::f64::consts::TAU * k as f64 / n as f64))
            .collect();
        assert!(distance(&got, &want) < 1e-13, "n = {n}: {got:?}");
    }
}

#[test]
fn small_and_split_matrices() {
    let none: Vec<C64> = Vec::new();
    assert_eq!(eigenvalues(&DMatrix::zeros(0, 0), 1), Some(none));
    assert_eq!(
        eigenvalues(&DMatrix::from_element(1, 1, -3.5), 0),
        Some(vec![C64::new(-3.5, 0.0)])
    );
    // A rotation by 90° and a real 1×1 block: ±i first in Schur order, positive part first.
    let r = DMatrix::from_row_slice(3, 3, &[0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.5]);
    let got = eigenvalues(&r, bound(3)).unwrap();
    assert!(
        distance(
            &got,
            &[C64::new(0.0, 1.0), C64::new(0.0, -1.0), C64::new(0.5, 0.0)]
        ) < 1e-15
    );
    assert_eq!(spectral_radius(&r, bound(3)), Some(1.0));
    // Upper triangular: the diagonal, exactly, with no step taken.
    let t = DMatrix::from_fn(6, 6, |i, j| if j >= i { (i + 2 * j) as f64 } else { 0.0 });
    let mut got: Vec<f64> = eigenvalues(&t, 0).unwrap().iter().map(|z| z.re).collect();
    got.sort_by(f64::total_cmp);
    assert_eq!(got, vec![0.0, 3.0, 6.0, 9.0, 12.0, 15.0]);
    // The zero matrix, and a 2×2 real pair from the stable formula: 1e8 and 1e-8.
    assert_eq!(spectral_radius(&DMatrix::zeros(5, 5), 0), Some(0.0));
    let pair = DMatrix::from_row_slice(2, 2, &[1e8, 1.0, 0.0, 1e-8]);
    let got = eigenvalues(&pair, 0).unwrap();
    assert_eq!(got[0].re, 1e8);
    assert!((got[1].re - 1e-8).abs() < 1e-22);
    // Badly scaled but exactly representable: entries of 1e±150 do not overflow.
    let big = DMatrix::from_row_slice(2, 2, &[0.0, 1e150, -1e150, 0.0]);
    assert_eq!(spectral_radius(&big, 0), Some(1e150));
}

#[test]
fn what_has_no_answer_is_none() {
    let m = DMatrix::from_fn(12, 12, |r, c| ((r * 7 + c * 3) % 5) as f64 - 2.0);
    assert_eq!(eigenvalues(&m, 0), None, "steps are needed, none allowed");
    assert!(eigenvalues(&m, bound(12)).is_some());
    let mut nan = DMatrix::identity(4, 4);
    nan[(2, 1)] = f64::NAN;
    assert_eq!(eigenvalues(&nan, bound(4)), None);
    nan[(2, 1)] = f64::INFINITY;
    assert_eq!(spectral_radius(&nan, bound(4)), None);
    assert_eq!(eigenvalues(&DMatrix::zeros(2, 3), 10), None, "not square");
}

#[test]
fn agrees_with_nalgebra_s_schur_form_on_random_matrices() {
    // The oracle: nalgebra's real Schur decomposition (with its vectors, bounded), on 180
    // matrices of 1 to 42 rows: symmetric, nearly skew, badly scaled rows, general.
    let mut next = uniform(0x9e37_79b9_7f4a_7c15);
    let mut checked = 0;
    for n in [1usize, 2, 3, 4, 5, 8, 13, 21, 42] {
        for case in 0..20 {
            let mut m = DMatrix::from_fn(n, n, |_, _| next());
            match case % 4 {
                0 => m = &m + m.transpose(),
                1 => m = &m - m.transpose() + DMatrix::identity(n, n) * 0.01,
                2 => {
                    for r in 0..n {
                        m.row_mut(r).scale_mut(10f64.powi(r as i32 % 7 - 3));
                    }
                }
                _ => {}
            }
            let got = eigenvalues(&m, bound(n)).unwrap();
            let want: Vec<C64> = nalgebra::Schur::try_new(m.clone(), f64::EPSILON, 100_000)
                .unwrap()
                .complex_eigenvalues()
                .iter()
                .copied()
                .collect();
            // Both backward stable: they differ by about ε ‖m‖ times the condition number,
            // which for random matrices of these sizes stays below 1e3.
            let scale = m.norm();
            let err = distance(&got, &want);
            assert!(
                err <= 1e-12 * scale,
                "n = {n}, case {case}: {err:e} of {scale:e}"
            );
            let radius = want.iter().map(|z| z.norm()).fold(0.0, f64::max);
            let got_radius = spectral_radius(&m, bound(n)).unwrap();
            assert!((got_radius - radius).abs() <= 1e-12 * scale);
            checked += 1;
        }
    }
    assert_eq!(checked, 180);
}

proptest! {
    /// The sum of the eigenvalues is the trace, their product the determinant, and the complex
    /// ones come in conjugate pairs, next to each other.
    #[test]
    fn trace_determinant_and_conjugate_pairs(
        n in 1usize..16,
        entries in proptest::collection::vec(-1.0f64..1.0, 256),
    ) {
        let m = DMatrix::from_fn(n, n, |i, j| entries[i * 16 + j]);
        let got = eigenvalues(&m, bound(n)).unwrap();
        let sum: C64 = got.iter().sum();
        prop_assert!((sum.re - m.trace()).abs() < 1e-12 * n as f64);
        prop_assert!(sum.im.abs() < 1e-12 * n as f64);
        let product: C64 = got.iter().product();
        let det = m.determinant();
        prop_assert!((product.re - det).abs() < 1e-11 * (1.0 + det.abs()));
        let mut i = 0;
        while i < n {
            if got[i].im != 0.0 {
                prop_assert!(got[i].im > 0.0 && i + 1 < n);
                prop_assert_eq!(got[i + 1], got[i].conj());
                i += 2;
            } else {
                i += 1;
            }
        }
    }
}
