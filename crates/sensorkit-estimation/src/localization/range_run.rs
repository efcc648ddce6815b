//! A range-only log prepared once for the range-model searches.
//!
//! The range scale and σ searches ([`super::range_scale`], [`super::range_noise`]) run the
//! localizer once per candidate. What does not depend on the candidate is done here, once: the
//! motion front-end turns the motion records into increments with covariance, the landmark
//! front-end turns the `ranges` records into observations, and (for the EKF) the increments
//! between two range updates are composed into one:
//!
//! ```text
//! U = u₁ ⊕ u₂,   Σ_U = J_a Σ₁ J_aᵀ + J_b Σ₂ J_bᵀ   (J_a, J_b: the Jacobians of ⊕ at (u₁, u₂))
//! ```
//!
//! This is exact for the EKF: the chain rule gives `J1⊕(x, U) = J1⊕(x₁, u₂) J1⊕(x, u₁)` and
//! `J2⊕(x, U) J_a = J1⊕(x₁, u₂) J2⊕(x, u₁)`, `J2⊕(x, U) J_b = J2⊕(x₁, u₂)`, so one prediction by
//! U gives the mean and covariance of the two predictions (to round-off), and a candidate costs
//! one prediction and one update per range instead of one prediction per motion record. The
//! UKF's sigma points are not linear in this way, so its increments are kept one by one.

use super::localizer::{FilterKind, LocalizationParams, Localizer};
use super::motion::OdometryStep;
use sensorkit_core::error::Result;
use sensorkit_core::log::{Record, Stamped};
use sensorkit_core::map::LandmarkMap;
use sensorkit_core::observation::{FeatureFrontEnd, LandmarkFrontEnd, Observation};
use sensorkit_core::uncertainty::Gaussian;

/// One step of a prepared run.
#[derive(Debug, Clone, Copy)]
enum Event {
    /// A prediction by a (possibly composed) increment.
    Predict(OdometryStep),
    /// A beacon range with the variance its record gives (or the default σ²).
    Range { id: u64, range: f64, variance: f64 },
}

/// The candidate-independent part of localizing a log with range observations: the start, and
/// the predictions and range observations in record order (each with its record's number).
#[derive(Debug, Clone)]
pub(crate) struct RangeRun {
    start: Gaussian<3>,
    events: Vec<(usize, Event)>,
    params: LocalizationParams,
}

impl RangeRun {
    /// Prepares `records` for runs with `params` (its motion front-end, filter and default σ).
    /// Only motion and `ranges` records matter; the searches run on range-only logs.
    pub(crate) fn new(records: &[Stamped], params: &LocalizationParams) -> Result<Self> {
        let (mut motion, start) = super::run::motion_and_start(records, params)?;
        let mut front = LandmarkFrontEnd { range_sigma: params.range_sigma, bearing_sigma: params.bearing_sigma };
        let compose = params.filter == FilterKind::Ekf;
        let mut events: Vec<(usize, Event)> = Vec::new();
        let mut observations = Vec::new();
        for (i, s) in records.iter().enumerate() {
            let place = || format!("record {} (t = {})", i + 1, s.t);
            if let Some(m) = motion.as_mut() {
                if let Some(inc) = m.step(i, s)? {
                    let step = OdometryStep { delta: inc.increment.mean, cov: inc.increment.cov };
                    match events.last_mut() {
                        Some((_, Event::Predict(last))) if compose => *last = compose_steps(last, &step),
                        _ => events.push((i, Event::Predict(step))),
                    }
                }
            }
            if let Record::Ranges { .. } = s.record {
                observations.clear();
                front.observe(s, &mut observations).map_err(|e| e.at(&place()))?;
                events.extend(observations.iter().filter_map(|o| match *o {
                    Observation::Range { range, variance, id } => Some((i, Event::Range { id, range, variance })),
                    _ => None,
                }));
            }
        }
        Ok(RangeRun { start, events, params: *params })
    }

