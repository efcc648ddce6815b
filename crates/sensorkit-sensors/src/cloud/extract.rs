//! Multi-plane extraction from a point cloud: sequential RANSAC with a PCA refit.

use super::connected::largest_connected_subset;
use super::estimator::{pca_plane, CloudPlaneEstimator};
use super::merge::{coplanar_chi2, CoplanarMerge, PlaneSide};
use super::plane_cov::{plane_covariance, PlaneCovariance};
use super::PointCloud;
use sensorkit_core::error::{ensure_positive, Error, Result};
use sensorkit_core::geometry::{Plane3, Point3};
use sensorkit_robust::{sequential_ransac, RansacParams, Scoring, SequentialParams, SequentialStep};

/// Parameters of [`extract_planes`].
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneExtractionParams {
    /// Inlier distance threshold (m). Default 0.02: three times the Kinect depth noise
    /// `σ_z = 1.425e-3 z²` at z ≈ 2.2 m, the middle of the indoor range, and about five
    /// times the noise of a typical 3D laser.
    pub threshold: f64,
    /// A plane must hold at least this fraction of the valid points. Default 0.03.
    pub min_fraction: f64,
    /// At most this many planes. Default 10.
    pub max_planes: usize,
    /// RANSAC trial budget per plane. Default 1000.
    pub max_trials: usize,
    /// Adaptive-stopping confidence. Default 0.99.
    pub confidence: f64,
    /// Hypothesis ranking. Default [`Scoring::Ransac`].
    pub scoring: Scoring,
    /// When set, each plane keeps only the largest connected cluster of its inliers at this
    /// scale (m), see [`largest_connected_subset`]; the rest go back to the pool. Default
    /// `None`.
    pub connectivity: Option<f64>,
    /// Point noise σ (m) for the plane covariance; `None` estimates it from the residuals.
    /// Default `None`.
    pub sigma: Option<f64>,
    /// Merge planes that are one surface ([`CoplanarMerge`], the χ² test of
    /// [`coplanar_chi2`](super::coplanar_chi2)); `None` keeps every RANSAC plane. Default
    /// `Some(CoplanarMerge::default())`.
    pub merge: Option<CoplanarMerge>,
    /// Seed of the sampler: the same seed gives the same planes. Default 0.
    pub seed: u64,
}

impl Default for PlaneExtractionParams {
    fn default() -> Self {
        PlaneExtractionParams {
            threshold: 0.02,
            min_fraction: 0.03,
            max_planes: 10,
            max_trials: 1000,
            confidence: 0.99,
            scoring: Scoring::Ransac,
            connectivity: None,
            sigma: None,
            merge: Some(CoplanarMerge::default()),
            seed: 0,
        }
    }
}

/// One plane found in a cloud.
#[derive(Debug, Clone, PartialEq)]
pub struct DetectedPlane {
    /// `n·p + d = 0`, normal toward the cloud's origin (the sensor), d ≥ 0.
    pub plane: Plane3,
    /// Indices into the cloud's points, increasing.
    pub inliers: Vec<usize>,
    /// Centroid of the inliers.
    pub centroid: Point3,
    /// RMS distance of the inliers to the plane (m).
    pub rms: f64,
    /// Covariance of the plane parameters. [`extract_planes`] gives one to every plane (see
    /// [`plane_covariance`] for the noise model, with its floor for exactly planar points).
    pub covariance: Option<PlaneCovariance>,
    /// RANSAC trials spent on this plane.
    pub trials: usize,
}

/// The planes of a cloud and the label of every point.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneExtraction {
    /// The planes, largest first.
    pub planes: Vec<DetectedPlane>,
    /// Per input point: the index of its plane in `planes`, or −1.
    pub labels: Vec<i32>,
    /// Points with finite coordinates.
    pub valid_points: usize,
    /// Points skipped because a coordinate was not finite.
    pub invalid_points: usize,
}

