//! Data association: individual compatibility with a χ² gate, nearest neighbour (ICNN), and
//! Joint Compatibility Branch and Bound (JCBB, Neira and Tardós 2001).
//!
//! Individual compatibility of observation i with landmark j (angle residuals wrapped):
//!
//! ```text
//! ν_ij = z_i ⊖ h_j(x̂),   S_ij = H_r P_rr H_rᵀ + H_r P_rj H_lᵀ + H_l P_jr H_rᵀ + H_l P_jj H_lᵀ + R_i
//! D²_ij = ν_ijᵀ S_ij⁻¹ ν_ij ≤ χ²_2(p)
//! ```
//!
//! ICNN pairs each observation with its individually compatible landmark of smallest D²,
//! independently of the others. JCBB searches the hypotheses H = {(i, j_i)} (j_i a landmark or
//! none) for the largest set of pairings that is *jointly* compatible,
//!
//! ```text
//! D²_H = ν_Hᵀ C_H⁻¹ ν_H ≤ χ²_{2|H|}(p),   C_H = H_H P H_Hᵀ + R_H
//! ```
//!
//! which accounts for the correlation that the robot's uncertainty puts into all the
//! innovations (one shifted pose explains a consistent set of residuals, not a mixed one).
//! Depth-first with the bound "pairings so far + observations left ≤ best: prune". `C_H` is
//! factored incrementally: adding a pairing with cross block `C₂₁` and own block `S` gives
//!
//! ```text
//! L_new = [[L, 0], [M, L₂₂]],  M = C₂₁ L⁻ᵀ,  L₂₂ = chol(S − M Mᵀ),
//! D²_new = D² + |L₂₂⁻¹ (ν₂ − M y)|²,  y = L⁻¹ ν_H
//! ```
//!
//! so that each node of the search costs O(|H|²). No jointly compatible pairing gives the
//! empty hypothesis (all observations unpaired), never a forced match.
//!
//! **Ambiguity rejection.** Of two hypotheses with the same number of pairings JCBB keeps the
//! one of smaller D²_H, but a slightly smaller D² is no evidence: an observation whose gate
//! holds two landmarks closer together than the robot's uncertainty separates (twins, a
//! landmark and its ghost) would be paired by a coin toss. So, with `reject_ambiguous`, each
//! pairing (i, j) of the best hypothesis H is tested against every other landmark j′ of
//! observation i's gate that H leaves free: if H′ = H with (i, j′) in place of (i, j) is still
//! jointly compatible and nearly as likely,
//!
//! ```text
//! (D²_H′ + ln det C_H′) − (D²_H + ln det C_H) < ambiguity_margin     (= 2 ln of the likelihood ratio)
//! ```
//!
//! the joint hypothesis does not disambiguate i, and i is left unpaired (the map manager does
//! not create a landmark from it either, since it lies in a landmark's gate). Pairings that the
//! other observations pin down (a j′ that makes H′ incompatible or much less likely) are kept.
//!
//! **A lone loop closure is not accepted.** When the gate holds one landmark only, its pairing
//! may still be a coin toss: a landmark never mapped (or removed while tentative) that lies
//! near a mapped one falls into the mapped one's gate whenever the robot's uncertainty relative
//! to it is wide, as at a loop closure. The evidence for a pairing is how much the hypothesis
//! narrows it: given the other pairings of H, pairing t's innovation has the conditional
//! covariance `S_{t|H∖t} = ((C_H⁻¹)_tt)⁻¹` (the robot pinned by the others), and its spread
//! relative to the sensor's noise,
//!
//! ```text
//! spread_t = √(det S_{t|H∖t} / det R_t)      (the area of the gate in units of the sensor's)
//! ```
//!
//! is the number of sensor-resolution cells in which an unmapped landmark would be mistaken for
//! landmark j. The rule is for point landmarks: a line fitted to hundreds of laser returns has an
//! R so small that every line pairing, even one tracked from the step before, spans thousands of
//! its cells (on the Intel lab the rule applied to lines lost the map). A point pairing with
//! `spread_t > max_spread` is removed (the widest first, until all
//! pass) and its observation left unpaired, not mapped. Tracking a landmark seen a step ago
//! (strongly correlated with the robot) gives spreads of a few; the first old landmark seen at
//! a loop closure gives hundreds, until a second one seen in the same step pins the pose and
//! both pass.

