//! Prints a hash of every bit of the rod state after a fixed bending-and-twisting run, and the
//! time per step. Used to check that an optimisation of the step leaves its results unchanged
//! bit for bit: run it before and after, the hashes must agree (`tests/integration/fingerprint.rs` pins the
//! 3000-step hash of each arithmetic).
//!
//!     cargo run --release --example state_fingerprint [-- STEPS]

use softrod::{Config, Simulation};
use std::time::Instant;

fn main() {
    let steps: u64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(20_000);
    let mut sim = Simulation::new(&Config::thesis()).expect("thesis config");
    sim.actuation.set_forces(&[0.05, 0.0, 0.3, 0.01]).expect("forces");
    sim.actuation.set_commands(&[1, -1, 1, 1]).expect("commands");
    let start = Instant::now();
    sim.run(steps).expect("stable run");
    let per_step = start.elapsed().as_secs_f64() / steps as f64;
    let h = sim.rod.fingerprint();
    println!("state hash after {steps} steps: {h:016x}   ({:.3} us/step)", per_step * 1e6);
}
