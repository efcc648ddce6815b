#![no_main]
//! libFuzzer target `stereo_match`: see `sensorkit_fuzz::TARGETS`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    (sensorkit_fuzz::target("stereo_match").expect("a known target").run)(data);
});
