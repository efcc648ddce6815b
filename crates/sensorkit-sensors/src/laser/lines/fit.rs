//! Total-least-squares line fit with the covariance of (ρ, α) propagated from the point noise.
//!
//! Every extractor ends with this fit, so that all methods report comparable lines and
//! covariances (after Arras & Siegwart 1997 and Pfister et al. 2003, first order):
//!
//! ```text
//! c = mean(pᵢ),  S = Σ (pᵢ − c)(pᵢ − c)ᵀ,  α = ½ atan2(−2 S_xy, S_yy − S_xx),  ρ = n·c
//! n = (cos α, sin α), t = (−sin α, cos α), dᵢ = n·(pᵢ − c), uᵢ = t·(pᵢ − c)
//! ∂α/∂pᵢ = −(dᵢ t + uᵢ n) / (Σuᵢ² − Σdᵢ²),   ∂ρ/∂pᵢ = n / N + (t·c) ∂α/∂pᵢ
//! Σ_(ρ,α) = Σᵢ Jᵢ Cᵢ Jᵢᵀ
//! ```
//! (then ρ < 0 is flipped to −ρ with α + π, which negates ∂ρ).
//!
//! The methods search with [`Moments`] (running sums, constant-time updates, no trigonometry;
//! the one closed-form TLS line, [`sensorkit_robust::LineMoments`], which the RANSAC line
//! estimator and the Hough local normals use too) and call [`fit_line`], with its covariance,
//! once per final segment.

use nalgebra::Matrix2;
use sensorkit_core::geometry::Line2;
use sensorkit_core::scan::ScanPoint;
pub use sensorkit_robust::LineMoments as Moments;
pub(crate) use sensorkit_robust::TlsLine;
use sensorkit_robust::{tls_from_central, CentralTls};

/// A fitted line with its covariance over (ρ, α).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineFit {
    /// The line, ρ ≥ 0.
    pub line: Line2,
    /// Covariance over (ρ, α).
    pub cov: Matrix2<f64>,
    /// Largest absolute residual of the points (m).
    pub max_residual: f64,
    /// Root-mean-square residual (m).
    pub rms_residual: f64,
}

/// Fits a line to the points `pts[i]` for `i` in `indices`, with the covariance of (ρ, α).
/// `None` when the points do not define a direction (fewer than two distinct points).
///
/// Two passes: the centroid and central moments (sums taken from the first point, so that far
/// points lose no precision), then the residuals and the covariance. With `G = Σuᵢ² − Σdᵢ²`
/// and `aᵢ = ∂α/∂pᵢ`, the sum `Σ Jᵢ Cᵢ Jᵢᵀ` reduces to three scalar sums:
///
/// ```text
/// S_αα = Σ aᵢᵀCᵢaᵢ,   S_nα = Σ nᵀCᵢaᵢ,   S_nn = Σ nᵀCᵢn
/// σ_α² = S_αα,   σ_ρα = ±(S_nα / N + (t·c) S_αα),   σ_ρ² = S_nn / N² + 2 (t·c) S_nα / N + (t·c)² S_αα
/// ```
pub fn fit_line(pts: &[ScanPoint], indices: &[usize]) -> Option<LineFit> {
    fit_line_with_normal(pts, indices).map(|(fit, _)| fit)
}

/// [`fit_line`] with the unit normal `(cos α, sin α)` of the fitted line, to project points
/// without trigonometry.
pub(crate) fn fit_line_with_normal(pts: &[ScanPoint], indices: &[usize]) -> Option<(LineFit, (f64, f64))> {
    if indices.len() < 2 {
        return None;
    }
    let o = pts[indices[0]].point;
    let m = Moments::about(o, indices.iter().map(|&i| &pts[i].point));
    let (ox, oy, cxx, cyy, cxy) = m.central();
    fit_from_central(pts, indices, (o.x + ox, o.y + oy), (cxx, cyy, cxy))
}

/// [`fit_line_with_normal`] given the running sums `m` of exactly the points `indices`, which
/// saves the first pass. The centroid and central moments then come from raw sums, which in
/// the sensor frame (coordinates of metres, residuals of millimetres) costs about 1e-12 of
/// relative precision; the residuals and the covariance are computed from the points as always.
pub(crate) fn fit_line_from_moments(
    pts: &[ScanPoint],
    indices: &[usize],
    m: &Moments,
) -> Option<(LineFit, (f64, f64))> {
    if indices.len() < 2 || m.n != indices.len() as f64 {
        return fit_line_with_normal(pts, indices);
    }
    let (mx, my, cxx, cyy, cxy) = m.central();
    fit_from_central(pts, indices, (mx, my), (cxx, cyy, cxy))
}

