//! Least-squares features from the returns that support a Hough peak.
//!
//! The peak only says which cell; the returns say more. A corner p is at range r_i from every
//! supporting sensor s_i, and a wall (ρ, α) is tangent to every supporting arc:
//!
//! ```text
//! corner:  min_p   Σ (|p − s_i| − r_i)²               (Gauss–Newton from the peak cell)
//! wall:    min_ρ,α Σ (s_i·u(α) + r_i − ρ)²,  u(α) = (cos α, sin α)
//!          ρ(α) = mean(s_i·u(α) + r_i), α by a fine search around the peak cell
//! cov = σ̂² (JᵀJ)⁻¹,  σ̂² = max(Σ e² / (n − 2), σ_r²)
//! ```
//!
//! Both are in the frame of the grid (the window's first pose).

use nalgebra::{Matrix2, Vector2};

/// Gauss–Newton iterations of the corner fit (it converges in two or three from the cell).
const POINT_ITERATIONS: usize = 8;

/// Steps of the α search over the searched interval.
const ALPHA_STEPS: usize = 200;

/// The corner closest (in range) to every `(s_i, r_i)`, from `start`, with its covariance;
/// `None` when the geometry does not fix it (all sensors in one direction, fewer than 2).
pub fn fit_corner(
    returns: &[(Vector2<f64>, f64)],
    start: Vector2<f64>,
    sigma: f64,
) -> Option<(Vector2<f64>, Matrix2<f64>)> {
    if returns.len() < 2 {
        return None;
    }
    let mut p = start;
    let mut info = Matrix2::zeros();
    for _ in 0..POINT_ITERATIONS {
        let (mut jtj, mut jte) = (Matrix2::zeros(), Vector2::zeros());
        for (s, r) in returns {
            let d = p - s;
            let n = d.norm();
            if !(n > 0.0) {
                return None;
            }
            let j = d / n;
            jtj += j * j.transpose();
            jte += j * (n - r);
        }
        let step = jtj.try_inverse()? * jte;
        p -= step;
        info = jtj;
        if step.norm() < 1e-9 {
            break;
        }
    }
    let sse: f64 = returns.iter().map(|(s, r)| ((p - s).norm() - r).powi(2)).sum();
    let cov = info.try_inverse()? * residual_variance(sse, returns.len(), sigma);
    (cov[(0, 0)] < 1.0 && cov[(1, 1)] < 1.0 && p.iter().all(|v| v.is_finite())).then_some((p, cov))
}

fn residual_variance(sse: f64, n: usize, sigma: f64) -> f64 {
    let dof = n.saturating_sub(2).max(1) as f64;
    (sse / dof).max(sigma * sigma)
}

/// The wall tangent to every arc `(s_i, r_i)`, with α searched in `alpha0 ± half_width`;
/// returns (ρ, α) (ρ may come out negative; the caller normalizes) and its covariance.
pub fn fit_wall(
    returns: &[(Vector2<f64>, f64)],
    alpha0: f64,
    half_width: f64,
    sigma: f64,
) -> Option<(Vector2<f64>, Matrix2<f64>)> {
    if returns.is_empty() {
        return None;
    }
    let n = returns.len() as f64;
    let cost = |a: f64| {
        let u = Vector2::new(a.cos(), a.sin());
        let vals = returns.iter().map(|(s, r)| s.dot(&u) + r);
        let mean = vals.clone().sum::<f64>() / n;
        (vals.map(|v| (v - mean).powi(2)).sum::<f64>(), mean)
    };
    let mut best = (f64::INFINITY, 0.0, alpha0);
    for k in 0..=ALPHA_STEPS {
        let a = alpha0 - half_width + 2.0 * half_width * k as f64 / ALPHA_STEPS as f64;
        let (c, rho) = cost(a);
        if c < best.0 {
            best = (c, rho, a);
        }
    }
    let (sse, rho, alpha) = best;
    // J_i = ∂e_i/∂(ρ, α) = (−1, s_i·u'(α)).
    let up = Vector2::new(-alpha.sin(), alpha.cos());
    let mut jtj = Matrix2::zeros();
    for (s, _) in returns {
        let j = Vector2::new(-1.0, s.dot(&up));
        jtj += j * j.transpose();
    }
    let var = residual_variance(sse, returns.len(), sigma);
    let cov = jtj.try_inverse().map(|i| i * var)?;
    (cov[(1, 1)] < 0.1 && rho.is_finite()).then_some((Vector2::new(rho, alpha), cov))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_arcs_through_a_corner_give_the_corner() {
        let c = Vector2::new(2.0, 1.0);
        let sensors = [Vector2::new(0.0, 0.0), Vector2::new(0.5, 0.0), Vector2::new(1.0, -0.2)];
        let rets: Vec<_> = sensors.iter().map(|s| (*s, (c - s).norm())).collect();
        let (p, cov) = fit_corner(&rets, Vector2::new(2.04, 0.97), 0.01).unwrap();
        assert!((p - c).norm() < 1e-9, "{p}");
        assert!(cov[(0, 0)] > 0.0 && cov[(1, 1)] > 0.0);
        // One direction only: two sensors at the same place cannot fix the bearing.
        let same = vec![(Vector2::zeros(), 1.0), (Vector2::zeros(), 1.0)];
        assert!(fit_corner(&same, Vector2::new(1.0, 0.0), 0.01).is_none());
    }

    #[test]
    fn arcs_tangent_to_a_wall_give_the_wall() {
        // The wall y = 3 (ρ = 3, α = 90°) from sensors along y = 1 and y = 0.5.
        let sensors = [Vector2::new(0.0, 1.0), Vector2::new(1.0, 1.0), Vector2::new(2.0, 0.5), Vector2::new(3.0, 1.0)];
        let rets: Vec<_> = sensors.iter().map(|s| (*s, 3.0 - s.y)).collect();
        let (l, cov) = fit_wall(&rets, 1.55, 0.05, 0.01).unwrap();
        assert!((l.x - 3.0).abs() < 1e-3 && (l.y - std::f64::consts::FRAC_PI_2).abs() < 1e-3, "{l}");
        assert!(cov[(0, 0)] > 0.0);
    }
}
