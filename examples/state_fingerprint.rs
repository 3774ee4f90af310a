//! Prints a hash of every bit of the rod state after a fixed bending-and-twisting run, and the
//! time per step. Used to check that an optimisation of the step leaves its results unchanged
//! bit for bit: run it before and after, the hashes must agree.
//!
//!     cargo run --release --example state_fingerprint [-- STEPS]

use softrod::{Config, Simulation};
use std::time::Instant;

fn fnv1a(h: &mut u64, xs: &[f64]) {
    for x in xs {
        for b in x.to_bits().to_le_bytes() {
            *h ^= b as u64;
            *h = h.wrapping_mul(0x100_0000_01b3);
        }
    }
}

fn main() {
    let steps: u64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(20_000);
    let mut sim = Simulation::new(&Config::thesis()).expect("thesis config");
    sim.actuation.set_forces(&[0.05, 0.0, 0.3, 0.01]).expect("forces");
    sim.actuation.set_commands(&[1, -1, 1, 1]).expect("commands");
    let start = Instant::now();
    sim.run(steps).expect("stable run");
    let per_step = start.elapsed().as_secs_f64() / steps as f64;
    let r = &sim.rod;
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for v in [&r.position, &r.velocity, &r.omega] {
        for c in v.parts() {
            fnv1a(&mut h, c);
        }
    }
    for m in &r.director.m {
        fnv1a(&mut h, m);
    }
    println!("state hash after {steps} steps: {h:016x}   ({:.3} us/step)", per_step * 1e6);
}
