//! The 2D line estimator: two-point hypotheses, total-least-squares refit; the one closed-form
//! TLS line of the library ([`LineMoments`]).

use super::estimator::Estimator;
use sensorkit_core::geometry::{Line2, Point2};

/// RANSAC estimator of a [`Line2`] from 2D points; the residual is the perpendicular distance.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LineEstimator;

/// The total-least-squares line through `points[indices[i]]` ([`LineMoments`] about the first
/// point): through the centroid, with the normal along the scatter's smallest principal axis.
///
/// `None` with fewer than two distinct points.
pub fn fit_line_tls(points: &[Point2], indices: &[usize]) -> Option<Line2> {
    let o = points[*indices.first()?];
    let m = LineMoments::about(o, indices.iter().map(|&i| &points[i]));
    if m.n < 2.0 {
        return None;
    }
    let (ox, oy, cxx, cyy, cxy) = m.central();
    tls_from_central((o.x + ox, o.y + oy), (cxx, cyy, cxy)).map(|t| t.line())
}

/// Running sums of points for constant-time line updates, and the closed-form
/// total-least-squares line they define: the one TLS line fit of the library (the laser
/// extractors, their covariance fit, the Hough local normals and [`fit_line_tls`] use it).
///
/// ```text
/// S = Σ (pᵢ − c)(pᵢ − c)ᵀ,  α = ½ atan2(−2 S_xy, S_yy − S_xx),  ρ = (cos α, sin α)·c
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LineMoments {
    /// Number of points.
    pub n: f64,
    sx: f64,
    sy: f64,
    sxx: f64,
    syy: f64,
    sxy: f64,
}

/// The TLS line of some moments, from [`LineMoments::tls`].
#[derive(Debug, Clone, Copy)]
pub struct TlsLine {
    /// Unit normal `(c, s) = (cos α, sin α)`, α as in [`LineMoments::normal`].
    pub c: f64,
    /// See `c`.
    pub s: f64,
    /// Offset: `c·mx + s·my`.
    pub d: f64,
    /// Centroid.
    pub mx: f64,
    /// See `mx`.
    pub my: f64,
    /// Scatter along the line `Σ (t·(pᵢ − m))²` (the larger eigenvalue).
    pub along: f64,
    /// Scatter across the line `Σ dᵢ²` (the smaller eigenvalue).
    pub across: f64,
}

/// True when the central moments define a direction: not isotropic, not empty, finite.
#[inline]
pub fn has_direction(cxx: f64, cyy: f64, gap: f64) -> bool {
    gap > 1e-12 * (cxx + cyy).max(1e-300) && gap.is_finite()
}

