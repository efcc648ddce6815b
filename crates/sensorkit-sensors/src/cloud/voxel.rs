//! Voxel-grid downsampling, and the voxel hash table it shares with connectivity.

use sensorkit_core::error::{ensure_positive, Result};

/// An open-addressing hash table from voxel keys to dense slot numbers, in insertion order.
pub(crate) struct VoxelTable {
    keys: Vec<[i64; 3]>,
    table: Vec<u32>,
    mask: usize,
    bits: u32,
}

const EMPTY: u32 = u32::MAX;

impl VoxelTable {
    /// A table for up to `capacity` distinct voxels.
    pub(crate) fn with_capacity(capacity: usize) -> Self {
        let size = (capacity.max(8) * 2).next_power_of_two();
        VoxelTable {
            keys: Vec::with_capacity(capacity),
            table: vec![EMPTY; size],
            mask: size - 1,
            bits: size.trailing_zeros(),
        }
    }

    fn hash(&self, key: &[i64; 3]) -> usize {
        let h = (key[0] as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ (key[1] as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F).rotate_left(21)
            ^ (key[2] as u64).wrapping_mul(0x1656_67B1_9E37_79F9).rotate_left(42);
        // Multiplicative hashing: the high bits are the well-mixed ones.
        (h.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> (64 - self.bits)) as usize
    }

    /// The slot of `key`, inserting it when new.
    pub(crate) fn slot(&mut self, key: [i64; 3]) -> usize {
        let mut i = self.hash(&key);
        loop {
            let s = self.table[i];
            if s == EMPTY {
                if self.keys.len() * 2 >= self.table.len() {
                    self.grow();
                    return self.slot(key);
                }
                self.table[i] = self.keys.len() as u32;
                self.keys.push(key);
                return self.keys.len() - 1;
            }
            if self.keys[s as usize] == key {
                return s as usize;
            }
            i = (i + 1) & self.mask;
        }
    }

    /// The slot of `key` when present.
    pub(crate) fn get(&self, key: &[i64; 3]) -> Option<usize> {
        let mut i = self.hash(key);
        loop {
            let s = self.table[i];
            if s == EMPTY {
                return None;
            }
            if self.keys[s as usize] == *key {
                return Some(s as usize);
            }
            i = (i + 1) & self.mask;
        }
    }

    /// The keys in slot order.
    pub(crate) fn keys(&self) -> &[[i64; 3]] {
        &self.keys
    }

    fn grow(&mut self) {
        let size = self.table.len() * 2;
        self.table = vec![EMPTY; size];
        self.mask = size - 1;
        self.bits = size.trailing_zeros();
        for (s, key) in self.keys.iter().enumerate() {
            let mut i = self.hash(key);
            while self.table[i] != EMPTY {
                i = (i + 1) & self.mask;
            }
            self.table[i] = s as u32;
        }
    }
}

/// The voxel of a point, `⌊p / leaf⌋` per axis; `None` for non-finite points or beyond ±2⁶².
pub(crate) fn voxel_key(p: &[f32; 3], inv_leaf: f64) -> Option<[i64; 3]> {
    let mut key = [0i64; 3];
    for k in 0..3 {
        let v = f64::from(p[k]) * inv_leaf;
        if !(v.abs() < 4.6e18) {
            return None;
        }
        // ⌊v⌋ without a libm call: truncate, then step down for negative non-integers.
        let t = v as i64;
        key[k] = if (t as f64) > v { t - 1 } else { t };
    }
    Some(key)
}

/// Voxel-grid downsampling: one point per occupied cube of side `leaf` (m), the centroid of
/// the points in it (as PCL's `VoxelGrid`).
///
/// Cells are `⌊x/leaf⌋, ⌊y/leaf⌋, ⌊z/leaf⌋`; non-finite points are skipped. The output is in
/// the order in which the cells are first met, so it is deterministic. Errors unless `leaf`
/// is finite and > 0, and when a point lies more than 2²⁰ cells from the origin (21 km for
/// 2 cm cells): use a larger leaf.
///
/// No hashing per point: each point's cell, taken relative to the cloud's bounding box, is
/// packed with the point's index into one `u64` (cell in the high bits), and a stable LSD radix
/// sort on the cell bits alone (11-bit digits, only as many passes as the box needs: three for a
/// room at 2 cm) groups the points of a cell in their input order. Each run is summed in that
/// order (in f64), so every centroid is bit for bit the one a map of cells gives, and the runs
/// are emitted by their first point. A cloud too large for one word (cell and index bits over
/// 64) is sorted by pairs instead.
///
/// ```
/// use sensorkit::cloud::voxel_downsample;
/// let pts = vec![[0.001, 0.0, 0.0], [0.009, 0.0, 0.0], [0.5, 0.5, 0.5]];
/// let out = voxel_downsample(&pts, 0.02)?;
/// assert_eq!(out.len(), 2);
/// assert!((out[0][0] - 0.005).abs() < 1e-7);
/// # Ok::<(), sensorkit::Error>(())
/// ```
pub fn voxel_downsample(points: &[[f32; 3]], leaf: f64) -> Result<Vec<[f32; 3]>> {
    ensure_positive(leaf, "voxel leaf size")?;
    let inv = 1.0 / leaf;
    const LIMIT: i64 = 1 << 20;
    // Pass 1: the bounding box of the cells, and the range check.
    let (mut lo, mut hi) = ([i64::MAX; 3], [i64::MIN; 3]);
    let mut valid = 0usize;
    for p in points {
        let Some(key) = voxel_key(p, inv) else { continue };
        if key.iter().any(|&k| !(-LIMIT..LIMIT).contains(&k)) {
            return Err(sensorkit_core::Error::invalid(format!(
                "point {p:?} is more than 2^20 voxels of {leaf} m from the origin; use a larger leaf"
            )));
        }
        for k in 0..3 {
            lo[k] = lo[k].min(key[k]);
            hi[k] = hi[k].max(key[k]);
        }
        valid += 1;
    }
    if valid == 0 {
        return Ok(Vec::new());
    }
    // Bits per axis of the cell relative to the box (≤ 21 each), and of the point index.
    let axis_bits = |k: usize| 64 - ((hi[k] - lo[k]) as u64).leading_zeros();
    let bits = [axis_bits(0), axis_bits(1), axis_bits(2)];
    let cell_bits = bits[0] + bits[1] + bits[2];
    let index_bits = 64 - (points.len() as u64).leading_zeros();
    let cell_of = |key: [i64; 3]| -> u64 {
        let [x, y, z] = [0, 1, 2].map(|k| (key[k] - lo[k]) as u64);
        (((x << bits[1]) | y) << bits[2]) | z
    };
    let mut runs: Vec<(u32, [f32; 3])> = Vec::new();
    if cell_bits + index_bits <= 64 {
        let mut words: Vec<u64> = Vec::with_capacity(valid);
        for (i, p) in points.iter().enumerate() {
            if let Some(key) = voxel_key(p, inv) {
                words.push((cell_of(key) << index_bits) | i as u64);
            }
        }
        radix_sort_bits(&mut words, index_bits, cell_bits);
        let mask = (1u64 << index_bits) - 1;
        sum_runs(words.len(), |j| (words[j] >> index_bits, (words[j] & mask) as usize), points, &mut runs);
    } else {
        let mut pairs: Vec<(u64, u32)> = Vec::with_capacity(valid);
        for (i, p) in points.iter().enumerate() {
            if let Some(key) = voxel_key(p, inv) {
                pairs.push((cell_of(key), i as u32));
            }
        }
        pairs.sort_unstable();
        sum_runs(pairs.len(), |j| (pairs[j].0, pairs[j].1 as usize), points, &mut runs);
    }
    // Emit the cells in the order of their first points.
    let mut by_first = vec![u32::MAX; points.len()];
    for (r, (first, _)) in runs.iter().enumerate() {
        by_first[*first as usize] = r as u32;
    }
    Ok(by_first.iter().filter(|&&r| r != u32::MAX).map(|&r| runs[r as usize].1).collect())
}

/// Sums the runs of equal cells of a sorted sequence (`at(j)` = cell and point index of the
/// j-th entry) into `(first point index, centroid)`, in point order within each run.
fn sum_runs(len: usize, at: impl Fn(usize) -> (u64, usize), points: &[[f32; 3]], runs: &mut Vec<(u32, [f32; 3])>) {
    let mut j = 0;
    while j < len {
        let (cell, first) = at(j);
        let mut acc = [0.0f64; 4];
        while j < len {
            let (c, i) = at(j);
            if c != cell {
                break;
            }
            let p = &points[i];
            acc[0] += f64::from(p[0]);
            acc[1] += f64::from(p[1]);
            acc[2] += f64::from(p[2]);
            acc[3] += 1.0;
            j += 1;
        }
        runs.push((first as u32, [(acc[0] / acc[3]) as f32, (acc[1] / acc[3]) as f32, (acc[2] / acc[3]) as f32]));
    }
}

/// Stable LSD radix sort of `words` on bits `from .. from + count`, 11 bits a pass; the bits
/// below `from` (the point index) ride along, and, being in input order, stay in order.
fn radix_sort_bits(words: &mut Vec<u64>, from: u32, count: u32) {
    const DIGIT: u32 = 11;
    const BUCKETS: usize = 1 << DIGIT;
    let passes = count.div_ceil(DIGIT) as usize;
    // All histograms in one pass over the data.
    let mut hist = vec![[0usize; BUCKETS]; passes];
    for &w in words.iter() {
        for (p, h) in hist.iter_mut().enumerate() {
            h[((w >> (from + p as u32 * DIGIT)) as usize) & (BUCKETS - 1)] += 1;
        }
    }
    let mut scratch = vec![0u64; words.len()];
    for (p, h) in hist.iter_mut().enumerate() {
        // A digit that is the same for every word moves nothing.
        if h.contains(&words.len()) {
            continue;
        }
        let mut sum = 0;
        for c in h.iter_mut() {
            let n = *c;
            *c = sum;
            sum += n;
        }
        let shift = from + p as u32 * DIGIT;
        for &w in words.iter() {
            let b = ((w >> shift) as usize) & (BUCKETS - 1);
            scratch[h[b]] = w;
            h[b] += 1;
        }
        std::mem::swap(words, &mut scratch);
    }
}
