//! The built-in scenarios: `office`, `corridor` and `park`.
//!
//! Their geometry is fixed in code (the park's trees come from a fixed internal seed), so a
//! scenario is the same on every run; only the simulation seed changes the noise.

use super::landmark_sensor::{BeaconRangeSensor, RangeBearingSensor};
use super::laser_sensor::LaserSensor;
use super::scenario::Scenario;
use super::sensor::SimSensor;
use super::world::{Landmark, LandmarkKind, ObstacleKind, Polygon, World};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sensorkit_core::geometry::{Point2, Pose2, Segment2};
use sensorkit_sensors::laser::{LaserPreset, LmsStep};

/// The names of the built-in scenarios.
pub const SCENARIO_NAMES: [&str; 3] = ["office", "corridor", "park"];

/// The built-in scenario called `name` (see [`SCENARIO_NAMES`]), without sensors.
pub fn scenario(name: &str) -> Option<Scenario> {
    match name {
        "office" => Some(office()),
        "corridor" => Some(corridor()),
        "park" => Some(park()),
        _ => None,
    }
}

/// The ground-truth world called `name`: `office-room` (the peer line-extraction benchmark's
/// room, [`office_room`](crate::office_room)) or the world of a built-in scenario
/// ([`SCENARIO_NAMES`]); `None` for any other name.
///
/// ```
/// assert_eq!(sensorkit::sim::world_by_name("office-room").unwrap().segments().len(), 12);
/// assert!(sensorkit::sim::world_by_name("corridor").is_some());
/// assert!(sensorkit::sim::world_by_name("moon").is_none());
/// ```
pub fn world_by_name(name: &str) -> Option<crate::World> {
    if name == "office-room" {
        return Some(crate::office_room());
    }
    scenario(name).map(|sc| sc.world)
}

/// The built-in scenario called `name` with its default sensors (see [`default_sensors`]).
pub fn scenario_with_sensors(name: &str) -> Option<Scenario> {
    let mut sc = scenario(name)?;
    sc.sensors = default_sensors(name);
    Some(sc)
}

/// The sensors a built-in scenario carries by default:
/// - `office`: a SICK LMS200 at 0.5° (361 beams) at 5 Hz, and range-only beacons at 2 Hz;
/// - `corridor`: the same laser;
/// - `park`: range-bearing to trees at 10 Hz and range-only beacons at 2 Hz.
pub fn default_sensors(name: &str) -> Vec<Box<dyn SimSensor>> {
    let laser = || {
        let mut l = LaserSensor::new(LaserPreset::sick_lms200(LmsStep::HalfDegree));
        l.period_s = 0.2;
        Box::new(l) as Box<dyn SimSensor>
    };
    let beacons = || Box::new(BeaconRangeSensor::default()) as Box<dyn SimSensor>;
    match name {
        "office" => vec![laser(), beacons()],
        "corridor" => vec![laser()],
        "park" => vec![Box::new(RangeBearingSensor::default()), beacons()],
        _ => Vec::new(),
    }
}

fn pt(x: f64, y: f64) -> Point2 {
    Point2::new(x, y)
}

/// Walls 2.5 m high.
const OFFICE_HEIGHT: f64 = 2.5;

/// A row of five rooms between the outer wall at `y_wall` and a front wall at `y_front`, with a
/// 1 m door in the middle of each room's front.
fn room_row(polygons: &mut Vec<Polygon>, y_wall: f64, y_front: f64) {
    let h = Some(OFFICE_HEIGHT);
    let mut x = 0.0;
    for door in [3.0, 9.0, 15.0, 21.0, 27.0] {
        polygons.push(Polygon::wall(vec![pt(x, y_front), pt(door - 0.5, y_front)], h));
        x = door + 0.5;
    }
    polygons.push(Polygon::wall(vec![pt(x, y_front), pt(30.0, y_front)], h));
    for xp in [6.0, 12.0, 18.0, 24.0] {
        polygons.push(Polygon::wall(vec![pt(xp, y_wall), pt(xp, y_front)], h));
    }
}

