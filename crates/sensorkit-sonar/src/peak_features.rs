//! The features of a Hough peak: the returns that support it, their least-squares corner or
//! wall, and its covariance (see the module doc of `window`).

use super::arc_vote::{arc_sampling, ArcReturn};
use super::refine::{fit_corner, fit_wall};
use super::window::{Echo, ReturnId, SonarLine, SonarPoint, SonarVotingParams};
use nalgebra::{Matrix2, Vector2};
use sensorkit_core::angle::{angle_diff, wrap_angle};
use sensorkit_core::geometry::{Line2, Point2, Pose2};
use sensorkit_robust::{HoughAccumulator, HoughAxis};

/// Cell distance on an axis (wrapped on an angle axis).
fn cell_dist(axis: &HoughAxis, a: usize, b: usize) -> usize {
    let d = a.abs_diff(b);
    if axis.wraps {
        d.min(axis.bins - d)
    } else {
        d
    }
}

/// For each echo, the arc angle θ (sensor frame) of its sample nearest the peak cell, when
/// one is within the support radius; `cell_of(ret, g)` gives the cell and the normalized
/// distance to the peak centre of the sample with world-of-grid direction g.
fn support<F>(echoes: &[Echo], free: &[bool], params: &SonarVotingParams, cell_of: F) -> Vec<(usize, f64)>
where
    F: Fn(&ArcReturn, f64) -> Option<f64>,
{
    let mut out = Vec::new();
    for (k, e) in echoes.iter().enumerate().filter(|(k, _)| free[*k]) {
        let s = arc_sampling(e.arc.beam_width, params.arc_step);
        let mut best: Option<(f64, f64)> = None;
        for i in 0..s.count {
            let theta = s.first + i as f64 * s.step;
            if let Some(d) = cell_of(&e.arc, e.arc.frame_from_sonar.theta + theta) {
                if best.is_none_or(|(bd, _)| d < bd) {
                    best = Some((d, theta));
                }
            }
        }
        if let Some((_, theta)) = best {
            out.push((k, theta));
        }
    }
    out
}

fn distinct_positions(ids: &[ReturnId]) -> usize {
    let mut p: Vec<usize> = ids.iter().map(|i| i.position).collect();
    p.dedup();
    p.len()
}

/// The returns that support a peak: (echo index, arc angle) pairs, their ids and the number of
/// distinct robot positions they come from.
struct Support {
    returns: Vec<(usize, f64)>,
    ids: Vec<ReturnId>,
    positions: usize,
}

/// The support of a peak ([`support`]), or `None` when it comes from fewer than
/// `min_positions` positions.
fn peak_support<F>(echoes: &[Echo], free: &[bool], params: &SonarVotingParams, cell_of: F) -> Option<Support>
where
    F: Fn(&ArcReturn, f64) -> Option<f64>,
{
    let returns = support(echoes, free, params, cell_of);
    let ids: Vec<ReturnId> = returns.iter().map(|&(k, _)| echoes[k].id).collect();
    let positions = distinct_positions(&ids);
    (positions >= params.min_positions && !returns.is_empty()).then_some(Support { returns, ids, positions })
}

impl Support {
    /// Sonar position and range of each supporting return in the window frame, for the
    /// least-squares corner and wall fits.
    fn in_window(&self, echoes: &[Echo]) -> Vec<(Vector2<f64>, f64)> {
        self.returns.iter().map(|&(k, _)| (echoes[k].arc.frame_from_sonar.translation(), echoes[k].arc.range)).collect()
    }

    /// Range σ of the first supporting return (the window's returns share one).
    fn sigma(&self, echoes: &[Echo]) -> f64 {
        echoes[self.returns[0].0].sigma
    }

    /// Indices of the supporting echoes.
    fn used(&self) -> Vec<usize> {
        self.returns.iter().map(|&(k, _)| k).collect()
    }
}

