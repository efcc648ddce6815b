//! KITTI Velodyne scans: little-endian f32 quadruples `x y z reflectance` (`.bin`, or `.bin.gz`).

use super::cloud_util::{binary_err, read_bytes};
use sensorkit_core::error::Result;
use sensorkit_sensors::cloud::PointCloud;
use std::path::Path;

/// Reads a KITTI Velodyne `.bin` scan (Velodyne frame: x forward, y left, z up, metres); the
/// reflectance goes to `intensity`. A size that is not a multiple of 16 bytes is an
/// [`sensorkit_core::Error::Parse`] at the byte offset of the incomplete point.
pub fn read_kitti_bin(path: &Path) -> Result<PointCloud> {
    let bytes = read_bytes(path)?;
    if bytes.len() % 16 != 0 {
        let whole = bytes.len() / 16 * 16;
        return Err(binary_err(path, whole, format!("{} bytes is not a whole number of 16-byte points", bytes.len())));
    }
    let f = |b: &[u8]| f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
    let mut points = Vec::with_capacity(bytes.len() / 16);
    let mut intensity = Vec::with_capacity(bytes.len() / 16);
    for q in bytes.chunks_exact(16) {
        points.push([f(&q[0..4]), f(&q[4..8]), f(&q[8..12])]);
        intensity.push(f(&q[12..16]));
    }
    let mut cloud = PointCloud::from_points(points);
    cloud.intensity = Some(intensity);
    Ok(cloud)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kitti_bin_is_read_and_a_partial_point_is_an_error() {
        let dir = std::env::temp_dir().join(format!("sensorkit-kitti-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut bytes = Vec::new();
        for v in [1.0f32, -2.0, 0.5, 0.25, 3.0, 4.0, 5.0, 0.0] {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        let path = dir.join("scan.bin");
        std::fs::write(&path, &bytes).unwrap();
        let c = read_kitti_bin(&path).unwrap();
        assert_eq!(c.points, vec![[1.0, -2.0, 0.5], [3.0, 4.0, 5.0]]);
        assert_eq!(c.intensity.unwrap(), vec![0.25, 0.0]);
        std::fs::write(&path, &bytes[..30]).unwrap();
        let err = read_kitti_bin(&path).unwrap_err().to_string();
        assert!(err.contains("byte offset 16"), "{err}");
    }
}
