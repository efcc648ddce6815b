//! The association of a simulated run's scan features, scored against the world: each line and
//! corner of every SLAM step gets its true wall line or corner through the step's true pose
//! ([`FeatureIdentifier`]), each map landmark the majority identity of the features it was
//! built from, and the pairings are counted by [`score_by_majority`] (lines and corners apart).
//!
//! Corners are scored only when the run's points are all scan corners; the points of
//! `landmarks` records are scored by their own ids as the run goes (`points`).

use crate::sim::{FeatureIdentifier, World, CORNER_FLOOR, IDENTITY_GATE, LINE_FLOOR};
use crate::slam::{score_by_majority, AssociationStats, FeatureKind, SlamLogRun};
use crate::trajectory::Trajectory;
use crate::Result;
use serde_json::{json, Value};

/// Truth poses are matched to SLAM steps within this time (s), as the ATE is.
const MATCH_DT: f64 = 1e-6;

/// The association of lines and corners, with how many features had a true identity.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FeatureAssociation {
    /// Line pairings against the walls.
    pub lines: AssociationStats,
    /// Corner pairings against the world's corners (all zero when not scored).
    pub corners: AssociationStats,
    /// Scored (lines, corners), i.e. observed at a step with a truth pose.
    pub observations: (usize, usize),
    /// Of those, the ones with a true identity (the rest are clutter).
    pub identified: (usize, usize),
    /// Point observations of `landmarks` records against their true ids, when they have them.
    pub points: Option<AssociationStats>,
}

/// What the main job scores: the scan features against `world` through `truth` when there are
/// both, and the points' true ids when the run has them; `None` when there is nothing to score.
///
/// # Errors
/// The errors of [`feature_association`].
pub fn association_part(
    run: &SlamLogRun,
    world: Option<&World>,
    truth: Option<&Trajectory>,
) -> Result<Option<FeatureAssociation>> {
    let mut part = match (world, truth) {
        (Some(w), Some(t)) => feature_association(run, w, t)?,
        _ if run.association.is_some() => FeatureAssociation::default(),
        _ => return Ok(None),
    };
    part.points = run.association;
    Ok(Some(part))
}

/// The association of `run`'s scan features against `world`, through the truth poses `truth`.
///
/// # Errors
/// The errors of [`FeatureIdentifier::new`].
pub fn feature_association(run: &SlamLogRun, world: &World, truth: &Trajectory) -> Result<FeatureAssociation> {
    let id = FeatureIdentifier::new(world)?;
    let corners_scored = run.counts.point_observations == 0;
    let mut out = FeatureAssociation::default();
    let (mut lines, mut corners) = (Vec::new(), Vec::new());
    for (input, t) in run.inputs.iter().zip(&run.step_times) {
        let pose = truth.nearest_index(*t, MATCH_DT).map(|i| truth.points[i].pose);
        let (mut l, mut c) = (vec![None; input.observations.len()], vec![None; input.observations.len()]);
        for (i, o) in input.observations.iter().enumerate() {
            let Some(pose) = pose else { break };
            match o.kind {
                FeatureKind::Line => {
                    let got = id.line_identity(&pose, o.z[0], o.z[1], &o.cov);
                    out.observations.0 += 1;
                    out.identified.0 += usize::from(got.is_some());
                    l[i] = Some(got);
                }
                FeatureKind::Point if corners_scored => {
                    let got = id.corner_identity(&pose, o.z[0], o.z[1], &o.cov);
                    out.observations.1 += 1;
                    out.identified.1 += usize::from(got.is_some());
                    c[i] = Some(got);
                }
                FeatureKind::Point => {}
            }
        }
        lines.push(l);
        corners.push(c);
    }
    out.lines = score_by_majority(&run.run.reports, &lines);
    out.corners = score_by_majority(&run.run.reports, &corners);
    Ok(out)
}

fn stats_json(s: &AssociationStats) -> Value {
    json!({
        "precision": s.precision(), "recall": s.recall(),
        "correct": s.correct, "wrong": s.wrong, "missed": s.missed, "duplicates": s.duplicates,
        "true_features_mapped": s.true_landmarks_mapped,
    })
}

impl FeatureAssociation {
    /// Lines, corners and points together.
    pub fn total(&self) -> AssociationStats {
        let mut t = AssociationStats::default();
        for s in [Some(&self.lines), Some(&self.corners), self.points.as_ref()].into_iter().flatten() {
            t.correct += s.correct;
            t.wrong += s.wrong;
            t.missed += s.missed;
            t.duplicates += s.duplicates;
            t.true_landmarks_mapped += s.true_landmarks_mapped;
        }
        t
    }

    /// The `association` object of `summary.json`: precision and recall of all pairings, then
    /// per kind with the counts, and the identity gates of the scan features.
    pub fn summary(&self) -> Value {
        let t = self.total();
        let mut v = json!({"precision": t.precision(), "recall": t.recall()});
        if self.observations.0 + self.observations.1 > 0 {
            for (k, s, n, idf) in [
                ("lines", &self.lines, self.observations.0, self.identified.0),
                ("corners", &self.corners, self.observations.1, self.identified.1),
            ] {
                v[k] = stats_json(s);
                v[k]["observations"] = json!(n);
                v[k]["identified"] = json!(idf);
            }
            v["scan_features_scored_against"] =
                json!("the simulated world's wall lines and corners, through the true pose of each scan");
            v["identity_gate"] = json!({
                "chi2_999": IDENTITY_GATE,
                "line_floor_sigma": {"rho_m": LINE_FLOOR.0, "alpha_deg": LINE_FLOOR.1.to_degrees()},
                "corner_floor_sigma": {"range_m": CORNER_FLOOR.0, "bearing_deg": CORNER_FLOOR.1.to_degrees()},
            });
        }
        if let Some(p) = &self.points {
            v["points"] = stats_json(p);
        }
        v
    }

    /// A warning when fewer than half of the scan lines match a wall: the world is likely not
    /// the one the log was simulated in.
    pub fn warning(&self) -> Option<String> {
        let (n, i) = (self.observations.0, self.identified.0);
        (n > 0 && 2 * i < n).then(|| {
            format!("only {i} of {n} scan lines match a wall of the world: is it the world the log was simulated in?")
        })
    }

    /// Rows of the report's table.
    pub fn rows(&self) -> Vec<(String, String)> {
        let pct = |x: Option<f64>| x.map_or("—".to_string(), |v| format!("{:.1} %", 100.0 * v));
        let row = |what: &str, s: &AssociationStats, counts: Option<(usize, usize)>| {
            let true_features = counts.map_or(String::new(), |(n, i)| format!("; {i} of {n} {what} are true features"));
            let (p, r) = (pct(s.precision()), pct(s.recall()));
            let text = format!("{p} / {r} ({} of {} pairings right{true_features})", s.correct, s.correct + s.wrong);
            (format!("association of {what}: precision / recall"), text)
        };
        let mut rows = Vec::new();
        if self.observations.0 > 0 {
            rows.push(row("lines", &self.lines, Some((self.observations.0, self.identified.0))));
        }
        if self.observations.1 > 0 {
            rows.push(row("corners", &self.corners, Some((self.observations.1, self.identified.1))));
        }
        if let Some(p) = &self.points {
            rows.push(row("points (by their true ids)", p, None));
        }
        rows
    }
}
