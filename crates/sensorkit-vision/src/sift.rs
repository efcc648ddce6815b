//! SIFT (Lowe 2004) as OpenCV's `SIFT_create()` computes it: a DoG scale space, sub-pixel
//! extremum localization, orientation histograms and 128-D descriptors.
//!
//! Scale space: the image is doubled (bilinear), blurred to σ₀ = 1.6 (assuming the input has
//! σ = 0.5), and each octave holds `layers + 3` Gaussian images `σ₀ · 2^(i/layers)`, each blurred
//! incrementally from the previous with `σ = σ₀ √(k^(2i) − k^(2i−2))`; the next octave starts from
//! image `layers` subsampled by two. Differences of neighbouring Gaussians form the DoG stack.
//!
//! Keypoints: DoG samples above `⌊0.5 · contrast / layers · 255⌋` that are the maximum (or
//! minimum) of their 26 neighbours are refined by up to five Newton steps on the quadratic
//! `D(x) ≈ D + ∇Dᵀx + ½ xᵀ H x`, then kept when `|D(x̂)| · layers ≥ contrast` and the principal
//! curvature ratio passes `tr² / det < (r + 1)² / r` with `r = edge_threshold`.
//!
//! Orientation: a 36-bin histogram of gradient directions in a Gaussian window of
//! σ = 1.5 · scale (radius 3σ), smoothed by `[1 4 6 4 1]/16`; every peak ≥ 80 % of the maximum
//! gives a keypoint, its angle interpolated by a parabola. Descriptors: see `sift_descriptor`.
//!
//! Positions, sizes, angles (degrees, OpenCV's `360 − θ` convention) and octaves follow OpenCV's
//! `KeyPoint`, so that keypoints compare directly; `score` is `|D(x̂)|` (OpenCV's `response`).

use super::filter::{gaussian_blur_f32_into, GaussianParams};
use super::image::{grow_scratch, round_f32};
use super::keypoint::Keypoint;
use super::sift_descriptor::{atan2_deg, exp_f32, sift_descriptor, Samples};
use super::sift_extrema::{difference, row_extrema};
use super::{Image, ImageView};
use sensorkit_core::error::{Error, Result};

/// Parameters of [`sift`], with OpenCV's defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SiftParams {
    /// Keep the `n` strongest keypoints; 0 keeps all (default 0).
    pub max_features: usize,
    /// Layers per octave (default 3).
    pub octave_layers: usize,
    /// Contrast threshold on `|D|` for intensities in [0, 1] (default 0.04).
    pub contrast_threshold: f64,
    /// Principal curvature ratio bound `r` (default 10).
    pub edge_threshold: f64,
    /// Blur of the first octave's base image (default 1.6).
    pub sigma: f64,
}

impl Default for SiftParams {
    fn default() -> Self {
        Self { max_features: 0, octave_layers: 3, contrast_threshold: 0.04, edge_threshold: 10.0, sigma: 1.6 }
    }
}

/// SIFT keypoints with their descriptors, one 128-value descriptor (values 0…255) per keypoint.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SiftFeatures {
    /// Keypoints, strongest first.
    pub keypoints: Vec<Keypoint>,
    /// `descriptors[i]` describes `keypoints[i]`.
    pub descriptors: Vec<[f32; 128]>,
}

const IMG_BORDER: usize = 5;
const MAX_INTERP_STEPS: usize = 5;
const ORI_HIST_BINS: usize = 36;
const ORI_SIG_FCTR: f32 = 1.5;
const ORI_RADIUS: f32 = 3.0 * ORI_SIG_FCTR;
const ORI_PEAK_RATIO: f32 = 0.8;
const INIT_SIGMA: f64 = 0.5;
/// The first octave is the doubled image.
const FIRST_OCTAVE: i32 = -1;

/// SIFT keypoints and descriptors of an 8-bit image.
///
/// # Errors
/// `InvalidInput` for zero layers, a non-positive σ, or a negative / non-finite threshold.
pub fn sift(image: ImageView<'_, u8>, params: &SiftParams) -> Result<SiftFeatures> {
    sift_with(image, params, &mut SiftWorkspace::default())
}

