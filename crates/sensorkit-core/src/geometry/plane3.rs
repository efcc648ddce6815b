//! Planes `n·p + d = 0` with a unit normal that points toward the sensor (d ≥ 0).

use super::{Point3, Transform3};
use nalgebra::{Unit, Vector3};

/// A plane `n·p + d = 0`, with `|n| = 1` and `d ≥ 0` (the frame's origin is on the side the
/// normal points to).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane3 {
    /// Unit normal, pointing toward the origin.
    pub normal: Unit<Vector3<f64>>,
    /// Distance from the origin (m), ≥ 0.
    pub d: f64,
}

impl Plane3 {
    /// A plane from any non-zero normal and offset `n·p + d = 0`; normalized so that |n| = 1,
    /// d ≥ 0. `None` when `n` is zero or not finite.
    pub fn new(normal: Vector3<f64>, d: f64) -> Option<Self> {
        let len = normal.norm();
        if !(len > 0.0 && len.is_finite() && d.is_finite()) {
            return None;
        }
        let (n, d) = (normal / len, d / len);
        let (n, d) = if d < 0.0 { (-n, -d) } else { (n, d) };
        Some(Plane3 { normal: Unit::new_unchecked(n), d })
    }

    /// The plane through three points, or `None` when they are collinear.
    pub fn from_points(a: &Point3, b: &Point3, c: &Point3) -> Option<Self> {
        let n = (b - a).cross(&(c - a));
        // Relative test: |n| is |ab||ac| sin(angle).
        let scale = (b - a).norm() * (c - a).norm();
        if !(n.norm() > 1e-12 * scale) {
            return None;
        }
        Plane3::new(n, -n.dot(&a.coords))
    }

    /// Signed distance `n·p + d` (positive on the origin's side).
    pub fn signed_distance(&self, p: &Point3) -> f64 {
        self.normal.dot(&p.coords) + self.d
    }

    /// The plane in frame a, given this plane in frame b and `a_from_b`:
    /// `n_a = R n_b`, `d_a = d_b − n_a·t` (then flipped so that d ≥ 0).
    pub fn transform(&self, a_from_b: &Transform3) -> Plane3 {
        let n = a_from_b.rotation * self.normal.into_inner();
        let d = self.d - n.dot(&a_from_b.translation.vector);
        let (n, d) = if d < 0.0 { (-n, -d) } else { (n, d) };
        Plane3 { normal: Unit::new_normalize(n), d }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    #[test]
    fn floor_below_the_sensor_has_upward_normal() {
        // z = −1.2 seen from the origin: n = (0, 0, 1), d = 1.2.
        let p = Plane3::from_points(
            &Point3::new(0.0, 0.0, -1.2),
            &Point3::new(1.0, 0.0, -1.2),
            &Point3::new(0.0, 1.0, -1.2),
        )
        .unwrap();
        assert!((p.normal.into_inner() - Vector3::z()).norm() < 1e-15 && (p.d - 1.2).abs() < 1e-15);
        assert!(
            Plane3::from_points(&Point3::origin(), &Point3::new(1.0, 1.0, 1.0), &Point3::new(2.0, 2.0, 2.0)).is_none()
        );
        assert!(Plane3::new(Vector3::zeros(), 1.0).is_none());
    }

    #[test]
    fn transformed_plane_contains_transformed_points() {
        let plane_in_b = Plane3::new(Vector3::new(0.3, -0.2, 0.9), 2.0).unwrap();
        let a_from_b = Transform3::from_parts(
            Translation3::new(0.5, -3.0, 1.0),
            UnitQuaternion::from_euler_angles(0.1, -0.4, 2.0),
        );
        let plane_in_a = plane_in_b.transform(&a_from_b);
        assert!(plane_in_a.d >= 0.0);
        for q in [Point3::new(1.0, 2.0, 0.0), Point3::new(-4.0, 0.5, 3.0)] {
            // Project q onto the plane in b, then move it to a.
            let on_b = q - plane_in_b.normal.into_inner() * plane_in_b.signed_distance(&q);
            assert!(plane_in_a.signed_distance(&(a_from_b * on_b)).abs() < 1e-12);
        }
    }
}
