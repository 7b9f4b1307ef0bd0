//! The eigenvalues of a real square matrix, and its spectral radius, by the Francis
//! double-shift QR iteration on its upper Hessenberg form, without Schur vectors.
//!
//! Two callers need them: the growth check of EABM6 ([`crate::integrate::eabm6`]), the spectral
//! radius of 128 step recurrences of 42 rows per run, and the modal analysis of the averaged
//! system ([`crate::modal`]), the eigenvalues of its state matrix. Neither needs the Schur form
//! itself, so only the block that is still being reduced is transformed.
//!
//! The method is the textbook one (J. G. F. Francis, "The QR transformation", *Comput. J.* 4,
//! 1961-62; G. H. Golub and C. F. Van Loan, *Matrix Computations*, 4th ed., 2013, §7.5,
//! Algorithms 7.5.1-7.5.2), written here from that description:
//!
//! 1. `m` is reduced to upper Hessenberg form `H` by orthogonal similarity (nalgebra's
//!    [`nalgebra::linalg::Hessenberg`]).
//! 2. The active block `H[lo..hi, lo..hi]` is the trailing block whose subdiagonal holds no
//!    negligible entry; `|h(k,k−1)| ≤ ε (|h(k−1,k−1)| + |h(k,k)|)` (ε the machine epsilon; the
//!    neighbouring subdiagonals when both diagonal entries are zero) is negligible and is set to
//!    zero, which splits the problem. A trailing 1×1 block is a real eigenvalue, a trailing 2×2
//!    block a real pair or a complex-conjugate pair (`eigenvalues_2x2`).
//! 3. Otherwise one implicit double-shift step is made on the active block: the shifts are the
//!    eigenvalues of its trailing 2×2 block (entering only through their sum `s` and product
//!    `t`), the first column of `(H − σ₁)(H − σ₂) = H² − sH + tI` is turned into a multiple of
//!    `e₁` by a 3×3 Householder reflector, and the bulge this makes is chased down the
//!    subdiagonal by further reflectors (a 2×2 one last). Transformations act on the active
//!    block only: the entries outside it do not change its eigenvalues.
//! 4. Every tenth step without a deflation uses Wilkinson's exceptional shift instead (the
//!    trailing block replaced by `[[w + 0.75 x, −0.4375 x], [x, w + 0.75 x]]` with
//!    `x = |h(n,n−1)| + |h(n−1,n−2)|`, `w = h(n,n)`), which breaks the cycles that the standard
//!    shifts can fall into (a cyclic permutation matrix is the classic one).
//!
//! The iteration is bounded: after `max_steps` double-shift steps without convergence the answer
//! is `None`, never a hang. The eigenvalues are backward stable: those of `m + E` with
//! `‖E‖ ≈ ε ‖m‖`, so their error is about `ε ‖m‖` times their condition number.

use nalgebra::{Complex, DMatrix};

/// Double-shift steps per eigenvalue that [`eigenvalues`] allows by default: a matrix of `n`
/// rows may take `30 n` steps in all (the QR iteration needs two to four per eigenvalue on
/// typical matrices; 30 per eigenvalue is the customary bound of the literature).
pub const STEPS_PER_EIGENVALUE: usize = 30;

