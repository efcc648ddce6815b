//! Ground-truth features of a world: wall segments and lines, corners, and 3D planes.
//!
//! Feature extractors (lines, corners, planes) are scored against these.

use super::world::World;
use nalgebra::Vector3;
use sensorkit_core::angle::angle_diff;
use sensorkit_core::geometry::{Line2, Plane3, Point2, Point3, Segment2};

/// Tolerance (m) for "this wall end touches that wall"; scenario coordinates are exact
/// decimals, so anything closer than a micrometre is a junction.
const TOUCH_TOL: f64 = 1e-6;

/// One wall segment with its supporting line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall {
    /// The segment (m), world frame.
    pub segment: Segment2,
    /// Its supporting line in Hessian form, world frame (ρ ≥ 0).
    pub line: Line2,
    /// Index of the polygon in [`World::polygons`].
    pub polygon: usize,
    /// Index of the edge in the polygon's edges.
    pub edge: usize,
    /// Height (m), when the polygon has one.
    pub height: Option<f64>,
}

/// How a corner looks from the free space.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CornerKind {
    /// The obstacle points into the free space (a pillar's corner); opening > π.
    Convex,
    /// An inside corner (a room's corner, a T-junction); opening < π.
    Concave,
    /// The free end of a wall (a door jamb); opening 2π.
    WallEnd,
}

/// A corner where walls meet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Corner {
    /// Position (m), world frame.
    pub position: Point2,
    /// Convex, concave or a wall end.
    pub kind: CornerKind,
    /// The angle of free space around the corner (rad), in (0, 2π].
    pub opening: f64,
    /// Index of the polygon in [`World::polygons`].
    pub polygon: usize,
    /// Index of the vertex in the polygon.
    pub vertex: usize,
}

/// What a plane is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlaneKind {
    /// A vertical wall.
    Wall,
    /// The floor, z = 0.
    Floor,
    /// The ceiling.
    Ceiling,
}

/// A plane of the 3D world with its extent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldPlane {
    /// The plane `n·p + d = 0` in the world frame, normal toward the world origin (d ≥ 0).
    pub plane: Plane3,
    /// Wall, floor or ceiling.
    pub kind: PlaneKind,
    /// For a wall, its footprint on the floor.
    pub segment: Option<Segment2>,
    /// Lowest z of the patch (m).
    pub z_min: f64,
    /// Highest z of the patch (m).
    pub z_max: f64,
}

impl World {
    /// Every wall segment with its line, skipping zero-length edges.
    pub fn walls(&self) -> Vec<Wall> {
        let mut out = Vec::new();
        for (pi, p) in self.polygons.iter().enumerate() {
            for (ei, segment) in p.edges().into_iter().enumerate() {
                if let Some(line) = segment.line() {
                    out.push(Wall { segment, line, polygon: pi, edge: ei, height: p.height });
                }
            }
        }
        out
    }

    /// The distinct supporting lines of the walls, world frame: segments on the same line
    /// (a wall broken by doors) give one line. Two lines are the same when ρ and α agree to 1e-9.
    pub fn wall_lines(&self) -> Vec<Line2> {
        let mut out: Vec<Line2> = Vec::new();
        for w in self.walls() {
            let same = |l: &Line2| (l.rho - w.line.rho).abs() < 1e-9 && angle_diff(l.alpha, w.line.alpha).abs() < 1e-9;
            if !out.iter().any(same) {
                out.push(w.line);
            }
        }
        out
    }

