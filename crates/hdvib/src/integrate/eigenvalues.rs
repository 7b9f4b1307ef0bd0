//! The eigenvalues of a real square matrix, from its real Schur form without the Schur vectors,
//! and its spectral radius.
//!
//! The growth check of EABM6 ([`super::eabm6`]) needs only the largest eigenvalue modulus of
//! 128 matrices of 42 rows, the modal analysis of the averaged system its eigenvalues.
//! `nalgebra::Schur::try_new` accumulates the orthogonal factor `Q` as well, which is most of
//! its work; nalgebra's own `complex_eigenvalues` of a matrix skips it, but iterates without a
//! bound (a matrix on which the QR iteration does not converge would hang it). This is nalgebra 0.33's implicit double-shift QR (`src/linalg/schur.rs`,
//! Apache-2.0, © Sébastien Crozet and the nalgebra contributors) for `f64`, without `Q`, with
//! an iteration bound: the same operations on the quasi-triangular factor, so the same
//! eigenvalues to the bit as `Schur::try_new(..).complex_eigenvalues()`.

use nalgebra::linalg::givens::GivensRotation;
use nalgebra::linalg::householder::reflection_axis_mut;
use nalgebra::linalg::Hessenberg;
use nalgebra::{
    Complex, DMatrix, DVector, Dyn, Matrix2, Reflection, Unit, Vector2, Vector3, U2, U3,
};

/// The eigenvalues of `m` (square), or `None` when the QR iteration has not converged after
/// `max_iterations` sweeps. `eps` is the relative size below which a subdiagonal entry counts
/// as zero (nalgebra's `Schur::try_new` argument; `f64::EPSILON` is what nalgebra's own
/// `complex_eigenvalues` uses). Real ones and complex pairs in the order of the Schur form's
/// diagonal, as nalgebra gives them.
pub(crate) fn eigenvalues(
    m: DMatrix<f64>,
    eps: f64,
    max_iterations: usize,
) -> Option<Vec<Complex<f64>>> {
    Some(complex_eigenvalues(&quasi_triangular(
        m,
        eps,
        max_iterations,
    )?))
}

/// The largest modulus of the eigenvalues of `m` ([`eigenvalues`]).
pub(crate) fn spectral_radius(m: DMatrix<f64>, eps: f64, max_iterations: usize) -> Option<f64> {
    Some(
        eigenvalues(m, eps, max_iterations)?
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max),
    )
}

