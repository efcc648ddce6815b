//! The main job through the real binary: the simulated default runs EKF-SLAM and writes its
//! folder, report and summary; a short real log gives the same kind of report without truth.
#![allow(clippy::unwrap_used)]

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn out_dir(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("sensorkit-run-cli-{}-{name}", std::process::id()))
}

fn run(args: &[&str], out: &Path) -> (Value, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_sensorkit")).args(args).arg("--out").arg(out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let printed: Value = serde_json::from_slice(&o.stdout).unwrap();
    let written: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(printed, written, "stdout and summary.json agree");
    (written, std::fs::read_to_string(out.join("report.html")).unwrap())
}

#[test]
fn run_on_the_built_in_scenario_maps_with_slam_far_better_than_dead_reckoning() {
    let out = out_dir("default");
    let (s, html) = run(&["run", "--seed", "3", "--quiet", "--mcap"], &out);
    let slam = s["ate_rmse"].as_f64().unwrap();
    let dr = s["dead_reckoning_ate_rmse"].as_f64().unwrap();
    // The office's walls and corners bound the error that odometry lets grow: a factor 20 is
    // far from both (seeds 1–3: 1–3 mm against 0.7–1.3 m).
    assert!(slam < dr / 20.0 && slam < 0.1, "SLAM {slam} m vs dead reckoning {dr} m");
    let nees = &s["nees"];
    assert!(nees["fraction_inside_95"].as_f64().unwrap() > 0.8, "{nees}");
    assert!(nees["median"].as_f64().unwrap() < 9.35, "{nees}");
    assert!(s["features_per_scan"]["lines"].as_f64().unwrap() > 2.0);
    assert!(s["landmarks"]["lines"].as_u64().unwrap() >= 10);
    for stage in ["simulation", "EKF-SLAM", "report", "MCAP"] {
        assert!(s["stages"][stage].as_f64().unwrap() >= 0.0, "stage {stage}");
    }
    for f in [
        "trajectory.jsonl",
        "trajectory.tum",
        "odometry.jsonl",
        "odometry.tum",
        "truth.tum",
        "map.json",
        "map.svg",
        "graph.g2o",
        "run.mcap",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    assert!(s["mcap"]["topics"]["/estimate"].as_u64().unwrap() > 100);
    assert_eq!(s["mcap"]["topics"]["/landmarks"], 1);
    for heading in ["Trajectory", "Map", "Line extraction on one scan", "Consistency", "Time per stage"] {
        assert!(html.contains(&format!("<h2>{heading}</h2>")), "{heading}");
    }
    // The sonar ring's corners and walls, voted at the EKF-SLAM poses and scored against the
    // office (15 s windows, 10 cm and 5°). Seeds 1–4 give corners P 0.86–0.90, R 0.58–0.61; walls
    // (specular, harder) P 0.42–0.50, R 0.48–0.54. At the dead-reckoned poses they were corners
    // P 0.65–0.79, R 0.44–0.53 and walls P 0.18–0.30, R 0.22–0.32.
    let sonar = &s["sonar"];
    assert!(sonar["positions"].as_u64().unwrap() > 100, "{sonar}");
    assert_eq!(sonar["poses"], "EKF-SLAM estimate");
    for (kind, precision, recall) in [("corners", 0.7, 0.45), ("walls", 0.3, 0.35)] {
        let k = &sonar[kind];
        assert!(k["found"].as_u64().unwrap() > 0 && k["precision"].as_f64().unwrap() > precision, "{kind}: {k}");
        assert!(k["recall"].as_f64().unwrap() > recall, "{kind}: {k}");
    }
    // The camera's vertical edges land on true corners, to well under a degree, and find most of
    // the corners in view (seeds 1–4: 7 of 8 each; the one missed is a desk corner in the column of
    // the room corner behind it).
    let cam = &s["camera"];
    assert_eq!(cam["frames"], 4);
    assert_eq!(cam["per_frame"].as_array().unwrap().len(), 4);
    assert!(cam["edges_matched"].as_u64().unwrap() >= 4, "{cam}");
    assert!(cam["corners_found_fraction"].as_f64().unwrap() >= 0.8, "{cam}");
    assert!(cam["bearing_error_median_deg"].as_f64().unwrap() < 0.3, "{cam}");
    // The scan lines and corners, scored against the office's walls and corners through the true
    // poses (seeds 1–3: lines P 1.000, R 0.90–0.93; corners P 0.95, R 0.98–0.99).
    let a = &s["association"];
    for (kind, precision, recall) in [("lines", 0.98, 0.8), ("corners", 0.85, 0.85)] {
        let k = &a[kind];
        assert!(k["precision"].as_f64().unwrap() > precision && k["recall"].as_f64().unwrap() > recall, "{kind}: {k}");
        assert!(k["identified"].as_u64().unwrap() as f64 > 0.9 * k["observations"].as_f64().unwrap(), "{kind}: {k}");
    }
    assert!(a["precision"].as_f64().unwrap() > 0.95 && a["recall"].as_f64().unwrap() > 0.8, "{a}");
    // The consistency verdicts are in the summary, and every flag is also a warning in the report.
    for what in ["nees", "nis"] {
        assert!(["inside", "above", "below"].contains(&s[what]["verdict"].as_str().unwrap()), "{what}");
    }
    let flags = s["consistency_flagged"].as_array().unwrap();
    assert_eq!(
        flags.len(),
        usize::from(!s["nees"]["inside_band"].as_bool().unwrap())
            + usize::from(!s["nis"]["inside_band"].as_bool().unwrap())
    );
    for f in flags {
        let text = f.as_str().unwrap();
        assert!(html.contains(&text[..40]), "flag {text} in the report");
    }
    assert_eq!(html.matches("class=\"warning\"").count(), flags.len(), "no other warning on a good run");
    for heading in ["Sonar: corners and walls from votes", "Camera: vertical edges as bearings"] {
        assert!(html.contains(&format!("<h2>{heading}</h2>")), "{heading}");
    }
    // Every figure parses as SVG; the sonar figure holds the vote cells, the camera its image
    // and the edges over it.
    let svgs = figures(&html);
    assert!(svgs.len() >= 10, "{} figures", svgs.len());
    let sonar_svg = svgs.iter().find(|s| s.contains("Sonar votes for corners")).unwrap();
    let doc = roxmltree::Document::parse(sonar_svg).unwrap();
    // Each vote level is one path of quads (seed 3: 614, 53, 16, 5 and 3 cells; the votes at the
    // SLAM poses pile up in few cells, so the top levels are small).
    let cells: Vec<usize> = doc
        .descendants()
        .filter(|n| n.has_tag_name("path"))
        .filter_map(|n| n.attribute("d").map(|d| d.matches('Z').count()))
        .filter(|&quads| quads > 2)
        .collect();
    assert!(cells.len() >= 3 && cells.iter().sum::<usize>() > 100, "vote levels drawn as cells: {cells:?}");
    assert!(sonar_svg.contains("corners found") && sonar_svg.contains("walls found"));
    let frame = svgs.iter().find(|s| s.contains("class=\"image\"")).unwrap();
    let doc = roxmltree::Document::parse(frame).unwrap();
    let edges = doc.descendants().filter(|n| n.attribute("stroke") == Some("#d62728")).count();
    assert!(edges >= 1 && frame.contains("u (px)") && frame.contains("v (px)"));
    assert!(svgs.iter().any(|s| s.contains("edge bearings against the true corners")));
    std::fs::remove_dir_all(out).ok();
}

/// The top-level `<svg>…</svg>` blocks of the report, each parsed as XML.
fn figures(html: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = html;
    while let Some(start) = rest.find("<svg xmlns") {
        let block = &rest[start..];
        // Nested <svg> viewports close before their parent: count the openings.
        let (mut depth, mut end) = (0usize, 0usize);
        let bytes = block.as_bytes();
        let mut i = 0;
        while i < bytes.len() {
            if bytes[i..].starts_with(b"<svg") {
                depth += 1;
            } else if bytes[i..].starts_with(b"</svg>") {
                depth -= 1;
                if depth == 0 {
                    end = i + "</svg>".len();
                    break;
                }
            }
            i += 1;
        }
        let svg = &block[..end];
        roxmltree::Document::parse(svg).unwrap_or_else(|e| panic!("figure does not parse: {e}"));
        out.push(svg.to_string());
        rest = &block[end.max(1)..];
    }
    out
}

#[test]
fn run_on_a_short_real_log_makes_the_report_without_truth() {
    let Some(data) = sensorkit::testdata::dataset("malaga-2006-mrpt") else {
        return;
    };
    let out = out_dir("malaga");
    let log = data.join("localization_demo.txt.gz");
    let (s, html) = run(&["run", "--quiet", "--log", log.to_str().unwrap()], &out);
    assert!(s["ate_rmse"].is_null() && s.get("nees").is_none(), "no truth, no ATE: {s}");
    assert!(s["ate_note"].as_str().unwrap().contains("no truth records"), "{s}");
    assert!(s.get("sonar").is_none() && s.get("camera").is_none(), "a laser log has neither");
    assert!(s["poses"].as_u64().unwrap() > 10 && s["stages"]["EKF-SLAM"].is_number());
    assert!(html.contains("<h2>Trajectory</h2>") && !html.contains("true path") && !html.contains("NEES of"));
    std::fs::remove_dir_all(out).ok();
}

#[test]
fn run_on_a_missing_log_exits_3_and_an_unknown_scenario_exits_2() {
    let out = out_dir("missing");
    let missing = Command::new(env!("CARGO_BIN_EXE_sensorkit"))
        .args(["run", "--log", "/nonexistent/log.jsonl", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(missing.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("/nonexistent/log.jsonl"));
    let unknown = Command::new(env!("CARGO_BIN_EXE_sensorkit"))
        .args(["run", "--scenario", "moon", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(unknown.status.code(), Some(2));
    std::fs::remove_dir_all(out).ok();
}
