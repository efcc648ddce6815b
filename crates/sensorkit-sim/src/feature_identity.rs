//! The true identity of a scan feature: which wall line or corner of the world a line `(ρ, α)`
//! or a corner seen by range and bearing is, found through the true pose of its scan. This is
//! what scores the association of a SLAM run whose observations carry no ids.
//!
//! The identities are the ids of [`ground_truth_map`]: `LINE_ID0 + i` for the distinct wall
//! lines, `CORNER_ID0 + i` for the polygon corners (free wall ends are not corners). A true
//! feature is brought into the robot frame through the true pose `x` (the line by
//! [`Line2::transform`] with `x⁻¹`, the corner as `r = |p|, b = atan2(p_y, p_x)` of
//! `p = x⁻¹ ⊕ c`), and compared with the observation `z` with its covariance `R`:
//!
//! ```text
//! Δ = (z₀ − ẑ₀, angle_diff(z₁, ẑ₁)),   d² = Δᵀ (R + F)⁻¹ Δ ≤ γ = χ²₂(0.999) = 13.8
//! F = diag(σ₀², σ₁²):  lines σ_ρ = 2 cm, σ_α = 1°;  corners σ_r = 3 cm, σ_b = 1°
//! ```
//!
//! Why these gates: `R` is the extractor's covariance, so a feature that is what it claims to be
//! passes the χ² gate with probability 0.999. `R` holds the range noise only; the floor `F`
//! adds what it leaves out: ranges are quantized to the preset's resolution (1 cm), a segment
//! cut at a corner keeps a point or two of the next wall, and a corner is the intersection of
//! two such fits. On the default office run (seed 1) `R` alone identifies 4048 of 4056 lines and
//! 663 of 704 corners, with the floors 4055 and 668: the extractor's covariance is nearly all of
//! it, and the floors only catch those few. They stay far below the spacing of distinct true
//! features (walls whose
//! ρ differ by less than 0.1 m differ in α by more than 30°; corners are ≥ 0.3 m apart in the
//! built-in worlds), so a feature is never near two of them at once; when it is, the nearest
//! in d² wins. A feature that passes no gate is clutter (`None`): a line fitted across a corner
//! or through a door, a corner where two lines merely meet in the scan.

use super::ground_truth_map::{ground_truth_map, CORNER_ID0, LINE_ID0};
use super::world::World;
use nalgebra::{Matrix2, Vector2};
use sensorkit_core::angle::angle_diff;
use sensorkit_core::error::Result;
use sensorkit_core::geometry::{Line2, Point2, Pose2};
use sensorkit_core::map::LandmarkKind;

/// The χ² gate `χ²₂(0.999)` of [`FeatureIdentifier`].
pub const IDENTITY_GATE: f64 = 13.815510557964274;
/// Floor σ of a line's ρ (m) and α (rad).
pub const LINE_FLOOR: (f64, f64) = (0.02, 0.017_453_292_519_943_295);
/// Floor σ of a corner's range (m) and bearing (rad).
pub const CORNER_FLOOR: (f64, f64) = (0.03, 0.017_453_292_519_943_295);

/// The true wall lines and corners of a world, with their ids (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureIdentifier {
    lines: Vec<(u64, Line2)>,
    corners: Vec<(u64, Point2)>,
}

impl FeatureIdentifier {
    /// The identifier of `world`'s walls and corners.
    ///
    /// # Errors
    /// The errors of [`ground_truth_map`] (a world with non-finite coordinates).
    pub fn new(world: &World) -> Result<Self> {
        let map = ground_truth_map(world)?;
        let lines = map
            .of_kind(LandmarkKind::Line)
            .filter(|l| l.id >= LINE_ID0 && l.id < CORNER_ID0)
            .map(|l| (l.id, Line2::new(l.mean()[0], l.mean()[1])))
            .collect();
        let corners = map
            .of_kind(LandmarkKind::Point)
            .filter(|l| l.id >= CORNER_ID0)
            .map(|l| (l.id, Point2::new(l.mean()[0], l.mean()[1])))
            .collect();
        Ok(FeatureIdentifier { lines, corners })
    }

