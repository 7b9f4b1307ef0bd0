//! The anti-alias low-pass: a digital Butterworth filter designed by the bilinear transform with
//! the cutoff pre-warped (the design of `scipy.signal.butter(N, fc, fs=fs, output="sos")`), run as
//! cascaded second-order sections in transposed direct form II (docs/model.md §14.4).

use nalgebra::Complex;

/// One second-order section `(b0 + b1 z⁻¹ + b2 z⁻²) / (1 + a1 z⁻¹ + a2 z⁻²)`: `[b0, b1, b2, a1,
/// a2]`.
pub type Section = [f64; 5];

/// The sections of an order-`order` Butterworth low-pass with −3 dB cutoff `cutoff` Hz at
/// `sample_rate` Hz (`0 < cutoff < sample_rate / 2`); each section has unit gain at DC. Order 0
/// has no sections.
pub fn butterworth_lowpass(order: u32, cutoff: f64, sample_rate: f64) -> Vec<Section> {
    let n = order as usize;
    let fs2 = 2.0 * sample_rate;
    let warped = fs2 * (std::f64::consts::PI * cutoff / sample_rate).tan();
    let pole = |k: usize| {
        // Analog pole k = 1..N on the circle of radius `warped`, mapped by z = (2fs + s)/(2fs − s).
        let theta = std::f64::consts::PI * (2 * k + n - 1) as f64 / (2 * n) as f64;
        let s = Complex::from_polar(warped, theta);
        (Complex::new(fs2, 0.0) + s) / (Complex::new(fs2, 0.0) - s)
    };
    let mut sections: Vec<Section> = (1..=n / 2)
        .map(|k| {
            let z = pole(k);
            let (a1, a2) = (-2.0 * z.re, z.norm_sqr());
            let g = (1.0 + a1 + a2) / 4.0;
            [g, 2.0 * g, g, a1, a2]
        })
        .collect();
    if n % 2 == 1 {
        let z = (fs2 - warped) / (fs2 + warped);
        let g = (1.0 - z) / 2.0;
        sections.push([g, g, 0.0, -z, 0.0]);
    }
    sections
}

/// The frequency response of `sections` at `f` Hz.
pub fn response(sections: &[Section], f: f64, sample_rate: f64) -> Complex<f64> {
    let zi = Complex::from_polar(1.0, -std::f64::consts::TAU * f / sample_rate);
    sections.iter().fold(Complex::new(1.0, 0.0), |h, s| {
        let num = Complex::new(s[0], 0.0) + zi * (s[1] + zi * s[2]);
        let den = Complex::new(1.0, 0.0) + zi * (s[3] + zi * s[4]);
        h * num / den
    })
}

/// Cascaded sections with their state, fed one sample at a time.
#[derive(Debug, Clone)]
pub struct SosFilter {
    sections: Vec<Section>,
    state: Vec<[f64; 2]>,
}

impl SosFilter {
    /// The filter of `sections`, at rest.
    pub fn new(sections: Vec<Section>) -> Self {
        let state = vec![[0.0; 2]; sections.len()];
        SosFilter { sections, state }
    }

    /// The output for the next input sample `x`.
    pub fn push(&mut self, mut x: f64) -> f64 {
        for (s, w) in self.sections.iter().zip(&mut self.state) {
            let y = s[0] * x + w[0];
            w[0] = s[1] * x - s[3] * y + w[1];
            w[1] = s[2] * x - s[4] * y;
            x = y;
        }
        x
    }
}
