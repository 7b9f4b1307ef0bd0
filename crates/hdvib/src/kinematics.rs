//! Kinematics of a harmonic drive (docs/model.md §1, paper Sec. 2.1): input, output and meshing
//! frequencies, and the period of the steady response.

use serde::{Deserialize, Serialize};

/// Which part of the drive is held fixed (the other one is the output).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FixedPart {
    /// Flexspline fixed, circular spline output: the paper's case, the one the dynamic model covers.
    Flexspline,
    /// Circular spline fixed, flexspline output (opposite direction).
    CircularSpline,
}

/// The characteristic frequencies of a drive at one input speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Kinematics {
    /// Input (wave generator) frequency `fn`, Hz.
    pub input_hz: f64,
    /// Output frequency, Hz, as a magnitude: `fc = fn (nc − nf)/nc` with the flexspline fixed,
    /// `fo = fn (nc − nf)/nf` with the circular spline fixed.
    pub output_hz: f64,
    /// True when the output turns in the same direction as the input (flexspline fixed).
    pub output_same_direction: bool,
    /// Reduction ratio `fn / output_hz`: `nc/(nc − nf)` (FS fixed) or `nf/(nc − nf)` (CS fixed).
    pub ratio: f64,
    /// Tooth-passing (meshing) frequency, Hz: `nf fn` (FS fixed) or `nc fn` (CS fixed).
    pub mesh_hz: f64,
    /// Period of the steady response, s: `p / fn` with `p/q` the ratio in lowest terms
    /// (docs/model.md §1; 2.02 s for Exp. 1).
    pub response_period: f64,
    /// Number `p` of input revolutions in one response period.
    pub input_revolutions_per_period: u64,
    /// Number `q` of output revolutions in one response period.
    pub output_revolutions_per_period: u64,
}

fn gcd(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

impl Kinematics {
    /// The output frequency with its sign: `+fc` with the flexspline fixed (the CS turns with
    /// the input), `−fo` with the circular spline fixed (the FS turns against it), Hz.
    pub fn signed_output_hz(&self) -> f64 {
        if self.output_same_direction {
            self.output_hz
        } else {
            -self.output_hz
        }
    }

    /// Frequencies of a drive with `flexspline_teeth` (nf) and `circular_spline_teeth` (nc), at
    /// input speed `input_hz` (Hz). Requires `nc > nf > 0` and `input_hz > 0` (checked by config
    /// validation; here they are debug assertions).
    pub fn new(
        flexspline_teeth: u32,
        circular_spline_teeth: u32,
        fixed: FixedPart,
        input_hz: f64,
    ) -> Self {
        debug_assert!(circular_spline_teeth > flexspline_teeth && flexspline_teeth > 0);
        let nf = u64::from(flexspline_teeth);
        let nc = u64::from(circular_spline_teeth);
        let diff = nc - nf;
        // fn / f_out = num / diff; in lowest terms p/q, the response repeats after p input turns.
        let (num, mesh_teeth, same) = match fixed {
            FixedPart::Flexspline => (nc, nf, true),
            FixedPart::CircularSpline => (nf, nc, false),
        };
        let g = gcd(num, diff);
        let (p, q) = (num / g, diff / g);
        let ratio = num as f64 / diff as f64;
        Kinematics {
            input_hz,
            output_hz: input_hz / ratio,
            output_same_direction: same,
            ratio,
            mesh_hz: mesh_teeth as f64 * input_hz,
            response_period: p as f64 / input_hz,
            input_revolutions_per_period: p,
            output_revolutions_per_period: q,
        }
    }

    /// Input frequency in Hz of a speed in rpm.
    pub fn rpm_to_hz(rpm: f64) -> f64 {
        rpm / 60.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn table5_frequencies() {
        // docs/model.md §8 / paper Table 5.
        let cases = [
            (3000.0, 200, 202, 50.0, 0.4950, 101.0, 2.02),
            (4000.0, 200, 202, 66.6667, 0.6601, 101.0, 1.515),
            (3000.0, 100, 102, 50.0, 0.9804, 51.0, 1.02),
            (3000.0, 240, 242, 50.0, 0.4132, 121.0, 2.42),
        ];
        for (rpm, nf, nc, fin, fout, ratio, period) in cases {
            let k = Kinematics::new(nf, nc, FixedPart::Flexspline, Kinematics::rpm_to_hz(rpm));
            assert_relative_eq!(k.input_hz, fin, max_relative = 1e-5);
            assert_relative_eq!(k.output_hz, fout, max_relative = 2e-4);
            assert_relative_eq!(k.ratio, ratio);
            assert_relative_eq!(k.response_period, period, max_relative = 1e-12);
            assert_relative_eq!(k.mesh_hz, nf as f64 * fin, max_relative = 1e-5);
        }
    }

    #[test]
    fn circular_spline_fixed() {
        let k = Kinematics::new(200, 202, FixedPart::CircularSpline, 50.0);
        assert_relative_eq!(k.ratio, 100.0);
        assert_relative_eq!(k.output_hz, 0.5);
        assert_relative_eq!(k.mesh_hz, 10_100.0);
        assert!(!k.output_same_direction);
        assert_relative_eq!(k.response_period, 2.0);
    }

    #[test]
    fn period_is_common_period_of_input_and_output() {
        // A tooth difference that shares a factor with nc: 160/164 -> ratio 41 (p = 41, q = 1).
        let k = Kinematics::new(160, 164, FixedPart::Flexspline, 40.0);
        assert_eq!(k.input_revolutions_per_period, 41);
        assert_eq!(k.output_revolutions_per_period, 1);
        // 200/203 (odd difference): ratio 203/3, period 203 input turns = 3 output turns.
        let k = Kinematics::new(200, 203, FixedPart::Flexspline, 50.0);
        assert_eq!(k.input_revolutions_per_period, 203);
        assert_eq!(k.output_revolutions_per_period, 3);
        assert_relative_eq!(k.response_period * k.output_hz, 3.0, max_relative = 1e-12);
    }
}
