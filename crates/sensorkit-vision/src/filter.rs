//! Linear filters: Gaussian blur, 3×3 Sobel gradients and a Gaussian image pyramid.
//!
//! All three follow OpenCV's conventions so that detectors built on them (Canny, Harris, ORB,
//! SIFT) give OpenCV's features:
//!
//! - borders are `BORDER_REFLECT_101` (`gfedcb|abcdefgh|gfedcba`), OpenCV's default;
//! - the Gaussian kernel is `getGaussianKernel`: `k_i ∝ exp(−(i − (n−1)/2)² / 2σ²)`, with the
//!   size `n = round(6σ + 1) | 1` when it is not given and `σ = 0.3 ((n−1)/2 − 1) + 0.8` when
//!   σ is not given; the u8 blur runs in 8-bit fixed point (kernel taps in units of 1/256,
//!   summing to exactly 256) like OpenCV's bit-exact `GaussianBlur`;
//! - Sobel is `Sobel(ksize = 3)`: `dx = [1 2 1]ᵀ ⊗ [−1 0 1]`, `dy` its transpose, exact in i16;
//! - [`pyr_down`] is `pyrDown`: the 5×5 kernel `[1 4 6 4 1]ᵀ[1 4 6 4 1] / 256` then every other
//!   pixel, giving `⌈w/2⌉ × ⌈h/2⌉`.
//!
//! The kernels are written as row passes over plain slices so that the compiler vectorises
//! them; the images are small enough (VGA) that a whole intermediate image stays in L2.

use super::image::{grow_scratch, GrayImage, GrayImageF32, Image, ImageView};
use sensorkit_core::error::{Error, Result};

/// The `BORDER_REFLECT_101` index of `i` in `0..n` (`n > 0`): `−1 → 1`, `n → n − 2`, reflected
/// as many times as needed for kernels wider than the image; `n = 1` maps everything to 0.
#[inline]
pub fn reflect_101(i: isize, n: usize) -> usize {
    if n <= 1 {
        return 0;
    }
    let n = n as isize;
    let period = 2 * (n - 1);
    let mut j = i.rem_euclid(period);
    if j >= n {
        j = period - j;
    }
    j as usize
}

/// Parameters of [`gaussian_blur`] and [`gaussian_blur_f32`] (OpenCV's `GaussianBlur` with
/// `sigmaY = sigmaX`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussianParams {
    /// Standard deviation in pixels; 0 means "from `ksize`" (`0.3((ksize−1)/2 − 1) + 0.8`).
    /// Default 1.0.
    pub sigma: f64,
    /// Kernel size (odd); 0 means "from σ" (`round(6σ + 1) | 1` for u8, `round(8σ + 1) | 1` for
    /// f32, as OpenCV). Default 0.
    pub ksize: usize,
}

impl Default for GaussianParams {
    fn default() -> Self {
        GaussianParams { sigma: 1.0, ksize: 0 }
    }
}

/// OpenCV's `getGaussianKernel(ksize, sigma)`: `ksize` odd taps summing to 1.
///
/// With `sigma ≤ 0` and `ksize ≤ 7` it returns OpenCV's fixed binomial-like tables (for
/// example `[¼ ½ ¼]`). Errors for an even or zero size or a non-finite σ.
pub fn gaussian_kernel(ksize: usize, sigma: f64) -> Result<Vec<f64>> {
    if ksize == 0 || ksize % 2 == 0 || ksize > 10_001 {
        return Err(Error::invalid(format!("Gaussian kernel size {ksize} must be odd and positive")));
    }
    if !sigma.is_finite() {
        return Err(Error::invalid(format!("Gaussian sigma {sigma} must be finite")));
    }
    if sigma <= 0.0 {
        let table: Option<&[f64]> = match ksize {
            1 => Some(&[1.0]),
            3 => Some(&[0.25, 0.5, 0.25]),
            5 => Some(&[0.0625, 0.25, 0.375, 0.25, 0.0625]),
            7 => Some(&[0.03125, 0.109375, 0.21875, 0.28125, 0.21875, 0.109375, 0.03125]),
            _ => None,
        };
        if let Some(t) = table {
            return Ok(t.to_vec());
        }
    }
    let s = if sigma > 0.0 { sigma } else { ((ksize as f64 - 1.0) * 0.5 - 1.0) * 0.3 + 0.8 };
    let scale = -0.5 / (s * s);
    let c = (ksize as f64 - 1.0) * 0.5;
    let mut k: Vec<f64> = (0..ksize).map(|i| (scale * (i as f64 - c).powi(2)).exp()).collect();
    let sum: f64 = k.iter().sum();
    k.iter_mut().for_each(|v| *v /= sum);
    Ok(k)
}

