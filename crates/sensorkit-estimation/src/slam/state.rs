//! The EKF-SLAM state: the robot pose and the landmarks in one mean and one covariance.
//!
//! ```text
//! x = [x_r, y_r, θ_r, l₁, l₂, …]     l = (x, y) for a point, (ρ, α) for a world line
//! P = [[P_rr, P_rl], [P_lr, P_ll]]   stored as a packed lower triangle (see [`PackedSymmetric`])
//! ```
//!
//! Prediction with a pose increment `u` (covariance `Q`, in the frame of the previous pose):
//!
//! ```text
//! x_r ← x_r ⊕ u,   F = J1⊕(x_r, u),   G = J2⊕(x_r, u)
//! P_rr ← F P_rr Fᵀ + G Q Gᵀ,   P_rl ← F P_rl,   P_ll unchanged      (O(n), not O(n²))
//! ```
//!
//! Augmentation with the inverse model `l = g(x_r, z)` (from [`crate::localization::measurements`]):
//!
//! ```text
//! P_ll,new = G_x P_rr G_xᵀ + G_z R G_zᵀ,   P_l,new·j = G_x P_r·j  for every existing j
//! ```
//!
//! With the first-estimates Jacobian option (FEJ, Huang, Mourikis and Roumeliotis 2008), the
//! prediction Jacobian uses the previous *predicted* position instead of the updated one:
//! `F = [[1, 0, −(y⁺ − ỹ)], [0, 1, x⁺ − x̃], [0, 0, 1]]`, and the measurement Jacobians use each
//! landmark's first estimate, so that the filter does not gain spurious heading information.

use super::packed::PackedSymmetric;
use crate::localization::measurements::{line_from_observation, point_from_range_bearing, InverseObservation};
use nalgebra::{Matrix2, Matrix2x3, Matrix3, Vector2, Vector3};
use sensorkit_core::angle::wrap_angle;
use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::{Line2, Pose2};
use sensorkit_core::uncertainty::covariance::validate_covariance;
use std::collections::HashMap;

/// What a landmark (or an observation) is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FeatureKind {
    /// A point `(x, y)`, seen by range and bearing.
    Point,
    /// A line `(ρ, α)` in Hessian normal form, ρ ≥ 0.
    Line,
}

impl FeatureKind {
    /// `point` or `line`.
    pub fn name(&self) -> &'static str {
        match self {
            FeatureKind::Point => "point",
            FeatureKind::Line => "line",
        }
    }
}

/// One observation for a SLAM step, in the robot (sensor) frame.
///
/// A point is `z = (range, bearing)`; a line is `z = (ρ, α)` of the line seen from the robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlamObservation {
    /// Point or line.
    pub kind: FeatureKind,
    /// `(r, b)` or `(ρ, α)`.
    pub z: Vector2<f64>,
    /// The noise covariance R of `z`.
    pub cov: Matrix2<f64>,
    /// The true or given identity: read only by `known` association.
    pub id: Option<u64>,
}

impl SlamObservation {
    /// A range-bearing point observation.
    pub fn point(range: f64, bearing: f64, cov: Matrix2<f64>, id: Option<u64>) -> Self {
        SlamObservation { kind: FeatureKind::Point, z: Vector2::new(range, bearing), cov, id }
    }

    /// A line observation `(ρ, α)`.
    pub fn line(rho: f64, alpha: f64, cov: Matrix2<f64>, id: Option<u64>) -> Self {
        SlamObservation { kind: FeatureKind::Line, z: Vector2::new(rho, alpha), cov, id }
    }

