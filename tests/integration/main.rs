//! The integration tests, in one binary (one link instead of one per file: the test suite
//! builds faster). Each module is one concern; run one with e.g.
//! `cargo test --release --test integration cli::`.

mod arm;
mod bad_inputs;
mod cli;
mod common;
mod env;
mod fingerprint;
mod forcing;
mod interrupt;
mod isa;
mod ppo;
mod visual;