/// The kernel size and σ of a blur, resolved as OpenCV does; `depth_factor` is 3 for u8 and 4
/// for floating-point images.
fn resolve_kernel(params: &GaussianParams, depth_factor: f64) -> Result<Vec<f64>> {
    let GaussianParams { sigma, ksize } = *params;
    if !(sigma.is_finite() && sigma >= 0.0) {
        return Err(Error::invalid(format!("Gaussian sigma {sigma} must be finite and ≥ 0")));
    }
    if sigma > 1000.0 {
        return Err(Error::invalid(format!("Gaussian sigma {sigma} is too large (> 1000)")));
    }
    let n = if ksize == 0 {
        if sigma == 0.0 {
            return Err(Error::invalid("Gaussian blur needs σ > 0 or a kernel size"));
        }
        ((sigma * depth_factor * 2.0 + 1.0).round() as usize) | 1
    } else {
        ksize
    };
    gaussian_kernel(n, sigma)
}

/// The kernel in 8-bit fixed point (units of 1/256), as OpenCV's bit-exact blur quantises it:
/// the taps are rounded in pairs from the outside in, each rounding error carried into the next
/// pair, and the centre tap takes the rest so the taps sum to exactly 256 (a constant image
/// stays constant).
fn fixed_kernel(k: &[f64]) -> Vec<u32> {
    let n = k.len();
    let mut q = vec![0i64; n];
    let mut carry = 0.0;
    let mut sum = 0i64;
    for i in 0..n / 2 {
        let wanted = k[i] * 256.0 + carry;
        let v = wanted.round_ties_even();
        carry = wanted - v;
        q[i] = v as i64;
        q[n - 1 - i] = v as i64;
        sum += 2 * v as i64;
    }
    q[n / 2] = 256 - sum;
    q.into_iter().map(|v| v.max(0) as u32).collect()
}

/// Column indices `reflect_101(x − r)` for `x` in `0..w + 2r`: the padded row's sources.
fn padded_indices(w: usize, r: usize) -> Vec<usize> {
    (0..w + 2 * r).map(|i| reflect_101(i as isize - r as isize, w)).collect()
}

