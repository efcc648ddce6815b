//! 3D rigid transforms (nalgebra's `Isometry3`), for sensor extrinsics and 3D data.
//!
//! Quaternions are written and read in the order x y z w.

use super::Pose2;
use crate::error::{Error, Result};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};

/// A rigid 3D transform `a_from_b`.
pub type Transform3 = Isometry3<f64>;

/// A transform from a translation and a quaternion (x y z w). The quaternion is normalized;
/// a zero or non-finite one is an error.
pub fn transform3_from_xyz_quat(xyz: [f64; 3], quat_xyzw: [f64; 4]) -> Result<Transform3> {
    if !xyz.iter().chain(quat_xyzw.iter()).all(|v| v.is_finite()) {
        return Err(Error::invalid("transform has a non-finite component"));
    }
    let q = Quaternion::new(quat_xyzw[3], quat_xyzw[0], quat_xyzw[1], quat_xyzw[2]);
    if q.norm() < 1e-12 {
        return Err(Error::invalid("quaternion has zero norm"));
    }
    Ok(Isometry3::from_parts(Translation3::new(xyz[0], xyz[1], xyz[2]), UnitQuaternion::from_quaternion(q)))
}

/// The translation and quaternion (x y z w) of a transform, with `w ≥ 0`.
pub fn transform3_to_xyz_quat(t: &Transform3) -> ([f64; 3], [f64; 4]) {
    let v = t.translation.vector;
    let q = t.rotation.quaternion();
    let s = if q.w < 0.0 { -1.0 } else { 1.0 };
    ([v.x, v.y, v.z], [s * q.i, s * q.j, s * q.k, s * q.w])
}

/// A planar pose as a 3D transform: z = 0, yaw about +z.
pub fn pose2_to_transform3(pose: &Pose2) -> Transform3 {
    Isometry3::from_parts(
        Translation3::new(pose.x, pose.y, 0.0),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), pose.theta),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;

    #[test]
    fn quaternion_order_is_x_y_z_w() {
        // 90° about z: (0, 0, sin 45°, cos 45°).
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let t = transform3_from_xyz_quat([1.0, 2.0, 3.0], [0.0, 0.0, s, s]).unwrap();
        let p = t * Point3::new(1.0, 0.0, 0.0);
        assert!((p - Point3::new(1.0, 3.0, 3.0)).norm() < 1e-12);
        let (xyz, q) = transform3_to_xyz_quat(&t);
        assert_eq!(xyz, [1.0, 2.0, 3.0]);
        assert!((q[2] - s).abs() < 1e-12 && (q[3] - s).abs() < 1e-12);
        assert!(transform3_from_xyz_quat([0.0; 3], [0.0; 4]).is_err());
        assert!(transform3_from_xyz_quat([f64::NAN, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]).is_err());
    }

    #[test]
    fn planar_pose_matches_its_3d_transform() {
        let pose = Pose2::new(1.0, -2.0, 2.5);
        let t = pose2_to_transform3(&pose);
        let q = pose.transform_point(&crate::geometry::Point2::new(0.3, 0.7));
        let p = t * Point3::new(0.3, 0.7, 0.0);
        assert!((p.x - q.x).abs() < 1e-12 && (p.y - q.y).abs() < 1e-12 && p.z.abs() < 1e-15);
    }
}