/// The eigenvalues of the square matrix `m`, in the order of the diagonal of its real Schur
/// form (a complex-conjugate pair adjacent, the one with positive imaginary part first), or
/// `None` when `m` is not square, has an entry that is not finite, or the iteration has not
/// converged after `max_steps` double-shift steps ([`STEPS_PER_EIGENVALUE`] times the rows is a
/// sensible bound). Their error is about `f64::EPSILON · ‖m‖` times their condition number (see
/// the module docs).
pub fn eigenvalues(m: &DMatrix<f64>, max_steps: usize) -> Option<Vec<Complex<f64>>> {
    let n = m.nrows();
    if m.ncols() != n || !m.iter().all(|v| v.is_finite()) {
        return None;
    }
    let mut out = vec![Complex::new(0.0, 0.0); n];
    if n == 0 {
        return Some(out);
    }
    let mut h = nalgebra::linalg::Hessenberg::new(m.clone()).unpack_h();
    let (mut hi, mut steps, mut since_deflation) = (n, 0, 0);
    while hi > 0 {
        let lo = active_start(&mut h, hi);
        match hi - lo {
            1 => {
                out[lo] = Complex::new(h[(lo, lo)], 0.0);
                hi = lo;
                since_deflation = 0;
            }
            2 => {
                let block = [
                    [h[(lo, lo)], h[(lo, lo + 1)]],
                    [h[(lo + 1, lo)], h[(lo + 1, lo + 1)]],
                ];
                (out[lo], out[lo + 1]) = eigenvalues_2x2(block);
                hi = lo;
                since_deflation = 0;
            }
            _ => {
                if steps == max_steps {
                    return None;
                }
                steps += 1;
                since_deflation += 1;
                let (sum, product) = shifts(&h, hi, since_deflation % 10 == 0);
                double_shift_step(&mut h, lo, hi, sum, product);
            }
        }
    }
    Some(out)
}

/// The largest modulus of the eigenvalues of `m` ([`eigenvalues`], with the same `None`).
pub fn spectral_radius(m: &DMatrix<f64>, max_steps: usize) -> Option<f64> {
    Some(
        eigenvalues(m, max_steps)?
            .iter()
            .map(|z| z.re.hypot(z.im))
            .fold(0.0, f64::max),
    )
}

/// The first row of the active block ending before row `hi`: the largest `lo < hi` whose
/// subdiagonal entry `h(lo, lo−1)` is negligible (then set to zero), or 0.
fn active_start(h: &mut DMatrix<f64>, hi: usize) -> usize {
    let mut k = hi - 1;
    while k > 0 {
        let sub = h[(k, k - 1)].abs();
        let mut scale = h[(k - 1, k - 1)].abs() + h[(k, k)].abs();
        if scale == 0.0 {
            if k >= 2 {
                scale += h[(k - 1, k - 2)].abs();
            }
            if k + 1 < hi {
                scale += h[(k + 1, k)].abs();
            }
        }
        if sub <= f64::EPSILON * scale || sub < f64::MIN_POSITIVE {
            h[(k, k - 1)] = 0.0;
            return k;
        }
        k -= 1;
    }
    0
}

/// The sum and the product of the two shifts of a step on the block ending before row `hi`:
/// the eigenvalues of its trailing 2×2 block, or Wilkinson's exceptional shift (module docs).
fn shifts(h: &DMatrix<f64>, hi: usize, exceptional: bool) -> (f64, f64) {
    let (p, q) = (hi - 2, hi - 1);
    if exceptional {
        let x = h[(q, p)].abs() + h[(p, p - 1)].abs();
        let diagonal = h[(q, q)] + 0.75 * x;
        (2.0 * diagonal, diagonal * diagonal + 0.4375 * x * x)
    } else {
        (
            h[(p, p)] + h[(q, q)],
            h[(p, p)] * h[(q, q)] - h[(p, q)] * h[(q, p)],
        )
    }
}

/// A Householder reflector `I − β u uᵀ` of 2 or 3 rows (`u[2] = 0` for 2) that maps a vector
/// `v` to `(α, 0, 0)`.
struct Reflector {
    u: [f64; 3],
    beta: f64,
    alpha: f64,
}

impl Reflector {
    /// The reflector of `v`, or `None` when `v` is zero (nothing to annihilate).
    fn of(v: [f64; 3]) -> Option<Reflector> {
        // Scaled first, so that the squares neither overflow nor underflow.
        let scale = v[0].abs() + v[1].abs() + v[2].abs();
        if scale == 0.0 {
            return None;
        }
        let w = v.map(|x| x / scale);
        let norm = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
        // α of the sign opposite to v[0], so that u[0] = w[0] − α does not cancel.
        let alpha = -norm.copysign(w[0]);
        let u = [w[0] - alpha, w[1], w[2]];
        // uᵀu = 2 norm (norm + |w[0]|).
        let beta = 1.0 / (norm * (norm + w[0].abs()));
        Some(Reflector {
            u,
            beta,
            alpha: alpha * scale,
        })
    }

