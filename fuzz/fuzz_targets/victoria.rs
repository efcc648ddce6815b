#![no_main]
//! libFuzzer target `victoria`: see `sensorkit_fuzz::TARGETS`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    (sensorkit_fuzz::target("victoria").expect("a known target").run)(data);
});
