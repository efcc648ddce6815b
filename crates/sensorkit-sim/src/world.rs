//! The simulated world: polygons (walls, pillars, furniture) and point landmarks.

use nalgebra::Vector2;
use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::{ray_circle_intersection, NearestHit, Point2, Segment2};

/// What a polygon is, for plots and for sensors that treat them differently.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObstacleKind {
    /// Building walls.
    Wall,
    /// A pillar or column.
    Pillar,
    /// Furniture: desks, shelves, benches.
    Furniture,
}

/// On which side of a polygon's edges the free space lies; it tells convex corners from
/// concave ones.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FreeSide {
    /// Inside a closed polygon (a room seen from within).
    Inside,
    /// Outside a closed polygon (a pillar, a block of rooms, a piece of furniture).
    Outside,
    /// To the left of each edge, walking the vertices in order.
    Left,
    /// To the right of each edge, walking the vertices in order.
    Right,
}

/// A closed polygon or an open polyline whose edges are walls.
#[derive(Debug, Clone, PartialEq)]
pub struct Polygon {
    /// What it is.
    pub kind: ObstacleKind,
    /// The vertices (m), in order.
    pub vertices: Vec<Point2>,
    /// Whether the last vertex joins the first.
    pub closed: bool,
    /// Where the free space is.
    pub free_side: FreeSide,
    /// Height of its walls (m), for 3D planes; `None` for a 2D-only world.
    pub height: Option<f64>,
}

impl Polygon {
    /// A room seen from inside: a closed polygon whose interior is free space.
    pub fn room(vertices: Vec<Point2>, height: Option<f64>) -> Self {
        Polygon { kind: ObstacleKind::Wall, vertices, closed: true, free_side: FreeSide::Inside, height }
    }

    /// A solid closed polygon (pillar, furniture, block of rooms): free space is outside.
    pub fn block(kind: ObstacleKind, vertices: Vec<Point2>, height: Option<f64>) -> Self {
        Polygon { kind, vertices, closed: true, free_side: FreeSide::Outside, height }
    }

    /// An axis-aligned solid rectangle between corners `min` and `max`.
    pub fn rectangle(kind: ObstacleKind, min: Point2, max: Point2, height: Option<f64>) -> Self {
        let v = vec![min, Point2::new(max.x, min.y), max, Point2::new(min.x, max.y)];
        Polygon::block(kind, v, height)
    }

    /// An open chain of walls; for corner classification the free space is taken on its left.
    pub fn wall(vertices: Vec<Point2>, height: Option<f64>) -> Self {
        Polygon { kind: ObstacleKind::Wall, vertices, closed: false, free_side: FreeSide::Left, height }
    }

    /// True when `p` is inside this closed polygon (even-odd rule); false for an open chain.
    pub fn contains(&self, p: &Point2) -> bool {
        if !self.closed {
            return false;
        }
        let mut inside = false;
        let n = self.vertices.len();
        for i in 0..n {
            let (a, b) = (self.vertices[i], self.vertices[(i + 1) % n]);
            if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
                inside = !inside;
            }
        }
        inside
    }

    /// The edges, in vertex order (the closing edge last).
    pub fn edges(&self) -> Vec<Segment2> {
        self.edge_iter().collect()
    }

    /// The edges without allocating.
    pub(crate) fn edge_iter(&self) -> impl Iterator<Item = Segment2> + '_ {
        let n = self.vertices.len();
        let count = if self.closed && n >= 3 { n } else { n.saturating_sub(1) };
        (0..count).map(move |i| Segment2::new(self.vertices[i], self.vertices[(i + 1) % n]))
    }

    /// Twice the signed area (shoelace); positive when the vertices run counter-clockwise.
    pub fn signed_area2(&self) -> f64 {
        let n = self.vertices.len();
        (0..n)
            .map(|i| {
                let (a, b) = (self.vertices[i], self.vertices[(i + 1) % n]);
                a.x * b.y - b.x * a.y
            })
            .sum()
    }

    /// True when the free space is on the left of the edges in vertex order.
    pub fn free_on_left(&self) -> bool {
        match self.free_side {
            FreeSide::Left => true,
            FreeSide::Right => false,
            // A counter-clockwise polygon has its interior on the left.
            FreeSide::Inside => self.signed_area2() > 0.0,
            FreeSide::Outside => self.signed_area2() < 0.0,
        }
    }
}

