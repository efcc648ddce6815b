//! `good_features_to_track`: OpenCV's `goodFeaturesToTrack` on the Harris or Shi-Tomasi response.
//!
//! The steps are OpenCV's, so that the same image gives the same corners:
//! 1. the response map `R` ([`corner_response`]);
//! 2. values not above `quality_level · max R` become 0;
//! 3. a pixel (not on the 1-pixel image border) is a candidate when its thresholded value is
//!    non-zero and equals the 3×3 maximum of the thresholded map;
//! 4. candidates are sorted by response, descending (ties: the later pixel in raster order first);
//! 5. greedily, a candidate is kept unless a kept corner lies closer than `min_distance`
//!    (squared distance `<` min_distance², looked up in a grid of `round(min_distance)` cells),
//!    until `max_corners` are kept (0 = no limit).

use super::corners::{check_response_params, corner_response, CornerMeasure, CornerResponseParams};
use super::keypoint::Keypoint;
use super::ImageView;
use sensorkit_core::error::{Error, Result};

/// Parameters of [`good_features_to_track`], with OpenCV's defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GoodFeaturesParams {
    /// Keep at most this many corners; 0 keeps all (default 1000).
    pub max_corners: usize,
    /// Minimum response as a fraction of the strongest, in [0, 1] (default 0.01).
    pub quality_level: f64,
    /// Minimum Euclidean distance between kept corners, pixels, ≥ 0 (default 10).
    pub min_distance: f64,
    /// Response window and measure (default block 3, Shi–Tomasi).
    pub response: CornerResponseParams,
}

impl Default for GoodFeaturesParams {
    fn default() -> Self {
        Self { max_corners: 1000, quality_level: 0.01, min_distance: 10.0, response: CornerResponseParams::default() }
    }
}

impl GoodFeaturesParams {
    /// The defaults with the Harris measure and OpenCV's `k = 0.04`.
    pub fn harris() -> Self {
        let response = CornerResponseParams { measure: CornerMeasure::Harris { k: 0.04 }, ..Default::default() };
        Self { response, ..Self::default() }
    }
}

/// Strong, well-separated corners, strongest first, at integer pixel positions
/// (`size` = block size, `score` = response). Refine them with [`super::refine_corners`].
///
/// # Errors
/// `InvalidInput` when `quality_level` is outside (0, 1] or not finite, `min_distance` is
/// negative or not finite, or the response parameters are invalid.
///
/// # Example
/// ```
/// use sensorkit::vision::{good_features_to_track, GoodFeaturesParams, GrayImage};
/// let img = GrayImage::from_fn(40, 40, |x, y| if (10..30).contains(&x) && (10..30).contains(&y) { 255 } else { 0 });
/// let corners = good_features_to_track(img.view(), &GoodFeaturesParams::default()).unwrap();
/// assert_eq!(corners.len(), 4);
/// ```
pub fn good_features_to_track(image: ImageView<'_, u8>, params: &GoodFeaturesParams) -> Result<Vec<Keypoint>> {
    check_params(params)?;
    let (w, h) = (image.width(), image.height());
    if w < 3 || h < 3 {
        return Ok(Vec::new());
    }
    let response = corner_response(image, &params.response)?;
    let r = response.as_slice();
    let max = r.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let thresh = (f64::from(max) * params.quality_level) as f32;
    let t = |v: f32| if v > thresh { v } else { 0.0 };
    let mut candidates: Vec<(f32, usize)> = Vec::new();
    for y in 1..h - 1 {
        let (above, here, below) = (&r[(y - 1) * w..y * w], &r[y * w..(y + 1) * w], &r[(y + 1) * w..(y + 2) * w]);
        for x in 1..w - 1 {
            let v = here[x];
            if !(v > thresh) || v == 0.0 {
                continue;
            }
            let neighbours =
                [above[x - 1], above[x], above[x + 1], here[x - 1], here[x + 1], below[x - 1], below[x], below[x + 1]];
            if neighbours.iter().all(|&o| t(o) <= v) {
                candidates.push((v, y * w + x));
            }
        }
    }
    candidates.sort_unstable_by(|a, b| b.0.total_cmp(&a.0).then(b.1.cmp(&a.1)));
    let size = params.response.block_size as f32;
    let keep = |&(v, i): &(f32, usize)| Keypoint::new((i % w) as f32, (i / w) as f32, v, size);
    let limit = if params.max_corners == 0 { usize::MAX } else { params.max_corners };
    if params.min_distance < 1.0 {
        return Ok(candidates.iter().take(limit).map(keep).collect());
    }
    let cell = params.min_distance.round() as usize;
    let min_d2 = (params.min_distance * params.min_distance) as f32;
    let (gw, gh) = (w.div_ceil(cell), h.div_ceil(cell));
    let mut grid: Vec<Vec<(f32, f32)>> = vec![Vec::new(); gw * gh];
    let mut out = Vec::new();
    for c in &candidates {
        let (x, y) = (c.1 % w, c.1 / w);
        let (cx, cy) = (x / cell, y / cell);
        let (xf, yf) = (x as f32, y as f32);
        let near = (cy.saturating_sub(1)..=(cy + 1).min(gh - 1)).any(|gy| {
            (cx.saturating_sub(1)..=(cx + 1).min(gw - 1)).any(|gx| {
                grid[gy * gw + gx].iter().any(|&(px, py)| (xf - px) * (xf - px) + (yf - py) * (yf - py) < min_d2)
            })
        });
        if near {
            continue;
        }
        grid[cy * gw + cx].push((xf, yf));
        out.push(keep(c));
        if out.len() == limit {
            break;
        }
    }
    Ok(out)
}

