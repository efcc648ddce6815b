//! The plug point for simulated sensors: lasers, landmark and range sensors, sonars.

use super::world::World;
use rand_chacha::ChaCha8Rng;
use sensorkit_core::geometry::Pose2;
use sensorkit_core::log::Record;

/// A simulated sensor: from the true pose of the robot in a world, one log record.
///
/// Sensors live in their own files under `sim/` and are attached to a
/// [`Scenario`](super::Scenario); the simulator calls [`observe`](SimSensor::observe) every
/// [`period`](SimSensor::period) seconds of simulated time with the true pose, and writes the
/// record it returns at that time. Each sensor draws from its own random stream, so attaching
/// a sensor does not change the robot's noise or another sensor's.
///
/// The trait is object-safe: a scenario holds `Vec<Box<dyn SimSensor>>`.
///
/// ```
/// use rand_chacha::ChaCha8Rng;
/// use sensorkit::geometry::Pose2;
/// use sensorkit::log::{RangeObservation, Record};
/// use sensorkit::sim::{SimSensor, World};
///
/// /// Range to the world origin, every second, without noise.
/// struct OriginRange;
///
/// impl SimSensor for OriginRange {
///     fn name(&self) -> &str {
///         "origin-range"
///     }
///     fn period(&self) -> f64 {
///         1.0
///     }
///     fn observe(&self, _: &World, world_from_robot: &Pose2, _: f64, _: &mut ChaCha8Rng) -> Option<Record> {
///         let range = world_from_robot.translation().norm();
///         Some(Record::Ranges { observations: vec![RangeObservation { range, id: 0 }], range_sigma: None })
///     }
/// }
///
/// let sensors: Vec<Box<dyn SimSensor>> = vec![Box::new(OriginRange)];
/// assert_eq!(sensors[0].name(), "origin-range");
/// ```
pub trait SimSensor: Send + Sync {
    /// A short name, for messages.
    fn name(&self) -> &str;

    /// Time between two observations (s); it must be finite and > 0.
    fn period(&self) -> f64;

    /// One observation at time `t` (s) from the robot at `world_from_robot`, drawing its noise
    /// from `rng`; `None` when the sensor reports nothing this time (every beacon out of range).
    fn observe(&self, world: &World, world_from_robot: &Pose2, t: f64, rng: &mut ChaCha8Rng) -> Option<Record>;
}
