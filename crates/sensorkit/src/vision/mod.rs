//! Vision: grayscale images, camera models, edges, image lines, corners, keypoints and stereo.
//!
//! Every detector is a free function over an [`ImageView`] plus a `…Params` struct with
//! OpenCV's defaults, returning a named result; an empty image gives an empty result.

mod image;

pub use image::{rgb_to_gray, GrayImage, GrayImageF32, Image, ImageView};
mod fast;
mod keypoint;

pub use fast::{fast, FastParams};
pub use keypoint::{sort_strongest_first, Keypoint};
mod corners;
mod gftt;
mod subpix;

pub use corners::{corner_response, CornerMeasure, CornerResponseParams};
pub use gftt::{good_features_to_track, GoodFeaturesParams};
pub use subpix::{refine_corners, SubPixParams};