/// Gaussian blur of an 8-bit image, OpenCV's `GaussianBlur(src, ksize, σ, σ)` with
/// `BORDER_REFLECT_101`.
///
/// Separable: a row pass `h = Σ k_j I(x + j − r)` kept in 1/256 units (u16), then a column pass
/// `Σ k_j h(y + j − r)` in 1/65536 units, rounded. Results agree with OpenCV's to ±1 grey level.
/// An empty image gives an empty image; bad σ or size is [`Error::InvalidInput`].
pub fn gaussian_blur(img: ImageView<'_, u8>, params: &GaussianParams) -> Result<GrayImage> {
    let k = fixed_kernel(&resolve_kernel(params, 3.0)?);
    let (w, h) = (img.width(), img.height());
    if img.is_empty() {
        return Ok(Image::new(w, h));
    }
    let r = k.len() / 2;
    let cols = padded_indices(w, r);
    // Row pass: every row of the source, in 1/256 units. The taps sum to 256, so every partial
    // sum is at most 255 · 256 and u16 arithmetic cannot overflow (and vectorises 8 wide).
    let k16: Vec<u16> = k.iter().map(|&v| v as u16).collect();
    let mut rows = vec![0u16; w * h];
    let mut padded = vec![0u8; w + 2 * r];
    for y in 0..h {
        let src = img.row(y);
        padded[r..r + w].copy_from_slice(src);
        for i in (0..r).chain(r + w..w + 2 * r) {
            padded[i] = src[cols[i]];
        }
        // 16 outputs at a time with the sums in registers (integer sums: any order is exact).
        let out = &mut rows[y * w..(y + 1) * w];
        let mut chunks = out.chunks_exact_mut(16);
        let mut x = 0;
        for o in &mut chunks {
            let mut acc = [0u16; 16];
            for (j, &kj) in k16.iter().enumerate() {
                for (a, &p) in acc.iter_mut().zip(&padded[x + j..x + j + 16]) {
                    *a = a.wrapping_add(kj * u16::from(p));
                }
            }
            o.copy_from_slice(&acc);
            x += 16;
        }
        for (i, o) in chunks.into_remainder().iter_mut().enumerate() {
            *o = k16.iter().enumerate().fold(0u16, |a, (j, &kj)| a.wrapping_add(kj * u16::from(padded[x + i + j])));
        }
    }
    // Column pass, in 1/65536 units, rounded.
    let mut out = vec![0u8; w * h];
    let mut taps = vec![0usize; k.len()];
    for y in 0..h {
        for (j, t) in taps.iter_mut().enumerate() {
            *t = reflect_101(y as isize + j as isize - r as isize, h) * w;
        }
        let dst = &mut out[y * w..(y + 1) * w];
        let mut chunks = dst.chunks_exact_mut(8);
        let mut x = 0;
        for o in &mut chunks {
            let mut acc = [1u32 << 15; 8];
            for (&kj, &t) in k.iter().zip(&taps) {
                for (a, &v) in acc.iter_mut().zip(&rows[t + x..t + x + 8]) {
                    *a += kj * u32::from(v);
                }
            }
            for (o, a) in o.iter_mut().zip(acc) {
                *o = (a >> 16).min(255) as u8;
            }
            x += 8;
        }
        for (i, o) in chunks.into_remainder().iter_mut().enumerate() {
            let a = k.iter().zip(&taps).fold(1u32 << 15, |a, (&kj, &t)| a + kj * u32::from(rows[t + x + i]));
            *o = (a >> 16).min(255) as u8;
        }
    }
    Image::from_vec(w, h, out)
}

/// Gaussian blur of a floating-point image (OpenCV's `GaussianBlur` on `CV_32F`, whose default
/// size is `round(8σ + 1) | 1`), separable, `BORDER_REFLECT_101`.
pub fn gaussian_blur_f32(img: ImageView<'_, f32>, params: &GaussianParams) -> Result<GrayImageF32> {
    let (w, h) = (img.width(), img.height());
    let mut out = vec![0f32; w * h];
    gaussian_blur_f32_into(img, params, &mut Vec::new(), &mut out)?;
    Image::from_vec(w, h, out)
}

/// [`gaussian_blur_f32`] written into `out` (`width · height` values, row-major, every value
/// overwritten), with `rows` as the row pass's scratch image: grown to at least `width · height`
/// values and overwritten, so that a caller blurring many images (a scale space) allocates it once.
///
/// # Errors
/// Bad σ or size, or an `out` of the wrong length, is [`Error::InvalidInput`].
pub fn gaussian_blur_f32_into(
    img: ImageView<'_, f32>,
    params: &GaussianParams,
    rows: &mut Vec<f32>,
    out: &mut [f32],
) -> Result<()> {
    let k: Vec<f32> = resolve_kernel(params, 4.0)?.into_iter().map(|v| v as f32).collect();
    let (w, h) = (img.width(), img.height());
    if out.len() != w * h {
        return Err(Error::invalid(format!("blur output holds {} values, not {w} x {h}", out.len())));
    }
    if img.is_empty() {
        return Ok(());
    }
    let r = k.len() / 2;
    let cols = padded_indices(w, r);
    // Every value of the first `w · h` is overwritten below.
    grow_scratch(rows, w * h);
    let mut padded = vec![0f32; w + 2 * r];
    for y in 0..h {
        let src = img.row(y);
        for (p, &c) in padded.iter_mut().zip(&cols) {
            *p = src[c];
        }
        convolve_row(&mut rows[y * w..(y + 1) * w], &k, |j, x| &padded[x + j..x + j + LANES_F32], |j, x| padded[x + j]);
    }
    let rows = &rows[..];
    let mut taps = vec![0usize; k.len()];
    for y in 0..h {
        for (j, t) in taps.iter_mut().enumerate() {
            *t = reflect_101(y as isize + j as isize - r as isize, h) * w;
        }
        convolve_row(
            &mut out[y * w..(y + 1) * w],
            &k,
            |j, x| &rows[taps[j] + x..taps[j] + x + LANES_F32],
            |j, x| rows[taps[j] + x],
        );
    }
    Ok(())
}

