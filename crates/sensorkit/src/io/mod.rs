//! Readers and writers: logs, trajectories, clouds and images (feature `io`).
//!
//! Every reader reports the file and the line of a malformed record through
//! [`crate::Error::Parse`]. Files ending in `.gz` are decompressed transparently.

pub mod cloud_file;
mod cloud_util;
pub mod depth_png;
pub mod jsonl;
pub mod kitti;
pub mod pcd;
pub mod ply;
mod text;
pub mod trajectory;

pub use text::{create_text, open_text, read_text_lines};
