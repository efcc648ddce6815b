//! A writer of 2D pose graphs in g2o's text format, as g2o and GTSAM (`readG2o`) read them:
//!
//! ```text
//! VERTEX_SE2 id x y θ
//! VERTEX_XY  id x y
//! EDGE_SE2    i j dx dy dθ  I11 I12 I13 I22 I23 I33     (information = covariance⁻¹, upper triangle)
//! EDGE_SE2_XY i l x y       I11 I12 I22                  (the point in the frame of pose i)
//! ```
//!
//! Edges hold covariances here and are written as information matrices, so that a user can
//! optimize the same run (odometry and sightings of a SLAM run) in g2o or GTSAM.

use super::text::create_text;
use nalgebra::{Matrix2, Matrix3};
use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::{Point2, Pose2};
use sensorkit_estimation::slam::{FeatureKind, SlamInput, SlamRun, StepMotion};
use std::io::Write;
use std::path::Path;

/// The covariance added to an odometry edge whose covariance is singular: (1 mm)², (1 mm)²,
/// (0.001°)².
const EDGE_COV_FLOOR: [f64; 3] = [1e-6, 1e-6, 3e-10];

/// A 2D pose–landmark graph.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct G2oGraph {
    /// Pose vertices `(id, pose)`.
    pub poses: Vec<(u64, Pose2)>,
    /// Point vertices `(id, point)`.
    pub points: Vec<(u64, Point2)>,
    /// Pose–pose edges `(i, j, pose j in frame i, covariance)`.
    pub odometry: Vec<(u64, u64, Pose2, Matrix3<f64>)>,
    /// Pose–point edges `(i, l, point in frame i, covariance)`.
    pub sightings: Vec<(u64, u64, Point2, Matrix2<f64>)>,
}

/// The covariance of a point seen at range r and bearing b with covariance `cov` over (r, b):
/// `J cov Jᵀ`, `J = [[cos b, −r sin b], [sin b, r cos b]]`, and the point.
pub fn point_from_range_bearing_in_robot(range: f64, bearing: f64, cov: &Matrix2<f64>) -> (Point2, Matrix2<f64>) {
    let (s, c) = bearing.sin_cos();
    let j = Matrix2::new(c, -range * s, s, range * c);
    (Point2::new(range * c, range * s), j * cov * j.transpose())
}

impl G2oGraph {
    /// The graph of a SLAM run: one pose vertex per step (the filtered pose, ids `0…`), one
    /// point vertex per point landmark of the final map (id `steps + map id`, so that the ids
    /// share one namespace as g2o wants), an `EDGE_SE2` between consecutive steps (the step's
    /// increment; identity when it has none) and an `EDGE_SE2_XY` per point observation paired with a landmark still in the map (the
    /// range-bearing covariance turned into x–y). Line landmarks have no g2o 2D type and are
    /// left out.
    pub fn from_slam_run(run: &SlamRun, inputs: &[SlamInput]) -> Self {
        let steps = run.poses.len() as u64;
        let mut g = G2oGraph {
            poses: run.poses.iter().enumerate().map(|(k, p)| (k as u64, *p)).collect(),
            ..Default::default()
        };
        for (k, lm) in run.state.landmarks.iter().enumerate() {
            if lm.kind == FeatureKind::Point {
                let m = run.state.landmark_mean(k);
                g.points.push((steps + lm.id, Point2::new(m[0], m[1])));
            }
        }
        for (k, (input, rep)) in inputs.iter().zip(&run.reports).enumerate() {
            if k > 0 {
                // No motion between two steps is an identity edge, and a singular covariance
                // (e.g. a log's exact odometry) gets a floor, so that the chain stays connected
                // and every edge has an information matrix.
                let (delta, cov) = match &input.motion {
                    StepMotion::Increment { delta, cov } => (*delta, *cov),
                    StepMotion::None | StepMotion::Known(_) => (Pose2::identity(), Matrix3::zeros()),
                };
                let cov =
                    if cov.determinant() > 0.0 { cov } else { cov + Matrix3::from_diagonal(&EDGE_COV_FLOOR.into()) };
                g.odometry.push((k as u64 - 1, k as u64, delta, cov));
            }
            for (o, p) in input.observations.iter().zip(&rep.pairing) {
                let Some(id) = p else { continue };
                if o.kind != FeatureKind::Point || run.state.landmark_by_id(*id).is_none() {
                    continue;
                }
                let (pt, c) = point_from_range_bearing_in_robot(o.z[0], o.z[1], &o.cov);
                g.sightings.push((k as u64, steps + id, pt, c));
            }
        }
        g
    }
}

