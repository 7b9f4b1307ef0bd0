//! Axis ranges and tick labels.

use std::ops::Range;

/// (min, max) of a non-empty iterator of finite values.
pub(super) fn min_max(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    })
}

/// A range around `lo..hi` that is never empty.
pub(super) fn pad_degenerate((lo, hi): (f64, f64)) -> Range<f64> {
    if hi > lo {
        lo..hi
    } else {
        let pad = (lo.abs() * 0.05).max(1.0);
        lo - pad..hi + pad
    }
}

/// The y range for `points`, clamping the amplitudes in place onto a log axis.
///
/// Log: non-positive amplitudes become the smallest positive one / 1e3; the floor is the larger of
/// max / 1e9 and the smallest positive amplitude (at most max / 10), rounded down to a decade;
/// everything below it is drawn at the floor. Linear: 0 (or the minimum) to the maximum, + 5 %.
pub(super) fn y_axis(points: &mut [(f64, f64)], log: bool) -> Range<f64> {
    let (lo, hi) = min_max(points.iter().map(|p| p.1));
    if !log {
        let lo = lo.min(0.0);
        let (lo, hi) = if hi > lo { (lo, hi) } else { (lo, lo + 1.0) };
        let pad = 0.05 * (hi - lo);
        return if lo < 0.0 {
            lo - pad..hi + pad
        } else {
            lo..hi + pad
        };
    }
    let positive = points.iter().map(|p| p.1).filter(|&a| a > 0.0);
    let (min_pos, max) = if hi > 0.0 {
        min_max(positive)
    } else {
        (1e-3, 1.0)
    };
    let floor = (max / 1e9).max(min_pos).min(max / 10.0);
    // Just below the decade, so that rounding never drops its tick label.
    let floor = 10f64.powf(floor.log10().floor()) * 0.999;
    for p in points.iter_mut() {
        let a = if p.1 > 0.0 { p.1 } else { min_pos / 1e3 };
        p.1 = a.max(floor);
    }
    floor..max * 1.6
}

// ---------------------------------------------------------------------------------------------
// Tick labels

/// A tick formatter for a linear axis over `range`: as many decimals as the tick step needs,
/// scientific notation for very large or very small magnitudes.
pub(super) fn linear_ticks(range: &Range<f64>) -> impl Fn(&f64) -> String {
    let span = (range.end - range.start).abs();
    let magnitude = range.start.abs().max(range.end.abs());
    let scientific = !(1e-3..1e6).contains(&magnitude);
    let step = span / 10.0;
    let decimals = if step > 0.0 {
        (-step.log10()).ceil().clamp(0.0, 12.0) as usize
    } else {
        0
    };
    move |v: &f64| {
        if *v == 0.0 {
            "0".to_string()
        } else if scientific {
            trim_exp(&format!("{v:.2e}"))
        } else {
            trim_zeros(&format!("{v:.decimals$}"))
        }
    }
}

/// Tick labels on a log axis: plain numbers from 0.01 to 1000, `1e-5` style otherwise.
pub(super) fn log_tick(v: &f64) -> String {
    let v = *v;
    if v <= 0.0 {
        return String::new();
    }
    let exponent = v.log10();
    if (1e-2..=1e3).contains(&v) {
        let decimals = (-exponent.floor()).max(0.0) as usize;
        trim_zeros(&format!("{v:.decimals$}"))
    } else {
        trim_exp(&format!("{v:.1e}"))
    }
}

fn trim_zeros(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}

/// "1.50e-3" -> "1.5e-3", "1.00e2" -> "1e2".
fn trim_exp(s: &str) -> String {
    match s.split_once('e') {
        Some((mantissa, exponent)) => format!("{}e{exponent}", trim_zeros(mantissa)),
        None => s.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels() {
        let f = linear_ticks(&(0.0..6000.0));
        assert_eq!(f(&2000.0), "2000");
        let f = linear_ticks(&(0.0..0.5));
        assert_eq!(f(&0.25), "0.25");
        let f = linear_ticks(&(0.0..2e-4));
        assert_eq!(f(&1e-4), "1e-4");
        assert_eq!(log_tick(&1e-5), "1e-5");
        assert_eq!(log_tick(&0.01), "0.01");
        assert_eq!(log_tick(&100.0), "100");
    }
}
