//! The fast recipe (`configs/ppo_fast.yaml`): run 4's MDP (scenario 3, target B, 60-step
//! episodes) in a third of the tuned recipe's episodes (2000), found by the Optuna search of
//! `scripts/optimize_ppo.py` (docs/training.md, "The fast recipe"). The whole file is the job:
//! `softrod train --config configs/ppo_fast.yaml --out DIR`.
//!
//! As the run-4 gate (ppo_run4.rs): a rule on three seeds fixed before they were trained with
//! these bits (1, 2, 3: at least 2 of 3 final deterministic policies within the thesis' 0.3 mm;
//! none of them is a seed the search or the recipe's fresh-seed check used), and each final
//! checkpoint pinned byte for byte, so a change of the training arithmetic is re-pinned on
//! purpose. About 3 minutes on 2 cores. No time is asserted: docs/performance.md measures it.

use validation::ppo::train_config_file;
use validation::Check;

/// The gate's seeds and the checkpoint header each trains (the default arithmetic's bits).
const GATE: [(u64, &str); 3] = [
    (1, "softrod-ppo-checkpoint 1 fnv1a64=6bde4dfe0a781bd4 bytes=966451"),
    (2, "softrod-ppo-checkpoint 1 fnv1a64=b9378534b5b129b5 bytes=967443"),
    (3, "softrod-ppo-checkpoint 1 fnv1a64=2e996ec577f9fcb2 bytes=967811"),
];
const GATE_PASSES: usize = 2;

#[test]
fn fast_recipe_ends_within_0_3_mm() {
    if softrod::sim::ARITHMETIC != "fma" {
        println!("skipped: the pinned seeds belong to the default arithmetic, this build's is {}", softrod::sim::ARITHMETIC);
        return;
    }
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/ppo_fast.yaml");
    let mut passes = 0;
    let mut changed = Vec::new();
    for (seed, pinned) in GATE {
        let r = train_config_file(path, seed);
        println!("fast recipe, seed {seed}: final tip error {:.4} mm, return {:.3}, {} episodes, {:.0} s; checkpoint {}", r.tip_mm, r.ret, r.returns.len(), r.wall_s, r.checkpoint_header);
        passes += usize::from(Check::at_most(&format!("fast recipe, seed {seed}: final tip error of the deterministic policy (mm)"), r.tip_mm, 0.3).pass);
        if r.checkpoint_header != pinned {
            changed.push(format!("seed {seed}: {} (pinned {pinned})", r.checkpoint_header));
        }
    }
    assert!(passes >= GATE_PASSES, "{passes} of {} seeds within 0.3 mm, the gate needs {GATE_PASSES}", GATE.len());
    assert!(changed.is_empty(), "the training arithmetic changed (re-pin with the reason in the CHANGELOG) or depends on the machine (a defect): {changed:?}");
}