fn io_err(path: &Path, e: std::io::Error) -> Error {
    Error::Io { path: path.to_path_buf(), source: e }
}

/// Writes `graph` to `path` (gzipped when it ends in `.gz`). A covariance that cannot be
/// inverted is `Error::NotPositiveDefinite`.
pub fn write_g2o(path: &Path, graph: &G2oGraph) -> Result<()> {
    let mut text = String::new();
    use std::fmt::Write as _;
    for (id, p) in &graph.poses {
        let _ = writeln!(text, "VERTEX_SE2 {id} {} {} {}", p.x, p.y, p.theta);
    }
    for (id, p) in &graph.points {
        let _ = writeln!(text, "VERTEX_XY {id} {} {}", p.x, p.y);
    }
    for (i, j, d, cov) in &graph.odometry {
        // `+ 0.0` writes an inverse's −0 as 0.
        let info = cov.try_inverse().filter(|m| m.iter().all(|v| v.is_finite())).map(|m| m.map(|v| v + 0.0));
        let Some(m) = info else {
            return Err(Error::not_pd(format!("EDGE_SE2 {i} {j}: covariance is singular")));
        };
        let _ = writeln!(
            text,
            "EDGE_SE2 {i} {j} {} {} {} {} {} {} {} {} {}",
            d.x,
            d.y,
            d.theta,
            m[(0, 0)],
            m[(0, 1)],
            m[(0, 2)],
            m[(1, 1)],
            m[(1, 2)],
            m[(2, 2)]
        );
    }
    for (i, l, p, cov) in &graph.sightings {
        let info = cov.try_inverse().filter(|m| m.iter().all(|v| v.is_finite())).map(|m| m.map(|v| v + 0.0));
        let Some(m) = info else {
            return Err(Error::not_pd(format!("EDGE_SE2_XY {i} {l}: covariance is singular")));
        };
        let _ = writeln!(text, "EDGE_SE2_XY {i} {l} {} {} {} {} {}", p.x, p.y, m[(0, 0)], m[(0, 1)], m[(1, 1)]);
    }
    let mut w = create_text(path)?;
    w.write_all(text.as_bytes()).map_err(|e| io_err(path, e))?;
    w.flush().map_err(|e| io_err(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_graph_is_written_with_information_matrices() {
        let g = G2oGraph {
            poses: vec![(0, Pose2::identity()), (1, Pose2::new(1.0, 0.0, 0.5))],
            points: vec![(10, Point2::new(3.0, 4.0))],
            odometry: vec![(
                0,
                1,
                Pose2::new(1.0, 0.0, 0.5),
                Matrix3::from_diagonal(&nalgebra::Vector3::new(0.01, 0.04, 0.25)),
            )],
            sightings: vec![(1, 10, Point2::new(2.0, 4.0), Matrix2::new(0.5, 0.0, 0.0, 0.25))],
        };
        let p = std::env::temp_dir().join(format!("sensorkit_g2o_{}.g2o", std::process::id()));
        write_g2o(&p, &g).unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "VERTEX_SE2 0 0 0 0");
        assert_eq!(lines[2], "VERTEX_XY 10 3 4");
        assert_eq!(lines[3], "EDGE_SE2 0 1 1 0 0.5 100 0 0 25 0 4");
        assert_eq!(lines[4], "EDGE_SE2_XY 1 10 2 4 2 0 4");
        let bad = G2oGraph { odometry: vec![(0, 1, Pose2::identity(), Matrix3::zeros())], ..Default::default() };
        assert!(write_g2o(&p, &bad).is_err());
        std::fs::remove_file(p).ok();
        // Range 2 straight ahead, σ_b = 0.1: lateral variance r² σ_b² = 0.04.
        let (pt, c) = point_from_range_bearing_in_robot(2.0, 0.0, &Matrix2::new(0.01, 0.0, 0.0, 0.01));
        assert!(
            (pt - Point2::new(2.0, 0.0)).norm() < 1e-15
                && (c[(1, 1)] - 0.04).abs() < 1e-15
                && (c[(0, 0)] - 0.01).abs() < 1e-15
        );
    }
}
