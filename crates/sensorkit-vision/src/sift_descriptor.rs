//! The SIFT descriptor: a 4×4 grid of 8-bin orientation histograms, OpenCV's `calcSIFTDescriptor`.
//!
//! Around the keypoint, in a window rotated to its orientation, each gradient votes with
//! magnitude × Gaussian weight (σ = half the grid width) into the 2 × 2 × 2 nearest (row,
//! column, orientation) bins, trilinearly. A grid cell is `3 σ_kp` pixels wide. The 128 values
//! are normalized, clamped at 0.2 of the norm (to damp large gradients from lighting), and
//! scaled to 512 / ‖v‖ and rounded to 0…255, as OpenCV stores them.

use super::image::floor_f32;
use super::Image;

const D: usize = 4;
const N: usize = 8;
const SCL_FCTR: f32 = 3.0;
const MAG_THR: f32 = 0.2;
const INT_FCTR: f32 = 512.0;

/// The descriptor of a keypoint at `xy` (pixels of `g`) with orientation `angle_deg` and scale
/// `scale`; `s` is scratch space, reused across keypoints.
pub(crate) fn sift_descriptor(g: &Image<f32>, xy: [f32; 2], angle_deg: f32, scale: f32, s: &mut Samples) -> [f32; 128] {
    let (w, h) = (g.width() as i64, g.height() as i64);
    let data = g.as_slice();
    let (px, py) = (xy[0].round() as i64, xy[1].round() as i64);
    let (sin_t, cos_t) = angle_deg.to_radians().sin_cos();
    let bins_per_rad = N as f32 / 360.0;
    let exp_scale = -1.0 / (D as f32 * D as f32 * 0.5);
    let hist_width = SCL_FCTR * scale;
    let radius = ((hist_width * std::f32::consts::SQRT_2 * (D as f32 + 1.0) * 0.5).round() as i64)
        .min(((w * w + h * h) as f64).sqrt() as i64);
    let (cos_t, sin_t) = (cos_t / hist_width, sin_t / hist_width);
    // A window sample (i, j) counts when its rotated grid coordinates fall inside the grid and
    // its pixel has four neighbours. Each coordinate is a monotone function of j (a rounded
    // product plus a constant), so on each row the samples that count form one run of columns:
    // found from the real-valued bounds widened by a sample, then trimmed with the exact test.
    let grid = |i: i64, j: i64| -> Option<(f32, f32)> {
        let (jf, if_) = (j as f32, i as f32);
        let c_rot = jf * cos_t - if_ * sin_t;
        let r_rot = jf * sin_t + if_ * cos_t;
        let rbin = r_rot + D as f32 / 2.0 - 0.5;
        let cbin = c_rot + D as f32 / 2.0 - 0.5;
        let c = px + j;
        (rbin > -1.0 && rbin < D as f32 && cbin > -1.0 && cbin < D as f32 && c > 0 && c < w - 1).then_some((rbin, cbin))
    };
    s.clear();
    for i in -radius..=radius {
        let r = py + i;
        if r <= 0 || r >= h - 1 {
            continue;
        }
        let (mut lo, mut hi) = column_bounds(f64::from(cos_t), f64::from(sin_t), i as f64, radius);
        lo = lo.max(1 - px);
        hi = hi.min(w - 2 - px);
        while lo <= hi && grid(i, lo).is_none() {
            lo += 1;
        }
        while hi >= lo && grid(i, hi).is_none() {
            hi -= 1;
        }
        if lo > hi {
            continue;
        }
        let row = (r * w + px) as usize;
        let (left, right) = ((row as i64 + lo) as usize, (row as i64 + hi) as usize);
        let (above, below) = (left - w as usize, left + w as usize);
        let n = right - left + 1;
        s.dx.extend(data[left + 1..=right + 1].iter().zip(&data[left - 1..right]).map(|(a, b)| a - b));
        s.dy.extend(data[above..above + n].iter().zip(&data[below..below + n]).map(|(a, b)| a - b));
        for j in lo..=hi {
            let (jf, if_) = (j as f32, i as f32);
            let c_rot = jf * cos_t - if_ * sin_t;
            let r_rot = jf * sin_t + if_ * cos_t;
            s.rbin.push(r_rot + D as f32 / 2.0 - 0.5);
            s.cbin.push(c_rot + D as f32 / 2.0 - 0.5);
            s.arg.push((c_rot * c_rot + r_rot * r_rot) * exp_scale);
        }
    }
    s.ori.extend(s.dx.iter().zip(&s.dy).map(|(&dx, &dy)| atan2_deg(dy, dx)));
    s.mag.extend(s.dx.iter().zip(&s.dy).zip(&s.arg).map(|((&dx, &dy), &a)| (dx * dx + dy * dy).sqrt() * exp_f32(a)));
    // The bin indices and fractions in straight loops over arrays (vectorizable): the grid
    // coordinates and orientations are replaced by their fractional parts in place, the index of
    // each sample's lowest (row, column, orientation) bin goes into `s.idx`.
    s.idx.clear();
    s.idx.extend(s.rbin.iter_mut().zip(s.cbin.iter_mut()).zip(s.ori.iter_mut()).map(|((rbin, cbin), ori)| {
        let obin = (*ori - angle_deg) * bins_per_rad;
        let (r0, c0, o0) = (floor_f32(*rbin), floor_f32(*cbin), floor_f32(obin));
        (*rbin, *cbin, *ori) = (*rbin - r0, *cbin - c0, obin - o0);
        // r0, c0 ≥ −1 (the grid test) and o0 ∈ [−N, N] (orientations in [0°, 360°]).
        let mut o0 = o0 as i32;
        o0 += i32::from(o0 < 0) * N as i32;
        o0 -= i32::from(o0 >= N as i32) * N as i32;
        (((r0 as i32 + 1) * (D as i32 + 2) + c0 as i32 + 1) * (N as i32 + 2) + o0) as u32
    }));
    let mut hist = [0.0f32; (D + 2) * (D + 2) * (N + 2)];
    for ((((&idx, &mag), &fr), &fc), &fo) in s.idx.iter().zip(&s.mag).zip(&s.rbin).zip(&s.cbin).zip(&s.ori) {
        let v_r1 = mag * fr;
        let v_r0 = mag - v_r1;
        let v_rc11 = v_r1 * fc;
        let v_rc10 = v_r1 - v_rc11;
        let v_rc01 = v_r0 * fc;
        let v_rc00 = v_r0 - v_rc01;
        let idx = idx as usize;
        for (base, v) in
            [(idx, v_rc00), (idx + N + 2, v_rc01), (idx + (D + 2) * (N + 2), v_rc10), (idx + (D + 3) * (N + 2), v_rc11)]
        {
            let v1 = v * fo;
            hist[base] += v - v1;
            hist[base + 1] += v1;
        }
    }
    let mut out = [0.0f32; 128];
    for i in 0..D {
        for j in 0..D {
            let idx = ((i + 1) * (D + 2) + j + 1) * (N + 2);
            hist[idx] += hist[idx + N];
            hist[idx + 1] += hist[idx + N + 1];
            for k in 0..N {
                out[(i * D + j) * N + k] = hist[idx + k];
            }
        }
    }
    let norm = out.iter().map(|v| v * v).sum::<f32>().sqrt();
    let thr = norm * MAG_THR;
    for v in out.iter_mut() {
        *v = v.min(thr);
    }
    let norm = out.iter().map(|v| v * v).sum::<f32>().sqrt();
    let f = INT_FCTR / norm.max(f32::EPSILON);
    for v in out.iter_mut() {
        *v = (*v * f).round().clamp(0.0, 255.0);
    }
    out
}