/// The buffers of [`sift_with`]: the Gaussian pyramid, one octave's DoG stack and the scratch
/// of the blurs and descriptors. Kept across calls (a video stream, images of one size), they
/// are allocated, and their memory pages touched, once instead of on every image.
#[derive(Default)]
pub struct SiftWorkspace {
    /// `octaves × (layers + 3)` Gaussian images, octave-major.
    gauss: Vec<Image<f32>>,
    /// The DoG images of one octave, reused by every octave (each uses the first `w · h` values
    /// of each buffer); until the pyramid is built, the first holds the doubled image.
    dog: Vec<Vec<f32>>,
    /// The blurs' row-pass scratch.
    rows: Vec<f32>,
    samples: Samples,
    ori: OriSamples,
}

/// [`sift`] with the buffers of `workspace`; the same keypoints and descriptors.
///
/// # Errors
/// As [`sift`].
pub fn sift_with(image: ImageView<'_, u8>, params: &SiftParams, workspace: &mut SiftWorkspace) -> Result<SiftFeatures> {
    check_params(params)?;
    let (w, h) = (image.width(), image.height());
    if w < 2 * IMG_BORDER || h < 2 * IMG_BORDER {
        return Ok(SiftFeatures::default());
    }
    let layers = params.octave_layers;
    let SiftWorkspace { gauss, dog, rows, samples, ori } = workspace;
    dog.resize_with(layers + 2, Vec::new);
    for d in dog.iter_mut() {
        // Every value used is written first.
        grow_scratch(d, 4 * w * h);
    }
    base_image(image, params.sigma, &mut dog[0], rows, level(gauss, 0, 2 * w, 2 * h))?;
    // OpenCV: round(log2(min side of the doubled image) − 2) − first octave.
    let min_side = (2 * w.min(h)) as f64;
    let octaves = (((min_side.log2() - 2.0).round() as i32) - FIRST_OCTAVE).max(1) as usize;
    gaussian_pyramid(gauss, octaves, layers, params.sigma, rows)?;
    let gauss = &gauss[..octaves * (layers + 3)];
    let mut found = find_extrema(gauss, dog, octaves, params, ori);
    // Strongest first; OpenCV's retainBest keeps the n best.
    found.sort_by(|a, b| b.0.score.total_cmp(&a.0.score));
    if params.max_features > 0 && found.len() > params.max_features {
        found.truncate(params.max_features);
    }
    // Descriptors are computed image by image, top to bottom (each depends on its keypoint
    // alone), so that the windows of neighbouring keypoints are still in the cache; they are
    // returned strongest first.
    let mut order: Vec<usize> = (0..found.len()).collect();
    order.sort_by_key(|&i| (found[i].1, found[i].2[1] as usize));
    let mut descriptors = vec![[0f32; 128]; found.len()];
    for i in order {
        let (kp, gauss_index, xy, scale) = &found[i];
        let angle = {
            let a = 360.0 - kp.angle;
            if (a - 360.0).abs() < f32::EPSILON {
                0.0
            } else {
                a
            }
        };
        descriptors[i] = sift_descriptor(&gauss[*gauss_index], *xy, angle, scale * 0.5, samples);
    }
    Ok(SiftFeatures { keypoints: found.into_iter().map(|f| f.0).collect(), descriptors })
}

/// Image `index` of the pyramid, made `w × h` (kept when it already is: every pixel is written
/// before it is read).
fn level(gauss: &mut Vec<Image<f32>>, index: usize, w: usize, h: usize) -> &mut Image<f32> {
    if gauss.len() <= index {
        gauss.resize_with(index + 1, || Image::new(0, 0));
    }
    let g = &mut gauss[index];
    if g.width() != w || g.height() != h {
        *g = Image::new(w, h);
    }
    g
}

