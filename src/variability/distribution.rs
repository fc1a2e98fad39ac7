//! Declared distributions, truncation, the Gaussian copula of correlated groups, and the seeded
//! random streams every draw comes from.
//!
//! Every draw goes through the inverse CDF of its (truncated) marginal:
//!
//! ```text
//!   u ~ U(0, 1)                           from the sample's own ChaCha8 stream
//!   p = F(a) + u (F(b) - F(a))            truncation to [a, b] (F(-inf) = 0, F(+inf) = 1)
//!   x = F⁻¹(p)
//!
//!   normal(μ, σ):        F(x) = Φ((x - μ) / σ),            F⁻¹(p) = μ + σ Φ⁻¹(p)
//!   log-normal(m, σ):    F(x) = Φ((ln x - ln m) / σ),      F⁻¹(p) = m exp(σ Φ⁻¹(p))
//!   uniform(a, b):       F⁻¹(p) = a + p (b - a)
//!   Φ(z) = erfc(-z / √2) / 2,  Φ⁻¹(p) = -√2 erfc⁻¹(2 p)    (statrs)
//! ```
//!
//! A correlated group draws its members' uniforms, maps them to standard normal scores
//! `z = Φ⁻¹(u)`, correlates them with the Cholesky factor of the declared matrix, `z' = L z`, and
//! maps back, `u' = Φ(z')` (a Gaussian copula: each marginal is kept exactly, the rank
//! correlation follows the matrix). A zero spread (`sd: 0`, `sigma: 0`, `min = max`) is a point
//! mass: the draw is the declared centre exactly, whatever `u`.
//!
//! ## Streams
//! Sample `i` of a study draws from ChaCha8 (`rand_chacha`, a documented, portable generator)
//! seeded with `seed_from_u64(seed)` on stream `i` (`set_stream(i)`), one `u64` per scalar
//! parameter in declaration order, `u = (bits >> 11 + 1/2) 2⁻⁵³` in (0, 1). Sample `i` is the
//! same whichever shard or thread draws it. Transcendental functions (exp, the erfc of statrs)
//! come from the platform's libm, as in the rest of the mechanics.

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use statrs::function::erf::{erfc, erfc_inv};

/// Standard normal CDF `Φ(z)`.
pub fn normal_cdf(z: f64) -> f64 {
    0.5 * erfc(-z / std::f64::consts::SQRT_2)
}

/// Standard normal quantile `Φ⁻¹(p)`, `p` in (0, 1).
pub fn normal_quantile(p: f64) -> f64 {
    -std::f64::consts::SQRT_2 * erfc_inv(2.0 * p)
}

/// An untruncated marginal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Marginal {
    /// Normal with mean and standard deviation (the parameter's unit).
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation, >= 0.
        sd: f64,
    },
    /// Log-normal: `ln x` is normal with mean `ln median` and standard deviation `sigma`.
    LogNormal {
        /// Median, > 0.
        median: f64,
        /// Standard deviation of `ln x`, >= 0.
        sigma: f64,
    },
    /// Uniform on `[min, max]`.
    Uniform {
        /// Lower end.
        min: f64,
        /// Upper end, >= min.
        max: f64,
    },
}

impl Marginal {
    /// Whether the spread is zero (a point mass).
    fn is_point(&self) -> bool {
        match *self {
            Marginal::Normal { sd, .. } => sd == 0.0,
            Marginal::LogNormal { sigma, .. } => sigma == 0.0,
            Marginal::Uniform { min, max } => min == max,
        }
    }

    /// The value of a point mass (or the centre).
    fn centre(&self) -> f64 {
        match *self {
            Marginal::Normal { mean, .. } => mean,
            Marginal::LogNormal { median, .. } => median,
            Marginal::Uniform { min, .. } => min,
        }
    }

    /// `F(x)`.
    fn cdf(&self, x: f64) -> f64 {
        match *self {
            Marginal::Normal { mean, sd } => normal_cdf((x - mean) / sd),
            Marginal::LogNormal { median, sigma } => {
                if x <= 0.0 {
                    0.0
                } else {
                    normal_cdf((x.ln() - median.ln()) / sigma)
                }
            }
            Marginal::Uniform { min, max } => ((x - min) / (max - min)).clamp(0.0, 1.0),
        }
    }

    /// `F⁻¹(p)`.
    fn quantile(&self, p: f64) -> f64 {
        match *self {
            Marginal::Normal { mean, sd } => mean + sd * normal_quantile(p),
            Marginal::LogNormal { median, sigma } => median * (sigma * normal_quantile(p)).exp(),
            Marginal::Uniform { min, max } => min + p * (max - min),
        }
    }
}

/// A marginal truncated to `[lower, upper]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Distribution {
    /// The untruncated law.
    pub marginal: Marginal,
    /// Truncation lower bound (`-inf`: none).
    pub lower: f64,
    /// Truncation upper bound (`+inf`: none).
    pub upper: f64,
    #[serde(skip)]
    p_lower: f64,
    #[serde(skip)]
    p_upper: f64,
}

/// Why a distribution cannot be drawn from.
#[derive(Debug, Clone, PartialEq)]
pub enum DistributionError {
    /// The truncation interval holds no probability (empty, or beyond the law's support, or so
    /// far in a tail that `F(b) - F(a)` rounds to zero).
    EmptyTruncation,
}

