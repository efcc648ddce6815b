//! Imaging sonar: a mechanically scanned head that turns a narrow beam through 360° and, for
//! each beam angle, returns echo intensities over range bins; walls from one scan, after
//! correcting the vehicle's motion during it (after Ribas, Ridao, Neira and Tardós, "SLAM using
//! an Imaging Sonar for Partially Structured Underwater Environments", IROS 2006).
//!
//! - [`simulate_scan`]: the beams of one turn of the head from a vehicle that moves during the
//!   scan; the echo of the first surface along each beam is spread over a few bins, weaker at
//!   grazing incidence, and every bin is multiplied by speckle (exponential intensity, the
//!   square of Rayleigh amplitude) over a background.
//! - [`scan_walls`]: per beam, the strongest bin above a threshold; each such return is placed
//!   in the frame of the vehicle at the end of the scan with the odometry poses at its beam's
//!   time (motion correction), and votes, on the generic Hough accumulator, for the lines
//!   through it whose normal is within `max_incidence` of the beam (a wall farther from
//!   normal incidence than that sends nothing back); the peaks are the walls.

use nalgebra::{Matrix2, Vector2};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use sensorkit_core::angle::{angle_diff, wrap_angle};
use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::{Line2, Point2, Pose2};
use sensorkit_robust::{tls_from_central, HoughAccumulator, HoughAxis, HoughPeakParams, LineMoments};
use sensorkit_sim::World;

pub use sensorkit_core::log::{SonarImage, SonarImageBeam};

/// Parameters of [`simulate_scan`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImagingSonarParams {
    /// Bins per beam. Default 200.
    pub bins: usize,
    /// Range of a bin (m). Default 0.1 (20 m range).
    pub range_resolution: f64,
    /// Beam width (rad). Default 3°.
    pub beam_width: f64,
    /// Beams per turn. Default 200 (1.8° steps).
    pub beams: usize,
    /// Time of one turn (s). Default 20.
    pub scan_period: f64,
    /// Mean intensity of a wall's echo at normal incidence. Default 160.
    pub echo: f64,
    /// Mean background intensity. Default 12.
    pub background: f64,
    /// Spread of an echo over range (σ, m). Default 0.1.
    pub echo_sigma: f64,
}

impl Default for ImagingSonarParams {
    fn default() -> Self {
        ImagingSonarParams {
            bins: 200,
            range_resolution: 0.1,
            beam_width: 3f64.to_radians(),
            beams: 200,
            scan_period: 20.0,
            echo: 160.0,
            background: 12.0,
            echo_sigma: 0.1,
        }
    }
}

/// Simulates one turn of the head starting at `t0`, with the vehicle at `world_from_robot(t)`
/// (the head at the robot origin, angle 0 along x). Speckle is drawn from `rng`.
///
/// # Errors
/// `InvalidInput` for zero bins or beams, or a non-positive resolution, period or width.
pub fn simulate_scan(
    world: &World,
    world_from_robot: &dyn Fn(f64) -> Pose2,
    t0: f64,
    params: &ImagingSonarParams,
    rng: &mut ChaCha8Rng,
) -> Result<SonarImage> {
    let p = params;
    if p.bins == 0 || p.beams == 0 || !(p.range_resolution > 0.0 && p.scan_period > 0.0 && p.beam_width > 0.0) {
        return Err(Error::invalid("imaging sonar needs bins, beams, resolution, period and width > 0"));
    }
    let max_range = p.bins as f64 * p.range_resolution;
    let mut beams = Vec::with_capacity(p.beams);
    for k in 0..p.beams {
        let t = t0 + p.scan_period * k as f64 / p.beams as f64;
        let angle = wrap_angle(2.0 * std::f64::consts::PI * k as f64 / p.beams as f64);
        let pose = world_from_robot(t);
        let dir = Vector2::new((pose.theta + angle).cos(), (pose.theta + angle).sin());
        let origin = Point2::new(pose.x, pose.y);
        // The echo: strength falls with the cosine of the incidence angle (a crude Lambert term).
        let hit = world.raycast(&origin, &dir, max_range).map(|h| {
            let gain = match h.target {
                sensorkit_sim::HitTarget::Wall { polygon, edge } => world
                    .polygons
                    .get(polygon)
                    .and_then(|pg| pg.edges().get(edge).and_then(|e| e.line()))
                    .map_or(1.0, |l| l.normal().dot(&dir).abs()),
                _ => 1.0,
            };
            (h.range, gain)
        });
        let bins = (0..p.bins)
            .map(|b| {
                let r = (b as f64 + 0.5) * p.range_resolution;
                let mean = p.background
                    + hit.map_or(0.0, |(hr, g)| p.echo * g * (-0.5 * ((r - hr) / p.echo_sigma).powi(2)).exp());
                // Speckle: exponential intensity with this mean.
                let u: f64 = rng.random_range(f64::EPSILON..1.0);
                (-mean * u.ln()).clamp(0.0, 255.0) as u8
            })
            .collect();
        beams.push(SonarImageBeam { angle, t, bins });
    }
    Ok(SonarImage { range_resolution: p.range_resolution, beam_width: p.beam_width, beams })
}