/// The gradient samples of a descriptor window: differences, grid coordinates and the
/// exponent of the Gaussian weight, then orientations and weighted magnitudes, then bin indices
/// and fractions. Kept between
/// keypoints so that its buffers are allocated once.
#[derive(Default)]
pub(crate) struct Samples {
    dx: Vec<f32>,
    dy: Vec<f32>,
    rbin: Vec<f32>,
    cbin: Vec<f32>,
    arg: Vec<f32>,
    ori: Vec<f32>,
    mag: Vec<f32>,
    idx: Vec<u32>,
}

impl Samples {
    fn clear(&mut self) {
        for v in
            [&mut self.dx, &mut self.dy, &mut self.rbin, &mut self.cbin, &mut self.arg, &mut self.ori, &mut self.mag]
        {
            v.clear();
        }
    }
}

/// The columns `j ∈ [−radius, radius]` of window row `i` where both rotated coordinates
/// `a j + b` (`a = cos θ, b = −i sin θ` for the column, `a = sin θ, b = i cos θ` for the row)
/// lie in the grid's open interval `(−D/2 − ½, D/2 + ½)`, widened by one column on each side against
/// rounding; an almost axis-parallel coordinate does not restrict the columns.
fn column_bounds(cos_t: f64, sin_t: f64, i: f64, radius: i64) -> (i64, i64) {
    let half = D as f64 / 2.0 + 0.5;
    let (mut lo, mut hi) = (-radius as f64, radius as f64);
    for (a, b) in [(cos_t, -i * sin_t), (sin_t, i * cos_t)] {
        if a.abs() < 1e-6 {
            continue;
        }
        let (p, q) = ((-half - b) / a, (half - b) / a);
        lo = lo.max(p.min(q).floor() - 1.0);
        hi = hi.min(p.max(q).ceil() + 1.0);
    }
    (lo.max(-radius as f64) as i64, hi.min(radius as f64) as i64)
}

