//! Thesis run 4 (scenario 3 reward, target [0.0592, 0, 0.0783], batch 15, n_steps 60, 6000
//! episodes) trained from scratch; the thesis' best result is its deterministic policy ending
//! 0.3 mm from the target.
//!
//! Not reproduced (strictly): over 107 seeds (0-106) of the current code (`report/run4_seeds/SUMMARY.md`)
//! the best deterministic policy, seed 5's, ends 0.3056 mm from the target - over the 0.3 mm bound
//! by 6 um - the next, seed 52's, 0.3455 mm, and none within it (the thesis reports one run).
//! The policies that get close do not settle; they dither by one force increment around the target (seed 5: 0.21-1.13 mm over the
//! last 30 control steps), so the final error is a sample of that dither. The model can get there
//! (`run4_target_is_reachable_within_0_3_mm`). The 0.3 mm test is therefore ignored; it pins the
//! best seed found and states the thesis' claim, so it turns into a CI gate (remove the `ignore`)
//! the day a seed or a fix reaches it. Any change of the step's or PPO's round-off sends training
//! elsewhere: re-run `scripts/run4_seeds.sh` and re-pin.
//! Run it with `cargo test --release -p validation --test ppo_run4 -- --ignored --nocapture`
//! (about 5-6 minutes on one core here: 315 s of training on 2026-12-13, 0.30556 mm as before).

use softrod::rl::thesis_run;
use softrod::{Config, Simulation};
use softrod::rl::Recipe;
use validation::ppo::train_thesis_run_with;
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
}
