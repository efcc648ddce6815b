//! The main job's report: its SVG parses, it holds the series it promises, and its captions
//! and warnings follow what there is to draw.

use super::{run_report, RunFigures, ScanFigure};
use nalgebra::Matrix3;
use sensorkit_core::geometry::{Point2, Pose2, Segment2};
use sensorkit_core::trajectory::{Trajectory, TrajectoryPoint};

fn path(dy: f64, sigma: f64) -> Trajectory {
    let points = (0..50)
        .map(|i| TrajectoryPoint {
            t: i as f64,
            pose: Pose2::new(0.2 * i as f64, dy * i as f64, 0.0),
            cov: Some(Matrix3::identity() * (sigma * (1 + i) as f64).powi(2)),
        })
        .collect();
    Trajectory::new(points).unwrap()
}

/// The top-level `<svg>` documents of the page, each parsed.
fn svgs(html: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = html;
    while let Some(start) = rest.find("<svg xmlns") {
        let tail = &rest[start..];
        // Figures nest one `<svg class="data">`: the document ends at the second `</svg>`.
        let first = tail.find("</svg>").unwrap() + 6;
        let second = first + tail[first..].find("</svg>").unwrap() + 6;
        out.push(tail[..second].to_string());
        rest = &tail[second..];
    }
    out
}

fn strokes(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("path") && n.ancestors().any(|a| a.attribute("class") == Some("data")))
        .filter_map(|n| n.attribute("stroke").map(str::to_string))
        .collect()
}

fn legend(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("text") && n.ancestors().any(|a| a.attribute("class") == Some("legend")))
        .filter_map(|n| n.text().map(str::to_string))
        .collect()
}

#[test]
fn a_simulated_run_report_draws_truth_dead_reckoning_and_the_estimate_and_parses_as_svg() {
    let (truth, dr, est) = (path(0.0, 0.0), path(0.05, 0.02), path(0.001, 0.005));
    let scan = ScanFigure {
        t: 3.0,
        points: vec![Point2::new(1.0, 0.0), Point2::new(1.0, 1.0)],
        methods: vec![("split-merge".into(), vec![Segment2::new(Point2::new(1.0, 0.0), Point2::new(1.0, 1.0))])],
    };
    let f = RunFigures {
        source: "test".into(),
        truth: Some(&truth),
        dead_reckoning: Some(&dr),
        estimate: Some((&est, "EKF-SLAM".into())),
        scan: Some(scan),
        nees: (0..50).map(|i| (i as f64, 2.0 + (i % 3) as f64)).collect(),
        nis: (0..50).map(|i| (i as f64, 4.0, 4)).collect(),
        ate: Some((0.01, 1.0)),
        stages: vec![("EKF-SLAM".into(), 0.5)],
        ..Default::default()
    };
    let html = run_report(&f).to_html();
    let docs = svgs(&html);
    // Trajectory, one scan figure per method, NEES, NIS.
    assert_eq!(docs.len(), 4, "{}", docs.len());
    let s = strokes(&docs[0]);
    for (colour, what) in [("#000000", "truth"), ("#ff7f0e", "dead reckoning"), ("#2ca02c", "estimate")] {
        assert!(s.iter().any(|c| c == colour), "no {what} path ({colour}) in {s:?}");
    }
    // Truth is drawn after (over) the estimate.
    let last_truth = s.iter().rposition(|c| c == "#000000").unwrap();
    let last_est = s.iter().rposition(|c| c == "#2ca02c").unwrap();
    assert!(last_truth > last_est);
    let l = legend(&docs[0]);
    for entry in ["truth", "dead reckoning", "dead reckoning 2σ", "EKF-SLAM", "EKF-SLAM 2σ"] {
        assert!(l.iter().any(|t| t == entry), "legend lacks {entry}: {l:?}");
    }
    assert!(legend(&docs[2]).iter().any(|t| t.contains("χ²₃")), "NEES band in the legend");
    assert!(html.contains("The true path") && !html.contains("class=\"warning\""));
    assert!(!html.contains(">-0<") && !html.contains(">−0<"));
}

