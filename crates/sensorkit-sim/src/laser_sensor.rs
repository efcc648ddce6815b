//! The simulated 2D laser scanner: a [`SimSensor`] that adds `scan` records to simulated logs.

use super::sensor::SimSensor;
use super::world::{HitTarget, World};
use rand_chacha::ChaCha8Rng;
use sensorkit_core::geometry::Pose2;
use sensorkit_core::log::Record;
use sensorkit_sensors::laser::presets::LaserPreset;
use sensorkit_sensors::laser::simulate::{corrupt, ideal_ranges_with, LaserSimParams};

/// A laser scanner mounted on the robot: its preset, mounting pose and noise.
///
/// ```
/// use rand::SeedableRng;
/// use sensorkit::geometry::{Point2, Pose2};
/// use sensorkit::laser::{LaserPreset, LmsStep};
/// use sensorkit::log::Record;
/// use sensorkit::sim::{LaserSensor, Polygon, SimSensor, World};
///
/// let room = Polygon::room(
///     vec![Point2::new(-2.0, -2.0), Point2::new(3.0, -2.0), Point2::new(3.0, 2.0), Point2::new(-2.0, 2.0)],
///     None,
/// );
/// let world = World { polygons: vec![room], landmarks: vec![], ceiling_height: None };
/// let laser = LaserSensor::new(LaserPreset::sick_lms200(LmsStep::OneDegree));
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
/// let Some(Record::Scan(scan)) = laser.observe(&world, &Pose2::identity(), 0.0, &mut rng) else { panic!() };
/// assert_eq!(scan.ranges.len(), 181);
/// assert!((scan.ranges[90] - 3.0).abs() < 0.1, "the wall ahead at 3 m");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaserSensor {
    /// Beam geometry, limits and noise.
    pub preset: LaserPreset,
    /// Mounting pose `robot_from_laser`.
    pub robot_from_laser: Pose2,
    /// Noise, misses and spurious returns.
    pub noise: LaserSimParams,
    /// Time between scans (s); defaults to the preset's scan rate.
    pub period_s: f64,
}

impl LaserSensor {
    /// A scanner at the robot origin with the preset's noise and rate, without misses or
    /// spurious returns.
    pub fn new(preset: LaserPreset) -> Self {
        let period_s = if preset.scan_rate_hz > 0.0 { 1.0 / preset.scan_rate_hz } else { 0.1 };
        LaserSensor { preset, robot_from_laser: Pose2::identity(), noise: LaserSimParams::default(), period_s }
    }
}

/// The index of a hit in [`World::segments`] order, or past the walls for a tree trunk.
fn target_index(world: &World, offsets: &[usize], target: HitTarget) -> usize {
    match target {
        HitTarget::Wall { polygon, edge } => offsets.get(polygon).copied().unwrap_or(0) + edge,
        HitTarget::Landmark(id) => {
            offsets.last().copied().unwrap_or(0) + world.landmarks.iter().position(|l| l.id == id).unwrap_or(0)
        }
    }
}

impl SimSensor for LaserSensor {
    fn name(&self) -> &str {
        "laser"
    }

    fn period(&self) -> f64 {
        self.period_s
    }

    fn observe(&self, world: &World, world_from_robot: &Pose2, _t: f64, rng: &mut ChaCha8Rng) -> Option<Record> {
        let mut offsets = Vec::with_capacity(world.polygons.len() + 1);
        let mut total = 0;
        for p in &world.polygons {
            offsets.push(total);
            total += p.edges().len();
        }
        offsets.push(total);
        let world_from_laser = world_from_robot.compose(&self.robot_from_laser);
        let ideal = ideal_ranges_with(&self.preset, &world_from_laser, |o, d, max| {
            world.raycast(o, d, max).map(|h| (h.range, target_index(world, &offsets, h.target)))
        });
        let sim = corrupt(&ideal, &self.preset, &self.robot_from_laser, &self.noise, rng);
        Some(Record::Scan(sim.scan))
    }
}
