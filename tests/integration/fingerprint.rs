//! The state after a fixed bending-and-twisting run, bit for bit: the thesis results (pinned
//! seeds, the run-4 gate) stand on these bits, so a change of the step that changes them (a new
//! forcing left on, a reordered sum) fails here first. One hash per arithmetic; the kernels of
//! every lane width give the same bits (`sim.rs` tests), so the hash does not depend on the CPU.

use softrod::{Config, Simulation};

fn fingerprint_after(steps: u64) -> u64 {
    let mut sim = Simulation::new(&Config::thesis()).expect("thesis config");
    sim.actuation.set_forces(&[0.05, 0.0, 0.3, 0.01]).expect("forces");
    sim.actuation.set_commands(&[1, -1, 1, 1]).expect("commands");
    sim.run(steps).expect("stable run");
    sim.rod.fingerprint()
}

#[test]
fn the_thesis_state_after_3000_steps_is_pinned() {
    let want = match softrod::sim::ARITHMETIC {
        "fma" => 0x3bb3_430e_6e9b_aee6,
        "pyelastica" => 0x7ed2_b66d_5d59_9107,
        other => panic!("unknown arithmetic {other}"),
    };
    let got = fingerprint_after(3000);
    assert_eq!(got, want, "state hash {got:016x}, pinned {want:016x} ({} arithmetic)", softrod::sim::ARITHMETIC);
}

/// Gravity off is no forcing at all; gravity on changes the state (the hash sees it).
#[test]
fn gravity_changes_the_fingerprint_only_when_on() {
    let mut cfg = Config::thesis();
    cfg.forcing.gravity = Some([0.0, 0.0, -9.80665]);
    let mut sim = Simulation::new(&cfg).unwrap();
    sim.actuation.set_forces(&[0.05, 0.0, 0.3, 0.01]).unwrap();
    sim.actuation.set_commands(&[1, -1, 1, 1]).unwrap();
    sim.run(3000).unwrap();
    assert_ne!(sim.rod.fingerprint(), fingerprint_after(3000));
}
