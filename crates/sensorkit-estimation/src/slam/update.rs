//! The batch update of EKF-SLAM: many observations, each of the robot and one landmark, in one
//! pass over P.
//!
//! Each observation's Jacobian has five non-zero columns (the robot's three and its landmark's
//! two), `H_k = [H_r 0 … H_l … 0]`, from the models of [`crate::localization::measurements`]
//! (range-bearing: [`RangeBearing`]; lines: [`WallLine`]). Stacking m observations:
//!
//! ```text
//! B = P Hᵀ            (n × 2m; 5 columns of P per observation)
//! S = H B + R         (2m × 2m, checked by Cholesky: S = L Lᵀ)
//! W = B L⁻ᵀ,  y = L⁻¹ ν
//! x ← x + W y         (= x + K ν with K = B S⁻¹)
//! P ← P − W Wᵀ        (= P − K S Kᵀ; one pass over the packed lower triangle)
//! ```
//!
//! The last line is the optimal-gain covariance. The Joseph form `(I − KH) P (I − KH)ᵀ + K R Kᵀ`
//! of [`crate::filters::joseph_covariance`] guards a small dense filter against asymmetry and
//! a suboptimal gain; here symmetry is structural (one triangle is stored), the gain is the
//! optimal one, and with a sparse H the Joseph form expands to `P − K Bᵀ − B Kᵀ + K S Kᵀ`,
//! three times the work of the one pass above for the same numbers in exact arithmetic. The
//! posterior's diagonal is checked before anything is written, so a failed update leaves the
//! state unchanged.

use super::packed::PackedSymmetric;
use super::state::{FeatureKind, SlamObservation, SlamState};
use crate::filters::MeasurementModel;
use crate::localization::measurements::{RangeBearing, WallLine};
use nalgebra::{DMatrix, DVector, Matrix2, Matrix2x3, Vector2, Vector3};
use sensorkit_core::angle::{angle_diff, wrap_angle};
use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::{Line2, Point2};

/// The linearization of one observation model against one landmark.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linearization {
    /// The predicted measurement ẑ = h(x_r, l).
    pub predicted: Vector2<f64>,
    /// ∂h/∂(x, y, θ) of the robot.
    pub wrt_robot: Matrix2x3<f64>,
    /// ∂h/∂l.
    pub wrt_landmark: Matrix2<f64>,
}

/// The measurement model of a landmark of `kind` with mean `l`, seen from the robot pose `x`,
/// and its Jacobians (taken at `linearize_at` for the landmark: the current mean, or the first
/// estimate with FEJ). `None` when the prediction is degenerate (the robot on a point).
pub fn linearize(
    kind: FeatureKind,
    x: &Vector3<f64>,
    l: &Vector2<f64>,
    linearize_at: &Vector2<f64>,
) -> Option<Linearization> {
    let noise = Matrix2::identity();
    let out = match kind {
        FeatureKind::Point => {
            let at = RangeBearing { landmark: Point2::new(linearize_at[0], linearize_at[1]), noise };
            let model = RangeBearing { landmark: Point2::new(l[0], l[1]), noise };
            let predicted = model.predict(x);
            if !(predicted[0] > 0.0) {
                return None;
            }
            Linearization { predicted, wrt_robot: at.jacobian(x), wrt_landmark: at.jacobian_wrt_landmark(x) }
        }
        FeatureKind::Line => {
            let at = WallLine { line_in_world: Line2 { rho: linearize_at[0], alpha: linearize_at[1] }, noise };
            let model = WallLine { line_in_world: Line2 { rho: l[0], alpha: l[1] }, noise };
            Linearization {
                predicted: model.predict(x),
                wrt_robot: at.jacobian(x),
                wrt_landmark: at.jacobian_wrt_landmark(x),
            }
        }
    };
    let finite = out.predicted.iter().chain(out.wrt_robot.iter()).chain(out.wrt_landmark.iter()).all(|v| v.is_finite());
    finite.then_some(out)
}

/// The innovation `z ⊖ ẑ`, the angle component differenced on the circle.
#[inline]
pub fn innovation(z: &Vector2<f64>, predicted: &Vector2<f64>) -> Vector2<f64> {
    Vector2::new(z[0] - predicted[0], angle_diff(z[1], predicted[1]))
}

/// The linearization of landmark `k` of the state, from the current robot pose.
pub fn linearize_landmark(state: &SlamState, k: usize, fej: bool) -> Option<Linearization> {
    let lm = &state.landmarks[k];
    let x = Vector3::new(state.mean[0], state.mean[1], state.mean[2]);
    let l = state.landmark_mean(k);
    let at = if fej { lm.first_estimate } else { l };
    linearize(lm.kind, &x, &l, &at)
}

