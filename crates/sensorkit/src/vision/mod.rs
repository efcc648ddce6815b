//! Vision: grayscale images, camera models, edges, image lines, corners, keypoints and stereo.
//!
//! Every detector is a free function over an [`ImageView`] plus a `…Params` struct with
//! OpenCV's defaults, returning a named result; an empty image gives an empty result.

pub mod filter;
mod image;

pub use filter::{
    gaussian_blur, gaussian_blur_f32, gaussian_kernel, gaussian_pyramid, pyr_down, reflect_101, sobel_3x3,
    sobel_3x3_f32, GaussianParams, Gradients,
};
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
mod matching;
mod orb;
mod sift;
mod sift_descriptor;

pub use matching::{hamming, match_binary_descriptors, match_float_descriptors, DescriptorMatch};
pub use orb::{orb, OrbFeatures, OrbParams};
pub use sift::{sift, SiftFeatures, SiftParams};
