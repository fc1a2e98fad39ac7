//! Sobol sensitivity indices by Saltelli sampling, with bootstrap confidence intervals.
//!
//! For a model `y = f(x)` with independent inputs grouped into factors `x = (x_1, .., x_d)`
//! (a factor may be several inputs), the first-order index `S_i` is the share of `Var(y)`
//! explained by `x_i` alone and the total index `S_Ti` the share that involves `x_i` at all:
//!
//! ```text
//!   S_i  = Var(E[y | x_i]) / Var(y)            S_Ti = E[Var(y | x_~i)] / Var(y)
//! ```
//!
//! Saltelli's design draws two independent `N x k` matrices `A`, `B` of the inputs and, per
//! factor, `A_B^(i)`: `A` with factor `i`'s columns taken from `B`. With `f_A`, `f_B`,
//! `f_AB^(i)` the model at their rows (`N (d + 2)` evaluations):
//!
//! ```text
//!   V     = variance of the 2N values f_A, f_B (population, 1/2N)
//!   S_i   = (1/N) Σ_j f_B,j (f_AB^(i),j - f_A,j) / V          Saltelli et al. 2010, Table 2 (b)
//!   S_Ti  = (1/2N) Σ_j (f_A,j - f_AB^(i),j)² / V              Jansen 1999 (Saltelli 2010, Table 2 (f))
//! ```
//!
//! (Saltelli A, Annoni P, Azzini I, Campolongo F, Ratto M, Tarantola S, "Variance based
//! sensitivity analysis of model output. Design and estimator for the total sensitivity index",
//! Comput. Phys. Commun. 181 (2010) 259-270.)
//!
//! Confidence intervals: `R` bootstrap resamples of the `N` design rows (with replacement, the
//! same resample for every factor and for `V`), each giving `S_i`, `S_Ti`; the 95 % interval is
//! the 2.5 and 97.5 % percentiles (nearest rank) of the resampled values. Each interval covers
//! its index about 95 % of the time: of several intervals, some miss (use a Bonferroni level
//! for a joint claim). Resample `r` draws its
//! row indices `floor(u N)` from stream `2⁶³ + r` of the study's ChaCha8 generator, so the
//! intervals are reproducible on any machine, like the design.

use serde::Serialize;

use super::distribution::Stream;

/// The first stream of the bootstrap resamples (design rows use streams `0..N`).
pub const BOOTSTRAP_STREAM: u64 = 1 << 63;

/// One factor's indices.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FactorIndices {
    /// First-order index `S_i` (Saltelli 2010).
    pub first_order: f64,
    /// Bootstrap interval of `S_i` (at [`Indices::confidence`]).
    pub first_order_ci: [f64; 2],
    /// Total index `S_Ti` (Jansen).
    pub total: f64,
    /// Bootstrap interval of `S_Ti`.
    pub total_ci: [f64; 2],
}

/// Indices of one output.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Indices {
    /// Mean of `f_A` and `f_B`.
    pub mean: f64,
    /// `V`: variance of `f_A` and `f_B` (population).
    pub variance: f64,
    /// Level of the intervals (0.95 unless asked otherwise).
    pub confidence: f64,
    /// Per factor.
    pub factors: Vec<FactorIndices>,
}

/// Point estimates `(S_i, S_Ti)` per factor and `V` from the rows `rows` (indices into the
/// evaluations; repeated for a bootstrap resample).
fn point(fa: &[f64], fb: &[f64], fab: &[Vec<f64>], rows: &[usize]) -> (Vec<(f64, f64)>, f64) {
    let n = rows.len() as f64;
    let mean = rows.iter().map(|&j| fa[j] + fb[j]).sum::<f64>() / (2.0 * n);
    let variance = rows
        .iter()
        .map(|&j| (fa[j] - mean).powi(2) + (fb[j] - mean).powi(2))
        .sum::<f64>()
        / (2.0 * n);
    let s = fab
        .iter()
        .map(|f| {
            let (mut first, mut total) = (0.0, 0.0);
            for &j in rows {
                first += fb[j] * (f[j] - fa[j]);
                total += (fa[j] - f[j]).powi(2);
            }
            if variance > 0.0 {
                (first / n / variance, total / (2.0 * n) / variance)
            } else {
                // A constant output: no factor explains any of its (zero) variance.
                (0.0, 0.0)
            }
        })
        .collect();
    (s, variance)
}

