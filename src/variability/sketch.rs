//! Quantile bands along the path without holding the samples' time series: one exact, mergeable
//! log-linear histogram per (output time, channel).
//!
//! ## The estimator
//! A value `x` with `|x| >= 2⁻²⁰ N` (about 1 µN) falls into the bucket given by its sign, its
//! binary exponent and the top 7 bits of its mantissa (HDR-histogram style: 128 buckets per
//! octave, read straight from the IEEE-754 bits, no logarithm); smaller values fall into one
//! zero bucket. A bucket is reported by its midpoint, so
//!
//! ```text
//!   |q̂ - x_(r)| <= 2⁻⁸ |x_(r)| (0.39 %)       for |x_(r)| >= 2⁻²⁰ N
//!   |q̂ - x_(r)| <= 2⁻²⁰ N                     otherwise
//! ```
//!
//! where `x_(r)` is the exact order statistic of rank `r = ceil(p n / 100)` (the nearest-rank
//! p-th percentile of the `n` samples). Counts are integers, so adding two histograms is exact
//! and does not depend on the order: shards merged in any grouping give bit for bit the bands of
//! the unsharded run. Memory is 8 bytes per occupied bucket per cell (a 10 % spread of a force
//! occupies about 18 buckets), bounded by the spread, not by the number of samples.

use std::io::{Read, Write};

/// Bits of the f64 mantissa dropped: 52 - 7 kept.
const SHIFT: u32 = 45;
/// Values below this magnitude (N) go to the zero bucket.
const TINY: f64 = 1.0 / (1u64 << 20) as f64;

/// The bucket key of `x`: 0 for `|x| < TINY`, `±(1 + index above TINY)` otherwise; monotone in
/// `x`. `x` must be finite.
pub fn key(x: f64) -> i32 {
    let a = x.abs();
    if a < TINY {
        return 0;
    }
    let raw = (a.to_bits() >> SHIFT) - (TINY.to_bits() >> SHIFT) + 1;
    let k = raw as i32;
    if x < 0.0 {
        -k
    } else {
        k
    }
}

/// The value reported for bucket `k`: its midpoint (0 for the zero bucket).
pub fn value(k: i32) -> f64 {
    if k == 0 {
        return 0.0;
    }
    let raw = u64::from(k.unsigned_abs()) - 1 + (TINY.to_bits() >> SHIFT);
    let lower = f64::from_bits(raw << SHIFT);
    let upper = f64::from_bits((raw + 1) << SHIFT);
    let mid = 0.5 * (lower + upper);
    if k < 0 {
        -mid
    } else {
        mid
    }
}

/// One histogram: `(key, count)` of the occupied buckets, in increasing key order (sparse: a
/// force that changes sign would otherwise span thousands of empty buckets near zero).
#[derive(Debug, Clone, Default, PartialEq)]
struct Cell {
    buckets: Vec<(i32, u32)>,
}

impl Cell {
    fn add(&mut self, k: i32, n: u32) {
        // Most adds hit the last bucket touched or one near it: search, then insert.
        match self.buckets.binary_search_by_key(&k, |b| b.0) {
            Ok(i) => self.buckets[i].1 += n,
            Err(i) => self.buckets.insert(i, (k, n)),
        }
    }

    fn merge(&mut self, other: &Cell) {
        for &(k, n) in &other.buckets {
            self.add(k, n);
        }
    }

    /// The nearest-rank `percent`-th percentile of `total` values.
    fn percentile(&self, percent: u64, total: u64) -> f64 {
        let rank = ((percent * total).div_ceil(100)).max(1);
        let mut seen = 0u64;
        for &(k, n) in &self.buckets {
            seen += u64::from(n);
            if seen >= rank {
                return value(k);
            }
        }
        f64::NAN
    }
}

/// Histograms of `channels` quantities at `times` output times.
#[derive(Debug, Clone, PartialEq)]
pub struct Bands {
    times: usize,
    channels: usize,
    /// Samples added.
    pub samples: u64,
    cells: Vec<Cell>,
}

const MAGIC: &[u8; 8] = b"RDBAND02";

impl Bands {
    /// Empty histograms.
    pub fn new(times: usize, channels: usize) -> Self {
        Self {
            times,
            channels,
            samples: 0,
            cells: vec![Cell::default(); times * channels],
        }
    }

    /// Output times.
    pub fn times(&self) -> usize {
        self.times
    }

    /// Channels per time.
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// Add one sample's keys (`times x channels`, time-major, from [`key`]).
    pub fn add_sample(&mut self, keys: &[i32]) {
        for (cell, &k) in self.cells.iter_mut().zip(keys) {
            cell.add(k, 1);
        }
        self.samples += 1;
    }

    /// Add another set of histograms (same shape) to this one.
    pub fn merge(&mut self, other: &Bands) -> Result<(), String> {
        if other.times != self.times || other.channels != self.channels {
            return Err(format!(
                "band shapes differ: {} x {} against {} x {}",
                other.times, other.channels, self.times, self.channels
            ));
        }
        for (a, b) in self.cells.iter_mut().zip(&other.cells) {
            a.merge(b);
        }
        self.samples += other.samples;
        Ok(())
    }

