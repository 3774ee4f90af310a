//! Reinforcement learning: PPO on hand-written ndarray MLPs, matching Stable-Baselines3 2.x
//! (`PPO("MlpPolicy")`) in every default and detail listed in docs/training.md, "PPO".
//!
//! Read in this order: [`mlp`] (layers, forward/backward) and [`init`] (orthogonal init),
//! [`distributions`] (MultiDiscrete categorical, diagonal Gaussian), [`policy`] (actor-critic),
//! [`buffer`] (rollouts, GAE), [`loss`] (clipped surrogate), [`adam`], [`clip_grad`],
//! [`schedule`], [`ppo`] (the loop), [`checkpoint`]. [`env`](mod@env) holds the traits PPO trains on ([`Environment`], [`VecEnvironment`]; named apart from the robot's [`crate::Env`] and [`crate::VecEnv`]) and
//! [`cartpole`] a reference task for it. Everything above is generic PPO and knows nothing of
//! the robot. [`robot`] is the robot-specific training: the environment adapters, `train` /
//! `evaluate` for the command line ([`training`], [`eval`]), the thesis runs ([`thesis_runs`]) and
//! the imitation warm start ([`imitation`]); it uses the generic part, never the other way.
//!
//! ```
//! use softrod::rl::{cartpole::CartPole, env::Vectorized, Ppo, PpoConfig};
//! use softrod::rl::env::VecEnvironment;
//! let mut env = Vectorized::new((0..2).map(CartPole::new).collect(), false);
//! let cfg = PpoConfig { n_steps: 16, batch_size: 8, n_epochs: 2, total_timesteps: 64, ..PpoConfig::default() };
//! let mut ppo = Ppo::new(cfg, env.obs_dim(), env.action_space()).unwrap();
//! ppo.learn(&mut env, |_, _| true).unwrap();
//! assert_eq!(ppo.counters.num_timesteps, 64);
//! ```

pub mod adam;
pub mod buffer;
pub mod cartpole;
pub mod checkpoint;
pub mod clip_grad;
pub mod distributions;
pub mod env;
pub mod error;
pub mod evaluation;
pub mod init;
pub mod loss;
pub mod mlp;
pub mod obs_norm;
pub mod policy;
pub mod ppo;
pub mod rng;
pub mod robot;
pub use robot::{eval, imitation, thesis_runs, train_config, training};
pub mod schedule;

pub use checkpoint::Checkpoint;
pub use env::{ActionSpace, Environment, VecEnvironment, Vectorized};
pub use error::RlError;
pub use ppo::{EpisodeRecord, IterationStats, Ppo, PpoConfig};
pub use schedule::Schedule;
pub use thesis_runs::{thesis_run, Recipe, ThesisRun, TARGET_A, TARGET_B, THESIS_RUNS};
pub use robot::greedy::Greedy;
pub use eval::{evaluate, evaluate_models, evaluate_observed, evaluate_with, load_policy, ModelEval};
pub use train_config::{TrainConfig, TrainOptions, MAX_ENVS};
pub use training::{train, train_until, BestSnapshot, Progress, TrainSummary};
