#![no_main]
//! libFuzzer target `pcd`: see `sensorkit_fuzz::TARGETS`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    (sensorkit_fuzz::target("pcd").expect("a known target").run)(data);
});
