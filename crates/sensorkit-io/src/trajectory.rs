//! Trajectory files: JSON Lines `{"t", "pose": [x, y, θ], "cov": 3×3}` and TUM text
//! (`t x y z qx qy qz qw`, readable by the `evo` tools).

use super::json::{opt_cov, pose, to_sorted_string};
use super::text::create_text;
use super::text::numbered_lines;
use nalgebra::Matrix3;
use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::Pose2;
use sensorkit_core::trajectory::{Trajectory, TrajectoryPoint};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;

/// Trajectory file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrajectoryFormat {
    /// JSON Lines with covariance.
    JsonLines,
    /// TUM: `t x y z qx qy qz qw`.
    Tum,
}

impl TrajectoryFormat {
    /// The names [`TrajectoryFormat::from_name`] accepts: `jsonl`, `tum`.
    pub const NAMES: [&'static str; 2] = ["jsonl", "tum"];

    /// The format of a name of [`TrajectoryFormat::NAMES`].
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "jsonl" => Some(TrajectoryFormat::JsonLines),
            "tum" => Some(TrajectoryFormat::Tum),
            _ => None,
        }
    }

    /// Guesses the format from the file name: `.jsonl` (optionally `.gz`) is JSON Lines,
    /// anything else TUM.
    pub fn from_path(path: &Path) -> Self {
        let name = path.to_string_lossy();
        if name.ends_with(".jsonl") || name.ends_with(".jsonl.gz") || name.ends_with(".json") {
            TrajectoryFormat::JsonLines
        } else {
            TrajectoryFormat::Tum
        }
    }
}

/// Writes a trajectory in the given format.
pub fn write_trajectory(path: &Path, trajectory: &Trajectory, format: TrajectoryFormat) -> Result<()> {
    let mut w = create_text(path)?;
    write_trajectory_to(&mut w, trajectory, format)
        .and_then(|_| w.flush())
        .map_err(|e| Error::Io { path: path.into(), source: e })
}

/// Writes a trajectory to any writer (for example stdout), one pose per line.
pub fn write_trajectory_to(
    w: &mut dyn Write,
    trajectory: &Trajectory,
    format: TrajectoryFormat,
) -> std::io::Result<()> {
    for p in &trajectory.points {
        match format {
            TrajectoryFormat::JsonLines => {
                let line = PointJson { t: p.t, pose: p.pose, cov: p.cov };
                writeln!(w, "{}", to_sorted_string(&line))?;
            }
            TrajectoryFormat::Tum => {
                let (s, c) = (0.5 * p.pose.theta).sin_cos();
                writeln!(w, "{:.9} {} {} 0 0 0 {} {}", p.t, p.pose.x, p.pose.y, s, c)?;
            }
        }
    }
    Ok(())
}

/// Reads a trajectory; the format is guessed from the name unless given.
///
/// TUM poses are projected to the plane: the heading is the yaw of the quaternion.
pub fn read_trajectory(path: &Path, format: Option<TrajectoryFormat>) -> Result<Trajectory> {
    let format = format.unwrap_or_else(|| TrajectoryFormat::from_path(path));
    let mut points: Vec<TrajectoryPoint> = Vec::new();
    for line in numbered_lines(path)? {
        let (lineno, line) = line?;
        let perr = |message: String| Error::Parse { path: path.into(), line: lineno, message };
        let text = line.trim();
        if text.is_empty() || text.starts_with('#') {
            continue;
        }
        let p = match format {
            TrajectoryFormat::JsonLines => parse_json_point(text).map_err(perr)?,
            TrajectoryFormat::Tum => parse_tum_point(text).map_err(perr)?,
        };
        if !(p.t.is_finite() && p.pose.is_finite()) {
            return Err(perr(format!("pose at t = {} is not finite", p.t)));
        }
        if let Some(prev) = points.last().filter(|prev| p.t < prev.t) {
            return Err(perr(format!("time decreases from {} to {}", prev.t, p.t)));
        }
        points.push(p);
    }
    Trajectory::new(points).map_err(|e| Error::Parse { path: path.into(), line: 0, message: e.to_string() })
}

