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
    // Cells are packed in 21 bits per axis. The table holds only slot numbers (4 bytes each, so it
    // stays in cache); the packed key sits beside the cell's sums, which a hit reads anyway.
    const BIAS: i64 = 1 << 20;
    let mut size = (points.len() / 2).max(16).next_power_of_two();
    let mut table: Vec<u32> = vec![EMPTY; size];
    let mut bits = size.trailing_zeros();
    let hash = |k: u64, bits: u32| (k.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> (64 - bits)) as usize;
    let mut cells: Vec<(u64, [f64; 4])> = Vec::with_capacity(points.len() / 4);
    let mut last = (u64::MAX, 0usize);
    for p in points {
        let Some(key) = voxel_key(p, inv) else { continue };
        if key.iter().any(|&k| !(-BIAS..BIAS).contains(&k)) {
            return Err(sensorkit_core::Error::invalid(format!(
                "point {p:?} is more than 2^20 voxels of {leaf} m from the origin; use a larger leaf"
            )));
        }
        let packed = (((key[0] + BIAS) as u64) << 42) | (((key[1] + BIAS) as u64) << 21) | ((key[2] + BIAS) as u64);
        let s = if packed == last.0 {
            last.1
        } else {
            let mut i = hash(packed, bits);
            let mask = size - 1;
            let s = loop {
                let s = table[i];
                if s == EMPTY {
                    let s = cells.len();
                    table[i] = s as u32;
                    cells.push((packed, [0.0; 4]));
                    break s;
                }
                if cells[s as usize].0 == packed {
                    break s as usize;
                }
                i = (i + 1) & mask;
            };
            if cells.len() * 2 > size {
                size *= 2;
                bits += 1;
                table = vec![EMPTY; size];
                for (slot, cell) in cells.iter().enumerate() {
                    let mut i = hash(cell.0, bits);
                    while table[i] != EMPTY {
                        i = (i + 1) & (size - 1);
                    }
                    table[i] = slot as u32;
                }
            }
            s
        };
        last = (packed, s);
        let acc = &mut cells[s].1;
        acc[0] += f64::from(p[0]);
        acc[1] += f64::from(p[1]);
        acc[2] += f64::from(p[2]);
        acc[3] += 1.0;
    }
    Ok(cells.iter().map(|(_, a)| [(a[0] / a[3]) as f32, (a[1] / a[3]) as f32, (a[2] / a[3]) as f32]).collect())
}
