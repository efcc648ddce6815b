//! The map-based localizer: one EKF or UKF over the robot pose, fed by odometry and by
//! observations of known landmarks, with gated association.
//!
//! Association: an observation with a known id is matched to the map landmark of that id
//! (an id that is not in the map, or of the wrong kind, is a counted no-op). A range-bearing
//! observation without id goes to the point landmark with the smallest NIS, if that NIS is
//! inside the χ² gate (nearest neighbour; the candidates' NIS uses the EKF linearization also
//! when the UKF updates). Every update is then gated at the same χ² probability, which rejects
//! outliers (NIS is recorded before gating, for consistency checks).
//!
//! Landmark covariances in the map are added to R through the landmark Jacobian:
//! `R' = R + H_l Σ_l H_lᵀ`.

use super::measurements::{BearingOnly, RangeBearing, RangeOnly, WallLine};
use super::motion::{OdometryMotion, OdometryStep};
use crate::filters::{ekf_predict, ekf_update, ukf_predict, ukf_update, MeasurementModel, UpdateParams};
use nalgebra::{Matrix2, SVector, Vector1, Vector2};
use sensorkit_core::error::Result;
use sensorkit_core::geometry::{Line2, Point2};
use sensorkit_core::map::{Landmark, LandmarkKind, LandmarkMap};
use sensorkit_core::observation::Observation;
use sensorkit_core::uncertainty::chi2_quantile;
use sensorkit_core::uncertainty::unscented::UnscentedParams;
use sensorkit_core::uncertainty::Gaussian;
use sensorkit_sensors::odometry::DeadReckoningParams;

/// Which filter runs the localization.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FilterKind {
    /// Extended Kalman filter (default).
    #[default]
    Ekf,
    /// Unscented Kalman filter.
    Ukf,
}

impl FilterKind {
    /// The names of the filters, as [`FilterKind::name`] gives them.
    pub const NAMES: [&'static str; 2] = ["ekf", "ukf"];

    /// `"ekf"` or `"ukf"`.
    pub fn name(self) -> &'static str {
        match self {
            FilterKind::Ekf => "ekf",
            FilterKind::Ukf => "ukf",
        }
    }

    /// The filter called `name` (one of [`FilterKind::NAMES`]).
    ///
    /// ```
    /// use sensorkit::localization::FilterKind;
    /// assert_eq!(FilterKind::from_name("ukf"), Some(FilterKind::Ukf));
    /// assert!(FilterKind::NAMES.iter().all(|n| FilterKind::from_name(n).map(FilterKind::name) == Some(*n)));
    /// assert_eq!(FilterKind::from_name("pf"), None);
    /// ```
    pub fn from_name(name: &str) -> Option<FilterKind> {
        match name {
            "ekf" => Some(FilterKind::Ekf),
            "ukf" => Some(FilterKind::Ukf),
            _ => None,
        }
    }
}

/// Parameters of map-based localization.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalizationParams {
    /// EKF or UKF (default EKF).
    pub filter: FilterKind,
    /// Probability of the χ² gate for association and outlier rejection (default 0.999).
    pub gate_probability: f64,
    /// Range σ (m) of `landmarks` and `ranges` records that give none (default 0.1), for
    /// [`localize`](super::localize)'s landmark front-end.
    pub range_sigma: f64,
    /// Bearing σ (rad) of `landmarks` records that give none (default 0.01).
    pub bearing_sigma: f64,
    /// How motion records become increments: the motion front-end's parameters, the same as
    /// dead reckoning's (source, pose-update form, per-wheel, increment and control noise).
    pub motion: DeadReckoningParams,
    /// Sigma-point parameters of the UKF (α = 0.1, β = 2, κ = 0).
    pub unscented: UnscentedParams,
    /// Turn `scan` records into split-and-merge lines and associate them by gated nearest
    /// neighbour with the map's lines (default true; a map without lines ignores scans).
    pub scan_lines: bool,
}

impl Default for LocalizationParams {
    fn default() -> Self {
        LocalizationParams {
            filter: FilterKind::Ekf,
            gate_probability: 0.999,
            range_sigma: 0.1,
            bearing_sigma: 0.01,
            motion: DeadReckoningParams::default(),
            unscented: UnscentedParams::default(),
            scan_lines: true,
        }
    }
}

/// What happened to one observation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ObservationOutcome {
    /// Associated and applied.
    Applied {
        /// The landmark id.
        id: u64,
        /// NIS before gating.
        nis: f64,
    },
    /// Associated, but the update's gate rejected it (an outlier).
    Rejected {
        /// The landmark id.
        id: u64,
        /// NIS before gating.
        nis: f64,
    },
    /// The id is not in the map, or names a landmark of another kind: a no-op.
    Unknown,
    /// No landmark inside the gate (nearest-neighbour association): a no-op.
    Unassociated,
}