/// What a point landmark is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LandmarkKind {
    /// A marked corner (for corner detectors; polygon corners come from [`World::corners`]).
    Corner,
    /// A tree trunk: a laser sees it as a small circle of the landmark's radius.
    Tree,
    /// A radio beacon, observed by range only; invisible to a laser.
    Beacon,
}

/// A point landmark with an identity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Landmark {
    /// Identity, unique in the world (it is the `id` of `landmarks` and `ranges` records).
    pub id: u64,
    /// What it is.
    pub kind: LandmarkKind,
    /// Position (m).
    pub position: Point2,
    /// Radius (m) of the trunk a ray can hit; 0 for a point that blocks nothing.
    pub radius: f64,
}

/// What a ray hit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HitTarget {
    /// Edge `edge` of polygon `polygon` (indices into [`World::polygons`] and [`Polygon::edges`]).
    Wall {
        /// Polygon index.
        polygon: usize,
        /// Edge index.
        edge: usize,
    },
    /// The trunk of the landmark with this id.
    Landmark(u64),
}

/// The first thing a ray meets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayHit {
    /// Distance along the ray (m).
    pub range: f64,
    /// The hit point (m).
    pub point: Point2,
    /// What was hit.
    pub target: HitTarget,
}

/// A world: polygons whose edges are walls, point landmarks, and an optional ceiling.
///
/// ```
/// use sensorkit::geometry::Point2;
/// use sensorkit::sim::{Polygon, World};
///
/// let room = Polygon::room(
///     vec![Point2::new(0.0, 0.0), Point2::new(4.0, 0.0), Point2::new(4.0, 3.0), Point2::new(0.0, 3.0)],
///     Some(2.5),
/// );
/// let world = World { polygons: vec![room], landmarks: vec![], ceiling_height: Some(2.5) };
/// world.validate()?;
/// assert_eq!(world.segments().len(), 4);
/// let hit = world.raycast(&Point2::new(1.0, 1.0), &nalgebra::Vector2::new(1.0, 0.0), 10.0).unwrap();
/// assert!((hit.range - 3.0).abs() < 1e-12);
/// # Ok::<(), sensorkit::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct World {
    /// Walls, pillars, furniture.
    pub polygons: Vec<Polygon>,
    /// Point landmarks.
    pub landmarks: Vec<Landmark>,
    /// Height of a flat ceiling (m), if there is one.
    pub ceiling_height: Option<f64>,
}