    /// The corners: vertices where two edges of a polygon meet at an angle (collinear vertices
    /// are not corners), classified from the polygon's free side; the ends of open polylines,
    /// which are either T-junctions against another wall (two concave corners, one on each
    /// side) or free wall ends.
    ///
    /// ```text
    /// turn   = atan2(a × b, a · b)       a, b: the edges into and out of the vertex
    /// opening = π − turn  (free space on the left),  π + turn  (on the right)
    /// ```
    pub fn corners(&self) -> Vec<Corner> {
        let mut out = Vec::new();
        let segments = self.walls();
        for (pi, p) in self.polygons.iter().enumerate() {
            let n = p.vertices.len();
            let left = p.free_on_left();
            for vi in 0..n {
                let interior = p.closed || (vi > 0 && vi + 1 < n);
                let position = p.vertices[vi];
                if interior {
                    let a = position - p.vertices[(vi + n - 1) % n];
                    let b = p.vertices[(vi + 1) % n] - position;
                    let turn = (a.x * b.y - a.y * b.x).atan2(a.dot(&b));
                    if turn.abs() < 1e-9 || a.norm() == 0.0 || b.norm() == 0.0 {
                        continue;
                    }
                    let opening = if left { std::f64::consts::PI - turn } else { std::f64::consts::PI + turn };
                    let kind = if opening > std::f64::consts::PI { CornerKind::Convex } else { CornerKind::Concave };
                    out.push(Corner { position, kind, opening, polygon: pi, vertex: vi });
                    continue;
                }
                // The end of an open polyline: its edge points away from the end.
                let along = if vi == 0 { p.vertices[1] - position } else { p.vertices[n - 2] - position };
                let host = segments.iter().find(|w| {
                    !(w.polygon == pi && (w.edge == 0 && vi == 0 || w.edge + 2 == n && vi + 1 == n))
                        && w.segment.distance_to_point(&position) < TOUCH_TOL
                });
                match host {
                    Some(w) if along.norm() > 0.0 => {
                        let e = w.segment.end - w.segment.start;
                        let phi = (along.dot(&e) / (along.norm() * e.norm())).clamp(-1.0, 1.0).acos();
                        for opening in [phi, std::f64::consts::PI - phi] {
                            out.push(Corner { position, kind: CornerKind::Concave, opening, polygon: pi, vertex: vi });
                        }
                    }
                    _ => out.push(Corner {
                        position,
                        kind: CornerKind::WallEnd,
                        opening: std::f64::consts::TAU,
                        polygon: pi,
                        vertex: vi,
                    }),
                }
            }
        }
        out
    }

