//! Reading any supported point-cloud file by its extension.

use sensorkit_core::error::{Error, Result};
use sensorkit_sensors::cloud::PointCloud;
use std::path::Path;

/// The kinds of cloud files, told apart by extension (a trailing `.gz` is ignored).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CloudFormat {
    /// `.pcd`
    Pcd,
    /// `.ply`
    Ply,
    /// `.bin` (KITTI Velodyne)
    KittiBin,
    /// `.png` (16-bit depth image)
    DepthPng,
}

impl CloudFormat {
    /// The format of `path`, or `None` for an unknown extension.
    pub fn of(path: &Path) -> Option<Self> {
        let name = path.file_name()?.to_string_lossy().to_ascii_lowercase();
        let name = name.strip_suffix(".gz").unwrap_or(&name);
        let ext = name.rsplit('.').next()?;
        match ext {
            "pcd" => Some(CloudFormat::Pcd),
            "ply" => Some(CloudFormat::Ply),
            "bin" => Some(CloudFormat::KittiBin),
            "png" => Some(CloudFormat::DepthPng),
            _ => None,
        }
    }
}

/// Reads a PCD, PLY or KITTI `.bin` cloud (optionally `.gz`). Depth PNGs need intrinsics:
/// read them with [`super::depth_png::read_depth_png`] and [`sensorkit_sensors::cloud::depth_to_cloud`].
pub fn read_cloud(path: &Path) -> Result<PointCloud> {
    match CloudFormat::of(path) {
        Some(CloudFormat::Pcd) => super::pcd::read_pcd(path),
        Some(CloudFormat::Ply) => super::ply::read_ply(path),
        Some(CloudFormat::KittiBin) => super::kitti::read_kitti_bin(path),
        Some(CloudFormat::DepthPng) => Err(Error::invalid(format!(
            "{} is a depth image: convert it with intrinsics (depth_to_cloud)",
            path.display()
        ))),
        None => {
            Err(Error::invalid(format!("{}: unknown cloud format (expected .pcd, .ply, .bin or .png)", path.display())))
        }
    }
}

/// Writes one plane label per line (`-1` for a point on no plane), optionally gzipped: the
/// `--labels` file of `sensorkit planes`, one line per input point.
pub fn write_labels(path: &Path, labels: &[i32]) -> Result<()> {
    use std::io::Write;
    let mut out = super::text::create_text(path)?;
    let io = |e| Error::Io { path: path.into(), source: e };
    for l in labels {
        writeln!(out, "{l}").map_err(io)?;
    }
    out.flush().map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_are_written_one_per_line() {
        let path = std::env::temp_dir().join(format!("sensorkit-labels-{}.txt", std::process::id()));
        write_labels(&path, &[0, -1, 2]).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "0\n-1\n2\n");
        std::fs::remove_file(path).unwrap();
    }
}