#[test]
fn a_real_log_report_promises_no_truth_and_warns_when_the_estimate_diverges() {
    let (dr, est) = (path(0.05, 0.5), path(0.3, 0.001));
    let f = RunFigures {
        source: "a real log".into(),
        dead_reckoning: Some(&dr),
        estimate: Some((&est, "EKF-SLAM".into())),
        truth_note: Some("The log's reference poses are its own odometry.".into()),
        ..Default::default()
    };
    let html = run_report(&f).to_html();
    assert!(!html.contains("true path") && !html.contains("NEES of"), "no truth, no truth figures");
    assert!(html.contains("class=\"warning\"") && html.contains("its own odometry"));
    // Dead reckoning's ellipses reach 50 m, but the frame fits the paths (≤ 15 m tall).
    let doc = svgs(&html).remove(0);
    let parsed = roxmltree::Document::parse(&doc).unwrap();
    let ticks: Vec<f64> = parsed
        .descendants()
        .filter(|n| n.has_tag_name("text") && n.attribute("text-anchor") == Some("end"))
        .filter_map(|n| n.text().and_then(|t| t.replace('−', "-").parse().ok()))
        .collect();
    assert!(ticks.iter().all(|v| v.abs() < 30.0), "y ticks {ticks:?}");

    let truth = path(0.0, 0.0);
    let diverged = RunFigures { truth: Some(&truth), truth_note: None, ate: Some((5.0, 1.0)), ..f };
    let html = run_report(&diverged).to_html();
    assert!(html.contains("has diverged"));
}

#[test]
fn the_sonar_and_camera_figures_draw_their_votes_frame_and_edges() {
    use super::{CameraFigure, SonarFigure, VoteGrid};
    // A 4 × 3 vote grid rotated by 90°: cell (i, j) at (−j, i) in the world.
    let votes = VoteGrid {
        world_from_grid: Pose2::new(0.0, 0.0, std::f64::consts::FRAC_PI_2),
        first: [0.0, 0.0],
        cell: [1.0, 1.0],
        nx: 4,
        ny: 3,
        values: vec![0.0, 2.0, 3.0, 9.0, 0.0, 0.0, 5.0, 1.0, 0.0, 0.0, 0.0, 12.0],
    };
    let sonar = SonarFigure {
        t: (10.0, 25.0),
        votes,
        corners: vec![Point2::new(-2.0, 3.0)],
        walls: vec![Segment2::new(Point2::new(-3.0, 0.0), Point2::new(-3.0, 3.0))],
        path: vec![Point2::new(0.0, 0.0), Point2::new(0.5, 0.0)],
        ring: "test ring".into(),
        poses: "dead reckoning".into(),
    };
    let camera = CameraFigure {
        t: 5.0,
        size: [8, 6],
        pixels: (0..48).map(|i| if i % 8 < 4 { 60 } else { 180 }).collect(),
        edges: vec![(vec![[3.5, 0.0], [3.5, 5.0]], 0.01, 0.005)],
        world_from_camera: Pose2::identity(),
        corners: vec![Point2::new(3.0, 0.03)],
        field_of_view: (0.6, -0.6),
    };
    let f = RunFigures { source: "test".into(), sonar: Some(sonar), camera: Some(camera), ..Default::default() };
    let html = run_report(&f).to_html();
    let docs = svgs(&html);
    assert_eq!(docs.len(), 3, "sonar, camera frame, top view");
    // Five vote levels of cells with ≥ 2 returns: 2, 3, 5, 9 and 12 fall in four of them.
    let doc = roxmltree::Document::parse(&docs[0]).unwrap();
    let cells: usize = doc
        .descendants()
        .filter(|n| n.has_tag_name("path"))
        .filter_map(|n| n.attribute("d"))
        .filter(|d| {
            d.ends_with('Z')
                && d.matches('M').count() == d.matches('Z').count()
                && d.matches('L').count() == 3 * d.matches('M').count()
        })
        .map(|d| d.matches('Z').count())
        .sum();
    assert!(cells >= 5, "{cells} vote cells");
    assert!(legend(&docs[0]).iter().any(|t| t == "corners found") && html.contains("test ring"));
    // The frame: one path per gray level, the edge over it, and pixel axes.
    assert!(docs[1].contains("fill=\"#3c3c3c\"") && docs[1].contains("fill=\"#b4b4b4\""));
    assert!(docs[1].contains("M4.00,0.50L4.00,5.50") && docs[1].contains("u (px)"));
    assert!(legend(&docs[2]).iter().any(|t| t == "true corner in view"));
}
