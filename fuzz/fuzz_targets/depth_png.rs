#![no_main]
//! libFuzzer target `depth_png`: see `sensorkit_fuzz::TARGETS`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    (sensorkit_fuzz::target("depth_png").expect("a known target").run)(data);
});