    /// `x ← (I − β u uᵀ) x` for the first `len` (2 or 3) entries of `x`.
    #[inline]
    fn reflect(&self, x: &mut [f64; 3], len: usize) {
        let dot: f64 = (0..len).map(|i| self.u[i] * x[i]).sum();
        let d = self.beta * dot;
        for (xi, ui) in x.iter_mut().zip(&self.u).take(len) {
            *xi -= d * ui;
        }
    }
}

/// One implicit double-shift step on the block `lo..hi` of the Hessenberg matrix `h`, with
/// shifts of sum `sum` and product `product`.
fn double_shift_step(h: &mut DMatrix<f64>, lo: usize, hi: usize, sum: f64, product: f64) {
    // The first column of H² − sH + tI restricted to the block: three nonzero entries.
    let (h00, h01, h10) = (h[(lo, lo)], h[(lo, lo + 1)], h[(lo + 1, lo)]);
    let (h11, h21) = (h[(lo + 1, lo + 1)], h[(lo + 2, lo + 1)]);
    let mut v = [
        h00 * h00 + h01 * h10 - sum * h00 + product,
        h10 * (h00 + h11 - sum),
        h10 * h21,
    ];
    for k in lo..hi - 1 {
        // Rows k..k+len: three while the bulge is inside the block, two at its end.
        let len = if k + 2 < hi { 3 } else { 2 };
        if len == 2 {
            v[2] = 0.0;
        }
        if let Some(r) = Reflector::of(v) {
            // Column k−1 holds the bulge, which the reflector maps to (α, 0, 0): set exactly.
            if k > lo {
                h[(k, k - 1)] = r.alpha;
                for i in 1..len {
                    h[(k + i, k - 1)] = 0.0;
                }
            }
            // From the left on the rows k..k+len, the block's columns from k on.
            for j in k..hi {
                let mut x = [0.0; 3];
                for i in 0..len {
                    x[i] = h[(k + i, j)];
                }
                r.reflect(&mut x, len);
                for i in 0..len {
                    h[(k + i, j)] = x[i];
                }
            }
            // From the right on the columns k..k+len, the block's rows down to the bulge's
            // next entry.
            for row in lo..(k + len + 1).min(hi) {
                let mut x = [0.0; 3];
                for i in 0..len {
                    x[i] = h[(row, k + i)];
                }
                r.reflect(&mut x, len);
                for i in 0..len {
                    h[(row, k + i)] = x[i];
                }
            }
        }
        if k + 2 < hi {
            v = [
                h[(k + 1, k)],
                h[(k + 2, k)],
                if k + 3 < hi { h[(k + 3, k)] } else { 0.0 },
            ];
        }
    }
}

/// The eigenvalues of the 2×2 matrix `[[a, b], [c, d]]` (rows): a real pair, the larger-modulus
/// root from the stable form and the other from the product, or a complex-conjugate pair with
/// the positive imaginary part first.
fn eigenvalues_2x2([[a, b], [c, d]]: [[f64; 2]; 2]) -> (Complex<f64>, Complex<f64>) {
    // Scaled, so that the squares neither overflow nor underflow.
    let scale = a.abs().max(b.abs()).max(c.abs()).max(d.abs());
    if scale == 0.0 {
        return (Complex::new(0.0, 0.0), Complex::new(0.0, 0.0));
    }
    let (a, b, c, d) = (a / scale, b / scale, c / scale, d / scale);
    let half_difference = 0.5 * (a - d);
    let discriminant = half_difference * half_difference + b * c;
    if discriminant >= 0.0 {
        // λ = d + p ± √(p² + bc), p = (a − d)/2: the root away from d first, then the other
        // from (p + r)(p − r) = −bc.
        let z = half_difference + discriminant.sqrt().copysign(half_difference);
        let first = d + z;
        let second = if z == 0.0 { d } else { d - b * c / z };
        (
            Complex::new(first * scale, 0.0),
            Complex::new(second * scale, 0.0),
        )
    } else {
        let (re, im) = (0.5 * (a + d), (-discriminant).sqrt());
        (
            Complex::new(re * scale, im * scale),
            Complex::new(re * scale, -im * scale),
        )
    }
}