/// One JSON Lines trajectory point.
#[derive(Serialize, Deserialize)]
struct PointJson {
    t: f64,
    #[serde(with = "pose")]
    pose: Pose2,
    #[serde(default, skip_serializing_if = "Option::is_none", with = "opt_cov")]
    cov: Option<Matrix3<f64>>,
}

fn parse_json_point(text: &str) -> std::result::Result<TrajectoryPoint, String> {
    let p: PointJson = serde_json::from_str(text).map_err(|e| format!("invalid trajectory point: {e}"))?;
    Ok(TrajectoryPoint { t: p.t, pose: p.pose, cov: p.cov })
}

fn parse_tum_point(text: &str) -> std::result::Result<TrajectoryPoint, String> {
    let f: Vec<f64> = text
        .split_whitespace()
        .map(|s| s.parse::<f64>().map_err(|_| format!("\"{s}\" is not a number")))
        .collect::<std::result::Result<_, _>>()?;
    if f.len() != 8 {
        return Err(format!("a TUM line has 8 columns (t x y z qx qy qz qw), found {}", f.len()));
    }
    let (qx, qy, qz, qw) = (f[4], f[5], f[6], f[7]);
    let norm2 = qw * qw + qx * qx + qy * qy + qz * qz;
    if !(norm2 > 1e-12) {
        return Err("the quaternion has zero norm".into());
    }
    // Scale-free form: correct for quaternions that are not exactly unit (few printed digits).
    let yaw = (2.0 * (qw * qz + qx * qy)).atan2(qw * qw + qx * qx - qy * qy - qz * qz);
    Ok(TrajectoryPoint { t: f[0], pose: Pose2::new(f[1], f[2], yaw), cov: None })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trajectories_round_trip_in_both_formats() {
        let dir = std::env::temp_dir().join(format!("sensorkit-traj-{}", std::process::id()));
        let traj = Trajectory::new(vec![
            TrajectoryPoint { t: 0.0, pose: Pose2::new(1.0, 2.0, 3.0), cov: Some(Matrix3::identity() * 0.1) },
            TrajectoryPoint { t: 0.5, pose: Pose2::new(-1.0, 0.5, -2.0), cov: None },
        ])
        .unwrap();
        for (name, fmt) in [("a.jsonl", TrajectoryFormat::JsonLines), ("a.tum", TrajectoryFormat::Tum)] {
            let path = dir.join(name);
            write_trajectory(&path, &traj, fmt).unwrap();
            let back = read_trajectory(&path, None).unwrap();
            assert_eq!(back.len(), 2);
            for (a, b) in back.points.iter().zip(&traj.points) {
                assert!((a.t - b.t).abs() < 1e-9 && (a.pose.x - b.pose.x).abs() < 1e-12);
                assert!(sensorkit_core::angle::angle_diff(a.pose.theta, b.pose.theta).abs() < 1e-12);
            }
            if fmt == TrajectoryFormat::JsonLines {
                assert_eq!(back.points[0].cov, traj.points[0].cov);
            }
        }
        std::fs::write(dir.join("bad.tum"), "0 1 2 0 0 0 0 1\n1 2 3\n").unwrap();
        let err = read_trajectory(&dir.join("bad.tum"), None).unwrap_err().to_string();
        assert!(err.contains("bad.tum:2"), "{err}");
        std::fs::write(dir.join("late.tum"), "# comment\n1 0 0 0 0 0 0 1\n0.5 0 0 0 0 0 0 1\n").unwrap();
        let err = read_trajectory(&dir.join("late.tum"), None).unwrap_err().to_string();
        assert!(err.contains("late.tum:3") && err.contains("decreases"), "{err}");
        // A quaternion that is not normalized still gives its yaw: (0, 0, 1, 1) is 90°.
        std::fs::write(dir.join("q.tum"), "0 0 0 0 0 0 1 1\n").unwrap();
        let yaw = read_trajectory(&dir.join("q.tum"), None).unwrap().points[0].pose.theta;
        assert!((yaw - std::f64::consts::FRAC_PI_2).abs() < 1e-12, "{yaw}");
        std::fs::remove_dir_all(dir).ok();
    }
}