/// Output pixels computed together by [`convolve_row`]: 8 SSE registers of partial sums, enough
/// independent additions to cover the latency of each.
const LANES_F32: usize = 32;

/// `out[x] = Σ_j k_j · src_j(x)`, summed in tap order from 0 (the order of a tap-by-tap pass,
/// so the result is the same to the last bit), `LANES_F32` outputs at a time with the partial
/// sums in registers: the row is written once instead of once per tap. `lanes(j, x)` gives
/// `src_j(x … x + LANES_F32)`, `one(j, x)` gives `src_j(x)` for the tail.
/// Where the CPU has AVX2 the 32 sums are four AVX2 registers (the same multiplications and
/// additions in the same order, no fused multiply-add, so the same bits).
#[inline(always)]
fn convolve_row<'a>(
    out: &mut [f32],
    k: &[f32],
    lanes: impl Fn(usize, usize) -> &'a [f32],
    one: impl Fn(usize, usize) -> f32,
) {
    #[cfg(target_arch = "x86_64")]
    if let Some(simd) = pulp::x86::V3::try_new() {
        return simd.vectorize(ConvolveAvx2 { simd, out, k, lanes, one });
    }
    convolve_row_portable(out, k, lanes, one);
}

/// [`convolve_row`] in AVX2 registers, as a call that `pulp` inlines into its AVX2 frame.
#[cfg(target_arch = "x86_64")]
struct ConvolveAvx2<'o, L, O> {
    simd: pulp::x86::V3,
    out: &'o mut [f32],
    k: &'o [f32],
    lanes: L,
    one: O,
}

#[cfg(target_arch = "x86_64")]
impl<'a, L: Fn(usize, usize) -> &'a [f32], O: Fn(usize, usize) -> f32> pulp::NullaryFnOnce for ConvolveAvx2<'_, L, O> {
    type Output = ();
    #[inline(always)]
    fn call(self) {
        use pulp::cast;
        let ConvolveAvx2 { simd, out, k, lanes, one } = self;
        let avx = simd.avx;
        let load = |s: &[f32]| -> std::arch::x86_64::__m256 {
            let mut a = [0f32; 8];
            a.copy_from_slice(&s[..8]);
            cast(a)
        };
        let mut chunks = out.chunks_exact_mut(LANES_F32);
        let mut x = 0;
        for o in &mut chunks {
            let mut acc = [avx._mm256_setzero_ps(); 4];
            for (j, &kj) in k.iter().enumerate() {
                let src = lanes(j, x);
                let kv = avx._mm256_set1_ps(kj);
                for (q, a) in acc.iter_mut().enumerate() {
                    *a = avx._mm256_add_ps(*a, avx._mm256_mul_ps(kv, load(&src[8 * q..])));
                }
            }
            for (q, a) in acc.iter().enumerate() {
                let v: [f32; 8] = cast(*a);
                o[8 * q..8 * q + 8].copy_from_slice(&v);
            }
            x += LANES_F32;
        }
        convolve_tail(chunks.into_remainder(), x, k, one);
    }
}

