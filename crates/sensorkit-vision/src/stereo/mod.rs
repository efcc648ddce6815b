//! Stereo: a rectified rig, triangulation with covariance, and dense disparity.
//!
//! Given the baseline b the scale is observable: a rectified pair measures depth directly,
//! with an error that grows as z²/(f·b). [`triangulate`] turns one match into a point with its
//! 3×3 covariance; [`block_matching`] and [`semi_global_matching`] turn a pair into a dense
//! disparity map (left view, `+inf` = invalid, as Middlebury stores it), and
//! [`depth_from_disparity`] turns that into metric depth with σ. [`evaluate_disparity`] scores a
//! map against ground truth with the Middlebury bad-pixel rates. [`PlanarStereoRig`] puts a rig on
//! a planar robot: it simulates matches of 3D points and turns a match into a range-bearing
//! observation with its covariance, the point landmarks of EKF-SLAM.

mod bm;
mod cost;
mod dense;
mod disparity;
mod evaluate;
mod lanes;
mod planar;
mod rig;
mod select;
mod sgm;
#[cfg(test)]
mod test_pairs;
mod triangulate;

pub use bm::{block_matching, BlockMatchingParams};
pub use dense::{DenseMatcher, StereoMethod};
pub use disparity::{filter_speckles, gray_for_matching, DisparityMap, MatchingCost};
pub use evaluate::{evaluate_disparity, DisparityScore};
pub use planar::{PlanarStereoPoint, PlanarStereoRig};
pub use rig::StereoRig;
pub use sgm::{semi_global_matching, SgmParams, SgmPaths};
pub use triangulate::{
    depth_from_disparity, triangulate, triangulation_jacobian, triangulation_point, DepthMap, StereoMatch, StereoPoint,
};
