//! Reproducible draws for the mechanics unit tests (xorshift64*); a test module adds its own
//! draws in an `impl Rng` of its own.

use nalgebra::Vector3;

/// xorshift64*, seeded with a non-zero state.
pub(crate) struct Rng(pub(crate) u64);

impl Rng {
    /// A draw in [0, 1).
    pub(crate) fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A draw in [-1, 1).
    pub(crate) fn signed(&mut self) -> f64 {
        2.0 * self.uniform() - 1.0
    }

    /// A draw in [lo, hi).
    pub(crate) fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// A vector with each coordinate in [-half, half).
    pub(crate) fn vector(&mut self, half: f64) -> Vector3<f64> {
        Vector3::from_fn(|_, _| half * self.signed())
    }
}
