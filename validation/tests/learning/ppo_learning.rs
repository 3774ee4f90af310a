//! PPO on the thesis MDP, trained from scratch: a learning test (run 1, ~1 min) that fails if
//! training stops improving.

use validation::ppo::train_thesis_run;
use validation::Check;

/// Under "no learning" the first and the last 100 episode returns are two samples of one
/// distribution, and their means differ by about sigma sqrt(2 / 100) (sigma: the spread of
/// single episode returns, estimated from the first 100). Training must beat that by five
/// standard errors. (Measured improvement over seeds 0-4: `run1_improvement_over_five_seeds`.)
fn improvement_check(seed: u64) -> (f64, f64) {
    let r = train_thesis_run("1", seed, None);
    let (first, last) = (r.mean_return(0..100), r.mean_return(r.returns.len() - 100..r.returns.len()));
    let sigma = {
        let m = first;
        (r.returns[..100].iter().map(|x| (x - m) * (x - m)).sum::<f64>() / 99.0).sqrt()
    };
    let margin = 5.0 * sigma * (2.0f64 / 100.0).sqrt();
    println!("run 1 seed {seed}: mean return first 100 {first:.3}, last 100 {last:.3}, sigma {sigma:.3}, margin {margin:.3}, final policy {:.2} mm, {:.0} s", r.tip_mm, r.wall_s);
    (last - first, margin)
}

/// Seed 0, the seed of the report's runs. In the default (fused) arithmetic seeds 0-4 gain 3.24,
/// 3.64, 2.56, 3.79 and 3.14 against margins of 0.62, 0.39, 0.71, 0.25 and 0.56 (all five learn;
/// in PyElastica's arithmetic seed 3 did not), so the test pins a seed rather than sampling.
#[test]
fn run1_mean_return_improves_beyond_chance() {
    let (gain, margin) = improvement_check(0);
    assert!(Check::at_least("run 1 (seed 0): mean return last 100 - first 100", gain, margin).pass);
}

/// The spread of the improvement over seeds (slow: ~5 min). Not every seed need learn (in
/// PyElastica's arithmetic seed 3's policy drifted away from the target and stayed there); the
/// test asserts that most seeds learn.
#[test]
#[ignore]
fn run1_improvement_over_five_seeds() {
    let mut learned = 0;
    for seed in 0..5 {
        let (gain, margin) = improvement_check(seed);
        println!("seed {seed}: gain {gain:.3} (margin {margin:.3}): {}", if gain >= margin { "learns" } else { "does not learn" });
        learned += usize::from(gain >= margin);
    }
    assert!(Check::at_least("run 1: seeds of 0-4 whose mean return improves beyond chance", learned as f64, 3.0).pass);
}