/// The covariance of a least-squares fit `c` carried into the world by `j`, plus the mean of the
/// single-return covariances (the pose uncertainty the fit does not see), symmetrized.
fn fit_cov_in_world(j: &Matrix2<f64>, c: &Matrix2<f64>, estimates: &[(Vector2<f64>, Matrix2<f64>)]) -> Matrix2<f64> {
    let propagated = estimates.iter().map(|e| e.1).sum::<Matrix2<f64>>() / estimates.len() as f64;
    let cov = j * c * j.transpose() + propagated;
    0.5 * (cov + cov.transpose())
}

/// The covariance of a mean of estimates `x_i` with propagated covariances `c_i` (see the module doc).
fn mean_and_cov(estimates: &[(Vector2<f64>, Matrix2<f64>)], floor: Matrix2<f64>) -> (Vector2<f64>, Matrix2<f64>) {
    let n = estimates.len() as f64;
    let mean = estimates.iter().map(|e| e.0).sum::<Vector2<f64>>() / n;
    let scatter = estimates.iter().map(|e| (e.0 - mean) * (e.0 - mean).transpose()).sum::<Matrix2<f64>>();
    let propagated = estimates.iter().map(|e| e.1).sum::<Matrix2<f64>>() / n;
    let dof = (n - 1.0).max(1.0);
    let cov = scatter / (dof * n) + propagated + floor / n;
    (mean, 0.5 * (cov + cov.transpose()))
}

pub(super) fn point_feature(
    echoes: &[Echo],
    free: &[bool],
    acc: &HoughAccumulator,
    index: [usize; 2],
    votes: f64,
    params: &SonarVotingParams,
) -> Option<(SonarPoint, Vec<usize>)> {
    let [ax, ay] = acc.axes;
    let r = params.support_radius;
    let centre = (ax.center(index[0]), ay.center(index[1]));
    let sup = peak_support(echoes, free, params, |arc, g| {
        let p = (arc.frame_from_sonar.x + arc.range * g.cos(), arc.frame_from_sonar.y + arc.range * g.sin());
        let (i, j) = (ax.bin(p.0)?, ay.bin(p.1)?);
        (cell_dist(&ax, i, index[0]) <= r && cell_dist(&ay, j, index[1]) <= r)
            .then(|| ((p.0 - centre.0) / ax.width()).hypot((p.1 - centre.1) / ay.width()))
    })?;
    let estimates: Vec<(Vector2<f64>, Matrix2<f64>)> = sup
        .returns
        .iter()
        .map(|&(k, theta)| {
            let e = &echoes[k];
            let (st, ct) = theta.sin_cos();
            let in_robot = e.mount.transform_point(&Point2::new(e.range_of() * ct, e.range_of() * st));
            let p = e.world_from_robot.transform_point(&in_robot);
            let j = e.world_from_robot.transform_point_jacobians(&in_robot).wrt_pose;
            let g = e.world_from_robot.theta + e.mount.theta + theta;
            let u = Vector2::new(g.cos(), g.sin());
            (p.coords, j * e.cov * j.transpose() + u * u.transpose() * (e.sigma * e.sigma))
        })
        .collect();
    let w2 = ax.width() * ax.width() / 12.0;
    let (mut mean, mut cov) = mean_and_cov(&estimates, Matrix2::identity() * w2);
    // The least-squares corner of the supporting ranges, when the geometry fixes it.
    let start = out_frame_inverse(echoes, &mean);
    if let Some((p, c)) = fit_corner(&sup.in_window(echoes), start, sup.sigma(echoes)) {
        let world_from_window = window_pose(echoes);
        let rot = world_from_window.transform_point_jacobians(&Point2::from(p)).wrt_point;
        mean = world_from_window.transform_point(&Point2::from(p)).coords;
        cov = fit_cov_in_world(&rot, &c, &estimates);
    }
    let used = sup.used();
    Some((SonarPoint { position: Point2::from(mean), votes, positions: sup.positions, cov, returns: sup.ids }, used))
}

