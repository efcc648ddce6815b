//! ORB (Rublee et al. 2011): oriented FAST keypoints on a pyramid with rotated BRIEF descriptors,
//! following OpenCV's `ORB_create()` defaults.
//!
//! Per pyramid level (`levels` levels, each `1/scale_factor` the size of the previous, bilinear):
//! FAST-9 corners at least `edge_threshold` pixels from the border, the best `2 n_l` by FAST
//! score re-scored by Harris (7×7 block, k = 0.04), the best `n_l` kept, where the level budgets
//! `n_l ∝ scale_factor^(−l)` sum to `max_features`. The orientation is the intensity centroid's
//! direction, `θ = atan2(m₀₁, m₁₀)` over a disc of radius `patch_size / 2`. The descriptor
//! compares 256 pixel pairs of the level image smoothed by a 7×7 Gaussian (σ = 2), the pairs
//! rotated by θ: bit i is `I(pᵢ) < I(qᵢ)`.
//!
//! The 256 pairs are drawn once from an isotropic Gaussian of σ = patch/5 clamped to the patch
//! (BRIEF's sampling G II) with a fixed seed, not OpenCV's learned table, so descriptors are not
//! bit-compatible with OpenCV's; keypoints (positions, angles, sizes) follow the same rules.

use super::fast::{fast, FastParams};
use super::filter::{gaussian_blur, GaussianParams};
use super::image::round_f32;
use super::keypoint::Keypoint;
use super::{GrayImage, Image, ImageView};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use sensorkit_core::error::{Error, Result};

/// Parameters of [`orb`], with OpenCV's defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbParams {
    /// Total keypoints over all levels (default 500).
    pub max_features: usize,
    /// Ratio between pyramid levels, > 1 (default 1.2).
    pub scale_factor: f64,
    /// Pyramid levels, ≥ 1 (default 8).
    pub levels: usize,
    /// Keypoints keep this distance from the border of their level, pixels (default 31).
    pub edge_threshold: usize,
    /// FAST threshold, 0…255 (default 20).
    pub fast_threshold: i32,
    /// Side of the oriented patch, pixels (default 31).
    pub patch_size: usize,
}

impl Default for OrbParams {
    fn default() -> Self {
        Self { max_features: 500, scale_factor: 1.2, levels: 8, edge_threshold: 31, fast_threshold: 20, patch_size: 31 }
    }
}

/// ORB keypoints (in level-0 pixels, `octave` = level) and their 256-bit descriptors.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct OrbFeatures {
    /// Keypoints, strongest (Harris) first.
    pub keypoints: Vec<Keypoint>,
    /// `descriptors[i]` describes `keypoints[i]`; bit `k` is bit `k % 8` of byte `k / 8`.
    pub descriptors: Vec<[u8; 32]>,
}

const HARRIS_BLOCK: i64 = 7;
const HARRIS_K: f32 = 0.04;
const PATTERN_SEED: u64 = 0x004b_5244;

fn check_params(p: &OrbParams) -> Result<()> {
    if !(p.scale_factor > 1.0 && p.scale_factor.is_finite()) {
        return Err(Error::invalid(format!("ORB scale factor {} must be > 1", p.scale_factor)));
    }
    if p.levels == 0 || p.levels > 32 {
        return Err(Error::invalid(format!("ORB levels {} must be 1…32", p.levels)));
    }
    if p.patch_size < 2 || p.patch_size > 255 {
        return Err(Error::invalid(format!("ORB patch size {} must be 2…255", p.patch_size)));
    }
    if !(0..=255).contains(&p.fast_threshold) {
        return Err(Error::invalid(format!("ORB FAST threshold {} must be 0…255", p.fast_threshold)));
    }
    Ok(())
}

