//! Corners at the intersections of adjacent extracted lines, with covariance, as point landmarks.
//!
//! ```text
//! A p = b,  A = [n₁ᵀ; n₂ᵀ],  b = (ρ₁, ρ₂)          (nₖ = (cos αₖ, sin αₖ), tₖ = (−sin αₖ, cos αₖ))
//! ∂p/∂ρₖ = A⁻¹ eₖ,   ∂p/∂αₖ = −(tₖ·p) A⁻¹ eₖ,   C_p = J₁ Σ₁ J₁ᵀ + J₂ Σ₂ J₂ᵀ
//! ```

use super::lines::{extract_lines, LineExtraction, LineExtractionParams, LineSegment};
use nalgebra::{Matrix2, Vector2};
use sensorkit_core::geometry::{Line2, Point2, Segment2};
use sensorkit_core::scan::LaserScan;

/// Corner detection options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CornerParams {
    /// Smallest angle between the two lines (rad). Default 30°.
    pub min_angle: f64,
    /// Largest distance from the intersection to the facing endpoint of each segment (m).
    /// Default 0.3 m.
    pub max_gap: f64,
}

impl Default for CornerParams {
    fn default() -> Self {
        CornerParams { min_angle: 30f64.to_radians(), max_gap: 0.3 }
    }
}

/// A corner with its covariance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Corner {
    /// The intersection point (m).
    pub point: Point2,
    /// Its 2×2 covariance (m²).
    pub cov: Matrix2<f64>,
    /// Indices of the two segments in the extraction (in scan order).
    pub segments: (usize, usize),
}

/// The intersection of two lines and its Jacobians ∂p/∂(ρ₁, α₁) and ∂p/∂(ρ₂, α₂), or `None`
/// when they are parallel.
pub fn intersection_with_jacobians(l1: &Line2, l2: &Line2) -> Option<(Point2, Matrix2<f64>, Matrix2<f64>)> {
    let p = l1.intersection(l2)?;
    let a = Matrix2::new(l1.alpha.cos(), l1.alpha.sin(), l2.alpha.cos(), l2.alpha.sin());
    let inv = a.try_inverse()?;
    let (c1, c2) = (inv.column(0).into_owned(), inv.column(1).into_owned());
    let t = |l: &Line2| Vector2::new(-l.alpha.sin(), l.alpha.cos());
    let (s1, s2) = (t(l1).dot(&p.coords), t(l2).dot(&p.coords));
    let j1 = Matrix2::from_columns(&[c1, -c1 * s1]);
    let j2 = Matrix2::from_columns(&[c2, -c2 * s2]);
    Some((p, j1, j2))
}

/// Corners between consecutive segments (and between the last and the first in a 360° scan when
/// `wrap` is true) that meet at an angle of at least `min_angle` near both segment ends.
pub fn corners(segments: &[LineSegment], wrap: bool, params: &CornerParams) -> Vec<Corner> {
    let n = segments.len();
    let pairs = if wrap && n >= 3 { n } else { n.saturating_sub(1) };
    let mut out = Vec::new();
    for i in 0..pairs {
        let k = (i + 1) % n;
        let (s1, s2) = (&segments[i], &segments[k]);
        let angle = (s1.line.alpha - s2.line.alpha).sin().abs().asin();
        if !(angle >= params.min_angle) {
            continue;
        }
        let Some((p, j1, j2)) = intersection_with_jacobians(&s1.line, &s2.line) else { continue };
        if (p - s1.end).norm() > params.max_gap || (p - s2.start).norm() > params.max_gap {
            continue;
        }
        let cov = j1 * s1.cov * j1.transpose() + j2 * s2.cov * j2.transpose();
        out.push(Corner { point: p, cov: 0.5 * (cov + cov.transpose()), segments: (i, k) });
    }
    out
}

/// The lines of one scan and the corners between adjacent ones, in the scan's sensor frame.
#[derive(Debug, Clone)]
pub struct ScanLines {
    /// The extracted lines, in scan order.
    pub extraction: LineExtraction,
    /// The corners between adjacent lines ([`corners`]).
    pub corners: Vec<Corner>,
}

impl ScanLines {
    /// Extracts the lines of `scan` with `lines` and the corners between adjacent ones with
    /// `corner_params`, across the seam too when the scan covers 360° ([`LaserScan::is_full_circle`]).
    pub fn of_scan(scan: &LaserScan, lines: &LineExtractionParams, corner_params: &CornerParams) -> Self {
        let extraction = extract_lines(scan, lines);
        let corners = corners(&extraction.segments, scan.is_full_circle(), corner_params);
        ScanLines { extraction, corners }
    }

