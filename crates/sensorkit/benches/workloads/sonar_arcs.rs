//! The sonar voting workload, shared by `benches/sonar.rs` and `examples/kernel_timing.rs`
//! (each includes this file with `#[path]`): a 24-sonar ring (β = 30°), 20 robot positions
//! along y = 0.5 in the peer's room (`sim::office_room`), x from −2 to 3.5, heading 0 to 0.3 rad.

use sensorkit::geometry::Pose2;
use sensorkit::sonar::{ArcReturn, SonarModel, SonarParams, SonarRing};

/// 24 × 20 returns; the peer takes the nearest of 7 rays over the cone, here the cone model
/// (the nearest reflector whose normal or corner is in the cone). No echo: the range at 10 m.
pub fn workload() -> Vec<ArcReturn> {
    let world = sensorkit::sim::office_room();
    let params = SonarParams { beam_width: 30f64.to_radians(), range_max: 10.0, ..SonarParams::default() };
    let model = SonarModel::new(&world, params).expect("the workload's sonar parameters are valid");
    let ring = SonarRing::uniform(24, 0.0);
    let mut out = Vec::new();
    for i in 0..20 {
        let s = i as f64 / 19.0;
        let robot = Pose2::new(-2.0 + 5.5 * s, 0.5, 0.3 * s);
        for m in &ring.robot_from_sonar {
            let pose = robot.compose(m);
            let range = model.echo(&pose).map_or(9.99, |e| e.range);
            out.push(ArcReturn { frame_from_sonar: pose, range, beam_width: params.beam_width });
        }
    }
    out
}
