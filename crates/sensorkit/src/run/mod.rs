//! The main job (`sensorkit run`) as one library call, [`main_job`]: EKF-SLAM on a log streamed
//! to its output folder, the sonar ring's corners and walls, the camera's vertical edges, the
//! consistency verdicts, and the report's figures and `summary.json`.
//!
//! It lives in the facade because it is the one place that sees every layer: the simulator
//! ([`run_scenario`]: a built-in scenario with its sensors and a Pioneer sonar ring), SLAM,
//! sonar voting, vision and the report. The command only parses, calls and writes.
//!
//! - [`SlamOutput`] writes the SLAM output folder as the run goes (shared with `sensorkit slam`).
//! - [`sonar_part`] votes windows of sonar positions (at the SLAM poses) and scores them against the world.
//! - [`association_part`] scores the association: a simulated run's scan lines and corners
//!   against the world's walls and corners, and points by their true ids.
//! - [`camera_part`] renders a few frames and scores their vertical edges' bearings.
//! - No ATE without independent truth: the summary then has `ate_rmse: null` and `ate_note`
//!   saying why (no truth records, truth that is the odometry itself, no matching times).

mod association;
mod camera;
mod figures;
mod output;
mod pipeline;
mod sonar;

pub use association::{association_part, feature_association, FeatureAssociation};
pub use camera::{camera_part, CameraPart, CAMERA_FRAMES, MATCH_DEG};
pub use figures::{banana, laser_points, scan_figure, scan_segments};
pub use output::{nees_summary, summary_json, SlamOutput};
pub use pipeline::{consistency_warning, main_job, MainJob, MainJobInput};
pub use sonar::{sonar_part, SonarPart, SONAR_WINDOW};

use crate::sim::{scenario_with_sensors, Scenario};
use crate::sonar::{SonarParams, SonarRing, SonarSensor};

/// The name of the sonar ring that [`run_scenario`] adds.
pub const RUN_SONAR_RING: &str = "Pioneer 16-sonar ring";

/// The built-in scenario `name` with its default sensors and a Pioneer 16-sonar ring firing at
/// 2 Hz (Polaroid cone model, `SonarParams::default()`); `None` for an unknown name. The ring
/// draws from its own random stream, so the other sensors' records are those of the scenario
/// without it.
pub fn run_scenario(name: &str) -> Option<Scenario> {
    let mut sc = scenario_with_sensors(name)?;
    sc.sensors.push(Box::new(SonarSensor::new(SonarRing::pioneer16(), SonarParams::default())));
    Some(sc)
}
