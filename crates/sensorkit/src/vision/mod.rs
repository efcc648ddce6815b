//! Vision: grayscale images, camera models, edges, image lines, corners, keypoints and stereo.
//!
//! Every detector is a free function over an [`ImageView`] plus a `…Params` struct with
//! OpenCV's defaults, returning a named result; an empty image gives an empty result.

mod image;
pub mod stereo;

pub use image::{rgb_to_gray, GrayImage, GrayImageF32, Image, ImageView};
