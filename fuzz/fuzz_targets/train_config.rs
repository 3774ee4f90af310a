//! Any text, with or without `--set` overrides, either loads into a validated training config or
//! gives an error; it never panics. A config that loads round-trips, and when it is small enough
//! to run in a fuzz iteration, training starts from it and runs one update.
#![no_main]
use libfuzzer_sys::fuzz_target;
use softrod::rl::{train, TrainConfig};

/// Simulation steps of one update: n_envs x n_steps x steps_per_control (x n_elements as cost).
fn cost(c: &TrainConfig) -> u64 {
    let steps = c.train.n_envs as u64 * c.ppo.n_steps as u64 * c.sim.actuation.steps_per_control;
    steps * c.sim.rod.n_elements as u64
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    // The first line, if it looks like `key=value` (or several, split by ';'), is the overrides.
    let (first, rest) = text.split_once('\n').unwrap_or((text, ""));
    let overrides: Vec<String> = if first.contains('=') && !first.contains(':') {
        first.split(';').map(str::to_string).collect()
    } else {
        Vec::new()
    };
    let Ok(cfg) = TrainConfig::from_yaml(rest, "fuzz", &overrides) else { return };
    let again = TrainConfig::from_yaml(&cfg.to_yaml(), "round trip", &[]).expect("a valid training config round-trips");
    assert_eq!(again, cfg);
    let weights: usize = cfg.ppo.policy_net.iter().chain(&cfg.ppo.value_net).map(|w| w * w).sum();
    if cost(&cfg) > 2_000_000 || weights > 1 << 16 || cfg.ppo.n_epochs > 20 {
        return;
    }
    let mut one = cfg.clone();
    one.ppo.total_timesteps = (cfg.train.n_envs * cfg.ppo.n_steps) as u64;
    one.train.checkpoint_every = 0;
    let dir = std::env::temp_dir().join(format!("softrod-fuzz-train-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    // An error (a non-finite update, an unwritable directory) is an outcome; a panic is not.
    let _ = train(&one, &dir, None, |_| {});
    let _ = std::fs::remove_dir_all(&dir);
});
