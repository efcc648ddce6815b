//! Harnesses of the entry points that take raw sensor arrays: numbers decoded from the input.

use crate::Bytes;
use sensorkit::cloud::{extract_planes, largest_connected_subset, voxel_downsample, PlaneExtractionParams, PointCloud};
use sensorkit::geometry::Pose2;
use sensorkit::laser::corners::{corners, CornerParams};
use sensorkit::laser::lines::{extract_lines, LineExtractionParams, LineMethod};
use sensorkit::laser::LaserScan;
use sensorkit::vision::stereo::{
    block_matching, semi_global_matching, BlockMatchingParams, MatchingCost, SgmParams, SgmPaths,
};
use sensorkit::vision::Image;

/// At most this many beams, points or pixels per input: the fuzzer looks for wrong answers to
/// odd values, not for the cost of large inputs (the benches measure that).
const MAX_ITEMS: usize = 4096;

/// Layout: method (1 byte), angle_min, angle_increment, range_min, range_max (f64 each), then
/// the ranges (f32 each; any bit pattern).
pub(crate) fn laser_lines(data: &[u8]) {
    let mut b = Bytes::new(data);
    let method = LineMethod::all()[b.u8() as usize % 5];
    let (angle_min, angle_increment, range_min, range_max) = (b.f64(), b.f64(), b.f64(), b.f64());
    let rest = b.rest();
    let ranges: Vec<f64> =
        rest.chunks_exact(4).take(MAX_ITEMS).map(|c| f64::from(f32::from_le_bytes([c[0], c[1], c[2], c[3]]))).collect();
    let scan = LaserScan {
        angle_min,
        angle_increment,
        range_min,
        range_max,
        ranges,
        sensor_pose: Pose2::identity(),
        range_sigma: None,
        bearing_sigma: None,
    };
    let params = LineExtractionParams { method, ..Default::default() };
    let lines = extract_lines(&scan, &params);
    for wrap in [false, true] {
        let _ = corners(&lines.segments, wrap, &CornerParams::default());
    }
}

/// Layout: threshold (f64), voxel leaf (f64), connectivity flag (1 byte), then the points
/// (three f32 each).
pub(crate) fn planes(data: &[u8]) {
    let mut b = Bytes::new(data);
    let (threshold, leaf, flags) = (b.f64(), b.f64(), b.u8());
    let points: Vec<[f32; 3]> = b
        .rest()
        .chunks_exact(12)
        .take(MAX_ITEMS)
        .map(|c| {
            let f = |i: usize| f32::from_le_bytes([c[i], c[i + 1], c[i + 2], c[i + 3]]);
            [f(0), f(4), f(8)]
        })
        .collect();
    let _ = voxel_downsample(&points, leaf);
    let all: Vec<usize> = (0..points.len()).collect();
    let _ = largest_connected_subset(&points, &all, leaf);
    let cloud = PointCloud::from_points(points);
    let params = PlaneExtractionParams {
        threshold,
        max_trials: 200,
        connectivity: (flags & 1 == 1).then_some(0.05),
        sigma: (flags & 2 == 2).then_some(threshold),
        ..Default::default()
    };
    let _ = extract_planes(&cloud, &params);
}

/// Layout: width, height, max disparity, block size, flags (1 byte each), then the left and the
/// right image (width·height bytes each).
pub(crate) fn stereo_match(data: &[u8]) {
    let mut b = Bytes::new(data);
    let (w, h) = (b.u8() as usize % 65, b.u8() as usize % 49);
    let (max_disparity, block, flags) = (b.u8() as usize, b.u8() as usize, b.u8());
    let rest = b.rest();
    let pixels = |k: usize| -> Vec<u8> { (0..w * h).map(|i| rest.get(k * w * h + i).copied().unwrap_or(0)).collect() };
    let (Ok(left), Ok(right)) = (Image::from_vec(w, h, pixels(0)), Image::from_vec(w, h, pixels(1))) else {
        return;
    };
    let bm = BlockMatchingParams {
        max_disparity,
        block_size: block % 24,
        cost: if flags & 1 == 1 { MatchingCost::Census } else { MatchingCost::Sad },
        subpixel: flags & 2 == 2,
        ..Default::default()
    };
    let _ = block_matching(left.view(), right.view(), &bm);
    let sgm = SgmParams {
        max_disparity,
        paths: if flags & 4 == 4 { SgmPaths::Eight } else { SgmPaths::Five },
        subpixel: flags & 2 == 2,
        ..Default::default()
    };
    let _ = semi_global_matching(left.view(), right.view(), &sgm);
}
