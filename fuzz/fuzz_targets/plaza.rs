#![no_main]
//! libFuzzer target `plaza`: see `sensorkit_fuzz::TARGETS`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    (sensorkit_fuzz::target("plaza").expect("a known target").run)(data);
});
