//! The sonar tests' world: a 10 × 6 m room with a pillar and a cabinet, driven around.

use sensorkit::geometry::{Point2, Pose2};
use sensorkit::sim::{ObstacleKind, Polygon, Scenario, World};

/// The furnished room with its route (no sensors; the tests add a sonar ring).
pub fn furnished_room() -> Scenario {
    let pt = Point2::new;
    let polygons = vec![
        Polygon::room(vec![pt(0.0, 0.0), pt(10.0, 0.0), pt(10.0, 6.0), pt(0.0, 6.0)], None),
        Polygon::rectangle(ObstacleKind::Pillar, pt(4.8, 2.8), pt(5.4, 3.4), None),
        Polygon::rectangle(ObstacleKind::Furniture, pt(8.6, 4.8), pt(9.6, 5.6), None),
    ];
    let world = World { polygons, landmarks: vec![], ceiling_height: None };
    let route = vec![pt(8.5, 1.5), pt(8.5, 4.0), pt(1.5, 4.5), pt(1.5, 1.5)];
    Scenario::new("room", "a furnished room", world, Pose2::new(1.5, 1.5, 0.0), route)
}