    /// The observation in canonical form, checked: finite, a positive range, a valid R, bearing
    /// or α wrapped, and a line with ρ < 0 flipped to (−ρ, α + π) (R's cross term changes sign).
    pub fn checked(&self) -> Result<SlamObservation> {
        if !self.z.iter().all(|v| v.is_finite()) {
            return Err(Error::invalid(format!("{} observation {:?} is not finite", self.kind.name(), self.z)));
        }
        let mut cov = validate_covariance(&self.cov, "observation noise R")?;
        if !(cov[(0, 0)] > 0.0 && cov[(1, 1)] > 0.0 && cov.determinant() > 0.0) {
            return Err(Error::not_pd("observation noise R must be positive definite"));
        }
        let mut z = self.z;
        match self.kind {
            FeatureKind::Point => {
                if !(z[0] > 0.0) {
                    return Err(Error::invalid(format!("range {} must be > 0", z[0])));
                }
                z[1] = wrap_angle(z[1]);
            }
            FeatureKind::Line => {
                let l = Line2::new(z[0], z[1]);
                if z[0] < 0.0 {
                    cov[(0, 1)] = -cov[(0, 1)];
                    cov[(1, 0)] = -cov[(1, 0)];
                }
                z = Vector2::new(l.rho, l.alpha);
            }
        }
        Ok(SlamObservation { z, cov, ..*self })
    }
}

/// One landmark of the SLAM map and its bookkeeping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapLandmark {
    /// The map's identity: the observation's id with `known` association, else a counter.
    pub id: u64,
    /// Point or line.
    pub kind: FeatureKind,
    /// Index of the landmark's first coordinate in the state.
    pub index: usize,
    /// Times it was paired with an observation (its initialization counts as one).
    pub hits: u32,
    /// Consecutive steps in which it was predicted visible and not paired.
    pub misses: u32,
    /// The step at which it was added.
    pub created_step: u64,
    /// `false` while tentative (seen fewer than the confirmation count).
    pub confirmed: bool,
    /// The estimate at initialization (used by the FEJ Jacobians).
    pub first_estimate: Vector2<f64>,
}

/// The EKF-SLAM state: mean, covariance and the landmark table.
#[derive(Debug, Clone, PartialEq)]
pub struct SlamState {
    /// `[x, y, θ, l₁…]`.
    pub mean: Vec<f64>,
    /// The covariance, packed (see [`PackedSymmetric`]).
    pub cov: PackedSymmetric,
    /// The landmarks, in state order.
    pub landmarks: Vec<MapLandmark>,
    /// The number of steps taken (predictions or known poses).
    pub step: u64,
    /// The robot position after the last prediction (FEJ's first estimate of the pose).
    pub(crate) prior_position: Vector2<f64>,
    pub(crate) by_id: HashMap<u64, usize>,
    pub(crate) next_id: u64,
}

impl SlamState {
    /// A map with no landmarks and the robot at `pose` with covariance `cov`, with room for
    /// `landmark_capacity` landmarks before the covariance buffer grows.
    pub fn new(pose: &Pose2, cov: &Matrix3<f64>, landmark_capacity: usize) -> Result<Self> {
        let pose = pose.checked("initial robot pose")?;
        let cov = validate_covariance(cov, "initial robot covariance")?;
        let mut p = PackedSymmetric::zeros(0, 3 + 2 * landmark_capacity);
        p.grow(3, |i, j| cov[(i, j)]);
        let mut mean = Vec::with_capacity(3 + 2 * landmark_capacity);
        mean.extend_from_slice(&[pose.x, pose.y, wrap_angle(pose.theta)]);
        Ok(SlamState {
            mean,
            cov: p,
            landmarks: Vec::with_capacity(landmark_capacity),
            step: 0,
            prior_position: Vector2::new(pose.x, pose.y),
            by_id: HashMap::new(),
            next_id: 0,
        })
    }

    /// The robot pose estimate.
    pub fn robot(&self) -> Pose2 {
        Pose2::new(self.mean[0], self.mean[1], self.mean[2])
    }

    /// The robot's 3×3 covariance block.
    pub fn robot_cov(&self) -> Matrix3<f64> {
        Matrix3::from_fn(|i, j| self.cov.get(i, j))
    }

    /// The mean of landmark `k` (index into [`SlamState::landmarks`]).
    pub fn landmark_mean(&self, k: usize) -> Vector2<f64> {
        let i = self.landmarks[k].index;
        Vector2::new(self.mean[i], self.mean[i + 1])
    }