fn check_params(p: &SiftParams) -> Result<()> {
    if p.octave_layers == 0 || p.octave_layers > 20 {
        return Err(Error::invalid(format!("SIFT octave layers {} must be 1…20", p.octave_layers)));
    }
    if !(p.sigma > 0.0 && p.sigma.is_finite()) {
        return Err(Error::invalid(format!("SIFT sigma {} must be > 0", p.sigma)));
    }
    if !(p.contrast_threshold >= 0.0 && p.contrast_threshold.is_finite()) {
        return Err(Error::invalid(format!("SIFT contrast threshold {} must be ≥ 0", p.contrast_threshold)));
    }
    if !(p.edge_threshold > 0.0 && p.edge_threshold.is_finite()) {
        return Err(Error::invalid(format!("SIFT edge threshold {} must be > 0", p.edge_threshold)));
    }
    Ok(())
}

/// The doubled image (bilinear, pixel centres aligned), blurred from σ = 2 · 0.5 to σ₀.
/// `up` (at least `4 · width · height` values) receives the unblurred doubled image and `rows`
/// serves first for the doubled rows, then as the blur's scratch; `base` (`2w × 2h`) receives
/// the result.
fn base_image(
    image: ImageView<'_, u8>,
    sigma: f64,
    up: &mut [f32],
    rows: &mut Vec<f32>,
    base: &mut Image<f32>,
) -> Result<()> {
    let (w, h) = (image.width(), image.height());
    // Each output pixel 2i or 2i + 1 sits at i ∓ 0.25 in the source: weights 3/4 and 1/4.
    grow_scratch(rows, 2 * w * h);
    let rows_up = &mut rows[..2 * w * h];
    for y in 0..h {
        let src = image.row(y);
        let dst = &mut rows_up[y * 2 * w..(y + 1) * 2 * w];
        for x in 0..w {
            let c = f32::from(src[x]);
            let l = f32::from(src[x.saturating_sub(1)]);
            let r = f32::from(src[(x + 1).min(w - 1)]);
            dst[2 * x] = 0.75 * c + 0.25 * l;
            dst[2 * x + 1] = 0.75 * c + 0.25 * r;
        }
    }
    let w2 = 2 * w;
    let up = up.get_mut(..w2 * 2 * h).ok_or_else(|| Error::invalid("SIFT: doubled-image buffer too small"))?;
    for y in 0..h {
        let c = &rows_up[y * w2..(y + 1) * w2];
        let above = &rows_up[y.saturating_sub(1) * w2..(y.saturating_sub(1) + 1) * w2];
        let below = &rows_up[(y + 1).min(h - 1) * w2..((y + 1).min(h - 1) + 1) * w2];
        let (top, bottom) = up[2 * y * w2..(2 * y + 2) * w2].split_at_mut(w2);
        for x in 0..w2 {
            top[x] = 0.75 * c[x] + 0.25 * above[x];
            bottom[x] = 0.75 * c[x] + 0.25 * below[x];
        }
    }
    let up = ImageView::from_slice(w2, 2 * h, w2, up)?;
    let diff = (sigma * sigma - 4.0 * INIT_SIGMA * INIT_SIGMA).max(0.01).sqrt();
    gaussian_blur_f32_into(up, &GaussianParams { sigma: diff, ksize: 0 }, rows, base.as_mut_slice())
}

/// The `octaves × (layers + 3)` Gaussian images into `pyr`, octave-major, from the base image
/// already in `pyr[0]`; `rows` is the blurs' scratch.
fn gaussian_pyramid(
    pyr: &mut Vec<Image<f32>>,
    octaves: usize,
    layers: usize,
    sigma: f64,
    rows: &mut Vec<f32>,
) -> Result<()> {
    let per = layers + 3;
    let k = 2f64.powf(1.0 / layers as f64);
    let mut sig = vec![sigma; per];
    for (i, s) in sig.iter_mut().enumerate().skip(1) {
        let prev = k.powi(i as i32 - 1) * sigma;
        let total = prev * k;
        *s = (total * total - prev * prev).sqrt();
    }
    for o in 0..octaves {
        for (i, &s) in sig.iter().enumerate() {
            let index = o * per + i;
            if index == 0 {
                continue;
            }
            let from = if i == 0 { (o - 1) * per + layers } else { index - 1 };
            let (sw, sh) = (pyr[from].width(), pyr[from].height());
            let (w, h) = if i == 0 { (sw / 2, sh / 2) } else { (sw, sh) };
            level(pyr, index, w, h);
            let (done, rest) = pyr.split_at_mut(index);
            let (src, dst) = (&done[from], &mut rest[0]);
            if i == 0 && w > 0 {
                // Every second pixel of every second row.
                for (y, row) in dst.as_mut_slice().chunks_exact_mut(w).enumerate() {
                    let src_row = &src.as_slice()[2 * y * sw..];
                    for (x, v) in row.iter_mut().enumerate() {
                        *v = src_row[2 * x];
                    }
                }
            } else if i > 0 {
                gaussian_blur_f32_into(src.view(), &GaussianParams { sigma: s, ksize: 0 }, rows, dst.as_mut_slice())?;
            }
        }
    }
    Ok(())
}

