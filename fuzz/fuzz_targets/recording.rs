//! Recording reading: any text (and any bytes) is either read into a recording whose frames
//! match their header, or refused with an error naming the file and line; never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;
use softrod::recording::Recording;

fn check(result: Result<Recording, softrod::Error>) {
    match result {
        Ok(r) => {
            let (n, k) = (r.header.n_elements, r.header.actuators.len());
            assert!(!r.frames.is_empty());
            let targeted = r.frames[0].target.is_some();
            for f in &r.frames {
                assert_eq!((f.rod.positions.len(), f.rod.directors.len(), f.rod.radii.len(), f.rod.forces.len()), (n + 1, n, n, k));
                assert_eq!(f.target.is_some(), targeted, "every frame has a target or none does");
                assert_eq!(f.tip_error.is_some(), targeted);
                assert!(f.rod.time.is_finite() && f.rod.positions.iter().flatten().all(|x| x.is_finite()));
            }
        }
        Err(e) => {
            let e = e.to_string();
            assert!(e.starts_with("fuzz.jsonl:"), "the error names the file and line: {e}");
        }
    }
}

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        check(Recording::parse(text, "fuzz.jsonl"));
    }
    check(Recording::from_bytes(data.to_vec(), "fuzz.jsonl"));
});