/// [`convolve_row`] one `f32` lane at a time (what any CPU runs).
#[inline(always)]
fn convolve_row_portable<'a>(
    out: &mut [f32],
    k: &[f32],
    lanes: impl Fn(usize, usize) -> &'a [f32],
    one: impl Fn(usize, usize) -> f32,
) {
    let mut chunks = out.chunks_exact_mut(LANES_F32);
    let mut x = 0;
    for o in &mut chunks {
        let mut acc = [0f32; LANES_F32];
        for (j, &kj) in k.iter().enumerate() {
            let src = lanes(j, x);
            for (a, &v) in acc.iter_mut().zip(src) {
                *a += kj * v;
            }
        }
        o.copy_from_slice(&acc);
        x += LANES_F32;
    }
    convolve_tail(chunks.into_remainder(), x, k, one);
}

/// The last `out.len()` (< `LANES_F32`) outputs of a row, from column `x`.
#[inline(always)]
fn convolve_tail(out: &mut [f32], x: usize, k: &[f32], one: impl Fn(usize, usize) -> f32) {
    for (i, o) in out.iter_mut().enumerate() {
        let mut a = 0f32;
        for (j, &kj) in k.iter().enumerate() {
            a += kj * one(j, x + i);
        }
        *o = a;
    }
}

/// The two 3×3 Sobel derivatives of an image, same size as the input.
#[derive(Debug, Clone, PartialEq)]
pub struct Gradients<T> {
    /// `∂I/∂x` (towards increasing column): `[1 2 1]ᵀ ⊗ [−1 0 1]`.
    pub dx: Image<T>,
    /// `∂I/∂y` (towards increasing row): `[−1 0 1]ᵀ ⊗ [1 2 1]`.
    pub dy: Image<T>,
}

/// OpenCV's `Sobel(src, CV_16S, 1, 0, 3)` and `(0, 1, 3)` with `BORDER_REFLECT_101`, exact.
///
/// The values are in −1020…1020. An empty image gives empty gradients.
pub fn sobel_3x3(img: ImageView<'_, u8>) -> Gradients<i16> {
    let (w, h) = (img.width(), img.height());
    let mut dx = vec![0i16; w * h];
    let mut dy = vec![0i16; w * h];
    if !img.is_empty() {
        let (left, right) = (reflect_101(-1, w), reflect_101(w as isize, w));
        let mut smooth = vec![0i16; w + 2];
        let mut diff = vec![0i16; w + 2];
        for y in 0..h {
            let up = img.row(reflect_101(y as isize - 1, h));
            let mid = img.row(y);
            let down = img.row(reflect_101(y as isize + 1, h));
            // Vertical pass: smooth = u + 2m + d, diff = d − u, into columns 1..=w; the two
            // border columns are the reflected ones.
            for (((s, d), (&u, &m)), &dn) in
                smooth[1..=w].iter_mut().zip(diff[1..=w].iter_mut()).zip(up.iter().zip(mid)).zip(down)
            {
                let (u, m, dn) = (i16::from(u), i16::from(m), i16::from(dn));
                *s = u + 2 * m + dn;
                *d = dn - u;
            }
            smooth[0] = smooth[left + 1];
            diff[0] = diff[left + 1];
            smooth[w + 1] = smooth[right + 1];
            diff[w + 1] = diff[right + 1];
            let ox = &mut dx[y * w..(y + 1) * w];
            for ((o, &a), &b) in ox.iter_mut().zip(&smooth[2..]).zip(&smooth[..w]) {
                *o = a - b;
            }
            let oy = &mut dy[y * w..(y + 1) * w];
            for (((o, &a), &b), &c) in oy.iter_mut().zip(&diff[..w]).zip(&diff[1..=w]).zip(&diff[2..]) {
                *o = a + 2 * b + c;
            }
        }
    }
    // The buffers have exactly w · h elements, so `from_vec` cannot fail.
    let dx = Image::from_vec(w, h, dx).unwrap_or_else(|_| Image::new(w, h));
    let dy = Image::from_vec(w, h, dy).unwrap_or_else(|_| Image::new(w, h));
    Gradients { dx, dy }
}

