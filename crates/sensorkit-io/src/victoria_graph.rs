//! The Victoria Park pose graph of GTSAM's examples (`victoria_park.txt`): odometry between
//! consecutive poses and tree sightings with the association solved.
//!
//! ```text
//! ODOMETRY i j dx dy dθ  c11 c12 c13 c22 c23 c33    pose j in the frame of pose i, upper triangle
//!                                                    of the 3×3 **covariance** (as GTSAM reads it)
//! LANDMARK i l lx ly  v1 v2 v3                       tree l seen from pose i at (lx, ly) in the
//!                                                    robot frame (x forward, y left)
//! ```
//!
//! GTSAM's loader turns a sighting into range `hypot(lx, ly)` and bearing `atan2(ly, lx)` with
//! `σ_r = √v1` and `σ_b = √(v1/10)` when `v1 = v3` (the x–y values taken as the spread at
//! 10 m); [`GraphSighting::range_bearing`] does the same, so that an EKF over this file and
//! GTSAM's optimum use one noise model. Pose and landmark ids share one integer namespace.

use super::text::numbered_lines;
use nalgebra::{Matrix2, Matrix3};
use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::{Point2, Pose2};
use sensorkit_core::log::{LandmarkObservation, Record, Stamped};
use sensorkit_estimation::slam::{SlamInput, SlamObservation, StepMotion};
use std::collections::HashMap;
use std::path::Path;

/// One `ODOMETRY` line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraphOdometry {
    /// The pose the increment starts from.
    pub from: u64,
    /// The pose it ends at.
    pub to: u64,
    /// Pose `to` in the frame of pose `from`.
    pub delta: Pose2,
    /// The covariance of `delta`.
    pub cov: Matrix3<f64>,
}

/// One `LANDMARK` line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraphSighting {
    /// The pose it was seen from.
    pub pose: u64,
    /// The landmark's id.
    pub landmark: u64,
    /// The landmark in the robot frame.
    pub point_in_robot: Point2,
    /// The file's three noise values `v1 v2 v3`.
    pub values: [f64; 3],
}

impl GraphSighting {
    /// `(range, bearing)` and its covariance as GTSAM's loader builds them: `σ_r = √v1`,
    /// `σ_b = √(v1/10)` when `v1 = v3` (always, in the published file); otherwise the mean of
    /// `v1` and `v3` takes v1's place.
    pub fn range_bearing(&self) -> (f64, f64, Matrix2<f64>) {
        let (x, y) = (self.point_in_robot.x, self.point_in_robot.y);
        let v = if (self.values[0] - self.values[2]).abs() < 1e-4 {
            self.values[0]
        } else {
            0.5 * (self.values[0] + self.values[2])
        };
        (x.hypot(y), y.atan2(x), Matrix2::new(v, 0.0, 0.0, v / 10.0))
    }
}

/// The whole graph, in file order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VictoriaGraph {
    /// The odometry lines.
    pub odometry: Vec<GraphOdometry>,
    /// The sightings.
    pub sightings: Vec<GraphSighting>,
}

impl VictoriaGraph {
    /// The number of distinct pose ids (over odometry and sightings).
    pub fn pose_count(&self) -> usize {
        let mut ids: Vec<u64> =
            self.odometry.iter().flat_map(|o| [o.from, o.to]).chain(self.sightings.iter().map(|s| s.pose)).collect();
        ids.sort_unstable();
        ids.dedup();
        ids.len()
    }

