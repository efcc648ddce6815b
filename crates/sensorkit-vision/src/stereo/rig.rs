//! The rectified pinhole stereo rig, and its parsing from Middlebury and KITTI calibration text.
//!
//! After rectification both cameras share the focal length `f` and the row `cy`; the right
//! camera sits `b` metres to the right of the left one. Middlebury images may also have
//! different principal points in x (`doffs = cx_right − cx_left`), so the disparity that
//! triangulates is `d = u_L − u_R + doffs`.

use sensorkit_core::error::{Error, Result};

/// A rectified pinhole stereo pair (pixels and metres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StereoRig {
    /// Focal length in pixels (both cameras, both axes).
    pub focal_px: f64,
    /// Principal point column of the left camera, pixels.
    pub cx: f64,
    /// Principal point row (both cameras), pixels.
    pub cy: f64,
    /// Baseline in metres (> 0): the right camera's offset along the left camera's x axis.
    pub baseline: f64,
    /// `cx_right − cx_left` in pixels (Middlebury's `doffs`; 0 for KITTI and most rigs).
    pub doffs_px: f64,
}

impl StereoRig {
    /// A rig with `doffs = 0`; fails unless f and b are finite and positive and cx, cy finite.
    pub fn new(focal_px: f64, cx: f64, cy: f64, baseline: f64) -> Result<Self> {
        Self { focal_px, cx, cy, baseline, doffs_px: 0.0 }.validated()
    }

    /// The same rig with `doffs` set.
    pub fn with_doffs(self, doffs_px: f64) -> Result<Self> {
        Self { doffs_px, ..self }.validated()
    }

    /// Checks every field: f > 0, b > 0, all finite.
    pub fn validated(self) -> Result<Self> {
        sensorkit_core::error::ensure_positive(self.focal_px, "stereo focal length")?;
        sensorkit_core::error::ensure_positive(self.baseline, "stereo baseline")?;
        sensorkit_core::error::ensure_finite(self.cx, "stereo cx")?;
        sensorkit_core::error::ensure_finite(self.cy, "stereo cy")?;
        sensorkit_core::error::ensure_finite(self.doffs_px, "stereo doffs")?;
        Ok(self)
    }

    /// `f · b`, the constant of `z = f·b/d` (pixel·metres).
    pub fn focal_baseline(&self) -> f64 {
        self.focal_px * self.baseline
    }

    /// Depth of an image disparity `d` (u_L − u_R): `z = f·b/(d + doffs)`, or `None` unless
    /// `d + doffs > 0` and finite.
    pub fn depth(&self, disparity_px: f64) -> Option<f64> {
        let d = disparity_px + self.doffs_px;
        (d > 0.0 && d.is_finite()).then(|| self.focal_baseline() / d)
    }

    /// Parses a Middlebury `calib.txt`.
    ///
    /// Two layouts are accepted: the 2014 one (`cam0=[f 0 cx; 0 f cy; 0 0 1]`, `doffs=…`,
    /// `baseline=…` in millimetres) and the key/value one of the down-sampled copy in
    /// `shared/data` (`focal_length_px`, `principal_point_x_px`, `principal_point_y_px`,
    /// `principal_point_dx_px`, `baseline_mm`). Lines starting with `#` are comments.
    pub fn from_middlebury_calib(text: &str) -> Result<Self> {
        let mut f = None;
        let mut cx = None;
        let mut cy = None;
        let mut doffs = None;
        let mut baseline_mm = None;
        for raw in text.lines() {
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let (key, value) = match line.split_once('=') {
                Some((k, v)) => (k.trim(), v.trim()),
                None => match line.split_once(char::is_whitespace) {
                    Some((k, v)) => (k.trim(), v.trim()),
                    None => continue,
                },
            };
            let number = |v: &str| -> Result<f64> {
                v.parse::<f64>().map_err(|_| Error::invalid(format!("calibration key {key}: \"{v}\" is not a number")))
            };
            match key {
                "cam0" => {
                    let nums: Vec<f64> = value
                        .trim_matches(|c| c == '[' || c == ']')
                        .split(|c: char| c == ';' || c.is_whitespace())
                        .filter(|s| !s.is_empty())
                        .map(number)
                        .collect::<Result<_>>()?;
                    if nums.len() != 9 {
                        return Err(Error::invalid(format!("cam0 has {} numbers, expected 9", nums.len())));
                    }
                    f = Some(nums[0]);
                    cx = Some(nums[2]);
                    cy = Some(nums[5]);
                }
                "doffs" | "principal_point_dx_px" => doffs = Some(number(value)?),
                "baseline" | "baseline_mm" => baseline_mm = Some(number(value)?),
                "focal_length_px" => f = Some(number(value)?),
                "principal_point_x_px" => cx = Some(number(value)?),
                "principal_point_y_px" => cy = Some(number(value)?),
                _ => {}
            }
        }
        let missing = |name: &str| Error::invalid(format!("Middlebury calibration has no {name}"));
        let rig = Self {
            focal_px: f.ok_or_else(|| missing("focal length (cam0 or focal_length_px)"))?,
            cx: cx.ok_or_else(|| missing("principal point x"))?,
            cy: cy.ok_or_else(|| missing("principal point y"))?,
            baseline: baseline_mm.ok_or_else(|| missing("baseline"))? / 1000.0,
            doffs_px: doffs.unwrap_or(0.0),
        };
        rig.validated()
    }

