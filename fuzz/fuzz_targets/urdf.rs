//! libFuzzer target: one input through [`detumble_fuzz::urdf`] (the replay test runs the same).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    // A refusal is a fine answer; only a panic, a hang or a slow input is a finding.
    let _ = detumble_fuzz::urdf(data);
});
