//! The housing mode `m ẍ + c ẋ + k x = F(t)` driven by the support forces, discretised exactly
//! for a force linear between samples (docs/model.md §14.2).

use nalgebra::Complex;

/// A single-degree-of-freedom housing mode: natural frequency, damping ratio, modal mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HousingMode {
    /// Natural frequency fh, Hz.
    pub frequency: f64,
    /// Damping ratio ζ, in (0, 1).
    pub damping_ratio: f64,
    /// Modal mass mh, kg.
    pub modal_mass: f64,
}

impl HousingMode {
    fn omega(&self) -> f64 {
        std::f64::consts::TAU * self.frequency
    }

    /// Stiffness `kh = mh ωh²`, N/m.
    pub fn stiffness(&self) -> f64 {
        self.modal_mass * self.omega() * self.omega()
    }

    /// Damping `ch = 2 ζ mh ωh`, N·s/m.
    pub fn damping(&self) -> f64 {
        2.0 * self.damping_ratio * self.modal_mass * self.omega()
    }

    /// The accelerance `ẍ/F` at `f` Hz, (m/s²)/N: `−ω² / (kh − mh ω² + j ch ω)`.
    pub fn accelerance(&self, f: f64) -> Complex<f64> {
        let w = std::f64::consts::TAU * f;
        let den = Complex::new(
            self.stiffness() - self.modal_mass * w * w,
            self.damping() * w,
        );
        Complex::new(-w * w, 0.0) / den
    }

    /// The exact discretisation at `sample_rate` Hz, starting at rest.
    pub fn discretise(&self, sample_rate: f64) -> HousingFilter {
        let (w, z, m) = (self.omega(), self.damping_ratio, self.modal_mass);
        let h = 1.0 / sample_rate;
        let wd = w * (1.0 - z * z).sqrt();
        let decay = (-z * w * h).exp();
        let (c, s) = ((wd * h).cos(), (wd * h).sin());
        let phi = [
            [decay * (c + z * w / wd * s), decay * s / wd],
            [-decay * w * w * s / wd, decay * (c - z * w / wd * s)],
        ];
        let (g0, g1) = if w * h <= 1.0 {
            hold_series(w, z, m, h)
        } else {
            // A^-1 u = ((−2ζω u0 − u1)/ω², u0); Γ0 = A^-1 (Φ − I) b, Γ1 = A^-1 (Γ0/h − b).
            let inv_a = |u: [f64; 2]| [(-2.0 * z * w * u[0] - u[1]) / (w * w), u[0]];
            let g0 = inv_a([phi[0][1] / m, (phi[1][1] - 1.0) / m]);
            let g1 = inv_a([g0[0] / h, g0[1] / h - 1.0 / m]);
            (g0, g1)
        };
        HousingFilter {
            phi,
            g0,
            g1,
            stiffness: self.stiffness(),
            damping: self.damping(),
            inv_mass: 1.0 / m,
            state: [0.0; 2],
            last_force: None,
        }
    }
}

/// `Γ0 = Σ Aⁿ hⁿ⁺¹/(n+1)! b` and `Γ1 = Σ Aⁿ hⁿ⁺¹/(n+2)! b` for `ω h <= 1`, where the closed
/// forms lose digits to cancellation; the terms fall at least as `(2 ω h)ⁿ/n!`.
fn hold_series(w: f64, z: f64, m: f64, h: f64) -> ([f64; 2], [f64; 2]) {
    // u = Aⁿ b hⁿ, starting at b.
    let mut u = [0.0, 1.0 / m];
    let (mut g0, mut g1) = ([0.0; 2], [0.0; 2]);
    let (mut f1, mut f2) = (1.0, 2.0); // (n+1)!, (n+2)!
    for n in 0..60 {
        for i in 0..2 {
            g0[i] += h * u[i] / f1;
            g1[i] += h * u[i] / f2;
        }
        u = [u[1] * h, (-w * w * u[0] - 2.0 * z * w * u[1]) * h];
        f1 *= (n + 2) as f64;
        f2 *= (n + 3) as f64;
        if (u[0].abs() * w + u[1].abs()) / f1 < 1e-18 / m {
            break;
        }
    }
    (g0, g1)
}

