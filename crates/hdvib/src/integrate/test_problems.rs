//! Test problems with closed-form solutions, kept beside the integrators (as diffsol does) so
//! every method is checked against an oracle.

use super::OdeSystem;

/// A damped single-mass oscillator under a harmonic force:
/// `m ẍ + c ẋ + k x = F cos(2π f t)`, state `[x, ẋ]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampedOscillator {
    /// Mass m, kg.
    pub mass: f64,
    /// Damping c, N·s/m (underdamped: c < 2 sqrt(k m)).
    pub damping: f64,
    /// Stiffness k, N/m.
    pub stiffness: f64,
    /// Force amplitude F, N.
    pub force: f64,
    /// Force frequency f, Hz.
    pub force_hz: f64,
}

impl DampedOscillator {
    /// Exact `[x, ẋ]` at time `t` from `[x0, v0]` at `t = 0`.
    pub fn exact(&self, t: f64, x0: f64, v0: f64) -> [f64; 2] {
        let (m, c, k) = (self.mass, self.damping, self.stiffness);
        let w = std::f64::consts::TAU * self.force_hz;
        let wn = (k / m).sqrt();
        let zeta = c / (2.0 * m * wn);
        assert!(zeta < 1.0, "closed form is for an underdamped oscillator");
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        // Particular solution A cos wt + B sin wt.
        let re = k - m * w * w;
        let im = c * w;
        let d2 = re * re + im * im;
        let (a, b) = (self.force * re / d2, self.force * im / d2);
        // Homogeneous part e^{−ζωn t}(C1 cos ωd t + C2 sin ωd t).
        let c1 = x0 - a;
        let c2 = (v0 - b * w + zeta * wn * c1) / wd;
        let decay = (-zeta * wn * t).exp();
        let (s, co) = (wd * t).sin_cos();
        let (sw, cw) = (w * t).sin_cos();
        let x = decay * (c1 * co + c2 * s) + a * cw + b * sw;
        let v = decay * (-zeta * wn * (c1 * co + c2 * s) + wd * (-c1 * s + c2 * co)) - a * w * sw
            + b * w * cw;
        [x, v]
    }
}

impl OdeSystem<2> for DampedOscillator {
    type Forcing = f64;
    fn forcing(&self, t: f64) -> f64 {
        self.force * (std::f64::consts::TAU * self.force_hz * t).cos()
    }
    fn derivative(&self, force: &f64, y: &[f64; 2]) -> [f64; 2] {
        [
            y[1],
            (force - self.damping * y[1] - self.stiffness * y[0]) / self.mass,
        ]
    }
    fn state_name(&self, i: usize) -> String {
        ["x", "v"][i].to_string()
    }
    fn kinematic_rows(&self) -> usize {
        1
    }
}

/// A damped oscillator whose stiffness varies in time (a Mathieu oscillator), under a harmonic
/// force: `m ẍ + c ẋ + k (1 + ε cos 2π fk t) x = F cos(2π f t)`, state `[x, ẋ]`. No closed
/// form: its oracle is a converged run. The varying stiffness is what an exponential integrator
/// about the mean stiffness integrates explicitly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParametricOscillator {
    /// The oscillator at its mean stiffness.
    pub mean: DampedOscillator,
    /// Relative amplitude ε of the stiffness's variation.
    pub stiffness_variation: f64,
    /// Frequency fk of the stiffness's variation, Hz.
    pub variation_hz: f64,
}

impl OdeSystem<2> for ParametricOscillator {
    /// The force, N, and the stiffness, N/m.
    type Forcing = (f64, f64);
    fn forcing(&self, t: f64) -> (f64, f64) {
        let m = &self.mean;
        (
            m.force * (std::f64::consts::TAU * m.force_hz * t).cos(),
            m.stiffness
                * (1.0
                    + self.stiffness_variation
                        * (std::f64::consts::TAU * self.variation_hz * t).cos()),
        )
    }
    fn derivative(&self, &(force, stiffness): &(f64, f64), y: &[f64; 2]) -> [f64; 2] {
        let m = &self.mean;
        [y[1], (force - m.damping * y[1] - stiffness * y[0]) / m.mass]
    }
    fn kinematic_rows(&self) -> usize {
        1
    }
}