    /// The EKF-SLAM inputs: step 0 at the first odometry line's `from` pose (no motion), then
    /// one step per odometry line with the sightings from its `to` pose as range-bearing
    /// observations carrying the file's landmark id (read only by `known` association). Pose
    /// ids skip the landmark ids (one namespace), so the odometry must form one chain in file
    /// order (each line starting where the previous one ended); anything else, or a sighting
    /// from a pose off the chain, is `Error::InvalidInput`.
    pub fn slam_inputs(&self) -> Result<Vec<SlamInput>> {
        let mut by_pose: HashMap<u64, Vec<SlamObservation>> = HashMap::new();
        for s in &self.sightings {
            let (r, b, cov) = s.range_bearing();
            by_pose.entry(s.pose).or_default().push(SlamObservation::point(r, b, cov, Some(s.landmark)));
        }
        let Some(first) = self.odometry.first().map(|o| o.from) else {
            return Ok(Vec::new());
        };
        let mut out = Vec::with_capacity(self.odometry.len() + 1);
        out.push(SlamInput { motion: StepMotion::None, observations: by_pose.remove(&first).unwrap_or_default() });
        let mut at = first;
        for (k, o) in self.odometry.iter().enumerate() {
            if o.from != at {
                return Err(Error::invalid(format!("odometry {k} starts at pose {}, expected {at}", o.from)));
            }
            at = o.to;
            out.push(SlamInput {
                motion: StepMotion::Increment { delta: o.delta, cov: o.cov },
                observations: by_pose.remove(&o.to).unwrap_or_default(),
            });
        }
        if let Some(p) = by_pose.keys().next() {
            return Err(Error::invalid(format!("a sighting from pose {p}, which the odometry chain never visits")));
        }
        Ok(out)
    }

    /// The graph as log records, so that every command reads it as a log: a `start` at the
    /// identity (zero covariance), then per step of [`VictoriaGraph::slam_inputs`] an `odometry`
    /// record with the file's covariance and one `landmarks` record per sighting (its σ_r and
    /// σ_b, and the file's landmark id). The graph has no times: step k is at `t = k` s.
    pub fn to_records(&self) -> Result<Vec<Stamped>> {
        let inputs = self.slam_inputs()?;
        let mut out = Vec::with_capacity(1 + inputs.len() + self.sightings.len());
        out.push(Stamped::new(0.0, Record::Start { pose: Pose2::identity(), cov: Some(Matrix3::zeros()) }));
        for (k, input) in inputs.iter().enumerate() {
            let t = k as f64;
            if let StepMotion::Increment { delta, cov } = input.motion {
                out.push(Stamped::new(t, Record::Odometry { delta, cov: Some(cov) }));
            }
            for o in &input.observations {
                out.push(Stamped::new(
                    t,
                    Record::Landmarks {
                        observations: vec![LandmarkObservation { range: o.z[0], bearing: o.z[1], id: o.id }],
                        range_sigma: Some(o.cov[(0, 0)].sqrt()),
                        bearing_sigma: Some(o.cov[(1, 1)].sqrt()),
                    },
                ));
            }
        }
        Ok(out)
    }

    /// The distinct landmark ids, sorted.
    pub fn landmark_ids(&self) -> Vec<u64> {
        let mut ids: Vec<u64> = self.sightings.iter().map(|s| s.landmark).collect();
        ids.sort_unstable();
        ids.dedup();
        ids
    }
}

fn parse_err(path: &Path, line: usize, message: String) -> Error {
    Error::Parse { path: path.to_path_buf(), line, message }
}

