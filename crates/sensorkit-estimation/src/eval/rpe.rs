//! Relative pose error over a fixed number of frames or a travelled distance.

use super::matching::match_by_time;
use super::stats::ErrorStats;
use sensorkit_core::angle::wrap_angle;
use sensorkit_core::error::{Error, Result};
use sensorkit_core::trajectory::Trajectory;

/// The unit of the RPE's delta.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DeltaUnit {
    /// Pairs `delta` matched poses apart (default).
    #[default]
    Frames,
    /// Pairs `delta` metres of travelled path apart (along the estimate).
    Metres,
}

/// Options of [`rpe`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RpeParams {
    /// Largest time difference of a match (s) (default 0.01).
    pub max_dt: f64,
    /// Size of the delta (default 1).
    pub delta: f64,
    /// Unit of the delta (default frames).
    pub unit: DeltaUnit,
}

impl Default for RpeParams {
    fn default() -> Self {
        RpeParams { max_dt: 0.01, delta: 1.0, unit: DeltaUnit::Frames }
    }
}

/// The relative pose error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RpeResult {
    /// Statistics of the translation part of the relative errors (m).
    pub translation: ErrorStats,
    /// Statistics of the absolute rotation part of the relative errors (rad).
    pub rotation: ErrorStats,
    /// Number of matched pose pairs.
    pub matched: usize,
    /// Number of relative pairs evaluated.
    pub pairs: usize,
}

/// The RPE: for consecutive pairs `(i, j)` of matched poses, `delta` frames apart or `delta`
/// metres of path apart (measured along the estimate, as `evo` does by default),
///
/// ```text
/// Eᵢ = (Q_i ⊖ Q_j)⁻¹ ⊕ (P_i ⊖ P_j),   i.e. between(between(Q_i, Q_j), between(P_i, P_j))
/// ```
///
/// with Q the reference and P the estimate; the translation error is `‖Eᵢ.t‖` and the
/// rotation error `|Eᵢ.θ|`. In metres, pair `(i, j)` starts at the last pair's end and `j` is
/// the first pose whose path length since `i` reaches `delta`.
pub fn rpe(reference: &Trajectory, estimate: &Trajectory, params: &RpeParams) -> Result<RpeResult> {
    if !(params.max_dt >= 0.0 && params.max_dt.is_finite()) {
        return Err(Error::invalid(format!("max_dt {} must be finite and ≥ 0", params.max_dt)));
    }
    if !(params.delta > 0.0 && params.delta.is_finite()) {
        return Err(Error::invalid(format!("delta {} must be finite and > 0", params.delta)));
    }
    if params.unit == DeltaUnit::Frames && params.delta.fract() != 0.0 {
        return Err(Error::invalid(format!("delta {} must be a whole number of frames", params.delta)));
    }
    let matches = match_by_time(reference, estimate, params.max_dt);
    let q: Vec<_> = matches.iter().map(|&(i, _)| reference.points[i].pose).collect();
    let p: Vec<_> = matches.iter().map(|&(_, j)| estimate.points[j].pose).collect();
    let ids: Vec<usize> = match params.unit {
        DeltaUnit::Frames => (0..p.len()).step_by(params.delta as usize).collect(),
        DeltaUnit::Metres => {
            let mut ids = if p.is_empty() { vec![] } else { vec![0] };
            let mut path = 0.0;
            for k in 1..p.len() {
                path += (p[k].x - p[k - 1].x).hypot(p[k].y - p[k - 1].y);
                if path >= params.delta {
                    ids.push(k);
                    path = 0.0;
                }
            }
            ids
        }
    };
    let (mut terr, mut rerr) = (Vec::new(), Vec::new());
    for w in ids.windows(2) {
        let (i, j) = (w[0], w[1]);
        let e = q[i].between(&q[j]).between(&p[i].between(&p[j]));
        terr.push(e.x.hypot(e.y));
        rerr.push(wrap_angle(e.theta).abs());
    }
    let none = || Error::invalid("RPE needs at least two matched poses delta apart");
    Ok(RpeResult {
        translation: ErrorStats::of(&terr).ok_or_else(none)?,
        rotation: ErrorStats::of(&rerr).ok_or_else(none)?,
        matched: matches.len(),
        pairs: terr.len(),
    })
}
