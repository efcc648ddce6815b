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

/// The descriptor of a keypoint at `xy` (pixels of `g`) with orientation `angle_deg` and scale `scale`.
pub(crate) fn sift_descriptor(g: &Image<f32>, xy: [f32; 2], angle_deg: f32, scale: f32) -> [f32; 128] {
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
    // First the window's samples inside the grid, then their orientations, magnitudes and
    // weights in straight loops over arrays (vectorizable), then the trilinear votes.
    let mut s = Samples::default();
    for i in -radius..=radius {
        for j in -radius..=radius {
            let (jf, if_) = (j as f32, i as f32);
            let c_rot = jf * cos_t - if_ * sin_t;
            let r_rot = jf * sin_t + if_ * cos_t;
            let rbin = r_rot + D as f32 / 2.0 - 0.5;
            let cbin = c_rot + D as f32 / 2.0 - 0.5;
            let (r, c) = (py + i, px + j);
            if !(rbin > -1.0
                && rbin < D as f32
                && cbin > -1.0
                && cbin < D as f32
                && r > 0
                && r < h - 1
                && c > 0
                && c < w - 1)
            {
                continue;
            }
            let k = (r * w + c) as usize;
            s.dx.push(data[k + 1] - data[k - 1]);
            s.dy.push(data[k - w as usize] - data[k + w as usize]);
            s.rbin.push(rbin);
            s.cbin.push(cbin);
            s.arg.push((c_rot * c_rot + r_rot * r_rot) * exp_scale);
        }
    }
    let n = s.dx.len();
    let (mut ori, mut mag) = (vec![0f32; n], vec![0f32; n]);
    for (((o, m), &dx), &dy) in ori.iter_mut().zip(mag.iter_mut()).zip(&s.dx).zip(&s.dy) {
        *o = atan2_deg(dy, dx);
        *m = (dx * dx + dy * dy).sqrt();
    }
    for (m, &a) in mag.iter_mut().zip(&s.arg) {
        *m *= a.exp();
    }
    let mut hist = [0.0f32; (D + 2) * (D + 2) * (N + 2)];
    for (((&ori, &mag), &rbin), &cbin) in ori.iter().zip(&mag).zip(&s.rbin).zip(&s.cbin) {
        {
            let obin = (ori - angle_deg) * bins_per_rad;
            let (r0, c0, o0) = (floor_f32(rbin), floor_f32(cbin), floor_f32(obin));
            let (fr, fc, fo) = (rbin - r0, cbin - c0, obin - o0);
            let mut o0 = o0 as i64;
            if o0 < 0 {
                o0 += N as i64;
            }
            if o0 >= N as i64 {
                o0 -= N as i64;
            }
            let (r0, c0, o0) = ((r0 as i64 + 1) as usize, (c0 as i64 + 1) as usize, o0 as usize);
            let v_r1 = mag * fr;
            let v_r0 = mag - v_r1;
            let v_rc11 = v_r1 * fc;
            let v_rc10 = v_r1 - v_rc11;
            let v_rc01 = v_r0 * fc;
            let v_rc00 = v_r0 - v_rc01;
            let idx = (r0 * (D + 2) + c0) * (N + 2) + o0;
            for (base, v) in [
                (idx, v_rc00),
                (idx + N + 2, v_rc01),
                (idx + (D + 2) * (N + 2), v_rc10),
                (idx + (D + 3) * (N + 2), v_rc11),
            ] {
                let v1 = v * fo;
                hist[base] += v - v1;
                hist[base + 1] += v1;
            }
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
/// exponent of the Gaussian weight.
#[derive(Default)]
struct Samples {
    dx: Vec<f32>,
    dy: Vec<f32>,
    rbin: Vec<f32>,
    cbin: Vec<f32>,
    arg: Vec<f32>,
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
    use super::atan2_deg;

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
}