/// Counts and statistics of a localization run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LocalizationStats {
    /// Predictions made.
    pub predictions: usize,
    /// Observations applied.
    pub applied: usize,
    /// Observations rejected by the gate.
    pub rejected: usize,
    /// Observations of ids not in the map.
    pub unknown: usize,
    /// Observations that no landmark explains.
    pub unassociated: usize,
    /// `(NIS, measurement size)` of every associated observation, before gating.
    pub nis: Vec<(f64, usize)>,
}

/// A localizer over a known map: the state, the map, the parameters and the counts.
#[derive(Debug, Clone)]
pub struct Localizer {
    map: LandmarkMap,
    params: LocalizationParams,
    gates: [f64; 2],
    /// The current estimate of `world_from_robot` as `(x, y, θ)`.
    pub state: Gaussian<3>,
    /// What happened so far.
    pub stats: LocalizationStats,
}

impl Localizer {
    /// A localizer starting at `start`.
    pub fn new(map: LandmarkMap, params: LocalizationParams, start: Gaussian<3>) -> Result<Self> {
        let gates = [chi2_quantile(params.gate_probability, 1.0)?, chi2_quantile(params.gate_probability, 2.0)?];
        for (v, name) in [(params.range_sigma, "range σ"), (params.bearing_sigma, "bearing σ")] {
            sensorkit_core::error::ensure_positive(v, name)?;
        }
        Ok(Localizer { map, params, gates, state: Gaussian::new(start.mean, start.cov)?, stats: Default::default() })
    }

    /// The map it localizes against.
    pub fn map(&self) -> &LandmarkMap {
        &self.map
    }

    /// The map, to add, move or remove landmarks between steps.
    pub fn map_mut(&mut self) -> &mut LandmarkMap {
        &mut self.map
    }

    /// The parameters.
    pub fn params(&self) -> &LocalizationParams {
        &self.params
    }

    /// Moves by an odometry increment.
    pub fn predict(&mut self, step: &OdometryStep) -> Result<()> {
        self.state = match self.params.filter {
            FilterKind::Ekf => ekf_predict(&self.state, &OdometryMotion, step)?,
            FilterKind::Ukf => ukf_predict(&self.state, &OdometryMotion, step, &self.params.unscented)?,
        };
        self.stats.predictions += 1;
        Ok(())
    }

    fn apply<const M: usize, Me: MeasurementModel<3, M>>(
        &mut self,
        id: u64,
        z: &SVector<f64, M>,
        model: &Me,
    ) -> Result<ObservationOutcome> {
        let params = UpdateParams { gate: Some(self.gates[M - 1]) };
        let up = match self.params.filter {
            FilterKind::Ekf => ekf_update(&self.state, z, model, &params)?,
            FilterKind::Ukf => ukf_update(&self.state, z, model, &params, &self.params.unscented)?,
        };
        self.stats.nis.push((up.nis, M));
        self.state = up.state;
        if up.accepted {
            self.stats.applied += 1;
            Ok(ObservationOutcome::Applied { id, nis: up.nis })
        } else {
            self.stats.rejected += 1;
            Ok(ObservationOutcome::Rejected { id, nis: up.nis })
        }
    }

    fn landmark(&mut self, id: u64, kind: LandmarkKind) -> Option<Landmark> {
        match self.map.get(id) {
            Some(l) if l.kind() == kind => Some(*l),
            _ => {
                self.stats.unknown += 1;
                None
            }
        }
    }

    fn range_bearing_model(&self, l: &Landmark, noise: &Matrix2<f64>) -> RangeBearing {
        let m = RangeBearing { landmark: Point2::new(l.mean().x, l.mean().y), noise: *noise };
        let jl = m.jacobian_wrt_landmark(&self.state.mean);
        RangeBearing { noise: noise + jl * l.cov * jl.transpose(), ..m }
    }

    fn wall_line_model(&self, l: &Landmark, noise: &Matrix2<f64>) -> WallLine {
        let m = WallLine { line_in_world: Line2::new(l.mean().x, l.mean().y), noise: *noise };
        let jl = m.jacobian_wrt_landmark(&self.state.mean);
        WallLine { noise: noise + jl * l.cov * jl.transpose(), ..m }
    }

    /// Gated nearest neighbour: the map landmark of `kind` whose model (built by `model`) gives
    /// `z` the smallest NIS `νᵀS⁻¹ν`, `S = H P Hᵀ + R` (EKF linearization), if that NIS is inside
    /// the χ²₂ gate; else counts the observation as unassociated.
    fn nearest<Me: MeasurementModel<3, 2>>(
        &mut self,
        z: &Vector2<f64>,
        kind: LandmarkKind,
        model: impl Fn(&Self, &Landmark) -> Me,
    ) -> Option<Landmark> {
        let mut best: Option<(f64, Landmark)> = None;
        for l in self.map.of_kind(kind) {
            let m = model(self, l);
            let h = m.jacobian(&self.state.mean);
            let s = h * self.state.cov * h.transpose() + m.noise();
            let nu = m.residual(z, &m.predict(&self.state.mean));
            if let Ok(d) = crate::filters::consistency::nis(&nu, &s) {
                if best.is_none_or(|(b, _)| d < b) {
                    best = Some((d, *l));
                }
            }
        }
        match best {
            Some((d, l)) if d <= self.gates[1] => Some(l),
            _ => {
                self.stats.unassociated += 1;
                None
            }
        }
    }

