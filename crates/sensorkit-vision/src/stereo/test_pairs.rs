//! Synthetic pairs and naive reference costs for the matcher tests.

use crate::Image;
use rand::{Rng, SeedableRng};

/// A seeded random texture (lightly smoothed) and the same texture shifted by `d` pixels:
/// `left(x, y) = right(x − d, y)`.
pub(crate) fn shifted_pair(w: usize, h: usize, d: usize, seed: u64) -> (Image<u8>, Image<u8>) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let tw = w + d + 2;
    let raw: Vec<u8> = (0..tw * h).map(|_| rng.random()).collect();
    let tex = |x: usize, y: usize| {
        let a = u16::from(raw[y * tw + x]);
        let b = u16::from(raw[y * tw + x + 1]);
        ((a + b) / 2) as u8
    };
    let right = Image::from_fn(w, h, |x, y| tex(x + d, y));
    let left = Image::from_fn(w, h, tex);
    (left, right)
}

/// Σ over the (2r+1)² window of the Hamming distance of census codes at (x + i, y + j) and
/// (x + i − d, y + j).
pub(crate) fn naive_window_cost(cl: &Image<u32>, cr: &Image<u32>, x: usize, y: usize, d: usize, r: usize) -> i64 {
    let mut s = 0i64;
    for j in 0..=2 * r {
        for i in 0..=2 * r {
            let (xx, yy) = (x + i - r, y + j - r);
            let a = cl.get(xx, yy).unwrap_or(0);
            let b = cr.get(xx - d, yy).unwrap_or(0);
            s += i64::from((a ^ b).count_ones());
        }
    }
    s
}
