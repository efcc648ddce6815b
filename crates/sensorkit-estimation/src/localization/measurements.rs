//! Measurement models of a robot pose `(x, y, θ)` against known landmarks, with Jacobians,
//! and their inverses (landmark from measurement) for SLAM.
//!
//! With `d = l − t = (dx, dy)` from the robot position `t = (x, y)` to a point `l`,
//! `q = dx² + dy²` and `r = √q`:
//!
//! ```text
//! range-bearing  h = [r, atan2(dy, dx) − θ]      H = [[−dx/r, −dy/r, 0], [dy/q, −dx/q, −1]]
//! range only     h = r                           H = [−dx/r, −dy/r, 0]
//! bearing only   h = atan2(dy, dx) − θ           H = [dy/q, −dx/q, −1]
//! wall line      h = (ρ, α) of the world line seen from the robot: line.transform(⊖x)
//!                H = J_line,pose(⊖x) · J⊖(x)
//! ```
//!
//! Bearings and α are wrapped, and their innovations differenced on the circle. A range of
//! zero (robot on the landmark) makes H non-finite; the filters then return an error.

use crate::filters::MeasurementModel;
use nalgebra::{Matrix1, Matrix1x2, Matrix1x3, Matrix2, Matrix2x3, SMatrix, SVector, Vector1, Vector2, Vector3};
use sensorkit_core::geometry::{Line2, Point2, Pose2};

/// The state index of the heading in a pose state `(x, y, θ)`.
const POSE_ANGLES: [usize; 1] = [2];

fn offset(x: &Vector3<f64>, l: &Point2) -> (f64, f64) {
    (l.x - x[0], l.y - x[1])
}

/// The pose Jacobian of a point model from its landmark Jacobian: h depends on the position
/// only through `d = l − t`, so `∂h/∂(x, y) = −∂h/∂l`, and `∂h/∂θ` is the heading column.
#[inline]
fn wrt_pose<const M: usize>(wrt_landmark: &SMatrix<f64, M, 2>, wrt_heading: SVector<f64, M>) -> SMatrix<f64, M, 3> {
    let mut h = SMatrix::<f64, M, 3>::zeros();
    h.fixed_columns_mut::<2>(0).copy_from(&-wrt_landmark);
    h.set_column(2, &wrt_heading);
    h
}

/// Range and bearing `(r, b)` to a known point landmark (bearing in the robot frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeBearing {
    /// The landmark in the world frame.
    pub landmark: Point2,
    /// Noise covariance over `(r, b)`.
    pub noise: Matrix2<f64>,
}

impl RangeBearing {
    /// `∂h/∂l`, the Jacobian with respect to the landmark: `[[dx/r, dy/r], [−dy/q, dx/q]]`.
    #[inline]
    pub fn jacobian_wrt_landmark(&self, x: &Vector3<f64>) -> Matrix2<f64> {
        let (dx, dy) = offset(x, &self.landmark);
        let q = dx * dx + dy * dy;
        let r = q.sqrt();
        Matrix2::new(dx / r, dy / r, -dy / q, dx / q)
    }
}

impl MeasurementModel<3, 2> for RangeBearing {
    #[inline]
    fn predict(&self, x: &Vector3<f64>) -> Vector2<f64> {
        let (dx, dy) = offset(x, &self.landmark);
        Vector2::new(dx.hypot(dy), sensorkit_core::angle::wrap_angle(dy.atan2(dx) - x[2]))
    }
    #[inline]
    fn jacobian(&self, x: &Vector3<f64>) -> Matrix2x3<f64> {
        wrt_pose(&self.jacobian_wrt_landmark(x), Vector2::new(0.0, -1.0))
    }
    fn noise(&self) -> Matrix2<f64> {
        self.noise
    }
    fn measurement_angles(&self) -> &[usize] {
        &[1]
    }
    fn state_angles(&self) -> &[usize] {
        &POSE_ANGLES
    }
}

/// Range to a known beacon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeOnly {
    /// The beacon in the world frame.
    pub beacon: Point2,
    /// Range variance (m²).
    pub variance: f64,
}

impl RangeOnly {
    /// `∂h/∂l = [dx/r, dy/r]`.
    pub fn jacobian_wrt_landmark(&self, x: &Vector3<f64>) -> Matrix1x2<f64> {
        let (dx, dy) = offset(x, &self.beacon);
        let r = dx.hypot(dy);
        Matrix1x2::new(dx / r, dy / r)
    }
}