/// The real Schur form `T` of `m` (`m = Q T Qᵀ`, `Q` not formed): upper quasi-triangular, its
/// 2×2 diagonal blocks those of complex pairs.
fn quasi_triangular(mut m: DMatrix<f64>, eps: f64, max_iterations: usize) -> Option<DMatrix<f64>> {
    let dim = m.nrows();
    if dim <= 1 {
        return Some(m);
    }
    if dim == 2 {
        if let Some(rot) = basis_2x2(&m.fixed_view::<2, 2>(0, 0).into_owned()) {
            let mut block = m.fixed_view_mut::<2, 2>(0, 0);
            rot.inverse().rotate(&mut block);
            rot.rotate_rows(&mut block);
            m[(1, 0)] = 0.0;
        }
        return Some(m);
    }
    let amax = m.camax();
    m.unscale_mut(amax);
    let mut t = Hessenberg::new(m).unpack_h();
    let mut work = DVector::<f64>::zeros(dim);
    let mut iterations = 0;
    let (mut start, mut end) = delimit_subproblem(&mut t, eps, dim - 1);
    while end != start {
        let subdim = end - start + 1;
        if subdim > 2 {
            let m = end - 1;
            let n = end;
            let (h11, h12, h21, h22, h32) = (
                t[(start, start)],
                t[(start, start + 1)],
                t[(start + 1, start)],
                t[(start + 1, start + 1)],
                t[(start + 2, start + 1)],
            );
            let (hnn, hmm, hnm, hmn) = (t[(n, n)], t[(m, m)], t[(n, m)], t[(m, n)]);
            let tra = hnn + hmm;
            let det = hnn * hmm - hnm * hmn;
            let mut axis = Vector3::new(
                h11 * h11 + h12 * h21 - tra * h11 + det,
                h21 * (h11 + h22 - tra),
                h21 * h32,
            );
            for k in start..n - 1 {
                let (norm, not_zero) = reflection_axis_mut(&mut axis);
                if not_zero {
                    if k > start {
                        t[(k, k - 1)] = norm;
                        t[(k + 1, k - 1)] = 0.0;
                        t[(k + 2, k - 1)] = 0.0;
                    }
                    let refl = Reflection::new(Unit::new_unchecked(axis), 0.0);
                    let krows = (k + 4).min(end + 1);
                    let mut work = work.rows_mut(0, krows);
                    refl.reflect(&mut t.generic_view_mut((k, k), (U3, Dyn(dim - k))));
                    refl.reflect_rows(&mut t.generic_view_mut((0, k), (Dyn(krows), U3)), &mut work);
                }
                axis.x = t[(k + 1, k)];
                axis.y = t[(k + 2, k)];
                if k < n - 2 {
                    axis.z = t[(k + 3, k)];
                }
            }
            let mut axis = Vector2::new(axis.x, axis.y);
            let (norm, not_zero) = reflection_axis_mut(&mut axis);
            if not_zero {
                let refl = Reflection::new(Unit::new_unchecked(axis), 0.0);
                t[(m, m - 1)] = norm;
                t[(n, m - 1)] = 0.0;
                let mut work = work.rows_mut(0, end + 1);
                refl.reflect(&mut t.generic_view_mut((m, m), (U2, Dyn(dim - m))));
                refl.reflect_rows(
                    &mut t.generic_view_mut((0, m), (Dyn(end + 1), U2)),
                    &mut work,
                );
            }
        } else {
            // Decouple the 2×2 block if it has real eigenvalues.
            if let Some(rot) = basis_2x2(&t.fixed_view::<2, 2>(start, start).into_owned()) {
                rot.inverse()
                    .rotate(&mut t.generic_view_mut((start, start), (U2, Dyn(dim - start))));
                rot.rotate_rows(&mut t.generic_view_mut((0, start), (Dyn(end + 1), U2)));
                t[(end, start)] = 0.0;
            }
            if end > 2 {
                end -= 2;
            } else {
                break;
            }
        }
        (start, end) = delimit_subproblem(&mut t, eps, end);
        iterations += 1;
        if iterations == max_iterations {
            return None;
        }
    }
    t.scale_mut(amax);
    Some(t)
}

/// The active block `(start, end)` of the QR iteration below row `end`, after zeroing the
/// negligible subdiagonal entries at its ends.
fn delimit_subproblem(t: &mut DMatrix<f64>, eps: f64, end: usize) -> (usize, usize) {
    let mut n = end;
    while n > 0 {
        let m = n - 1;
        if t[(n, m)].abs() <= eps * (t[(n, n)].abs() + t[(m, m)].abs()) {
            t[(n, m)] = 0.0;
        } else {
            break;
        }
        n -= 1;
    }
    if n == 0 {
        return (0, 0);
    }
    let mut new_start = n - 1;
    while new_start > 0 {
        let m = new_start - 1;
        let off_diagonal = t[(new_start, m)];
        if off_diagonal == 0.0
            || off_diagonal.abs() <= eps * (t[(new_start, new_start)].abs() + t[(m, m)].abs())
        {
            t[(new_start, m)] = 0.0;
            break;
        }
        new_start -= 1;
    }
    (new_start, n)
}

/// The eigenvalues of a 2×2 block, when real.
fn eigenvalues_2x2(m: &Matrix2<f64>) -> Option<(f64, f64)> {
    let (h00, h10, h01, h11) = (m[(0, 0)], m[(1, 0)], m[(0, 1)], m[(1, 1)]);
    let val = (h00 - h11) * 0.5;
    let discriminant = h10 * h01 + val * val;
    (discriminant >= 0.0).then(|| {
        let root = discriminant.sqrt();
        let half_trace = (h00 + h11) * 0.5;
        (half_trace + root, half_trace - root)
    })
}

