//! The best rigid alignment of two planar point sets (Umeyama 1991 / Horn, without scale).

use sensorkit_core::geometry::{Point2, Pose2};

/// The pose `reference_from_estimate` minimizing `Σ ‖qᵢ − (R pᵢ + t)‖²` over pairs
/// `(pᵢ estimate, qᵢ reference)`:
///
/// ```text
/// p̄, q̄ the centroids,  θ = atan2(Σ p'ᵢ × q'ᵢ, Σ p'ᵢ · q'ᵢ)  (p' = p − p̄, q' = q − q̄),  t = q̄ − R(θ) p̄
/// ```
///
/// This is Umeyama's SVD solution specialised to 2D (the 2×2 rotation that maximizes
/// `tr(Rᵀ Σ q' p'ᵀ)`). `None` for fewer than 2 pairs, or when the points are all equal
/// (the rotation is undetermined).
pub fn align_se2(estimate: &[Point2], reference: &[Point2]) -> Option<Pose2> {
    let n = estimate.len();
    if n < 2 || reference.len() != n {
        return None;
    }
    let pc = estimate.iter().fold(nalgebra::Vector2::zeros(), |a, p| a + p.coords) / n as f64;
    let qc = reference.iter().fold(nalgebra::Vector2::zeros(), |a, q| a + q.coords) / n as f64;
    let (mut cross, mut dot) = (0.0, 0.0);
    for (p, q) in estimate.iter().zip(reference) {
        let (a, b) = (p.coords - pc, q.coords - qc);
        cross += a.x * b.y - a.y * b.x;
        dot += a.x * b.x + a.y * b.y;
    }
    if !(cross.hypot(dot) > 0.0) {
        return None;
    }
    let theta = cross.atan2(dot);
    let (s, c) = theta.sin_cos();
    let t = qc - nalgebra::Vector2::new(c * pc.x - s * pc.y, s * pc.x + c * pc.y);
    Some(Pose2::new(t.x, t.y, theta))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alignment_recovers_a_known_rigid_transform() {
        let est: Vec<Point2> =
            [(0.0, 0.0), (1.0, 0.0), (2.0, 1.0), (0.5, 3.0)].iter().map(|&(x, y)| Point2::new(x, y)).collect();
        let truth = Pose2::new(3.0, -1.0, 2.5);
        let reference: Vec<Point2> = est.iter().map(|p| truth.transform_point(p)).collect();
        let a = align_se2(&est, &reference).unwrap();
        assert!((a.x - 3.0).abs() < 1e-12 && (a.y + 1.0).abs() < 1e-12 && (a.theta - 2.5).abs() < 1e-12);
        assert!(align_se2(&est[..1], &reference[..1]).is_none());
        assert!(align_se2(&[Point2::origin(); 3], &[Point2::origin(); 3]).is_none());
    }
}
