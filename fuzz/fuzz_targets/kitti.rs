#![no_main]
//! libFuzzer target `kitti`: see `sensorkit_fuzz::TARGETS`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    (sensorkit_fuzz::target("kitti").expect("a known target").run)(data);
});