/// Parameters of [`scan_walls`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScanWallParams {
    /// A bin is a return when its intensity is at least this. Default 90.
    pub threshold: u8,
    /// Returns closer than this are the vehicle's own ringing (m). Default 0.5.
    pub min_range: f64,
    /// Largest incidence angle of a wall that echoes (rad). Default 60°.
    pub max_incidence: f64,
    /// ρ cell (m). Default 0.1.
    pub rho_cell: f64,
    /// α cells per turn. Default 180.
    pub alpha_bins: usize,
    /// A wall needs this many returns. Default 8.
    pub min_votes: f64,
    /// At most this many walls. Default 20.
    pub max_walls: usize,
}

impl Default for ScanWallParams {
    fn default() -> Self {
        ScanWallParams {
            threshold: 90,
            min_range: 0.5,
            max_incidence: 60f64.to_radians(),
            rho_cell: 0.1,
            alpha_bins: 180,
            min_votes: 8.0,
            max_walls: 20,
        }
    }
}

/// One wall of a scan, in the frame of the vehicle at the scan's end.
#[derive(Debug, Clone, PartialEq)]
pub struct ScanWall {
    /// The line.
    pub line: Line2,
    /// Returns that voted for it.
    pub votes: f64,
    /// Covariance over (ρ, α), from the returns near the line.
    pub cov: Matrix2<f64>,
}

/// The result of [`scan_walls`].
#[derive(Debug, Clone)]
pub struct ScanWalls {
    /// The walls, strongest first.
    pub walls: Vec<ScanWall>,
    /// The returns, motion-corrected, in the frame of the vehicle at the end of the scan.
    pub points: Vec<Point2>,
    /// The votes (ρ, α).
    pub votes: Option<HoughAccumulator>,
}

/// Walls from one scan. `world_from_robot(t)` gives the vehicle's pose at each beam's time,
/// from odometry (pass a constant pose to skip the motion correction).
///
/// # Errors
/// `InvalidInput` for a non-positive resolution or cell, zero α cells, or a non-finite pose.
pub fn scan_walls(
    scan: &SonarImage,
    world_from_robot: &dyn Fn(f64) -> Pose2,
    params: &ScanWallParams,
) -> Result<ScanWalls> {
    if !(scan.range_resolution > 0.0 && params.rho_cell > 0.0) || params.alpha_bins == 0 {
        return Err(Error::invalid("scan walls need range_resolution, rho_cell and alpha_bins > 0"));
    }
    let Some(last) = scan.beams.last() else {
        return Ok(ScanWalls { walls: Vec::new(), points: Vec::new(), votes: None });
    };
    let end_from_world = world_from_robot(last.t).checked("odometry pose at the end of the scan")?.inverse();
    // (point, beam direction) in the end frame.
    let mut returns: Vec<(Point2, f64)> = Vec::new();
    for b in &scan.beams {
        let best = b.bins.iter().enumerate().max_by_key(|&(i, &v)| (v, std::cmp::Reverse(i)));
        let Some((i, &v)) = best else { continue };
        let r = (i as f64 + 0.5) * scan.range_resolution;
        if v < params.threshold || r < params.min_range || !b.angle.is_finite() {
            continue;
        }
        let end_from_robot = end_from_world.compose(&world_from_robot(b.t).checked("odometry pose of a beam")?);
        let p = end_from_robot.transform_point(&Point2::new(r * b.angle.cos(), r * b.angle.sin()));
        returns.push((p, end_from_robot.theta + b.angle));
    }
    let points: Vec<Point2> = returns.iter().map(|r| r.0).collect();
    if returns.is_empty() {
        return Ok(ScanWalls { walls: Vec::new(), points, votes: None });
    }
    let rho_max = points.iter().map(|p| p.coords.norm()).fold(0.0, f64::max) + params.rho_cell;
    let bins = (rho_max / params.rho_cell).ceil() as usize + 1;
    let mut acc = HoughAccumulator::new(
        HoughAxis::linear(0.0, bins as f64 * params.rho_cell, bins)?,
        HoughAxis::angle(params.alpha_bins)?,
    );
    for (p, dir) in &returns {
        acc.vote_curve(Some((*dir, params.max_incidence)), 1.0, |a| p.x * a.cos() + p.y * a.sin());
    }
    let peaks = acc.peaks(&HoughPeakParams {
        min_votes: params.min_votes,
        suppression_radius: [3, 3],
        max_peaks: params.max_walls,
    });
    let walls = peaks
        .iter()
        .map(|pk| {
            let line = Line2::new(pk.value[0], pk.value[1]);
            // Refine on the returns within two cells of the line: total least squares.
            let near: Vec<Point2> =
                points.iter().copied().filter(|p| line.signed_distance(p).abs() < 2.0 * params.rho_cell).collect();
            let (line, cov) = fit_line(&near).unwrap_or((line, Matrix2::identity() * params.rho_cell.powi(2)));
            ScanWall { line, votes: pk.votes, cov }
        })
        .collect();
    Ok(ScanWalls { walls, points, votes: Some(acc) })
}

