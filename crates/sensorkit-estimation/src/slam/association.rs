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

use super::state::{SlamObservation, SlamState};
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
                    out.push(Candidate { landmark: j, nis, innovation: nu, innovation_cov: s, linearization: p.lin });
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
}

impl Default for JcbbParams {
    fn default() -> Self {
        JcbbParams { joint_probability: 0.99, max_nodes: 200_000 }
    }
}

/// The JCBB hypothesis.
#[derive(Debug, Clone, PartialEq)]
pub struct JcbbResult {
    /// For each observation, its landmark or `None`.
    pub pairing: Vec<Option<usize>>,
    /// D² of the hypothesis (0 for the empty one).
    pub joint_nis: f64,
    /// Nodes visited.
    pub nodes: usize,
    /// `true` when the node bound stopped the search.
    pub truncated: bool,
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
    /// the two rows and returns the new D².
    fn extend(&mut self, obs: usize, c: usize, nis: f64) -> Option<f64> {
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
        if !(new_nis <= self.gates[self.chosen.len() + 1]) {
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
            if let Some(new_nis) = self.extend(obs, c, nis) {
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
    Ok(JcbbResult { pairing, joint_nis: s.best_nis, nodes: s.nodes, truncated: s.nodes > s.max_nodes })
}
