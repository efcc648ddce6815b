//! Descriptor matching: brute-force nearest neighbours with Lowe's ratio test.
//!
//! For each descriptor of the first set, the two nearest of the second set (L2 for SIFT,
//! Hamming for binary descriptors such as ORB) are found; the match is kept when
//! `d₁ < ratio · d₂` (OpenCV's `knnMatch(k = 2)` followed by the usual test). Matches come back
//! best (smallest distance) first.

use sensorkit_core::error::{Error, Result};

/// One accepted match.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DescriptorMatch {
    /// Index in the first set.
    pub query: usize,
    /// Index in the second set.
    pub train: usize,
    /// Distance between the two descriptors (L2 or Hamming).
    pub distance: f32,
}

fn check_ratio(ratio: f64) -> Result<()> {
    if !(ratio > 0.0 && ratio <= 1.0) {
        return Err(Error::invalid(format!("ratio {ratio} must be in (0, 1]")));
    }
    Ok(())
}

fn ratio_match<T>(a: &[T], b: &[T], ratio: f64, dist: impl Fn(&T, &T) -> f32) -> Result<Vec<DescriptorMatch>> {
    check_ratio(ratio)?;
    let mut out = Vec::new();
    if b.len() < 2 {
        return Ok(out);
    }
    for (i, da) in a.iter().enumerate() {
        let (mut best, mut second, mut best_j) = (f32::INFINITY, f32::INFINITY, 0);
        for (j, db) in b.iter().enumerate() {
            let d = dist(da, db);
            if d < best {
                second = best;
                best = d;
                best_j = j;
            } else if d < second {
                second = d;
            }
        }
        if f64::from(best) < ratio * f64::from(second) {
            out.push(DescriptorMatch { query: i, train: best_j, distance: best });
        }
    }
    out.sort_by(|x, y| x.distance.total_cmp(&y.distance).then(x.query.cmp(&y.query)));
    Ok(out)
}

/// Ratio-test matches of SIFT descriptors (Euclidean distance).
///
/// # Errors
/// `InvalidInput` when `ratio` is outside (0, 1].
pub fn match_float_descriptors(a: &[[f32; 128]], b: &[[f32; 128]], ratio: f64) -> Result<Vec<DescriptorMatch>> {
    ratio_match(a, b, ratio, |x, y| x.iter().zip(y).map(|(p, q)| (p - q) * (p - q)).sum::<f32>().sqrt())
}

/// Ratio-test matches of 256-bit binary descriptors (Hamming distance).
///
/// # Errors
/// `InvalidInput` when `ratio` is outside (0, 1].
pub fn match_binary_descriptors(a: &[[u8; 32]], b: &[[u8; 32]], ratio: f64) -> Result<Vec<DescriptorMatch>> {
    ratio_match(a, b, ratio, |x, y| hamming(x, y) as f32)
}

/// The number of differing bits.
pub fn hamming(a: &[u8; 32], b: &[u8; 32]) -> u32 {
    a.chunks_exact(8)
        .zip(b.chunks_exact(8))
        .map(|(p, q)| {
            let (mut x, mut y) = ([0u8; 8], [0u8; 8]);
            x.copy_from_slice(p);
            y.copy_from_slice(q);
            (u64::from_le_bytes(x) ^ u64::from_le_bytes(y)).count_ones()
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ratio_test_keeps_distinct_nearest_neighbours_only() {
        let mut a = [[0.0f32; 128]; 2];
        a[0][0] = 10.0;
        a[1][1] = 10.0;
        let mut b = [[0.0f32; 128]; 3];
        b[0][0] = 9.0; // 1 from a[0]
        b[1][1] = 9.5; // 0.5 from a[1]
        b[2][1] = 10.4; // 0.4 from a[1]: ambiguous with b[1]
        let m = match_float_descriptors(&a, &b, 0.75).unwrap();
        assert_eq!(m.len(), 1);
        assert_eq!((m[0].query, m[0].train), (0, 0));
        assert!((m[0].distance - 1.0).abs() < 1e-6);
        assert!(match_float_descriptors(&a, &b, 1.5).is_err());
    }

    #[test]
    fn hamming_counts_differing_bits() {
        let mut a = [0u8; 32];
        let b = [0u8; 32];
        a[0] = 0b1011;
        a[31] = 0x80;
        assert_eq!(hamming(&a, &b), 4);
        let m = match_binary_descriptors(&[a], &[b, [0xff; 32]], 0.75).unwrap();
        assert_eq!(m.len(), 1);
        assert_eq!(m[0].distance, 4.0);
    }
}
