//! One EKF-SLAM step: predict, associate, update in one batch, add new landmarks, manage the map.
//!
//! Map management (the defaults serve every world; see [`SlamParams`]):
//! - a new landmark starts **tentative**; it is confirmed once paired `confirm_after` times,
//!   and removed if it is still tentative `tentative_steps` steps after it was added (clutter
//!   and one-off false detections);
//! - a landmark that is **predicted visible** (inside the sensor footprint) in a step that has
//!   observations of its kind, and is not paired, collects a miss; `max_misses` consecutive
//!   misses remove it (a wrong or transient landmark);
//! - an unpaired observation adds a landmark only when no landmark of its kind that is left
//!   unpaired in this step is individually compatible with it at the (wider)
//!   `new_landmark_probability` gate (a landmark paired with another observation is explained
//!   already, so two close landmarks seen together both enter the map), and no landmark is
//!   closer than `min_point_distance` (points) or `min_line_separation` (lines): an ambiguous
//!   observation is dropped rather than duplicating a landmark.
//!
//! With `known` association the observation ids are trusted: every new id becomes a confirmed
//! landmark and nothing is removed.

use super::association::{individual_compatibility, jcbb, nearest_neighbour, JcbbParams};
use super::state::{FeatureKind, SlamObservation, SlamState};
use super::update::{linearize_landmark, update_batch};
use nalgebra::Matrix3;
use sensorkit_core::angle::angle_diff;
use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::Pose2;
use sensorkit_core::uncertainty::chi2_quantile;

/// How observations are paired with landmarks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Association {
    /// By the observations' `id` (for debugging and data sets whose association is given).
    Known,
    /// Individual compatibility and nearest neighbour (ICNN).
    NearestNeighbour,
    /// Joint compatibility branch and bound (default).
    #[default]
    Jcbb,
}

/// Where the sensor sees landmarks, for the "predicted visible and not seen" rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorFootprint {
    /// Largest range (m) at which a point is expected to be seen (ρ for a line).
    pub max_range: f64,
    /// Half the field of view (rad) around the robot's x axis (bearing of a point, α of a line).
    pub half_fov: f64,
}

/// Options of EKF-SLAM.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlamParams {
    /// Association method (default JCBB).
    pub association: Association,
    /// Probability of the individual χ² gate (default 0.99: χ²₂ = 9.21).
    pub gate_probability: f64,
    /// JCBB's joint gate and node bound.
    pub jcbb: JcbbParams,
    /// An unpaired observation individually compatible with some landmark at this probability
    /// is ambiguous and dropped instead of becoming a new landmark (default 0.9999: χ²₂ = 18.4).
    pub new_landmark_probability: f64,
    /// Pairings (with the initialization) needed to confirm a landmark (default 3).
    pub confirm_after: u32,
    /// Steps a landmark may stay tentative before it is removed (default 20).
    pub tentative_steps: u64,
    /// Consecutive predicted-visible misses that remove a landmark (default 8).
    pub max_misses: u32,
    /// The footprint for the visibility rule (default `None`: no removal by misses).
    pub footprint: Option<SensorFootprint>,
    /// Smallest distance (m) between point landmarks (default 0.3 m).
    pub min_point_distance: f64,
    /// Smallest separation of line landmarks, `(Δρ m, Δα rad)` (default 0.2 m, 5°).
    pub min_line_separation: (f64, f64),
    /// First-estimates Jacobians (default `false`).
    pub fej: bool,
}

impl Default for SlamParams {
    fn default() -> Self {
        SlamParams {
            association: Association::Jcbb,
            gate_probability: 0.99,
            jcbb: JcbbParams::default(),
            new_landmark_probability: 0.9999,
            confirm_after: 3,
            tentative_steps: 20,
            max_misses: 8,
            footprint: None,
            min_point_distance: 0.3,
            min_line_separation: (0.2, 5f64.to_radians()),
            fej: false,
        }
    }
}

/// What one step did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StepReport {
    /// For each observation (in the caller's order), the map id it was paired with (including
    /// landmarks it created).
    pub pairing: Vec<Option<u64>>,
    /// For each observation, `true` when it created a landmark.
    pub created: Vec<bool>,
    /// Map ids removed in this step.
    pub removed: Vec<u64>,
    /// Joint NIS of the batch update and its degrees of freedom (0 when nothing was paired).
    pub nis: f64,
    /// Degrees of freedom of `nis`.
    pub dof: usize,
    /// Observations dropped as ambiguous or too close to a landmark.
    pub dropped: usize,
    /// Invalid observations left out (non-finite, range ≤ 0, R not positive definite).
    pub invalid: usize,
    /// JCBB nodes visited (0 for the other methods).
    pub jcbb_nodes: usize,
}

/// The motion of a step: a pose increment in the previous pose's frame and its covariance, as
/// dead reckoning produces it; or a known pose (mapping with known poses).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepMotion {
    /// No motion since the last step.
    None,
    /// `x ← x ⊕ delta` with covariance `cov` of `delta`.
    Increment {
        /// The increment.
        delta: Pose2,
        /// Its covariance.
        cov: Matrix3<f64>,
    },
    /// The robot is exactly at this pose.
    Known(Pose2),
}