/// ORB keypoints and descriptors of an 8-bit image.
///
/// # Errors
/// `InvalidInput` for a scale factor ≤ 1, zero levels, or an out-of-range threshold or patch.
pub fn orb(image: ImageView<'_, u8>, params: &OrbParams) -> Result<OrbFeatures> {
    check_params(params)?;
    let mut out = OrbFeatures::default();
    if image.is_empty() || params.max_features == 0 {
        return Ok(out);
    }
    let pattern = brief_pattern(params.patch_size);
    let budgets = level_budgets(params);
    let half = (params.patch_size / 2) as i64;
    let border = params.edge_threshold.max(params.patch_size / 2 + 2) as i64;
    let mut level = image.to_image();
    let mut found: Vec<(Keypoint, [u8; 32])> = Vec::new();
    for (l, &budget) in budgets.iter().enumerate() {
        if l > 0 {
            let s = params.scale_factor.powi(l as i32);
            let (w, h) = ((image.width() as f64 / s).round() as usize, (image.height() as f64 / s).round() as usize);
            if w <= 2 * border as usize || h <= 2 * border as usize {
                break;
            }
            level = resize_bilinear(level.view(), w, h);
        }
        let (w, h) = (level.width() as i64, level.height() as i64);
        if w <= 2 * border || h <= 2 * border || budget == 0 {
            continue;
        }
        let fp = FastParams { threshold: params.fast_threshold, ..FastParams::default() };
        let mut kps: Vec<Keypoint> = fast(level.view(), &fp)?
            .into_iter()
            .filter(|k| {
                let (x, y) = (k.x as i64, k.y as i64);
                x >= border && y >= border && x < w - border && y < h - border
            })
            .collect();
        // Strongest FAST first already; keep 2 n_l for the Harris re-scoring.
        kps.truncate(2 * budget);
        for k in &mut kps {
            k.score = harris_at(level.view(), k.x as i64, k.y as i64);
        }
        kps.sort_by(|a, b| b.score.total_cmp(&a.score));
        kps.truncate(budget);
        let smooth = gaussian_blur(level.view(), &GaussianParams { sigma: 2.0, ksize: 7 })?;
        let scale = params.scale_factor.powi(l as i32) as f32;
        for k in kps {
            let (x, y) = (k.x as i64, k.y as i64);
            let angle = intensity_centroid_angle(level.view(), x, y, half);
            let d = describe(&smooth, x, y, angle, &pattern);
            let kp = Keypoint {
                x: k.x * scale,
                y: k.y * scale,
                score: k.score,
                size: params.patch_size as f32 * scale,
                angle,
                octave: l as i32,
            };
            found.push((kp, d));
        }
    }
    found.sort_by(|a, b| b.0.score.total_cmp(&a.0.score));
    for (k, d) in found {
        out.keypoints.push(k);
        out.descriptors.push(d);
    }
    Ok(out)
}

/// Keypoints per level: a geometric series in `1/scale_factor` summing to `max_features`.
fn level_budgets(p: &OrbParams) -> Vec<usize> {
    let f = 1.0 / p.scale_factor;
    let mut desired = p.max_features as f64 * (1.0 - f) / (1.0 - f.powi(p.levels as i32));
    let mut out = Vec::with_capacity(p.levels);
    let mut sum = 0;
    for _ in 0..p.levels - 1 {
        let n = desired.round() as usize;
        out.push(n);
        sum += n;
        desired *= f;
    }
    out.push(p.max_features.saturating_sub(sum));
    out
}

