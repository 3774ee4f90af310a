//! The command (u1..u4) and action (a1..a4) CSV readers: any text is parsed or rejected with a
//! line-numbered error, never a panic; what parses is in range.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    for count in [3, 4] {
        if let Ok(rows) = softrod::io::parse_commands(text, "fuzz.csv", count) {
            assert!(rows.iter().all(|r| r.len() == count && r.iter().all(|u| (-1..=1).contains(u))));
        }
        if let Ok(rows) = softrod::episode::rollout::parse_actions(text, "fuzz.csv", count) {
            assert!(rows.iter().all(|r| r.len() == count && r.iter().all(|a| *a <= 2)));
        }
    }
});
