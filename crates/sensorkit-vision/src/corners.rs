//! Harris and Shi-Tomasi (minimum eigenvalue) corner responses, as OpenCV's `cornerHarris` and
//! `cornerMinEigenVal` compute them.
//!
//! With 3×3 Sobel derivatives `Ix`, `Iy` scaled by `s = 1 / (4 · block · 255)` (OpenCV's scale
//! for 8-bit images), the structure tensor summed (not averaged) over a `block × block` window is
//! ```text
//! M = [a b; b c],   a = Σ Ix²,  b = Σ Ix Iy,  c = Σ Iy²
//! Harris:      R = a c − b² − k (a + c)²
//! Shi-Tomasi:  λ_min = (a + c)/2 − √(((a − c)/2)² + b²)
//! ```
//! Both the Sobel filter and the window sum use OpenCV's default border, `BORDER_REFLECT_101`.
//!
//! The kernel streams over rows: each image row gives one row of the three products, kept in a
//! small ring buffer of `block` rows, so everything stays in cache; the inner loops run over
//! plain `f32` slices and auto-vectorize.

use super::filter::reflect_101 as reflect101;
use super::{Image, ImageView};
use sensorkit_core::error::{Error, Result};

/// Which corner response to compute.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CornerMeasure {
    /// Harris–Stephens `det M − k (tr M)²` with the given `k` (OpenCV's default is 0.04).
    Harris {
        /// Harris' `k`, usually 0.04…0.06.
        k: f64,
    },
    /// Shi–Tomasi: the smaller eigenvalue of `M`.
    MinEigenvalue,
}

/// Parameters of [`corner_response`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CornerResponseParams {
    /// Window side in pixels, odd, ≥ 1 (default 3).
    pub block_size: usize,
    /// Sobel aperture; only 3 is supported (the default).
    pub aperture: usize,
    /// The response (default Shi–Tomasi).
    pub measure: CornerMeasure,
}

impl Default for CornerResponseParams {
    fn default() -> Self {
        Self { block_size: 3, aperture: 3, measure: CornerMeasure::MinEigenvalue }
    }
}

pub(crate) fn check_response_params(params: &CornerResponseParams) -> Result<()> {
    if params.block_size == 0 || params.block_size % 2 == 0 {
        return Err(Error::invalid(format!("block size {} must be odd and ≥ 1", params.block_size)));
    }
    if params.block_size > 31 {
        return Err(Error::invalid(format!("block size {} must be at most 31", params.block_size)));
    }
    if params.aperture != 3 {
        return Err(Error::invalid(format!("Sobel aperture {} is not supported (only 3)", params.aperture)));
    }
    if let CornerMeasure::Harris { k } = params.measure {
        if !k.is_finite() {
            return Err(Error::invalid(format!("Harris k is {k}, expected a finite number")));
        }
    }
    Ok(())
}

/// The corner response of every pixel, an `f32` image of the input's size.
///
/// # Errors
/// `InvalidInput` for an even or zero block size, an aperture other than 3, or a non-finite `k`.
///
/// # Example
/// ```
/// use sensorkit::vision::{corner_response, CornerMeasure, CornerResponseParams, GrayImage};
/// let img = GrayImage::from_fn(20, 20, |x, y| if x >= 10 && y >= 10 { 255 } else { 0 });
/// let params = CornerResponseParams { measure: CornerMeasure::Harris { k: 0.04 }, ..Default::default() };
/// let r = corner_response(img.view(), &params).unwrap();
/// // The strongest response sits at the corner.
/// let best = (0..400).max_by(|&a, &b| r.as_slice()[a].total_cmp(&r.as_slice()[b])).unwrap();
/// assert!((best % 20).abs_diff(10) <= 1 && (best / 20).abs_diff(10) <= 1);
/// ```
pub fn corner_response(image: ImageView<'_, u8>, params: &CornerResponseParams) -> Result<Image<f32>> {
    check_response_params(params)?;
    let (w, h) = (image.width(), image.height());
    let mut out = Image::<f32>::new(w, h);
    if w == 0 || h == 0 {
        return Ok(out);
    }
    let block = params.block_size;
    let r = block / 2;
    let scale = 1.0 / (4.0 * block as f32 * 255.0);
    let mut ring = ProductRing::new(w, block);
    let mut scratch = Scratch::new(w, r);
    for y in 0..h {
        scratch.clear_sums();
        for j in 0..block {
            let src = reflect101(y as isize + j as isize - r as isize, h);
            let slot = ring.ensure(src, image, scale, &mut scratch.sobel);
            let (a, b, c) = ring.rows(slot);
            add_into(&mut scratch.sum_a[r..r + w], a);
            add_into(&mut scratch.sum_b[r..r + w], b);
            add_into(&mut scratch.sum_c[r..r + w], c);
        }
        scratch.box_sum_row(w, r);
        let out_row = out.row_mut(y);
        match params.measure {
            CornerMeasure::Harris { k } => {
                harris_row(&scratch.box_a, &scratch.box_b, &scratch.box_c, k as f32, out_row)
            }
            CornerMeasure::MinEigenvalue => min_eigen_row(&scratch.box_a, &scratch.box_b, &scratch.box_c, out_row),
        }
    }
    Ok(out)
}