/// Planes in a point cloud, largest first, by sequential RANSAC on 3-point samples with a PCA
/// refit ([`CloudPlaneEstimator`], the generic engine of [`sensorkit_robust`]).
///
/// Each round of [`sequential_ransac`] fits the points not yet assigned, keeps the plane when it holds
/// at least `min_fraction` of the valid points (after the optional connectivity filter),
/// refits it by PCA with its covariance ([`plane_covariance`]) and removes its inliers. It
/// stops after `max_planes` planes or when no plane is large enough. Planes that are one
/// surface within the noise are then merged (`params.merge`) and refitted. Non-finite points are
/// skipped and counted; an empty cloud gives no plane. Errors only on invalid parameters.
///
/// ```
/// use sensorkit::cloud::{extract_planes, synthetic_room_cloud, PlaneExtractionParams};
/// let room = synthetic_room_cloud(0);
/// let params = PlaneExtractionParams { seed: 1, ..Default::default() };
/// let found = extract_planes(&room.cloud, &params)?;
/// assert!(found.planes.len() >= 4);
/// assert!(found.planes[0].plane.d > 0.0);
/// # Ok::<(), sensorkit::Error>(())
/// ```
pub fn extract_planes(cloud: &PointCloud, params: &PlaneExtractionParams) -> Result<PlaneExtraction> {
    ensure_positive(params.threshold, "plane threshold")?;
    if !(0.0..=1.0).contains(&params.min_fraction) {
        return Err(Error::invalid(format!("min_fraction {} is outside [0, 1]", params.min_fraction)));
    }
    if let Some(r) = params.connectivity {
        ensure_positive(r, "connectivity radius")?;
    }
    let valid = cloud.valid_indices();
    let invalid_points = cloud.len() - valid.len();
    let subset: Vec<[f32; 3]> = valid.iter().map(|&i| cloud.points[i]).collect();
    let min_count = ((params.min_fraction * valid.len() as f64).ceil() as usize).max(3);
    let ransac_params = RansacParams {
        threshold: params.threshold,
        scoring: params.scoring,
        max_trials: params.max_trials,
        confidence: params.confidence,
        min_inliers: min_count,
        seed: params.seed,
        ..RansacParams::default()
    };
    let sequential = SequentialParams { max_models: params.max_planes, min_fraction: 0.0 };
    let mut planes = sequential_ransac(
        subset,
        |_| CloudPlaneEstimator,
        &ransac_params,
        &sequential,
        |round| {
            let inliers = match params.connectivity {
                Some(r) => largest_connected_subset(round.points, &round.fit.inliers, r),
                None => round.fit.inliers.clone(),
            };
            if inliers.len() < min_count {
                return SequentialStep::Stop;
            }
            let original: Vec<usize> = round.original_indices(&inliers).into_iter().map(|k| valid[k]).collect();
            match refit(&cloud.points, original, round.fit.trials, params) {
                Some(plane) => SequentialStep::Keep { output: plane, taken: inliers },
                // Collinear inliers: no plane, and no covariance.
                None => SequentialStep::Stop,
            }
        },
    );
    if let Some(merge) = &params.merge {
        merge_coplanar(&cloud.points, &mut planes, merge, params);
    }
    planes.sort_by_key(|p| std::cmp::Reverse(p.inliers.len()));
    let mut labels = vec![-1i32; cloud.len()];
    for (k, p) in planes.iter().enumerate() {
        for &i in &p.inliers {
            labels[i] = k as i32;
        }
    }
    Ok(PlaneExtraction { planes, labels, valid_points: valid.len(), invalid_points })
}

/// The PCA plane of `inliers` (indices into `points`) with its covariance; `None` when they are
/// collinear.
fn refit(
    points: &[[f32; 3]],
    inliers: Vec<usize>,
    trials: usize,
    params: &PlaneExtractionParams,
) -> Option<DetectedPlane> {
    let fit = pca_plane(points, &inliers)?;
    let covariance = plane_covariance(&fit, params.sigma, params.threshold / 3f64.sqrt())?;
    Some(DetectedPlane {
        plane: fit.plane,
        inliers,
        centroid: fit.centroid,
        rms: (fit.eigenvalues[0].max(0.0) / fit.count as f64).sqrt(),
        covariance: Some(covariance),
        trials,
    })
}

/// With `params.connectivity`, two planes merge only when their union is one connected cluster.
fn connected(points: &[[f32; 3]], a: &DetectedPlane, b: &DetectedPlane, params: &PlaneExtractionParams) -> bool {
    let Some(r) = params.connectivity else { return true };
    let union: Vec<usize> = a.inliers.iter().chain(&b.inliers).copied().collect();
    largest_connected_subset(points, &union, r).len() == union.len()
}

fn side(p: &DetectedPlane) -> Option<PlaneSide<'_>> {
    p.covariance.as_ref().map(|cov| PlaneSide {
        normal: p.plane.normal.into_inner(),
        d: p.plane.d,
        cov,
        centroid: p.centroid,
    })
}

/// Merges, greedily from the most similar pair, every two planes whose [`coplanar_chi2`] is
/// within the gate, refitting the union each time.
fn merge_coplanar(
    points: &[[f32; 3]],
    planes: &mut Vec<DetectedPlane>,
    merge: &CoplanarMerge,
    params: &PlaneExtractionParams,
) {
    let Some(gate) = merge.gate() else { return };
    let offset_sigma = merge.offset_sigma.unwrap_or(params.threshold / 4.0);
    loop {
        let mut best: Option<(f64, usize, usize)> = None;
        for i in 0..planes.len() {
            for j in i + 1..planes.len() {
                let (Some(a), Some(b)) = (side(&planes[i]), side(&planes[j])) else { continue };
                if let Some(chi2) = coplanar_chi2(&a, &b, merge.tilt_sigma, offset_sigma) {
                    if chi2 <= gate
                        && best.is_none_or(|(c, _, _)| chi2 < c)
                        && connected(points, &planes[i], &planes[j], params)
                    {
                        best = Some((chi2, i, j));
                    }
                }
            }
        }
        let Some((_, i, j)) = best else { return };
        let mut union = planes[i].inliers.clone();
        union.extend_from_slice(&planes[j].inliers);
        union.sort_unstable();
        let trials = planes[i].trials + planes[j].trials;
        let Some(merged) = refit(points, union, trials, params) else { return };
        planes[i] = merged;
        planes.remove(j);
    }
}