impl MeasurementModel<3, 1> for RangeOnly {
    fn predict(&self, x: &Vector3<f64>) -> Vector1<f64> {
        let (dx, dy) = offset(x, &self.beacon);
        Vector1::new(dx.hypot(dy))
    }
    fn jacobian(&self, x: &Vector3<f64>) -> Matrix1x3<f64> {
        wrt_pose(&self.jacobian_wrt_landmark(x), Vector1::new(0.0))
    }
    fn noise(&self) -> Matrix1<f64> {
        Matrix1::new(self.variance)
    }
    fn state_angles(&self) -> &[usize] {
        &POSE_ANGLES
    }
}

/// Bearing (robot frame) to a known point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BearingOnly {
    /// The landmark in the world frame.
    pub landmark: Point2,
    /// Bearing variance (rad²).
    pub variance: f64,
}

impl BearingOnly {
    /// `∂h/∂l = [−dy/q, dx/q]`.
    pub fn jacobian_wrt_landmark(&self, x: &Vector3<f64>) -> Matrix1x2<f64> {
        let (dx, dy) = offset(x, &self.landmark);
        let q = dx * dx + dy * dy;
        Matrix1x2::new(-dy / q, dx / q)
    }
}

impl MeasurementModel<3, 1> for BearingOnly {
    fn predict(&self, x: &Vector3<f64>) -> Vector1<f64> {
        let (dx, dy) = offset(x, &self.landmark);
        Vector1::new(sensorkit_core::angle::wrap_angle(dy.atan2(dx) - x[2]))
    }
    fn jacobian(&self, x: &Vector3<f64>) -> Matrix1x3<f64> {
        wrt_pose(&self.jacobian_wrt_landmark(x), Vector1::new(-1.0))
    }
    fn noise(&self) -> Matrix1<f64> {
        Matrix1::new(self.variance)
    }
    fn measurement_angles(&self) -> &[usize] {
        &[0]
    }
    fn state_angles(&self) -> &[usize] {
        &POSE_ANGLES
    }
}

/// The line `(ρ, α)` of a known wall, seen in the robot frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallLine {
    /// The wall in the world frame.
    pub line_in_world: Line2,
    /// Noise covariance over `(ρ, α)`.
    pub noise: Matrix2<f64>,
}

impl WallLine {
    /// `∂(ρ_r, α_r)/∂(ρ_w, α_w)`.
    pub fn jacobian_wrt_landmark(&self, x: &Vector3<f64>) -> Matrix2<f64> {
        self.line_in_world.transform_jacobians(&Pose2::from_vector(x).inverse()).wrt_line
    }
}

impl MeasurementModel<3, 2> for WallLine {
    fn predict(&self, x: &Vector3<f64>) -> Vector2<f64> {
        let l = self.line_in_world.transform(&Pose2::from_vector(x).inverse());
        Vector2::new(l.rho, l.alpha)
    }
    fn jacobian(&self, x: &Vector3<f64>) -> Matrix2x3<f64> {
        // The chain J_line,pose(⊖x) · J⊖(x).
        let world_from_robot = Pose2::from_vector(x);
        self.line_in_world.transform_jacobians(&world_from_robot.inverse()).wrt_pose
            * world_from_robot.inverse_jacobian()
    }
    fn noise(&self) -> Matrix2<f64> {
        self.noise
    }
    fn measurement_angles(&self) -> &[usize] {
        &[1]
    }
    fn state_angles(&self) -> &[usize] {
        &POSE_ANGLES
    }
}

/// A landmark computed from a measurement, with the Jacobians of the inverse model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InverseObservation {
    /// The landmark in the world frame (a point `[x, y]`, or a line `[ρ, α]`).
    pub landmark: Vector2<f64>,
    /// ∂landmark/∂(x, y, θ).
    pub wrt_pose: Matrix2x3<f64>,
    /// ∂landmark/∂measurement.
    pub wrt_measurement: Matrix2<f64>,
}

/// The point at range `r` and bearing `b` from the robot at `pose`:
///
/// ```text
/// l = t + r (cos(θ + b), sin(θ + b))
/// ∂l/∂pose = [[1, 0, −r sin(θ + b)], [0, 1, r cos(θ + b)]]
/// ∂l/∂(r, b) = [[cos(θ + b), −r sin(θ + b)], [sin(θ + b), r cos(θ + b)]]
/// ```
///
/// This is also the inverse of the range-only model (pass an assumed bearing) and of the
/// bearing-only model (pass an assumed range): one measurement does not fix the point, and the
/// column of `wrt_measurement` for the assumed quantity tells how to inflate its covariance
/// with the assumption's prior variance.
pub fn point_from_range_bearing(pose: &Pose2, range: f64, bearing: f64) -> InverseObservation {
    let (s, c) = (pose.theta + bearing).sin_cos();
    InverseObservation {
        landmark: Vector2::new(pose.x + range * c, pose.y + range * s),
        wrt_pose: Matrix2x3::new(1.0, 0.0, -range * s, 0.0, 1.0, range * c),
        wrt_measurement: Matrix2::new(c, -range * s, s, range * c),
    }
}