impl LineMoments {
    /// The moments of `points` taken about `origin` (the points minus `origin`), so that far
    /// points lose no precision: the line they give is in coordinates relative to `origin`.
    pub fn about<'a>(origin: Point2, points: impl IntoIterator<Item = &'a Point2>) -> Self {
        let mut m = LineMoments::default();
        for p in points {
            m.add(&Point2::new(p.x - origin.x, p.y - origin.y));
        }
        m
    }

    /// Adds a point.
    #[inline]
    pub fn add(&mut self, p: &Point2) {
        self.n += 1.0;
        self.sx += p.x;
        self.sy += p.y;
        self.sxx += p.x * p.x;
        self.syy += p.y * p.y;
        self.sxy += p.x * p.y;
    }

    /// The unit normal `n` and offset `c = n·centroid` of the TLS line, without trigonometry,
    /// so that `|n·p − c|` is the distance of `p`; `None` as for [`LineMoments::line`]. The normal
    /// is `(cos α, sin α)` with `α = ½ atan2(−2 S_xy, S_yy − S_xx)` (not flipped to make `c ≥ 0`).
    #[inline]
    pub fn normal(&self) -> Option<(f64, f64, f64)> {
        self.tls().map(|l| (l.c, l.s, l.d))
    }

    /// [`LineMoments::normal`] and [`LineMoments::spread`] at once, with the scatter across the line,
    /// from the moments scaled by N, with two square roots and one division:
    ///
    /// ```text
    /// S_xx = N Σx² − (Σx)²  (and S_yy, S_xy, all N × the central moments),  num = −2 S_xy,  den = S_yy − S_xx
    /// h = √(num² + den²),  v = (h + den, num) when den ≥ 0, else sign(num) (num, h − den)
    /// ```
    /// `v` is `2h cos α (cos α, sin α)` or `2h |sin α| (cos α, sin α)`, a positive multiple of the
    /// normal that is never small; `n = v / |v|`, `c = v·Σp / (N |v|)`.
    #[inline]
    pub fn tls(&self) -> Option<TlsLine> {
        let (cxx, cyy, num, den, h) = self.scaled_moments()?;
        let n = self.n;
        let (vx, vy) = if den >= 0.0 {
            (h + den, num)
        } else if num < 0.0 {
            (-num, den - h)
        } else {
            (num, h - den)
        };
        let norm = (vx * vx + vy * vy).sqrt();
        let k = 1.0 / (norm * n);
        let inv_n = norm * k;
        Some(TlsLine {
            c: vx * n * k,
            s: vy * n * k,
            d: (vx * self.sx + vy * self.sy) * k,
            mx: self.sx * inv_n,
            my: self.sy * inv_n,
            along: 0.5 * (cxx + cyy + h) * inv_n,
            across: 0.5 * (cxx + cyy - h) * inv_n,
        })
    }

    /// The moments scaled by N, `(S_xx, S_yy, num, den, h)` of [`LineMoments::tls`], or `None` with fewer
    /// than 2 points or without a direction (all points the same).
    #[inline]
    fn scaled_moments(&self) -> Option<(f64, f64, f64, f64, f64)> {
        if self.n < 2.0 {
            return None;
        }
        let n = self.n;
        let cxx = n * self.sxx - self.sx * self.sx;
        let cyy = n * self.syy - self.sy * self.sy;
        let cxy = n * self.sxy - self.sx * self.sy;
        let (num, den) = (-2.0 * cxy, cyy - cxx);
        let h = (num * num + den * den).sqrt();
        has_direction(cxx, cyy, h).then_some((cxx, cyy, num, den, h))
    }

    /// The centroid and the central second moments `(mx, my, cxx, cyy, cxy)`; needs `n > 0`.
    #[inline]
    pub fn central(&self) -> (f64, f64, f64, f64, f64) {
        let (mx, my) = (self.sx / self.n, self.sy / self.n);
        (mx, my, self.sxx - self.n * mx * mx, self.syy - self.n * my * my, self.sxy - self.n * mx * my)
    }

    /// A division-free distance test against the TLS line of the points so far: `Some(t)`, where
    /// `t(p, thr)` is true when `p` lies within `thr` of the line; `None` as for
    /// [`LineMoments::normal`]. It is the test `|n·p − c| ≤ thr` of [`LineMoments::normal`], with the
    /// moments scaled by N and the normal left unnormalised:
    ///
    /// ```text
    /// S_xx = N Σx² − (Σx)²  (and S_yy, S_xy),  num = −2 S_xy,  den = S_yy − S_xx,  h = √(num² + den²)
    /// v = (h + den, num) when den ≥ 0, else (num, h − den)      (both are multiples of n)
    /// e = v·(N p − Σp),   |n·p − c| ≤ thr  ⇔  e² ≤ thr² N² |v|²
    /// ```
    #[inline]
    pub fn distance_test(&self) -> Option<impl Fn(&Point2, f64) -> bool> {
        let (_, _, num, den, h) = self.scaled_moments()?;
        let n = self.n;
        let (vx, vy) = if den >= 0.0 { (h + den, num) } else { (num, h - den) };
        let scale = n * n * (vx * vx + vy * vy);
        let (sx, sy) = (self.sx, self.sy);
        Some(move |p: &Point2, thr: f64| {
            let e = vx * (n * p.x - sx) + vy * (n * p.y - sy);
            e * e <= thr * thr * scale
        })
    }

    /// The moments of the points in `self` but not in `earlier` (prefix sums: `self` holds
    /// the points `0..j` and `earlier` the points `0..i`, `i ≤ j`).
    pub fn minus(&self, earlier: &LineMoments) -> LineMoments {
        LineMoments {
            n: self.n - earlier.n,
            sx: self.sx - earlier.sx,
            sy: self.sy - earlier.sy,
            sxx: self.sxx - earlier.sxx,
            syy: self.syy - earlier.syy,
            sxy: self.sxy - earlier.sxy,
        }
    }

    /// Removes a point added before.
    #[inline]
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
        let (mx, my, cxx, cyy, cxy) = self.central();
        (mx, my, 0.5 * (cxx + cyy + (4.0 * cxy * cxy + (cyy - cxx) * (cyy - cxx)).sqrt()))
    }

    /// The TLS line of the points so far, or `None` for fewer than two distinct points.
    pub fn line(&self) -> Option<Line2> {
        if self.n < 2.0 {
            return None;
        }
        let (mx, my, cxx, cyy, cxy) = self.central();
        tls_from_central((mx, my), (cxx, cyy, cxy)).map(|t| t.line())
    }
}

