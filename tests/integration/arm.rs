//! The Elastica arm (`softrod::arm`) as PPO trains it: a vectorised env of `ArmEnv`s with Box
//! actions, episodes ending by the time limit and by blow-ups, the same learner bits for the same
//! seed whether the envs step in order or on threads.

use softrod::arm::{ArmEnv, ArmTask};
use softrod::rl::{Environment, Ppo, PpoConfig, Schedule, Vectorized};

/// Two PPO1-style updates (256 steps each) of two envs of the case; the episodes that ended and
/// the deterministic action on a fixed observation afterwards.
fn train(task: ArmTask, parallel: bool) -> (Vec<(u64, bool, bool, u64)>, Vec<f64>) {
    let envs: Vec<ArmEnv> = (0..2).map(|_| ArmEnv::new(task.clone()).unwrap()).collect();
    let obs_dim = Environment::obs_dim(&envs[0]);
    let space = envs[0].action_space();
    let mut venv = Vectorized::new(envs, parallel);
    let cfg = PpoConfig {
        n_steps: 256,
        batch_size: 64,
        n_epochs: 4,
        learning_rate: Schedule::Linear { linear: 1e-3 },
        ent_coef: 0.01,
        total_timesteps: 2 * 2 * 256,
        seed: 3,
        ..PpoConfig::default()
    };
    let mut ppo = Ppo::new(cfg, obs_dim, space).unwrap();
    let mut episodes = Vec::new();
    ppo.learn(&mut venv, |_, stats| {
        episodes.extend(stats.episodes.iter().map(|e| (e.length, e.terminated, e.truncated, e.ret.to_bits())));
        true
    })
    .unwrap();
    assert!(ppo.done());
    let mut probe = ArmEnv::new(task).unwrap();
    let obs = probe.reset(Some(9));
    (episodes, ppo.predict_one(&obs))
}

#[test]
fn ppo_trains_on_the_arm_the_same_in_order_and_on_threads() {
    // Case 1 under the initial policy (std 1, clipped to [-1, 1]) blows up within its first
    // ~250 actions (docs/elastica_benchmark.md): 1024 steps of two envs end several episodes,
    // each terminated (a blow-up), none truncated.
    let (episodes, action) = train(ArmTask::Tracking, false);
    assert!(episodes.len() >= 2, "{episodes:?}");
    assert!(episodes.iter().all(|e| e.1 && !e.2 && e.0 < 500), "{episodes:?}");
    assert!(action.len() == 12 && action.iter().all(|a| a.abs() <= 1.0));
    assert_eq!(train(ArmTask::Tracking, true), (episodes, action), "threads changed the bits");
}
