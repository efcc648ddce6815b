//! A scenario: a world, a route through it, and the sensors the robot carries.

use super::sensor::SimSensor;
use super::world::World;
use sensorkit_core::geometry::{Point2, Pose2};

/// A world, the robot's start pose and waypoints, and the attached sensors.
///
/// A sensor is attached with [`Scenario::with_sensor`].
pub struct Scenario {
    /// Name, as given to `sensorkit simulate --scenario`.
    pub name: String,
    /// One sentence saying what the scenario exercises.
    pub description: String,
    /// The world.
    pub world: World,
    /// True start pose `world_from_robot` at t = 0.
    pub start: Pose2,
    /// Waypoints the robot drives through, in order (m).
    pub waypoints: Vec<Point2>,
    /// Sensors, each adding its records at its own rate.
    pub sensors: Vec<Box<dyn SimSensor>>,
}

impl Scenario {
    /// A scenario without sensors.
    pub fn new(name: &str, description: &str, world: World, start: Pose2, waypoints: Vec<Point2>) -> Self {
        Scenario { name: name.into(), description: description.into(), world, start, waypoints, sensors: Vec::new() }
    }

    /// The same scenario carrying one more sensor.
    pub fn with_sensor(mut self, sensor: Box<dyn SimSensor>) -> Self {
        self.sensors.push(sensor);
        self
    }
}

impl std::fmt::Debug for Scenario {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let sensors: Vec<&str> = self.sensors.iter().map(|s| s.name()).collect();
        f.debug_struct("Scenario")
            .field("name", &self.name)
            .field("start", &self.start)
            .field("waypoints", &self.waypoints.len())
            .field("sensors", &sensors)
            .finish()
    }
}