/// The rotation that upper-triangulates a 2×2 block with real eigenvalues (`None` when they are
/// complex or the block is triangular already).
fn basis_2x2(m: &Matrix2<f64>) -> Option<GivensRotation<f64>> {
    let h10 = m[(1, 0)];
    if h10 == 0.0 {
        return None;
    }
    let (e1, e2) = eigenvalues_2x2(m)?;
    let (x1, x2) = (e1 - m[(1, 1)], e2 - m[(1, 1)]);
    // The one with the larger x component, for a stable normalisation.
    Some(GivensRotation::new(if x1.abs() > x2.abs() { x1 } else { x2 }, h10).0)
}

/// The eigenvalues of the quasi-triangular `t`: its 1×1 blocks, and the complex pairs of its
/// 2×2 ones.
fn complex_eigenvalues(t: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let dim = t.nrows();
    let mut out = Vec::with_capacity(dim);
    let mut m = 0;
    while m + 1 < dim {
        let n = m + 1;
        if t[(n, m)] == 0.0 {
            out.push(Complex::new(t[(m, m)], 0.0));
            m += 1;
        } else {
            let (hmm, hnm, hmn, hnn) = (t[(m, m)], t[(n, m)], t[(m, n)], t[(n, n)]);
            let val = (hmm - hnn) * 0.5;
            let discriminant = hnm * hmn + val * val;
            // Blocks with real eigenvalues were decoupled: the discriminant is negative.
            let root = Complex::new(0.0, (-discriminant).sqrt());
            let half_trace = Complex::new((hnn + hmm) * 0.5, 0.0);
            out.push(half_trace + root);
            out.push(half_trace - root);
            m += 2;
        }
    }
    if m + 1 == dim {
        out.push(Complex::new(t[(m, m)], 0.0));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// nalgebra's Schur form with its vectors, the oracle.
    fn with_vectors(m: &DMatrix<f64>) -> Option<f64> {
        let schur = nalgebra::Schur::try_new(m.clone(), f64::EPSILON, 100_000)?;
        Some(
            schur
                .complex_eigenvalues()
                .iter()
                .map(|z| z.norm())
                .fold(0.0, f64::max),
        )
    }

    #[test]
    fn equals_nalgebras_schur_to_the_bit() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut checked = 0;
        for n in [1usize, 2, 3, 4, 5, 8, 13, 21, 42] {
            for case in 0..20 {
                let mut m = DMatrix::from_fn(n, n, |_, _| next());
                match case % 4 {
                    // Symmetric (real eigenvalues), a rotation-like block (complex pairs),
                    // widely scaled rows, and a general matrix.
                    0 => m = &m + m.transpose(),
                    1 => m = &m - m.transpose() + DMatrix::identity(n, n) * 0.01,
                    2 => {
                        for r in 0..n {
                            m.row_mut(r).scale_mut(10f64.powi(r as i32 % 7 - 3));
                        }
                    }
                    _ => {}
                }
                let got = spectral_radius(m.clone(), f64::EPSILON, 100_000);
                let want = with_vectors(&m);
                assert_eq!(
                    got.map(f64::to_bits),
                    want.map(f64::to_bits),
                    "n = {n}, case {case}"
                );
                checked += 1;
            }
        }
        assert_eq!(checked, 180);
        // A rotation by 90°: the pair ±i, modulus 1.
        let r = DMatrix::from_row_slice(3, 3, &[0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.5]);
        assert!((spectral_radius(r, f64::EPSILON, 1000).unwrap() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn an_unconverged_iteration_is_none() {
        let m = DMatrix::from_fn(12, 12, |r, c| ((r * 7 + c * 3) % 5) as f64 - 2.0);
        assert_eq!(spectral_radius(m, f64::EPSILON, 1), None);
    }
}