/// The second pass of the fit: the line from the centroid and the central moments, then the
/// residuals and the covariance. With `wᵢ = uᵢ n + dᵢ t` (so that `∂α/∂pᵢ = −wᵢ / G`) and
/// `wᵢ = (−sin 2α qx + cos 2α qy, cos 2α qx + sin 2α qy)` for `qᵢ = pᵢ − c`, the sums are
/// `S_αα = Σ wᵢᵀCᵢwᵢ / G²`, `S_nα = −Σ nᵀCᵢwᵢ / G` and `S_nn = nᵀ(Σ Cᵢ)n`.
fn fit_from_central(
    pts: &[ScanPoint],
    indices: &[usize],
    (mx, my): (f64, f64),
    (cxx, cyy, cxy): (f64, f64, f64),
) -> Option<(LineFit, (f64, f64))> {
    let n = indices.len() as f64;
    // Derivatives for the unflipped normal (cos α0, sin α0) with ρ0 = n·c; Line2::new may have
    // flipped it, which only negates ∂ρ.
    let tls = tls_from_central((mx, my), (cxx, cyy, cxy))?;
    let CentralTls { c, s, rho0, gap, .. } = tls;
    let line = tls.line();
    let sign = if rho0 < 0.0 { -1.0 } else { 1.0 };
    let tc = c * my - s * mx;
    let (c2, s2) = (c * c - s * s, 2.0 * c * s);
    let (mut a_aa, mut a_na) = (0.0, 0.0);
    let (mut sum_xx, mut sum_yy, mut sum_xy) = (0.0, 0.0, 0.0);
    let (mut max_res, mut sq) = (0.0f64, 0.0);
    for &i in indices {
        let p = &pts[i];
        let (qx, qy) = (p.point.x - mx, p.point.y - my);
        let d = c * qx + s * qy;
        max_res = max_res.max(d.abs());
        sq += d * d;
        let (wx, wy) = (c2 * qy - s2 * qx, c2 * qx + s2 * qy);
        let (pxx, pyy, pxy) = (p.cov[(0, 0)], p.cov[(1, 1)], 0.5 * (p.cov[(0, 1)] + p.cov[(1, 0)]));
        let (cwx, cwy) = (pxx * wx + pxy * wy, pxy * wx + pyy * wy);
        a_aa += wx * cwx + wy * cwy;
        a_na += c * cwx + s * cwy;
        sum_xx += pxx;
        sum_yy += pyy;
        sum_xy += pxy;
    }
    let a_nn = c * c * sum_xx + 2.0 * c * s * sum_xy + s * s * sum_yy;
    let s_aa = a_aa / (gap * gap);
    let s_na = -a_na / gap;
    let cov_ra = sign * (s_na / n + tc * s_aa);
    let var_rho = a_nn / (n * n) + 2.0 * tc * s_na / n + tc * tc * s_aa;
    let cov = Matrix2::new(var_rho, cov_ra, cov_ra, s_aa);
    let fit = LineFit { line, cov, max_residual: max_res, rms_residual: (sq / n).sqrt() };
    Some((fit, (sign * c, sign * s)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{SMatrix, SVector, Vector2};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};
    use sensorkit_core::geometry::Point2;
    use sensorkit_core::numdiff::{jacobians_agree, numerical_jacobian};
    use sensorkit_core::scan::polar_point_covariance;

    fn pt(x: f64, y: f64, cov: Matrix2<f64>) -> ScanPoint {
        ScanPoint { index: 0, range: x.hypot(y), point: Point2::new(x, y), cov }
    }

    #[test]
    fn fit_of_exact_points_is_the_line_and_handles_vertical_and_horizontal() {
        let c = Matrix2::identity() * 1e-4;
        let vertical: Vec<_> = (0..5).map(|i| pt(2.0, i as f64 * 0.3 - 0.6, c)).collect();
        let f = fit_line(&vertical, &[0, 1, 2, 3, 4]).unwrap();
        assert!((f.line.rho - 2.0).abs() < 1e-12 && f.line.alpha.abs() < 1e-12);
        let horizontal: Vec<_> = (0..5).map(|i| pt(i as f64 - 2.0, -1.5, c)).collect();
        let f = fit_line(&horizontal, &[0, 1, 2, 3, 4]).unwrap();
        assert!((f.line.rho - 1.5).abs() < 1e-12 && (f.line.alpha + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!(f.max_residual < 1e-12);
        let dup: Vec<_> = (0..5).map(|_| pt(1.0, 1.0, c)).collect();
        assert!(fit_line(&dup, &[0, 1, 2, 3, 4]).is_none());
        assert!(fit_line(&dup, &[0]).is_none());
    }

    #[test]
    fn fit_jacobian_matches_central_differences() {
        // Six points near the line x cos 0.4 + y sin 0.4 = 3, with a flipped case (ρ0 < 0).
        for offset in [3.0, -3.0] {
            let base: Vec<(f64, f64)> = (0..6)
                .map(|i| {
                    let s = i as f64 * 0.4 - 1.0;
                    let (a, c) = (0.4f64, offset);
                    (
                        c * a.cos() - s * a.sin() + 0.01 * (i as f64).sin(),
                        c * a.sin() + s * a.cos() - 0.02 * (i % 2) as f64,
                    )
                })
                .collect();
            let f = |v: &SVector<f64, 12>| {
                let pts: Vec<_> = (0..6).map(|i| pt(v[2 * i], v[2 * i + 1], Matrix2::zeros())).collect();
                let l = fit_line(&pts, &[0, 1, 2, 3, 4, 5]).unwrap().line;
                Vector2::new(l.rho, l.alpha)
            };
            let x0 = SVector::<f64, 12>::from_iterator(base.iter().flat_map(|p| [p.0, p.1]));
            let jn: SMatrix<f64, 2, 12> = numerical_jacobian(f, &x0, 1e-6, &[1]);
            // With Cᵢ = eₖ eₖᵀ on one coordinate, Σ picks out column k of J: Σ = J_k J_kᵀ.
            for k in 0..12 {
                let pts: Vec<_> = (0..6)
                    .map(|i| {
                        let mut c = Matrix2::zeros();
                        if k / 2 == i {
                            c[(k % 2, k % 2)] = 1.0;
                        }
                        pt(base[i].0, base[i].1, c)
                    })
                    .collect();
                let cov = fit_line(&pts, &[0, 1, 2, 3, 4, 5]).unwrap().cov;
                let col = jn.column(k);
                let expected = col * col.transpose();
                assert!(jacobians_agree(&cov, &expected, 1e-6, 1e-6), "k {k}\n{cov}\n{expected}");
            }
        }
    }

    #[test]
    fn fit_covariance_matches_monte_carlo_spread() {
        // A wall x = 3 seen from the origin over ±30°, σ_r = 1 cm, σ_φ = 1 mrad.
        let seed = 42;
        println!("seed {seed}");
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let nr = Normal::new(0.0, 0.01).unwrap();
        let nb = Normal::new(0.0, 1e-3).unwrap();
        let bearings: Vec<f64> = (0..61).map(|i| (i as f64 - 30.0).to_radians()).collect();
        let mut samples = Vec::new();
        let mut predicted = Matrix2::zeros();
        for _ in 0..2000 {
            let pts: Vec<_> = bearings
                .iter()
                .map(|&b| {
                    let r = 3.0 / b.cos() + nr.sample(&mut rng);
                    let phi = b + nb.sample(&mut rng);
                    pt(r * phi.cos(), r * phi.sin(), polar_point_covariance(r, phi, 0.01, 1e-3))
                })
                .collect();
            let idx: Vec<usize> = (0..pts.len()).collect();
            let f = fit_line(&pts, &idx).unwrap();
            predicted = f.cov;
            samples.push(Vector2::new(f.line.rho - 3.0, sensorkit_core::angle::wrap_angle(f.line.alpha)));
        }
        let m = samples.iter().sum::<Vector2<f64>>() / samples.len() as f64;
        let emp =
            samples.iter().map(|s| (s - m) * (s - m).transpose()).sum::<Matrix2<f64>>() / (samples.len() - 1) as f64;
        // 2000 samples: a variance has a relative standard error of √(2/n) ≈ 3%; 15% is 5σ.
        for k in 0..2 {
            let ratio = emp[(k, k)] / predicted[(k, k)];
            assert!((ratio - 1.0).abs() < 0.15, "var {k}: empirical {} predicted {}", emp[(k, k)], predicted[(k, k)]);
        }
    }

    #[test]
    fn the_fit_from_running_sums_equals_the_two_pass_fit() {
        let pts: Vec<_> = (0..40)
            .map(|i| {
                let phi = (i as f64 - 20.0).to_radians();
                let r = 4.0 / (phi - 0.3).cos() + 0.01 * ((i * 7) % 5) as f64 - 0.02;
                pt(r * phi.cos(), r * phi.sin(), polar_point_covariance(r, phi, 0.01, 1e-3))
            })
            .collect();
        let idx: Vec<usize> = (3..37).collect();
        let mut m = Moments::default();
        idx.iter().for_each(|&i| m.add(&pts[i].point));
        let (a, na) = fit_line_from_moments(&pts, &idx, &m).unwrap();
        let (b, nb) = fit_line_with_normal(&pts, &idx).unwrap();
        // Raw sums of coordinates of ~4 m against residuals of ~1 cm: 1e-12 of relative precision.
        assert!((a.line.rho - b.line.rho).abs() < 1e-10 && (a.line.alpha - b.line.alpha).abs() < 1e-10);
        assert!(jacobians_agree(&a.cov, &b.cov, 1e-18, 1e-9), "{}\n{}", a.cov, b.cov);
        assert!((na.0 - nb.0).abs() < 1e-10 && (na.1 - nb.1).abs() < 1e-10);
        assert!((na.0 - b.line.alpha.cos()).abs() < 1e-12 && (na.1 - b.line.alpha.sin()).abs() < 1e-12);
        // Moments of other points fall back to the two-pass fit.
        assert_eq!(fit_line_from_moments(&pts, &idx[1..], &m).unwrap().0, fit_line(&pts, &idx[1..]).unwrap());
    }

    #[test]
    fn moments_line_matches_the_batch_fit() {
        let c = Matrix2::identity() * 1e-4;
        let pts: Vec<_> =
            (0..8).map(|i| pt(1.0 + 0.1 * i as f64, 2.0 - 0.05 * i as f64 + 0.003 * (i % 3) as f64, c)).collect();
        let mut m = Moments::default();
        for p in &pts {
            m.add(&p.point);
        }
        let idx: Vec<usize> = (0..8).collect();
        let (a, b) = (m.line().unwrap(), fit_line(&pts, &idx).unwrap().line);
        assert!((a.rho - b.rho).abs() < 1e-9 && (a.alpha - b.alpha).abs() < 1e-9);
        let (c, s, d) = m.normal().unwrap();
        let signed = if d >= 0.0 { 1.0 } else { -1.0 };
        assert!((c * signed - a.alpha.cos()).abs() < 1e-9 && (s * signed - a.alpha.sin()).abs() < 1e-9);
        assert!((d.abs() - a.rho).abs() < 1e-9);
    }

    #[test]
    fn closed_form_covariance_equals_the_jacobian_sandwich_with_full_point_covariances() {
        // Seven points near a tilted line with correlated, unequal point covariances: the
        // closed-form sums must equal J·blockdiag(Cᵢ)·Jᵀ with J from central differences.
        let base: Vec<(f64, f64)> =
            (0..7).map(|i| (1.5 + 0.3 * i as f64, -2.0 + 0.2 * i as f64 + 0.01 * ((i * 7) % 3) as f64)).collect();
        let covs: Vec<Matrix2<f64>> = (0..7)
            .map(|i| {
                let a = 1e-4 * (1.0 + i as f64);
                let b = 3e-5 * (2.0 + (i % 3) as f64);
                let r = 0.5 * (a * b).sqrt() * if i % 2 == 0 { 1.0 } else { -1.0 };
                Matrix2::new(a, r, r, b)
            })
            .collect();
        let f = |v: &SVector<f64, 14>| {
            let pts: Vec<_> = (0..7).map(|i| pt(v[2 * i], v[2 * i + 1], Matrix2::zeros())).collect();
            let l = fit_line(&pts, &[0, 1, 2, 3, 4, 5, 6]).unwrap().line;
            Vector2::new(l.rho, l.alpha)
        };
        let x0 = SVector::<f64, 14>::from_iterator(base.iter().flat_map(|p| [p.0, p.1]));
        let jn: SMatrix<f64, 2, 14> = numerical_jacobian(f, &x0, 1e-6, &[1]);
        let mut expected = Matrix2::zeros();
        for (i, c) in covs.iter().enumerate() {
            let j = jn.fixed_view::<2, 2>(0, 2 * i);
            expected += j * c * j.transpose();
        }
        let pts: Vec<_> = (0..7).map(|i| pt(base[i].0, base[i].1, covs[i])).collect();
        let cov = fit_line(&pts, &[0, 1, 2, 3, 4, 5, 6]).unwrap().cov;
        // Central differences at h = 1e-6 are good to about 1e-9 relative; entries are ~1e-5.
        assert!(jacobians_agree(&cov, &expected, 1e-15, 1e-6), "{cov}\n{expected}");
    }

    /// 9 points along a 1.6 m wall through (3, −1) in direction `tilt`, off it by ±4 mm, and their moments.
    fn tilted_wall(tilt: f64) -> (Vec<Point2>, Moments) {
        let (dx, dy) = (tilt.cos(), tilt.sin());
        let points: Vec<Point2> = (0..9)
            .map(|i| {
                let (s, e) = (i as f64 * 0.2, 0.004 * ((i * 5) % 3) as f64 - 0.004);
                Point2::new(3.0 + s * dx - e * dy, -1.0 + s * dy + e * dx)
            })
            .collect();
        let mut m = Moments::default();
        points.iter().for_each(|p| m.add(p));
        (points, m)
    }

    #[test]
    fn the_division_free_distance_test_agrees_with_the_normal() {
        for tilt in [0.0, 0.3, 1.2, std::f64::consts::FRAC_PI_2, 2.5, -0.7] {
            let (_, m) = tilted_wall(tilt);
            let (nx, ny, d) = m.normal().unwrap();
            let test = m.distance_test().unwrap();
            for k in 0..200 {
                let q = Point2::new(2.0 + 0.013 * k as f64, -2.0 + 0.011 * k as f64);
                let dist = (nx * q.x + ny * q.y - d).abs();
                // Away from the boundary (1e-9 m) both tests give the same answer.
                if (dist - 0.05).abs() > 1e-9 {
                    assert_eq!(test(&q, 0.05), dist <= 0.05, "tilt {tilt} q {q}");
                }
            }
        }
    }

    #[test]
    fn the_trigonometry_free_normal_is_the_line_normal_in_every_direction() {
        // Every direction of the wall, including the branches den < 0 with num < 0, = 0, > 0.
        for k in 0..72 {
            let (pts, m) = tilted_wall(k as f64 * 5f64.to_radians());
            let (nx, ny, d) = m.normal().unwrap();
            let l = m.line().unwrap();
            let sign = (nx * l.alpha.cos() + ny * l.alpha.sin()).signum();
            assert!((nx - sign * l.alpha.cos()).abs() < 1e-9 && (ny - sign * l.alpha.sin()).abs() < 1e-9, "tilt {k}");
            assert!((d - sign * l.rho).abs() < 1e-9 && (nx * nx + ny * ny - 1.0).abs() < 1e-12);
            // The orientation is (cos α, sin α) with α = ½ atan2(·) in (−π/2, π/2].
            assert!(nx > -1e-12 && (nx > 1e-9 || ny > 0.0), "tilt {k}: {nx} {ny}");
            let TlsLine { c: sx, s: sy, d: sd, mx, my, across, .. } = m.tls().unwrap();
            assert_eq!((sx, sy, sd), (nx, ny, d));
            let sq: f64 = pts.iter().map(|p| (nx * p.x + ny * p.y - d).powi(2)).sum();
            // `across` cancels (S_xx + S_yy − h) of size ~1e3: good to ~1e-13 here.
            assert!((across - sq).abs() < 1e-10, "tilt {k}: {across} vs {sq}");
            let (ex, ey, _) = m.spread();
            assert!((mx - ex).abs() < 1e-12 && (my - ey).abs() < 1e-12);
        }
    }

    #[test]
    fn moments_of_duplicates_have_no_line() {
        let mut dup = Moments::default();
        (0..3).for_each(|_| dup.add(&Point2::new(1.0, 1.0)));
        assert!(dup.distance_test().is_none() && dup.normal().is_none());
    }

    #[test]
    fn the_robust_tls_fit_and_the_laser_fit_are_one_fit_to_the_bit() {
        // One closed-form TLS line: `robust::fit_line_tls` (the RANSAC line refit) and the laser
        // fit with covariance give the same (ρ, α), bit for bit, in every direction and far
        // from the origin (before, the robust one was a separate eigen-decomposition).
        for k in 0..36 {
            let (pts, _) = tilted_wall(k as f64 * 10f64.to_radians());
            let far: Vec<Point2> = pts.iter().map(|p| Point2::new(p.x + 250.0, p.y - 80.0)).collect();
            for set in [pts, far] {
                let idx: Vec<usize> = (0..set.len()).collect();
                let scan: Vec<_> = set.iter().map(|p| pt(p.x, p.y, Matrix2::identity() * 1e-4)).collect();
                let a = sensorkit_robust::fit_line_tls(&set, &idx).unwrap();
                let b = fit_line(&scan, &idx).unwrap().line;
                assert_eq!((a.rho.to_bits(), a.alpha.to_bits()), (b.rho.to_bits(), b.alpha.to_bits()), "tilt {k}");
            }
        }
    }
}