use super::state::{FeatureKind, SlamObservation, SlamState};
use super::update::{innovation, linearize_landmark, Linearization};
use nalgebra::{Matrix2, Matrix2x3, Vector2};
use sensorkit_core::error::Result;
use sensorkit_core::uncertainty::chi2_quantile;

/// One individually compatible pairing of an observation with a landmark.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// The landmark (index into [`SlamState::landmarks`]).
    pub landmark: usize,
    /// The squared Mahalanobis distance D².
    pub nis: f64,
    /// The innovation ν (angle wrapped).
    pub innovation: Vector2<f64>,
    /// S of the pairing.
    pub innovation_cov: Matrix2<f64>,
    /// The observation's noise R (the part of S that the map cannot shrink).
    pub noise: Matrix2<f64>,
    /// The model's Jacobians at the current estimate.
    pub linearization: Linearization,
}

/// Per-landmark data that every observation's compatibility test reuses: the linearization
/// depends on the observation only through the landmark kind, so it is computed once.
struct Predicted {
    lin: Linearization,
    /// `H_r P_rr H_rᵀ + H_r P_rj H_lᵀ + H_l P_jr H_rᵀ + H_l P_jj H_lᵀ` (S without R).
    hph: Matrix2<f64>,
}

fn robot_landmark_block(state: &SlamState, j: usize) -> Matrix2x3<f64> {
    let i = state.landmarks[j].index;
    let (r0, r1) = (state.cov.lower_row(i), state.cov.lower_row(i + 1));
    Matrix2x3::new(r0[0], r0[1], r0[2], r1[0], r1[1], r1[2])
}

fn predicted(state: &SlamState, j: usize, prr: &nalgebra::Matrix3<f64>, fej: bool) -> Option<Predicted> {
    let lin = linearize_landmark(state, j, fej)?;
    let plr = robot_landmark_block(state, j);
    let pll = state.landmark_cov(j);
    let cross = lin.wrt_landmark * plr * lin.wrt_robot.transpose();
    let hph = lin.wrt_robot * prr * lin.wrt_robot.transpose()
        + cross
        + cross.transpose()
        + lin.wrt_landmark * pll * lin.wrt_landmark.transpose();
    Some(Predicted { lin, hph })
}

/// For every observation, its individually compatible landmarks of the same kind with
/// `D² ≤ gate`, best first. `landmarks` restricts the candidates (e.g. to confirmed ones);
/// `None` means all. Observations must be checked.
pub fn individual_compatibility(
    state: &SlamState,
    observations: &[SlamObservation],
    gate: f64,
    fej: bool,
) -> Vec<Vec<Candidate>> {
    let prr = state.robot_cov();
    let preds: Vec<Option<Predicted>> = (0..state.landmarks.len()).map(|j| predicted(state, j, &prr, fej)).collect();
    observations
        .iter()
        .map(|obs| {
            let mut out: Vec<Candidate> = Vec::new();
            for (j, p) in preds.iter().enumerate() {
                let Some(p) = p else { continue };
                if state.landmarks[j].kind != obs.kind {
                    continue;
                }
                let nu = innovation(&obs.z, &p.lin.predicted);
                let s = p.hph + obs.cov;
                let Some(nis) = nis2(&nu, &s) else { continue };
                if nis <= gate {
                    out.push(Candidate {
                        landmark: j,
                        nis,
                        innovation: nu,
                        innovation_cov: s,
                        noise: obs.cov,
                        linearization: p.lin,
                    });
                }
            }
            out.sort_by(|a, b| a.nis.total_cmp(&b.nis));
            out
        })
        .collect()
}

