//! The model-validation suite (the physics gate: `cargo test --release -p validation --test
//! suite`, a few minutes; the learning gates are the `learning` test), in one binary (one link instead of one per file: the suite builds
//! faster). Each module is one family of checks; run one with e.g.
//! `cargo test --release -p validation --test suite reference_trajectories::`.

mod analytical;
mod contact;
mod elastica_arm;
mod energy;
mod gravity;
mod invariance;
mod reference_trajectories;
mod symmetry;
mod thesis_checks;
mod thesis_numbers;
