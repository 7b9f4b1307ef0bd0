//! Helpers shared by the integration tests.

/// A tiny deterministic generator (64-bit LCG, Knuth's MMIX constants): uniform in [-1, 1).
pub struct Lcg(pub u64);

impl Lcg {
    /// The next value, uniform in [-1, 1).
    #[allow(clippy::should_implement_trait)]
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}
