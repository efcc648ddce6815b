//! Every example of every `--help` runs as written, in the order a user follows them: simulate
//! first (it writes `office.jsonl` and `office-map.json`), then the commands that read its
//! files (odometry, lines, localize), then eval on localize's output, then the rest. Examples
//! run in one temporary folder; `../shared/data/...` is the shared data (`SENSORKIT_DATA`), and
//! an example whose data set is missing is skipped with a message (a failure with
//! `SENSORKIT_REQUIRE_DATA=1`).
#![allow(clippy::unwrap_used)] // helpers outside #[test] functions unwrap too

use std::process::Command;

/// The commands in the order of the chain.
const ORDER: [&str; 19] = [
    "simulate",
    "pose",
    "triangulate",
    "odometry",
    "convert",
    "lines",
    "localize",
    "eval",
    "slam",
    "sonar",
    "run",
    "inspect",
    "planes",
    "edges",
    "image-lines",
    "features",
    "match",
    "stereo",
    "sonar-image",
];

fn help(command: &str) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_sensorkit")).args([command, "--help"]).output().unwrap();
    assert!(o.status.success(), "{command} --help");
    String::from_utf8(o.stdout).unwrap()
}

/// The `sensorkit …` lines of the "Example(s):" block of a help text.
fn examples(help: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut inside = false;
    for line in help.lines() {
        if line.starts_with("Example") {
            inside = true;
            continue;
        }
        if inside && line.trim().is_empty() {
            break;
        }
        if inside {
            if let Some(rest) = line.trim().strip_prefix("sensorkit ") {
                out.push(rest.to_string());
            }
        }
    }
    out
}

#[test]
fn every_help_example_runs_as_written_in_the_chain() {
    let listed = help("--help");
    // Every command the binary lists is in the chain.
    for line in listed.lines().skip_while(|l| !l.starts_with("Commands:")).skip(1) {
        let Some(name) = line.split_whitespace().next() else { break };
        if line.starts_with("  ") && name != "help" {
            assert!(ORDER.contains(&name), "{name} is not in the chain of examples");
        }
    }
    let dir = std::env::temp_dir().join(format!("sensorkit-help-examples-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let data = sensorkit::testdata::data_root();
    let mut failures = Vec::new();
    let mut ran = 0;
    for command in ORDER {
        let list = examples(&help(command));
        assert!(!list.is_empty(), "{command} --help has no example");
        for example in list {
            // The data set an example reads, if any.
            let needs = example
                .split_whitespace()
                .find_map(|a| a.split("../shared/data/").nth(1).map(|p| p.split('/').next().unwrap_or("").to_string()));
            if let Some(name) = &needs {
                if sensorkit::testdata::dataset(name).is_none() {
                    continue;
                }
            }
            let args: Vec<String> =
                example.split_whitespace().map(|a| a.replace("../shared/data", &data.display().to_string())).collect();
            let started = std::time::Instant::now();
            let o = Command::new(env!("CARGO_BIN_EXE_sensorkit")).args(&args).current_dir(&dir).output().unwrap();
            println!("{:.2} s  sensorkit {example}", started.elapsed().as_secs_f64());
            ran += 1;
            if !o.status.success() {
                failures.push(format!("sensorkit {example}: {}", String::from_utf8_lossy(&o.stderr)));
            }
        }
    }
    std::fs::remove_dir_all(&dir).ok();
    assert!(failures.is_empty(), "{} of {ran} examples failed:\n{}", failures.len(), failures.join("\n"));
    assert!(ran >= 12, "only {ran} examples ran");
}
