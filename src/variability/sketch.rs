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
//!
//! ## Adding samples fast
//! [`Bands`] is the sparse form that is written, read, merged and queried. Samples are added to an
//! [`Accumulator`] instead: per cell a count of the zero bucket and two dense windows of counts,
//! one per sign, indexed by the bucket's magnitude, so adding a value is one increment at a
//! computed address (no search, no insertion). The paper's population (2155 times x 14 channels)
//! occupies about 660 buckets per cell after 2000 samples, spread over windows of about 2000
//! counts in all: a sorted list of that size took some 400 ns per insertion into the middle (a
//! search and a move of half the list), a window takes a few. A window grows (with some slack)
//! when a value falls outside it, which happens about `ln n` times per cell for `n` samples. Its
//! memory, 4 bytes per bucket between the smallest and the largest magnitude of each sign, is
//! bounded by the spread like the sparse form's. [`Accumulator::into_bands`] lists the non-zero
//! counts in key order, the same histogram whatever the order or grouping of the samples.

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
    /// Add `other`'s counts: one pass over both sorted lists.
    fn merge(&mut self, other: &Cell) {
        if other.buckets.is_empty() {
            return;
        }
        if self.buckets.is_empty() {
            self.buckets.clone_from(&other.buckets);
            return;
        }
        let (a, b) = (&self.buckets, &other.buckets);
        let mut merged = Vec::with_capacity(a.len() + b.len());
        let (mut i, mut j) = (0, 0);
        while i < a.len() && j < b.len() {
            match a[i].0.cmp(&b[j].0) {
                std::cmp::Ordering::Less => {
                    merged.push(a[i]);
                    i += 1;
                }
                std::cmp::Ordering::Greater => {
                    merged.push(b[j]);
                    j += 1;
                }
                std::cmp::Ordering::Equal => {
                    merged.push((a[i].0, a[i].1 + b[j].1));
                    i += 1;
                    j += 1;
                }
            }
        }
        merged.extend_from_slice(&a[i..]);
        merged.extend_from_slice(&b[j..]);
        self.buckets = merged;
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

/// Dense counts of the bucket magnitudes `lo .. lo + counts.len()` of one sign.
#[derive(Debug, Clone, Default)]
struct Window {
    lo: u32,
    counts: Vec<u32>,
}

impl Window {
    #[inline]
    fn add(&mut self, magnitude: u32) {
        match self
            .counts
            .get_mut(magnitude.wrapping_sub(self.lo) as usize)
        {
            Some(c) => *c += 1,
            None => self.grow_and_add(magnitude),
        }
    }

    #[cold]
    #[inline(never)]
    fn grow_and_add(&mut self, magnitude: u32) {
        self.include(magnitude, magnitude);
        self.counts[(magnitude - self.lo) as usize] += 1;
    }

    /// One past the largest magnitude held.
    fn hi(&self) -> u32 {
        self.lo + self.counts.len() as u32
    }

    /// Widen to hold the magnitudes `a..=b` (`1 <= a <= b`), with slack on the sides that grow.
    fn include(&mut self, a: u32, b: u32) {
        let slack = 8 + self.counts.len() as u32 / 4;
        let (lo, hi) = if self.counts.is_empty() {
            (a.saturating_sub(slack).max(1), b + 1 + slack)
        } else {
            let (lo, hi) = (self.lo, self.hi());
            let new_lo = if a < lo {
                a.saturating_sub(slack).max(1)
            } else {
                lo
            };
            let new_hi = if b >= hi { b + 1 + slack } else { hi };
            (new_lo, new_hi)
        };
        if (lo, hi) == (self.lo, self.hi()) {
            return;
        }
        let mut counts = vec![0; (hi - lo) as usize];
        if !self.counts.is_empty() {
            let at = (self.lo - lo) as usize;
            counts[at..at + self.counts.len()].copy_from_slice(&self.counts);
        }
        self.lo = lo;
        self.counts = counts;
    }

    /// Add `other`'s counts.
    fn absorb(&mut self, other: &Window) {
        let Some(first) = other.counts.iter().position(|&n| n > 0) else {
            return;
        };
        let last = other.counts.iter().rposition(|&n| n > 0).unwrap_or(first);
        let (a, b) = (other.lo + first as u32, other.lo + last as u32);
        self.include(a, b);
        let at = (a - self.lo) as usize;
        for (c, &n) in self.counts[at..]
            .iter_mut()
            .zip(&other.counts[first..=last])
        {
            *c += n;
        }
    }
}

/// One cell of an [`Accumulator`]: the zero bucket and a window per sign.
#[derive(Debug, Clone, Default)]
struct DenseCell {
    zero: u32,
    negative: Window,
    positive: Window,
}

impl DenseCell {
    /// The occupied buckets in increasing key order, as the sparse [`Cell`].
    fn to_cell(&self) -> Cell {
        let occupied = |w: &Window| w.counts.iter().filter(|&&n| n > 0).count();
        let mut buckets = Vec::with_capacity(
            occupied(&self.negative) + occupied(&self.positive) + usize::from(self.zero > 0),
        );
        let w = &self.negative;
        for (i, &n) in w.counts.iter().enumerate().rev() {
            if n > 0 {
                buckets.push((-((w.lo + i as u32) as i32), n));
            }
        }
        if self.zero > 0 {
            buckets.push((0, self.zero));
        }
        let w = &self.positive;
        for (i, &n) in w.counts.iter().enumerate() {
            if n > 0 {
                buckets.push(((w.lo + i as u32) as i32, n));
            }
        }
        Cell { buckets }
    }
}

impl DenseCell {
    #[inline]
    fn add(&mut self, k: i32) {
        match k.signum() {
            1 => self.positive.add(k.unsigned_abs()),
            -1 => self.negative.add(k.unsigned_abs()),
            _ => self.zero += 1,
        }
    }
}

/// Samples held back by an [`Accumulator`] before they are counted.
const BATCH: usize = 256;
/// Cells counted together when a batch is counted.
const CELL_BLOCK: usize = 16;

/// Histograms of `channels` quantities at `times` output times, in the form that adds samples
/// fast (see the module notes); [`into_bands`](Self::into_bands) gives the [`Bands`].
///
/// Samples are held back in batches of [`BATCH`] and counted [`CELL_BLOCK`] cells at a time,
/// every sample of the batch for those cells before the next cells: the windows of a block (about
/// 90 kB for the paper's population) then stay in cache while the batch is counted, instead of
/// being fetched from memory for each increment (the windows of all cells, some 170 MB, are far
/// larger than the caches). A cell's window spans about 90 cache lines, so a batch of 64 samples
/// still found most lines cold (counting took 10 % of the run at 2000 patients); 256 reuse them
/// (5 %), for 31 MB of held-back keys per worker. Before a block is counted its windows are read
/// once front to back, so that their lines arrive as a prefetched stream rather than one cache
/// miss per first touch.
#[derive(Debug, Clone)]
pub struct Accumulator {
    times: usize,
    channels: usize,
    samples: u64,
    cells: Vec<DenseCell>,
    /// Keys of the samples not counted yet, sample-major.
    pending: Vec<i32>,
}

impl Accumulator {
    /// Empty histograms.
    pub fn new(times: usize, channels: usize) -> Self {
        Self {
            times,
            channels,
            samples: 0,
            cells: vec![DenseCell::default(); times * channels],
            pending: Vec::new(),
        }
    }

    /// Add one sample's keys (`times x channels`, time-major, from [`key`]).
    ///
    /// # Panics
    /// If `keys` does not hold exactly one key per cell (a bug of the caller).
    pub fn add_sample(&mut self, keys: &[i32]) {
        assert_eq!(keys.len(), self.cells.len(), "one key per band cell");
        if self.pending.capacity() == 0 {
            self.pending.reserve_exact(BATCH * self.cells.len());
        }
        self.pending.extend_from_slice(keys);
        self.samples += 1;
        if self.pending.len() == BATCH * self.cells.len() {
            self.count_pending();
        }
    }

    /// Count the held-back samples.
    fn count_pending(&mut self) {
        let n = self.cells.len();
        if n == 0 {
            self.pending.clear();
            return;
        }
        for (block, cells) in self.cells.chunks_mut(CELL_BLOCK).enumerate() {
            let at = block * CELL_BLOCK;
            // Read the block's windows front to back first: the hardware prefetcher streams
            // them into the cache, where the counting below would miss on each line in turn.
            let mut touched = 0u32;
            for cell in cells.iter() {
                for w in [&cell.negative, &cell.positive] {
                    for line in w.counts.iter().step_by(16) {
                        touched = touched.wrapping_add(*line);
                    }
                }
            }
            std::hint::black_box(touched);
            for sample in self.pending.chunks_exact(n) {
                for (cell, &k) in cells.iter_mut().zip(&sample[at..]) {
                    cell.add(k);
                }
            }
        }
        self.pending.clear();
    }

    /// Add another accumulator of the same shape to this one.
    pub fn absorb(&mut self, mut other: Accumulator) -> Result<(), String> {
        if other.times != self.times || other.channels != self.channels {
            return Err(format!(
                "band shapes differ: {} x {} against {} x {}",
                other.times, other.channels, self.times, self.channels
            ));
        }
        self.count_pending();
        other.count_pending();
        for (a, b) in self.cells.iter_mut().zip(&other.cells) {
            a.zero += b.zero;
            a.negative.absorb(&b.negative);
            a.positive.absorb(&b.positive);
        }
        self.samples += other.samples;
        Ok(())
    }

    /// The sparse histograms (cell by cell, each window freed once listed).
    pub fn into_bands(mut self) -> Bands {
        self.count_pending();
        self.pending = Vec::new();
        // Into a fresh list (an in-place collect would shrink the cells' list by a copy).
        let mut cells = Vec::with_capacity(self.cells.len());
        cells.extend(self.cells.into_iter().map(|c| c.to_cell()));
        Bands {
            times: self.times,
            channels: self.channels,
            samples: self.samples,
            cells,
        }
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
        let mut bytes = Vec::new();
        for c in &self.cells {
            bytes.clear();
            bytes.extend_from_slice(&(c.buckets.len() as u32).to_le_bytes());
            for (k, n) in &c.buckets {
                bytes.extend_from_slice(&k.to_le_bytes());
                bytes.extend_from_slice(&n.to_le_bytes());
            }
            w.write_all(&bytes)?;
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
        let mut bytes = Vec::new();
        for _ in 0..cells_n {
            r.read_exact(&mut b4).map_err(|e| e.to_string())?;
            let len = u32::from_le_bytes(b4) as usize;
            if len > 1 << 20 {
                return Err("band file corrupt (bucket count)".into());
            }
            bytes.resize(8 * len, 0);
            r.read_exact(&mut bytes).map_err(|e| e.to_string())?;
            let word = |b: &[u8]| [b[0], b[1], b[2], b[3]];
            let buckets: Vec<(i32, u32)> = bytes
                .chunks_exact(8)
                .map(|b| {
                    (
                        i32::from_le_bytes(word(&b[..4])),
                        u32::from_le_bytes(word(&b[4..])),
                    )
                })
                .collect();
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
        let mut all = Accumulator::new(1, 1);
        let mut parts = [
            Accumulator::new(1, 1),
            Accumulator::new(1, 1),
            Accumulator::new(1, 1),
        ];
        for (i, &x) in xs.iter().enumerate() {
            all.add_sample(&[key(x)]);
            parts[i % 3].add_sample(&[key(x)]);
        }
        let parts = parts.map(Accumulator::into_bands);
        let all = all.into_bands();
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

    /// The accumulator's histogram is the sorted, counted list of the keys, whatever the
    /// grouping: values of both signs, exact zeros, tiny values and windows that grow on either
    /// side (the values arrive in an order that makes them widen many times).
    #[test]
    fn accumulated_histograms_are_the_counted_keys_in_any_grouping() {
        let n = 3000u64;
        let xs: Vec<[f64; 2]> = (0..n)
            .map(|i| {
                let t = ((i * 7919) % n) as f64 / n as f64;
                let wide = (t - 0.4) * 10f64.powi((i % 7) as i32 - 3);
                let zeros = if i % 5 == 0 { 0.0 } else { 100.0 + 50.0 * t };
                [wide, zeros]
            })
            .collect();
        let expected: Vec<Vec<(i32, u32)>> = (0..2)
            .map(|c| {
                let mut keys: Vec<i32> = xs.iter().map(|x| key(x[c])).collect();
                keys.sort_unstable();
                let mut counted: Vec<(i32, u32)> = Vec::new();
                for k in keys {
                    match counted.last_mut() {
                        Some(last) if last.0 == k => last.1 += 1,
                        _ => counted.push((k, 1)),
                    }
                }
                counted
            })
            .collect();
        let sample = |x: &[f64; 2]| [key(x[0]), key(x[1])];
        let mut whole = Accumulator::new(1, 2);
        for x in &xs {
            whole.add_sample(&sample(x));
        }
        let whole = whole.into_bands();
        assert_eq!(whole.samples, n);
        for (c, want) in expected.iter().enumerate() {
            assert_eq!(&whole.cells[c].buckets, want, "channel {c}");
        }
        // Accumulators absorbed into one another, and sparse histograms merged, in two groupings.
        let mut first = Accumulator::new(1, 2);
        let mut second = Accumulator::new(1, 2);
        for (i, x) in xs.iter().enumerate() {
            if i % 3 == 1 { &mut second } else { &mut first }.add_sample(&sample(x));
        }
        let mut absorbed = second.clone();
        absorbed.absorb(first.clone()).unwrap();
        assert_eq!(absorbed.into_bands(), whole);
        let mut merged = first.into_bands();
        merged.merge(&second.into_bands()).unwrap();
        assert_eq!(merged, whole);
        assert!(Accumulator::new(2, 2)
            .absorb(Accumulator::new(1, 2))
            .is_err());
    }
}
