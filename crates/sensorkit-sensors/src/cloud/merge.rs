//! Merging planes that are one surface: sequential RANSAC cuts a large, slightly bent or
//! unevenly sampled surface (a floor seen by a Kinect, a road seen by a Velodyne) into several
//! planes a degree or a centimetre apart, because each round takes only the points within the
//! threshold of the best plane.

use super::plane_cov::PlaneCovariance;
use nalgebra::{Matrix3, Vector3};
use sensorkit_core::geometry::Point3;
use sensorkit_core::uncertainty::chi2_quantile;

/// When two planes are one surface (see [`coplanar_chi2`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoplanarMerge {
    /// σ of the tilt between two patches of one surface (rad): how far from flat a real surface
    /// is, plus the sensor's systematic error. Default 1.5°.
    pub tilt_sigma: f64,
    /// σ of the step between two patches of one surface (m), at the midpoint of their
    /// centroids; `None`: a quarter of the inlier threshold. Default `None`.
    pub offset_sigma: Option<f64>,
    /// Planes merge when their χ² (3 degrees of freedom) is below this quantile. Default 0.999.
    pub confidence: f64,
}

impl Default for CoplanarMerge {
    fn default() -> Self {
        CoplanarMerge { tilt_sigma: 1.5f64.to_radians(), offset_sigma: None, confidence: 0.999 }
    }
}

impl CoplanarMerge {
    /// The χ² gate: the `confidence` quantile of χ²₃.
    pub fn gate(&self) -> Option<f64> {
        chi2_quantile(self.confidence, 3.0).ok()
    }
}

/// One side of a coplanarity test: a plane `n·p + d = 0`, its covariance, its centroid.
#[derive(Debug, Clone, Copy)]
pub struct PlaneSide<'a> {
    /// Unit normal.
    pub normal: Vector3<f64>,
    /// Offset.
    pub d: f64,
    /// Covariance of `(δ₁, δ₂, d)`.
    pub cov: &'a PlaneCovariance,
    /// Centroid of the inliers.
    pub centroid: Point3,
}

/// The χ² of the hypothesis "planes `a` and `b` are one surface".
///
/// Both planes are compared at the midpoint `m` of their centroids, in `a`'s tangent frame:
/// the difference `δ = (t₁ᵃ·nᵇ, t₂ᵃ·nᵇ, (nᵇ·m + dᵇ) − (nᵃ·m + dᵃ))` (the tilt of `b`'s normal
/// toward `a`'s tangents, and the step between the planes at `m`; `b` flipped first so that
/// `nᵃ·nᵇ > 0`). Each plane's covariance of `(δ₁, δ₂, d)` moves to `(δ₁, δ₂, e_m)` with
/// `e_m = d + δ₁ t₁·m + δ₂ t₂·m` (the residual Jacobian at `m`), and `b`'s tilts rotate into `a`'s
/// tangents. The test covariance adds the surface model `diag(σ_tilt², σ_tilt², σ_step² + σ_tilt² L²/2)`
/// (each patch tilted by σ_tilt moves its plane by `σ_tilt L/2` at the midpoint, `L` the
/// distance of the centroids along the plane):
///
/// ```text
/// χ² = δᵀ (Jᵃ Σᵃ Jᵃᵀ + Jᵇ Σᵇ Jᵇᵀ + Σ_model)⁻¹ δ
/// ```
///
/// For planes of thousands of points the fit covariances are tiny and the model term decides;
/// for small planes their own uncertainty widens the gate. `None` when the covariance sum
/// is not positive definite.
pub fn coplanar_chi2(a: &PlaneSide<'_>, b: &PlaneSide<'_>, tilt_sigma: f64, offset_sigma: f64) -> Option<f64> {
    let flip = if a.normal.dot(&b.normal) < 0.0 { -1.0 } else { 1.0 };
    let (nb, db) = (b.normal * flip, b.d * flip);
    let m = (a.centroid.coords + b.centroid.coords) * 0.5;
    let [ta1, ta2] = a.cov.tangents;
    let [tb1, tb2] = b.cov.tangents;
    let delta = Vector3::new(ta1.dot(&nb), ta2.dot(&nb), (nb.dot(&m) + db) - (a.normal.dot(&m) + a.d));
    // (δ₁, δ₂, d) → (δ₁, δ₂, e_m); flipping b negates all three, which leaves its covariance as is.
    let to_mid =
        |t1: &Vector3<f64>, t2: &Vector3<f64>| Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, t1.dot(&m), t2.dot(&m), 1.0);
    let ja = to_mid(&ta1, &ta2);
    let rot = Matrix3::new(ta1.dot(&tb1), ta1.dot(&tb2), 0.0, ta2.dot(&tb1), ta2.dot(&tb2), 0.0, 0.0, 0.0, 1.0);
    let jb = rot * to_mid(&tb1, &tb2);
    // The surface model: each patch may tilt by σ_tilt against the surface, which moves its
    // plane by σ_tilt·L/2 at the midpoint (L: the centroids' distance along the plane).
    let along =
        (b.centroid.coords - a.centroid.coords) - a.normal * a.normal.dot(&(b.centroid.coords - a.centroid.coords));
    let step = offset_sigma.powi(2) + 0.5 * (tilt_sigma * along.norm()).powi(2);
    let model = Matrix3::from_diagonal(&Vector3::new(tilt_sigma.powi(2), tilt_sigma.powi(2), step));
    let total = ja * a.cov.cov * ja.transpose() + jb * b.cov.cov * jb.transpose() + model;
    let chol = total.cholesky()?;
    let chi2 = delta.dot(&chol.solve(&delta));
    chi2.is_finite().then_some(chi2)
}