    /// The 2×2 covariance of landmark `k`.
    pub fn landmark_cov(&self, k: usize) -> Matrix2<f64> {
        let i = self.landmarks[k].index;
        Matrix2::new(self.cov.get(i, i), self.cov.get(i, i + 1), self.cov.get(i + 1, i), self.cov.get(i + 1, i + 1))
    }

    /// The landmark with map id `id`, as an index into [`SlamState::landmarks`].
    pub fn landmark_by_id(&self, id: u64) -> Option<usize> {
        self.by_id.get(&id).copied()
    }

    /// The state dimension `3 + 2 N`.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// Prediction with the pose increment `delta` (in the frame of the current pose) and its
    /// covariance `q`: O(n), only the robot rows and columns change. With `fej`, the Jacobian
    /// uses the previous predicted position (see the module doc).
    pub fn predict(&mut self, delta: &Pose2, q: &Matrix3<f64>, fej: bool) -> Result<()> {
        let delta = delta.checked("odometry increment")?;
        let q = validate_covariance(q, "odometry covariance Q")?;
        let robot = self.robot();
        let next = robot.compose(&delta);
        let j = robot.compose_jacobians(&delta);
        let mut f = j.wrt_a;
        if fej {
            f[(0, 2)] = -(next.y - self.prior_position.y);
            f[(1, 2)] = next.x - self.prior_position.x;
        }
        let prr = self.robot_cov();
        let prr_new = f * prr * f.transpose() + j.wrt_b * q * j.wrt_b.transpose();
        let prr_new = (prr_new + prr_new.transpose()) * 0.5;
        for i in 0..3 {
            for jj in 0..=i {
                self.cov.set(i, jj, prr_new[(i, jj)]);
            }
        }
        // Rows i ≥ 3 hold P_lr[i][0..3] at their start: P_lr ← P_lr Fᵀ.
        let n = self.dim();
        for i in 3..n {
            let row = self.cov.lower_row_mut(i);
            let v = Vector3::new(row[0], row[1], row[2]);
            let w = f * v;
            row[0] = w[0];
            row[1] = w[1];
            row[2] = w[2];
        }
        self.mean[0] = next.x;
        self.mean[1] = next.y;
        self.mean[2] = wrap_angle(next.theta);
        self.prior_position = Vector2::new(next.x, next.y);
        self.step += 1;
        Ok(())
    }

    /// Mapping with known poses: sets the robot to `pose` exactly (zero covariance and no
    /// correlation with the map). Landmark updates then only refine the map, each landmark
    /// independently.
    pub fn set_known_pose(&mut self, pose: &Pose2) -> Result<()> {
        let pose = pose.checked("known pose")?;
        for i in 0..self.dim() {
            let row = self.cov.lower_row_mut(i);
            for v in row.iter_mut().take(3) {
                *v = 0.0;
            }
        }
        self.mean[0] = pose.x;
        self.mean[1] = pose.y;
        self.mean[2] = wrap_angle(pose.theta);
        self.prior_position = Vector2::new(pose.x, pose.y);
        self.step += 1;
        Ok(())
    }

    /// The inverse model of an observation from the current robot pose.
    pub fn inverse_observation(&self, obs: &SlamObservation) -> InverseObservation {
        let robot = self.robot();
        match obs.kind {
            FeatureKind::Point => point_from_range_bearing(&robot, obs.z[0], obs.z[1]),
            FeatureKind::Line => line_from_observation(&robot, &Line2 { rho: obs.z[0], alpha: obs.z[1] }),
        }
    }