/// The TLS line of a centroid and central second moments, before ρ is made non-negative.
#[derive(Debug, Clone, Copy)]
pub struct CentralTls {
    /// `α0 = ½ atan2(−2 S_xy, S_yy − S_xx)`.
    pub alpha0: f64,
    /// `cos α0`.
    pub c: f64,
    /// `sin α0`.
    pub s: f64,
    /// `ρ0 = (cos α0, sin α0)·c` (may be negative).
    pub rho0: f64,
    /// The eigenvalue gap `√((2 S_xy)² + (S_yy − S_xx)²)`.
    pub gap: f64,
}

impl CentralTls {
    /// The line, with ρ ≥ 0.
    pub fn line(&self) -> Line2 {
        Line2::new(self.rho0, self.alpha0)
    }
}

/// The closed-form TLS line through centroid `(mx, my)` with central moments
/// `(S_xx, S_yy, S_xy)`, or `None` without a direction (isotropic, empty or not finite).
pub fn tls_from_central((mx, my): (f64, f64), (cxx, cyy, cxy): (f64, f64, f64)) -> Option<CentralTls> {
    let (num, den) = (-2.0 * cxy, cyy - cxx);
    let gap = (num * num + den * den).sqrt();
    if !has_direction(cxx, cyy, gap) {
        return None;
    }
    let alpha0 = 0.5 * num.atan2(den);
    let (s, c) = alpha0.sin_cos();
    Some(CentralTls { alpha0, c, s, rho0: c * mx + s * my, gap })
}

impl Estimator for LineEstimator {
    type Point = Point2;
    type Model = Line2;

    fn sample_size(&self) -> usize {
        2
    }

    fn fit_minimal(&self, points: &[Point2], sample: &[usize], models: &mut Vec<Line2>) {
        models.extend(Line2::from_points(&points[sample[0]], &points[sample[1]]));
    }

    fn residual(&self, model: &Line2, point: &Point2) -> f64 {
        model.signed_distance(point)
    }

    fn refit(&self, points: &[Point2], inliers: &[usize]) -> Option<Line2> {
        fit_line_tls(points, inliers)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tls_line_through_points_on_a_slanted_line_is_exact() {
        // x cos(0.3) + y sin(0.3) = 2, sampled along its direction.
        let (c, s) = (0.3f64.cos(), 0.3f64.sin());
        let pts: Vec<Point2> = (0..10).map(|i| Point2::new(2.0 * c - s * i as f64, 2.0 * s + c * i as f64)).collect();
        let idx: Vec<usize> = (0..10).collect();
        let line = fit_line_tls(&pts, &idx).unwrap();
        assert!((line.rho - 2.0).abs() < 1e-12 && (line.alpha - 0.3).abs() < 1e-12, "{line:?}");
        assert!(fit_line_tls(&[Point2::new(1.0, 1.0), Point2::new(1.0, 1.0)], &[0, 1]).is_none());
    }
}