/// The discretised housing mode: fed the support force sample by sample, it gives the housing's
/// acceleration at each sample, exact for a force linear between samples.
#[derive(Debug, Clone)]
pub struct HousingFilter {
    phi: [[f64; 2]; 2],
    g0: [f64; 2],
    g1: [f64; 2],
    stiffness: f64,
    damping: f64,
    inv_mass: f64,
    /// `[x, ẋ]` at the last sample.
    state: [f64; 2],
    last_force: Option<f64>,
}

impl HousingFilter {
    /// The acceleration at the sample whose force is `force` (N), the next after the last one.
    pub fn push(&mut self, force: f64) -> f64 {
        if let Some(f0) = self.last_force {
            let [x, v] = self.state;
            let df = force - f0;
            self.state = [
                self.phi[0][0] * x + self.phi[0][1] * v + self.g0[0] * f0 + self.g1[0] * df,
                self.phi[1][0] * x + self.phi[1][1] * v + self.g0[1] * f0 + self.g1[1] * df,
            ];
        }
        self.last_force = Some(force);
        let [x, v] = self.state;
        (force - self.damping * v - self.stiffness * x) * self.inv_mass
    }

    /// The filter's frequency response at `f` Hz for the sample rate `sample_rate` it was
    /// discretised at: the steady acceleration per unit force, (m/s²)/N, of the sampled force
    /// `e^{iωnh}`. With the state `s_n = S e^{iωnh}`, the update
    /// `s_{n+1} = Φ s_n + Γ0 F_n + Γ1 (F_{n+1} − F_n)` gives `(zI − Φ) S = Γ0 − Γ1 + Γ1 z`
    /// (`z = e^{iωh}`), and the output `(F − c ẋ − k x)/m` gives `H = (1 − c S_v − k S_x)/m`:
    /// what the filter settles to when driven by a periodic force, line by line.
    pub fn response(&self, f: f64, sample_rate: f64) -> Complex<f64> {
        let z = Complex::from_polar(1.0, std::f64::consts::TAU * f / sample_rate);
        let p = &self.phi;
        let rhs = [
            Complex::new(self.g0[0] - self.g1[0], 0.0) + z * self.g1[0],
            Complex::new(self.g0[1] - self.g1[1], 0.0) + z * self.g1[1],
        ];
        // (zI − Φ) S = rhs, 2×2 by Cramer's rule.
        let (a, b, c, d) = (z - p[0][0], -p[0][1], -p[1][0], z - p[1][1]);
        let det = a * d - b * c;
        let sx = (rhs[0] * d - b * rhs[1]) / det;
        let sv = (a * rhs[1] - c * rhs[0]) / det;
        (Complex::new(1.0, 0.0) - sv * self.damping - sx * self.stiffness) * self.inv_mass
    }

    /// `[x, ẋ]` at the last sample (m, m/s).
    pub fn state(&self) -> [f64; 2] {
        self.state
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The filter driven by a sampled sinusoid settles to the amplitude and phase that
    /// [`HousingFilter::response`] gives, below, at and above the resonance.
    #[test]
    fn a_settled_sinusoid_follows_the_frequency_response() {
        let mode = HousingMode {
            frequency: 1008.0,
            damping_ratio: 0.03,
            modal_mass: 5.0,
        };
        let fs = 51_200.0;
        for f in [100.0, 1008.0, 3000.0, 12_000.0] {
            let mut filter = mode.discretise(fs);
            let h = filter.response(f, fs);
            // 30 time constants settle the start-up transient to e^-30.
            let settle = (30.0 / (0.03 * std::f64::consts::TAU * 1008.0) * fs) as usize;
            let w = std::f64::consts::TAU * f / fs;
            let mut worst: f64 = 0.0;
            for n in 0..settle + 2000 {
                let a = filter.push((w * n as f64).cos());
                if n >= settle {
                    let expected = (h * Complex::from_polar(1.0, w * n as f64)).re;
                    worst = worst.max((a - expected).abs());
                }
            }
            assert!(
                worst <= 1e-9 * h.norm(),
                "{f} Hz: {worst:e} vs |H| {:e}",
                h.norm()
            );
            // The sampled filter is the continuous mode up to the hold's error, small well
            // below the sample rate.
            if f < 5_000.0 {
                let c = mode.accelerance(f);
                assert!((h.norm() / c.norm() - 1.0).abs() < 0.02, "{f} Hz");
            }
        }
    }
}
