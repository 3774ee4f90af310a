//! The Elastica RL benchmark's cases (gym-softrobot 0.3.0's port, `softrod::arm`, and cases 1-4
//! as the original code ran them) trained with softrod's PPO and the benchmark's hyperparameters
//! (Stable-Baselines 2's PPO1 defaults, which the paper's code ran), writing Stable-Baselines'
//! `monitor.csv` (r, l, t per episode).
//!
//! cargo run --release --example elastica_benchmark -- --case tracking --seed 0 \
//!     --timesteps 1000000 --out runs/elastica/tracking_seed0
//! cargo run --release --example elastica_benchmark -- --case original_tracking --batch 16000 \
//!     --timesteps 10000000 --seed 0 --out runs/elastica/original_seed0   # the paper's case 1 run
//! cargo run --release --example elastica_benchmark -- --speed   # env steps/s, no training
//! --recipe sb3: Stable-Baselines3's PPO defaults instead; --case reach | obstacle | obstacle_random;
//! --batch N: PPO1's timesteps_per_actorbatch (the rollout length; 256 by default, the paper
//! swept 1000-128000);
//! --costly-blowup: a blow-up costs -100 - 4.5 per action left instead of the port's -100, so it
//! never pays (ArmConfig::blowup_reward_per_remaining_action); --log-std-init X: the Gaussian
//! policy's initial log standard deviation (0: std 1, the default); --eval-only: evaluate the
//! policy an earlier run saved in --out again (eval.jsonl), without training; --report DIR: carry
//! DIR/elastica_benchmark.md (python/benchmarks/elastica_original_curves.py's table) into
//! DIR/REPORT.md.

use softrod::arm::{ArmEnv, ArmTask, OriginalCase, OriginalConfig, OriginalEnv};
use softrod::rl::{Environment, Ppo, PpoConfig, Schedule, Vectorized};
use std::fmt::Write;
use std::time::Instant;

/// SB2 PPO1's defaults: one env, 256 steps a batch, 4 epochs of minibatches of 64, Adam at
/// 1e-3 and clip 0.2 both annealed linearly to 0, entropy 0.01, value loss weight 1, no gradient
/// clipping, gamma 0.99, lambda 0.95, 64-64 tanh networks, the time limit as the episode's end.
/// (PPO1 standardises the advantages over the whole batch; softrod's PPO per minibatch.)
fn ppo1(seed: u64, timesteps: u64) -> PpoConfig {
    PpoConfig {
        n_steps: 256,
        batch_size: 64,
        n_epochs: 4,
        gamma: 0.99,
        gae_lambda: 0.95,
        clip_range: Schedule::Linear { linear: 0.2 },
        learning_rate: Schedule::Linear { linear: 1e-3 },
        ent_coef: 0.01,
        vf_coef: 1.0,
        max_grad_norm: 1e300,
        total_timesteps: timesteps,
        seed,
        bootstrap_truncation: false,
        ..PpoConfig::default()
    }
}

/// Stable-Baselines3's PPO defaults (2048 steps a rollout, 10 epochs of 64, Adam 3e-4, clip 0.2,
/// no entropy bonus, value weight 0.5, gradient norm 0.5, the time limit bootstrapped).
fn sb3(seed: u64, timesteps: u64) -> PpoConfig {
    PpoConfig { total_timesteps: timesteps, seed, ..PpoConfig::default() }
}

fn task(name: &str) -> ArmTask {
    match name {
        "tracking" => ArmTask::Tracking,
        "reach" => ArmTask::reach(),
        "obstacle" => ArmTask::StructuredObstacles,
        "obstacle_random" => ArmTask::RandomObstacles,
        _ => {
            eprintln!("--case: tracking, reach, obstacle, obstacle_random, original_tracking, original_reaching, original_obstacle or original_obstacle_random");
            std::process::exit(2)
        }
    }
}

/// The env of a case name: one of the port's four, or `original_tracking` / `original_reaching` /
/// `original_obstacle` / `original_obstacle_random`.
enum Case {
    Port(ArmEnv),
    Original(OriginalEnv),
}