/// Reads `victoria_park.txt(.gz)`. Blank lines and `#` comments are skipped; another tag, a
/// wrong field count, a non-finite value or a covariance that is not symmetric positive
/// semidefinite is an [`Error::Parse`] naming the line.
pub fn read_victoria_graph(path: &Path) -> Result<VictoriaGraph> {
    let mut g = VictoriaGraph::default();
    for line in numbered_lines(path)? {
        let (no, line) = line?;
        let f: Vec<&str> = line.split_ascii_whitespace().collect();
        if f.is_empty() || f[0].starts_with('#') {
            continue;
        }
        let want = match f[0] {
            "ODOMETRY" => 12,
            "LANDMARK" => 8,
            t => return Err(parse_err(path, no, format!("unknown tag {t:?}, expected ODOMETRY or LANDMARK"))),
        };
        if f.len() != want {
            return Err(parse_err(path, no, format!("{} fields, expected {want} for {}", f.len(), f[0])));
        }
        let id = |k: usize| f[k].parse::<u64>().map_err(|e| parse_err(path, no, format!("field {k} {:?}: {e}", f[k])));
        let mut v = Vec::with_capacity(want - 3);
        for (k, s) in f.iter().enumerate().skip(3) {
            let x: f64 = s.parse().map_err(|e| parse_err(path, no, format!("field {k} {s:?}: {e}")))?;
            if !x.is_finite() {
                return Err(parse_err(path, no, format!("field {k} is {x}")));
            }
            v.push(x);
        }
        if f[0] == "ODOMETRY" {
            let c = Matrix3::new(v[3], v[4], v[5], v[4], v[6], v[7], v[5], v[7], v[8]);
            sensorkit_core::uncertainty::covariance::validate_covariance(&c, "odometry covariance")
                .map_err(|e| parse_err(path, no, e.to_string()))?;
            g.odometry.push(GraphOdometry { from: id(1)?, to: id(2)?, delta: Pose2::new(v[0], v[1], v[2]), cov: c });
        } else {
            if !(v[2] > 0.0 && v[4] > 0.0) {
                return Err(parse_err(path, no, format!("sighting noise values {} {} must be > 0", v[2], v[4])));
            }
            if !(v[0].hypot(v[1]) > 0.0) {
                return Err(parse_err(path, no, "a sighting at range 0".into()));
            }
            g.sightings.push(GraphSighting {
                pose: id(1)?,
                landmark: id(2)?,
                point_in_robot: Point2::new(v[0], v[1]),
                values: [v[2], v[3], v[4]],
            });
        }
    }
    Ok(g)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(name: &str, text: &str) -> std::path::PathBuf {
        let p = std::env::temp_dir().join(format!("sensorkit_victoria_graph_{}_{name}.txt", std::process::id()));
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn a_small_graph_reads_with_its_covariances_and_gtsam_noise() {
        let p = write(
            "ok",
            "ODOMETRY 0 1 1.5 0.01 0.02 0.0001 0 0 4e-06 0 4e-06\n# c\n\nLANDMARK 1 7000 3 4 0.4 0 0.4\nODOMETRY 1 2 1 0 0 0.0001 0 0 4e-06 0 4e-06\n",
        );
        let g = read_victoria_graph(&p).unwrap();
        assert_eq!(g.odometry.len(), 2);
        assert_eq!(g.sightings.len(), 1);
        assert_eq!(g.pose_count(), 3);
        assert_eq!(g.landmark_ids(), vec![7000]);
        assert_eq!(g.odometry[0].cov[(1, 1)], 4e-6);
        let (r, b, cov) = g.sightings[0].range_bearing();
        assert!((r - 5.0).abs() < 1e-15 && (b - (4.0f64).atan2(3.0)).abs() < 1e-15);
        // σ_r = √0.4 = 0.632 m, σ_b = √0.04 = 0.2 rad.
        assert!((cov[(0, 0)] - 0.4).abs() < 1e-15 && (cov[(1, 1)] - 0.04).abs() < 1e-15);
        // As records: start, odometry 0→1 at t = 1 with the sighting, odometry 1→2 at t = 2.
        let rec = g.to_records().unwrap();
        assert_eq!(
            rec.iter().map(|s| s.record.type_name()).collect::<Vec<_>>(),
            ["start", "odometry", "landmarks", "odometry"]
        );
        assert_eq!(rec.iter().map(|s| s.t).collect::<Vec<_>>(), [0.0, 1.0, 1.0, 2.0]);
        let Record::Landmarks { observations, range_sigma, bearing_sigma } = &rec[2].record else { panic!() };
        assert_eq!(observations[0].id, Some(7000));
        assert!((range_sigma.unwrap() - 0.4f64.sqrt()).abs() < 1e-15 && (bearing_sigma.unwrap() - 0.2).abs() < 1e-15);
        std::fs::remove_file(p).ok();
    }

    #[test]
    fn malformed_lines_name_the_line() {
        for (name, text, line) in [
            ("tag", "ODOMETRY 0 1 1 0 0 1 0 0 1 0 1\nVERTEX 1 2 3\n", 2),
            ("count", "LANDMARK 1 2 3\n", 1),
            ("nan", "LANDMARK 1 2 nan 4 0.4 0 0.4\n", 1),
            ("cov", "ODOMETRY 0 1 1 0 0 -1 0 0 1 0 1\n", 1),
            ("zero", "LANDMARK 1 2 0 0 0.4 0 0.4\n", 1),
        ] {
            let p = write(name, text);
            match read_victoria_graph(&p) {
                Err(Error::Parse { line: l, .. }) => assert_eq!(l, line, "{name}"),
                other => panic!("{name}: {other:?}"),
            }
            std::fs::remove_file(p).ok();
        }
    }
}