    /// Observes a point landmark at `range`, `bearing` with noise covariance `noise`; by id
    /// when given, else by gated nearest neighbour among the map's points.
    pub fn observe_point(
        &mut self,
        range: f64,
        bearing: f64,
        id: Option<u64>,
        noise: &Matrix2<f64>,
    ) -> Result<ObservationOutcome> {
        let z = Vector2::new(range, bearing);
        let found = match id {
            Some(id) => self.landmark(id, LandmarkKind::Point).ok_or(ObservationOutcome::Unknown),
            None => self
                .nearest(&z, LandmarkKind::Point, |me, l| me.range_bearing_model(l, noise))
                .ok_or(ObservationOutcome::Unassociated),
        };
        match found {
            Ok(landmark) => {
                let model = self.range_bearing_model(&landmark, noise);
                self.apply(landmark.id, &z, &model)
            }
            Err(no_op) => Ok(no_op),
        }
    }

    /// Observes the range to beacon `id` with variance `variance`.
    pub fn observe_range(&mut self, id: u64, range: f64, variance: f64) -> Result<ObservationOutcome> {
        let Some(l) = self.landmark(id, LandmarkKind::Beacon) else {
            return Ok(ObservationOutcome::Unknown);
        };
        let m = RangeOnly { beacon: Point2::new(l.mean().x, l.mean().y), variance };
        let jl = m.jacobian_wrt_landmark(&self.state.mean);
        let variance = variance + (jl * l.cov * jl.transpose())[0];
        self.apply(id, &Vector1::new(range), &RangeOnly { variance, ..m })
    }

    /// Observes a line (in the robot frame) of the known wall `id` with noise covariance `noise`
    /// over `(ρ, α)`.
    pub fn observe_line(&mut self, id: u64, line_in_robot: &Line2, noise: &Matrix2<f64>) -> Result<ObservationOutcome> {
        let Some(l) = self.landmark(id, LandmarkKind::Line) else {
            return Ok(ObservationOutcome::Unknown);
        };
        let model = self.wall_line_model(&l, noise);
        self.apply(id, &Vector2::new(line_in_robot.rho, line_in_robot.alpha), &model)
    }

    /// Observes a line (in the robot frame) with noise covariance `noise` over `(ρ, α)`, and
    /// associates it with the map line of smallest NIS `νᵀS⁻¹ν` within the χ²₂ gate.
    pub fn observe_line_nearest(&mut self, line_in_robot: &Line2, noise: &Matrix2<f64>) -> Result<ObservationOutcome> {
        let z = Vector2::new(line_in_robot.rho, line_in_robot.alpha);
        match self.nearest(&z, LandmarkKind::Line, |me, l| me.wall_line_model(l, noise)) {
            Some(l) => self.observe_line(l.id, line_in_robot, noise),
            None => Ok(ObservationOutcome::Unassociated),
        }
    }

    /// Applies one observation from any sensor's front-end: a range-bearing point (by id, or
    /// by gated nearest neighbour without one), a beacon range, a bearing to a point of known
    /// id, or a line associated by gated nearest neighbour with the map's lines.
    pub fn observe(&mut self, observation: &Observation) -> Result<ObservationOutcome> {
        match *observation {
            Observation::RangeBearing { range, bearing, cov, id } => self.observe_point(range, bearing, id, &cov),
            Observation::Range { range, variance, id } => self.observe_range(id, range, variance),
            Observation::Bearing { bearing, variance, id: Some(id) } => self.observe_bearing(id, bearing, variance),
            Observation::Line { line, cov } => self.observe_line_nearest(&line, &cov),
            _ => {
                self.stats.unassociated += 1;
                Ok(ObservationOutcome::Unassociated)
            }
        }
    }

    /// Observes the bearing (robot frame) of the point landmark `id` with variance `variance`.
    pub fn observe_bearing(&mut self, id: u64, bearing: f64, variance: f64) -> Result<ObservationOutcome> {
        let Some(l) = self.landmark(id, LandmarkKind::Point) else {
            return Ok(ObservationOutcome::Unknown);
        };
        let m = BearingOnly { landmark: Point2::new(l.mean().x, l.mean().y), variance };
        let jl = m.jacobian_wrt_landmark(&self.state.mean);
        let variance = variance + (jl * l.cov * jl.transpose())[0];
        self.apply(id, &Vector1::new(bearing), &BearingOnly { variance, ..m })
    }
}
