//! Line regression (Arras & Siegwart 1997): a TLS line is fitted to every window of `window`
//! consecutive points; consecutive windows whose lines agree in (ρ, α) — within a χ² gate of
//! the window fit's uncertainty — form one cluster, and the points of a cluster's windows
//! support one line. A point shared by two clusters goes to the line it is nearer to.

use super::fit::{Moments, TlsLine};
use super::prepare::Prepared;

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

/// A window fit: the line as a unit normal and offset (c, s, d), and the approximate variances
/// of its offset and angle for a perpendicular σ, as the gate uses them without division:
/// `var_ρ = rho_den / rho_num`, `var_α = 1 / w_alpha`.
struct Window {
    start: usize,
    line: (f64, f64, f64),
    ok: bool,
    rho_num: f64,
    rho_den: f64,
    w_alpha: f64,
}

/// The candidate point sets of line regression.
pub fn candidates(prep: &Prepared, method: &RegressionParams) -> Vec<Vec<usize>> {
    let pts = &prep.points;
    let thr = prep.threshold;
    // Perpendicular σ implied by the threshold (threshold ≈ 3σ⊥ at the defaults).
    let sigma = thr / 3.0;
    let w = method.window.max(3);
    let (sigma2, wf) = (sigma * sigma, w as f64);
    let inv_sigma2 = 1.0 / sigma2;
    let mut clusters: Vec<(usize, usize, (f64, f64, f64))> = Vec::new();
    let mut windows: Vec<Window> = Vec::new();
    for cluster in &prep.clusters {
        if cluster.len() < w {
            continue;
        }
        windows.clear();
        let mut m = Moments::default();
        pts[cluster.start..cluster.start + w - 1].iter().for_each(|p| m.add(&p.point));
        for s in cluster.start..=cluster.end - w {
            m.add(&pts[s + w - 1].point);
            let win = &pts[s..s + w];
            windows.push(match m.tls() {
                Some(TlsLine { c, s: sn, d, mx, my, along, across }) => {
                    // Every residual is at most √(Σ dᵢ²): a window whose squared residuals sum to
                    // half the squared threshold fits without looking at its points.
                    let ok = across <= 0.5 * thr * thr
                        || win.iter().all(|p| (c * p.point.x + sn * p.point.y - d).abs() <= thr);
                    // var_α = σ² / along, var_ρ = σ² / w + (t·c)² var_α = σ² (along + w (t·c)²) / (w along).
                    let along = along.max(1e-12);
                    let tc = -sn * mx + c * my;
                    Window {
                        start: s,
                        line: (c, sn, d),
                        ok,
                        rho_num: wf * along,
                        rho_den: sigma2 * (along + wf * tc * tc),
                        w_alpha: along * inv_sigma2,
                    }
                }
                None => Window { start: s, line: (1.0, 0.0, 0.0), ok: false, rho_num: 0.0, rho_den: 0.0, w_alpha: 0.0 },
            });
            m.remove(&pts[s].point);
        }
        // Clusters of consecutive good windows that agree with the cluster's line, refreshed
        // from the union of its points.
        let mut i = 0;
        while i < windows.len() {
            if !windows[i].ok {
                i += 1;
                continue;
            }
            let mut cm = Moments::default();
            pts[windows[i].start..windows[i].start + w].iter().for_each(|p| cm.add(&p.point));
            let mut line = windows[i].line;
            let mut j = i + 1;
            while j < windows.len() && windows[j].ok {
                let wj = &windows[j];
                let (dr, da) = line_difference(&line, &wj.line);
                // dr² / var_ρ + dα² / var_α > gate, multiplied by rho_den > 0.
                if dr * dr * wj.rho_num + da * da * wj.w_alpha * wj.rho_den > method.gate * wj.rho_den {
                    break;
                }
                cm.add(&pts[wj.start + w - 1].point);
                line = cm.normal().unwrap_or(line);
                j += 1;
            }
            if j - i >= method.min_windows {
                clusters.push((windows[i].start, windows[j - 1].start + w, line));
            }
            i = j;
        }
    }
    let dist = |l: &(f64, f64, f64), i: usize| (l.0 * pts[i].point.x + l.1 * pts[i].point.y - l.2).abs();
    // Resolve overlaps between consecutive clusters: each shared point to the nearer line.
    let mut out: Vec<Vec<usize>> = Vec::with_capacity(clusters.len());
    for k in 0..clusters.len() {
        let (mut a, b, line) = clusters[k];
        if k > 0 {
            let (_, pb, pline) = clusters[k - 1];
            if pb > a {
                let mut cut = a;
                while cut < pb && dist(&pline, cut) <= dist(&line, cut) {
                    cut += 1;
                }
                if let Some(prev) = out.last_mut() {
                    prev.retain(|&i| i < cut);
                }
                a = cut;
            }
        }
        out.push((a..b).collect());
    }
    out
}

/// (Δρ, Δα) between two lines given as unit normals and offsets, with opposite normals
/// aligned first; Δα is the sine of the angle, enough inside the gate.
fn line_difference(a: &(f64, f64, f64), b: &(f64, f64, f64)) -> (f64, f64) {
    let flip = if a.0 * b.0 + a.1 * b.1 < 0.0 { -1.0 } else { 1.0 };
    let (bc, bs, bd) = (b.0 * flip, b.1 * flip, b.2 * flip);
    (bd - a.2, a.0 * bs - a.1 * bc)
}