    /// The nearest-rank `percent`-th percentile at time `t`, channel `c` (NaN without samples).
    pub fn percentile(&self, t: usize, c: usize, percent: u64) -> f64 {
        self.cells[t * self.channels + c].percentile(percent, self.samples)
    }

    /// The binary form: `RDBAND02`, then little-endian u64 times, channels, samples, then per
    /// cell (time-major) u32 bucket count, then per bucket i32 key and u32 count.
    pub fn write(&self, mut w: impl Write) -> std::io::Result<()> {
        w.write_all(MAGIC)?;
        for v in [self.times as u64, self.channels as u64, self.samples] {
            w.write_all(&v.to_le_bytes())?;
        }
        for c in &self.cells {
            w.write_all(&(c.buckets.len() as u32).to_le_bytes())?;
            for (k, n) in &c.buckets {
                w.write_all(&k.to_le_bytes())?;
                w.write_all(&n.to_le_bytes())?;
            }
        }
        Ok(())
    }

    /// Read the form [`write`](Self::write) makes.
    pub fn read(mut r: impl Read) -> Result<Self, String> {
        let mut magic = [0u8; 8];
        r.read_exact(&mut magic).map_err(|e| e.to_string())?;
        if &magic != MAGIC {
            return Err("not a reductio band file".into());
        }
        let mut u64s = [0u64; 3];
        for v in &mut u64s {
            let mut b = [0u8; 8];
            r.read_exact(&mut b).map_err(|e| e.to_string())?;
            *v = u64::from_le_bytes(b);
        }
        let (times, channels) = (u64s[0] as usize, u64s[1] as usize);
        let cells_n = times
            .checked_mul(channels)
            .filter(|&n| n <= 1 << 28)
            .ok_or("band file too large")?;
        let mut cells = Vec::with_capacity(cells_n);
        let mut b4 = [0u8; 4];
        for _ in 0..cells_n {
            r.read_exact(&mut b4).map_err(|e| e.to_string())?;
            let len = u32::from_le_bytes(b4) as usize;
            if len > 1 << 20 {
                return Err("band file corrupt (bucket count)".into());
            }
            let mut buckets = Vec::with_capacity(len);
            for _ in 0..len {
                r.read_exact(&mut b4).map_err(|e| e.to_string())?;
                let k = i32::from_le_bytes(b4);
                r.read_exact(&mut b4).map_err(|e| e.to_string())?;
                buckets.push((k, u32::from_le_bytes(b4)));
            }
            if buckets.windows(2).any(|w| w[0].0 >= w[1].0) {
                return Err("band file corrupt (bucket order)".into());
            }
            cells.push(Cell { buckets });
        }
        Ok(Self {
            times,
            channels,
            samples: u64s[2],
            cells,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_monotone_and_values_within_the_stated_error() {
        let mut xs: Vec<f64> = vec![
            -300.0, -1.0, -1e-3, -1e-7, 0.0, 1e-7, 1e-6, 2e-6, 0.5, 1.0, 80.0, 1e5,
        ];
        xs.sort_by(f64::total_cmp);
        let keys: Vec<i32> = xs.iter().map(|&x| key(x)).collect();
        assert!(keys.windows(2).all(|w| w[0] <= w[1]));
        for &x in &xs {
            let v = value(key(x));
            if x.abs() >= TINY {
                assert!((v - x).abs() <= x.abs() / 256.0, "{x} -> {v}");
            } else {
                assert_eq!(v, 0.0);
            }
        }
    }

    #[test]
    fn percentiles_match_sorted_samples_and_merging_is_exact() {
        let n = 1000;
        let xs: Vec<f64> = (0..n)
            .map(|i| ((i * 7919) % n) as f64 * 0.37 - 50.0)
            .collect();
        let mut all = Bands::new(1, 1);
        let mut parts = [Bands::new(1, 1), Bands::new(1, 1), Bands::new(1, 1)];
        for (i, &x) in xs.iter().enumerate() {
            all.add_sample(&[key(x)]);
            parts[i % 3].add_sample(&[key(x)]);
        }
        let mut sorted = xs.clone();
        sorted.sort_by(f64::total_cmp);
        for p in [5, 50, 95] {
            let exact = sorted[(p * n as u64).div_ceil(100) as usize - 1];
            let q = all.percentile(0, 0, p);
            assert!(
                (q - exact).abs() <= exact.abs() / 256.0 + TINY,
                "p{p}: {q} vs {exact}"
            );
        }
        let mut merged = parts[2].clone();
        merged.merge(&parts[0]).unwrap();
        merged.merge(&parts[1]).unwrap();
        assert_eq!(merged, all);
        let mut bytes = Vec::new();
        all.write(&mut bytes).unwrap();
        assert_eq!(Bands::read(&bytes[..]).unwrap(), all);
    }
}