/// An office floor of 30 × 20 m: ten rooms with doors along the north and south walls, a
/// corridor loop around a central block (2 m wide along the rooms, 3 m at the ends), two
/// pillars, desks, and four beacons (ids 100–103). Walls are 2.5 m high under a ceiling.
/// The robot starts at (1.5, 6) facing east, drives the loop and visits one room on each side.
pub fn office() -> Scenario {
    let h = Some(OFFICE_HEIGHT);
    let mut polygons = vec![Polygon::room(vec![pt(0.0, 0.0), pt(30.0, 0.0), pt(30.0, 20.0), pt(0.0, 20.0)], h)];
    polygons.push(Polygon::rectangle(ObstacleKind::Wall, pt(3.0, 7.0), pt(27.0, 13.0), h));
    room_row(&mut polygons, 0.0, 5.0);
    room_row(&mut polygons, 20.0, 15.0);
    for (lo, hi) in [((0.2, 9.8), (0.6, 10.2)), ((29.4, 9.8), (29.8, 10.2))] {
        polygons.push(Polygon::rectangle(ObstacleKind::Pillar, pt(lo.0, lo.1), pt(hi.0, hi.1), h));
    }
    for (lo, hi) in [
        ((1.0, 1.0), (2.5, 2.0)),
        ((10.5, 0.5), (11.5, 2.0)),
        ((13.0, 17.5), (14.5, 19.0)),
        ((25.0, 18.0), (28.0, 19.0)),
    ] {
        polygons.push(Polygon::rectangle(ObstacleKind::Furniture, pt(lo.0, lo.1), pt(hi.0, hi.1), Some(0.75)));
    }
    let beacons = [(100, 2.0, 8.0), (101, 28.0, 12.0), (102, 15.0, 14.0), (103, 15.0, 6.5)];
    let landmarks = beacons
        .iter()
        .map(|&(id, x, y)| Landmark { id, kind: LandmarkKind::Beacon, position: pt(x, y), radius: 0.0 })
        .collect();
    let world = World { polygons, landmarks, ceiling_height: h };
    let waypoints = vec![
        pt(9.0, 6.0),
        pt(9.0, 2.8),
        pt(9.0, 6.0),
        pt(28.5, 6.0),
        pt(28.5, 14.0),
        pt(21.0, 14.0),
        pt(21.0, 17.2),
        pt(21.0, 14.0),
        pt(1.5, 14.0),
        pt(1.5, 6.0),
    ];
    Scenario::new(
        "office",
        "an office floor: rooms with doors, a corridor loop, pillars and desks; walls 2.5 m high",
        world,
        Pose2::new(1.5, 6.0, 0.0),
        waypoints,
    )
}

/// A featureless corridor 80 m long and 2 m wide with 3 m walls and a ceiling: the robot
/// drives to the far end and back, 155 m in all, with nothing along the way to correct its
/// odometry (a laser sees two parallel lines).
pub fn corridor() -> Scenario {
    let h = Some(3.0);
    let world = World {
        polygons: vec![Polygon::room(vec![pt(0.0, 0.0), pt(80.0, 0.0), pt(80.0, 2.0), pt(0.0, 2.0)], h)],
        landmarks: vec![],
        ceiling_height: h,
    };
    Scenario::new(
        "corridor",
        "a long featureless corridor, driven to the end and back: hard for odometry and for lasers",
        world,
        Pose2::new(1.5, 1.0, 0.0),
        vec![pt(78.5, 1.0), pt(1.5, 1.0)],
    )
}

