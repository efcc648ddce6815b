//! Rigid geometry without uncertainty: 2D poses, points, lines, planes and 3D transforms.
//!
//! [`Pose2`] carries the compounding operators ⊕ and ⊖ and their Jacobians; [`Line2`] and
//! [`Plane3`] are the features that the extractors return; [`Transform3`] holds sensor
//! extrinsics. Uncertainty is added on top of these in [`crate::uncertainty`].

mod line2;
mod plane3;
mod pose2;
mod ray;
mod segment2;
mod transform3;

pub use line2::{Line2, LineTransformJacobians};
pub use plane3::Plane3;
pub use pose2::{ComposeJacobians, PointTransformJacobians, Pose2};
pub use ray::{ray_cast_segments, ray_circle_intersection, NearestHit};
pub use segment2::Segment2;
pub use transform3::{pose2_to_transform3, transform3_from_xyz_quat, transform3_to_xyz_quat, Transform3};

/// A point in the plane (metres).
pub type Point2 = nalgebra::Point2<f64>;
/// A point in space (metres).
pub type Point3 = nalgebra::Point3<f64>;
