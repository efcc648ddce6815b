#![no_main]
//! libFuzzer target `stereo_calib`: see `sensorkit_fuzz::TARGETS`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    (sensorkit_fuzz::target("stereo_calib").expect("a known target").run)(data);
});