fn add_into(acc: &mut [f32], x: &[f32]) {
    for (a, &v) in acc.iter_mut().zip(x) {
        *a += v;
    }
}

fn harris_row(a: &[f32], b: &[f32], c: &[f32], k: f32, out: &mut [f32]) {
    let n = out.len();
    let (a, b, c) = (&a[..n], &b[..n], &c[..n]);
    for i in 0..n {
        let t = a[i] + c[i];
        out[i] = a[i] * c[i] - b[i] * b[i] - k * t * t;
    }
}

fn min_eigen_row(a: &[f32], b: &[f32], c: &[f32], out: &mut [f32]) {
    let n = out.len();
    let (a, b, c) = (&a[..n], &b[..n], &c[..n]);
    for i in 0..n {
        let ha = a[i] * 0.5;
        let hc = c[i] * 0.5;
        let d = ha - hc;
        out[i] = (ha + hc) - (d * d + b[i] * b[i]).sqrt();
    }
}

/// Per-row work buffers.
struct Scratch {
    sobel: SobelScratch,
    sum_a: Vec<f32>,
    sum_b: Vec<f32>,
    sum_c: Vec<f32>,
    box_a: Vec<f32>,
    box_b: Vec<f32>,
    box_c: Vec<f32>,
}

impl Scratch {
    fn new(w: usize, r: usize) -> Self {
        let padded = vec![0.0; w + 2 * r];
        Self {
            sobel: SobelScratch::new(w),
            sum_a: padded.clone(),
            sum_b: padded.clone(),
            sum_c: padded,
            box_a: vec![0.0; w],
            box_b: vec![0.0; w],
            box_c: vec![0.0; w],
        }
    }

    fn clear_sums(&mut self) {
        self.sum_a.fill(0.0);
        self.sum_b.fill(0.0);
        self.sum_c.fill(0.0);
    }

    /// Horizontal window sums of the vertical sums, with reflect-101 columns.
    fn box_sum_row(&mut self, w: usize, r: usize) {
        for sums in [&mut self.sum_a, &mut self.sum_b, &mut self.sum_c] {
            for i in 0..r {
                sums[i] = sums[r + reflect101(i as isize - r as isize, w)];
                sums[r + w + i] = sums[r + reflect101((w + i) as isize, w)];
            }
        }
        for (sums, out) in
            [(&self.sum_a, &mut self.box_a), (&self.sum_b, &mut self.box_b), (&self.sum_c, &mut self.box_c)]
        {
            out.copy_from_slice(&sums[..w]);
            for j in 1..=2 * r {
                add_into(out, &sums[j..j + w]);
            }
        }
    }
}

/// Buffers of the row Sobel: vertical smoothing and difference, padded by one column each side.
pub(crate) struct SobelScratch {
    smooth: Vec<f32>,
    diff: Vec<f32>,
    dx: Vec<f32>,
    dy: Vec<f32>,
}