/// `eˣ` for `x ∈ [−87, 88]` (clamped outside), within 2 units in the last place: `x = n ln 2 + f`
/// with `n` the nearest integer to `x / ln 2` (by the `1.5 · 2²³` rounding trick, whose sum also
/// holds `n` in its low bits) and `|f| ≤ ln 2 / 2`, Cephes' degree-6 polynomial for `eᶠ`, and
/// `2ⁿ` written straight into the exponent bits. Plain arithmetic that vectorizes, unlike the
/// library call; the Gaussian weights of SIFT need no more.
#[inline]
pub(crate) fn exp_f32(x: f32) -> f32 {
    const MAGIC: f32 = 12_582_912.0;
    const P: [f32; 6] = [1.987_569_1e-4, 1.398_199_9e-3, 8.333_452e-3, 4.166_579_6e-2, 1.666_666_5e-1, 5e-1];
    let x = x.clamp(-87.0, 88.0);
    let t = x * std::f32::consts::LOG2_E + MAGIC;
    let n = t - MAGIC;
    let f = x - n * 0.693_359_4 - n * -2.121_944_4e-4;
    let p = ((((P[0] * f + P[1]) * f + P[2]) * f + P[3]) * f + P[4]) * f + P[5];
    let e = p * f * f + f + 1.0;
    let bits = (t.to_bits() as i32).wrapping_sub(MAGIC.to_bits() as i32);
    e * f32::from_bits(((bits + 127) << 23) as u32)
}

/// `atan2(y, x)` in degrees in [0, 360], within 0.005°: an odd polynomial of degree 7 for
/// `atan c` on `c ∈ [0, 1]` (coefficients fitted to minimise the largest error), and the octant
/// symmetries `atan(1/c) = 90° − atan c`, `180° − a` for `x < 0`, `360° − a` for `y < 0`. The
/// gradient orientations of SIFT need no more (its bins are 10° and 45° wide), and the library
/// call costs several times as much.
#[inline]
pub(crate) fn atan2_deg(y: f32, x: f32) -> f32 {
    const P: [f32; 4] = [57.250_637, -18.400_9, 8.377_687, -2.231_998];
    let (ax, ay) = (x.abs(), y.abs());
    let c = ax.min(ay) / (ax.max(ay) + f32::MIN_POSITIVE);
    let c2 = c * c;
    let mut a = (((P[3] * c2 + P[2]) * c2 + P[1]) * c2 + P[0]) * c;
    if ax < ay {
        a = 90.0 - a;
    }
    if x < 0.0 {
        a = 180.0 - a;
    }
    if y < 0.0 {
        a = 360.0 - a;
    }
    a
}

#[cfg(test)]
mod tests {
    use super::{atan2_deg, column_bounds, exp_f32};

    #[test]
    fn the_polynomial_atan2_is_within_0_005_degrees_on_every_octant() {
        let mut worst = 0.0f64;
        for i in 0..=400 {
            for j in 0..=400 {
                let (x, y) = ((i - 200) as f32 * 0.37, (j - 200) as f32 * 0.53);
                if x == 0.0 && y == 0.0 {
                    continue;
                }
                let got = f64::from(atan2_deg(y, x));
                assert!((0.0..=360.0).contains(&got), "{got}");
                let want = f64::from(y).atan2(f64::from(x)).to_degrees().rem_euclid(360.0);
                let d = (got - want).abs();
                worst = worst.max(d.min(360.0 - d));
            }
        }
        assert!(worst < 0.005, "{worst}°");
        assert_eq!(atan2_deg(0.0, 0.0), 0.0);
        assert_eq!(atan2_deg(0.0, -2.0), 180.0);
        assert_eq!(atan2_deg(3.0, 0.0), 90.0);
    }

    #[test]
    fn the_polynomial_exp_is_within_2_ulp_of_the_true_value() {
        let mut worst = 0.0f64;
        for i in 0..=200_000 {
            let x = -87.0 + 175.0 * f64::from(i) / 200_000.0;
            let got = f64::from(exp_f32(x as f32));
            let want = f64::from(x as f32).exp();
            worst = worst.max((got - want).abs() / want);
        }
        // 2 ulp of an f32 is 2 · 2⁻²³ ≈ 2.4e-7 relative.
        assert!(worst < 2.4e-7, "{worst}");
        assert_eq!(exp_f32(0.0), 1.0);
        assert_eq!(exp_f32(-1000.0), exp_f32(-87.0));
    }

    #[test]
    fn the_column_bounds_hold_every_column_inside_the_grid() {
        // Against the definition: every j with both rotated coordinates inside the grid lies
        // within the bounds, for angles including the axis-parallel ones.
        for deg in [0.0f64, 1e-7, 30.0, 45.0, 90.0, 137.0, 180.0, 270.0, 359.9] {
            let (s, c) = deg.to_radians().sin_cos();
            let (s, c) = (s / 4.5, c / 4.5);
            let radius = 16;
            for i in -radius..=radius {
                let (lo, hi) = column_bounds(c, s, i as f64, radius);
                for j in -radius..=radius {
                    let (cr, rr) = (j as f64 * c - i as f64 * s, j as f64 * s + i as f64 * c);
                    if cr.abs() < 2.5 && rr.abs() < 2.5 {
                        assert!(lo <= j && j <= hi, "{deg}° row {i}: {j} outside {lo}..{hi}");
                    }
                }
            }
        }
    }
}
