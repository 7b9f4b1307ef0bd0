//! The angular window of a local defect (docs/model.md §13.1): how much of its effect acts when
//! it is `Δ` away (rad) from the place that feels it, `w(Δ) = exp(κ (cos Δ − 1))` (a von Mises
//! window: 1 at `Δ = 0`, ½ at the half-width `Δ½`, `κ = ln 2 / (1 − cos Δ½)`, periodic and smooth,
//! so its Fourier series converges faster than any power and truncates to a finite band of lines).

use std::f64::consts::{LN_2, TAU};

use realfft::RealFftPlanner;

/// Relative size of the last Fourier coefficient kept, against the mean.
const TRUNCATION: f64 = 1e-13;

/// Most orders a window may need: a half-width below about 2.2 mrad needs more
/// ([`Window::narrowest_half_width`] is the exact bound).
pub const MAX_ORDERS: usize = 4096;

/// A von Mises window of half-width (at half height) `half_width` rad.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    /// Concentration κ.
    pub kappa: f64,
}

impl Window {
    /// The window whose height is ½ at `±half_width` (rad, in `(0, π)`).
    pub fn of_half_width(half_width: f64) -> Self {
        Window {
            kappa: LN_2 / (1.0 - half_width.cos()),
        }
    }

    /// Its value at `cos Δ`.
    #[inline(always)]
    pub fn at_cos(&self, cos_delta: f64) -> f64 {
        (self.kappa * (cos_delta - 1.0)).exp()
    }

    /// Orders of its Fourier series up to where a coefficient falls below 1e-13 of the mean
    /// (from the Gaussian bound `c_n / c_0 ≤ exp(−n² / (2κ))`, plus margin); `usize::MAX` when
    /// that is beyond any count (κ infinite or NaN: a half-width so narrow, or 0, that
    /// `1 − cos Δ½` rounds to 0).
    pub fn orders(&self) -> usize {
        let n = (2.0 * self.kappa * (1.0 / TRUNCATION).ln()).sqrt().ceil();
        // (`n < 2^32` also keeps `n` finite and not NaN; beyond, the cast would saturate and
        // the `+ 2` wrap)
        if n < u32::MAX as f64 {
            n as usize + 2
        } else {
            usize::MAX
        }
    }

    /// The narrowest half-width (rad) whose window needs at most [`MAX_ORDERS`] orders: about
    /// 2.2 mrad (the orders grow as `√(2κ ln 1e13) ≈ 9.1/Δ½`). Found by bisection on
    /// [`Window::orders`] itself, so that a half-width is representable exactly when it is at
    /// least this.
    pub fn narrowest_half_width() -> f64 {
        let fits = |h: f64| Window::of_half_width(h).orders() <= MAX_ORDERS;
        let (mut refused, mut fitting) = (1e-6, 1.0);
        for _ in 0..200 {
            let mid = 0.5 * (refused + fitting);
            if mid <= refused || mid >= fitting {
                break;
            }
            if fits(mid) {
                fitting = mid;
            } else {
                refused = mid;
            }
        }
        fitting
    }

    /// Its Fourier cosine coefficients `c_0, c_1, …, c_N` (`w(Δ) = c_0 + Σ c_n cos nΔ`), by the
    /// trapezoidal rule (an FFT) on `8 (N + 1)` points rounded to a power of two (exact to rounding for a
    /// smooth periodic function whose coefficients beyond N are below 1e-13), then trimmed to
    /// those above 1e-13 of `c_0`. `None` if more than [`MAX_ORDERS`] would be needed.
    pub fn coefficients(&self) -> Option<Vec<f64>> {
        let orders = self.orders();
        if orders > MAX_ORDERS {
            return None;
        }
        let points = (8 * (orders + 1)).next_power_of_two();
        let mut samples: Vec<f64> = (0..points)
            .map(|j| self.at_cos((TAU * j as f64 / points as f64).cos()))
            .collect();
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(points);
        let mut spectrum = fft.make_output_vec();
        fft.process(&mut samples, &mut spectrum)
            .expect("the buffers are the plan's own");
        let mut c: Vec<f64> = spectrum[..=orders]
            .iter()
            .enumerate()
            .map(|(n, x)| if n == 0 { 1.0 } else { 2.0 } * x.re / points as f64)
            .collect();
        let floor = TRUNCATION * c[0];
        while c.len() > 1 && c.last().is_some_and(|x| x.abs() < floor) {
            c.pop();
        }
        Some(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_height_at_the_half_width_and_series_resynthesises() {
        for half_width in [0.3, 0.05, 0.01] {
            let w = Window::of_half_width(half_width);
            assert!((w.at_cos(half_width.cos()) - 0.5).abs() < 1e-14);
            assert_eq!(w.at_cos(1.0), 1.0);
            let c = w.coefficients().unwrap();
            for k in 0..97 {
                let d = -3.0 + 6.0 * k as f64 / 96.0;
                let series: f64 = c[0]
                    + c.iter()
                        .enumerate()
                        .skip(1)
                        .map(|(n, a)| a * (n as f64 * d).cos())
                        .sum::<f64>();
                assert!(
                    (series - w.at_cos(d.cos())).abs() < 1e-12,
                    "half-width {half_width}, delta {d}: {series} vs {}",
                    w.at_cos(d.cos())
                );
            }
        }
    }

    #[test]
    fn coefficients_are_the_modified_bessel_ratios() {
        // w = exp(κ(cos Δ − 1)) = e^−κ (I0(κ) + 2 Σ In(κ) cos nΔ); I0(1) = 1.2660658777520082,
        // I1(1) = 0.5651591039924851, I2(1) = 0.1357476697670383 (Abramowitz & Stegun 9.8).
        let c = Window { kappa: 1.0 }.coefficients().unwrap();
        let e = (-1.0f64).exp();
        assert!((c[0] - e * 1.2660658777520082).abs() < 1e-15);
        assert!((c[1] - 2.0 * e * 0.5651591039924851).abs() < 1e-15);
        assert!((c[2] - 2.0 * e * 0.1357476697670383).abs() < 1e-15);
    }

    #[test]
    fn too_narrow_a_window_is_refused() {
        assert!(Window::of_half_width(1e-5).coefficients().is_none());
    }

    #[test]
    fn a_window_too_narrow_for_its_cosine_is_refused_not_wrapped() {
        // 1 − cos h rounds to 0 below about 1e-8 rad: κ = inf, whose order count once saturated
        // to usize::MAX and wrapped to 1 with the + 2, passing the check.
        for h in [0.0, 1e-300, 1e-12, 1e-9, 1e-8, f64::NAN] {
            let w = Window::of_half_width(h);
            assert_eq!(w.orders(), usize::MAX, "half-width {h}");
            assert!(w.coefficients().is_none(), "half-width {h}");
        }
    }

    #[test]
    fn the_narrowest_half_width_is_the_orders_bound() {
        let h = Window::narrowest_half_width();
        assert!(h > 2.0e-3 && h < 2.5e-3, "{h}");
        assert!(Window::of_half_width(h).orders() <= MAX_ORDERS);
        assert!(Window::of_half_width(h).coefficients().is_some());
        assert!(Window::of_half_width(h * (1.0 - 1e-12)).orders() > MAX_ORDERS);
    }
}
