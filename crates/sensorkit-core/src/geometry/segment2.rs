//! Line segments: the walls of a simulated world and the extent of extracted lines.

use super::{Line2, Point2};
use nalgebra::Vector2;

/// A segment from `start` to `end`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment2 {
    /// First endpoint.
    pub start: Point2,
    /// Second endpoint.
    pub end: Point2,
}

impl Segment2 {
    /// A segment between two points.
    pub fn new(start: Point2, end: Point2) -> Self {
        Segment2 { start, end }
    }

    /// Length (m).
    pub fn length(&self) -> f64 {
        (self.end - self.start).norm()
    }

    /// The supporting line, or `None` for a degenerate (zero-length) segment.
    pub fn line(&self) -> Option<Line2> {
        Line2::from_points(&self.start, &self.end)
    }

    /// The point at parameter `s` (0 at `start`, 1 at `end`).
    pub fn point_at(&self, s: f64) -> Point2 {
        self.start + (self.end - self.start) * s
    }

    /// Distance from `p` to the nearest point of the segment.
    pub fn distance_to_point(&self, p: &Point2) -> f64 {
        let d = self.end - self.start;
        let len2 = d.norm_squared();
        let s = if len2 > 0.0 { ((p - self.start).dot(&d) / len2).clamp(0.0, 1.0) } else { 0.0 };
        (p - self.point_at(s)).norm()
    }

    /// The distance `r ≥ 0` along the ray `origin + r·direction` (unit `direction`) at which
    /// it hits the segment, or `None` when it misses (parallel rays miss).
    pub fn ray_intersection(&self, origin: &Point2, direction: &Vector2<f64>) -> Option<f64> {
        let e = self.end - self.start;
        let denom = direction.x * e.y - direction.y * e.x; // dir × e
        if denom.abs() < 1e-15 {
            return None;
        }
        let w = self.start - origin;
        let r = (w.x * e.y - w.y * e.x) / denom; // (w × e) / (dir × e)
        let s = (w.x * direction.y - w.y * direction.x) / denom; // (w × dir) / (dir × e)
        (r >= 0.0 && (0.0..=1.0).contains(&s)).then_some(r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ray_hits_a_wall_at_its_distance() {
        let wall = Segment2::new(Point2::new(2.0, -1.0), Point2::new(2.0, 1.0));
        let r = wall.ray_intersection(&Point2::origin(), &Vector2::new(1.0, 0.0)).unwrap();
        assert!((r - 2.0).abs() < 1e-15);
        let d = Vector2::new(1.0, 1.0).normalize();
        assert!(wall.ray_intersection(&Point2::origin(), &d).is_none(), "hits the line at y = 2, beyond the end");
        assert!(wall.ray_intersection(&Point2::origin(), &Vector2::new(-1.0, 0.0)).is_none(), "behind");
        assert!(wall.ray_intersection(&Point2::origin(), &Vector2::new(0.0, 1.0)).is_none(), "parallel");
    }

    #[test]
    fn distance_to_point_uses_the_nearest_endpoint_beyond_the_ends() {
        let s = Segment2::new(Point2::new(0.0, 0.0), Point2::new(4.0, 0.0));
        assert!((s.distance_to_point(&Point2::new(2.0, 3.0)) - 3.0).abs() < 1e-15);
        assert!((s.distance_to_point(&Point2::new(7.0, 4.0)) - 5.0).abs() < 1e-15);
        assert!((s.length() - 4.0).abs() < 1e-15);
        assert!(Segment2::new(Point2::origin(), Point2::origin()).line().is_none());
    }
}