fn case(name: &str, costly: bool, knots: Option<Vec<f64>>) -> Case {
    let original = match name {
        "original_tracking" => Some(OriginalCase::Tracking),
        "original_reaching" => Some(OriginalCase::Reaching),
        "original_obstacle" => Some(OriginalCase::StructuredObstacles),
        "original_obstacle_random" => Some(OriginalCase::RandomObstacles),
        _ => None,
    };
    if let Some(c) = original {
        let mut cfg = OriginalConfig::of(c);
        cfg.control_point_fractions = knots;
        return Case::Original(OriginalEnv::with_config(cfg).unwrap_or_else(|e| {
            eprintln!("{e}");
            std::process::exit(2)
        }));
    }
    let t = task(name);
    let mut arm = t.port_config();
    if costly {
        arm = arm.with_costly_blowup();
    }
    Case::Port(ArmEnv::with_config(t, arm).unwrap())
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).cloned();
    if let Some(dir) = arg("--report") {
        // Carries DIR/elastica_benchmark.md (and the other closing sections) into DIR/REPORT.md.
        let path = format!("{dir}/REPORT.md");
        let old = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
        let new = softrod::report::sections::close_report(&old, &dir);
        softrod::io::write_bytes_via_temp(&path, new.as_bytes()).unwrap();
        eprintln!("updated {path}");
        return;
    }
    let name = arg("--case").unwrap_or_else(|| "tracking".into());
    let costly = args.iter().any(|a| a == "--costly-blowup");
    // --knots 0.4,0.9: the original cases' control points placed as cases 3-4's code had them
    // before 2020-11-02 (OriginalConfig::control_point_fractions).
    let knots: Option<Vec<f64>> = arg("--knots").map(|s| s.split(',').map(|v| v.parse().unwrap_or(f64::NAN)).collect());
    match case(&name, costly, knots) {
        Case::Port(env) => run(env, &name, &args, costly),
        Case::Original(env) => run(env, &name, &args, costly),
    }
}

fn run<E: Environment + Send>(mut env: E, case: &str, args: &[String], costly: bool) {
    let arg = |name: &str| args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).cloned();
    let dim = match env.action_space() {
        softrod::rl::ActionSpace::Box { low, .. } => low.len(),
        _ => unreachable!("the arm's actions are boxes"),
    };
    if args.iter().any(|a| a == "--speed") {
        let mut rng = softrod::rng::SplitMix64::new(1);
        let t = Instant::now();
        let (mut steps, mut episodes) = (0u64, 0u64);
        while episodes < 10 && t.elapsed().as_secs_f64() < 60.0 {
            env.reset(Some(episodes)).unwrap();
            loop {
                let a: Vec<f64> = (0..dim).map(|_| 0.2 * (2.0 * rng.next_f64() - 1.0)).collect();
                let s = env.step(&a).unwrap();
                steps += 1;
                if s.terminated || s.truncated {
                    break;
                }
            }
            episodes += 1;
        }
        let dt = t.elapsed().as_secs_f64();
        println!("{case}: {steps} env steps in {dt:.3} s: {:.0} env steps/s, {:.1} ms an episode ({} episodes)", steps as f64 / dt, dt / episodes as f64 * 1e3, episodes);
        return;
    }
    let seed: u64 = arg("--seed").and_then(|s| s.parse().ok()).unwrap_or(0);
    let timesteps: u64 = arg("--timesteps").and_then(|s| s.parse().ok()).unwrap_or(1_000_000);
    let out = std::path::PathBuf::from(arg("--out").unwrap_or_else(|| format!("runs/elastica/{case}_seed{seed}")));
    std::fs::create_dir_all(&out).unwrap();
    if args.iter().any(|a| a == "--eval-only") {
        // The saved policy of an earlier run in OUT, evaluated again.
        let ppo = Ppo::load_for_evaluation(out.join("policy.ckpt.gz")).unwrap();
        let summary = evaluate(&ppo, &mut env, seed, &out);
        println!("{case} seed {seed}: policy of {}, on 10 episodes, {}", out.display(), summary.join("; "));
        return;
    }
    let (obs_dim, space) = (env.obs_dim(), env.action_space());
    let mut venv = Vectorized::new(vec![env], false);
    let recipe = arg("--recipe").unwrap_or_else(|| "ppo1".into());
    let config = match recipe.as_str() {
        "ppo1" => ppo1(seed, timesteps),
        "sb3" => sb3(seed, timesteps),
        _ => {
            eprintln!("--recipe: ppo1 (the benchmark's) or sb3");
            std::process::exit(2)
        }
    };
    let mut config = config;
    if let Some(v) = arg("--log-std-init").and_then(|s| s.parse().ok()) {
        config.log_std_init = v;
    }
    if let Some(n) = arg("--batch").and_then(|s| s.parse().ok()) {
        config.n_steps = n;
    }
    if args.iter().any(|a| a == "--adv-over-rollout") {
        config.normalize_advantage_over_rollout = true;
    }
    let adv_rollout = config.normalize_advantage_over_rollout;
    let batch = config.n_steps;
    let mut ppo = Ppo::new(config, obs_dim, space).unwrap();
    ppo.check_env(&venv).unwrap();
    // The run's files are written at its end through the write rule (a temporary, then a rename):
    // an interrupted or failed run leaves an earlier run's files as they were.
    let mut monitor = String::new();
    writeln!(monitor, "#{{\"t_start\": 0, \"env_id\": \"softrod/ElasticaArm-{case}\", \"seed\": {seed}, \"recipe\": \"{recipe}\", \"batch\": {batch}, \"costly_blowup\": {costly}, \"advantages_over_rollout\": {adv_rollout}, \"knots\": \"{}\"}}\nr,l,t", arg("--knots").unwrap_or_default()).unwrap();
    let start = Instant::now();
    let mut episodes = 0u64;
    let mut last_print = 0.0;
    let mut recent: Vec<f64> = Vec::new();
    ppo.learn(&mut venv, |p, stats| {
        let t = start.elapsed().as_secs_f64();
        for e in &stats.episodes {
            episodes += 1;
            recent.push(e.ret);
            writeln!(monitor, "{:.6},{},{:.6}", e.ret, e.length, t).unwrap();
        }
        if t - last_print > 30.0 || p.done() {
            last_print = t;
            let tail = &recent[recent.len().saturating_sub(20)..];
            let mean = tail.iter().sum::<f64>() / tail.len().max(1) as f64;
            println!("{case} {recipe} seed {seed}: {} steps, {episodes} episodes, mean return of the last 20 {mean:.3}, {t:.0} s", p.counters.num_timesteps);
        }
        true
    })
    .unwrap();
    softrod::io::write_bytes_via_temp(out.join("monitor.csv"), monitor.as_bytes()).unwrap();
    let train_s = start.elapsed().as_secs_f64();
    ppo.save_policy(out.join("policy.ckpt.gz")).unwrap();
    let mut eval_env = venv.envs.pop().unwrap();
    let summary = evaluate(&ppo, &mut eval_env, seed, &out);
    println!("{case} {recipe} seed {seed}: done in {train_s:.1} s; final policy on 10 episodes, {}", summary.join("; "));
}