impl Distribution {
    /// `marginal` truncated to `[lower, upper]` (infinite bounds: none).
    pub fn new(marginal: Marginal, lower: f64, upper: f64) -> Result<Self, DistributionError> {
        if lower.is_nan() || upper.is_nan() || lower > upper {
            return Err(DistributionError::EmptyTruncation);
        }
        if marginal.is_point() {
            let c = marginal.centre();
            if c < lower || c > upper {
                return Err(DistributionError::EmptyTruncation);
            }
            return Ok(Self {
                marginal,
                lower,
                upper,
                p_lower: 0.0,
                p_upper: 1.0,
            });
        }
        let p_lower = if lower == f64::NEG_INFINITY {
            0.0
        } else {
            marginal.cdf(lower)
        };
        let p_upper = if upper == f64::INFINITY {
            1.0
        } else {
            marginal.cdf(upper)
        };
        if p_upper <= p_lower {
            return Err(DistributionError::EmptyTruncation);
        }
        Ok(Self {
            marginal,
            lower,
            upper,
            p_lower,
            p_upper,
        })
    }

    /// The ends of the values [`quantile`](Self::quantile) can give, each with whether it is
    /// attained: a truncation bound or a uniform's end is, a normal's infinite tails and a
    /// log-normal's 0 are only approached; a point mass is its value.
    pub fn range(&self) -> [(f64, bool); 2] {
        if self.marginal.is_point() {
            let c = self.marginal.centre();
            return [(c, true), (c, true)];
        }
        let (lo, hi) = match self.marginal {
            Marginal::Normal { .. } => ((f64::NEG_INFINITY, false), (f64::INFINITY, false)),
            Marginal::LogNormal { .. } => ((0.0, false), (f64::INFINITY, false)),
            Marginal::Uniform { min, max } => ((min, true), (max, true)),
        };
        [
            if self.lower > lo.0 {
                (self.lower, true)
            } else {
                lo
            },
            if self.upper < hi.0 {
                (self.upper, true)
            } else {
                hi
            },
        ]
    }

    /// The draw for a uniform `u` in (0, 1): `F⁻¹(F(a) + u (F(b) - F(a)))`, clamped into the
    /// truncation interval (against rounding at its ends); a point mass gives its value.
    pub fn quantile(&self, u: f64) -> f64 {
        if self.marginal.is_point() {
            return self.marginal.centre();
        }
        let p = self.p_lower + u * (self.p_upper - self.p_lower);
        self.marginal.quantile(p).clamp(self.lower, self.upper)
    }
}

/// The uniforms of one sample: stream `stream` of ChaCha8 keyed by `seed`.
pub struct Stream(ChaCha8Rng);

impl Stream {
    /// Stream `stream` of the generator seeded with `seed`.
    pub fn new(seed: u64, stream: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        Self(rng)
    }

    /// The next uniform in the open interval (0, 1): `((bits >> 11) + 1/2) 2⁻⁵³`.
    pub fn uniform(&mut self) -> f64 {
        ((self.0.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_cdf_and_quantile_are_inverse() {
        for &p in &[1e-9, 0.01, 0.3, 0.5, 0.9, 1.0 - 1e-9] {
            let z = normal_quantile(p);
            let err = (normal_cdf(z) - p).abs() / p.min(1.0 - p);
            assert!(err < 1e-7, "p = {p}: relative round-trip error {err:e}");
        }
        assert!((normal_quantile(0.975) - 1.959963984540054).abs() < 1e-12);
    }

    #[test]
    fn truncated_normal_stays_inside_and_empty_truncation_is_refused() {
        let m = Marginal::Normal { mean: 1.0, sd: 0.1 };
        let d = Distribution::new(m, 0.95, 1.2).unwrap();
        for i in 1..1000 {
            let x = d.quantile(i as f64 / 1000.0);
            assert!((0.95..=1.2).contains(&x));
        }
        // Median of the truncated law: F(x) halfway between F(a) and F(b).
        let x = d.quantile(0.5);
        let mid = 0.5 * (normal_cdf(-0.5) + normal_cdf(2.0));
        assert!((normal_cdf((x - 1.0) / 0.1) - mid).abs() < 1e-14);
        assert_eq!(
            Distribution::new(m, 1.3, 1.2),
            Err(DistributionError::EmptyTruncation)
        );
        // 50 sd away: no mass in f64.
        assert_eq!(
            Distribution::new(m, 6.0, 7.0),
            Err(DistributionError::EmptyTruncation)
        );
        let point = Marginal::Normal { mean: 1.0, sd: 0.0 };
        assert_eq!(
            Distribution::new(point, 0.5, 2.0).unwrap().quantile(0.1),
            1.0
        );
        assert!(Distribution::new(point, 1.5, 2.0).is_err());
    }

    #[test]
    fn log_normal_median_and_uniform_ends() {
        let d = Distribution::new(
            Marginal::LogNormal {
                median: 2.0,
                sigma: 0.3,
            },
            f64::NEG_INFINITY,
            f64::INFINITY,
        )
        .unwrap();
        assert!((d.quantile(0.5) - 2.0).abs() < 1e-15);
        let u = Distribution::new(
            Marginal::Uniform {
                min: -5.0,
                max: 5.0,
            },
            f64::NEG_INFINITY,
            f64::INFINITY,
        )
        .unwrap();
        assert_eq!(u.quantile(0.25), -2.5);
    }

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: Vec<f64> = (0..4)
            .map(|_| 0.0)
            .scan(Stream::new(7, 3), |s, _| Some(s.uniform()))
            .collect();
        let b: Vec<f64> = (0..4)
            .map(|_| 0.0)
            .scan(Stream::new(7, 3), |s, _| Some(s.uniform()))
            .collect();
        let c: Vec<f64> = (0..4)
            .map(|_| 0.0)
            .scan(Stream::new(7, 4), |s, _| Some(s.uniform()))
            .collect();
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert!(a.iter().all(|&u| u > 0.0 && u < 1.0));
    }
}
