//! The non-learning rows of the obstacle task's table (report/obstacle_reach.md): the same
//! episodes (reset seeds `--seed` ..) as `softrod eval --models`, for
//! - the settled-secant Jacobian controller, obstacle-unaware (the thesis task's best feedback
//!   baseline),
//! - the same controller with a via point beside the obstacles (control::detour),
//! - the optimum search with the simulator as the model, contact included, on the first
//!   `--optimum` episodes: each episode's obstacles fixed (Env::fix_obstacles), the env's own
//!   return maximised (the task's reward with its contact terms), the structured ramps, overshoot
//!   ramps and greedy single-entry search of control::optimum.
//!
//! cargo run --release --example obstacle_baselines -- [--config configs/obstacle_reach.yaml]
//!     [--set KEY=VALUE ...] [--seed 1000] [--episodes 100] [--optimum 20] [--greedy-episodes 300]

use clap::Parser;
use rayon::prelude::*;
use softrod::control::detour::{run_detour, DetourParams};
use softrod::control::newton::NewtonController;
use softrod::control::obstacle_task::{TaskEpisode, TaskSummary};
use softrod::control::optimum::{search_env, Budget, Objective};
use softrod::control::run_policy_seeded;
use softrod::env::Env;
use softrod::Config;
use std::time::Instant;

#[derive(Parser)]
struct Args {
    #[arg(long, default_value = "configs/obstacle_reach.yaml")]
    config: String,
    #[arg(long = "set")]
    overrides: Vec<String>,
    #[arg(long, default_value_t = 1000)]
    seed: u64,
    #[arg(long, default_value_t = 100)]
    episodes: u64,
    /// Episodes (the first ones) searched for the optimum; 0 leaves it out.
    #[arg(long, default_value_t = 20)]
    optimum: u64,
    /// The greedy stage's budget per episode searched, in episode equivalents.
    #[arg(long, default_value_t = 300)]
    greedy_episodes: usize,
}

fn row(name: &str, eps: &[TaskEpisode], dt: f64, wall: f64) {
    if let Some(s) = TaskSummary::of(eps, dt) {
        println!("| {name} | {} | {wall:.1} s |", s.markdown_cells());
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a = Args::parse();
    // The training config's simulator and env sections (its ppo/train keys are not used).
    let cfg: Config = softrod::rl::TrainConfig::load(&a.config, &a.overrides)?.sim;
    let env = Env::new(&cfg)?;
    let dt = cfg.dt();
    let seeds: Vec<u64> = (a.seed..a.seed + a.episodes).collect();
    println!("{} episodes from reset seed {}, {} threads; config {} {:?}", a.episodes, a.seed, rayon::current_num_threads(), a.config, a.overrides);
    println!("| controller | final tip error, median / p90 | within 1 mm | within 1 mm, no vulnerable touch | episodes touching a vulnerable obstacle | time in contact, median | peak contact force, median / max | wall time |");
    println!("|---|---|---|---|---|---|---|---|");

    let t = Instant::now();
    let newton: Vec<TaskEpisode> = seeds
        .par_iter()
        .map(|&s| run_policy_seeded(&mut env.clone(), &mut NewtonController::new(Default::default()), s).map(|(o, _)| TaskEpisode::from(&o)))
        .collect::<Result<_, _>>()?;
    row("Jacobian (settled secants), obstacle-unaware", &newton, dt, t.elapsed().as_secs_f64());

    let t = Instant::now();
    let detour: Vec<(TaskEpisode, bool)> = seeds
        .par_iter()
        .map(|&s| run_detour(&mut env.clone(), DetourParams::default(), s).map(|(o, _, via)| (TaskEpisode::from(&o), via.is_some())))
        .collect::<Result<_, _>>()?;
    let eps: Vec<TaskEpisode> = detour.iter().map(|d| d.0).collect();
    row("Jacobian with a via point beside the obstacles", &eps, dt, t.elapsed().as_secs_f64());

    if a.optimum > 0 {
        let budget = Budget { greedy_steps: a.greedy_episodes * env.max_episode_steps() as usize, ..Budget::default() };
        let t = Instant::now();
        let n = a.optimum.min(a.episodes) as usize;
        let mut best = Vec::with_capacity(n);
        let mut same = Vec::with_capacity(n);
        for &s in &seeds[..n] {
            let mut e = env.clone();
            e.fix_obstacles(s)?;
            let r = search_env(&e, cfg.env.target.position, &[Objective::EnvReturn], &budget)?.remove(0);
            eprintln!(
                "seed {s}: optimum final error {:.3} mm, return {:.4}, {:.0} episodes simulated, {:.1} s",
                1e3 * r.best.final_error(),
                r.best.episode_return(),
                r.episodes(),
                r.wall.as_secs_f64()
            );
            best.push(TaskEpisode::from(&r.best));
            same.push(newton[same.len()]);
        }
        row(&format!("optimum search, the task's return (first {n} episodes)"), &best, dt, t.elapsed().as_secs_f64());
        row(&format!("Jacobian, obstacle-unaware, the same {n} episodes"), &same, dt, 0.0);
        let d: Vec<TaskEpisode> = eps[..n].to_vec();
        row(&format!("Jacobian with a via point, the same {n} episodes"), &d, dt, 0.0);
    }
    Ok(())
}