/// The 3×3 Sobel derivatives of a floating-point image (OpenCV's `Sobel(CV_32F, ksize = 3)`),
/// `BORDER_REFLECT_101`.
pub fn sobel_3x3_f32(img: ImageView<'_, f32>) -> Gradients<f32> {
    let (w, h) = (img.width(), img.height());
    let mut dx = Image::new(w, h);
    let mut dy = Image::new(w, h);
    if !img.is_empty() {
        let mut smooth = vec![0f32; w + 2];
        let mut diff = vec![0f32; w + 2];
        for y in 0..h {
            let up = img.row(reflect_101(y as isize - 1, h));
            let mid = img.row(y);
            let down = img.row(reflect_101(y as isize + 1, h));
            for i in 0..w + 2 {
                let c = reflect_101(i as isize - 1, w);
                smooth[i] = up[c] + 2.0 * mid[c] + down[c];
                diff[i] = down[c] - up[c];
            }
            let ox = dx.row_mut(y);
            for x in 0..w {
                ox[x] = smooth[x + 2] - smooth[x];
            }
            let oy = dy.row_mut(y);
            for x in 0..w {
                oy[x] = diff[x] + 2.0 * diff[x + 1] + diff[x + 2];
            }
        }
    }
    Gradients { dx, dy }
}

/// OpenCV's `pyrDown`: blur with `[1 4 6 4 1]ᵀ[1 4 6 4 1] / 256` (`BORDER_REFLECT_101`) and keep
/// the even pixels, giving a `⌈w/2⌉ × ⌈h/2⌉` image; integer arithmetic rounded half up.
pub fn pyr_down(img: ImageView<'_, u8>) -> GrayImage {
    let (w, h) = (img.width(), img.height());
    let (ow, oh) = (w.div_ceil(2), h.div_ceil(2));
    if img.is_empty() {
        return Image::new(ow, oh);
    }
    const K: [u32; 5] = [1, 4, 6, 4, 1];
    // Source columns of output column x, tap j: reflect_101(2x + j − 2).
    let cols: Vec<[usize; 5]> =
        (0..ow).map(|x| std::array::from_fn(|j| reflect_101(2 * x as isize + j as isize - 2, w))).collect();
    let mut rows: Vec<Vec<u32>> = vec![vec![0; ow]; 5];
    let mut out = Vec::with_capacity(ow * oh);
    for y in 0..oh {
        for (j, row) in rows.iter_mut().enumerate() {
            let src = img.row(reflect_101(2 * y as isize + j as isize - 2, h));
            for (o, c) in row.iter_mut().zip(&cols) {
                *o = u32::from(src[c[0]])
                    + 4 * u32::from(src[c[1]])
                    + 6 * u32::from(src[c[2]])
                    + 4 * u32::from(src[c[3]])
                    + u32::from(src[c[4]]);
            }
        }
        out.extend((0..ow).map(|x| {
            let s: u32 = K.iter().zip(&rows).map(|(k, row)| k * row[x]).sum();
            ((s + 128) >> 8) as u8
        }));
    }
    Image::from_fn(ow, oh, |x, y| out[y * ow + x])
}

