//! The model-validation suite, in one binary (one link instead of one per file: the suite builds
//! faster). Each module is one family of checks; run one with e.g.
//! `cargo test --release -p validation --test suite reference_trajectories::`.

mod analytical;
mod contact;
mod energy;
mod goal_conditioned;
mod gravity;
mod invariance;
mod ppo_learning;
mod ppo_run4;
mod reference_trajectories;
mod report_checkpoints;
mod symmetry;
mod thesis_checks;
mod thesis_numbers;