/// The policy on 10 fresh episodes (seeds 1000-1009), deterministic (the Gaussian's mean,
/// clipped) and sampled (SB2's default predict, as in training): whether it blows up, its
/// return, the tip's distance at the end and on average; written to OUT/eval.jsonl.
fn evaluate<E: Environment>(ppo: &Ppo, env: &mut E, seed: u64, out: &std::path::Path) -> Vec<String> {
    let mut lines = Vec::new();
    let mut summary = Vec::new();
    let mut rng = softrod::rl::rng::Rng::new(seed ^ 0xE7A1);
    let (mut outside, mut entries) = (0usize, 0usize);
    for sampled in [false, true] {
        let (mut blowups, mut finals, mut means, mut returns) = (0, Vec::new(), Vec::new(), Vec::new());
        for ep in 0..10u64 {
            let mut obs = env.reset(Some(1000 + ep)).unwrap();
            let (mut ret, mut sum, mut n, mut last) = (0.0, 0.0, 0u64, f64::NAN);
            loop {
                let a = if sampled {
                    ppo.sample_one(&obs, &mut rng)
                } else {
                    // The Gaussian's mean before the clip: how often it leaves the box.
                    let mut o = ndarray::Array2::from_shape_vec((1, obs.len()), obs.clone()).unwrap();
                    ppo.normalize(&mut o);
                    let mean = ppo.policy.act(o.view(), None).actions;
                    outside += mean.iter().filter(|m| m.abs() > 1.0).count();
                    entries += mean.len();
                    ppo.predict_one(&obs)
                };
                let s = env.step(&a).unwrap();
                ret += s.reward;
                if s.terminated {
                    blowups += 1;
                    break;
                }
                let d = s.info.iter().find(|(k, _)| *k == "tip_target_distance").map_or(f64::NAN, |(_, v)| *v);
                sum += d;
                n += 1;
                last = d;
                obs = s.obs;
                if s.truncated {
                    break;
                }
            }
            returns.push(ret);
            if last.is_finite() {
                finals.push(last);
                means.push(sum / n as f64);
            }
            lines.push(format!("{{\"seed\": {}, \"policy\": \"{}\", \"return\": {ret}, \"actions\": {n}, \"final_distance_m\": {}, \"mean_distance_m\": {}}}", 1000 + ep, if sampled { "sampled" } else { "deterministic" }, if last.is_finite() { last.to_string() } else { "null".into() }, if n > 0 { (sum / n as f64).to_string() } else { "null".into() }));
        }
        let median = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            if v.is_empty() { f64::NAN } else { v[v.len() / 2] }
        };
        summary.push(format!(
            "{}: {blowups} blow-ups, median return {:.2}, median final distance {:.4} m, median mean distance {:.4} m",
            if sampled { "sampled" } else { "deterministic" },
            median(&mut returns),
            median(&mut finals),
            median(&mut means)
        ));
    }
    softrod::io::write_bytes_via_temp(out.join("eval.jsonl"), (lines.join("\n") + "\n").as_bytes()).unwrap();
    softrod::io::write_bytes_via_temp(out.join("eval.jsonl"), (lines.join("\n") + "\n").as_bytes()).unwrap();
    let std: Vec<String> = ppo.policy.log_std().iter().map(|l| format!("{:.2}", l.exp())).collect();
    summary.push(format!("the deterministic means outside [-1, 1]: {:.1} % of entries; the Gaussian's std: [{}]", 100.0 * outside as f64 / entries.max(1) as f64, std.join(", ")));
    summary
}