/// The `q`-quantile of sorted values by nearest rank: the `ceil(q n)`-th smallest.
fn nearest_rank(sorted: &[f64], q: f64) -> f64 {
    let rank = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[rank - 1]
}

/// Sobol indices from Saltelli's design: `fa[j]`, `fb[j]`, `fab[i][j]` the model at row `j` of
/// `A`, `B`, `A_B^(i)`; `resamples` bootstrap resamples drawn with `seed`; 95 % intervals.
pub fn sobol_indices(
    fa: &[f64],
    fb: &[f64],
    fab: &[Vec<f64>],
    resamples: usize,
    seed: u64,
) -> Indices {
    sobol_indices_at(fa, fb, fab, resamples, seed, 0.95)
}

/// [`sobol_indices`] with intervals at level `confidence` (percentiles `(1 - c)/2`, `(1 + c)/2`).
pub fn sobol_indices_at(
    fa: &[f64],
    fb: &[f64],
    fab: &[Vec<f64>],
    resamples: usize,
    seed: u64,
    confidence: f64,
) -> Indices {
    let n = fa.len();
    let all: Vec<usize> = (0..n).collect();
    let (s, variance) = point(fa, fb, fab, &all);
    let mean = if n > 0 {
        fa.iter().chain(fb).sum::<f64>() / (2 * n) as f64
    } else {
        f64::NAN
    };
    let d = fab.len();
    let mut boot_first = vec![Vec::with_capacity(resamples); d];
    let mut boot_total = vec![Vec::with_capacity(resamples); d];
    let mut rows = vec![0usize; n];
    for r in 0..resamples as u64 {
        let mut stream = Stream::new(seed, BOOTSTRAP_STREAM + r);
        for j in rows.iter_mut() {
            *j = ((stream.uniform() * n as f64) as usize).min(n.saturating_sub(1));
        }
        let (b, _) = point(fa, fb, fab, &rows);
        for (i, (first, total)) in b.into_iter().enumerate() {
            boot_first[i].push(first);
            boot_total[i].push(total);
        }
    }
    let interval = |v: &mut Vec<f64>| {
        if v.is_empty() {
            return [f64::NAN, f64::NAN];
        }
        v.sort_by(f64::total_cmp);
        [
            nearest_rank(v, 0.5 * (1.0 - confidence)),
            nearest_rank(v, 0.5 * (1.0 + confidence)),
        ]
    };
    let factors = s
        .iter()
        .enumerate()
        .map(|(i, &(first, total))| FactorIndices {
            first_order: first,
            first_order_ci: interval(&mut boot_first[i]),
            total,
            total_ci: interval(&mut boot_total[i]),
        })
        .collect();
    Indices {
        mean,
        variance,
        confidence,
        factors,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_additive_model_has_first_order_equal_total() {
        // y = x1 + 2 x2 with x1, x2 ~ U(0, 1): S = (1/5, 4/5), no interactions.
        let n = 4096;
        let mut fa = Vec::new();
        let mut fb = Vec::new();
        let mut fab = vec![Vec::new(), Vec::new()];
        for j in 0..n {
            let mut s = Stream::new(3, j);
            let a = [s.uniform(), s.uniform()];
            let b = [s.uniform(), s.uniform()];
            let f = |x: [f64; 2]| x[0] + 2.0 * x[1];
            fa.push(f(a));
            fb.push(f(b));
            fab[0].push(f([b[0], a[1]]));
            fab[1].push(f([a[0], b[1]]));
        }
        // Four intervals at once: each at 1 - 0.05/4 (Bonferroni) for the joint claim.
        let ix = sobol_indices_at(&fa, &fb, &fab, 200, 3, 1.0 - 0.05 / 4.0);
        for (i, want) in [0.2, 0.8].into_iter().enumerate() {
            let f = ix.factors[i];
            let [a, b] = f.first_order_ci;
            assert!(a <= want && want <= b, "S{}: {f:?}", i + 1);
            let [a, b] = f.total_ci;
            assert!(a <= want && want <= b, "ST{}: {f:?}", i + 1);
        }
    }

    #[test]
    fn a_factor_that_changes_nothing_has_zero_indices() {
        let fa = [1.0, 2.0, 4.0];
        let fb = [3.0, 0.5, 2.0];
        let ix = sobol_indices(&fa, &fb, &[fa.to_vec()], 10, 1);
        assert_eq!(ix.factors[0].first_order, 0.0);
        assert_eq!(ix.factors[0].total, 0.0);
        assert_eq!(ix.factors[0].total_ci, [0.0, 0.0]);
    }
}