/// The `layers + 2` DoG images of octave `o` (each `gauss[i + 1] − gauss[i]`) into the first
/// `w · h` values of each `dog` buffer.
fn dog_octave(gauss: &[Image<f32>], o: usize, layers: usize, dog: &mut [Vec<f32>]) {
    let per = layers + 3;
    for (i, d) in dog.iter_mut().enumerate().take(layers + 2) {
        let (a, b) = (gauss[o * per + i].as_slice(), gauss[o * per + i + 1].as_slice());
        grow_scratch(d, a.len());
        difference(d, b, a);
    }
}

/// A keypoint in original-image terms, the index of its Gaussian image, its position in that
/// octave and its scale there.
type Found = (Keypoint, usize, [f32; 2], f32);

/// Extrema of every octave's DoG stack, computed octave by octave into the `dog` buffers.
fn find_extrema(
    gauss: &[Image<f32>],
    dog: &mut [Vec<f32>],
    octaves: usize,
    p: &SiftParams,
    ori: &mut OriSamples,
) -> Vec<Found> {
    let layers = p.octave_layers;
    let threshold = (0.5 * p.contrast_threshold / layers as f64 * 255.0).floor() as f32;
    let mut out = Vec::new();
    for o in 0..octaves {
        let g = &gauss[o * (layers + 3)];
        let (w, h) = (g.width(), g.height());
        if w <= 2 * IMG_BORDER || h <= 2 * IMG_BORDER {
            continue;
        }
        dog_octave(gauss, o, layers, dog);
        let stack: Vec<&[f32]> = dog.iter().map(|d| &d[..w * h]).collect();
        let oct = DogOctave { dog: &stack, w, h };
        let mut cols = Vec::new();
        for layer in 1..=layers {
            let three = [stack[layer - 1], stack[layer], stack[layer + 1]];
            for r in IMG_BORDER..h - IMG_BORDER {
                cols.clear();
                row_extrema(three, w, r, IMG_BORDER..w - IMG_BORDER, threshold, &mut cols);
                for &c in &cols {
                    let Some(loc) = localize(&oct, layer, r, c, p) else { continue };
                    orientations(gauss, o, loc, p, ori, &mut out);
                }
            }
        }
    }
    out
}

/// A localized extremum: position in its octave, layer, layer offset and contrast.
struct Located {
    r: usize,
    c: usize,
    layer: usize,
    xc: f32,
    xr: f32,
    xi: f32,
    contrast: f32,
}

/// The DoG images of one octave, each `w × h`, row-major.
struct DogOctave<'a> {
    dog: &'a [&'a [f32]],
    w: usize,
    h: usize,
}