pub(super) fn line_feature(
    echoes: &[Echo],
    free: &[bool],
    acc: &HoughAccumulator,
    index: [usize; 2],
    votes: f64,
    params: &SonarVotingParams,
) -> Option<(SonarLine, Vec<usize>)> {
    let [arho, aalpha] = acc.axes;
    let r = params.support_radius;
    let centre = (arho.center(index[0]), aalpha.center(index[1]));
    let sup = peak_support(echoes, free, params, |arc, g| {
        let l = Line2::new(arc.frame_from_sonar.x * g.cos() + arc.frame_from_sonar.y * g.sin() + arc.range, g);
        let (i, j) = (arho.bin(l.rho)?, aalpha.bin(l.alpha)?);
        (cell_dist(&arho, i, index[0]) <= r && cell_dist(&aalpha, j, index[1]) <= r)
            .then(|| ((l.rho - centre.0) / arho.width()).hypot(angle_diff(l.alpha, centre.1) / aalpha.width()))
    })?;
    let lines: Vec<(Line2, Matrix2<f64>)> = sup
        .returns
        .iter()
        .map(|&(k, theta)| {
            let e = &echoes[k];
            let gamma = e.mount.theta + theta;
            let in_robot = Line2::new(e.mount.x * gamma.cos() + e.mount.y * gamma.sin() + e.range_of(), gamma);
            let j = in_robot.transform_jacobians(&e.world_from_robot);
            let noise = Matrix2::new(e.sigma * e.sigma, 0.0, 0.0, 0.0);
            let cov = j.wrt_pose * e.cov * j.wrt_pose.transpose() + j.wrt_line * noise * j.wrt_line.transpose();
            (in_robot.transform(&e.world_from_robot), cov)
        })
        .collect();
    // Angles averaged as offsets from the first estimate.
    let reference = lines[0].0.alpha;
    let estimates: Vec<(Vector2<f64>, Matrix2<f64>)> =
        lines.iter().map(|(l, c)| (Vector2::new(l.rho, angle_diff(l.alpha, reference)), *c)).collect();
    let floor = Matrix2::new(arho.width().powi(2) / 12.0, 0.0, 0.0, aalpha.width().powi(2) / 12.0);
    let (mean, mut cov) = mean_and_cov(&estimates, floor);
    let mut line = Line2::new(mean.x, wrap_angle(reference + mean.y));
    // The least-squares wall tangent to the supporting arcs, searched around the peak cell.
    let half = (params.support_radius as f64 + 1.0) * aalpha.width();
    if let Some((l, mut c)) = fit_wall(&sup.in_window(echoes), centre.1, half, sup.sigma(echoes)) {
        if l.x < 0.0 {
            // Line2::new turns (−ρ, α) into (ρ, α + π): ρ changes sign, so does the cross term.
            c[(0, 1)] = -c[(0, 1)];
            c[(1, 0)] = -c[(1, 0)];
        }
        let in_win = Line2::new(l.x, l.y);
        let world_from_window = window_pose(echoes);
        let j = in_win.transform_jacobians(&world_from_window).wrt_line;
        line = in_win.transform(&world_from_window);
        cov = fit_cov_in_world(&j, &c, &estimates);
    }
    let used = sup.used();
    Some((SonarLine { line, votes, positions: sup.positions, cov, returns: sup.ids }, used))
}

impl Echo {
    fn range_of(&self) -> f64 {
        self.arc.range
    }
}

/// `world_from_window`, recovered from any echo: world_from_robot ∘ mount ∘ (window_from_sonar)⁻¹.
fn window_pose(echoes: &[Echo]) -> Pose2 {
    echoes
        .first()
        .map_or(Pose2::identity(), |e| e.world_from_robot.compose(&e.mount).compose(&e.arc.frame_from_sonar.inverse()))
}

/// A world point in the window frame.
fn out_frame_inverse(echoes: &[Echo], world: &Vector2<f64>) -> Vector2<f64> {
    window_pose(echoes).inverse_transform_point(&Point2::from(*world)).coords
}
