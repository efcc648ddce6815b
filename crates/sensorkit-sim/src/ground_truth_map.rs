//! The ground-truth landmark map of a world, in the map format that localization reads.

use super::features::CornerKind;
use super::world::{LandmarkKind as WorldKind, World};
use nalgebra::{Matrix2, Vector2};
use sensorkit_core::error::Result;
use sensorkit_core::geometry::Point2;
use sensorkit_core::map::{Landmark, LandmarkKind, LandmarkMap};

/// Ids of map lines start here; trees and beacons keep their own ids (below 10 000 in the
/// built-in scenarios).
pub const LINE_ID0: u64 = 10_000;
/// Ids of polygon corners start here.
pub const CORNER_ID0: u64 = 20_000;

/// The ground-truth map of a world, all with zero covariance: trees and marked corners as
/// `point`s, beacons as `beacon`s, the distinct wall lines as `line`s `[ρ, α]`, and the convex and
/// concave polygon corners as `point`s.
pub fn ground_truth_map(world: &World) -> Result<LandmarkMap> {
    let mut landmarks = Vec::new();
    let landmark = |id, kind, mean| Landmark::from_mean(id, kind, mean, Matrix2::zeros());
    for l in &world.landmarks {
        let kind = if l.kind == WorldKind::Beacon { LandmarkKind::Beacon } else { LandmarkKind::Point };
        landmarks.push(landmark(l.id, kind, l.position.coords));
    }
    for (i, line) in world.wall_lines().iter().enumerate() {
        landmarks.push(landmark(LINE_ID0 + i as u64, LandmarkKind::Line, Vector2::new(line.rho, line.alpha)));
    }
    let mut corners: Vec<Point2> = Vec::new();
    for c in world.corners() {
        if c.kind != CornerKind::WallEnd && !corners.iter().any(|p| (p - c.position).norm() < 1e-9) {
            corners.push(c.position);
        }
    }
    for (i, p) in corners.iter().enumerate() {
        landmarks.push(landmark(CORNER_ID0 + i as u64, LandmarkKind::Point, p.coords));
    }
    LandmarkMap::new(landmarks)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn office_map_has_its_beacons_lines_and_corners() {
        let sc = crate::office();
        let map = ground_truth_map(&sc.world).unwrap();
        assert_eq!(map.of_kind(LandmarkKind::Beacon).count(), 4);
        assert!(map.of_kind(LandmarkKind::Line).count() >= 4);
        // The outer room's corner (0, 0) is a map point.
        assert!(map.of_kind(LandmarkKind::Point).any(|l| l.mean().norm() < 1e-12));
        assert!(map.landmarks().iter().all(|l| l.kind() != LandmarkKind::Line || l.mean()[0] >= 0.0));
    }
}
