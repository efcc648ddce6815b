//! `io::inspect::inspect_file` on the shared data: the two smallest files of every file type
//! (by extension, `.gz` included) give a summary of the right kind with the fields of that kind.
#![allow(clippy::unwrap_used)]

use sensorkit::io::inspect::inspect_file;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            files(&p, out);
        } else if !p.to_string_lossy().ends_with(".md") {
            out.push(p);
        }
    }
}

fn file_type(p: &Path) -> String {
    let name = p.file_name().unwrap().to_string_lossy().to_lowercase();
    let parts: Vec<&str> = name.split('.').collect();
    match parts.as_slice() {
        [.., a, "gz"] => format!("{a}.gz"),
        [.., a] => (*a).to_string(),
        [] => String::new(),
    }
}

#[test]
fn every_file_type_of_the_shared_data_gets_a_summary_of_its_kind() {
    let root = sensorkit::testdata::data_root();
    if !root.is_dir() {
        assert!(!sensorkit::testdata::data_required(), "no data at {}", root.display());
        eprintln!("skipped: no data at {}", root.display());
        return;
    }
    let mut all = Vec::new();
    files(&root, &mut all);
    let mut by_type: BTreeMap<String, Vec<(u64, PathBuf)>> = BTreeMap::new();
    for p in all {
        let size = std::fs::metadata(&p).unwrap().len();
        by_type.entry(file_type(&p)).or_default().push((size, p));
    }
    let mut kinds: BTreeMap<&str, usize> = BTreeMap::new();
    for (ty, mut list) in by_type {
        list.sort();
        for (_, p) in list.iter().take(2) {
            let s = inspect_file(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            *kinds.entry(s.kind).or_insert(0) += 1;
            let f = &s.fields;
            assert!(f["bytes"].as_u64().unwrap() > 0, "{}", p.display());
            match s.kind {
                "log" | "sonar_ring" => {
                    assert!(f["records"].as_u64().unwrap() > 0, "{}", p.display());
                    assert!(f["time"]["span"].as_f64().unwrap() >= 0.0, "{}", p.display());
                    if let Some(scans) = f.get("scans") {
                        let grid = &scans["grids"][0];
                        assert!(grid["beams"].as_u64().unwrap() > 0 && grid["angle_increment"].is_number());
                    }
                }
                "cloud" => {
                    assert!(f["points"].as_u64().unwrap() > 0 && f["fields"][0] == "x", "{}", p.display());
                }
                "image" | "pfm" => {
                    assert!(f["width"].as_u64().unwrap() > 0 && f["height"].as_u64().unwrap() > 0, "{}", p.display());
                }
                "graph" => assert!(f["poses"].as_u64().unwrap() > 0),
                "text" => assert!(f["lines"].as_u64().unwrap() > 0, "{} ({ty})", p.display()),
                other => panic!("unexpected kind {other} for {}", p.display()),
            }
        }
    }
    // The Victoria Park graph is not among the two smallest .txt.gz files.
    let graph = inspect_file(&root.join("victoria-park/victoria_park_gtsam_graph.txt.gz")).unwrap();
    assert_eq!(graph.kind, "graph");
    assert!(graph.fields["sightings"].as_u64().unwrap() > 1000);
    *kinds.entry(graph.kind).or_insert(0) += 1;
    eprintln!("kinds: {kinds:?}");
    for kind in ["log", "cloud", "image", "pfm", "sonar_ring", "graph"] {
        assert!(kinds.contains_key(kind), "no {kind} among the shared data: {kinds:?}");
    }
}
