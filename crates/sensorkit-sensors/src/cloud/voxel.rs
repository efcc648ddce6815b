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
/// The cells are found by sorting rather than hashing. With the cloud's key box
/// `[x₀, x₁] × [y₀, y₁] × [z₀, z₁]` (from the extreme coordinates, as `⌊·⌋` is monotonic), a
/// cell's key is one multiply-add per axis, `k = ((x − x₀)·n_y + (y − y₀))·n_z + (z − z₀)`,
/// and each point becomes the word `k·2^b + i` (`i` its index, `b` the bits of the largest
/// index). An LSD radix sort over only the bits of `k` that vary is stable, so each cell's
/// points stay in input order and its sums (f64) are those of a pass in input order, to the
/// bit. One linear pass then averages each run of equal keys, and a last radix sort by each
/// cell's first point gives the first-met order.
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
    if points.len() > u32::MAX as usize {
        return Err(sensorkit_core::Error::invalid(format!("{} points are more than 2^32", points.len())));
    }
    let in_range = |key: &[i64; 3]| key.iter().all(|k| (-LIMIT..LIMIT).contains(k));
    // The key box: ⌊·⌋ of the extreme coordinates, as ⌊·⌋ is monotonic. Points without a key
    // (non-finite, or beyond ±2⁶² cells) are skipped.
    let Some(mut bounds) = key_box(points.iter().filter(|p| p.iter().all(|v| v.is_finite())), inv) else {
        return Ok(Vec::new());
    };
    if !bounds.is_some_and(|(k0, k1)| in_range(&k0) && in_range(&k1)) {
        // Some point is far: name the first one with a key out of range, in input order.
        if let Some(p) = points.iter().find(|p| voxel_key(p, inv).is_some_and(|key| !in_range(&key))) {
            return Err(sensorkit_core::Error::invalid(format!(
                "point {p:?} is more than 2^20 voxels of {leaf} m from the origin; use a larger leaf"
            )));
        }
        bounds = key_box(points.iter().filter(|p| voxel_key(p, inv).is_some()), inv).flatten();
    }
    let Some((k0, k1)) = bounds else {
        return Ok(Vec::new());
    };
    // Extents of at most 2²¹ cells per axis: the key needs at most 63 bits.
    let n = [1 + k1[0] - k0[0], 1 + k1[1] - k0[1], 1 + k1[2] - k0[2]].map(|v| v as u64);
    let key_bits = 64 - (n[0] * n[1] * n[2] - 1).leading_zeros();
    let index_bits = 64 - (points.len() as u64).leading_zeros();
    let cells = if key_bits + index_bits <= 64 {
        let mut words: Vec<u64> = Vec::with_capacity(points.len());
        for (i, p) in points.iter().enumerate() {
            if let Some(key) = voxel_key(p, inv) {
                let k = ((key[0] - k0[0]) as u64 * n[1] + (key[1] - k0[1]) as u64) * n[2] + (key[2] - k0[2]) as u64;
                words.push((k << index_bits) | i as u64);
            }
        }
        radix_sort(&mut words, index_bits, key_bits);
        let index_mask = (1u64 << index_bits) - 1;
        average_runs(points, words.iter().map(|&w| (w >> index_bits, (w & index_mask) as usize)))
    } else {
        // A cloud wider than the packed word (kilometres of 2 cm cells): sort (key, index) pairs.
        let mut pairs: Vec<(u64, u32)> = Vec::with_capacity(points.len());
        for (i, p) in points.iter().enumerate() {
            if let Some(key) = voxel_key(p, inv) {
                let k = ((key[0] - k0[0]) as u64 * n[1] + (key[1] - k0[1]) as u64) * n[2] + (key[2] - k0[2]) as u64;
                pairs.push((k, i as u32));
            }
        }
        pairs.sort_unstable();
        average_runs(points, pairs.iter().map(|&(k, i)| (k, i as usize)))
    };
    // First-met order: sort the cells by their first point (distinct indices, below 2^32).
    let mut order: Vec<u64> =
        cells.iter().enumerate().map(|(c, (first, _))| (*first as u64) << 32 | c as u64).collect();
    radix_sort(&mut order, 32, index_bits);
    Ok(order.iter().map(|&w| cells[(w & 0xFFFF_FFFF) as usize].1).collect())
}

/// The voxels of the lowest and highest coordinates of `points` (each axis on its own): `None`
/// without a point, `Some(None)` when one of the two has no key.
type KeyBox = Option<([i64; 3], [i64; 3])>;
fn key_box<'a>(points: impl Iterator<Item = &'a [f32; 3]>, inv_leaf: f64) -> Option<KeyBox> {
    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    let mut any = false;
    for p in points {
        any = true;
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    any.then(|| voxel_key(&lo, inv_leaf).zip(voxel_key(&hi, inv_leaf)))
}

/// The centroid of each run of equal keys in `(key, point index)` pairs sorted by key (indices
/// ascending within a run), with the run's first index.
fn average_runs(points: &[[f32; 3]], sorted: impl Iterator<Item = (u64, usize)>) -> Vec<(usize, [f32; 3])> {
    let mut cells = Vec::new();
    let mut run: Option<(u64, usize, [f64; 4])> = None;
    let centroid = |a: [f64; 4]| [(a[0] / a[3]) as f32, (a[1] / a[3]) as f32, (a[2] / a[3]) as f32];
    for (key, i) in sorted {
        let p = points[i];
        match &mut run {
            Some((k, _, acc)) if *k == key => {
                acc[0] += f64::from(p[0]);
                acc[1] += f64::from(p[1]);
                acc[2] += f64::from(p[2]);
                acc[3] += 1.0;
            }
            _ => {
                if let Some((_, first, acc)) = run {
                    cells.push((first, centroid(acc)));
                }
                run = Some((key, i, [f64::from(p[0]), f64::from(p[1]), f64::from(p[2]), 1.0]));
            }
        }
    }
    if let Some((_, first, acc)) = run {
        cells.push((first, centroid(acc)));
    }
    cells
}

/// Stable LSD radix sort of `words` by their bits `shift .. shift + bits`, in passes of at most
/// 11 bits (a 2048-bucket histogram stays in L1); a pass whose digit is the same for every word
/// is skipped.
fn radix_sort(words: &mut Vec<u64>, shift: u32, bits: u32) {
    if words.len() < 2 || bits == 0 {
        return;
    }
    let passes = bits.div_ceil(11);
    let width = bits.div_ceil(passes);
    let mask = (1u64 << width) - 1;
    let mut counts = vec![[0u32; 1 << 11]; passes as usize];
    for &w in words.iter() {
        for (p, c) in counts.iter_mut().enumerate() {
            c[((w >> (shift + p as u32 * width)) & mask) as usize] += 1;
        }
    }
    let mut other = vec![0u64; words.len()];
    for (p, c) in counts.iter_mut().enumerate() {
        if c.iter().any(|&n| n as usize == words.len()) {
            continue;
        }
        let mut offset = 0u32;
        for n in c.iter_mut() {
            let here = *n;
            *n = offset;
            offset += here;
        }
        let s = shift + p as u32 * width;
        for &w in words.iter() {
            let d = ((w >> s) & mask) as usize;
            other[c[d] as usize] = w;
            c[d] += 1;
        }
        std::mem::swap(words, &mut other);
    }
}