impl World {
    /// Checks that every coordinate is finite, every polygon has enough vertices (2 for a
    /// polyline, 3 for a closed polygon), heights and radii are positive (radius may be 0),
    /// landmark ids are unique and no landmark stands inside a solid polygon.
    pub fn validate(&self) -> Result<()> {
        for (i, p) in self.polygons.iter().enumerate() {
            let need = if p.closed { 3 } else { 2 };
            if p.vertices.len() < need {
                return Err(Error::invalid(format!("polygon {i} has {} vertices, needs {need}", p.vertices.len())));
            }
            if p.vertices.iter().any(|v| !(v.x.is_finite() && v.y.is_finite())) {
                return Err(Error::invalid(format!("polygon {i} has a non-finite vertex")));
            }
            if let Some(h) = p.height {
                sensorkit_core::error::ensure_positive(h, &format!("height of polygon {i}"))?;
            }
        }
        let mut ids: Vec<u64> = self.landmarks.iter().map(|l| l.id).collect();
        ids.sort_unstable();
        if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
            return Err(Error::invalid(format!("landmark id {} is used twice", w[0])));
        }
        for l in &self.landmarks {
            if !(l.position.x.is_finite() && l.position.y.is_finite() && l.radius >= 0.0 && l.radius.is_finite()) {
                return Err(Error::invalid(format!("landmark {} has a non-finite position or a bad radius", l.id)));
            }
            if self.inside_solid(&l.position) {
                return Err(Error::invalid(format!(
                    "landmark {} at ({}, {}) is inside a solid polygon (a building, pillar or furniture)",
                    l.id, l.position.x, l.position.y
                )));
            }
        }
        if let Some(h) = self.ceiling_height {
            sensorkit_core::error::ensure_positive(h, "ceiling height")?;
        }
        Ok(())
    }

    /// Every wall segment of every polygon, in polygon then edge order.
    pub fn segments(&self) -> Vec<Segment2> {
        self.polygons.iter().flat_map(|p| p.edges()).collect()
    }

    /// The landmarks of one kind.
    pub fn landmarks_of(&self, kind: LandmarkKind) -> Vec<Landmark> {
        self.landmarks.iter().copied().filter(|l| l.kind == kind).collect()
    }

    /// The first wall or tree trunk met by the ray `origin + r·direction`, `0 < r ≤ max_range`
    /// (`direction` need not be unit): the one ray-casting rule, [`NearestHit`]. `None` when
    /// nothing returns within range (a reading of +∞).
    pub fn raycast(&self, origin: &Point2, direction: &Vector2<f64>, max_range: f64) -> Option<RayHit> {
        let norm = direction.norm();
        if !(norm > 0.0 && norm.is_finite()) {
            return None;
        }
        let dir = direction / norm;
        let mut hit = NearestHit::new(max_range);
        for (pi, p) in self.polygons.iter().enumerate() {
            for (ei, e) in p.edge_iter().enumerate() {
                if let Some(r) = e.ray_intersection(origin, &dir) {
                    hit.offer(r, HitTarget::Wall { polygon: pi, edge: ei });
                }
            }
        }
        for l in self.landmarks.iter().filter(|l| l.radius > 0.0) {
            if let Some(r) = ray_circle_intersection(origin, &dir, &l.position, l.radius) {
                hit.offer(r, HitTarget::Landmark(l.id));
            }
        }
        hit.nearest().map(|(range, target)| RayHit { range, point: origin + dir * range, target })
    }

    /// True when `p` is inside a solid polygon (a block, pillar or piece of furniture: free
    /// space outside), where nothing can stand.
    pub fn inside_solid(&self, p: &Point2) -> bool {
        self.polygons.iter().any(|poly| poly.free_side == FreeSide::Outside && poly.contains(p))
    }

    /// Distance from `p` to the nearest wall or trunk (m); +∞ in an empty world.
    pub fn clearance(&self, p: &Point2) -> f64 {
        let walls = self
            .polygons
            .iter()
            .flat_map(|poly| poly.edge_iter())
            .map(|s| s.distance_to_point(p))
            .fold(f64::INFINITY, f64::min);
        let trunks = self
            .landmarks
            .iter()
            .filter(|l| l.radius > 0.0)
            .map(|l| ((p - l.position).norm() - l.radius).max(0.0))
            .fold(f64::INFINITY, f64::min);
        walls.min(trunks)
    }

    /// The rectangle holding every vertex and landmark, or `None` for an empty world.
    pub fn bounds(&self) -> Option<(Point2, Point2)> {
        let pts = self
            .polygons
            .iter()
            .flat_map(|p| p.vertices.iter().copied())
            .chain(self.landmarks.iter().map(|l| l.position));
        pts.fold(None, |acc: Option<(Point2, Point2)>, p| match acc {
            None => Some((p, p)),
            Some((lo, hi)) => {
                Some((Point2::new(lo.x.min(p.x), lo.y.min(p.y)), Point2::new(hi.x.max(p.x), hi.y.max(p.y))))
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square_room() -> World {
        let room = Polygon::room(
            vec![Point2::new(0.0, 0.0), Point2::new(4.0, 0.0), Point2::new(4.0, 4.0), Point2::new(0.0, 4.0)],
            Some(2.0),
        );
        let pillar = Polygon::rectangle(ObstacleKind::Pillar, Point2::new(2.0, 2.0), Point2::new(2.5, 2.5), Some(2.0));
        let tree = Landmark { id: 7, kind: LandmarkKind::Tree, position: Point2::new(1.0, 3.0), radius: 0.25 };
        let beacon = Landmark { id: 8, kind: LandmarkKind::Beacon, position: Point2::new(1.0, 1.5), radius: 0.0 };
        World { polygons: vec![room, pillar], landmarks: vec![tree, beacon], ceiling_height: Some(2.0) }
    }

    #[test]
    fn rays_stop_at_the_nearest_wall_pillar_or_trunk() {
        let w = square_room();
        let o = Point2::new(1.0, 1.0);
        // East: the room wall at x = 4 (the beacon at (1, 1.5) is not on this ray and blocks nothing).
        let h = w.raycast(&o, &Vector2::new(1.0, 0.0), 10.0).unwrap();
        assert!((h.range - 3.0).abs() < 1e-12);
        assert_eq!(h.target, HitTarget::Wall { polygon: 0, edge: 1 });
        // North: through the beacon, to the trunk of radius 0.25 centred 2 m away.
        let h = w.raycast(&o, &Vector2::new(0.0, 2.0), 10.0).unwrap();
        assert!((h.range - 1.75).abs() < 1e-12);
        assert_eq!(h.target, HitTarget::Landmark(7));
        // Diagonal: the pillar's corner (2, 2) at √2.
        let h = w.raycast(&o, &Vector2::new(1.0, 1.0), 10.0).unwrap();
        assert!((h.range - 2f64.sqrt()).abs() < 1e-12);
        assert!(matches!(h.target, HitTarget::Wall { polygon: 1, .. }));
        // Out of range.
        assert!(w.raycast(&o, &Vector2::new(1.0, 0.0), 2.5).is_none());
        assert!(w.raycast(&o, &Vector2::zeros(), 10.0).is_none());
    }

    #[test]
    fn clearance_is_the_distance_to_the_nearest_obstacle() {
        let w = square_room();
        assert!((w.clearance(&Point2::new(0.5, 1.0)) - 0.5).abs() < 1e-12);
        assert!((w.clearance(&Point2::new(1.0, 2.5)) - 0.25).abs() < 1e-12, "trunk surface at 0.5 − 0.25");
    }

    #[test]
    fn invalid_worlds_are_rejected() {
        let mut w = square_room();
        assert!(w.validate().is_ok());
        w.landmarks[1].id = 7;
        assert!(w.validate().is_err(), "duplicate id");
        let mut w = square_room();
        w.polygons[0].height = Some(0.0);
        assert!(w.validate().is_err());
        let mut w = square_room();
        w.polygons[1].vertices.truncate(2);
        assert!(w.validate().is_err());
        let mut w = square_room();
        w.polygons[0].vertices[0].x = f64::NAN;
        assert!(w.validate().is_err());
    }

    #[test]
    fn orientation_decides_the_free_side_of_closed_polygons() {
        let w = square_room();
        assert!(w.polygons[0].signed_area2() > 0.0);
        assert!(w.polygons[0].free_on_left(), "room, counter-clockwise: inside is on the left");
        assert!(!w.polygons[1].free_on_left(), "pillar, counter-clockwise: outside is on the right");
        let (lo, hi) = w.bounds().unwrap();
        assert_eq!((lo, hi), (Point2::new(0.0, 0.0), Point2::new(4.0, 4.0)));
    }
}
