//! Vision: grayscale images, camera models, edges, image lines, corners, keypoints and stereo.
//!
//! Every detector is a free function over an [`ImageView`] plus a `…Params` struct with
//! OpenCV's defaults, returning a named result; an empty image gives an empty result.

// Library code never unwraps data-dependent values (tests, benches and examples may).
#![warn(clippy::unwrap_used)]

pub mod camera;
pub mod canny;
mod corners;
mod detect;
pub mod draw;
mod fast;
mod fast_lanes;
pub mod filter;
mod gftt;
pub mod hough_lines;
mod hough_segment_grid;
pub mod hough_segments;
mod hough_vote;
mod image;
pub mod image_lines;
mod keypoint;
mod matching;
mod orb;
mod sift;
mod sift_descriptor;
mod sift_extrema;
pub mod stereo;
mod subpix;
pub mod vertical;

pub use camera::{Distortion, PinholeCamera, Projection};
pub use canny::{canny, CannyParams, CannyResult};
pub use corners::{corner_response, CornerMeasure, CornerResponseParams};
pub use detect::{
    detect_keypoints, detect_keypoints_with, match_descriptors, Descriptors, Detection, Detector, DetectorKind,
    DetectorOptions, DetectorWorkspace,
};
pub use draw::RgbCanvas;
pub use fast::{fast, FastParams};
pub use filter::{
    gaussian_blur, gaussian_blur_f32, gaussian_kernel, gaussian_pyramid, pyr_down, reflect_101, sobel_3x3,
    sobel_3x3_f32, GaussianParams, Gradients,
};
pub use gftt::{good_features_to_track, GoodFeaturesParams};
pub use hough_lines::{hough_lines, hough_lines_points, HoughLinesParams, HoughLinesResult, ImageLine};
pub use hough_segments::{hough_segments, HoughSegmentsParams, HoughSegmentsResult, ImageSegment};
pub use image::{rgb_to_gray, GrayImage, GrayImageF32, Image, ImageView};
pub use image_lines::{find_image_lines, HoughFound, HoughQuery, ImageLines};
pub use keypoint::{sort_strongest_first, Keypoint};
pub use matching::{hamming, match_binary_descriptors, match_float_descriptors, DescriptorMatch};
pub use orb::{orb, OrbFeatures, OrbParams};
pub use sift::{sift, sift_with, SiftFeatures, SiftParams, SiftWorkspace};
pub use subpix::{refine_corners, SubPixParams};
pub use vertical::{vertical_edges, VerticalEdge, VerticalEdgeParams, VerticalEdgesResult};
