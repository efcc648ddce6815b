//! Line regression (Arras & Siegwart 1997): a TLS line is fitted to every window of `window`
//! consecutive points; consecutive windows whose lines agree in (ρ, α) — within a χ² gate of
//! the window fit's uncertainty — form one cluster, and the points of a cluster's windows
//! support one line. A point shared by two clusters goes to the line it is nearer to.

use super::fit::Moments;
use super::prepare::Prepared;
use super::LineExtractionParams;
use crate::angle::angle_diff;
use crate::geometry::Line2;

/// Line-regression options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RegressionParams {
    /// Points per sliding window (≥ 3). Default 7.
    pub window: usize,
    /// χ² gate (2 degrees of freedom) between a window's line and its cluster's line.
    /// Default 9.21 (99%).
    pub gate: f64,
    /// Fewest windows in a cluster. Default 2.
    pub min_windows: usize,
}

impl Default for RegressionParams {
    fn default() -> Self {
        RegressionParams { window: 7, gate: 9.21, min_windows: 2 }
    }
}

/// A window fit: the line, and the approximate variances of ρ and α for a perpendicular σ.
struct Window {
    start: usize,
    line: Line2,
    ok: bool,
    var_rho: f64,
    var_alpha: f64,
}

/// The candidate point sets of line regression.
pub fn candidates(prep: &Prepared, params: &LineExtractionParams) -> Vec<Vec<usize>> {
    let pts = &prep.points;
    let thr = prep.threshold;
    // Perpendicular σ implied by the threshold (threshold ≈ 3σ⊥ at the defaults).
    let sigma = thr / 3.0;
    let w = params.regression.window.max(3);
    let mut clusters: Vec<(usize, usize, Line2)> = Vec::new();
    for cluster in &prep.clusters {
        if cluster.len() < w {
            continue;
        }
        let windows: Vec<Window> = (cluster.start..=cluster.end - w)
            .map(|s| {
                let mut m = Moments::default();
                for p in &pts[s..s + w] {
                    m.add(&p.point);
                }
                match m.line() {
                    Some(line) => {
                        let ok = pts[s..s + w].iter().all(|p| line.signed_distance(&p.point).abs() <= thr);
                        let (nx, ny) = (line.alpha.cos(), line.alpha.sin());
                        let (mut su, mut c) = (0.0, 0.0);
                        let cm = pts[s..s + w].iter().fold((0.0, 0.0), |acc, p| (acc.0 + p.point.x, acc.1 + p.point.y));
                        let (cx, cy) = (cm.0 / w as f64, cm.1 / w as f64);
                        for p in &pts[s..s + w] {
                            let u = -ny * (p.point.x - cx) + nx * (p.point.y - cy);
                            su += u * u;
                        }
                        c += -ny * cx + nx * cy;
                        let var_alpha = sigma * sigma / su.max(1e-12);
                        Window { start: s, line, ok, var_rho: sigma * sigma / w as f64 + c * c * var_alpha, var_alpha }
                    }
                    None => Window { start: s, line: Line2::new(0.0, 0.0), ok: false, var_rho: 0.0, var_alpha: 0.0 },
                }
            })
            .collect();
        // Clusters of consecutive good windows that agree with the cluster's first window line,
        // refreshed from the union of its points.
        let mut i = 0;
        while i < windows.len() {
            if !windows[i].ok {
                i += 1;
                continue;
            }
            let mut m = Moments::default();
            for p in &pts[windows[i].start..windows[i].start + w] {
                m.add(&p.point);
            }
            let mut line = windows[i].line;
            let mut j = i + 1;
            while j < windows.len() && windows[j].ok {
                let wj = &windows[j];
                let (dr, da) = line_difference(&line, &wj.line);
                if dr * dr / wj.var_rho + da * da / wj.var_alpha > params.regression.gate {
                    break;
                }
                m.add(&pts[wj.start + w - 1].point);
                line = m.line().unwrap_or(line);
                j += 1;
            }
            if j - i >= params.regression.min_windows {
                clusters.push((windows[i].start, windows[j - 1].start + w, line));
            }
            i = j;
        }
    }
    // Resolve overlaps between consecutive clusters: each shared point to the nearer line.
    let mut out: Vec<Vec<usize>> = Vec::with_capacity(clusters.len());
    for k in 0..clusters.len() {
        let (mut a, b, line) = clusters[k];
        if k > 0 {
            let (_, pb, pline) = clusters[k - 1];
            if pb > a {
                let prev = out.last_mut();
                let mut cut = a;
                while cut < pb
                    && pline.signed_distance(&pts[cut].point).abs() <= line.signed_distance(&pts[cut].point).abs()
                {
                    cut += 1;
                }
                if let Some(prev) = prev {
                    prev.retain(|&i| i < cut);
                }
                a = cut;
            }
        }
        out.push((a..b).collect());
    }
    out
}

/// (Δρ, Δα) between two lines, with the sign ambiguity of nearly opposite normals resolved.
fn line_difference(a: &Line2, b: &Line2) -> (f64, f64) {
    let da = angle_diff(b.alpha, a.alpha);
    if da.abs() > std::f64::consts::FRAC_PI_2 {
        // Opposite normals: the same line through (near) the origin.
        (b.rho + a.rho, angle_diff(b.alpha + std::f64::consts::PI, a.alpha))
    } else {
        (b.rho - a.rho, da)
    }
}