/// The world line of a line `(ρ, α)` seen from the robot at `pose`: `line.transform(pose)`,
/// with the Jacobians of [`Line2::transform_jacobians`].
pub fn line_from_observation(pose: &Pose2, line_in_robot: &Line2) -> InverseObservation {
    let l = line_in_robot.transform(pose);
    let j = line_in_robot.transform_jacobians(pose);
    InverseObservation { landmark: Vector2::new(l.rho, l.alpha), wrt_pose: j.wrt_pose, wrt_measurement: j.wrt_line }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sensorkit_core::numdiff::{jacobians_agree, numerical_jacobian};
    use std::f64::consts::PI;

    fn poses() -> Vec<Vector3<f64>> {
        vec![
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.5, -2.0, 2.9),
            Vector3::new(-3.0, 1.0, -PI + 1e-9),
            Vector3::new(0.2, 0.3, PI),
            Vector3::new(1e3, -2e3, 1e-9),
        ]
    }

    /// Checks a model's analytic Jacobians at `x` against central differences: `jacobian` of
    /// `predict` over the pose, and `wrt_landmark` over the landmark `l`, with `at(l')` the same
    /// model at another landmark. `angles` are the measurement's angle rows (wrapped).
    fn assert_jacobians<const M: usize, T: MeasurementModel<3, M>>(
        m: &T,
        x: &Vector3<f64>,
        angles: &[usize],
        (l, at): (Vector2<f64>, impl Fn(&Vector2<f64>) -> T),
        wrt_landmark: &nalgebra::SMatrix<f64, M, 2>,
    ) {
        let num = numerical_jacobian(|v| m.predict(v), x, 1e-6, angles);
        assert!(jacobians_agree(&m.jacobian(x), &num, 1e-6, 1e-6), "{}\n{num}", m.jacobian(x));
        let nl = numerical_jacobian(|p: &Vector2<f64>| at(p).predict(x), &l, 1e-6, angles);
        assert!(jacobians_agree(wrt_landmark, &nl, 1e-6, 1e-6), "{wrt_landmark}\n{nl}");
    }

    #[test]
    fn range_bearing_jacobians_match_central_differences_and_a_hand_value() {
        for x in poses() {
            for l in [Point2::new(3.0, 4.0), Point2::new(-5.0, 0.5), Point2::new(1e3 + 1.0, -2e3)] {
                let m = RangeBearing { landmark: l, noise: Matrix2::identity() };
                let at = |p: &Vector2<f64>| RangeBearing { landmark: Point2::new(p[0], p[1]), ..m };
                assert_jacobians(&m, &x, &[1], (l.coords, at), &m.jacobian_wrt_landmark(&x));
            }
        }
        // Robot at the origin facing +x, landmark (3, 4): r = 5, q = 25.
        let m = RangeBearing { landmark: Point2::new(3.0, 4.0), noise: Matrix2::identity() };
        let x = Vector3::zeros();
        assert!((m.predict(&x) - Vector2::new(5.0, (4.0f64).atan2(3.0))).norm() < 1e-15);
        assert!((m.jacobian(&x) - Matrix2x3::new(-0.6, -0.8, 0.0, 0.16, -0.12, -1.0)).norm() < 1e-15);
    }

    #[test]
    fn range_only_and_bearing_only_jacobians_match_central_differences_and_hand_values() {
        for x in poses() {
            for l in [Point2::new(3.0, 4.0), Point2::new(-5.0, 0.5)] {
                let r = RangeOnly { beacon: l, variance: 1.0 };
                let at = |p: &Vector2<f64>| RangeOnly { beacon: Point2::new(p[0], p[1]), variance: 1.0 };
                assert_jacobians(&r, &x, &[], (l.coords, at), &r.jacobian_wrt_landmark(&x));
                let b = BearingOnly { landmark: l, variance: 1.0 };
                let at = |p: &Vector2<f64>| BearingOnly { landmark: Point2::new(p[0], p[1]), variance: 1.0 };
                assert_jacobians(&b, &x, &[0], (l.coords, at), &b.jacobian_wrt_landmark(&x));
            }
        }
        let x = Vector3::zeros();
        let r = RangeOnly { beacon: Point2::new(3.0, 4.0), variance: 1.0 };
        assert!((r.jacobian(&x) - Matrix1x3::new(-0.6, -0.8, 0.0)).norm() < 1e-15);
        let b = BearingOnly { landmark: Point2::new(3.0, 4.0), variance: 1.0 };
        assert!((b.jacobian(&x) - Matrix1x3::new(0.16, -0.12, -1.0)).norm() < 1e-15);
    }

    #[test]
    fn wall_line_jacobians_match_central_differences_and_a_hand_value() {
        for x in poses().into_iter().take(4) {
            for wall in [Line2::new(4.0, 0.3), Line2::new(2.0, -PI + 1e-9), Line2::new(6.0, PI / 2.0)] {
                let m = WallLine { line_in_world: wall, noise: Matrix2::identity() };
                let at = |p: &Vector2<f64>| WallLine { line_in_world: Line2 { rho: p[0], alpha: p[1] }, ..m };
                let l = Vector2::new(wall.rho, wall.alpha);
                assert_jacobians(&m, &x, &[1], (l, at), &m.jacobian_wrt_landmark(&x));
            }
        }
        // The wall x = 4 (ρ = 4, α = 0) seen from (1, 2, 0): ρ_r = ρ_w − t·n_w = 3, α_r = α_w − θ = 0.
        // So ∂ρ/∂(x, y, θ) = −n_wᵀ, 0 = [−1, 0, 0] (turning in place keeps the distance), ∂α/∂θ = −1.
        let m = WallLine { line_in_world: Line2::new(4.0, 0.0), noise: Matrix2::identity() };
        let x = Vector3::new(1.0, 2.0, 0.0);
        assert!((m.predict(&x) - Vector2::new(3.0, 0.0)).norm() < 1e-15);
        assert!((m.jacobian(&x) - Matrix2x3::new(-1.0, 0.0, 0.0, 0.0, 0.0, -1.0)).norm() < 1e-12, "{}", m.jacobian(&x));
    }

    #[test]
    fn inverse_models_invert_the_measurements_and_their_jacobians_are_right() {
        for x in poses() {
            let pose = Pose2::from_vector(&x);
            let m = RangeBearing { landmark: Point2::new(3.0, 4.0), noise: Matrix2::identity() };
            let z = m.predict(&x);
            let inv = point_from_range_bearing(&pose, z[0], z[1]);
            assert!((inv.landmark - Vector2::new(3.0, 4.0)).norm() < 1e-9);
            let f = |p: &Vector3<f64>| point_from_range_bearing(&Pose2::from_vector(p), z[0], z[1]).landmark;
            assert!(jacobians_agree(&inv.wrt_pose, &numerical_jacobian(f, &x, 1e-6, &[]), 1e-6, 1e-6));
            let g = |q: &Vector2<f64>| point_from_range_bearing(&pose, q[0], q[1]).landmark;
            assert!(jacobians_agree(&inv.wrt_measurement, &numerical_jacobian(g, &z, 1e-6, &[]), 1e-6, 1e-6));
            if x[0].abs() < 100.0 {
                let wall = WallLine { line_in_world: Line2::new(4.0, 0.3), noise: Matrix2::identity() };
                let zl = wall.predict(&x);
                let lin = line_from_observation(&pose, &Line2::new(zl[0], zl[1]));
                assert!((lin.landmark[0] - 4.0).abs() < 1e-9);
                assert!(sensorkit_core::angle::angle_diff(lin.landmark[1], 0.3).abs() < 1e-9);
                let h = |p: &Vector3<f64>| {
                    line_from_observation(&Pose2::from_vector(p), &Line2::new(zl[0], zl[1])).landmark
                };
                assert!(jacobians_agree(&lin.wrt_pose, &numerical_jacobian(h, &x, 1e-6, &[1]), 1e-6, 1e-6));
            }
        }
        // Hand value: from (1, 2, π/2), r = 2 straight ahead lands at (1, 4); ∂l/∂θ = (−2, 0).
        let inv = point_from_range_bearing(&Pose2::new(1.0, 2.0, PI / 2.0), 2.0, 0.0);
        assert!((inv.landmark - Vector2::new(1.0, 4.0)).norm() < 1e-12);
        assert!((inv.wrt_pose[(0, 2)] + 2.0).abs() < 1e-12 && inv.wrt_pose[(1, 2)].abs() < 1e-12);
    }
}