/// Harris response at (x, y) on a 7×7 block of 3×3 Sobel gradients (OpenCV's ORB scoring).
///
/// Pixels outside the image read as 0 (keypoints lie `edge_threshold` pixels inside, so the
/// fast path over row slices is the one taken).
fn harris_at(img: ImageView<'_, u8>, x: i64, y: i64) -> f32 {
    let r = HARRIS_BLOCK / 2;
    let (w, h) = (img.width() as i64, img.height() as i64);
    let (mut a, mut b, mut c) = (0i64, 0i64, 0i64);
    if x - r > 0 && y - r > 0 && x + r + 1 < w && y + r + 1 < h {
        let x0 = (x - r - 1) as usize;
        let span = (2 * r + 3) as usize;
        for v in -r..=r {
            let yy = (y + v) as usize;
            let (up, mid, down) =
                (&img.row(yy - 1)[x0..x0 + span], &img.row(yy)[x0..x0 + span], &img.row(yy + 1)[x0..x0 + span]);
            for i in 1..span - 1 {
                let p = |row: &[u8], k: usize| i32::from(row[k]);
                let ix = (p(mid, i + 1) - p(mid, i - 1)) * 2
                    + (p(up, i + 1) - p(up, i - 1))
                    + (p(down, i + 1) - p(down, i - 1));
                let iy =
                    (p(down, i) - p(up, i)) * 2 + (p(down, i - 1) - p(up, i - 1)) + (p(down, i + 1) - p(up, i + 1));
                a += i64::from(ix * ix);
                b += i64::from(ix * iy);
                c += i64::from(iy * iy);
            }
        }
    } else {
        let px = |x: i64, y: i64| i32::from(img.get(x as usize, y as usize).unwrap_or(0));
        for v in -r..=r {
            for u in -r..=r {
                let (xx, yy) = (x + u, y + v);
                let ix = (px(xx + 1, yy) - px(xx - 1, yy)) * 2
                    + (px(xx + 1, yy - 1) - px(xx - 1, yy - 1))
                    + (px(xx + 1, yy + 1) - px(xx - 1, yy + 1));
                let iy = (px(xx, yy + 1) - px(xx, yy - 1)) * 2
                    + (px(xx - 1, yy + 1) - px(xx - 1, yy - 1))
                    + (px(xx + 1, yy + 1) - px(xx + 1, yy - 1));
                a += i64::from(ix * ix);
                b += i64::from(ix * iy);
                c += i64::from(iy * iy);
            }
        }
    }
    let s = 1.0 / (4.0 * HARRIS_BLOCK as f32 * 255.0);
    let s4 = s * s * s * s;
    let (a, b, c) = (a as f32, b as f32, c as f32);
    (a * c - b * b - HARRIS_K * (a + c) * (a + c)) * s4
}

/// `atan2(m₀₁, m₁₀)` in degrees [0, 360) over the disc of radius `half`: row `v` of the disc
/// spans `|u| ≤ ⌊√(half² − v²)⌋`, summed over a row slice.
fn intensity_centroid_angle(img: ImageView<'_, u8>, x: i64, y: i64, half: i64) -> f32 {
    let (mut m01, mut m10) = (0i64, 0i64);
    for v in -half..=half {
        let row = img.row((y + v) as usize);
        let mut reach = 0;
        while (reach + 1) * (reach + 1) + v * v <= half * half {
            reach += 1;
        }
        let span = &row[(x - reach) as usize..=(x + reach) as usize];
        let (mut sum, mut moment) = (0i64, 0i64);
        for (u, &p) in (-reach..=reach).zip(span) {
            sum += i64::from(p);
            moment += u * i64::from(p);
        }
        m10 += moment;
        m01 += v * sum;
    }
    let mut a = (m01 as f64).atan2(m10 as f64).to_degrees() as f32;
    if a < 0.0 {
        a += 360.0;
    }
    if a >= 360.0 {
        a -= 360.0;
    }
    a
}

/// 256 point pairs `(x₁, y₁, x₂, y₂)` from N(0, (patch/5)²), clamped to the patch.
fn brief_pattern(patch: usize) -> Vec<[i8; 4]> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(PATTERN_SEED);
    let sigma = patch as f64 / 5.0;
    let lim = (patch as f64 / 2.0 - 2.0).floor().max(1.0);
    // σ = patch / 5 > 0 for the validated patch sizes, so the distribution exists.
    let Ok(normal) = Normal::new(0.0, sigma) else { return Vec::new() };
    (0..256).map(|_| std::array::from_fn(|_| normal.sample(&mut rng).round().clamp(-lim, lim) as i8)).collect()
}

fn describe(smooth: &GrayImage, x: i64, y: i64, angle_deg: f32, pattern: &[[i8; 4]]) -> [u8; 32] {
    let (s, c) = angle_deg.to_radians().sin_cos();
    let at = |px: i8, py: i8| {
        let (px, py) = (f32::from(px), f32::from(py));
        let u = round_f32(px * c - py * s) as i64;
        let v = round_f32(px * s + py * c) as i64;
        smooth.get((x + u) as usize, (y + v) as usize).unwrap_or(0)
    };
    let mut d = [0u8; 32];
    for (i, p) in pattern.iter().enumerate() {
        if at(p[0], p[1]) < at(p[2], p[3]) {
            d[i / 8] |= 1 << (i % 8);
        }
    }
    d
}

