#![no_main]
//! libFuzzer target `any_log`: see `sensorkit_fuzz::TARGETS`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    (sensorkit_fuzz::target("any_log").expect("a known target").run)(data);
});
