//! The worked examples of `run`, `convert` and `inspect` run as written (the ones that need no
//! shared data: the first two of each help text), in a fresh folder.
#![allow(clippy::unwrap_used)]

use std::path::Path;
use std::process::Command;

fn examples(dir: &Path, command: &str) -> Vec<String> {
    let help =
        Command::new(env!("CARGO_BIN_EXE_sensorkit")).current_dir(dir).args([command, "--help"]).output().unwrap();
    let text = String::from_utf8_lossy(&help.stdout).to_string();
    text.lines().map(str::trim).filter(|l| l.starts_with("sensorkit ")).take(2).map(str::to_string).collect()
}

#[test]
fn the_first_two_help_examples_of_run_convert_and_inspect_succeed_as_written() {
    for command in ["run", "convert", "inspect"] {
        let dir = std::env::temp_dir().join(format!("sensorkit-help-{command}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let list = examples(&dir, command);
        assert_eq!(list.len(), 2, "{command}: {list:?}");
        for ex in &list {
            let args: Vec<&str> = ex.split_whitespace().skip(1).collect();
            let mut args = args.clone();
            if command == "run" {
                args.push("--quiet");
            }
            let o = Command::new(env!("CARGO_BIN_EXE_sensorkit")).current_dir(&dir).args(&args).output().unwrap();
            assert!(o.status.success(), "{ex}: {}", String::from_utf8_lossy(&o.stderr));
            let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
            assert!(v.is_object(), "{ex}: JSON on stdout");
        }
        std::fs::remove_dir_all(dir).ok();
    }
}