/// Bilinear resize with pixel centres aligned (OpenCV's `INTER_LINEAR`), border replicated.
///
/// The column taps and weights are computed once, each row's once per row; the source
/// positions are ≥ 0, so the floor is a truncation.
fn resize_bilinear(img: ImageView<'_, u8>, w: usize, h: usize) -> Image<u8> {
    let (sw, sh) = (img.width(), img.height());
    let (fx, fy) = (sw as f32 / w as f32, sh as f32 / h as f32);
    let cols: Vec<(usize, usize, f32)> = (0..w)
        .map(|x| {
            let sx = ((x as f32 + 0.5) * fx - 0.5).max(0.0);
            let x0 = (sx as usize).min(sw - 1);
            (x0, (x0 + 1).min(sw - 1), sx - x0 as f32)
        })
        .collect();
    let mut data = Vec::with_capacity(w * h);
    for y in 0..h {
        let sy = ((y as f32 + 0.5) * fy - 0.5).max(0.0);
        let y0 = (sy as usize).min(sh - 1);
        let (y1, ay) = ((y0 + 1).min(sh - 1), sy - y0 as f32);
        let (r0, r1) = (img.row(y0), img.row(y1));
        data.extend(cols.iter().map(|&(x0, x1, ax)| {
            let top = f32::from(r0[x0]) * (1.0 - ax) + f32::from(r0[x1]) * ax;
            let bottom = f32::from(r1[x0]) * (1.0 - ax) + f32::from(r1[x1]) * ax;
            round_f32(top * (1.0 - ay) + bottom * ay) as u8
        }));
    }
    // `data` holds w × h pixels by construction.
    Image::from_vec(w, h, data).unwrap_or_else(|_| Image::new(w, h))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::matching::match_binary_descriptors;
    use rand::Rng;

    fn texture(w: usize, h: usize, seed: u64) -> GrayImage {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let cells: Vec<u8> = (0..(w / 6 + 1) * (h / 6 + 1)).map(|_| rng.random()).collect();
        GrayImage::from_fn(w, h, |x, y| cells[(y / 6) * (w / 6 + 1) + x / 6])
    }

    #[test]
    fn level_budgets_sum_to_the_feature_count() {
        let b = level_budgets(&OrbParams::default());
        assert_eq!(b.len(), 8);
        assert_eq!(b.iter().sum::<usize>(), 500);
        assert!(b.windows(2).all(|w| w[0] >= w[1]));
    }

    #[test]
    fn the_centroid_angle_points_to_the_bright_side() {
        // Brighter to the right (+x): 0°; brighter below (+y): 90°.
        let right = GrayImage::from_fn(41, 41, |x, _| (x * 5) as u8);
        assert!(intensity_centroid_angle(right.view(), 20, 20, 15).abs() < 1e-3);
        let below = GrayImage::from_fn(41, 41, |_, y| (y * 5) as u8);
        assert!((intensity_centroid_angle(below.view(), 20, 20, 15) - 90.0).abs() < 1e-3);
    }

    #[test]
    fn a_shifted_image_matches_itself_by_descriptor() {
        let img = texture(200, 160, 3);
        let shifted = GrayImage::from_fn(200, 160, |x, y| img.get((x + 7).min(199), (y + 4).min(159)).unwrap());
        let a = orb(img.view(), &OrbParams::default()).unwrap();
        let b = orb(shifted.view(), &OrbParams::default()).unwrap();
        assert!(a.keypoints.len() > 50, "{}", a.keypoints.len());
        let m = match_binary_descriptors(&a.descriptors, &b.descriptors, 0.8).unwrap();
        let good = m
            .iter()
            .filter(|m| {
                let (p, q) = (a.keypoints[m.query], b.keypoints[m.train]);
                ((p.x - 7.0 - q.x).powi(2) + (p.y - 4.0 - q.y).powi(2)).sqrt() < 2.0
            })
            .count();
        assert!(good * 10 >= m.len() * 9 && good > 30, "{good} of {} matches correct", m.len());
    }

    #[test]
    fn bad_orb_parameters_are_errors() {
        let img = texture(50, 50, 0);
        for p in [
            OrbParams { scale_factor: 1.0, ..Default::default() },
            OrbParams { levels: 0, ..Default::default() },
            OrbParams { fast_threshold: -5, ..Default::default() },
        ] {
            assert!(orb(img.view(), &p).is_err(), "{p:?}");
        }
    }
}