/// A Gaussian pyramid: level 0 is a copy of `img`, level `i + 1` is [`pyr_down`] of level `i`.
///
/// Stops early when a level would have a zero side (at most `levels` images; `levels = 0` or an
/// empty image give an empty list).
pub fn gaussian_pyramid(img: ImageView<'_, u8>, levels: usize) -> Vec<GrayImage> {
    let mut out: Vec<GrayImage> = Vec::with_capacity(levels);
    if levels == 0 || img.is_empty() {
        return out;
    }
    out.push(img.to_image());
    while out.len() < levels {
        let Some(last) = out.last() else { break };
        if last.width() < 2 && last.height() < 2 {
            break;
        }
        let next = pyr_down(last.view());
        out.push(next);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_dispatched_and_the_portable_row_convolution_give_the_same_bits() {
        // 32-lane blocks and a tail; irrational-ish values so that any change of order shows.
        let src: Vec<f32> = (0..120).map(|i| ((i * 37 % 101) as f32 * 0.731).sin() * 97.3).collect();
        let k = [0.0625f32, 0.2431, 0.3887, 0.2431, 0.0625];
        for w in [5, 31, 32, 33, 64, 100] {
            let (mut a, mut b) = (vec![0f32; w], vec![0f32; w]);
            convolve_row(&mut a, &k, |j, x| &src[x + j..x + j + LANES_F32], |j, x| src[x + j]);
            convolve_row_portable(&mut b, &k, |j, x| &src[x + j..x + j + LANES_F32], |j, x| src[x + j]);
            assert_eq!(
                a.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                b.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
            );
            let want: Vec<f32> =
                (0..w).map(|x| k.iter().enumerate().fold(0f32, |s, (j, &kj)| s + kj * src[x + j])).collect();
            assert_eq!(b, want, "w {w}");
        }
    }

    fn ramp(w: usize, h: usize) -> GrayImage {
        Image::from_fn(w, h, |x, y| ((x * 7 + y * 13) % 256) as u8)
    }

    #[test]
    fn reflect_101_mirrors_without_repeating_the_edge() {
        let n = 5;
        let got: Vec<usize> = (-3..8).map(|i| reflect_101(i, n)).collect();
        assert_eq!(got, vec![3, 2, 1, 0, 1, 2, 3, 4, 3, 2, 1]);
        assert_eq!(reflect_101(-7, 1), 0);
        assert_eq!(reflect_101(-1, 2), 1);
        assert_eq!(reflect_101(2, 2), 0);
    }

    #[test]
    fn gaussian_kernel_matches_opencv_tables_and_formula() {
        assert_eq!(gaussian_kernel(3, 0.0).unwrap(), vec![0.25, 0.5, 0.25]);
        let k = gaussian_kernel(5, 1.0).unwrap();
        // exp(−2) : exp(−½) : 1, normalised (hand computation: 0.05449, 0.24420, 0.40262).
        assert!((k[0] - 0.054_488_7).abs() < 1e-6, "{k:?}");
        assert!((k[2] - 0.402_619_9).abs() < 1e-6, "{k:?}");
        assert!((k.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(gaussian_kernel(4, 1.0).is_err());
        assert!(gaussian_kernel(0, 1.0).is_err());
        assert!(gaussian_kernel(3, f64::NAN).is_err());
    }

    #[test]
    fn blur_keeps_a_constant_image_and_rejects_bad_sigma() {
        let img = GrayImage::filled(9, 7, 173);
        for sigma in [0.5, 1.0, 2.0, 5.0] {
            let b = gaussian_blur(img.view(), &GaussianParams { sigma, ksize: 0 }).unwrap();
            assert!(b.as_slice().iter().all(|&v| v == 173), "σ = {sigma}");
        }
        assert!(gaussian_blur(img.view(), &GaussianParams { sigma: -1.0, ksize: 0 }).is_err());
        assert!(gaussian_blur(img.view(), &GaussianParams { sigma: 0.0, ksize: 0 }).is_err());
        assert!(gaussian_blur(img.view(), &GaussianParams { sigma: 1.0, ksize: 4 }).is_err());
        let empty = GrayImage::new(0, 0);
        assert!(gaussian_blur(empty.view(), &GaussianParams::default()).unwrap().is_empty());
    }

    #[test]
    fn blurring_into_a_reused_scratch_gives_the_same_bits_and_checks_the_output_size() {
        let big = ramp(70, 50).map(f32::from);
        let small = Image::from_fn(33, 21, |x, y| ((x * 7 + y * 13) % 29) as f32 * 0.5);
        let p = GaussianParams { sigma: 1.3, ksize: 0 };
        let mut rows = Vec::new();
        let mut out = vec![f32::NAN; 70 * 50];
        gaussian_blur_f32_into(big.view(), &p, &mut rows, &mut out).unwrap();
        assert_eq!(out, gaussian_blur_f32(big.view(), &p).unwrap().into_vec());
        // The scratch now holds the larger image's rows; the smaller blur must not read them.
        let mut out = vec![f32::NAN; 33 * 21];
        gaussian_blur_f32_into(small.view(), &p, &mut rows, &mut out).unwrap();
        assert_eq!(out, gaussian_blur_f32(small.view(), &p).unwrap().into_vec());
        assert!(gaussian_blur_f32_into(small.view(), &p, &mut rows, &mut [0.0; 10]).is_err());
    }

    #[test]
    fn blur_agrees_with_a_direct_float_convolution() {
        // A smooth pattern: the 8-bit quantisation of the taps then costs at most one grey level.
        let img =
            Image::from_fn(23, 17, |x, y| (128.0 + 100.0 * ((x as f64) * 0.4).sin() * ((y as f64) * 0.3).cos()) as u8);
        let params = GaussianParams { sigma: 1.3, ksize: 0 };
        let fast = gaussian_blur(img.view(), &params).unwrap();
        let k = resolve_kernel(&params, 3.0).unwrap();
        let r = k.len() as isize / 2;
        for y in 0..17 {
            for x in 0..23 {
                let mut s = 0.0;
                for (j, kj) in k.iter().enumerate() {
                    for (i, ki) in k.iter().enumerate() {
                        let sx = reflect_101(x as isize + i as isize - r, 23);
                        let sy = reflect_101(y as isize + j as isize - r, 17);
                        s += kj * ki * f64::from(img.get(sx, sy).unwrap());
                    }
                }
                let got = f64::from(fast.get(x, y).unwrap());
                assert!((got - s).abs() <= 1.0, "({x}, {y}): {got} vs {s}");
            }
        }
        let f = gaussian_blur_f32(img.to_f32().view(), &params).unwrap();
        assert!(f.as_slice().iter().zip(fast.as_slice()).all(|(a, &b)| (a - f32::from(b)).abs() <= 1.5));
    }

    #[test]
    fn sobel_is_exact_on_a_hand_computed_patch_and_on_ramps() {
        // A ramp 7x + 13y: dx = (1 + 2 + 1)·(7·2) = 56, dy = 4·13·2 = 104 inside.
        let img = Image::from_fn(8, 6, |x, y| (x * 7 + y * 13) as u8);
        let g = sobel_3x3(img.view());
        assert_eq!(g.dx.get(3, 2), Some(56));
        assert_eq!(g.dy.get(3, 2), Some(104));
        // Reflect-101 makes the derivative across the border zero.
        assert_eq!(g.dx.get(0, 2), Some(0));
        assert_eq!(g.dy.get(3, 0), Some(0));
        // Hand value at a corner of a 3×3 patch [[0, 0, 0], [0, 0, 0], [0, 0, 9]]:
        let p = Image::from_vec(3, 3, vec![0, 0, 0, 0, 0, 0, 0, 0, 9]).unwrap();
        let g = sobel_3x3(p.view());
        // At (1, 1): dx = 1·(9 − 0) (bottom row) = 9; dy = 9.
        assert_eq!((g.dx.get(1, 1), g.dy.get(1, 1)), (Some(9), Some(9)));
        let gf = sobel_3x3_f32(img.to_f32().view());
        assert_eq!(gf.dx.get(3, 2), Some(56.0));
        assert_eq!(gf.dy.get(3, 2), Some(104.0));
        let e = sobel_3x3(GrayImage::new(0, 4).view());
        assert!(e.dx.is_empty() && e.dy.is_empty());
    }

    #[test]
    fn pyr_down_halves_the_size_and_keeps_constants() {
        let img = GrayImage::filled(11, 6, 90);
        let d = pyr_down(img.view());
        assert_eq!((d.width(), d.height()), (6, 3));
        assert!(d.as_slice().iter().all(|&v| v == 90));
        // A single bright pixel at (4, 4) of a 9×9 image: output (2, 2) gets 6·6 · 255 / 256.
        let mut p = GrayImage::new(9, 9);
        p.set(4, 4, 255);
        let d = pyr_down(p.view());
        assert_eq!(d.get(2, 2), Some(((36 * 255 + 128) / 256) as u8));
        let levels = gaussian_pyramid(ramp(40, 30).view(), 4);
        let sizes: Vec<(usize, usize)> = levels.iter().map(|l| (l.width(), l.height())).collect();
        assert_eq!(sizes, vec![(40, 30), (20, 15), (10, 8), (5, 4)]);
        assert!(gaussian_pyramid(GrayImage::new(0, 0).view(), 3).is_empty());
        assert_eq!(gaussian_pyramid(GrayImage::new(1, 1).view(), 5).len(), 1);
    }
}
