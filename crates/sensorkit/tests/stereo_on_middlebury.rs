//! Dense stereo on real Middlebury pairs: the bad-pixel rates of the default matchers stay
//! below fixed thresholds (tsukuba, venus), and SGM depth on motorcycle-2014 matches the
//! ground-truth depth through the real calibration.
//!
//! Thresholds sit a few points above the rates measured when they were set
//! (docs/benchmarks/stereo.md), so a regression of the matchers fails the test.

use sensorkit::io::image_file::read_gray_image;
use sensorkit::io::pfm::read_pfm;
use sensorkit::io::stereo_files::{read_gray_values, read_middlebury_calib};
use sensorkit::vision::stereo::{
    block_matching, evaluate_disparity, semi_global_matching, BlockMatchingParams, SgmParams,
};
use sensorkit::vision::Image;
use std::path::Path;

fn pair(dir: &Path, l: &str, r: &str) -> (Image<u8>, Image<u8>) {
    (read_gray_image(&dir.join(l)).unwrap(), read_gray_image(&dir.join(r)).unwrap())
}

fn truth(path: &Path, divisor: f32) -> Image<f32> {
    read_gray_values(path).unwrap().map(|v| v / divisor)
}

#[test]
fn sgm_and_block_matching_stay_below_bad_pixel_thresholds_on_tsukuba_and_venus() {
    let Some(mb) = sensorkit::testdata::dataset("middlebury-stereo") else { return };
    // (scene, left, right, GT, GT divisor, disparities, max bad-2 SGM, max bad-2 BM)
    let cases = [
        ("tsukuba", "im3.png", "im4.png", "disp3.pgm", 16.0, 16, 0.16, 0.15),
        ("venus", "im2.png", "im6.png", "disp2.pgm", 8.0, 32, 0.11, 0.19),
    ];
    for (scene, l, r, gt, div, ndisp, max_sgm, max_bm) in cases {
        let dir = mb.join(scene);
        let (left, right) = pair(&dir, l, r);
        let gt = truth(&dir.join(gt), div);
        let sgm =
            semi_global_matching(left.view(), right.view(), &SgmParams { max_disparity: ndisp, ..Default::default() })
                .unwrap();
        let s = evaluate_disparity(&sgm.disparity, &gt, None).unwrap();
        println!("{scene} SGM: bad-1 {:.3} bad-2 {:.3} density {:.3}", s.bad1, s.bad2, s.density);
        assert!(s.bad2 < max_sgm, "{scene} SGM bad-2 {} ≥ {max_sgm}", s.bad2);
        let bm = block_matching(
            left.view(),
            right.view(),
            &BlockMatchingParams { max_disparity: ndisp, ..Default::default() },
        )
        .unwrap();
        let b = evaluate_disparity(&bm.disparity, &gt, None).unwrap();
        println!("{scene} BM: bad-1 {:.3} bad-2 {:.3} density {:.3}", b.bad1, b.bad2, b.density);
        assert!(b.bad2 < max_bm, "{scene} BM bad-2 {} ≥ {max_bm}", b.bad2);
    }
}

#[test]
fn sgm_depth_on_motorcycle_matches_the_ground_truth_depth() {
    let Some(mb) = sensorkit::testdata::dataset("middlebury-stereo") else { return };
    let dir = mb.join("motorcycle-2014");
    let rig = read_middlebury_calib(&dir.join("calib.txt")).unwrap();
    let (left, right) = pair(&dir, "motorcycle_left.png", "motorcycle_right.png");
    let gt = read_pfm(&dir.join("disp0GT.pfm")).unwrap();
    let d = semi_global_matching(left.view(), right.view(), &SgmParams::default()).unwrap();
    let mut rel: Vec<f64> = d
        .disparity
        .as_slice()
        .iter()
        .zip(gt.as_slice())
        .filter(|(e, t)| e.is_finite() && t.is_finite())
        .map(|(&e, &t)| {
            let (z, zt) = (rig.depth(f64::from(e)).unwrap(), rig.depth(f64::from(t)).unwrap());
            (z - zt).abs() / zt
        })
        .collect();
    rel.sort_by(f64::total_cmp);
    let median = rel[rel.len() / 2];
    let p90 = rel[rel.len() * 9 / 10];
    println!("motorcycle: {} pixels, median relative depth error {median:.4}, 90th percentile {p90:.4}", rel.len());
    // Measured 0.35 % median; one pixel of disparity at d + doffs ≈ 70 px is 1.4 %.
    assert!(median < 0.01, "{median}");
    assert!(rel.len() > 250_000, "{}", rel.len());
}
