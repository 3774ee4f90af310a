//! Checkpoint decoding: arbitrary bytes (plain or gzip) are rejected with an error (corrupt,
//! truncated, other version or kind, mismatched sizes), never a panic; both kinds.
#![no_main]
use libfuzzer_sys::fuzz_target;
use softrod::rl::checkpoint::{decode_any, AnyCheckpoint};

fuzz_target!(|data: &[u8]| {
    match decode_any(data, std::path::Path::new("fuzz.ckpt")) {
        Ok(AnyCheckpoint::Training(ck)) => {
            let _ = softrod::rl::Ppo::from_checkpoint(ck);
        }
        Ok(AnyCheckpoint::Policy(ck)) => {
            let _ = softrod::rl::Ppo::from_policy_checkpoint(ck);
        }
        Err(_) => {}
    }
});