fn localize(oct: &DogOctave<'_>, mut layer: usize, mut r: usize, mut c: usize, p: &SiftParams) -> Option<Located> {
    let layers = p.octave_layers;
    let img_scale = 1.0 / 255.0f32;
    let (ds, d2s, dxs) = (img_scale * 0.5, img_scale, img_scale * 0.25);
    let (w, h) = (oct.w, oct.h);
    let at = |l: usize, r: usize, c: usize| oct.dog[l][r * w + c];
    let (mut xi, mut xr, mut xc) = (0.0f32, 0.0f32, 0.0f32);
    let mut converged = false;
    let mut grad = [0.0f32; 3];
    for _ in 0..MAX_INTERP_STEPS {
        let v2 = at(layer, r, c) * 2.0;
        grad = [
            (at(layer, r, c + 1) - at(layer, r, c - 1)) * ds,
            (at(layer, r + 1, c) - at(layer, r - 1, c)) * ds,
            (at(layer + 1, r, c) - at(layer - 1, r, c)) * ds,
        ];
        let dxx = (at(layer, r, c + 1) + at(layer, r, c - 1) - v2) * d2s;
        let dyy = (at(layer, r + 1, c) + at(layer, r - 1, c) - v2) * d2s;
        let dss = (at(layer + 1, r, c) + at(layer - 1, r, c) - v2) * d2s;
        let dxy = (at(layer, r + 1, c + 1) - at(layer, r + 1, c - 1) - at(layer, r - 1, c + 1)
            + at(layer, r - 1, c - 1))
            * dxs;
        let dxs_ = (at(layer + 1, r, c + 1) - at(layer + 1, r, c - 1) - at(layer - 1, r, c + 1)
            + at(layer - 1, r, c - 1))
            * dxs;
        let dys = (at(layer + 1, r + 1, c) - at(layer + 1, r - 1, c) - at(layer - 1, r + 1, c)
            + at(layer - 1, r - 1, c))
            * dxs;
        let hm = nalgebra::Matrix3::new(dxx, dxy, dxs_, dxy, dyy, dys, dxs_, dys, dss);
        let x = hm.lu().solve(&nalgebra::Vector3::new(grad[0], grad[1], grad[2]))?;
        (xc, xr, xi) = (-x[0], -x[1], -x[2]);
        if xi.abs() < 0.5 && xr.abs() < 0.5 && xc.abs() < 0.5 {
            converged = true;
            break;
        }
        let big = (i32::MAX / 3) as f32;
        if !(xi.abs() <= big && xr.abs() <= big && xc.abs() <= big) {
            return None;
        }
        let nc = c as i64 + xc.round() as i64;
        let nr = r as i64 + xr.round() as i64;
        let nl = layer as i64 + xi.round() as i64;
        let b = IMG_BORDER as i64;
        if nl < 1 || nl > layers as i64 || nc < b || nc >= w as i64 - b || nr < b || nr >= h as i64 - b {
            return None;
        }
        (c, r, layer) = (nc as usize, nr as usize, nl as usize);
    }
    if !converged {
        return None;
    }
    let t = grad[0] * xc + grad[1] * xr + grad[2] * xi;
    let contrast = at(layer, r, c) * img_scale + t * 0.5;
    if f64::from(contrast.abs()) * (layers as f64) < p.contrast_threshold {
        return None;
    }
    let v2 = at(layer, r, c) * 2.0;
    let dxx = (at(layer, r, c + 1) + at(layer, r, c - 1) - v2) * d2s;
    let dyy = (at(layer, r + 1, c) + at(layer, r - 1, c) - v2) * d2s;
    let dxy =
        (at(layer, r + 1, c + 1) - at(layer, r + 1, c - 1) - at(layer, r - 1, c + 1) + at(layer, r - 1, c - 1)) * dxs;
    let (tr, det) = (f64::from(dxx + dyy), f64::from(dxx * dyy - dxy * dxy));
    let e = p.edge_threshold;
    if det <= 0.0 || tr * tr * e >= (e + 1.0) * (e + 1.0) * det {
        return None;
    }
    Some(Located { r, c, layer, xc, xr, xi, contrast })
}