/// What a batch update did.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchUpdate {
    /// The joint NIS `νᵀ S⁻¹ ν` of the applied batch (before the update).
    pub nis: f64,
    /// Its degrees of freedom (2 per observation).
    pub dof: usize,
    /// The pairs applied (observation index, landmark index); pairs whose prediction was
    /// degenerate are left out.
    pub applied: Vec<(usize, usize)>,
}

/// Applies the observations `observations[i]` paired with landmarks `k` (indices into
/// [`SlamState::landmarks`]) for every `(i, k)` in `pairs`, in one update (see the module doc).
/// Observations must be checked ([`SlamObservation::checked`]) and of their landmark's kind.
pub fn update_batch(
    state: &mut SlamState,
    observations: &[SlamObservation],
    pairs: &[(usize, usize)],
    fej: bool,
) -> Result<BatchUpdate> {
    let mut lin = Vec::with_capacity(pairs.len());
    for &(i, k) in pairs {
        let (Some(obs), Some(lm)) = (observations.get(i), state.landmarks.get(k)) else {
            return Err(Error::invalid(format!("pair ({i}, {k}) is out of range")));
        };
        if obs.kind != lm.kind {
            return Err(Error::invalid(format!(
                "a {} observation paired with a {} landmark",
                obs.kind.name(),
                lm.kind.name()
            )));
        }
        if let Some(l) = linearize_landmark(state, k, fej) {
            lin.push((i, k, l));
        }
    }
    let applied: Vec<(usize, usize)> = lin.iter().map(|&(i, k, _)| (i, k)).collect();
    if lin.is_empty() {
        return Ok(BatchUpdate { nis: 0.0, dof: 0, applied });
    }
    let n = state.dim();
    let m = 2 * lin.len();
    // The five non-zero columns of each H row pair, and their coefficients.
    let cols = |idx: usize| [0, 1, 2, idx, idx + 1];
    let coeffs = |l: &super::update::Linearization, a: usize| {
        [l.wrt_robot[(a, 0)], l.wrt_robot[(a, 1)], l.wrt_robot[(a, 2)], l.wrt_landmark[(a, 0)], l.wrt_landmark[(a, 1)]]
    };
    // B = P Hᵀ, column c (of length n) at b[c n ..], from the columns of P that H touches
    // (the robot's three, then each landmark's two), gathered in one pass over the rows.
    let mut touched = Vec::with_capacity(3 + m);
    touched.extend_from_slice(&[0, 1, 2]);
    for &(_, k, _) in &lin {
        let idx = state.landmarks[k].index;
        touched.extend_from_slice(&[idx, idx + 1]);
    }
    let mut g = vec![0.0; touched.len() * n];
    gather_columns(&state.cov, &touched, &mut g);
    let (robot_cols, landmark_cols) = g.split_at(3 * n);
    let mut b = vec![0.0; m * n];
    for (p, (_, _, l)) in lin.iter().enumerate() {
        let lc = &landmark_cols[2 * p * n..(2 * p + 2) * n];
        for a in 0..2 {
            let h = coeffs(l, a);
            let out = &mut b[(2 * p + a) * n..(2 * p + a + 1) * n];
            for (i, o) in out.iter_mut().enumerate() {
                *o = h[0] * robot_cols[i]
                    + h[1] * robot_cols[n + i]
                    + h[2] * robot_cols[2 * n + i]
                    + h[3] * lc[i]
                    + h[4] * lc[n + i];
            }
        }
    }
    // S = H B + R, and ν.
    let mut s = DMatrix::<f64>::zeros(m, m);
    let mut nu = DVector::<f64>::zeros(m);
    for (p, &(i, k, ref l)) in lin.iter().enumerate() {
        let idx = state.landmarks[k].index;
        let c = cols(idx);
        for a in 0..2 {
            let h = coeffs(l, a);
            for q in 0..m {
                let bq = &b[q * n..(q + 1) * n];
                s[(2 * p + a, q)] = (0..5).map(|t| h[t] * bq[c[t]]).sum::<f64>();
            }
        }
        let obs = &observations[i];
        s[(2 * p, 2 * p)] += obs.cov[(0, 0)];
        s[(2 * p, 2 * p + 1)] += obs.cov[(0, 1)];
        s[(2 * p + 1, 2 * p)] += obs.cov[(1, 0)];
        s[(2 * p + 1, 2 * p + 1)] += obs.cov[(1, 1)];
        let v = innovation(&obs.z, &l.predicted);
        nu[2 * p] = v[0];
        nu[2 * p + 1] = v[1];
    }
    let s = (&s + s.transpose()) * 0.5;
    if !nu.iter().all(|v| v.is_finite()) {
        return Err(Error::invalid("innovation has a non-finite entry"));
    }
    let chol =
        nalgebra::Cholesky::new(s).ok_or_else(|| Error::not_pd("SLAM innovation covariance S (Cholesky failed)"))?;
    let lmat = chol.l();
    // y = L⁻¹ ν and Wᵀ = L⁻¹ Bᵀ (rows of Wᵀ are contiguous vectors of length n).
    let mut y = nu.clone();
    for a in 0..m {
        for c in 0..a {
            y[a] -= lmat[(a, c)] * y[c];
        }
        y[a] /= lmat[(a, a)];
    }
    let mut w = b;
    forward_substitute(&lmat, &mut w, n);
    let nis = y.norm_squared();
    if !nis.is_finite() || !w.iter().all(|v| v.is_finite()) {
        return Err(Error::not_pd("SLAM innovation covariance S is numerically singular"));
    }
    // The posterior diagonal, checked before anything is written. The sums over the vectors
    // run a = 0, 1, … for every entry, streaming each row of Wᵀ once.
    let mut reduction = vec![0.0; n];
    let mut dx = vec![0.0; n];
    for (a, wa) in w.chunks_exact(n).enumerate() {
        for ((r, d), &v) in reduction.iter_mut().zip(dx.iter_mut()).zip(wa) {
            *r += v * v;
            *d += v * y[a];
        }
    }
    for (i, &reduction) in reduction.iter().enumerate() {
        let before = state.cov.get(i, i);
        let d = before - reduction;
        // A zero variance stays zero (a known pose); anything else must stay positive.
        if !(d > 0.0 || (d == 0.0 && before == 0.0)) {
            return Err(Error::not_pd(format!("SLAM update would make P[{i}][{i}] = {d:e} ≤ 0")));
        }
    }
    for (x, d) in state.mean.iter_mut().zip(&dx) {
        *x += d;
    }
    state.cov.subtract_outer_products(&w, m);
    normalize(state);
    state.check()?;
    Ok(BatchUpdate { nis, dof: m, applied })
}

