//! The Polaroid cone model: which reflector in the beam answers, and at what range.
//!
//! An ultrasonic transducer sends a wide cone of sound and times the first echo. Walls are
//! mirrors at these wavelengths (a few mm): a wall sends the sound back to the transducer only
//! when its normal through the sensor lies inside the cone, and then the echo comes from the
//! foot of that normal, at the perpendicular distance. Seen obliquely (normal outside the
//! cone) a wall sends the sound away and is invisible. Corners, edges and thin posts diffract
//! or retro-reflect, so they answer from wherever they sit in the cone. The sensor reports the
//! first echo: the nearest reflector in the cone wins, whatever its bearing inside the beam,
//! so a reading only says "something at range r somewhere on this arc".
//!
//! ```text
//! wall (segment, line n·p = ρ):  foot f = s − (n·s − ρ) n   echoes when f lies on the segment,
//!                                |bearing(f − s) − heading| ≤ β/2 and f is in sight;  r = |f − s|
//! corner c:                      |bearing(c − s) − heading| ≤ β/2 and c in sight;      r = |c − s|
//! trunk (centre c, radius a):    |bearing(c − s) − heading| ≤ β/2;                      r = |c − s| − a
//! reading = min over the reflectors, if range_min ≤ r < range_max
//! ```

use super::params::SonarParams;
use nalgebra::Vector2;
use sensorkit_core::angle::angle_diff;
use sensorkit_core::error::Result;
use sensorkit_core::geometry::{Point2, Pose2, Segment2};
use sensorkit_sim::World;

/// A line of sight shorter than the target by more than this (m) is blocked.
const SIGHT_TOL: f64 = 1e-6;

/// What answered a sonar.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reflector {
    /// Wall `edge` of polygon `polygon` (specular echo at the foot of the normal).
    Wall {
        /// Polygon index in [`World::polygons`].
        polygon: usize,
        /// Edge index in the polygon.
        edge: usize,
    },
    /// Corner or wall end number `index` of [`World::corners`].
    Corner(usize),
    /// The trunk of the landmark with this id.
    Trunk(u64),
}

/// The first echo of one sonar firing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Echo {
    /// Range (m), before noise.
    pub range: f64,
    /// The point that echoed, world frame.
    pub point: Point2,
    /// What it was.
    pub reflector: Reflector,
}

/// The cone model over one world: its walls and corners gathered once, then
/// [`SonarModel::echo`] per firing.
#[derive(Debug, Clone)]
pub struct SonarModel<'a> {
    world: &'a World,
    /// The sensor's parameters.
    pub params: SonarParams,
    walls: Vec<(Segment2, usize, usize)>,
    corners: Vec<Point2>,
}

impl<'a> SonarModel<'a> {
    /// The model of a sonar with `params` in `world`.
    ///
    /// Errors when the parameters are out of range (see [`SonarParams::validate`]).
    pub fn new(world: &'a World, params: SonarParams) -> Result<Self> {
        params.validate()?;
        let walls = world
            .polygons
            .iter()
            .enumerate()
            .flat_map(|(pi, p)| p.edges().into_iter().enumerate().map(move |(ei, e)| (e, pi, ei)))
            .collect();
        let corners = world.corners().iter().map(|c| c.position).collect();
        Ok(SonarModel { world, params, walls, corners })
    }

    /// Whether the straight path from `from` to `to` (length `d`) is free up to `to`.
    fn in_sight(&self, from: &Point2, to: &Point2, d: f64) -> bool {
        // Anything the ray meets before the target (by more than the tolerance) blocks it.
        self.world.raycast(from, &(to - from), d - SIGHT_TOL).is_none()
    }

