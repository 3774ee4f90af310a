//! The non-learning rows of the obstacle task's table (report/obstacle_reach.md): the same
//! episodes (reset seeds `--seed` ..) as `softrod eval --models`, for
//! - the settled-secant Jacobian controller, obstacle-unaware (the thesis task's best feedback
//!   baseline),
//! - the goal encoder (of the 0.2 N lattice table) played directly (control::encoder_controller),
//!   obstacle-unaware,
//! - each of the two with a via point beside the obstacles (control::detour; the via point moved
//!   onto the settled tip of the encoder's nearest lattice class),
//! - the optimum search with the simulator as the model, contact included, on the first
//!   `--optimum` episodes: each episode's obstacles fixed (Env::fix_obstacles), the env's own
//!   return maximised (the task's reward with its contact terms), the structured ramps, overshoot
//!   ramps and greedy single-entry search of control::optimum, the greedy stage started from the
//!   best of those and the goal-encoder detour's actions (so it is at least as good as that
//!   baseline in return; not a proven optimum: a local search with a budget).
//!
//! cargo run --release --example obstacle_baselines -- [--config configs/obstacle_reach.yaml]
//!     [--set KEY=VALUE ...] [--seed 1000] [--episodes 100] [--optimum 20] [--greedy-episodes 300]

use clap::Parser;
use rayon::prelude::*;
use softrod::control::detour::{run_detour, DetourParams};
use softrod::control::encoder_controller::EncoderController;
use softrod::control::jacobian_secant::SecantJacobianController;
use softrod::lattice::GoalEncoder;
use softrod::control::obstacle_task::{TaskEpisode, TaskSummary};
use softrod::control::optimum::{search_env, Budget, Objective};
use softrod::episode;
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
    /// The detour's settings (control::detour::DetourParams; defaults: its defaults).
    #[arg(long)]
    margin: Option<f64>,
    #[arg(long)]
    reach: Option<f64>,
    #[arg(long)]
    switch_at: Option<usize>,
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
        .map(|&s| episode::run(&mut env.clone(), s, &mut SecantJacobianController::new(Default::default())).map(|o| TaskEpisode::from(&o)))
        .collect::<Result<_, _>>()?;
    row("Jacobian (settled secants), obstacle-unaware", &newton, dt, t.elapsed().as_secs_f64());

    // The encoder of the 0.2 N table (data/lattice_tips.csv), as report/obstacle_reach.md was
    // measured: the task's target is inside its range. The whole-range table (compiled in) moves
    // the via-point rows by 1-2 mm (encoder via a point 8.3 / 51.4 mm, 38 % within 1 mm, against
    // 6.5 / 52.1 mm, 39 %: 2026-12-24).
    let encoder = GoalEncoder::for_table(Some(softrod::lattice::table::default_path().to_str().ok_or("the table's path is not UTF-8")?))?;
    let settle = |v| encoder.class(v).1;
    let t = Instant::now();
    let enc: Vec<TaskEpisode> = seeds
        .par_iter()
        .map(|&s| episode::run(&mut env.clone(), s, &mut EncoderController::new(encoder)).map(|o| TaskEpisode::from(&o)))
        .collect::<Result<_, _>>()?;
    row("goal encoder played directly, obstacle-unaware", &enc, dt, t.elapsed().as_secs_f64());

    let d = DetourParams::default();
    let p = DetourParams { margin: a.margin.unwrap_or(d.margin), reach: a.reach.unwrap_or(d.reach), switch_at: a.switch_at.unwrap_or(d.switch_at), ..d };
    println!("detour: {p:?}");
    let t = Instant::now();
    let eps: Vec<TaskEpisode> = seeds
        .par_iter()
        .map(|&s| run_detour(&mut env.clone(), p, SecantJacobianController::new(Default::default()), settle, s).map(|(o, _, _)| TaskEpisode::from(&o)))
        .collect::<Result<_, _>>()?;
    row("Jacobian with a via point beside the obstacles", &eps, dt, t.elapsed().as_secs_f64());

    let t = Instant::now();
    let detoured: Vec<(TaskEpisode, softrod::control::Plan)> = seeds
        .par_iter()
        .map(|&s| run_detour(&mut env.clone(), p, EncoderController::new(encoder), settle, s).map(|(o, plan, _)| (TaskEpisode::from(&o), plan)))
        .collect::<Result<_, _>>()?;
    let eps_enc: Vec<TaskEpisode> = detoured.iter().map(|d| d.0).collect();
    row("goal encoder with a via point beside the obstacles", &eps_enc, dt, t.elapsed().as_secs_f64());

    if a.optimum > 0 {
        let budget = Budget { greedy_steps: a.greedy_episodes * env.max_episode_steps() as usize, ..Budget::default() };
        let t = Instant::now();
        let n = a.optimum.min(a.episodes) as usize;
        let mut best = Vec::with_capacity(n);
        let mut same = Vec::with_capacity(n);
        for (i, &s) in seeds[..n].iter().enumerate() {
            let mut e = env.clone();
            e.fix_obstacles(s)?;
            let r = search_env(&e, cfg.env.target.position, &[Objective::EnvReturn], &budget, Some(&detoured[i].1))?.remove(0);
            let stages: Vec<String> = r.stages.iter().map(|st| format!("{} {:.4}", st.name, -st.cost)).collect();
            eprintln!(
                "seed {s}: optimum final error {:.3} mm, return {:.4}, {:.0} episodes simulated, {:.1} s; best return by stage: {}",
                1e3 * r.best.final_error(),
                r.best.episode_return(),
                r.episodes(),
                r.wall.as_secs_f64(),
                stages.join(", ")
            );
            best.push(TaskEpisode::from(&r.best));
            same.push(newton[same.len()]);
        }
        row(&format!("optimum search, the task's return (first {n} episodes)"), &best, dt, t.elapsed().as_secs_f64());
        row(&format!("Jacobian, obstacle-unaware, the same {n} episodes"), &same, dt, 0.0);
        row(&format!("Jacobian with a via point, the same {n} episodes"), &eps[..n], dt, 0.0);
        row(&format!("goal encoder with a via point, the same {n} episodes"), &eps_enc[..n], dt, 0.0);
    }
    Ok(())
}
