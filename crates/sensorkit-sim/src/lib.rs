//! The simulator: a world, a robot that drives through it, and sensors, all seeded and
//! deterministic, with ground truth for every estimator and feature extractor to be measured
//! against.
//!
//! - [`World`] holds polygons whose edges are walls ([`Polygon`]: rooms, pillars, furniture,
//!   open wall chains) and point landmarks ([`Landmark`]: corners, trees, beacons). Its
//!   ground-truth features are queried with [`World::walls`], [`World::wall_lines`],
//!   [`World::corners`] and [`World::planes`]; sensors use [`World::raycast`].
//! - [`Scenario`] is a world with a start pose, waypoints and sensors.
//! - [`simulate`] drives a differential-drive robot along the waypoints by pure pursuit, with
//!   exact kinematics for `truth` and wheel encoders with quantization, wheel-diameter and
//!   wheelbase errors and random slip for `encoders` and `odometry` ([`RobotSimParams`]).
//!   The follower steers on the true pose by default; [`Steering::Odometry`] makes it steer on
//!   the robot's own dead reckoning, so that the true path drifts as a real robot's does.
//! - [`umbmark`] drives Borenstein's UMBmark square both ways on odometry
//!   ([`umbmark_square`]) and gives the end errors for odometry calibration.
//! - [`scenario`] gives the built-in scenarios by name ([`SCENARIO_NAMES`]); [`office_room`]
//!   is the peer line-extraction benchmark's room, with [`office_room_poses`] to scan it from.
//! - [`render_camera_frame`] renders a grayscale camera frame of the world (walls of their
//!   height, floor and ceiling) for a pose, and [`visible_corners`] gives the true corners in
//!   its view with their bearings.
//! - [`FeatureIdentifier`] gives a scan's lines and corners their true wall line or corner
//!   through the true pose (to score the association of SLAM runs without ids).
//! - [`SimSensor`] is the plug point for simulated sensors; each one lives in its own file here.
//!
//! - `sensorkit::trajectory::truth_trajectory` collects a log's `truth` records for scoring.
//!
//! Everything random takes a seed and uses `ChaCha8Rng`: the same seed gives the same records.
//!
//! For consistency (NEES) tests, simulate with [`RobotSimParams::model_matched`]: no systematic
//! error, only the per-wheel noise of variance `k |ΔU|` that the `robot` record declares.
//!
//! ```
//! use sensorkit::geometry::{Point2, Pose2};
//! use sensorkit::sim::{simulate, RobotSimParams, Scenario, SimParams, World};
//! use sensorkit::trajectory::truth_trajectory;
//!
//! // Open ground, 20 s (200 steps): straight, then a left turn.
//! let route = vec![Point2::new(4.0, 0.0), Point2::new(4.0, 10.0)];
//! let open = Scenario::new("open", "no walls", World::default(), Pose2::identity(), route);
//! let params = SimParams { robot: RobotSimParams::model_matched(1e-5), duration: Some(20.0), ..SimParams::default() };
//! let log = simulate(&open, 7, &params)?;
//! assert_eq!(truth_trajectory(&log).len(), 201);
//! # Ok::<(), sensorkit::Error>(())
//! ```

// Library code never unwraps data-dependent values (tests, benches and examples may).
#![warn(clippy::unwrap_used)]

mod camera_render;
mod controller;
mod feature_identity;
mod features;
mod ground_truth_map;
mod landmark_sensor;
mod laser_sensor;
mod office_room;
mod robot;
mod scenario;
mod scenarios;
mod sensor;
mod simulate;
mod umbmark;
mod world;

pub use camera_render::{render_camera_frame, visible_corners, CameraFrame, CameraRenderParams};
pub use feature_identity::{FeatureIdentifier, CORNER_FLOOR, IDENTITY_GATE, LINE_FLOOR};
pub use features::{Corner, CornerKind, PlaneKind, Wall, WorldPlane};
pub use ground_truth_map::{ground_truth_map, CORNER_ID0, LINE_ID0};
pub use landmark_sensor::{BeaconRangeSensor, RangeBearingSensor};
pub use laser_sensor::LaserSensor;
pub use office_room::{office_room, office_room_poses};
pub use robot::{RobotSimParams, MAX_RATE_HZ, MAX_SLIP};
pub use scenario::Scenario;
pub use scenarios::{
    corridor, default_sensors, office, park, scenario, scenario_with_sensors, world_by_name, SCENARIO_NAMES,
};
pub use sensor::SimSensor;
pub use simulate::{simulate, SimParams, Steering, MAX_STEPS};
pub use umbmark::{umbmark, umbmark_square, UmbmarkParams, UmbmarkRuns};
pub use world::{FreeSide, HitTarget, Landmark, LandmarkKind, ObstacleKind, Polygon, RayHit, World};