/// The total-least-squares line through points (the library's one TLS fit,
/// [`LineMoments`]), with a first-order covariance from the residual variance (the returns
/// carry no covariance of their own); `None` for fewer than 3 points or no direction.
fn fit_line(points: &[Point2]) -> Option<(Line2, Matrix2<f64>)> {
    let first = *points.first()?;
    if points.len() < 3 {
        return None;
    }
    let n = points.len() as f64;
    let (ox, oy, cxx, cyy, cxy) = LineMoments::about(first, points).central();
    let mean = Vector2::new(first.x + ox, first.y + oy);
    let line = tls_from_central((mean.x, mean.y), (cxx, cyy, cxy))?.line();
    let u = Vector2::new(-line.alpha.sin(), line.alpha.cos());
    let res: f64 = points.iter().map(|p| line.signed_distance(p).powi(2)).sum();
    let var = res / (n - 2.0).max(1.0);
    let spread: f64 = points.iter().map(|p| (p.coords - mean).dot(&u).powi(2)).sum();
    if !(spread > 0.0) {
        return None;
    }
    // σ_α² = σ²/Σt², σ_ρ² = σ²/n + (∂ρ/∂α)² σ_α² with ∂ρ/∂α = mean·u (the offset along the line).
    let var_a = var / spread;
    let d = mean.dot(&u);
    let cov = Matrix2::new(var / n + d * d * var_a, d * var_a, d * var_a, var_a);
    Some((line, cov))
}

/// Whether two lines agree within `rho` and `alpha`.
pub fn lines_agree(a: &Line2, b: &Line2, rho: f64, alpha: f64) -> bool {
    (a.rho - b.rho).abs() < rho && angle_diff(a.alpha, b.alpha).abs() < alpha
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use sensorkit_sim::Polygon;

    /// A 16 × 10 m tank; the vehicle crosses 3 m in x and turns 30° during the 20 s scan.
    fn setup() -> (World, impl Fn(f64) -> Pose2) {
        let tank = Polygon::room(
            vec![Point2::new(0.0, 0.0), Point2::new(16.0, 0.0), Point2::new(16.0, 10.0), Point2::new(0.0, 10.0)],
            None,
        );
        let world = World { polygons: vec![tank], landmarks: vec![], ceiling_height: None };
        (world, |t: f64| Pose2::new(5.0 + 0.15 * t, 5.0, std::f64::consts::FRAC_PI_6 * t / 20.0))
    }

    fn wall_errors(walls: &[ScanWall], end: &Pose2, world: &World) -> usize {
        // How many of the 4 tank walls are found, in the end frame, within 15 cm and 3°.
        world
            .walls()
            .iter()
            .filter(|w| {
                let truth = w.line.transform(&end.inverse());
                walls.iter().any(|f| lines_agree(&f.line, &truth, 0.15, 3f64.to_radians()))
            })
            .count()
    }

    #[test]
    fn motion_corrected_scans_find_the_four_walls_and_uncorrected_ones_do_not() {
        // Seed 5 printed; seeds 1–6 checked by hand.
        let seed = 5;
        println!("seed {seed}");
        let (world, path) = setup();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let scan = simulate_scan(&world, &path, 0.0, &ImagingSonarParams::default(), &mut rng).unwrap();
        assert_eq!(scan.beams.len(), 200);
        let end = path(scan.beams.last().unwrap().t);
        let corrected = scan_walls(&scan, &path, &ScanWallParams::default()).unwrap();
        let fixed = |_t: f64| end;
        let raw = scan_walls(&scan, &fixed, &ScanWallParams::default()).unwrap();
        let (c, r) = (wall_errors(&corrected.walls, &end, &world), wall_errors(&raw.walls, &end, &world));
        println!("corrected: {c} of 4 walls; uncorrected: {r} of 4");
        assert_eq!(c, 4, "{:?}", corrected.walls);
        assert!(r < c);
    }

    #[test]
    fn empty_scans_and_bad_parameters_give_empty_results_or_errors() {
        let empty = SonarImage { range_resolution: 0.1, beam_width: 0.05, beams: vec![] };
        assert!(scan_walls(&empty, &|_| Pose2::identity(), &ScanWallParams::default()).unwrap().walls.is_empty());
        let bad = SonarImage { range_resolution: 0.0, ..empty.clone() };
        assert!(scan_walls(&bad, &|_| Pose2::identity(), &ScanWallParams::default()).is_err());
        let nan = |_| Pose2::new(f64::NAN, 0.0, 0.0);
        let one = SonarImage { beams: vec![SonarImageBeam { angle: 0.0, t: 0.0, bins: vec![0; 10] }], ..empty };
        assert!(scan_walls(&one, &nan, &ScanWallParams::default()).is_err());
        let (world, path) = setup();
        let p = ImagingSonarParams { bins: 0, ..Default::default() };
        assert!(simulate_scan(&world, &path, 0.0, &p, &mut ChaCha8Rng::seed_from_u64(1)).is_err());
    }
}