impl SobelScratch {
    pub(crate) fn new(w: usize) -> Self {
        Self { smooth: vec![0.0; w + 2], diff: vec![0.0; w + 2], dx: vec![0.0; w], dy: vec![0.0; w] }
    }

    /// The 3×3 Sobel `dx`, `dy` of row `y` (reflect-101 borders), each multiplied by `scale`.
    pub(crate) fn row(&mut self, image: ImageView<'_, u8>, y: usize, scale: f32) -> (&[f32], &[f32]) {
        let (w, h) = (image.width(), image.height());
        let above = image.row(reflect101(y as isize - 1, h));
        let here = image.row(y);
        let below = image.row(reflect101(y as isize + 1, h));
        {
            let smooth = &mut self.smooth[1..w + 1];
            let diff = &mut self.diff[1..w + 1];
            for i in 0..w {
                let (a, b, c) = (f32::from(above[i]), f32::from(here[i]), f32::from(below[i]));
                smooth[i] = a + 2.0 * b + c;
                diff[i] = c - a;
            }
        }
        let left = reflect101(-1, w);
        let right = reflect101(w as isize, w);
        self.smooth[0] = self.smooth[1 + left];
        self.diff[0] = self.diff[1 + left];
        self.smooth[w + 1] = self.smooth[1 + right];
        self.diff[w + 1] = self.diff[1 + right];
        let (s, d) = (&self.smooth, &self.diff);
        let (s0, s2) = (&s[..w], &s[2..w + 2]);
        let (d0, d1, d2) = (&d[..w], &d[1..w + 1], &d[2..w + 2]);
        for i in 0..w {
            self.dx[i] = (s2[i] - s0[i]) * scale;
            self.dy[i] = (d0[i] + 2.0 * d1[i] + d2[i]) * scale;
        }
        (&self.dx, &self.dy)
    }
}

/// A ring of `block` rows of the products `Ix²`, `Ix Iy`, `Iy²`, tagged by image row.
struct ProductRing {
    w: usize,
    tags: Vec<Option<usize>>,
    a: Vec<f32>,
    b: Vec<f32>,
    c: Vec<f32>,
}

impl ProductRing {
    fn new(w: usize, block: usize) -> Self {
        Self { w, tags: vec![None; block], a: vec![0.0; w * block], b: vec![0.0; w * block], c: vec![0.0; w * block] }
    }

    /// The slot holding image row `y`, computing it when needed.
    fn ensure(&mut self, y: usize, image: ImageView<'_, u8>, scale: f32, sobel: &mut SobelScratch) -> usize {
        let slot = y % self.tags.len();
        if self.tags[slot] != Some(y) {
            let w = self.w;
            let (dx, dy) = sobel.row(image, y, scale);
            let a = &mut self.a[slot * w..(slot + 1) * w];
            let b = &mut self.b[slot * w..(slot + 1) * w];
            let c = &mut self.c[slot * w..(slot + 1) * w];
            for i in 0..w {
                a[i] = dx[i] * dx[i];
                b[i] = dx[i] * dy[i];
                c[i] = dy[i] * dy[i];
            }
            self.tags[slot] = Some(y);
        }
        slot
    }

    fn rows(&self, slot: usize) -> (&[f32], &[f32], &[f32]) {
        let w = self.w;
        let r = slot * w..(slot + 1) * w;
        (&self.a[r.clone()], &self.b[r.clone()], &self.c[r])
    }
}

