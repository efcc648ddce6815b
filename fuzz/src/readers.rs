//! Harnesses of the file readers: the input is the file (or, for Plaza, the files).

use crate::{gzip, write_scratch};
use sensorkit::io;
use std::path::Path;

/// gzip magic: an input that starts with it is written as a `.gz` file, so that the readers'
/// decompression is fuzzed too.
fn is_gzip(data: &[u8]) -> bool {
    data.starts_with(&[0x1f, 0x8b])
}

/// Writes `data` as `<stem>.<ext>`, or `<stem>.<ext>.gz` when it is gzip.
fn text_file(stem: &str, ext: &str, data: &[u8]) -> std::path::PathBuf {
    if is_gzip(data) {
        write_scratch(&format!("{stem}.{ext}.gz"), data)
    } else {
        write_scratch(&format!("{stem}.{ext}"), data)
    }
}

/// Both the strict and the lenient reading of a real log.
fn options() -> [io::ReadOptions; 2] {
    [io::ReadOptions { strict: true, lenient: false }, io::ReadOptions { strict: false, lenient: true }]
}

pub(crate) fn jsonl(data: &[u8]) {
    let path = text_file("log", "jsonl", data);
    for strict in [false, true] {
        let _ = io::jsonl::read_log(&path, &io::jsonl::LogReadOptions { strict });
    }
}

pub(crate) fn carmen(data: &[u8]) {
    let path = text_file("carmen", "log", data);
    let _ = io::carmen::is_carmen_log(&path);
    let _ = io::carmen::read_carmen(&path, &io::carmen::CarmenOptions::default());
}

pub(crate) fn mrpt(data: &[u8]) {
    let path = text_file("mrpt", "txt", data);
    for o in options() {
        let _ = io::mrpt::read_mrpt(&path, &o);
    }
}

pub(crate) fn breezyslam(data: &[u8]) {
    let path = text_file("breezy", "dat", data);
    for o in options() {
        let _ = io::breezyslam::read_breezyslam(&path, &o);
    }
}

pub(crate) fn victoria(data: &[u8]) {
    let path = text_file("dead_reckoning", "txt", data);
    for o in options() {
        let _ = io::victoria::read_victoria_dead_reckoning(&path, &o);
    }
}

pub(crate) fn victoria_graph(data: &[u8]) {
    let path = text_file("victoria_park", "txt", data);
    let _ = io::victoria_graph::read_victoria_graph(&path);
}

/// The Plaza files of one log, in the order of [`PLAZA_PARTS`], separated by NUL bytes.
pub const PLAZA_PARTS: [&str; 5] = ["DR", "DRp", "GT", "TD", "TL"];

pub(crate) fn plaza(data: &[u8]) {
    let mut parts = data.split(|&b| b == 0);
    for part in PLAZA_PARTS {
        let bytes = parts.next().unwrap_or(&[]);
        write_scratch(&format!("Fuzz_{part}.txt.gz"), &gzip(bytes));
    }
    let dr = crate::scratch("Fuzz_DR.txt.gz");
    let dir = dr.parent().unwrap_or(Path::new("."));
    let _ = io::plaza::read_plaza(dir, "Fuzz", &io::plaza::PlazaOptions::default());
    let _ = io::read_any_log(&dr, &io::ReadOptions::default());
}

/// File names that steer [`io::read_any_log`]'s detection: by name, then by content.
const ANY_NAMES: [&str; 6] = ["any.jsonl", "any.dat", "any.clf", "dead_reckoning.txt", "any.txt", "any.log"];

pub(crate) fn any_log(data: &[u8]) {
    let (pick, rest) = data.split_first().unwrap_or((&0, &[]));
    let path = write_scratch(ANY_NAMES[*pick as usize % ANY_NAMES.len()], rest);
    let _ = io::detect_log_format(&path);
    for o in options() {
        let _ = io::read_any_log(&path, &o);
    }
}

pub(crate) fn trajectory(data: &[u8]) {
    use io::trajectory::{read_trajectory, TrajectoryFormat};
    let path = text_file("trajectory", "tum", data);
    let _ = read_trajectory(&path, Some(TrajectoryFormat::Tum));
    let _ = read_trajectory(&path, Some(TrajectoryFormat::JsonLines));
}

pub(crate) fn map(data: &[u8]) {
    let path = write_scratch("map.json", data);
    let _ = io::map::read_map(&path);
}

pub(crate) fn pcd(data: &[u8]) {
    let path = text_file("cloud", "pcd", data);
    let _ = io::pcd::read_pcd(&path);
    let _ = io::cloud_file::read_cloud(&path);
}

pub(crate) fn ply(data: &[u8]) {
    let path = text_file("cloud", "ply", data);
    let _ = io::ply::read_ply(&path);
}

pub(crate) fn kitti(data: &[u8]) {
    let path = text_file("cloud", "bin", data);
    let _ = io::kitti::read_kitti_bin(&path);
}

pub(crate) fn depth_png(data: &[u8]) {
    let path = write_scratch("depth.png", data);
    if let Ok(depth) = io::depth_png::read_depth_png(&path) {
        // A decoded depth image goes on to a cloud, as `sensorkit planes` does.
        let _ = sensorkit::cloud::depth_to_cloud(&depth, &sensorkit::cloud::DepthParams::default());
    }
}

pub(crate) fn pfm(data: &[u8]) {
    let _ = io::pfm::decode_pfm(data);
    let path = write_scratch("image.pfm", data);
    let _ = io::pfm::read_pfm(&path);
}

pub(crate) fn image(data: &[u8]) {
    let _ = io::image_file::decode_gray_image(data, Path::new("fuzz.png"));
    let path = write_scratch("image.img", data);
    let _ = io::stereo_files::read_gray_values(&path);
}

pub(crate) fn uci_sonar(data: &[u8]) {
    let path = text_file("sensor_readings_24", "csv", data);
    let _ = io::uci_sonar::read_uci_sonar(&path);
}

pub(crate) fn stereo_calib(data: &[u8]) {
    let path = write_scratch("calib.txt", data);
    let _ = io::stereo_files::read_middlebury_calib(&path);
    for (left, right) in [(0, 1), (2, 3), (0, 0), (9, 10)] {
        let _ = io::stereo_files::read_kitti_calib(&path, left, right);
    }
}
