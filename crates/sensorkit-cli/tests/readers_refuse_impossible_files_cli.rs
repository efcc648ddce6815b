//! A file of another kind is refused with a clear error, not read as if it were right.
#![allow(clippy::unwrap_used)] // helpers outside #[test] functions unwrap too

mod common;
use common::{sensorkit, tmp};

#[test]
fn gps_rows_read_as_speed_and_steering_are_refused_with_the_line_and_the_value() {
    let dir = tmp("impossible");
    // The rows of Victoria Park's GPS file under the dead-reckoning name, without the header.
    let file = dir.join("dead_reckoning_speed_steering.txt");
    std::fs::write(&file, "20967 -67.6493 -41.7142\n21968 -67.7310 -41.6681\n").unwrap();
    let out = dir.join("out.jsonl");
    for args in
        [vec!["odometry", file.to_str().unwrap()], vec!["convert", file.to_str().unwrap(), out.to_str().unwrap()]]
    {
        let o = sensorkit(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(3), "{args:?}: {err}");
        assert!(err.contains(":1:") && err.contains("is not possible"), "{err}");
    }
    // A JSON Lines control record with steering beyond ±π/2.
    let log = dir.join("steer.jsonl");
    std::fs::write(&log, "{\"t\":0,\"type\":\"control\",\"speed\":1,\"steering\":3}\n").unwrap();
    let o = sensorkit(&["odometry", log.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.contains("steer.jsonl:1") && err.contains("outside ±π/2"), "{err}");
    // The real GPS file is named for what it is.
    if let Some(data) = sensorkit::testdata::dataset("victoria-park") {
        let gps = data.join("gps_local_m.txt.gz");
        for args in
            [vec!["odometry", gps.to_str().unwrap()], vec!["convert", gps.to_str().unwrap(), out.to_str().unwrap()]]
        {
            let o = sensorkit(&args);
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(3), "{args:?}: {err}");
            assert!(err.contains("GPS"), "{err}");
        }
    }
    std::fs::remove_dir_all(dir).ok();
}