/// Pushes one keypoint per dominant orientation of a localized extremum.
fn orientations(
    gauss: &[Image<f32>],
    o: usize,
    loc: Located,
    p: &SiftParams,
    s: &mut OriSamples,
    out: &mut Vec<Found>,
) {
    let layers = p.octave_layers;
    let octave_scale = 2f32.powi(o as i32 + FIRST_OCTAVE);
    // Size in octave-0 (doubled image) pixels, as OpenCV keeps it before halving.
    let scale_in_octave = (p.sigma as f32) * 2f32.powf((loc.layer as f32 + loc.xi) / layers as f32);
    let gauss_index = o * (layers + 3) + loc.layer;
    let g = &gauss[gauss_index];
    let hist = orientation_histogram(
        g,
        loc.r,
        loc.c,
        (ORI_RADIUS * scale_in_octave).round() as i64,
        ORI_SIG_FCTR * scale_in_octave,
        s,
    );
    let max = hist.iter().copied().fold(0.0f32, f32::max);
    let thr = max * ORI_PEAK_RATIO;
    let n = ORI_HIST_BINS;
    let x = (loc.c as f32 + loc.xc) * octave_scale;
    let y = (loc.r as f32 + loc.xr) * octave_scale;
    let size = scale_in_octave * octave_scale * 2.0;
    for j in 0..n {
        let l = if j > 0 { j - 1 } else { n - 1 };
        let r2 = if j < n - 1 { j + 1 } else { 0 };
        if hist[j] > hist[l] && hist[j] > hist[r2] && hist[j] >= thr {
            let mut bin = j as f32 + 0.5 * (hist[l] - hist[r2]) / (hist[l] - 2.0 * hist[j] + hist[r2]);
            if bin < 0.0 {
                bin += n as f32;
            } else if bin >= n as f32 {
                bin -= n as f32;
            }
            let mut angle = 360.0 - (360.0 / n as f32) * bin;
            if (angle - 360.0).abs() < f32::EPSILON {
                angle = 0.0;
            }
            let kp = Keypoint { x, y, score: loc.contrast.abs(), size, angle, octave: o as i32 + FIRST_OCTAVE };
            let xy = [loc.c as f32 + loc.xc, loc.r as f32 + loc.xr];
            out.push((kp, gauss_index, xy, scale_in_octave * 2.0));
        }
    }
}

/// The gradient samples of an orientation window (differences and the exponent of the
/// Gaussian weight, then orientations and weighted magnitudes), kept between extrema so that
/// the buffers are allocated once.
#[derive(Default)]
struct OriSamples {
    gx: Vec<f32>,
    gy: Vec<f32>,
    arg: Vec<f32>,
    ori: Vec<f32>,
    mag: Vec<f32>,
}

