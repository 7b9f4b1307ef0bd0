//! FFT plumbing over `realfft` (private): a reusable real forward transform, and a complex
//! transform assembled from two real ones (realfft does not expose rustfft's complex planner, and
//! the crate depends on realfft only).

use std::sync::Arc;

use realfft::num_complex::Complex64;
use realfft::{RealFftPlanner, RealToComplex};

/// A planned forward real FFT of one length, with its buffers, for repeated use.
pub(crate) struct RealForward {
    plan: Arc<dyn RealToComplex<f64>>,
    input: Vec<f64>,
    output: Vec<Complex64>,
    scratch: Vec<Complex64>,
}

impl RealForward {
    /// Plan a forward transform of `n >= 1` real samples.
    pub(crate) fn new(n: usize) -> Self {
        let mut forward = Self::without_input(n);
        forward.input = forward.plan.make_input_vec();
        forward
    }

    /// Plan a forward transform of `n >= 1` real samples that is run only on buffers of the
    /// caller's ([`RealForward::run_on`]).
    fn without_input(n: usize) -> Self {
        let plan = RealFftPlanner::<f64>::new().plan_fft_forward(n);
        let output = plan.make_output_vec();
        let scratch = plan.make_scratch_vec();
        RealForward {
            plan,
            input: Vec::new(),
            output,
            scratch,
        }
    }

    /// The input buffer (length `n`) to fill before [`RealForward::run`].
    pub(crate) fn input(&mut self) -> &mut [f64] {
        &mut self.input
    }

    /// Transform the input buffer (destroying it): `X[k] = Σ x[j] e^{-2πi jk/n}`,
    /// `k = 0 ..= n/2`.
    pub(crate) fn run(&mut self) -> &[Complex64] {
        self.plan
            .process_with_scratch(&mut self.input, &mut self.output, &mut self.scratch)
            .expect("buffers made by the plan have its lengths");
        &self.output
    }

    /// Transform `input` (length `n`, destroyed) as [`RealForward::run`] does its own buffer.
    pub(crate) fn run_on(&mut self, input: &mut [f64]) -> &[Complex64] {
        self.plan
            .process_with_scratch(input, &mut self.output, &mut self.scratch)
            .expect("an input of the plan's length, and buffers made by the plan");
        &self.output
    }
}

/// Transforms at least this long are planned on a second thread while the caller prepares
/// their input ([`planned_alongside`]): below it, planning takes less than starting a thread.
const PLAN_ALONGSIDE_MIN: usize = 1 << 16;

/// A plan of a forward transform of `n >= 1` real samples, for [`RealForward::run_on`], and
/// the result of `prepare`, run meanwhile on this thread. A long transform's plan (its
/// twiddle factors: `n` sines and cosines for a record of a million samples) is made on a
/// second thread when the machine has two cores or more; the plan and the result are the
/// same either way.
pub(crate) fn planned_alongside<T: Send>(
    n: usize,
    prepare: impl FnOnce() -> T,
) -> (RealForward, T) {
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    if n < PLAN_ALONGSIDE_MIN || cores < 2 {
        let forward = RealForward::without_input(n);
        return (forward, prepare());
    }
    std::thread::scope(|scope| {
        let planner = scope.spawn(|| RealForward::without_input(n));
        let prepared = prepare();
        let forward = match planner.join() {
            Ok(forward) => forward,
            Err(panic) => std::panic::resume_unwind(panic),
        };
        (forward, prepared)
    })
}

/// `f(k, &items[k])` for every `k`, on two threads when there are many items and two cores
/// (a long spectrum's magnitudes: a `hypot` each); the same values either way.
pub(crate) fn map_indexed<T: Sync>(items: &[T], f: impl Fn(usize, &T) -> f64 + Sync) -> Vec<f64> {
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let mut out = vec![0.0; items.len()];
    let fill = |start: usize, items: &[T], out: &mut [f64]| {
        for (k, (slot, item)) in out.iter_mut().zip(items).enumerate() {
            *slot = f(start + k, item);
        }
    };
    if items.len() < PLAN_ALONGSIDE_MIN || cores < 2 {
        fill(0, items, &mut out);
        return out;
    }
    let half = items.len() / 2;
    let (first, second) = out.split_at_mut(half);
    std::thread::scope(|scope| {
        let helper = scope.spawn(|| fill(half, &items[half..], second));
        fill(0, &items[..half], first);
        if let Err(panic) = helper.join() {
            std::panic::resume_unwind(panic);
        }
    });
    out
}

/// The full DFT of a real sequence from its one-sided half (Hermitian symmetry).
fn full_from_half(half: &[Complex64], n: usize) -> impl Iterator<Item = Complex64> + '_ {
    (0..n).map(move |k| {
        if k < half.len() {
            half[k]
        } else {
            half[n - k].conj()
        }
    })
}

/// In-place complex DFT of `z` (`Z[k] = Σ z[j] e^{∓2πi jk/n}`, `-` forward, `+` inverse; the
/// inverse is not divided by `n`), as `FFT(Re z) + i FFT(Im z)` with two real transforms.
pub(crate) fn complex_fft(z: &mut [Complex64], forward: &mut RealForward, inverse: bool) {
    let n = z.len();
    if inverse {
        z.iter_mut().for_each(|v| *v = v.conj());
    }
    for (slot, v) in forward.input().iter_mut().zip(z.iter()) {
        *slot = v.re;
    }
    let re: Vec<Complex64> = full_from_half(forward.run(), n).collect();
    for (slot, v) in forward.input().iter_mut().zip(z.iter()) {
        *slot = v.im;
    }
    let im = forward.run();
    for ((out, r), i) in z.iter_mut().zip(re).zip(full_from_half(im, n)) {
        *out = r + Complex64::new(-i.im, i.re);
    }
    if inverse {
        z.iter_mut().for_each(|v| *v = v.conj());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn complex_fft_equals_direct_dft_both_ways() {
        for n in [1usize, 2, 5, 16, 30] {
            let z: Vec<Complex64> = (0..n)
                .map(|k| Complex64::new((k as f64 * 0.7).sin(), (k as f64 * 1.3 + 0.2).cos()))
                .collect();
            let mut plan = RealForward::new(n);
            for inverse in [false, true] {
                let mut y = z.clone();
                complex_fft(&mut y, &mut plan, inverse);
                let sign = if inverse { 1.0 } else { -1.0 };
                for (k, yk) in y.iter().enumerate() {
                    let direct: Complex64 = z
                        .iter()
                        .enumerate()
                        .map(|(j, zj)| {
                            zj * Complex64::from_polar(
                                1.0,
                                sign * 2.0 * PI * ((j * k) % n) as f64 / n as f64,
                            )
                        })
                        .sum();
                    assert!(
                        (yk - direct).norm() < 1e-12,
                        "n={n} k={k} inverse={inverse}"
                    );
                }
            }
        }
    }
}
