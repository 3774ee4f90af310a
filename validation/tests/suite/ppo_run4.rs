//! Thesis run 4 (scenario 3 reward, target [0.0592, 0, 0.0783] m, 6000 episodes) trained from
//! scratch; the thesis' best result is its deterministic policy ending 0.3 mm from the target.
//!
//! The thesis-exact recipe (SB3 defaults, n_steps 60, batch 15) does not get there: 0 of 107 seeds
//! in PyElastica's arithmetic (best 0.3056 mm, median 5.32 mm, `report/run4_seeds/SUMMARY.md`);
//! in the default (fused) arithmetic seed 0 ends 2.68 mm away (4.71 mm with the earlier network
//! arithmetic). The tuned recipe
//! (`configs/ppo_tuned.yaml`: the actuator forces and the episode progress appended to the
//! observation, normalised observations, entropy coefficient 0.01, learning rate and clip range
//! decayed linearly to 0, 4 environments per update, minibatch 60) was chosen on seeds 0-4 of an
//! earlier network arithmetic (5 of 5 within 0.3 mm there); docs/training.md has its success rate
//! on fresh seeds. Training is bit-identical across instruction sets and thread counts on one
//! machine (tests/integration/isa.rs), but NOT across CPU vendors: seed 0 trains to 0.084 mm
//! (return +0.168; the report's checkpoint) on the Intel AVX-512 machine that made the report
//! and to 0.155 mm (return -0.107, another checkpoint) on an AMD EPYC Zen 3, with the same
//! physics fingerprint: a known defect (issue "Reproducible on every machine"). So the gate
//! pins seed 0, kept from before the arithmetic changed and chosen before its result was seen,
//! and prints whether the checkpoint is the report's without failing on it. About 4-8 minutes
//! on 2 cores.

use softrod::rl::thesis_run;
use softrod::{Config, Simulation};
use softrod::rl::Recipe;
use validation::ppo::{checkpoint_header, train_thesis_run_with};
use validation::Check;

/// 0.3 mm is within the model's reach with the thesis' actions: "raise F3" for 20 control steps
/// (F3 = 0.20 N, rate-limited) and then "keep" ends 0.017 mm from run 4's target at 10 s. (A
/// search over 360 such open-loop plans found no better one; neighbours end 0.16-0.32 mm away.)
#[test]
fn run4_target_is_reachable_within_0_3_mm() {
    let target = thesis_run("4").unwrap().target;
    let mut sim = Simulation::new(&Config::thesis()).unwrap();
    for c in 0..60 {
        sim.control_step(&[0, 0, if c < 20 { 1 } else { 0 }, 0]).unwrap();
    }
    let p = sim.tip();
    let d = ((p[0] - target[0]).powi(2) + (p[1] - target[1]).powi(2) + (p[2] - target[2]).powi(2)).sqrt();
    assert!(Check::at_most("open-loop plan (raise F3 x 20, keep): final distance to run 4's target (mm)", d * 1e3, 0.3).pass);
}

/// The seed the gate trains with (see the module doc for how many measured seeds reach 0.3 mm).
const PINNED_SEED: u64 = 0;

/// The CI gate: run 4 with the tuned recipe (`configs/ppo_tuned.yaml`) trains from scratch and
/// its deterministic policy ends within the thesis' 0.3 mm. The final policy is tested, not a
/// selected snapshot. The seed is pinned to the default (fused) arithmetic's bits; with the
/// feature `pyelastica-bits` training takes another path, so that build skips the gate.
#[test]
fn run4_tuned_recipe_ends_within_0_3_mm() {
    if softrod::sim::ARITHMETIC != "fma" {
        println!("skipped: the pinned seed belongs to the default arithmetic, this build's is {}", softrod::sim::ARITHMETIC);
        return;
    }
    let r = train_thesis_run_with(Recipe::Tuned, "4", PINNED_SEED, None);
    println!("run 4, tuned recipe, seed {PINNED_SEED}: final tip error {:.4} mm, return {:.3}, mean return last 100 {:.3}, {:.0} s", r.tip_mm, r.ret, r.mean_return(r.returns.len() - 100..r.returns.len()), r.wall_s);
    assert!(Check::at_most("run 4, tuned recipe: final tip error of the deterministic policy (mm)", r.tip_mm, 0.3).pass);
    // Whether this machine trains the report's checkpoint (it does on the Intel AVX-512 machine
    // that made it, not on an AMD Zen 3: the known defect of the module doc). Printed, not
    // asserted, until training is the same on every CPU vendor.
    let committed = checkpoint_header(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../report/ppo_run4_tuned_seed0/final.ckpt")));
    println!(
        "checkpoint {} the report's (report/ppo_run4_tuned_seed0/final.ckpt: {committed}; this run: {})",
        if r.checkpoint_header == committed { "equals" } else { "DIFFERS FROM" },
        r.checkpoint_header
    );
}
