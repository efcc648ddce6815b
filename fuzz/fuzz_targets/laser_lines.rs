#![no_main]
//! libFuzzer target `laser_lines`: see `sensorkit_fuzz::TARGETS`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    (sensorkit_fuzz::target("laser_lines").expect("a known target").run)(data);
});
