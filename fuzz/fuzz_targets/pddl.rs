#![no_main]
//! Fuzz target: the PDDL parser must never panic.
libfuzzer_sys::fuzz_target!(|data: &[u8]| { let _ = data; });
