#![no_main]
//! libFuzzer target `uci_sonar`: see `sensorkit_fuzz::TARGETS`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    (sensorkit_fuzz::target("uci_sonar").expect("a known target").run)(data);
});