/// One EKF-SLAM step (see the module doc).
pub fn slam_step(
    state: &mut SlamState,
    motion: &StepMotion,
    observations: &[SlamObservation],
    params: &SlamParams,
) -> Result<StepReport> {
    match motion {
        StepMotion::None => state.step += 1,
        StepMotion::Increment { delta, cov } => state.predict(delta, cov, params.fej)?,
        StepMotion::Known(pose) => state.set_known_pose(pose)?,
    }
    // An invalid observation (NaN, range ≤ 0, bad R) is left out and counted, so that one bad
    // detection does not stop the run; its slot in the report stays unpaired.
    let mut valid_index = Vec::with_capacity(observations.len());
    let mut obs = Vec::with_capacity(observations.len());
    for (i, o) in observations.iter().enumerate() {
        if let Ok(c) = o.checked() {
            valid_index.push(i);
            obs.push(c);
        }
    }
    let m = obs.len();
    let mut report = StepReport { pairing: vec![None; m], created: vec![false; m], ..Default::default() };
    report.invalid = observations.len() - m;
    // Association.
    let (pairing, ambiguous): (Vec<Option<usize>>, Vec<bool>) = match params.association {
        Association::Known => {
            let mut p = Vec::with_capacity(m);
            for o in &obs {
                let id = o.id.ok_or_else(|| Error::invalid("known association needs every observation's id"))?;
                let k = state.landmark_by_id(id);
                if let Some(k) = k {
                    if state.landmarks[k].kind != o.kind {
                        return Err(Error::invalid(format!(
                            "id {id} is a {} and a {}",
                            state.landmarks[k].kind.name(),
                            o.kind.name()
                        )));
                    }
                }
                p.push(k);
            }
            (p, vec![false; m])
        }
        Association::NearestNeighbour | Association::Jcbb => {
            let gate = chi2_quantile(params.gate_probability, 2.0)?;
            let new_gate = chi2_quantile(params.new_landmark_probability, 2.0)?;
            let wide = individual_compatibility(state, &obs, new_gate, params.fej);
            let gated: Vec<Vec<_>> =
                wide.iter().map(|c| c.iter().filter(|c| c.nis <= gate).copied().collect()).collect();
            let p = if params.association == Association::Jcbb {
                let r = jcbb(state, &gated, &params.jcbb)?;
                report.jcbb_nodes = r.nodes;
                r.pairing
            } else {
                nearest_neighbour(&gated)
            };
            // Ambiguous: compatible (wide gate) with a landmark that no other observation explains.
            let mut taken = vec![false; state.landmarks.len()];
            for k in p.iter().flatten() {
                taken[*k] = true;
            }
            let ambiguous: Vec<bool> = wide.iter().map(|c| c.iter().any(|c| !taken[c.landmark])).collect();
            (p, ambiguous)
        }
    };
    // Visibility before the update, from the predicted pose.
    let mut predicted_visible = vec![false; state.landmarks.len()];
    if let (Some(fp), false) = (params.footprint, params.association == Association::Known) {
        let kinds_seen = |k: FeatureKind| obs.iter().any(|o| o.kind == k);
        for (j, v) in predicted_visible.iter_mut().enumerate() {
            if !kinds_seen(state.landmarks[j].kind) {
                continue;
            }
            if let Some(l) = linearize_landmark(state, j, false) {
                *v = l.predicted[0] <= fp.max_range && l.predicted[1].abs() <= fp.half_fov;
            }
        }
    }
    let pairs: Vec<(usize, usize)> = pairing.iter().enumerate().filter_map(|(i, p)| p.map(|k| (i, k))).collect();
    let upd = update_batch(state, &obs, &pairs, params.fej)?;
    report.nis = upd.nis;
    report.dof = upd.dof;
    let mut paired = vec![false; state.landmarks.len()];
    for &(i, k) in &upd.applied {
        paired[k] = true;
        report.pairing[i] = Some(state.landmarks[k].id);
    }
    // Bookkeeping of hits and misses.
    for (k, lm) in state.landmarks.iter_mut().enumerate() {
        if paired[k] {
            lm.hits += 1;
            lm.misses = 0;
            if lm.hits >= params.confirm_after {
                lm.confirmed = true;
            }
        } else if predicted_visible[k] {
            lm.misses += 1;
        }
    }
    // New landmarks from the unpaired observations.
    let known = params.association == Association::Known;
    for (i, o) in obs.iter().enumerate() {
        if pairing[i].is_some() {
            continue;
        }
        if !known && (ambiguous[i] || too_close(state, o, params)) {
            report.dropped += 1;
            continue;
        }
        let k = state.add_landmark(o, known, known)?;
        report.pairing[i] = Some(state.landmarks[k].id);
        report.created[i] = true;
    }
    // Removal.
    if !known {
        let step = state.step;
        let remove: Vec<usize> = state
            .landmarks
            .iter()
            .enumerate()
            .filter(|(_, lm)| {
                lm.misses >= params.max_misses || (!lm.confirmed && step >= lm.created_step + params.tentative_steps)
            })
            .map(|(k, _)| k)
            .collect();
        report.removed = remove.iter().map(|&k| state.landmarks[k].id).collect();
        state.remove_landmarks(&remove);
    }
    // Back to the caller's observation indices.
    if report.invalid > 0 {
        let (mut pairing, mut created) = (vec![None; observations.len()], vec![false; observations.len()]);
        for (k, &i) in valid_index.iter().enumerate() {
            pairing[i] = report.pairing[k];
            created[i] = report.created[k];
        }
        report.pairing = pairing;
        report.created = created;
    }
    Ok(report)
}

/// True when a new landmark from `o` would sit closer to an existing one than allowed.
fn too_close(state: &SlamState, o: &SlamObservation, params: &SlamParams) -> bool {
    let l = state.inverse_observation(o).landmark;
    (0..state.landmarks.len()).any(|k| {
        if state.landmarks[k].kind != o.kind {
            return false;
        }
        let m = state.landmark_mean(k);
        match o.kind {
            FeatureKind::Point => (m - l).norm() < params.min_point_distance,
            FeatureKind::Line => {
                (m[0] - l[0]).abs() < params.min_line_separation.0
                    && angle_diff(m[1], l[1]).abs() < params.min_line_separation.1
            }
        }
    })
}