    /// Adds a landmark initialized from a (checked) observation with the inverse model; returns
    /// its index in [`SlamState::landmarks`]. The id is the observation's with `use_id`, else
    /// the next free counter. The covariance grows by two rows without reallocating while
    /// within the reserved capacity.
    pub fn add_landmark(&mut self, obs: &SlamObservation, use_id: bool, confirmed: bool) -> Result<usize> {
        let obs = obs.checked()?;
        let inv = self.inverse_observation(&obs);
        let mut l = inv.landmark;
        if obs.kind == FeatureKind::Line {
            l[1] = wrap_angle(l[1]);
        }
        if !l.iter().all(|v| v.is_finite()) {
            return Err(Error::invalid("new landmark is not finite"));
        }
        let id = match (use_id, obs.id) {
            (true, Some(id)) => id,
            (true, None) => return Err(Error::invalid("known association needs an observation id")),
            (false, _) => self.next_id,
        };
        if self.by_id.contains_key(&id) {
            return Err(Error::invalid(format!("landmark id {id} is already in the map")));
        }
        self.next_id = self.next_id.max(id + 1);
        let n = self.dim();
        let gx: Matrix2x3<f64> = inv.wrt_pose;
        let gz = inv.wrt_measurement;
        // The two new rows: G_x P_r·j for j < n, then the 2×2 block.
        let mut rows = [vec![0.0; n + 2], vec![0.0; n + 2]];
        let [row0, row1] = &mut rows;
        for (j, (a, b)) in row0.iter_mut().zip(row1.iter_mut()).enumerate().take(n) {
            let prj = Vector3::new(self.cov.get(0, j), self.cov.get(1, j), self.cov.get(2, j));
            let v = gx * prj;
            *a = v[0];
            *b = v[1];
        }
        let pll = gx * self.robot_cov() * gx.transpose() + gz * obs.cov * gz.transpose();
        rows[0][n] = pll[(0, 0)];
        rows[1][n] = pll[(1, 0)];
        rows[1][n + 1] = pll[(1, 1)];
        if !(pll[(0, 0)] > 0.0 && pll[(1, 1)] > 0.0 && pll.determinant() > 0.0) {
            return Err(Error::not_pd("new landmark covariance is not positive definite"));
        }
        self.cov.grow(2, |i, j| rows[i - n][j]);
        self.mean.reserve(2 * self.landmarks.capacity().max(1));
        self.mean.extend_from_slice(&[l[0], l[1]]);
        self.landmarks.push(MapLandmark {
            id,
            kind: obs.kind,
            index: n,
            hits: 1,
            misses: 0,
            created_step: self.step,
            confirmed,
            first_estimate: l,
        });
        self.by_id.insert(id, self.landmarks.len() - 1);
        Ok(self.landmarks.len() - 1)
    }

    /// Removes landmarks (indices into [`SlamState::landmarks`]) with their rows and columns.
    pub fn remove_landmarks(&mut self, remove: &[usize]) {
        if remove.is_empty() {
            return;
        }
        let mut drop = vec![false; self.landmarks.len()];
        let mut rows = Vec::with_capacity(2 * remove.len());
        for &k in remove {
            if k < drop.len() && !drop[k] {
                drop[k] = true;
                rows.push(self.landmarks[k].index);
                rows.push(self.landmarks[k].index + 1);
            }
        }
        self.cov.remove(&rows);
        let old_mean = std::mem::take(&mut self.mean);
        let old = std::mem::take(&mut self.landmarks);
        self.mean.extend_from_slice(&old_mean[..3]);
        self.by_id.clear();
        for (k, mut lm) in old.into_iter().enumerate() {
            if drop[k] {
                continue;
            }
            let i = lm.index;
            lm.index = self.mean.len();
            self.mean.extend_from_slice(&old_mean[i..i + 2]);
            self.by_id.insert(lm.id, self.landmarks.len());
            self.landmarks.push(lm);
        }
    }

    /// Checks that every diagonal entry of P is positive and finite and the mean finite.
    pub fn check(&self) -> Result<()> {
        if let Some(v) = self.mean.iter().find(|v| !v.is_finite()) {
            return Err(Error::invalid(format!("SLAM state has a non-finite entry {v}")));
        }
        for i in 0..self.dim() {
            let d = self.cov.get(i, i);
            if !(d >= 0.0 && d.is_finite()) {
                return Err(Error::not_pd(format!("SLAM covariance diagonal {i} is {d}")));
            }
        }
        Ok(())
    }
}