/// `νᵀ S⁻¹ ν` of a 2×2 S, or `None` unless S is positive definite.
#[inline]
fn nis2(nu: &Vector2<f64>, s: &Matrix2<f64>) -> Option<f64> {
    let det = s[(0, 0)] * s[(1, 1)] - s[(0, 1)] * s[(1, 0)];
    if !(s[(0, 0)] > 0.0 && det > 0.0) {
        return None;
    }
    let v = (s[(1, 1)] * nu[0] * nu[0] - (s[(0, 1)] + s[(1, 0)]) * nu[0] * nu[1] + s[(0, 0)] * nu[1] * nu[1]) / det;
    v.is_finite().then_some(v)
}

/// ICNN: each observation with its nearest individually compatible landmark, or `None`.
pub fn nearest_neighbour(candidates: &[Vec<Candidate>]) -> Vec<Option<usize>> {
    candidates.iter().map(|c| c.first().map(|c| c.landmark)).collect()
}

/// Options of [`jcbb`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JcbbParams {
    /// Probability of the joint χ² gate (default 0.99).
    pub joint_probability: f64,
    /// A bound on the search's nodes; past it the best hypothesis so far is returned (default
    /// 200 000, far above the few hundred nodes of a typical step).
    pub max_nodes: usize,
    /// Leave unpaired an observation whose pairing the joint hypothesis does not disambiguate
    /// (see the module doc; default `true`).
    pub reject_ambiguous: bool,
    /// How much more likely the best hypothesis must be than an alternative for its pairing to
    /// stand, as `2 ln(ratio)` of the Gaussian likelihoods (default 2: a ratio of e).
    pub ambiguity_margin: f64,
    /// The largest spread `√(det S_{t|H∖t} / det R_t)` of a pairing's innovation given the
    /// other pairings of the hypothesis, relative to the sensor's own noise (see the module
    /// doc; default 50). `f64::INFINITY` keeps every pairing.
    pub max_spread: f64,
}

impl Default for JcbbParams {
    fn default() -> Self {
        JcbbParams {
            joint_probability: 0.99,
            max_nodes: 200_000,
            reject_ambiguous: true,
            ambiguity_margin: 2.0,
            max_spread: 50.0,
        }
    }
}

/// The JCBB hypothesis.
#[derive(Debug, Clone, PartialEq)]
pub struct JcbbResult {
    /// For each observation, its landmark or `None`.
    pub pairing: Vec<Option<usize>>,
    /// D² of the hypothesis returned, after the rejections (0 for the empty one).
    pub joint_nis: f64,
    /// Nodes visited.
    pub nodes: usize,
    /// `true` when the node bound stopped the search.
    pub truncated: bool,
    /// Observations left unpaired as ambiguous (their pairing in the best hypothesis had a
    /// jointly compatible alternative).
    pub ambiguous: Vec<bool>,
}

struct Search<'a> {
    state: &'a SlamState,
    candidates: &'a [Vec<Candidate>],
    /// χ²_{2k}(p) for k = 0 … m.
    gates: Vec<f64>,
    max_nodes: usize,
    nodes: usize,
    /// The current hypothesis: (observation, candidate) pairs.
    chosen: Vec<(usize, usize)>,
    used: Vec<bool>,
    /// The packed lower-triangular factor of C_H (row-major), its dimension, and y = L⁻¹ ν_H.
    l: Vec<f64>,
    y: Vec<f64>,
    best: Vec<(usize, usize)>,
    best_nis: f64,
}

