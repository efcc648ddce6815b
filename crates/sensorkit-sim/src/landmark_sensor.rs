//! Simulated point-landmark sensors: range-bearing to trees and corners, range-only to beacons.
//!
//! Both add Gaussian noise that matches what they write in their records (`range_sigma`,
//! `bearing_sigma`), so that a filter reading those values models the simulator exactly.

use super::sensor::SimSensor;
use super::world::{HitTarget, LandmarkKind, World};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use sensorkit_core::angle::wrap_angle;
use sensorkit_core::geometry::Pose2;
use sensorkit_core::log::{LandmarkObservation, RangeObservation, Record};

/// Range-bearing observations of the world's trees and marked corners within range and field
/// of view, hidden when a wall or another trunk is in the way.
///
/// ```text
/// r = ‖m − t‖ + ε_r,   φ = atan2(m_y − t_y, m_x − t_x) − θ + ε_φ,   ε ~ N(0, σ²)
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeBearingSensor {
    /// Time between observations (s). Default 0.1 s.
    pub period_s: f64,
    /// Maximum range (m). Default 15 m.
    pub max_range: f64,
    /// Field of view, centred on the robot's heading (rad). Default π (180°).
    pub field_of_view: f64,
    /// Range noise σ (m). Default 0.05 m.
    pub range_sigma: f64,
    /// Bearing noise σ (rad). Default 1°.
    pub bearing_sigma: f64,
    /// Whether observations carry the landmark's id (known association). Default true.
    pub with_ids: bool,
}

impl Default for RangeBearingSensor {
    fn default() -> Self {
        RangeBearingSensor {
            period_s: 0.1,
            max_range: 15.0,
            field_of_view: std::f64::consts::PI,
            range_sigma: 0.05,
            bearing_sigma: 1f64.to_radians(),
            with_ids: true,
        }
    }
}

/// Range-only observations of the world's beacons within range (radio: walls do not block).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeaconRangeSensor {
    /// Time between observations (s). Default 0.5 s.
    pub period_s: f64,
    /// Maximum range (m). Default 50 m.
    pub max_range: f64,
    /// Range noise σ (m). Default 0.1 m.
    pub range_sigma: f64,
}

impl Default for BeaconRangeSensor {
    fn default() -> Self {
        BeaconRangeSensor { period_s: 0.5, max_range: 50.0, range_sigma: 0.1 }
    }
}

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    rng.sample::<f64, _>(StandardNormal)
}

impl SimSensor for RangeBearingSensor {
    fn name(&self) -> &str {
        "range-bearing"
    }

    fn period(&self) -> f64 {
        self.period_s
    }

    fn observe(&self, world: &World, world_from_robot: &Pose2, _t: f64, rng: &mut ChaCha8Rng) -> Option<Record> {
        let origin = sensorkit_core::geometry::Point2::from(world_from_robot.translation());
        let mut observations = Vec::new();
        for lm in world.landmarks.iter().filter(|l| matches!(l.kind, LandmarkKind::Tree | LandmarkKind::Corner)) {
            let d = lm.position - origin;
            let range = d.norm();
            let bearing = wrap_angle(d.y.atan2(d.x) - world_from_robot.theta);
            if !(range > 0.0 && range <= self.max_range && bearing.abs() <= 0.5 * self.field_of_view) {
                continue;
            }
            // Visible when the first thing along the ray is this landmark, or nothing before it.
            let visible = match world.raycast(&origin, &(d / range), range) {
                None => true,
                Some(hit) => hit.target == HitTarget::Landmark(lm.id) || hit.range >= range - lm.radius - 1e-9,
            };
            if !visible {
                continue;
            }
            observations.push(LandmarkObservation {
                range: (range + self.range_sigma * normal(rng)).max(0.0),
                bearing: wrap_angle(bearing + self.bearing_sigma * normal(rng)),
                id: self.with_ids.then_some(lm.id),
            });
        }
        (!observations.is_empty()).then_some(Record::Landmarks {
            observations,
            range_sigma: Some(self.range_sigma),
            bearing_sigma: Some(self.bearing_sigma),
        })
    }
}

impl SimSensor for BeaconRangeSensor {
    fn name(&self) -> &str {
        "beacon-range"
    }

    fn period(&self) -> f64 {
        self.period_s
    }

    fn observe(&self, world: &World, world_from_robot: &Pose2, _t: f64, rng: &mut ChaCha8Rng) -> Option<Record> {
        let origin = world_from_robot.translation();
        let observations: Vec<RangeObservation> = world
            .landmarks
            .iter()
            .filter(|l| l.kind == LandmarkKind::Beacon)
            .filter_map(|b| {
                let range = (b.position.coords - origin).norm();
                (range <= self.max_range)
                    .then(|| RangeObservation { range: (range + self.range_sigma * normal(rng)).max(0.0), id: b.id })
            })
            .collect();
        (!observations.is_empty()).then_some(Record::Ranges { observations, range_sigma: Some(self.range_sigma) })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Landmark, Polygon};
    use rand::SeedableRng;
    use sensorkit_core::geometry::Point2;

    fn world() -> World {
        let lm = |id, kind, x, y| Landmark { id, kind, position: Point2::new(x, y), radius: 0.0 };
        World {
            // A wall between the robot and landmark 2.
            polygons: vec![Polygon::wall(vec![Point2::new(3.0, 1.0), Point2::new(3.0, 3.0)], None)],
            landmarks: vec![
                lm(1, LandmarkKind::Tree, 4.0, 0.0),
                lm(2, LandmarkKind::Tree, 5.0, 2.0),
                lm(3, LandmarkKind::Tree, -4.0, 0.0),
                lm(4, LandmarkKind::Beacon, 0.0, 30.0),
                lm(5, LandmarkKind::Beacon, 0.0, 80.0),
            ],
            ceiling_height: None,
        }
    }

    #[test]
    fn range_bearing_sees_what_is_in_front_and_unoccluded() {
        let sensor = RangeBearingSensor { range_sigma: 0.0, bearing_sigma: 0.0, ..Default::default() };
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let Some(Record::Landmarks { observations, .. }) = sensor.observe(&world(), &Pose2::identity(), 0.0, &mut rng)
        else {
            panic!("landmark 1 is visible")
        };
        // 2 is behind the wall, 3 behind the robot (outside the 180° field of view).
        assert_eq!(observations.len(), 1);
        assert_eq!(observations[0].id, Some(1));
        assert!((observations[0].range - 4.0).abs() < 1e-12 && observations[0].bearing.abs() < 1e-12);
        // Turned by 90°, landmark 1 is at bearing −90° (the edge of the field of view).
        let turned = Pose2::new(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        let Some(Record::Landmarks { observations, .. }) = sensor.observe(&world(), &turned, 0.0, &mut rng) else {
            panic!()
        };
        assert!((observations[0].bearing + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }

    #[test]
    fn beacon_ranges_respect_max_range_and_carry_their_noise() {
        let sensor = BeaconRangeSensor::default();
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut errors = Vec::new();
        for _ in 0..4000 {
            let Some(Record::Ranges { observations, range_sigma }) =
                sensor.observe(&world(), &Pose2::identity(), 0.0, &mut rng)
            else {
                panic!()
            };
            assert_eq!(range_sigma, Some(0.1));
            assert_eq!(observations.len(), 1, "beacon 5 at 80 m is out of range");
            errors.push(observations[0].range - 30.0);
        }
        let var = errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64;
        // The sample variance of 4000 normals is within ±10% of σ² with probability > 0.999.
        assert!((var / 0.01 - 1.0).abs() < 0.1, "variance {var}");
    }
}