    /// The NIS (before gating) of every associated range update when every range is divided
    /// by `scale` and, when given, every range σ is `sigma`.
    pub(crate) fn range_nis(&self, map: &LandmarkMap, scale: f64, sigma: Option<f64>) -> Result<Vec<f64>> {
        let mut loc = Localizer::new(map.clone(), self.params, self.start)?;
        let variance_of = |v: f64| sigma.map_or(v, |s| s * s);
        for (i, e) in &self.events {
            let place = || format!("record {}", i + 1);
            match *e {
                Event::Predict(step) => loc.predict(&step).map_err(|e| e.at(&place()))?,
                Event::Range { id, range, variance } => {
                    loc.observe_range(id, range / scale, variance_of(variance)).map_err(|e| e.at(&place()))?;
                }
            }
        }
        Ok(loc.stats.nis.iter().filter(|n| n.1 == 1).map(|n| n.0).collect())
    }
}

/// `a ⊕ b` for two uncertain increments: `Σ = J_a Σ_a J_aᵀ + J_b Σ_b J_bᵀ`.
fn compose_steps(a: &OdometryStep, b: &OdometryStep) -> OdometryStep {
    let j = a.delta.compose_jacobians(&b.delta);
    let cov = j.wrt_a * a.cov * j.wrt_a.transpose() + j.wrt_b * b.cov * j.wrt_b.transpose();
    OdometryStep { delta: a.delta.compose(&b.delta), cov: 0.5 * (cov + cov.transpose()) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::localization::run::localize;
    use nalgebra::{Matrix2, Matrix3, Vector2};
    use sensorkit_core::geometry::Pose2;
    use sensorkit_core::log::RangeObservation;
    use sensorkit_core::map::{Landmark, LandmarkKind};

    fn log() -> (Vec<Stamped>, LandmarkMap) {
        let map = LandmarkMap::new(vec![
            Landmark::from_mean(1, LandmarkKind::Beacon, Vector2::new(10.0, 0.0), Matrix2::zeros()),
            Landmark::from_mean(2, LandmarkKind::Beacon, Vector2::new(0.0, 10.0), Matrix2::zeros()),
        ])
        .unwrap();
        let mut log =
            vec![Stamped::new(0.0, Record::Start { pose: Pose2::identity(), cov: Some(Matrix3::identity() * 0.01) })];
        let cov = Some(Matrix3::from_diagonal(&nalgebra::Vector3::new(1e-3, 5e-4, 2e-4)));
        for k in 1..60 {
            let t = k as f64 * 0.1;
            log.push(Stamped::new(t, Record::Odometry { delta: Pose2::new(0.1, 0.0, 0.03), cov }));
            if k % 4 == 0 {
                let observations = vec![RangeObservation { id: 1 + (k / 4) % 2, range: 9.0 + 0.01 * k as f64 }];
                log.push(Stamped::new(t, Record::Ranges { observations, range_sigma: Some(0.2) }));
            }
        }
        (log, map)
    }

    #[test]
    fn composed_increments_give_the_nis_of_the_full_ekf_run() {
        let (log, map) = log();
        let params = LocalizationParams::default();
        let full: Vec<f64> =
            localize(&log, &map, &params).unwrap().stats.nis.iter().filter(|n| n.1 == 1).map(|n| n.0).collect();
        let run = RangeRun::new(&log, &params).unwrap();
        // 14 ranges, and one composed prediction before each (plus none after the last range
        // that matters for the NIS): far fewer predictions than the 59 odometry records.
        assert!(run.events.len() < 40, "{}", run.events.len());
        let fast = run.range_nis(&map, 1.0, None).unwrap();
        assert_eq!(fast.len(), full.len());
        for (a, b) in fast.iter().zip(&full) {
            assert!((a - b).abs() <= 1e-9 * b.max(1.0), "{a} vs {b}");
        }
    }

    #[test]
    fn scale_and_sigma_act_on_the_prepared_ranges_as_on_the_records() {
        let (log, map) = log();
        let params = LocalizationParams { filter: FilterKind::Ukf, ..Default::default() };
        let changed = super::super::range_noise::set_range_sigma(&super::super::scale_ranges(&log, 1.05), 0.3);
        let full: Vec<f64> =
            localize(&changed, &map, &params).unwrap().stats.nis.iter().filter(|n| n.1 == 1).map(|n| n.0).collect();
        let fast = RangeRun::new(&log, &params).unwrap().range_nis(&map, 1.05, Some(0.3)).unwrap();
        assert_eq!(fast.len(), full.len());
        for (a, b) in fast.iter().zip(&full) {
            assert!((a - b).abs() <= 1e-9 * b.max(1.0), "{a} vs {b}");
        }
    }
}
