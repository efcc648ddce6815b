//! Ray casting against segments and circles, with one rule for what counts as a hit.
//!
//! Every simulated range sensor (the laser's ideal ranges, the simulator's world) casts its
//! beams here, so that they agree on what a return is. The rule follows REP 117 and
//! INTERFACES.md: a hit at distance `r` is a return when `0 < r ≤ max_range`; a ray with no
//! return reads +∞ (the caller's choice of "no return"). A hit at `r = 0` (a sensor on a wall)
//! or behind the origin is none; among returns the nearest wins and ties keep the first target
//! offered.

use super::{Point2, Segment2};
use nalgebra::Vector2;

/// The nearest return among the hits offered along one ray (see the module docs for the rule).
///
/// ```
/// use sensorkit::geometry::NearestHit;
/// let mut hit = NearestHit::new(5.0);
/// hit.offer(0.0, "sensor housing"); // r = 0: no return
/// hit.offer(7.0, "far wall"); // beyond the range
/// hit.offer(3.0, "wall");
/// hit.offer(3.0, "same distance"); // ties keep the first
/// assert_eq!(hit.nearest(), Some((3.0, "wall")));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NearestHit<T> {
    max_range: f64,
    best: Option<(f64, T)>,
}

impl<T> NearestHit<T> {
    /// No hit yet, on a ray that returns up to `max_range` (m).
    pub fn new(max_range: f64) -> Self {
        NearestHit { max_range, best: None }
    }

    /// Whether a hit at `r` is a return: `0 < r ≤ max_range` (false for NaN).
    pub fn is_return(&self, r: f64) -> bool {
        r > 0.0 && r <= self.max_range
    }

    /// Offers a hit of `target` at distance `r`; kept when it is a return nearer than the best.
    pub fn offer(&mut self, r: f64, target: T) {
        if self.is_return(r) && self.best.as_ref().is_none_or(|(b, _)| r < *b) {
            self.best = Some((r, target));
        }
    }

    /// The nearest return and its target, or `None` (no return: +∞).
    pub fn nearest(self) -> Option<(f64, T)> {
        self.best
    }
}

/// The distance `r ≥ 0` at which the ray `origin + r·direction` (unit `direction`) first meets
/// the circle of centre `center` and radius `radius` from outside, or `None`.
///
/// ```text
/// |o + r d − c|² = ρ²  →  r² + 2 r (d·w) + |w|² − ρ² = 0,  w = o − c,  r = −d·w − √((d·w)² − |w|² + ρ²)
/// ```
pub fn ray_circle_intersection(origin: &Point2, direction: &Vector2<f64>, center: &Point2, radius: f64) -> Option<f64> {
    let w = origin - center;
    let b = direction.dot(&w);
    let disc = b * b - (w.norm_squared() - radius * radius);
    if !(disc >= 0.0) {
        return None;
    }
    let r = -b - disc.sqrt();
    (r >= 0.0).then_some(r)
}

/// The nearest return among `segments` of the ray `origin + r·direction` (unit `direction`):
/// `(range, index of the segment)`, or `None` when nothing returns within `max_range`.
pub fn ray_cast_segments(
    segments: impl IntoIterator<Item = Segment2>,
    origin: &Point2,
    direction: &Vector2<f64>,
    max_range: f64,
) -> Option<(f64, usize)> {
    let mut hit = NearestHit::new(max_range);
    for (k, s) in segments.into_iter().enumerate() {
        if let Some(r) = s.ray_intersection(origin, direction) {
            hit.offer(r, k);
        }
    }
    hit.nearest()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nearest_return_wins_and_a_hit_at_zero_range_is_none() {
        let walls = [
            Segment2::new(Point2::new(3.0, -1.0), Point2::new(3.0, 1.0)),
            Segment2::new(Point2::new(2.0, -1.0), Point2::new(2.0, 1.0)),
            Segment2::new(Point2::new(0.0, -1.0), Point2::new(0.0, 1.0)),
        ];
        let east = Vector2::new(1.0, 0.0);
        assert_eq!(ray_cast_segments(walls, &Point2::origin(), &east, 10.0), Some((2.0, 1)));
        // Exactly at the range limit is a return; beyond is none.
        assert_eq!(ray_cast_segments(walls, &Point2::origin(), &east, 2.0), Some((2.0, 1)));
        assert_eq!(ray_cast_segments(walls, &Point2::origin(), &east, 1.5), None);
        // The origin lies on wall 2 (r = 0 exactly): not a return.
        assert_eq!(ray_cast_segments(walls, &Point2::origin(), &-east, 10.0), None);
        assert_eq!(ray_cast_segments(walls, &Point2::origin(), &east, f64::NAN), None);
    }

    #[test]
    fn a_ray_meets_a_circle_at_its_near_side() {
        let c = Point2::new(3.0, 0.0);
        let r = ray_circle_intersection(&Point2::origin(), &Vector2::new(1.0, 0.0), &c, 0.5).unwrap();
        assert!((r - 2.5).abs() < 1e-12);
        assert!(ray_circle_intersection(&Point2::origin(), &Vector2::new(0.0, 1.0), &c, 0.5).is_none());
        assert!(ray_circle_intersection(&Point2::origin(), &Vector2::new(-1.0, 0.0), &c, 0.5).is_none(), "behind");
    }
}
