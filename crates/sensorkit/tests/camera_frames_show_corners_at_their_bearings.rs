//! The simulator's camera frames through the vision front-end: a rendered corner comes back as
//! a vertical edge at its true bearing, within the edge's own σ.
#![allow(clippy::unwrap_used)]

use sensorkit::geometry::{Point2, Pose2};
use sensorkit::sim::{render_camera_frame, scenario, visible_corners, CameraRenderParams, Polygon, World};
use sensorkit::vision::{
    canny, vertical_edges, CannyParams, GrayImage, Image, PinholeCamera, VerticalEdge, VerticalEdgeParams,
};

fn edges(world: &World, pose: &Pose2, p: &CameraRenderParams) -> Vec<VerticalEdge> {
    let f = render_camera_frame(world, pose, p).unwrap();
    let img: GrayImage = Image::from_vec(f.width, f.height, f.pixels).unwrap();
    let e = canny(img.view(), &CannyParams::default()).unwrap();
    let k = p.intrinsics;
    let cam = PinholeCamera::new(k.fx, k.fy, k.cx, k.cy, [0.0; 5]).unwrap();
    vertical_edges(e.edges.view(), &cam, &VerticalEdgeParams::default()).unwrap().edges
}

#[test]
fn the_far_corners_of_a_room_are_found_at_their_true_bearings_within_sigma() {
    let room = Polygon::room(
        vec![Point2::new(0.0, 0.0), Point2::new(6.0, 0.0), Point2::new(6.0, 4.0), Point2::new(0.0, 4.0)],
        Some(2.5),
    );
    let world = World { polygons: vec![room], landmarks: vec![], ceiling_height: Some(2.5) };
    let p = CameraRenderParams::default();
    // Several headings, so that the corners fall at different sub-pixel positions.
    for theta in [0.0, 0.05, 0.113, -0.21] {
        let pose = Pose2::new(1.5, 2.0, theta);
        let found = edges(&world, &pose, &p);
        let corners = visible_corners(&world, &pose, &p);
        assert_eq!(corners.len(), 2, "the east corners are in view at θ = {theta}");
        for (c, beta) in corners {
            let e = found
                .iter()
                .min_by(|a, b| (a.bearing - beta).abs().total_cmp(&(b.bearing - beta).abs()))
                .unwrap_or_else(|| panic!("no edge at θ = {theta}"));
            // Canny puts the step on the column nearest it (columns are the mean of 4 rays),
            // so the error is at most half a pixel: half the 1-pixel σ of the bearing.
            assert!(
                (e.bearing - beta).abs() <= e.sigma,
                "corner {c:?} at θ = {theta}: edge {:.5} rad, truth {beta:.5} rad, σ {:.5}",
                e.bearing,
                e.sigma
            );
        }
    }
}

#[test]
fn the_office_frames_have_vertical_edges_mostly_at_true_corners() {
    let sc = scenario("office").unwrap();
    let p = CameraRenderParams::default();
    let (mut matched, mut total) = (0, 0);
    for pose in [Pose2::new(4.0, 6.0, 0.0), Pose2::new(28.5, 8.0, 1.5), Pose2::new(21.0, 16.0, 1.5)] {
        let corners = visible_corners(&sc.world, &pose, &p);
        for e in edges(&sc.world, &pose, &p) {
            total += 1;
            matched += usize::from(corners.iter().any(|c| (c.1 - e.bearing).abs() < 1f64.to_radians()));
        }
    }
    // Edges that are no corner come from depth steps (a door seen through); most are corners.
    assert!(total >= 6 && 2 * matched >= total, "{matched} of {total} edges at true corners");
}