/// An outdoor park of 50 × 30 m without walls: about 60 trees (ids 1…, trunk radius
/// 0.15–0.4 m) kept at least 1.5 m from the route and 2 m from each other, a building block and
/// two benches inside the loop, and four beacons at the corners (ids 100–103). The robot drives
/// a loop of about 100 m around the building.
pub fn park() -> Scenario {
    let waypoints = vec![pt(42.0, 6.0), pt(44.0, 15.0), pt(42.0, 24.0), pt(8.0, 24.0), pt(6.0, 15.0), pt(8.0, 6.0)];
    let start = pt(8.0, 6.0);
    let mut route: Vec<Segment2> = vec![Segment2::new(start, waypoints[0])];
    route.extend(waypoints.windows(2).map(|w| Segment2::new(w[0], w[1])));
    let building = Polygon::rectangle(ObstacleKind::Wall, pt(20.0, 12.0), pt(30.0, 18.0), Some(6.0));
    let benches = [
        Polygon::rectangle(ObstacleKind::Furniture, pt(14.0, 10.0), pt(16.0, 10.6), Some(0.5)),
        Polygon::rectangle(ObstacleKind::Furniture, pt(34.0, 19.0), pt(36.0, 19.6), Some(0.5)),
    ];
    let mut polygons = vec![building];
    polygons.extend(benches);
    let free = World { polygons: polygons.clone(), ..World::default() };

    // Trees from a fixed seed, so that the park is the same whatever the simulation seed.
    let mut rng = ChaCha8Rng::seed_from_u64(0x7ae5);
    let mut landmarks: Vec<Landmark> = Vec::new();
    let mut id = 1;
    for _ in 0..400 {
        if landmarks.len() >= 60 {
            break;
        }
        let p = pt(rng.random_range(1.0..49.0), rng.random_range(1.0..29.0));
        let radius = rng.random_range(0.15..0.4);
        let clear_of_route = route.iter().all(|s| s.distance_to_point(&p) > 1.5 + radius);
        let clear_of_trees = landmarks.iter().all(|l| (l.position - p).norm() > 2.0);
        if clear_of_route && clear_of_trees && !free.inside_solid(&p) && free.clearance(&p) > 1.0 + radius {
            landmarks.push(Landmark { id, kind: LandmarkKind::Tree, position: p, radius });
            id += 1;
        }
    }
    for (i, (x, y)) in [(0.5, 0.5), (49.5, 0.5), (49.5, 29.5), (0.5, 29.5)].into_iter().enumerate() {
        landmarks.push(Landmark { id: 100 + i as u64, kind: LandmarkKind::Beacon, position: pt(x, y), radius: 0.0 });
    }
    Scenario::new(
        "park",
        "an outdoor park: trees as point landmarks, four beacons, a building and benches, a 100 m loop",
        World { polygons, landmarks, ceiling_height: None },
        Pose2::new(start.x, start.y, 0.0),
        waypoints,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_gives_a_valid_scenario_of_that_name() {
        for name in SCENARIO_NAMES {
            let s = scenario(name).unwrap();
            assert_eq!(s.name, name);
            s.world.validate().unwrap();
            assert!(s.waypoints.len() >= 2);
            assert!(s.world.clearance(&Point2::new(s.start.x, s.start.y)) > 0.5);
        }
        assert!(scenario("moon").is_none());
    }

    #[test]
    fn a_world_with_a_landmark_inside_a_solid_polygon_is_invalid() {
        let mut w = park().world;
        w.landmarks.push(Landmark { id: 999, kind: LandmarkKind::Tree, position: pt(25.0, 15.0), radius: 0.2 });
        let e = w.validate().unwrap_err().to_string();
        assert!(e.contains("landmark 999") && e.contains("inside a solid"), "{e}");
        assert!(w.polygons[0].contains(&pt(25.0, 15.0)) && !w.polygons[0].contains(&pt(19.0, 15.0)));
    }

    #[test]
    fn the_office_has_height_a_ceiling_and_many_corners() {
        let w = office().world;
        let planes = w.planes();
        assert!(planes.iter().any(|p| p.kind == super::super::PlaneKind::Ceiling));
        assert!(w.corners().len() > 40);
        assert_eq!(w.landmarks_of(LandmarkKind::Beacon).len(), 4);
    }

    #[test]
    fn the_park_has_trees_clear_of_each_other_and_none_inside_the_building_or_a_bench() {
        let w = park().world;
        let trees = w.landmarks_of(LandmarkKind::Tree);
        // The building is x 20…30, y 12…18; two trees once stood inside it.
        assert!(trees.iter().all(|t| !w.inside_solid(&t.position)), "a tree inside a solid");
        assert!(!trees.iter().any(|t| (20.0..=30.0).contains(&t.position.x) && (12.0..=18.0).contains(&t.position.y)));
        assert!(trees.len() >= 40, "{} trees", trees.len());
        for (i, a) in trees.iter().enumerate() {
            for b in &trees[i + 1..] {
                assert!((a.position - b.position).norm() > 2.0);
            }
        }
    }
}
