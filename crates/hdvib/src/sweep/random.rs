//! The random draws of a sweep's `[random]` section: SplitMix64 (Steele, Lea and Flood, 2014)
//! with its reference constants, uniform doubles from its top 53 bits, and normal deviates by
//! the Box–Muller transform.
//!
//! hdvib writes this generator itself, rather than taking one from a crate, so that a seed names
//! the same cases in every hdvib version and on every platform: the stream is defined here,
//! in a few lines, and pinned by a test against the algorithm's published reference outputs.

use std::f64::consts::PI;

/// A SplitMix64 generator: a 64-bit state advanced by the golden-ratio increment, mixed by two
/// xor-shift-multiply rounds.
#[derive(Debug, Clone)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// The generator seeded with `seed` (any value, 0 included).
    pub fn new(seed: u64) -> Self {
        SplitMix64 { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform double in `[0, 1)`: the top 53 bits over 2^53.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A uniform double in `[low, high)`.
    pub fn uniform(&mut self, low: f64, high: f64) -> f64 {
        low + (high - low) * self.next_f64()
    }

    /// A normal deviate of mean `mean` and standard deviation `sigma`: Box–Muller on two
    /// uniforms, the cosine branch only (two uniforms per deviate, so that each draw uses a fixed
    /// share of the stream).
    pub fn normal(&mut self, mean: f64, sigma: f64) -> f64 {
        // 1 - u lies in (0, 1]: the logarithm is finite.
        let u1 = 1.0 - self.next_f64();
        let u2 = self.next_f64();
        mean + sigma * (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_outputs_of_splitmix64() {
        // The reference outputs of Vigna's splitmix64.c for the seed 1234567.
        let mut g = SplitMix64::new(1234567);
        let expected = [
            6457827717110365317u64,
            3203168211198807973,
            9817491932198370423,
            4593380528125082431,
            16408922859458223821,
        ];
        for e in expected {
            assert_eq!(g.next_u64(), e);
        }
        // And for the seed 0, the first output is the one the algorithm's descriptions quote.
        assert_eq!(SplitMix64::new(0).next_u64(), 0xE220_A839_7B1D_CDAF);
    }

    #[test]
    fn draws_have_the_moments_of_their_distributions() {
        let n = 200_000;
        let mut g = SplitMix64::new(42);
        let u: Vec<f64> = (0..n).map(|_| g.uniform(2.0, 5.0)).collect();
        assert!(u.iter().all(|x| (2.0..5.0).contains(x)));
        let mean = u.iter().sum::<f64>() / n as f64;
        let var = u.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        // Standard errors: sigma/sqrt(n) = 0.0019 for the mean; 5 of them.
        assert!((mean - 3.5).abs() < 0.01, "{mean}");
        assert!((var - 0.75).abs() < 0.75 * 0.02, "{var}");
        let z: Vec<f64> = (0..n).map(|_| g.normal(1.0, 2.0)).collect();
        let mean = z.iter().sum::<f64>() / n as f64;
        let var = z.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        let skew = z
            .iter()
            .map(|x| ((x - mean) / var.sqrt()).powi(3))
            .sum::<f64>()
            / n as f64;
        let kurt = z
            .iter()
            .map(|x| ((x - mean) / var.sqrt()).powi(4))
            .sum::<f64>()
            / n as f64;
        assert!((mean - 1.0).abs() < 5.0 * 2.0 / (n as f64).sqrt(), "{mean}");
        assert!((var - 4.0).abs() < 4.0 * 0.02, "{var}");
        assert!(skew.abs() < 0.03, "{skew}");
        assert!((kurt - 3.0).abs() < 0.06, "{kurt}");
        // The share within one sigma: 68.27 %.
        let within = z.iter().filter(|x| (*x - 1.0).abs() < 2.0).count() as f64 / n as f64;
        assert!((within - 0.6827).abs() < 0.005, "{within}");
    }
}