impl Search<'_> {
    fn candidate(&self, obs: usize, c: usize) -> &Candidate {
        &self.candidates[obs][c]
    }

    /// The cross block C(a, b) = H_a P H_bᵀ between two pairings of different observations.
    fn cross(&self, a: &Candidate, b: &Candidate) -> Matrix2<f64> {
        let st = self.state;
        let prr = st.robot_cov();
        let pa = robot_landmark_block(st, a.landmark); // P_{l_a, r}
        let pb = robot_landmark_block(st, b.landmark);
        let (ia, ib) = (st.landmarks[a.landmark].index, st.landmarks[b.landmark].index);
        let pab = Matrix2::new(
            st.cov.get(ia, ib),
            st.cov.get(ia, ib + 1),
            st.cov.get(ia + 1, ib),
            st.cov.get(ia + 1, ib + 1),
        );
        let (ha, la) = (&a.linearization.wrt_robot, &a.linearization.wrt_landmark);
        let (hb, lb) = (&b.linearization.wrt_robot, &b.linearization.wrt_landmark);
        ha * prr * hb.transpose()
            + ha * pb.transpose() * lb.transpose()
            + la * pa * hb.transpose()
            + la * pab * lb.transpose()
    }

    /// Tries to extend the factor with candidate `c` of observation `obs`; on success pushes
    /// the two rows and returns the new D² (with `gated`, only when it passes the joint gate).
    fn extend(&mut self, obs: usize, c: usize, nis: f64, gated: bool) -> Option<f64> {
        let cand = *self.candidate(obs, c);
        let k = 2 * self.chosen.len();
        // C₂₁ (2 × k): cross blocks with the chosen pairings.
        let mut c21 = vec![0.0; 2 * k];
        for (t, &(o, cc)) in self.chosen.iter().enumerate() {
            let blk = self.cross(&cand, self.candidate(o, cc));
            c21[2 * t] = blk[(0, 0)];
            c21[2 * t + 1] = blk[(0, 1)];
            c21[k + 2 * t] = blk[(1, 0)];
            c21[k + 2 * t + 1] = blk[(1, 1)];
        }
        // M = C₂₁ L⁻ᵀ: each row m solves L mᵀ = c (forward substitution).
        let mut mrows = c21;
        for r in 0..2 {
            let row = &mut mrows[r * k..(r + 1) * k];
            for a in 0..k {
                let la = &self.l[a * (a + 1) / 2..a * (a + 1) / 2 + a + 1];
                let mut v = row[a];
                for (b, &lab) in la.iter().enumerate().take(a) {
                    v -= lab * row[b];
                }
                row[a] = v / la[a];
            }
        }
        let dot = |u: &[f64], v: &[f64]| u.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
        let (m0, m1) = (&mrows[..k], &mrows[k..]);
        let s = cand.innovation_cov;
        let a00 = s[(0, 0)] - dot(m0, m0);
        let a10 = s[(1, 0)] - dot(m1, m0);
        let a11 = s[(1, 1)] - dot(m1, m1);
        if !(a00 > 0.0) {
            return None;
        }
        let l00 = a00.sqrt();
        let l10 = a10 / l00;
        let d = a11 - l10 * l10;
        if !(d > 0.0) {
            return None;
        }
        let l11 = d.sqrt();
        let r0 = cand.innovation[0] - dot(m0, &self.y);
        let r1 = cand.innovation[1] - dot(m1, &self.y);
        let y0 = r0 / l00;
        let y1 = (r1 - l10 * y0) / l11;
        let new_nis = nis + y0 * y0 + y1 * y1;
        if !new_nis.is_finite() || (gated && !(new_nis <= self.gates[self.chosen.len() + 1])) {
            return None;
        }
        self.l.extend_from_slice(m0);
        self.l.push(l00);
        self.l.extend_from_slice(m1);
        self.l.push(l10);
        self.l.push(l11);
        self.y.push(y0);
        self.y.push(y1);
        Some(new_nis)
    }

    fn pop(&mut self) {
        let k = 2 * self.chosen.len();
        self.l.truncate(k * (k + 1) / 2);
        self.y.truncate(k);
    }

    fn recurse(&mut self, obs: usize, nis: f64) {
        self.nodes += 1;
        let m = self.candidates.len();
        if obs == m {
            let better =
                self.chosen.len() > self.best.len() || (self.chosen.len() == self.best.len() && nis < self.best_nis);
            if better {
                self.best = self.chosen.clone();
                self.best_nis = nis;
            }
            return;
        }
        if self.nodes > self.max_nodes {
            return;
        }
        for c in 0..self.candidates[obs].len() {
            let lm = self.candidates[obs][c].landmark;
            if self.used[lm] {
                continue;
            }
            // Bound: even pairing every remaining observation cannot beat the best.
            if self.chosen.len() + (m - obs) < self.best.len() {
                break;
            }
            if let Some(new_nis) = self.extend(obs, c, nis, true) {
                self.chosen.push((obs, c));
                self.used[lm] = true;
                self.recurse(obs + 1, new_nis);
                self.used[lm] = false;
                self.chosen.pop();
                self.pop();
            }
        }
        // The branch that leaves this observation unpaired: only if it can still do better.
        if self.chosen.len() + (m - obs - 1) > self.best.len() {
            self.recurse(obs + 1, nis);
        }
    }

    /// D²_H and `ln det C_H` of a whole hypothesis (pairs of observation and candidate), `None`
    /// when C_H is not positive definite. Leaves the search's factor empty.
    fn joint_nis(&mut self, hypothesis: &[(usize, usize)]) -> Option<(f64, f64)> {
        self.chosen.clear();
        self.l.clear();
        self.y.clear();
        let mut nis = 0.0;
        let mut ok = true;
        for &(o, c) in hypothesis {
            match self.extend(o, c, nis, false) {
                Some(v) => {
                    nis = v;
                    self.chosen.push((o, c));
                }
                None => {
                    ok = false;
                    break;
                }
            }
        }
        let log_det: f64 = (0..2 * self.chosen.len()).map(|a| 2.0 * self.l[a * (a + 1) / 2 + a].ln()).sum();
        self.chosen.clear();
        self.l.clear();
        self.y.clear();
        ok.then_some((nis, log_det))
    }

    /// The pairings of `hypothesis` whose innovation, given all the others, is spread wider
    /// than `max_spread` times the sensor's noise, removed one at a time (widest first, since
    /// removing one widens the others' conditionals). Returns the observations removed.
    fn spread_out(&self, hypothesis: &mut Vec<(usize, usize)>, max_spread: f64) -> Vec<usize> {
        let mut removed = Vec::new();
        while !hypothesis.is_empty() {
            let k = hypothesis.len();
            let mut c = nalgebra::DMatrix::<f64>::zeros(2 * k, 2 * k);
            for (a, &(oa, ca)) in hypothesis.iter().enumerate() {
                let pa = self.candidate(oa, ca);
                c.fixed_view_mut::<2, 2>(2 * a, 2 * a).copy_from(&pa.innovation_cov);
                for (b, &(ob, cb)) in hypothesis.iter().enumerate().take(a) {
                    let blk = self.cross(pa, self.candidate(ob, cb));
                    c.fixed_view_mut::<2, 2>(2 * a, 2 * b).copy_from(&blk);
                    c.fixed_view_mut::<2, 2>(2 * b, 2 * a).copy_from(&blk.transpose());
                }
            }
            // Block t of C⁻¹ is the inverse of S_{t|rest}: det S_{t|rest} = 1 / det (C⁻¹)_tt.
            let Some(inv) = c.cholesky().map(|ch| ch.inverse()) else { break };
            let mut worst: Option<(usize, f64)> = None;
            for (t, &(o, cc)) in hypothesis.iter().enumerate() {
                let blk = inv.fixed_view::<2, 2>(2 * t, 2 * t);
                let det_inv = blk[(0, 0)] * blk[(1, 1)] - blk[(0, 1)] * blk[(1, 0)];
                let cand = self.candidate(o, cc);
                if self.state.landmarks[cand.landmark].kind != FeatureKind::Point {
                    continue;
                }
                let r = cand.noise;
                let det_r = r[(0, 0)] * r[(1, 1)] - r[(0, 1)] * r[(1, 0)];
                let spread = (1.0 / (det_inv * det_r)).sqrt();
                if !(spread <= max_spread) && worst.is_none_or(|(_, w)| spread > w) {
                    worst = Some((t, spread));
                }
            }
            let Some((t, _)) = worst else { break };
            removed.push(hypothesis.remove(t).0);
        }
        removed
    }

    /// The observations of the best hypothesis whose pairing has a jointly compatible
    /// alternative among the landmarks that the hypothesis leaves free (see the module doc).
    fn ambiguous(&mut self, margin: f64) -> Vec<usize> {
        let best = self.best.clone();
        let gate = self.gates[best.len()];
        let Some((d0, ld0)) = self.joint_nis(&best) else { return Vec::new() };
        let score0 = d0 + ld0;
        let mut used = vec![false; self.state.landmarks.len()];
        for &(o, c) in &best {
            used[self.candidates[o][c].landmark] = true;
        }
        let mut out = Vec::new();
        for (t, &(o, c)) in best.iter().enumerate() {
            let alternatives =
                (0..self.candidates[o].len()).filter(|&a| a != c && !used[self.candidates[o][a].landmark]);
            for a in alternatives.collect::<Vec<_>>() {
                let mut h = best.clone();
                h[t] = (o, a);
                if self.joint_nis(&h).is_some_and(|(d, ld)| d <= gate && d + ld - score0 < margin) {
                    out.push(o);
                    break;
                }
            }
        }
        out
    }
}