fn check_params(params: &GoodFeaturesParams) -> Result<()> {
    check_response_params(&params.response)?;
    let q = params.quality_level;
    if !(q > 0.0 && q <= 1.0) {
        return Err(Error::invalid(format!("quality level {q} must be in (0, 1]")));
    }
    let d = params.min_distance;
    if !(d >= 0.0 && d.is_finite()) {
        return Err(Error::invalid(format!("minimum distance {d} must be a finite number ≥ 0")));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GrayImage;
    use rand::{Rng, SeedableRng};

    fn blobs(w: usize, h: usize, seed: u64) -> GrayImage {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let cells: Vec<u8> =
            (0..(w / 4 + 1) * (h / 4 + 1)).map(|_| if rng.random::<bool>() { 220 } else { 30 }).collect();
        GrayImage::from_fn(w, h, |x, y| cells[(y / 4) * (w / 4 + 1) + x / 4])
    }

    /// The same selection by brute force: every pair distance, no grid.
    fn brute_force(image: &GrayImage, params: &GoodFeaturesParams) -> Vec<(f32, f32)> {
        let r = corner_response(image.view(), &params.response).unwrap();
        let (w, h) = (image.width(), image.height());
        let max = r.as_slice().iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let thresh = (f64::from(max) * params.quality_level) as f32;
        let t = |x: usize, y: usize| {
            let v = r.get(x, y).unwrap();
            if v > thresh {
                v
            } else {
                0.0
            }
        };
        let mut cands = Vec::new();
        for y in 1..h - 1 {
            for x in 1..w - 1 {
                let v = t(x, y);
                let is_max = (y - 1..=y + 1).all(|yy| (x - 1..=x + 1).all(|xx| t(xx, yy) <= v));
                if v != 0.0 && is_max {
                    cands.push((v, y * w + x));
                }
            }
        }
        cands.sort_by(|a, b| b.0.total_cmp(&a.0).then(b.1.cmp(&a.1)));
        let mut kept: Vec<(f32, f32)> = Vec::new();
        for (_, i) in cands {
            let p = ((i % w) as f32, (i / w) as f32);
            let d2 = (params.min_distance * params.min_distance) as f32;
            if kept.iter().all(|q| (p.0 - q.0).powi(2) + (p.1 - q.1).powi(2) >= d2) {
                kept.push(p);
            }
            if kept.len() == params.max_corners {
                break;
            }
        }
        kept
    }

    #[test]
    fn the_grid_selection_matches_brute_force() {
        for seed in 0..4 {
            let img = blobs(97, 71, seed);
            for (max, dist) in [(1000, 10.0), (25, 4.5), (1000, 1.0), (7, 30.0)] {
                for base in [GoodFeaturesParams::default(), GoodFeaturesParams::harris()] {
                    let p = GoodFeaturesParams { max_corners: max, min_distance: dist, ..base };
                    let got: Vec<(f32, f32)> =
                        good_features_to_track(img.view(), &p).unwrap().iter().map(|k| (k.x, k.y)).collect();
                    assert!(!got.is_empty());
                    assert_eq!(got, brute_force(&img, &p), "seed {seed} max {max} dist {dist}");
                }
            }
        }
    }

    #[test]
    fn a_square_gives_its_four_corners_strongest_first() {
        let img =
            GrayImage::from_fn(40, 40, |x, y| if (10..30).contains(&x) && (10..30).contains(&y) { 255 } else { 0 });
        for p in [GoodFeaturesParams::default(), GoodFeaturesParams::harris()] {
            let c = good_features_to_track(img.view(), &p).unwrap();
            assert_eq!(c.len(), 4, "{c:?}");
            for k in &c {
                // The step between pixels 9 and 10 puts the response peak on either side of it.
                let near = |v: f32| (v - 9.5).abs() <= 1.0 || (v - 29.5).abs() <= 1.0;
                assert!(near(k.x) && near(k.y), "{k:?}");
            }
            assert!(c.windows(2).all(|p| p[0].score >= p[1].score));
        }
    }

    #[test]
    fn quality_and_distance_out_of_range_are_errors() {
        let img = blobs(20, 20, 0);
        for p in [
            GoodFeaturesParams { quality_level: 1.5, ..Default::default() },
            GoodFeaturesParams { quality_level: 0.0, ..Default::default() },
            GoodFeaturesParams { quality_level: f64::NAN, ..Default::default() },
            GoodFeaturesParams { min_distance: -1.0, ..Default::default() },
        ] {
            assert!(good_features_to_track(img.view(), &p).is_err(), "{p:?}");
        }
    }
}
