//! Every image basic, edge and line function on every image size from 0×0 to 20×20 (random and
//! constant pixels) and on out-of-range parameters: no panic, sizes kept, empty in → empty out.

use proptest::prelude::*;
use sensorkit::vision::{
    canny, gaussian_blur, gaussian_blur_f32, gaussian_pyramid, hough_lines, hough_segments, pyr_down, sobel_3x3,
    sobel_3x3_f32, vertical_edges, CannyParams, GaussianParams, GrayImage, HoughLinesParams, HoughSegmentsParams,
    Image, PinholeCamera, VerticalEdgeParams,
};

fn run_everything(img: &GrayImage) {
    let (w, h) = (img.width(), img.height());
    let blur = gaussian_blur(img.view(), &GaussianParams { sigma: 1.5, ksize: 0 }).unwrap();
    assert_eq!((blur.width(), blur.height()), (w, h));
    let blur_f = gaussian_blur_f32(img.to_f32().view(), &GaussianParams { sigma: 0.8, ksize: 7 }).unwrap();
    assert_eq!((blur_f.width(), blur_f.height()), (w, h));
    let g = sobel_3x3(img.view());
    assert_eq!((g.dx.width(), g.dy.height()), (w, h));
    let gf = sobel_3x3_f32(img.to_f32().view());
    assert_eq!((gf.dx.width(), gf.dy.height()), (w, h));
    let d = pyr_down(img.view());
    assert_eq!((d.width(), d.height()), (w.div_ceil(2), h.div_ceil(2)));
    let levels = gaussian_pyramid(img.view(), 4);
    assert_eq!(levels.is_empty(), img.is_empty());
    for l2 in [false, true] {
        let e = canny(img.view(), &CannyParams { low: 10.0, high: 30.0, l2_gradient: l2, blur_sigma: 0.0 }).unwrap();
        assert_eq!((e.edges.width(), e.edges.height()), (w, h));
        if img.is_empty() {
            assert_eq!(e.n_edges, 0);
        }
        let lines = hough_lines(e.edges.view(), &HoughLinesParams { threshold: 2, ..Default::default() }).unwrap();
        assert!(lines.lines.iter().all(|l| l.votes > 2 && l.theta >= 0.0 && l.theta < std::f64::consts::PI));
        let segs = hough_segments(
            e.edges.view(),
            &HoughSegmentsParams { threshold: 2, min_length: 2.0, ..Default::default() },
        )
        .unwrap();
        for s in &segs.segments {
            for p in [s.start, s.end] {
                assert!(p[0] >= 0 && (p[0] as usize) < w && p[1] >= 0 && (p[1] as usize) < h);
            }
        }
        let cam = PinholeCamera::new(10.0, 10.0, w as f64 / 2.0, h as f64 / 2.0, [-0.2, 0.05, 0.0, 0.0, 0.0]).unwrap();
        let v =
            vertical_edges(e.edges.view(), &cam, &VerticalEdgeParams { threshold: 2, ..Default::default() }).unwrap();
        assert!(v.edges.iter().all(|e| e.bearing.is_finite() && e.sigma > 0.0));
        if img.is_empty() {
            assert!(lines.lines.is_empty() && segs.segments.is_empty() && v.edges.is_empty());
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 120, ..ProptestConfig::default() })]
    #[test]
    fn every_function_survives_every_small_image(w in 0usize..=20, h in 0usize..=20, seed in any::<u64>()) {
        let img = Image::from_fn(w, h, |x, y| {
            let v = (x as u64 * 0x9E37_79B9 + y as u64 * 0x85EB_CA6B) ^ seed;
            (v.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 56) as u8
        });
        run_everything(&img);
    }
}

#[test]
fn constant_images_of_every_small_size_have_no_edges_or_lines() {
    for w in 0..=20 {
        for h in 0..=20 {
            for value in [0u8, 128, 255] {
                let img = GrayImage::filled(w, h, value);
                run_everything(&img);
                let e = canny(img.view(), &CannyParams::default()).unwrap();
                assert_eq!(e.n_edges, 0, "{w}×{h} = {value}");
                let b = gaussian_blur(img.view(), &GaussianParams::default()).unwrap();
                assert!(b.as_slice().iter().all(|&v| v == value));
            }
        }
    }
}

#[test]
fn out_of_range_parameters_are_errors() {
    let img = GrayImage::filled(8, 8, 3);
    assert!(canny(img.view(), &CannyParams { low: -1.0, ..Default::default() }).is_err());
    assert!(canny(img.view(), &CannyParams { high: f64::INFINITY, ..Default::default() }).is_err());
    assert!(gaussian_blur(img.view(), &GaussianParams { sigma: 1.0, ksize: 2 }).is_err());
    assert!(gaussian_blur(img.view(), &GaussianParams { sigma: f64::NAN, ksize: 0 }).is_err());
    assert!(hough_lines(img.view(), &HoughLinesParams { rho: -1.0, ..Default::default() }).is_err());
    assert!(hough_lines(img.view(), &HoughLinesParams { theta: 0.0, ..Default::default() }).is_err());
    assert!(hough_segments(img.view(), &HoughSegmentsParams { max_gap: -2.0, ..Default::default() }).is_err());
    assert!(hough_segments(img.view(), &HoughSegmentsParams { threshold: 0, ..Default::default() }).is_err());
    assert!(PinholeCamera::new(-1.0, 1.0, 0.0, 0.0, [0.0; 5]).is_err());
    let cam = PinholeCamera::new(1.0, 1.0, 0.0, 0.0, [0.0; 5]).unwrap();
    assert!(vertical_edges(img.view(), &cam, &VerticalEdgeParams { max_tilt: 2.0, ..Default::default() }).is_err());
}
