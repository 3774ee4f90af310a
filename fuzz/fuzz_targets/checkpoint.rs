//! Checkpoint decoding: arbitrary bytes are rejected with an error (corrupt, truncated, other
//! version, mismatched sizes), never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(ck) = softrod::rl::checkpoint::decode(data, std::path::Path::new("fuzz.ckpt")) {
        let _ = softrod::rl::Ppo::from_checkpoint(ck);
    }
});