    /// The first echo of a sonar at `world_from_sonar` (x along its axis), without noise;
    /// `None` when nothing in the cone answers within `[range_min, range_max)`.
    pub fn echo(&self, world_from_sonar: &Pose2) -> Option<Echo> {
        let s = Point2::new(world_from_sonar.x, world_from_sonar.y);
        let half = 0.5 * self.params.beam_width;
        let heading = world_from_sonar.theta;
        let in_cone = |v: &Vector2<f64>| angle_diff(v.y.atan2(v.x), heading).abs() <= half;
        let mut best: Option<Echo> = None;
        let mut offer = |range: f64, point: Point2, reflector: Reflector| {
            if self.params.is_echo(range) && best.is_none_or(|b| range < b.range) {
                best = Some(Echo { range, point, reflector });
            }
        };
        for &(seg, polygon, edge) in &self.walls {
            let e = seg.end - seg.start;
            let len2 = e.norm_squared();
            if !(len2 > 0.0) {
                continue;
            }
            let u = (s - seg.start).dot(&e) / len2;
            if !(0.0..=1.0).contains(&u) {
                continue;
            }
            let foot = seg.start + e * u;
            let v = foot - s;
            let d = v.norm();
            // Cheap tests first: range and cone, then the ray cast.
            if d > 0.0 && d < self.params.range_max && in_cone(&v) && self.in_sight(&s, &foot, d) {
                offer(d, foot, Reflector::Wall { polygon, edge });
            }
        }
        for (i, c) in self.corners.iter().enumerate() {
            let v = c - s;
            let d = v.norm();
            if d > 0.0 && d < self.params.range_max && in_cone(&v) && self.in_sight(&s, c, d) {
                offer(d, *c, Reflector::Corner(i));
            }
        }
        for l in &self.world.landmarks {
            if l.radius > 0.0 {
                let v = l.position - s;
                let d = v.norm() - l.radius;
                if d > 0.0 && d < self.params.range_max && in_cone(&v) {
                    let point = s + v * (d / v.norm());
                    if self.in_sight(&s, &point, d) {
                        offer(d, point, Reflector::Trunk(l.id));
                    }
                }
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sensorkit_sim::Polygon;

    fn room() -> World {
        // 6 × 4 m room, corners at (0,0), (6,0), (6,4), (0,4).
        let room = Polygon::room(
            vec![Point2::new(0.0, 0.0), Point2::new(6.0, 0.0), Point2::new(6.0, 4.0), Point2::new(0.0, 4.0)],
            None,
        );
        World { polygons: vec![room], landmarks: vec![], ceiling_height: None }
    }

    #[test]
    fn a_wall_echoes_at_the_perpendicular_distance_when_its_normal_is_in_the_cone() {
        let w = room();
        let m = SonarModel::new(&w, SonarParams::default()).unwrap();
        // At (2, 1) looking 10° off the normal of the south wall (y = 0): the normal is within
        // ±12.5°, so the echo is the perpendicular distance 1 m, not the 1/cos(10°) of the axis.
        let e = m.echo(&Pose2::new(2.0, 1.0, (-90f64 + 10.0).to_radians())).unwrap();
        assert!((e.range - 1.0).abs() < 1e-12, "{e:?}");
        assert!(matches!(e.reflector, Reflector::Wall { .. }));
        assert!((e.point - Point2::new(2.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn a_wall_seen_obliquely_vanishes_and_the_far_corner_answers() {
        let w = room();
        let m = SonarModel::new(&w, SonarParams::default()).unwrap();
        // At (3, 2) looking at the corner (6, 4): bearing atan2(2, 3) = 33.7°, the east wall's
        // normal (0°) and the north wall's normal (90°) are both outside ±12.5°: only the corner.
        let heading = 2f64.atan2(3.0);
        let e = m.echo(&Pose2::new(3.0, 2.0, heading)).unwrap();
        assert_eq!(e.reflector, Reflector::Corner(2));
        assert!((e.range - 13f64.sqrt()).abs() < 1e-12, "{e:?}");
        // Turned 20° away from the corner (53.7°): no normal and no corner in the cone.
        assert!(m.echo(&Pose2::new(3.0, 2.0, heading + 0.35)).is_none());
    }

    #[test]
    fn the_nearest_reflector_in_the_cone_wins() {
        let w = room();
        let m = SonarModel::new(&w, SonarParams { beam_width: 60f64.to_radians(), ..SonarParams::default() }).unwrap();
        // At (5, 1) looking at 0°: the east wall at 1 m (normal in the cone) and the corner
        // (6, 0) at √2 (−45°, outside ±30°); the wall wins.
        let e = m.echo(&Pose2::new(5.0, 1.0, 0.0)).unwrap();
        assert!((e.range - 1.0).abs() < 1e-12 && matches!(e.reflector, Reflector::Wall { edge: 1, .. }));
        // Turned to −25°: the corner at √2 is now in the cone, but the east wall's normal (0°)
        // still is and it is nearer.
        let e = m.echo(&Pose2::new(5.0, 1.0, -25f64.to_radians())).unwrap();
        assert!((e.range - 1.0).abs() < 1e-12);
        // Turned to −65°: the south wall's normal (−90°) is in, at 1 m; the corner at √2 too.
        let e = m.echo(&Pose2::new(5.0, 1.0, -65f64.to_radians())).unwrap();
        assert!((e.range - 1.0).abs() < 1e-12 && matches!(e.reflector, Reflector::Wall { edge: 0, .. }));
    }

    #[test]
    fn a_pillar_hides_the_wall_behind_it_and_its_own_corner_echoes() {
        let mut w = room();
        w.polygons.push(Polygon::rectangle(
            sensorkit_sim::ObstacleKind::Pillar,
            Point2::new(3.8, 1.8),
            Point2::new(4.2, 2.2),
            None,
        ));
        let m = SonarModel::new(&w, SonarParams::default()).unwrap();
        // At (1, 2) looking east: the pillar's west face at 2.8 m hides the east wall (5 m).
        let e = m.echo(&Pose2::new(1.0, 2.0, 0.0)).unwrap();
        assert!((e.range - 2.8).abs() < 1e-12, "{e:?}");
        assert!(matches!(e.reflector, Reflector::Wall { polygon: 1, .. }));
    }

    #[test]
    fn too_close_readings_are_not_echoes() {
        let w = room();
        let m = SonarModel::new(&w, SonarParams::default()).unwrap();
        // 0.1 m from the west wall, below range_min = 0.15: nothing else in the cone within range.
        assert!(m.echo(&Pose2::new(0.1, 2.0, std::f64::consts::PI)).is_none());
        assert!(SonarModel::new(&w, SonarParams { beam_width: 0.0, ..SonarParams::default() }).is_err());
    }
}