/// JCBB over individually compatible candidates (from [`individual_compatibility`]).
pub fn jcbb(state: &SlamState, candidates: &[Vec<Candidate>], params: &JcbbParams) -> Result<JcbbResult> {
    let m = candidates.len();
    let mut gates = vec![0.0; m + 1];
    for (k, g) in gates.iter_mut().enumerate().skip(1) {
        *g = chi2_quantile(params.joint_probability, (2 * k) as f64)?;
    }
    let mut s = Search {
        state,
        candidates,
        gates,
        max_nodes: params.max_nodes,
        nodes: 0,
        chosen: Vec::with_capacity(m),
        used: vec![false; state.landmarks.len()],
        l: Vec::new(),
        y: Vec::new(),
        best: Vec::new(),
        best_nis: 0.0,
    };
    s.recurse(0, 0.0);
    let mut pairing = vec![None; m];
    for &(o, c) in &s.best {
        pairing[o] = Some(candidates[o][c].landmark);
    }
    let (nodes, truncated) = (s.nodes, s.nodes > s.max_nodes);
    let mut ambiguous = vec![false; m];
    let mut joint_nis = s.best_nis;
    let mut rejected = if params.reject_ambiguous { s.ambiguous(params.ambiguity_margin) } else { Vec::new() };
    if params.max_spread.is_finite() {
        let mut kept: Vec<(usize, usize)> = s.best.iter().copied().filter(|(o, _)| !rejected.contains(o)).collect();
        rejected.extend(s.spread_out(&mut kept, params.max_spread));
    }
    {
        if !rejected.is_empty() {
            for &o in &rejected {
                pairing[o] = None;
                ambiguous[o] = true;
            }
            let kept: Vec<(usize, usize)> = s.best.iter().copied().filter(|(o, _)| !ambiguous[*o]).collect();
            joint_nis = s.joint_nis(&kept).map_or(f64::NAN, |(d, _)| d);
        }
    }
    Ok(JcbbResult { pairing, joint_nis, nodes, truncated, ambiguous })
}
