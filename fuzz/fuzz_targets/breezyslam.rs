#![no_main]
//! libFuzzer target `breezyslam`: see `sensorkit_fuzz::TARGETS`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    (sensorkit_fuzz::target("breezyslam").expect("a known target").run)(data);
});