/// `Wᵀ ← L⁻¹ Wᵀ` in place (the m rows of length n one after the other), by forward
/// substitution. On x86-64 with AVX the loop is compiled in 256-bit lanes (run-time dispatch);
/// it is elementwise, so both paths give the same bits.
fn forward_substitute(lmat: &DMatrix<f64>, w: &mut [f64], n: usize) {
    #[cfg(target_arch = "x86_64")]
    if let Some(v3) = pulp::x86::V3::try_new() {
        return v3.vectorize(|| forward_substitute_rows(lmat, w, n));
    }
    forward_substitute_rows(lmat, w, n)
}

#[inline(always)]
fn forward_substitute_rows(lmat: &DMatrix<f64>, w: &mut [f64], n: usize) {
    for a in 0..lmat.nrows() {
        let (done, rest) = w.split_at_mut(a * n);
        let row = &mut rest[..n];
        for (c, wc) in done.chunks_exact(n).enumerate() {
            let f = lmat[(a, c)];
            for (o, &v) in row.iter_mut().zip(wc) {
                *o -= f * v;
            }
        }
        let d = lmat[(a, a)];
        for o in row.iter_mut() {
            *o /= d;
        }
    }
}

/// Columns `cols` of P into `out` (column t at `out[t n .. (t + 1) n]`): the entries on and below
/// the diagonal in one pass over the stored rows (row i gives `P[i][c]` for every `c ≤ i`), the
/// entries above it from row c's contiguous prefix (`P[i][c] = P[c][i]` for `i < c`).
fn gather_columns(cov: &PackedSymmetric, cols: &[usize], out: &mut [f64]) {
    let n = cov.dim();
    for i in 0..n {
        let row = cov.lower_row(i);
        for (t, &c) in cols.iter().enumerate() {
            if c <= i {
                out[t * n + i] = row[c];
            }
        }
    }
    for (t, &c) in cols.iter().enumerate() {
        out[t * n..t * n + c].copy_from_slice(&cov.lower_row(c)[..c]);
    }
}

/// Wraps the robot heading and the line angles, and flips a line whose ρ became negative:
/// `(ρ, α) → (−ρ, α + π)`, which negates ρ's row and column of P.
fn normalize(state: &mut SlamState) {
    state.mean[2] = wrap_angle(state.mean[2]);
    for k in 0..state.landmarks.len() {
        let lm = state.landmarks[k];
        if lm.kind != FeatureKind::Line {
            continue;
        }
        let i = lm.index;
        if state.mean[i] < 0.0 {
            state.mean[i] = -state.mean[i];
            state.mean[i + 1] += std::f64::consts::PI;
            for j in 0..state.dim() {
                if j != i {
                    let v = state.cov.get(i, j);
                    state.cov.set(i, j, -v);
                }
            }
            let fe = &mut state.landmarks[k].first_estimate;
            *fe = Vector2::new(-fe[0], wrap_angle(fe[1] + std::f64::consts::PI));
        }
        state.mean[i + 1] = wrap_angle(state.mean[i + 1]);
    }
}