    /// The segments as plain geometry, from the first supporting point to the last (for figures).
    pub fn segments(&self) -> Vec<Segment2> {
        self.extraction.segments.iter().map(|s| Segment2::new(s.start, s.end)).collect()
    }

    /// The corner points.
    pub fn corner_points(&self) -> Vec<Point2> {
        self.corners.iter().map(|c| c.point).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector4;
    use sensorkit_core::numdiff::{jacobians_agree, numerical_jacobian};

    #[test]
    fn intersection_jacobians_match_central_differences_and_a_hand_value() {
        let f = |v: &Vector4<f64>| {
            let p = Line2 { rho: v[0], alpha: v[1] }.intersection(&Line2 { rho: v[2], alpha: v[3] }).unwrap();
            Vector2::new(p.x, p.y)
        };
        for (r1, a1, r2, a2) in
            [(2.0, 0.3, 1.0, 1.9), (3.0, 0.0, 2.0, std::f64::consts::FRAC_PI_2), (1.0, -3.0, 4.0, 2.0)]
        {
            let (_, j1, j2) =
                intersection_with_jacobians(&Line2 { rho: r1, alpha: a1 }, &Line2 { rho: r2, alpha: a2 }).unwrap();
            let jn = numerical_jacobian(f, &Vector4::new(r1, a1, r2, a2), 1e-6, &[]);
            let ja = nalgebra::Matrix2x4::from_columns(&[j1.column(0), j1.column(1), j2.column(0), j2.column(1)]);
            assert!(jacobians_agree(&ja, &jn, 1e-6, 1e-6), "{ja}\n{jn}");
        }
        // Hand value: x = 3 and y = 2 meet at (3, 2); ∂p/∂ρ₁ = (1, 0), ∂p/∂α₁ = −(t₁·p)(1, 0) = (−2, 0).
        let (p, j1, _) =
            intersection_with_jacobians(&Line2::new(3.0, 0.0), &Line2::new(2.0, std::f64::consts::FRAC_PI_2)).unwrap();
        assert!((p - Point2::new(3.0, 2.0)).norm() < 1e-12);
        assert!(jacobians_agree(&j1, &Matrix2::new(1.0, -2.0, 0.0, 0.0), 1e-12, 1e-12), "{j1}");
    }

    #[test]
    fn the_corners_of_a_room_seen_over_360_degrees_are_found_with_small_covariance() {
        use crate::laser::presets::LaserPreset;
        use sensorkit_core::geometry::Pose2;
        let preset = LaserPreset::full_circle(720, 20.0);
        let ranges = (0..preset.beams)
            .map(|i| {
                let phi = preset.angle_min + i as f64 * preset.angle_increment;
                let (c, s) = (phi.cos(), phi.sin());
                let tx = if c > 0.0 { 3.0 / c } else { -2.0 / c };
                let ty = if s > 0.0 { 2.5 / s } else { -1.5 / s };
                tx.min(ty)
            })
            .collect();
        let scan = preset.scan(ranges, Pose2::identity());
        let lines = extract_lines(&scan, &LineExtractionParams::default());
        let found = corners(&lines.segments, true, &CornerParams::default());
        assert_eq!(found.len(), 4, "{found:?}");
        for expected in [Point2::new(3.0, 2.5), Point2::new(-2.0, 2.5), Point2::new(-2.0, -1.5), Point2::new(3.0, -1.5)]
        {
            let c = found.iter().find(|c| (c.point - expected).norm() < 1e-6).expect("corner found");
            // 1 cm range noise over walls of 4–5 m: the corner is known to well under a centimetre.
            assert!(c.cov[(0, 0)] > 0.0 && c.cov[(0, 0)].sqrt() < 0.01 && c.cov.determinant() > 0.0, "{}", c.cov);
        }
        // Parallel lines make no corner.
        assert!(corners(&lines.segments[..1], true, &CornerParams::default()).is_empty());
        // The same scan through `ScanLines` wraps over the seam because the scan covers 360°.
        let both = ScanLines::of_scan(&scan, &LineExtractionParams::default(), &CornerParams::default());
        assert!(scan.is_full_circle());
        assert_eq!(both.corner_points(), found.iter().map(|c| c.point).collect::<Vec<_>>());
        let segments = both.segments();
        assert_eq!(segments.len(), lines.segments.len());
        assert!(segments.iter().zip(&lines.segments).all(|(a, b)| a.start == b.start && a.end == b.end));
    }
}
