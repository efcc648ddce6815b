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

use crate::geometry::{Line2, Point2};
use crate::laser::scan::ScanPoint;
use nalgebra::{Matrix2, Vector2};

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

/// Running sums of points for constant-time line updates (incremental methods, merge tests).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Moments {
    /// Number of points.
    pub n: f64,
    sx: f64,
    sy: f64,
    sxx: f64,
    syy: f64,
    sxy: f64,
}

impl Moments {
    /// Adds a point.
    pub fn add(&mut self, p: &Point2) {
        self.n += 1.0;
        self.sx += p.x;
        self.sy += p.y;
        self.sxx += p.x * p.x;
        self.syy += p.y * p.y;
        self.sxy += p.x * p.y;
    }

    /// The unit normal `n` and offset `c = n·centroid` of the TLS line, without trigonometry
    /// (half-angle formulas), so that `|n·p − c|` is the distance of `p`; `None` as for
    /// [`Moments::line`]. The normal is not flipped to make `c ≥ 0`.
    pub fn normal(&self) -> Option<(f64, f64, f64)> {
        if self.n < 2.0 {
            return None;
        }
        let (mx, my) = (self.sx / self.n, self.sy / self.n);
        let cxx = self.sxx - self.n * mx * mx;
        let cyy = self.syy - self.n * my * my;
        let cxy = self.sxy - self.n * mx * my;
        let (num, den) = (-2.0 * cxy, cyy - cxx);
        let h = num.hypot(den);
        if !(h > 1e-12 * (cxx + cyy).max(1e-300)) || !h.is_finite() {
            return None;
        }
        // α = ½ atan2(num, den): cos α = √((1 + den/h)/2), sin α = sign(num) √((1 − den/h)/2).
        let c2 = den / h;
        let c = (0.5 * (1.0 + c2)).max(0.0).sqrt();
        let s = (0.5 * (1.0 - c2)).max(0.0).sqrt().copysign(if num == 0.0 { 1.0 } else { num });
        Some((c, s, c * mx + s * my))
    }

    /// The moments of the points in `self` but not in `earlier` (prefix sums: `self` holds
    /// the points `0..j` and `earlier` the points `0..i`, `i ≤ j`).
    pub fn minus(&self, earlier: &Moments) -> Moments {
        Moments {
            n: self.n - earlier.n,
            sx: self.sx - earlier.sx,
            sy: self.sy - earlier.sy,
            sxx: self.sxx - earlier.sxx,
            syy: self.syy - earlier.syy,
            sxy: self.sxy - earlier.sxy,
        }
    }

    /// Removes a point added before.
    pub fn remove(&mut self, p: &Point2) {
        self.n -= 1.0;
        self.sx -= p.x;
        self.sy -= p.y;
        self.sxx -= p.x * p.x;
        self.syy -= p.y * p.y;
        self.sxy -= p.x * p.y;
    }

    /// The centroid and the scatter `Σ (pᵢ − c)²` along the line (the larger eigenvalue).
    pub fn spread(&self) -> (f64, f64, f64) {
        let (mx, my) = (self.sx / self.n, self.sy / self.n);
        let cxx = self.sxx - self.n * mx * mx;
        let cyy = self.syy - self.n * my * my;
        let cxy = self.sxy - self.n * mx * my;
        (mx, my, 0.5 * (cxx + cyy + (2.0 * cxy).hypot(cyy - cxx)))
    }

    /// The TLS line of the points so far, or `None` for fewer than two distinct points.
    pub fn line(&self) -> Option<Line2> {
        if self.n < 2.0 {
            return None;
        }
        let (mx, my) = (self.sx / self.n, self.sy / self.n);
        let cxx = self.sxx - self.n * mx * mx;
        let cyy = self.syy - self.n * my * my;
        let cxy = self.sxy - self.n * mx * my;
        line_from_central(mx, my, cxx, cyy, cxy).map(|(l, _)| l)
    }
}

/// The TLS line from the centroid and central second moments, with the eigenvalue gap.
fn line_from_central(mx: f64, my: f64, cxx: f64, cyy: f64, cxy: f64) -> Option<(Line2, f64)> {
    let gap = (2.0 * cxy).hypot(cyy - cxx);
    // Isotropic or empty scatter has no direction: all duplicates, a single point.
    if !(gap > 1e-12 * (cxx + cyy).max(1e-300)) || !gap.is_finite() {
        return None;
    }
    let alpha = 0.5 * (-2.0 * cxy).atan2(cyy - cxx);
    Some((Line2::new(mx * alpha.cos() + my * alpha.sin(), alpha), gap))
}

/// Fits a line to the points `pts[i]` for `i` in `indices`, with the covariance of (ρ, α).
/// `None` when the points do not define a direction (fewer than two distinct points).
pub fn fit_line(pts: &[ScanPoint], indices: &[usize]) -> Option<LineFit> {
    if indices.len() < 2 {
        return None;
    }
    let n = indices.len() as f64;
    let (mut mx, mut my) = (0.0, 0.0);
    for &i in indices {
        mx += pts[i].point.x;
        my += pts[i].point.y;
    }
    mx /= n;
    my /= n;
    let (mut cxx, mut cyy, mut cxy) = (0.0, 0.0, 0.0);
    for &i in indices {
        let (dx, dy) = (pts[i].point.x - mx, pts[i].point.y - my);
        cxx += dx * dx;
        cyy += dy * dy;
        cxy += dx * dy;
    }
    let (line, gap) = line_from_central(mx, my, cxx, cyy, cxy)?;
    // Derivatives for the unflipped normal (cos α0, sin α0) with ρ0 = n·c; Line2::new may have
    // flipped it, which only negates ∂ρ.
    let alpha0 = 0.5 * (-2.0 * cxy).atan2(cyy - cxx);
    let nrm = Vector2::new(alpha0.cos(), alpha0.sin());
    let tan = Vector2::new(-nrm.y, nrm.x);
    let rho0 = nrm.x * mx + nrm.y * my;
    let sign = if rho0 < 0.0 { -1.0 } else { 1.0 };
    let tc = tan.x * mx + tan.y * my;
    let mut cov = Matrix2::zeros();
    let (mut max_res, mut sq) = (0.0f64, 0.0);
    for &i in indices {
        let q = Vector2::new(pts[i].point.x - mx, pts[i].point.y - my);
        let (d, u) = (nrm.dot(&q), tan.dot(&q));
        max_res = max_res.max(d.abs());
        sq += d * d;
        let da = -(tan * d + nrm * u) / gap;
        let dr = (nrm / n + da * tc) * sign;
        let j = Matrix2::new(dr.x, dr.y, da.x, da.y);
        cov += j * pts[i].cov * j.transpose();
    }
    let cov = 0.5 * (cov + cov.transpose());
    Some(LineFit { line, cov, max_residual: max_res, rms_residual: (sq / n).sqrt() })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laser::scan::polar_point_covariance;
    use crate::numdiff::{jacobians_agree, numerical_jacobian};
    use nalgebra::{SMatrix, SVector};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};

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
            samples.push(Vector2::new(f.line.rho - 3.0, crate::angle::wrap_angle(f.line.alpha)));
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
}
