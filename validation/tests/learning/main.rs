//! The learning gates, apart from the physics gate (`suite`): the run-4 recipes (tuned, fast) trained from
//! scratch (minutes), the report's runs retrained for their first updates against the committed
//! curves, the committed goal-conditioned policy on its held-out targets and paths, the goal
//! encoder of another model's table (hanging), and PPO's learning check. `cargo test --release -p validation --test learning`; the README's test
//! command and CI run them.

mod goal_conditioned;
mod goal_models;
mod ppo_fast;
mod ppo_learning;
mod ppo_run4;
mod report_checkpoints;
