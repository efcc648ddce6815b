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

/// Cells are packed in 21 bits per axis around this bias.
const BIAS: i64 = 1 << 20;

/// `⌊v · inv⌋ + 2²⁰` of every coordinate in `flat`, or `u32::MAX` where `v · inv` is not in
/// `[-2²⁰, 2²⁰)` (non-finite values included); the same cells as [`voxel_key`].
///
/// Branch-free so that it runs in vector lanes: with `M = 1.5·2⁵²`, `m = v + M` lies in `[2⁵², 2⁵³)`
/// for `|v| < 2⁵¹`, where the spacing of doubles is 1, so `m` is `M + round(v)` exactly,
/// `round(v) = bits(m) − bits(M)` and `r = m − M` is `round(v)` as a double; then
/// `⌊v⌋ = round(v) − [r > v]`.
pub(super) fn cell_coords(flat: &[f32], inv: f64, out: &mut [u32]) {
    const M: f64 = 6_755_399_441_055_744.0;
    let lim = BIAS as f64;
    for (x, o) in flat.iter().zip(out.iter_mut()) {
        let v = f64::from(*x) * inv;
        let inside = v >= -lim && v < lim;
        let m = v + M;
        let rounded = (m.to_bits() as i64).wrapping_sub(M.to_bits() as i64);
        let floor = rounded - i64::from((m - M) > v);
        *o = if inside { (floor + BIAS) as u32 } else { u32::MAX };
    }
}

/// The table index of a packed cell: a hash of its 4 × 4 × 4 block, whose low 6 bits are
/// XOR-ed with the cell's place in the block (bits of x, y, z interleaved). The 64 cells of a
/// block thus share 256 bytes of the table, so the neighbours of the last cells, which a scan
/// meets next, are mostly in cache.
fn block_index(key: u64, bits: u32) -> usize {
    const M21: u64 = (1 << 21) - 1;
    let (x, y, z) = (key >> 42, (key >> 21) & M21, key & M21);
    let block = ((x >> 2) << 42) | ((y >> 2) << 21) | (z >> 2);
    let mut local = 0u64;
    for b in 0..2 {
        local |= (((x >> b) & 1) << (3 * b + 2)) | (((y >> b) & 1) << (3 * b + 1)) | (((z >> b) & 1) << (3 * b));
    }
    ((block.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> (64 - bits)) ^ local) as usize
}

/// Probe step of the open addressing: odd, so that a probe sequence visits every slot of the
/// power-of-two table, and past the 64 slots of a block.
const PROBE_STEP: usize = 65;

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
    // The table holds slot numbers (4 bytes each); a slot's packed key and its sums
    // (x, y, z, count, in f64 and point order) sit in dense arrays in first-met order.
    // One table slot per point or more (at most half are ever filled), so probes seldom collide;
    // the dense arrays reserve for a cell per two points (a dense scan has fewer; the sparse
    // rings of a Velodyne at 2 cm have about one per point, and then they grow).
    let mut size = points.len().max(64).next_power_of_two();
    let mut bits = size.trailing_zeros();
    let mut table: Vec<u32> = vec![EMPTY; size];
    let mut keys: Vec<u64> = Vec::with_capacity(points.len() / 2);
    let mut sums: Vec<[f64; 4]> = Vec::with_capacity(points.len() / 2);
    // Coordinates go through the lane pass in chunks that stay in the L1 cache.
    const CHUNK: usize = 512;
    let mut coords = [0u32; 3 * CHUNK];
    let (mut last, mut last_slot) = (u64::MAX, 0usize);
    for chunk in points.chunks(CHUNK) {
        let flat = chunk.as_flattened();
        cell_coords(flat, inv, &mut coords[..flat.len()]);
        for (p, c) in chunk.iter().zip(coords.chunks_exact(3)) {
            if c.contains(&u32::MAX) {
                // Non-finite or beyond ±2⁶² cells: skipped; otherwise out of the packed range.
                if voxel_key(p, inv).is_none() {
                    continue;
                }
                return Err(sensorkit_core::Error::invalid(format!(
                    "point {p:?} is more than 2^20 voxels of {leaf} m from the origin; use a larger leaf"
                )));
            }
            let key = (u64::from(c[0]) << 42) | (u64::from(c[1]) << 21) | u64::from(c[2]);
            if key != last {
                // Consecutive points of a scan often share a cell: look up once per run.
                let mask = size - 1;
                let mut i = block_index(key, bits);
                last_slot = loop {
                    let s = table[i];
                    if s == EMPTY {
                        table[i] = keys.len() as u32;
                        keys.push(key);
                        sums.push([0.0; 4]);
                        break keys.len() - 1;
                    }
                    if keys[s as usize] == key {
                        break s as usize;
                    }
                    i = (i + PROBE_STEP) & mask;
                };
                last = key;
                if keys.len() * 2 > size {
                    size *= 2;
                    bits += 1;
                    table = vec![EMPTY; size];
                    for (slot, &k) in keys.iter().enumerate() {
                        let mut i = block_index(k, bits);
                        while table[i] != EMPTY {
                            i = (i + PROBE_STEP) & (size - 1);
                        }
                        table[i] = slot as u32;
                    }
                }
            }
            let acc = &mut sums[last_slot];
            acc[0] += f64::from(p[0]);
            acc[1] += f64::from(p[1]);
            acc[2] += f64::from(p[2]);
            acc[3] += 1.0;
        }
    }
    Ok(sums.iter().map(|a| [(a[0] / a[3]) as f32, (a[1] / a[3]) as f32, (a[2] / a[3]) as f32]).collect())
}
