//! Detrending: what is removed from a record (or a Welch segment) before it is windowed.

/// What to subtract from a record before windowing it.
///
/// The default is [`Detrend::Mean`], like `scipy.signal.welch`'s `detrend='constant'`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Detrend {
    /// Nothing: the record as it is (scipy `detrend=False`).
    None,
    /// The mean (scipy `'constant'`). The default.
    #[default]
    Mean,
    /// The least-squares straight line through the samples against their index (scipy
    /// `'linear'`). A single sample is treated as [`Detrend::Mean`].
    Linear,
}

impl Detrend {
    /// Return `x` with the trend removed (same length, same units).
    pub fn apply(&self, x: &[f64]) -> Vec<f64> {
        let mut y = x.to_vec();
        self.apply_in_place(&mut y);
        y
    }

    /// Remove the trend from `x` in place.
    pub fn apply_in_place(&self, x: &mut [f64]) {
        let n = x.len();
        if n == 0 || *self == Detrend::None {
            return;
        }
        let mean = x.iter().sum::<f64>() / n as f64;
        if *self == Detrend::Mean || n == 1 {
            x.iter_mut().for_each(|v| *v -= mean);
            return;
        }
        // Centred abscissa t = k - (n - 1) / 2, so the slope and the mean decouple.
        let centre = (n as f64 - 1.0) / 2.0;
        let (mut stt, mut sty) = (0.0, 0.0);
        for (k, v) in x.iter().enumerate() {
            let t = k as f64 - centre;
            stt += t * t;
            sty += t * (v - mean);
        }
        let slope = sty / stt;
        for (k, v) in x.iter_mut().enumerate() {
            *v -= mean + slope * (k as f64 - centre);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_removes_a_line_exactly_and_keeps_a_sine_orthogonal_part() {
        let x: Vec<f64> = (0..100).map(|k| 3.0 - 0.25 * k as f64).collect();
        assert!(Detrend::Linear.apply(&x).iter().all(|v| v.abs() < 1e-12));
        let y = Detrend::Mean.apply(&[1.0, 2.0, 6.0]);
        assert_eq!(y, vec![-2.0, -1.0, 3.0]);
        assert_eq!(Detrend::None.apply(&[1.0, 2.0]), vec![1.0, 2.0]);
        assert_eq!(Detrend::Linear.apply(&[5.0]), vec![0.0]);
        // Residual of a linear fit is orthogonal to 1 and to k.
        let z: Vec<f64> = (0..50).map(|k| ((k * k) % 7) as f64).collect();
        let r = Detrend::Linear.apply(&z);
        assert!(r.iter().sum::<f64>().abs() < 1e-10);
        let dot: f64 = r.iter().enumerate().map(|(k, v)| k as f64 * v).sum();
        assert!(dot.abs() < 1e-9);
    }
}
