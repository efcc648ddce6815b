//! Observations: what a sensor's front-end hands to an estimator.
//!
//! Estimators (localization, SLAM) do not call feature extractors. Each sensor has a front-end
//! that turns its records into [`Observation`]s in the robot frame, each with its noise: the
//! landmark records of a log ([`LandmarkFrontEnd`]), laser scans through a line extractor
//! (`sensorkit::laser::LineFrontEnd`), and, as they come, sonar and camera features. An
//! estimator takes any set of front-ends and never knows which sensor spoke.

use crate::error::{ensure_positive, Result};
use crate::geometry::Line2;
use crate::log::{Record, Stamped};
use nalgebra::Matrix2;

/// One feature measured from the robot, in the robot frame, with its noise.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Observation {
    /// A point landmark by range and bearing, with the covariance over `(r, b)`.
    RangeBearing {
        /// Range (m).
        range: f64,
        /// Bearing (rad), in the robot frame.
        bearing: f64,
        /// Noise covariance over `(range, bearing)`.
        cov: Matrix2<f64>,
        /// Known identity, when the data give it (simulated truth, a data set's association).
        id: Option<u64>,
    },
    /// A beacon of known identity by range only.
    Range {
        /// Range (m).
        range: f64,
        /// Range variance (m²).
        variance: f64,
        /// Beacon identity.
        id: u64,
    },
    /// A point landmark by bearing only (e.g. a camera's vertical edge).
    Bearing {
        /// Bearing (rad), in the robot frame.
        bearing: f64,
        /// Bearing variance (rad²).
        variance: f64,
        /// Known identity, if any.
        id: Option<u64>,
    },
    /// A line in the robot frame (Hessian normal form, ρ ≥ 0), with the covariance over `(ρ, α)`.
    Line {
        /// The line `x cos α + y sin α = ρ` in the robot frame.
        line: Line2,
        /// Noise covariance over `(ρ, α)`.
        cov: Matrix2<f64>,
    },
}

/// A sensor's front-end: turns log records into observations.
pub trait FeatureFrontEnd {
    /// Appends the observations of `record` to `out`; records it does not read add nothing.
    fn observe(&mut self, record: &Stamped, out: &mut Vec<Observation>) -> Result<()>;
}

/// The front-end of a log's `landmarks` (range-bearing) and `ranges` (range-only) records.
///
/// A record's own `range_sigma` / `bearing_sigma` win; these are used when it gives none.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LandmarkFrontEnd {
    /// Range σ (m) for records without one. Default 0.1.
    pub range_sigma: f64,
    /// Bearing σ (rad) for records without one. Default 0.01.
    pub bearing_sigma: f64,
}

impl Default for LandmarkFrontEnd {
    fn default() -> Self {
        LandmarkFrontEnd { range_sigma: 0.1, bearing_sigma: 0.01 }
    }
}

impl FeatureFrontEnd for LandmarkFrontEnd {
    fn observe(&mut self, record: &Stamped, out: &mut Vec<Observation>) -> Result<()> {
        match &record.record {
            Record::Landmarks { observations, range_sigma, bearing_sigma } => {
                let sr = ensure_positive(range_sigma.unwrap_or(self.range_sigma), "range σ")?;
                let sb = ensure_positive(bearing_sigma.unwrap_or(self.bearing_sigma), "bearing σ")?;
                let cov = Matrix2::new(sr * sr, 0.0, 0.0, sb * sb);
                out.extend(observations.iter().map(|o| Observation::RangeBearing {
                    range: o.range,
                    bearing: o.bearing,
                    cov,
                    id: o.id,
                }));
            }
            Record::Ranges { observations, range_sigma } => {
                let variance = ensure_positive(range_sigma.unwrap_or(self.range_sigma), "range σ")?.powi(2);
                out.extend(observations.iter().map(|o| Observation::Range { range: o.range, variance, id: o.id }));
            }
            _ => {}
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::{LandmarkObservation, RangeObservation};

    #[test]
    fn landmark_records_become_observations_with_their_own_or_the_default_noise() {
        let mut front = LandmarkFrontEnd::default();
        let mut out = Vec::new();
        let rb = Stamped::new(
            1.0,
            Record::Landmarks {
                observations: vec![LandmarkObservation { range: 4.0, bearing: 0.5, id: Some(3) }],
                range_sigma: Some(0.2),
                bearing_sigma: None,
            },
        );
        front.observe(&rb, &mut out).unwrap();
        let ranges = Stamped::new(
            1.0,
            Record::Ranges { observations: vec![RangeObservation { range: 2.0, id: 9 }], range_sigma: None },
        );
        front.observe(&ranges, &mut out).unwrap();
        front.observe(&Stamped::new(2.0, Record::Encoders { left: 0, right: 0 }), &mut out).unwrap();
        assert_eq!(out.len(), 2);
        let Observation::RangeBearing { cov, id, .. } = out[0] else { panic!("{:?}", out[0]) };
        assert_eq!(id, Some(3));
        assert!((cov[(0, 0)] - 0.04).abs() < 1e-15 && (cov[(1, 1)] - 1e-4).abs() < 1e-15);
        assert_eq!(out[1], Observation::Range { range: 2.0, variance: 0.1f64.powi(2), id: 9 });
        let bad = Stamped::new(3.0, Record::Ranges { observations: vec![], range_sigma: Some(f64::NAN) });
        assert!(front.observe(&bad, &mut out).is_err());
    }
}
