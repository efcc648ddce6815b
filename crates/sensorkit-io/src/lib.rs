//! Readers and writers: logs, trajectories, clouds and images (feature `io`).
//!
//! Every reader reports the file and the line of a malformed record through
//! [`sensorkit_core::Error::Parse`]. Files ending in `.gz` are decompressed transparently.

// Library code never unwraps data-dependent values (tests, benches and examples may).
#![warn(clippy::unwrap_used)]

pub mod any;
pub mod breezyslam;
pub mod carmen;
pub mod cloud_file;
mod cloud_util;
pub mod depth_png;
pub mod g2o;
pub mod image_file;
pub mod inspect;
pub mod json;
pub mod jsonl;
pub mod kitti;
pub mod map;
pub mod mcap;
pub mod mrpt;
pub mod output;
pub mod pcd;
pub mod pfm;
pub mod plausible;
pub mod plaza;
pub mod ply;
mod real_log;
pub mod stereo_files;
mod text;
pub mod trajectory;
pub mod uci_sonar;
pub mod victoria;
pub mod victoria_graph;

pub use any::{detect_log_format, plaza_parts, read_any_log, read_any_log_with_map, LogFormat};
pub use real_log::ReadOptions;
pub use text::{create_text, numbered_lines, open_text, read_bytes, read_text_lines};
