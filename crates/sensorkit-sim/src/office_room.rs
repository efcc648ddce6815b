//! The office room of the peer line-extraction benchmark (`bench-peers/_common.py`), as a
//! simulator world, and the seeded sensor poses the line-extraction evaluation scores from.

use super::world::{ObstacleKind, Polygon, World};
use rand::{Rng, SeedableRng};
use sensorkit_core::geometry::{Point2, Pose2};

/// The office room of the peer benchmark: an 8 m × 5 m room with a niche in its east wall, and
/// a free-standing 1 m × 0.8 m box. 2D only (no heights, no ceiling), no landmarks.
///
/// [`World::segments`] lists the room's eight walls counter-clockwise from `(−3, −1)`, then the
/// box's four sides from `(1, 1.5)`.
pub fn office_room() -> World {
    let p = |x: f64, y: f64| Point2::new(x, y);
    let room = Polygon::room(
        vec![
            p(-3.0, -1.0),
            p(5.0, -1.0),
            p(5.0, 2.0),
            p(4.0, 2.0),
            p(4.0, 3.0),
            p(5.0, 3.0),
            p(5.0, 4.0),
            p(-3.0, 4.0),
        ],
        None,
    );
    let desk = Polygon::rectangle(ObstacleKind::Furniture, p(1.0, 1.5), p(2.0, 2.3), None);
    World { polygons: vec![room, desk], landmarks: Vec::new(), ceiling_height: None }
}

/// `count` seeded sensor poses in the office room, at least 0.3 m from every wall and outside
/// the box, with uniform heading.
pub fn office_room_poses(count: usize, seed: u64) -> Vec<Pose2> {
    let world = office_room();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(count);
    while out.len() < count {
        let p = Point2::new(rng.random_range(-2.7..4.7), rng.random_range(-0.7..3.7));
        let inside_box = (1.0..=2.0).contains(&p.x) && (1.5..=2.3).contains(&p.y);
        if inside_box || world.clearance(&p) < 0.3 {
            continue;
        }
        out.push(Pose2::new(p.x, p.y, rng.random_range(-std::f64::consts::PI..std::f64::consts::PI)));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;
    use sensorkit_sensors::laser::simulate::{ideal_ranges, ideal_ranges_with};
    use sensorkit_sensors::laser::{LaserPreset, LmsStep};

    #[test]
    fn the_office_room_has_the_peer_benchmarks_twelve_walls() {
        let walls = office_room().segments();
        assert_eq!(walls.len(), 12);
        assert_eq!((walls[0].start, walls[0].end), (Point2::new(-3.0, -1.0), Point2::new(5.0, -1.0)));
        assert_eq!((walls[7].start, walls[7].end), (Point2::new(-3.0, 4.0), Point2::new(-3.0, -1.0)));
        assert_eq!((walls[8].start, walls[11].end), (Point2::new(1.0, 1.5), Point2::new(1.0, 1.5)));
        let poses = office_room_poses(50, 3);
        assert!(poses.iter().all(|q| office_room().clearance(&Point2::new(q.x, q.y)) >= 0.3));
    }

    #[test]
    fn the_laser_and_the_world_cast_the_same_ranges_by_one_rule() {
        // From poses in the room and from one on the east wall (x = 5, where a ray along the
        // wall's normal starts at r = 0): a hit at r = 0 is no return under REP 117, and both
        // casters must agree beam by beam, +∞ for no return.
        let world = office_room();
        let walls = world.segments();
        let preset = LaserPreset { range_max: 4.0, ..LaserPreset::sick_lms200(LmsStep::HalfDegree) }.with_beams(721);
        let full = LaserPreset {
            angle_min: -std::f64::consts::PI,
            angle_increment: 2.0 * std::f64::consts::PI / 721.0,
            ..preset
        };
        let mut poses = office_room_poses(5, 1);
        poses.push(Pose2::new(5.0, 0.0, std::f64::consts::PI));
        for pose in &poses {
            let by_laser = ideal_ranges(&walls, &full, pose);
            let by_world = ideal_ranges_with(&full, pose, |o, d, max| world.raycast(o, d, max).map(|h| (h.range, 0)));
            for (i, (a, b)) in by_laser.iter().zip(&by_world).enumerate() {
                // The world normalizes the beam direction: the ranges agree to rounding.
                assert!(a.0 == b.0 || (a.0 - b.0).abs() < 1e-12, "pose {pose:?} beam {i}: {} vs {}", a.0, b.0);
                assert!(a.0 > 0.0 && (a.0 <= 4.0 || a.0 == f64::INFINITY));
            }
        }
        // On the wall, facing away from the room: the wall itself at r = 0 is no return.
        let out = Vector2::new(1.0, 0.0);
        assert!(world.raycast(&Point2::new(5.0, 0.0), &out, 10.0).is_none());
    }
}
