#![no_main]
//! libFuzzer target `image`: see `sensorkit_fuzz::TARGETS`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    (sensorkit_fuzz::target("image").expect("a known target").run)(data);
});