/// The smoothed 36-bin histogram of gradient orientations around (r, c); `s` is scratch.
fn orientation_histogram(
    g: &Image<f32>,
    r: usize,
    c: usize,
    radius: i64,
    sigma: f32,
    s: &mut OriSamples,
) -> [f32; ORI_HIST_BINS] {
    let (w, h) = (g.width() as i64, g.height() as i64);
    let d = g.as_slice();
    let n = ORI_HIST_BINS;
    let expf = -1.0 / (2.0 * sigma * sigma);
    // The window's gradients first, then their orientations, magnitudes and weights in straight
    // loops over arrays (vectorizable), then the votes. Each window row inside the image is one
    // run of columns, gathered with slice arithmetic.
    let OriSamples { gx, gy, arg, ori, mag } = s;
    for v in [&mut *gx, &mut *gy, &mut *arg, &mut *ori, &mut *mag] {
        v.clear();
    }
    let (lo, hi) = ((1 - c as i64).max(-radius), (w - 2 - c as i64).min(radius));
    for i in -radius..=radius {
        let y = r as i64 + i;
        if y <= 0 || y >= h - 1 || lo > hi {
            continue;
        }
        let left = (y * w + c as i64 + lo) as usize;
        let len = (hi - lo + 1) as usize;
        let wu = w as usize;
        gx.extend(d[left + 1..left + 1 + len].iter().zip(&d[left - 1..left - 1 + len]).map(|(a, b)| a - b));
        gy.extend(d[left - wu..left - wu + len].iter().zip(&d[left + wu..left + wu + len]).map(|(a, b)| a - b));
        arg.extend((lo..=hi).map(|j| ((i * i + j * j) as f32) * expf));
    }
    ori.extend(gx.iter().zip(gy.iter()).map(|(&dx, &dy)| atan2_deg(dy, dx)));
    mag.extend(
        gx.iter().zip(gy.iter()).zip(arg.iter()).map(|((&dx, &dy), &a)| (dx * dx + dy * dy).sqrt() * exp_f32(a)),
    );
    let mut raw = [0.0f32; ORI_HIST_BINS];
    for (&ori, &mag) in ori.iter().zip(mag.iter()) {
        let mut bin = round_f32((n as f32 / 360.0) * ori) as i64;
        if bin >= n as i64 {
            bin -= n as i64;
        }
        if bin < 0 {
            bin += n as i64;
        }
        raw[bin as usize] += mag;
    }
    let mut hist = [0.0f32; ORI_HIST_BINS];
    for i in 0..n {
        let t = |k: isize| raw[((i as isize + k).rem_euclid(n as isize)) as usize];
        hist[i] = (t(-2) + t(2)) * (1.0 / 16.0) + (t(-1) + t(1)) * (4.0 / 16.0) + t(0) * (6.0 / 16.0);
    }
    hist
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GrayImage;

    fn blob_image(cx: f64, cy: f64, sigma: f64) -> GrayImage {
        GrayImage::from_fn(96, 96, |x, y| {
            let d2 = (x as f64 - cx).powi(2) + (y as f64 - cy).powi(2);
            (40.0 + 180.0 * (-d2 / (2.0 * sigma * sigma)).exp()).round() as u8
        })
    }

    #[test]
    fn a_gaussian_blob_is_found_at_its_centre_with_a_size_that_follows_its_sigma() {
        for &(cx, cy, s) in &[(47.3, 50.6, 4.0), (40.0, 44.0, 6.0)] {
            let f = sift(blob_image(cx, cy, s).view(), &SiftParams::default()).unwrap();
            let best =
                f.keypoints.iter().find(|k| ((k.x as f64 - cx).powi(2) + (k.y as f64 - cy).powi(2)).sqrt() < 1.0);
            let best = best.unwrap_or_else(|| panic!("no keypoint at ({cx}, {cy}): {:?}", f.keypoints));
            // The scale-normalized Laplacian of a Gaussian blob of σ peaks at scale σ (the DoG
            // approximates it), and a keypoint's size is twice its scale. The discrete scale
            // samples and the sub-layer fit leave some 10 %; 30 % catches a wrong octave.
            let expected = 2.0 * s;
            assert!((f64::from(best.size) / expected - 1.0).abs() < 0.3, "size {} vs {expected}", best.size);
            assert_eq!(f.descriptors.len(), f.keypoints.len());
        }
    }

    #[test]
    fn descriptors_are_normalized_to_opencvs_scale() {
        let img = blob_image(47.3, 50.6, 4.0);
        let f = sift(img.view(), &SiftParams::default()).unwrap();
        for d in &f.descriptors {
            let n: f32 = d.iter().map(|v| v * v).sum::<f32>().sqrt();
            // 512 × unit length, each value clamped at 0.2 then rounded to an integer.
            assert!((n - 512.0).abs() < 20.0, "{n}");
            assert!(d.iter().all(|&v| (0.0..=255.0).contains(&v) && v.fract() == 0.0));
        }
    }

    #[test]
    fn a_kept_workspace_gives_the_same_features_on_images_of_changing_sizes() {
        let (a, b) = (blob_image(47.3, 50.6, 4.0), blob_image(40.0, 44.0, 6.0));
        let b = GrayImage::from_fn(71, 83, |x, y| b.get(x, y).unwrap_or(0));
        let p = SiftParams::default();
        let mut ws = SiftWorkspace::default();
        for img in [&a, &b, &a, &b] {
            let once = sift(img.view(), &p).unwrap();
            assert!(!once.keypoints.is_empty());
            assert_eq!(sift_with(img.view(), &p, &mut ws).unwrap(), once);
        }
        let two = SiftParams { octave_layers: 2, ..p };
        assert_eq!(sift_with(a.view(), &two, &mut ws).unwrap(), sift(a.view(), &two).unwrap());
    }

    #[test]
    fn bad_sift_parameters_are_errors() {
        let img = GrayImage::filled(30, 30, 1);
        for p in [
            SiftParams { octave_layers: 0, ..Default::default() },
            SiftParams { sigma: 0.0, ..Default::default() },
            SiftParams { contrast_threshold: -0.1, ..Default::default() },
        ] {
            assert!(sift(img.view(), &p).is_err(), "{p:?}");
        }
    }
}