/// The response straight from the definition, in f64, for tests.
#[cfg(test)]
pub(crate) fn corner_response_naive(image: ImageView<'_, u8>, params: &CornerResponseParams) -> Image<f64> {
    let (w, h) = (image.width(), image.height());
    let px = |x: isize, y: isize| f64::from(image.get(reflect101(x, w), reflect101(y, h)).unwrap());
    let block = params.block_size as isize;
    let r = block / 2;
    let scale = 1.0 / (4.0 * block as f64 * 255.0);
    let grad = |x: isize, y: isize| {
        let gx = (px(x + 1, y - 1) - px(x - 1, y - 1))
            + 2.0 * (px(x + 1, y) - px(x - 1, y))
            + (px(x + 1, y + 1) - px(x - 1, y + 1));
        let gy = (px(x - 1, y + 1) - px(x - 1, y - 1))
            + 2.0 * (px(x, y + 1) - px(x, y - 1))
            + (px(x + 1, y + 1) - px(x + 1, y - 1));
        (gx * scale, gy * scale)
    };
    Image::from_fn(w, h, |x, y| {
        let (mut a, mut b, mut c) = (0.0, 0.0, 0.0);
        for j in -r..=r {
            for i in -r..=r {
                let xx = reflect101(x as isize + i, w) as isize;
                let yy = reflect101(y as isize + j, h) as isize;
                let (gx, gy) = grad(xx, yy);
                a += gx * gx;
                b += gx * gy;
                c += gy * gy;
            }
        }
        match params.measure {
            CornerMeasure::Harris { k } => a * c - b * b - k * (a + c) * (a + c),
            CornerMeasure::MinEigenvalue => (a + c) / 2.0 - (((a - c) / 2.0).powi(2) + b * b).sqrt(),
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GrayImage;
    use rand::{Rng, SeedableRng};

    fn noise(w: usize, h: usize, seed: u64) -> GrayImage {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        GrayImage::from_fn(w, h, |_, _| rng.random())
    }

    #[test]
    fn the_streaming_kernel_matches_the_definition() {
        for (w, h, seed) in [(23, 17, 1), (1, 5, 2), (5, 1, 3), (2, 2, 4), (40, 3, 5)] {
            let img = noise(w, h, seed);
            for block in [1, 3, 5, 7] {
                for measure in [CornerMeasure::MinEigenvalue, CornerMeasure::Harris { k: 0.04 }] {
                    let p = CornerResponseParams { block_size: block, measure, ..Default::default() };
                    let got = corner_response(img.view(), &p).unwrap();
                    let want = corner_response_naive(img.view(), &p);
                    // |Ix|, |Iy| ≤ 1/block, so a, b, c ≤ 1: f32 sums of ≤ 49 terms err by < 1e-5.
                    for (g, e) in got.as_slice().iter().zip(want.as_slice()) {
                        assert!((f64::from(*g) - e).abs() <= 1e-5, "{w}×{h} block {block} {measure:?}: {g} vs {e}");
                    }
                }
            }
        }
    }

    #[test]
    fn an_ideal_corner_has_the_hand_computed_min_eigenvalue() {
        // A vertical step 0 | 255: at the step Ix = (255 + 2·255 + 255) s = 1020 s, Iy = 0, so on
        // a straight edge λ_min = 0 and Harris = −k (a + c)² < 0.
        let img = GrayImage::from_fn(9, 9, |x, _| if x >= 4 { 255 } else { 0 });
        let r = corner_response(img.view(), &CornerResponseParams::default()).unwrap();
        assert!(r.get(4, 4).unwrap().abs() < 1e-6);
        let harris = CornerResponseParams { measure: CornerMeasure::Harris { k: 0.04 }, ..Default::default() };
        let rh = corner_response(img.view(), &harris).unwrap();
        // The 3×3 window around (4, 4) holds columns 3 and 4 with Ix = 1020 s (column 5 sees
        // 255 − 255 = 0), over 3 rows: a = 6 (1020 s)² with s = 1/3060, so a = 6/9, R = −0.04 a².
        let a = 6.0f32 / 9.0;
        assert!((rh.get(4, 4).unwrap() + 0.04 * a * a).abs() < 1e-6, "{}", rh.get(4, 4).unwrap());
    }

    #[test]
    fn even_block_sizes_and_other_apertures_are_errors() {
        let img = noise(10, 10, 0);
        for p in [
            CornerResponseParams { block_size: 4, ..Default::default() },
            CornerResponseParams { block_size: 0, ..Default::default() },
            CornerResponseParams { aperture: 5, ..Default::default() },
            CornerResponseParams { measure: CornerMeasure::Harris { k: f64::NAN }, ..Default::default() },
        ] {
            assert!(corner_response(img.view(), &p).is_err(), "{p:?}");
        }
    }
}