    /// The id of the wall line that the line `(ρ, α)` with covariance `cov`, in the frame of a
    /// robot at the true pose `pose`, is; `None` for clutter.
    pub fn line_identity(&self, pose: &Pose2, rho: f64, alpha: f64, cov: &Matrix2<f64>) -> Option<u64> {
        let robot_from_world = pose.inverse();
        let predicted = self.lines.iter().map(|(id, l)| {
            let l = l.transform(&robot_from_world);
            (*id, Vector2::new(l.rho, l.alpha))
        });
        nearest_in_gate(predicted, &Vector2::new(rho, alpha), cov, LINE_FLOOR)
    }

    /// The id of the corner that the point seen at `(range, bearing)` with covariance `cov` from a
    /// robot at the true pose `pose` is; `None` for clutter.
    pub fn corner_identity(&self, pose: &Pose2, range: f64, bearing: f64, cov: &Matrix2<f64>) -> Option<u64> {
        let predicted = self.corners.iter().map(|(id, c)| {
            let p = pose.inverse_transform_point(c);
            (*id, Vector2::new(p.coords.norm(), p.y.atan2(p.x)))
        });
        nearest_in_gate(predicted, &Vector2::new(range, bearing), cov, CORNER_FLOOR)
    }
}

/// The id of the prediction nearest to `z` in `d²` (module doc) within the gate, if any.
fn nearest_in_gate(
    predicted: impl Iterator<Item = (u64, Vector2<f64>)>,
    z: &Vector2<f64>,
    cov: &Matrix2<f64>,
    floor: (f64, f64),
) -> Option<u64> {
    let s = cov + Matrix2::new(floor.0 * floor.0, 0.0, 0.0, floor.1 * floor.1);
    let s_inv = s.try_inverse()?;
    predicted
        .map(|(id, zp)| {
            let d = Vector2::new(z[0] - zp[0], angle_diff(z[1], zp[1]));
            (id, (d.transpose() * s_inv * d)[0])
        })
        .filter(|(_, d2)| d2.is_finite() && *d2 <= IDENTITY_GATE)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(id, _)| id)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Polygon;
    use sensorkit_core::uncertainty::chi2_quantile;

    fn room() -> World {
        let v = vec![Point2::new(0.0, 0.0), Point2::new(6.0, 0.0), Point2::new(6.0, 4.0), Point2::new(0.0, 4.0)];
        World { polygons: vec![Polygon::room(v, None)], landmarks: vec![], ceiling_height: None }
    }

    #[test]
    fn the_gate_is_the_chi2_quantile() {
        assert!((chi2_quantile(0.999, 2.0).unwrap() - IDENTITY_GATE).abs() < 1e-9);
    }

    #[test]
    fn walls_and_corners_are_found_through_the_true_pose_and_clutter_is_not() {
        let id = FeatureIdentifier::new(&room()).unwrap();
        let map = ground_truth_map(&room()).unwrap();
        let pose = Pose2::new(2.0, 1.0, 0.5);
        let cov = Matrix2::new(1e-4, 0.0, 0.0, 1e-5);
        // The wall x = 6 seen from the pose: its line in the robot frame.
        let wall = Line2::new(6.0, 0.0).transform(&pose.inverse());
        let got = id.line_identity(&pose, wall.rho + 0.01, wall.alpha, &cov).unwrap();
        let l = map.get(got).unwrap();
        assert!((l.mean()[0] - 6.0).abs() < 1e-9 && l.mean()[1].abs() < 1e-9, "{:?}", l.mean());
        // 20 cm off, or 5° off: clutter.
        assert_eq!(id.line_identity(&pose, wall.rho + 0.2, wall.alpha, &cov), None);
        assert_eq!(id.line_identity(&pose, wall.rho, wall.alpha + 0.09, &cov), None);
        // The corner (6, 4), 2 cm off in range.
        let p = pose.inverse_transform_point(&Point2::new(6.0, 4.0));
        let got = id.corner_identity(&pose, p.coords.norm() + 0.02, p.y.atan2(p.x), &cov).unwrap();
        assert!((map.get(got).unwrap().mean() - Vector2::new(6.0, 4.0)).norm() < 1e-9);
        assert_eq!(id.corner_identity(&pose, p.coords.norm() + 0.3, p.y.atan2(p.x), &cov), None);
        // Through a wrong pose the same observation is another feature or none.
        let wrong = Pose2::new(2.0, 1.0, 0.5 + std::f64::consts::FRAC_PI_2);
        assert_ne!(id.line_identity(&wrong, wall.rho, wall.alpha, &cov), Some(got));
        assert_eq!(id.line_identity(&pose, f64::NAN, wall.alpha, &cov), None);
    }
}