    /// The 3D planes: one vertical plane per wall of a polygon with a height, the floor z = 0
    /// when any polygon has a height, and the ceiling when the world has one.
    pub fn planes(&self) -> Vec<WorldPlane> {
        let mut out = Vec::new();
        for w in self.walls() {
            let Some(h) = w.height else { continue };
            let e = w.segment.end - w.segment.start;
            let n = Vector3::new(-e.y, e.x, 0.0);
            let a = Point3::new(w.segment.start.x, w.segment.start.y, 0.0);
            if let Some(plane) = Plane3::new(n, -n.dot(&a.coords)) {
                out.push(WorldPlane { plane, kind: PlaneKind::Wall, segment: Some(w.segment), z_min: 0.0, z_max: h });
            }
        }
        let top = self.polygons.iter().filter_map(|p| p.height).fold(0.0, f64::max);
        if top > 0.0 {
            if let Some(plane) = Plane3::new(Vector3::z(), 0.0) {
                out.push(WorldPlane { plane, kind: PlaneKind::Floor, segment: None, z_min: 0.0, z_max: 0.0 });
            }
        }
        if let Some(h) = self.ceiling_height {
            if let Some(plane) = Plane3::new(Vector3::z(), -h) {
                out.push(WorldPlane { plane, kind: PlaneKind::Ceiling, segment: None, z_min: h, z_max: h });
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::super::world::{ObstacleKind, Polygon};
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    /// A 6 × 4 room (counter-clockwise), a 1 × 1 pillar, and a partition wall from the south
    /// wall at x = 2 up to (2, 2) and then east to (3, 2), ending free.
    fn world() -> World {
        let room = Polygon::room(
            vec![Point2::new(0.0, 0.0), Point2::new(6.0, 0.0), Point2::new(6.0, 4.0), Point2::new(0.0, 4.0)],
            Some(2.5),
        );
        let pillar = Polygon::rectangle(ObstacleKind::Pillar, Point2::new(4.0, 2.0), Point2::new(5.0, 3.0), Some(2.5));
        let wall = Polygon::wall(vec![Point2::new(2.0, 0.0), Point2::new(2.0, 2.0), Point2::new(3.0, 2.0)], None);
        World { polygons: vec![room, pillar, wall], landmarks: vec![], ceiling_height: Some(2.5) }
    }

    #[test]
    fn room_corners_are_concave_and_pillar_corners_convex() {
        let corners = world().corners();
        let room: Vec<&Corner> = corners.iter().filter(|c| c.polygon == 0).collect();
        assert_eq!(room.len(), 4);
        assert!(room.iter().all(|c| c.kind == CornerKind::Concave && (c.opening - FRAC_PI_2).abs() < 1e-12));
        assert_eq!(room[2].position, Point2::new(6.0, 4.0));
        let pillar: Vec<&Corner> = corners.iter().filter(|c| c.polygon == 1).collect();
        assert_eq!(pillar.len(), 4);
        assert!(pillar.iter().all(|c| c.kind == CornerKind::Convex && (c.opening - 1.5 * PI).abs() < 1e-12));
        assert_eq!(pillar[0].position, Point2::new(4.0, 2.0));
    }

    #[test]
    fn a_partition_makes_a_t_junction_a_bend_and_a_free_end() {
        let corners: Vec<Corner> = world().corners().into_iter().filter(|c| c.polygon == 2).collect();
        // The T-junction on the south wall: two inside corners of π/2.
        let t: Vec<&Corner> = corners.iter().filter(|c| c.position == Point2::new(2.0, 0.0)).collect();
        assert_eq!(t.len(), 2);
        assert!(t.iter().all(|c| c.kind == CornerKind::Concave && (c.opening - FRAC_PI_2).abs() < 1e-12));
        // The bend at (2, 2): walking north then east turns right, so with free space on the
        // left the opening is 3π/2: convex from that side.
        let bend = corners.iter().find(|c| c.position == Point2::new(2.0, 2.0)).unwrap();
        assert_eq!(bend.kind, CornerKind::Convex);
        assert!((bend.opening - 1.5 * PI).abs() < 1e-12);
        let end = corners.iter().find(|c| c.position == Point2::new(3.0, 2.0)).unwrap();
        assert_eq!(end.kind, CornerKind::WallEnd);
    }

    #[test]
    fn collinear_vertices_are_not_corners() {
        let p = Polygon::wall(vec![Point2::new(0.0, 0.0), Point2::new(1.0, 0.0), Point2::new(2.0, 0.0)], None);
        let w = World { polygons: vec![p], ..World::default() };
        let c = w.corners();
        assert_eq!(c.len(), 2);
        assert!(c.iter().all(|c| c.kind == CornerKind::WallEnd));
    }

    #[test]
    fn wall_lines_are_in_hessian_form_and_merge_collinear_walls() {
        let w = world();
        let walls = w.walls();
        assert_eq!(walls.len(), 4 + 4 + 2);
        // The room's east wall x = 6: ρ = 6, α = 0.
        let east = walls[1].line;
        assert!((east.rho - 6.0).abs() < 1e-12 && east.alpha.abs() < 1e-12);
        // The north wall y = 4: ρ = 4, α = π/2.
        assert!((walls[2].line.rho - 4.0).abs() < 1e-12 && (walls[2].line.alpha - FRAC_PI_2).abs() < 1e-12);
        // The partition's second edge y = 2 is the same line as the pillar's south edge.
        let lines = w.wall_lines();
        assert_eq!(lines.len(), 4 + 4 + 2 - 1);
        assert!(lines.iter().all(|l| l.rho >= 0.0));
    }

    #[test]
    fn walls_with_height_give_vertical_planes_floor_and_ceiling() {
        let planes = world().planes();
        // 8 walls with a height (the partition has none), floor, ceiling.
        assert_eq!(planes.len(), 10);
        let east = planes[1];
        assert_eq!(east.kind, PlaneKind::Wall);
        // x = 6, normal toward the origin: (−1, 0, 0), d = 6.
        assert!((east.plane.normal.x + 1.0).abs() < 1e-12 && (east.plane.d - 6.0).abs() < 1e-12);
        assert!((east.z_max - 2.5).abs() < 1e-12);
        let ceiling = planes.iter().find(|p| p.kind == PlaneKind::Ceiling).unwrap();
        assert!((ceiling.plane.normal.z + 1.0).abs() < 1e-12 && (ceiling.plane.d - 2.5).abs() < 1e-12);
        let floor = planes.iter().find(|p| p.kind == PlaneKind::Floor).unwrap();
        assert!(floor.plane.d.abs() < 1e-12);
        for p in &planes {
            if let Some(s) = p.segment {
                let mid = s.point_at(0.5);
                assert!(p.plane.signed_distance(&Point3::new(mid.x, mid.y, 1.0)).abs() < 1e-12);
            }
        }
    }
}