    /// Parses KITTI's `calib_cam_to_cam.txt` for the rectified pair (`left`, `right`), e.g.
    /// cameras 0 and 1 (gray) or 2 and 3 (colour).
    ///
    /// ```text
    /// P_rect_0j = [f 0 cx  −f·t_j; 0 f cy 0; 0 0 1 0],   b = (t_left − t_right)
    /// ```
    /// where `t_j = −P_rect_0j[0,3] / f` is camera j's x position in the rectified frame of
    /// camera 0.
    pub fn from_kitti_calib(text: &str, left: usize, right: usize) -> Result<Self> {
        let find = |cam: usize| -> Result<[f64; 12]> {
            let key = format!("P_rect_{cam:02}:");
            let line = text
                .lines()
                .find(|l| l.trim_start().starts_with(&key))
                .ok_or_else(|| Error::invalid(format!("KITTI calibration has no {key}")))?;
            let nums: Vec<f64> = line
                .trim_start()
                .trim_start_matches(&key)
                .split_whitespace()
                .map(|s| s.parse::<f64>().map_err(|_| Error::invalid(format!("{key} \"{s}\" is not a number"))))
                .collect::<Result<_>>()?;
            nums.try_into().map_err(|v: Vec<f64>| Error::invalid(format!("{key} has {} numbers, expected 12", v.len())))
        };
        let pl = find(left)?;
        let pr = find(right)?;
        let f = sensorkit_core::error::ensure_positive(pl[0], "KITTI P_rect focal length")?;
        // x position of each camera in camera 0's rectified frame: P[0,3] = −f·t.
        let (tl, tr) = (-pl[3] / f, -pr[3] / f);
        let rig = Self { focal_px: f, cx: pl[2], cy: pl[6], baseline: tr - tl, doffs_px: pr[2] - pl[2] };
        rig.validated()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn middlebury_2014_layout_is_parsed_with_doffs_and_millimetres() {
        let text = "cam0=[3997.684 0 1176.728; 0 3997.684 1011.728; 0 0 1]\n\
                    cam1=[3997.684 0 1307.839; 0 3997.684 1011.728; 0 0 1]\n\
                    doffs=131.111\nbaseline=193.001\nwidth=2964\n";
        let rig = StereoRig::from_middlebury_calib(text).unwrap();
        assert_eq!(rig.focal_px, 3997.684);
        assert_eq!((rig.cx, rig.cy), (1176.728, 1011.728));
        assert!((rig.baseline - 0.193001).abs() < 1e-12);
        assert_eq!(rig.doffs_px, 131.111);
        // depth = b·f/(d + doffs): 0.193001·3997.684/(100 + 131.111).
        assert!((rig.depth(100.0).unwrap() - 0.193001 * 3997.684 / 231.111).abs() < 1e-12);
    }

    #[test]
    fn kitti_gray_pair_has_the_documented_baseline() {
        let text = "P_rect_00: 7.215377e+02 0 6.095593e+02 0 0 7.215377e+02 1.728540e+02 0 0 0 1 0\n\
                    P_rect_01: 7.215377e+02 0 6.095593e+02 -3.875744e+02 0 7.215377e+02 1.728540e+02 0 0 0 1 0\n";
        let rig = StereoRig::from_kitti_calib(text, 0, 1).unwrap();
        assert!((rig.baseline - 387.5744 / 721.5377).abs() < 1e-12);
        assert_eq!(rig.doffs_px, 0.0);
        assert!(StereoRig::from_kitti_calib(text, 0, 2).is_err());
        // Swapping the cameras gives a negative baseline, which is refused.
        assert!(StereoRig::from_kitti_calib(text, 1, 0).is_err());
    }

    #[test]
    fn degenerate_rigs_are_refused() {
        assert!(StereoRig::new(500.0, 320.0, 240.0, 0.0).is_err());
        assert!(StereoRig::new(500.0, 320.0, 240.0, -0.1).is_err());
        assert!(StereoRig::new(f64::NAN, 320.0, 240.0, 0.1).is_err());
        assert!(StereoRig::new(500.0, f64::INFINITY, 240.0, 0.1).is_err());
        assert!(StereoRig::from_middlebury_calib("doffs=1\n").is_err());
        assert!(StereoRig::from_middlebury_calib("cam0=[1 2 3]\nbaseline=1").is_err());
        let rig = StereoRig::new(500.0, 320.0, 240.0, 0.1).unwrap();
        assert_eq!(rig.depth(0.0), None);
        assert_eq!(rig.depth(f64::NAN), None);
    }
}
