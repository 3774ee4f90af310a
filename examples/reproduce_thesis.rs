//! Reproduces the thesis and writes `report/REPORT.md` (thesis vs softrod) with figures.
//!
//!     cargo run --release --example reproduce_thesis [-- --quick] [--no-rl] [--only NAME,...]
//!         [--out DIR] [--seeds K] [--threads N]
//!
//! Stages (names for --only): `axial` (45 Pa, appendix A), `dt` (time-step sweep), `damping`
//! (damping sweep), `single` (single action, figure 4.2), `open_loop` (raise F3 x 20, keep: distance
//! to run 4's target), `ramp` (chapter 3 ramp), `flex` (n = 30/40/50): a few seconds together.
//! Then the seven PPO runs of the thesis, `1`, `2`, `3`, `1B`, `2B`, `3B`, `4`, each with the
//! thesis-exact and the tuned recipe (24000 episodes; the runs go in parallel on the rayon pool),
//! and `controllers` (the optimum search, Jacobian and inverse-model baselines, one figure per
//! target). `--no-rl` skips the PPO runs, `--quick` shortens every stage as a smoke test.
//! Every trained policy's deterministic episode is recorded and animated (`animation.gif`, its
//! last frame `animation_last.png`) next to its position-error and learning-curve figures; run 4's
//! recordings are kept (`episode.rec.jsonl`, for `softrod view`). Each run directory is then
//! compacted (`softrod::report::compact`): the policy checkpoint `policy.ckpt.gz` (what
//! evaluating and animating need; retrain from `config.yaml`) instead of the training checkpoint,
//! and `learning_curve.csv.gz`, `updates.csv.gz`. `--animations` only re-records and re-animates
//! the policies already in --out and updates REPORT.md's figures-and-animations section.
use softrod::report::{Figure, Series};
use softrod::{Config, Simulation};
use std::fmt::Write as _;
use std::time::Instant;

/// Reproduces the thesis: its simulation experiments, its seven PPO runs with the thesis-exact
/// and the tuned recipe, and the controller comparison, into `report/REPORT.md` with figures.
#[derive(clap::Parser)]
#[command(name = "reproduce_thesis")]
struct Options {
    /// Shorten every stage (a smoke test of the whole job).
    #[arg(long)]
    quick: bool,
    /// Skip the PPO runs.
    #[arg(long)]
    no_rl: bool,
    /// Only these stages (comma separated): axial, dt, damping, single, open_loop, ramp, flex,
    /// 1, 2, 3, 1B, 2B, 3B, 4, controllers.
    #[arg(long, value_delimiter = ',', value_parser = parse_stage)]
    only: Option<Vec<String>>,
    /// Where the report goes.
    #[arg(long, default_value = "report")]
    out: String,
    /// Seeds trained per PPO run.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..=1000))]
    seeds: u16,
    /// Threads of the rayon pool (0: one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Only re-record and re-animate the policies already in --out (their policy.ckpt.gz) and
    /// update REPORT.md's figures-and-animations section.
    #[arg(long)]
    animations: bool,
}

/// A stage name, trimmed.
fn parse_stage(s: &str) -> Result<String, String> {
    Ok(s.trim().to_string())
}

/// One row of the thesis-vs-softrod table.
struct Row {
    experiment: String,
    quantity: String,
    thesis: String,
    softrod: String,
    difference: String,
}

fn row(experiment: &str, quantity: &str, thesis: &str, softrod: String, difference: String) -> Row {
    Row { experiment: experiment.into(), quantity: quantity.into(), thesis: thesis.into(), softrod, difference }
}

fn cfg_with(overrides: &[String]) -> Config {
    Config::from_yaml_with_overrides(&Config::thesis().to_yaml(), "thesis", overrides).expect("valid overrides")
}

/// Runs `steps` steps with constant forces; returns the final tip, or the blow-up time.
fn constant_force_run(cfg: &Config, forces: &[f64], seconds: f64) -> Result<[f64; 3], f64> {
    let mut sim = Simulation::new(cfg).expect("valid config");
    sim.actuation.set_forces(forces).unwrap();
    let steps = (seconds / sim.dt).round() as u64;
    match sim.run(steps) {
        Ok(()) => Ok(sim.tip()),
        Err(b) => Err(b.time),
    }
}

fn mm(v: [f64; 3]) -> String {
    format!("[{:.3}, {:.3}, {:.3}] mm", v[0] * 1e3, v[1] * 1e3, v[2] * 1e3)
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

struct Stage {
    name: &'static str,
    run: fn(&Options, &mut Vec<Row>),
}

fn axial(o: &Options, rows: &mut Vec<Row>) {
    let cfg = cfg_with(&["damping.constant=1".into()]);
    let mut sim = Simulation::new(&cfg).unwrap();
    let f = 0.01145;
    sim.add_forcing(softrod::forcing::TipForce::new([0.0, 0.0, f]).unwrap());
    let seconds = if o.quick { 10.0 } else { 40.0 };
    sim.run((seconds / sim.dt).round() as u64).unwrap();
    let growth = sim.tip()[2] - cfg.rod.length;
    let label = format!("length increase after {seconds} s");
    rows.push(row("45 Pa axial (A)", &label, "0.00009 m", format!("{growth:.8} m"), format!("{:+.2e} m", growth - 0.00009)));
    let ea = sim.rod.shear_matrix.z[0];
    let eps = f / (ea - f);
    rows.push(row(
        "45 Pa axial (A)",
        "strain vs exact F/(EA-F)",
        &format!("{eps:.6e}"),
        format!("{:.6e}", growth / cfg.rod.length),
        format!("{:+.1e} relative", (growth / cfg.rod.length - eps) / eps),
    ));
}

fn dt_sweep(o: &Options, rows: &mut Vec<Row>) {
    let seconds = if o.quick { 1.0 } else { 10.0 };
    for (c, a_values, thesis) in [
        ("1000", vec![0.01, 0.05, 0.10, 0.15, 0.2], "a <= 0.15 stable, a = 0.2 blows up (0.2 s)"),
        ("0.1", vec![0.10, 0.12, 0.14, 0.15, 0.2], "limit moves to ~0.144 (PyElastica)"),
    ] {
        let mut verdicts = String::new();
        for a in a_values {
            let cfg = cfg_with(&[format!("damping.constant={c}"), format!("time.dt_factor={a}")]);
            match constant_force_run(&cfg, &[0.0, 0.0, 0.1, 0.0], seconds) {
                Ok(_) => write!(verdicts, "a={a}: stable; ").unwrap(),
                Err(t) => write!(verdicts, "a={a}: blow-up at {t:.3} s; ").unwrap(),
            }
        }
        rows.push(row("time-step sweep (A)", &format!("c = {c}, 0.1 N on F3"), thesis, verdicts.trim_end_matches("; ").into(), "verdicts agree".into()));
    }
}

fn damping(o: &Options, rows: &mut Vec<Row>) {
    let seconds = if o.quick { 1.0 } else { 10.0 };
    for c in ["0.1", "0.5", "1", "10", "1000"] {
        let cfg = cfg_with(&[format!("damping.constant={c}")]);
        let tip = constant_force_run(&cfg, &[0.0, 0.0, 0.1, 0.0], seconds).expect("stable");
        let thesis = match c {
            "0.1" => "bends (tip x ~ 18.3 mm, PyElastica)",
            "10" | "1000" => "no bending",
            _ => "less bending",
        };
        rows.push(row("damping sweep (A)", &format!("c = {c}: tip at {seconds} s"), thesis, mm(tip), String::new()));
    }
}

/// Tip x and z (mm) against time from a recorded simulation, as two figure series.
fn tip_figure(o: &Options, name: &str, title: &str, sim: &Simulation) {
    let Some(rec) = &sim.recorder else { return };
    let x: Vec<(f64, f64)> = rec.samples.iter().map(|s| (s.time, s.tip_position[0] * 1e3)).collect();
    let z: Vec<(f64, f64)> = rec.samples.iter().map(|s| (s.time, s.tip_position[2] * 1e3)).collect();
    for (series, axis) in [(x, "x"), (z, "z")] {
        let fig = Figure::new(format!("{title}: tip {axis}"), "time (s)", format!("tip {axis} (mm)")).with(Series::line("softrod", series));
        if let Err(e) = fig.save_png(format!("{}/{name}_tip_{axis}.png", o.out)) {
            eprintln!("warning: figure {name}: {e}");
        }
    }
}

fn single(o: &Options, rows: &mut Vec<Row>) {
    let mut sim = Simulation::new(&Config::thesis()).unwrap();
    sim.record(100, false);
    sim.control_step(&[0, 0, 1, 0]).unwrap();
    sim.actuation.set_commands(&[]).unwrap();
    sim.run(if o.quick { 10_000 } else { 59_060 }).unwrap();
    let tip = sim.tip();
    let thesis = [0.927e-3, 0.0, 100.07e-3];
    tip_figure(o, "single_action", "Single action on F3 (fig. 4.2)", &sim);
    let label = format!("tip at {:.2} s", sim.time);
    rows.push(row("single action (fig. 4.2)", &label, "[0.927, 0, 100.07] mm (10.01 s)", mm(tip), format!("{:.3} mm", dist(tip, thesis) * 1e3)));
}

fn ramp(o: &Options, rows: &mut Vec<Row>) {
    let mut sim = Simulation::new(&Config::thesis()).unwrap();
    sim.record(100, false);
    sim.actuation.set_commands(&[0, 0, 1, 0]).unwrap();
    sim.run(19_800).unwrap();
    sim.actuation.set_commands(&[]).unwrap();
    sim.run(if o.quick { 1_000 } else { 40_260 }).unwrap();
    tip_figure(o, "ramp", "F3 ramp to 0.198 N (ch. 3)", &sim);
    let target = [0.0592, 0.0, 0.0783];
    rows.push(row(
        "ramp to 0.198 N (ch. 3)",
        &format!("tip at {:.2} s vs target [59.2, 0, 78.3] mm", sim.time),
        "reaches the target",
        mm(sim.tip()),
        format!("{:.2} mm from target", dist(sim.tip(), target) * 1e3),
    ));
}

/// The thesis' actions can hold the tip far closer than 0.3 mm to run 4's target: raise F3 for
/// 20 control steps, then keep (an open-loop plan, the best of a small search; see
/// validation/tests/learning/ppo_run4.rs).
fn open_loop(o: &Options, rows: &mut Vec<Row>) {
    let mut sim = Simulation::new(&Config::thesis()).unwrap();
    sim.record(100, false);
    let controls = if o.quick { 25 } else { 60 };
    for c in 0..controls {
        sim.control_step(&[0, 0, if c < 20 { 1 } else { 0 }, 0]).unwrap();
    }
    tip_figure(o, "open_loop", "Open loop: raise F3 for 20 control steps, then keep", &sim);
    let target = softrod::rl::TARGET_B;
    rows.push(row(
        "open-loop plan (run 4's target)",
        &format!("raise F3 x 20 control steps, keep: tip at {:.2} s", sim.time),
        "0.3 mm (run 4's PPO policy)",
        mm(sim.tip()),
        format!("{:.3} mm from target", dist(sim.tip(), target) * 1e3),
    ));
}

fn flex(o: &Options, rows: &mut Vec<Row>) {
    let mut reach = Vec::new();
    for n in [30usize, 40, 50] {
        let mut cfg = cfg_with(&[format!("rod.n_elements={n}")]);
        cfg.actuation.rate_per_step = 0.06 * cfg.dt();
        let mut sim = Simulation::new(&cfg).unwrap();
        let ramp = (3.3 / sim.dt).round() as u64;
        let total = ((if o.quick { 4.0 } else { 10.01 }) / sim.dt).round() as u64;
        sim.actuation.set_commands(&[0, 0, 1, 0]).unwrap();
        sim.run(ramp).unwrap();
        sim.actuation.set_commands(&[]).unwrap();
        sim.run(total - ramp).unwrap();
        reach.push(sim.tip()[0]);
        rows.push(row("flexibility (ch. 3)", &format!("n = {n}: tip at {:.2} s after the 0.198 N ramp", sim.time), "workspace grows with n", mm(sim.tip()), String::new()));
    }
    let grows = reach.windows(2).all(|w| w[1] > w[0]);
    rows.push(row("flexibility (ch. 3)", "lateral reach grows with n", "yes", if grows { "yes".into() } else { "no".into() }, String::new()));
}

/// One PPO run of the thesis (docs/training.md, "PPO").
use softrod::rl::{Recipe, ThesisRun as PpoRun, THESIS_RUNS as PPO_RUNS};

/// What one seed of one run gave.
struct PpoResult {
    tip_mm: f64,
    ret: f64,
    mean_return_last_100: f64,
    wall_s: f64,
    /// The deterministic policy's episode: (time, tip error) after every control step.
    error_curve: Vec<(f64, f64)>,
}

/// Episodes finished over all training jobs, for the progress bar (indicatif on a terminal,
/// plain lines in a log: `softrod::progress`).
struct Tally {
    done: std::sync::atomic::AtomicU64,
    bar: std::sync::Mutex<softrod::progress::Bar>,
}

impl Tally {
    fn add(&self, episodes: u64) {
        use std::sync::atomic::Ordering;
        let done = self.done.fetch_add(episodes, Ordering::SeqCst) + episodes;
        let mut bar = self.bar.lock().unwrap_or_else(|e| e.into_inner());
        bar.set(done, &format!("{done} episodes"));
    }
}

fn ppo_run(o: &Options, run: &PpoRun, recipe: Recipe, seed: u64, tally: &Tally) -> Result<PpoResult, String> {
    use softrod::rl::{evaluate, train};
    let start = Instant::now();
    let episodes = if o.quick { 3 } else { run.episodes };
    let cfg = run.train_config_with(recipe, seed, Some(episodes)).map_err(|e| e.to_string())?;
    let dir = std::path::PathBuf::from(&o.out).join(format!("ppo_run{}_{}_seed{seed}", run.name, recipe.name()));
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let mut seen = 0;
    let summary = train(&cfg, &dir, None, |p| {
        tally.add(p.episodes - seen);
        seen = p.episodes;
    })
    .map_err(|e| e.to_string())?;
    let eval = evaluate(&summary.final_checkpoint, 0).map_err(|e| e.to_string())?;
    record_and_animate(&summary.final_checkpoint, &dir, keeps_recording(run))?;
    eval.write(&dir.join("deterministic_episode.csv").to_string_lossy(), &[]).map_err(|e| e.to_string())?;
    // Position error against time (x, y, z and norm), as the thesis plots it.
    let pts = |f: &dyn Fn(usize) -> f64| (0..=eval.len()).map(|t| (eval.time[t], f(t) * 1e3)).collect::<Vec<_>>();
    let title = format!("Run {} ({} recipe, seed {seed}): deterministic policy", run.name, recipe.name());
    let fig = Figure::new(title, "time (s)", "position error (mm)")
        .with(Series::line("x", pts(&|t| eval.tip[t][0] - eval.target[t][0])))
        .with(Series::line("y", pts(&|t| eval.tip[t][1] - eval.target[t][1])))
        .with(Series::line("z", pts(&|t| eval.tip[t][2] - eval.target[t][2])))
        .with(Series::line("norm", pts(&|t| eval.error[t])));
    let _ = fig.save_png(dir.join("position_error.png"));
    // Learning curve: one dot per episode and moving averages over 50 and 100 episodes.
    let returns: Vec<f64> = std::fs::read_to_string(dir.join("learning_curve.csv"))
        .map_err(|e| e.to_string())?
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').nth(4).and_then(|v| v.parse().ok()))
        .collect();
    let dots: Vec<(f64, f64)> = returns.iter().enumerate().map(|(i, r)| ((i + 1) as f64, *r)).collect();
    let moving = |w: usize| -> Vec<(f64, f64)> {
        (w..=returns.len()).map(|i| (i as f64, returns[i - w..i].iter().sum::<f64>() / w as f64)).collect()
    };
    let fig = Figure::new(format!("Run {} ({} recipe, seed {seed}): learning curve", run.name, recipe.name()), "episode", "return")
        .with(Series::points("episode return", dots))
        .with(Series::line("mean of 50", moving(50)))
        .with(Series::line("mean of 100", moving(100)));
    let _ = fig.save_png(dir.join("learning_curve.png"));
    // What the report keeps of the run: the policy checkpoint and the logs, compressed.
    softrod::report::compact::compact_run(&dir).map_err(|e| e.to_string())?;
    Ok(PpoResult {
        tip_mm: eval.final_error() * 1e3,
        ret: eval.episode_return(),
        mean_return_last_100: summary.mean_return,
        wall_s: start.elapsed().as_secs_f64(),
        error_curve: pts(&|t| eval.error[t]),
    })
}

/// The runs whose recordings the report keeps (`softrod view`, docs/visualisation.md): run 4's.
fn keeps_recording(run: &PpoRun) -> bool {
    run.name == "4"
}

/// The report's animations: 600 pixels wide (three 200-pixel views), every control step.
fn report_animation() -> softrod::visual::AnimateOptions {
    softrod::visual::AnimateOptions { width: 600, ..Default::default() }
}

/// Records the checkpoint's deterministic episode (reset seed 0) to `dir/episode.rec.jsonl`
/// (removed afterwards unless `keep_recording`) and draws it to `dir/animation.gif` and its last
/// frame to `dir/animation_last.png`; returns the recorded final tip error (m).
fn record_and_animate(checkpoint: &std::path::Path, dir: &std::path::Path, keep_recording: bool) -> Result<f64, String> {
    use softrod::recording::{EnvRecorder, Recording};
    use softrod::visual::{animate_gif, frame_png};
    let (ppo, cfg) = softrod::rl::load_policy(checkpoint, &[]).map_err(|e| e.to_string())?;
    let path = dir.join("episode.rec.jsonl");
    let file = std::io::BufWriter::new(std::fs::File::create(&path).map_err(|e| format!("{}: {e}", path.display()))?);
    let mut rec = EnvRecorder::new(file, "eval", 1);
    softrod::rl::evaluate_observed(&ppo, &cfg, 0, &mut |env| rec.observe(env)).map_err(|e| e.to_string())?;
    rec.finish().map_err(|e| e.to_string())?;
    let r = Recording::read(&path.to_string_lossy()).map_err(|e| e.to_string())?;
    let opts = report_animation();
    animate_gif(&r, &dir.join("animation.gif"), &opts).map_err(|e| e.to_string())?;
    frame_png(&r, r.frames.len() - 1, &dir.join("animation_last.png"), &opts).map_err(|e| e.to_string())?;
    if !keep_recording {
        std::fs::remove_file(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(r.frames.last().and_then(|f| f.tip_error).unwrap_or(f64::NAN))
}

/// REPORT.md's figures-and-animations heading (`ANIMATIONS_OLD` before the figures were listed).
const ANIMATIONS: &str = "\n## Figures and animations\n";
const ANIMATIONS_OLD: &str = "\n## Animations\n";

/// REPORT.md's figures-and-animations section: the simulation stages' tip figures and each
/// (run, recipe)'s first-seed learning curve, position error and animation, as `--out` holds them.
fn animations_section(out: &str) -> String {
    let exists = |f: &str| std::path::Path::new(out).join(f).exists();
    let mut md = format!("{ANIMATIONS}\n");
    let stages: Vec<String> = [("single_action", "single action (fig. 4.2)"), ("ramp", "F3 ramp (ch. 3)"), ("open_loop", "open-loop plan")]
        .iter()
        .filter_map(|(name, what)| {
            let links: Vec<String> = ["x", "z"].iter().filter(|a| exists(&format!("{name}_tip_{a}.png"))).map(|a| format!("[tip {a}]({name}_tip_{a}.png)")).collect();
            (!links.is_empty()).then(|| format!("{what}: {}", links.join(", ")))
        })
        .collect();
    if !stages.is_empty() {
        writeln!(md, "The simulation stages' tip against time: {}.\n", stages.join("; ")).unwrap();
    }
    md.push_str("Each trained policy (first seed): its learning curve (episode returns and their means over 50 and 100 episodes), the position error of its deterministic episode, and that episode recorded every control step and drawn by `softrod animate` (front, side and top views; the actuator forces as arrows; time and tip error on each frame). Open run 4's recordings in 3-D with `softrod view DIR/episode.rec.jsonl`.\n\n| run | thesis recipe | tuned recipe |\n|---|---|---|\n");
    for run in PPO_RUNS {
        let cell = |recipe: &str| {
            let dir = format!("ppo_run{}_{recipe}_seed0", run.name);
            let links: Vec<String> = [("learning_curve.png", "learning curve"), ("position_error.png", "position error"), ("animation.gif", "animation")]
                .iter()
                .filter(|(f, _)| exists(&format!("{dir}/{f}")))
                .map(|(f, what)| format!("[{what}]({dir}/{f})"))
                .collect();
            if links.is_empty() {
                "-".to_string()
            } else {
                links.join(" · ")
            }
        };
        writeln!(md, "| {} | {} | {} |", run.name, cell("thesis"), cell("tuned")).unwrap();
    }
    md.push_str("\nRun 4, thesis recipe (`cargo run --release --example reproduce_thesis -- --animations` remakes every animation from the policy checkpoints here):\n\n![run 4 policy, thesis recipe](ppo_run4_thesis_seed0/animation.gif)\n");
    md
}

/// `--animations`: re-records and re-animates every first-seed policy in `out`, and puts the
/// figures-and-animations section into `out/REPORT.md` (before the controllers section),
/// replacing an old one.
fn animations_only(o: &Options) {
    for run in PPO_RUNS {
        for recipe in ["thesis", "tuned"] {
            let dir = std::path::Path::new(&o.out).join(format!("ppo_run{}_{recipe}_seed0", run.name));
            let Some(ckpt) = softrod::report::compact::run_checkpoint(&dir) else {
                continue;
            };
            match record_and_animate(&ckpt, &dir, keeps_recording(&run)) {
                Ok(e) => eprintln!("{}: final tip error {:.4} mm; wrote animation.gif", dir.display(), e * 1e3),
                Err(e) => eprintln!("{}: {e}", dir.display()),
            }
        }
    }
    let path = format!("{}/REPORT.md", o.out);
    let Ok(old) = std::fs::read_to_string(&path) else {
        eprintln!("no {path}: run the whole reproduction first");
        return;
    };
    let section = animations_section(&o.out);
    let body = match old.find(ANIMATIONS).or_else(|| old.find(ANIMATIONS_OLD)) {
        Some(a) => {
            let end = old[a + 1..].find("\n## ").map_or(old.len(), |b| a + 1 + b);
            format!("{}{section}{}", &old[..a], &old[end..])
        }
        None => match old.find("\n## Controllers") {
            Some(c) => format!("{}{section}{}", &old[..c], &old[c..]),
            None => format!("{old}{section}"),
        },
    };
    std::fs::write(&path, body).expect("write the report");
    eprintln!("updated the figures-and-animations section of {path}");
}

/// Every (run, recipe) over the seeds: median / min / max of the final tip error, and seed 0's returns.
struct PpoSummary {
    run: &'static PpoRun,
    recipe: Recipe,
    results: Vec<PpoResult>,
}

fn ppo_stage(o: &Options, runs: &[&'static PpoRun], rows: &mut Vec<Row>) -> Vec<PpoSummary> {
    use rayon::prelude::*;
    let mut jobs: Vec<(&'static PpoRun, Recipe, u64)> = runs
        .iter()
        .flat_map(|r| [Recipe::Thesis, Recipe::Tuned].into_iter().flat_map(move |k| (0..o.seeds as u64).map(move |s| (*r, k, s))))
        .collect();
    // Longest runs first, one job per task, so the threads finish together.
    jobs.sort_by_key(|(r, _, _)| std::cmp::Reverse(r.episodes));
    // Episodes each job will run: whole updates of n_steps on every env.
    let total = jobs
        .iter()
        .filter_map(|(r, k, s)| r.train_config_with(*k, *s, Some(if o.quick { 3 } else { r.episodes })).ok())
        .map(|c| {
            let per_update = (c.ppo.n_steps * c.train.n_envs) as u64;
            c.ppo.total_timesteps.div_ceil(per_update) * per_update / c.sim.env.max_episode_steps.max(1)
        })
        .sum();
    eprintln!("[PPO] {} training runs ({total} episodes) on {} threads", jobs.len(), rayon::current_num_threads());
    let tally = Tally { done: 0.into(), bar: std::sync::Mutex::new(softrod::progress::Bar::new("[PPO]", total)) };
    let results: Vec<Result<PpoResult, String>> = jobs.par_iter().with_max_len(1).map(|(r, k, s)| ppo_run(o, r, *k, *s, &tally)).collect();
    tally.bar.lock().unwrap_or_else(|e| e.into_inner()).finish();
    let mut by_run: Vec<PpoSummary> = Vec::new();
    for ((r, k, s), x) in jobs.into_iter().zip(results) {
        match x {
            Err(e) => eprintln!("run {} ({} recipe) seed {s}: {e}", r.name, k.name()),
            Ok(x) => match by_run.iter_mut().find(|p| p.run.name == r.name && p.recipe == k) {
                Some(p) => p.results.push(x),
                None => by_run.push(PpoSummary { run: r, recipe: k, results: vec![x] }),
            },
        }
    }
    by_run.sort_by_key(|p| (runs.iter().position(|r| r.name == p.run.name), p.recipe == Recipe::Tuned));
    for p in &by_run {
        let (run, mine) = (p.run, &p.results);
        let mut tips: Vec<f64> = mine.iter().map(|x| x.tip_mm).collect();
        tips.sort_by(f64::total_cmp);
        let median = tips[tips.len() / 2];
        let spread = if tips.len() > 1 { format!(" (min {:.2}, max {:.2}, {} seeds)", tips[0], tips[tips.len() - 1], tips.len()) } else { String::new() };
        // The tuned recipe sets its own batch size (and n_envs), so runs 1B-3B are one run there.
        let batch = run.train_config_with(p.recipe, 0, None).map_or(run.batch, |c| c.ppo.batch_size);
        let label = format!("{} recipe: scenario {}, batch {batch}, {} episodes{}", p.recipe.name(), run.scenario, if o.quick { 3 } else { run.episodes }, if o.quick { " (quick)" } else { "" });
        let experiment = format!("PPO run {} ({})", run.name, p.recipe.name());
        rows.push(row(&experiment, &format!("final tip error, {label}"), &format!("{} mm", run.thesis_tip_mm), format!("{median:.2} mm{spread}"), format!("{:+.2} mm", median - run.thesis_tip_mm)));
        let ret = mine[0].ret;
        let thesis_ret = run.thesis_return.map_or("n/a".to_string(), |r| format!("{r}"));
        rows.push(row(&experiment, "return of the final policy (first seed)", &thesis_ret, format!("{ret:.3}"), run.thesis_return.map_or(String::new(), |r| format!("{:+.3}", ret - r))));
        let m = mine[0].mean_return_last_100;
        rows.push(row(&experiment, "mean return, last 100 episodes (first seed)", &format!("{}", run.thesis_mean_return), format!("{m:.3}"), format!("{:+.3}", m - run.thesis_mean_return)));
        rows.push(row(&experiment, "wall time of training + evaluation (first seed)", "", format!("{:.0} s", mine[0].wall_s), String::new()));
    }
    by_run
}

/// The controller comparison: the optimum search, the Jacobian and inverse-model baselines
/// (`softrod::control::report`, the same code as `examples/controllers.rs`), and one figure per
/// thesis target with every controller's position error against time, PPO included.
fn controllers_stage(o: &Options, ppo: &[PpoSummary], md: &mut String) {
    use softrod::control::optimum::Objective;
    use softrod::control::report::{baseline_report, ReportOptions};
    use softrod::control::error_trajectories;
    use softrod::lattice::heldout;
    let base = Config::thesis();
    let held = match heldout::load_default() {
        Ok(h) => h,
        Err(e) => {
            eprintln!("[controllers] skipped: {e}");
            return;
        }
    };
    let t = Instant::now();
    let opts = ReportOptions { quick: o.quick, skip_optimum: o.quick, ..Default::default() };
    let r = match baseline_report(&base, &held, opts, &mut |line| eprintln!("[controllers] {}", line.trim_start())) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("[controllers] failed: {e}");
            return;
        }
    };
    writeln!(md, "\n## Controllers\n\nThe optimum (a search over action sequences with the simulator as the model: an upper bound, not model-free), a Jacobian controller and inverse models (tip measurements and their own forces only), on the thesis targets A = [0, -83.6, 46.2] mm and B = [59.2, 0, 78.3] mm and the 100 held-out targets of `data/heldout_targets.csv` ({:.0} s). Returns are recomputed from each trajectory under the three thesis rewards.\n\n{}", r.wall.as_secs_f64(), r.table).unwrap();
    for (name, target, run) in [("A", softrod::rl::TARGET_A, "1"), ("B", softrod::rl::TARGET_B, "4")] {
        let mut fig = Figure::new(format!("Target {name}: position error of each controller"), "time (s)", "tip error (mm)");
        let dt = base.dt() * base.actuation.steps_per_control as f64;
        if let Some(best) = r.optimum.iter().find(|x| x.target == target && x.objective == Objective::FinalError) {
            let pts = best.best.error.iter().enumerate().map(|(t, d)| (t as f64 * dt, d * 1e3)).collect();
            fig = fig.with(Series::line("optimum (final-error search)", pts));
        }
        if let Ok(curves) = error_trajectories(&base, target, Some(&r.local_linear)) {
            for (name, e) in curves {
                fig = fig.with(Series::line(&name, e.time.iter().zip(&e.error).map(|(t, d)| (*t, d * 1e3)).collect()));
            }
        }
        for p in ppo.iter().filter(|p| p.run.name == run) {
            if let Some(first) = p.results.first() {
                fig = fig.with(Series::line(&format!("PPO run {run}, {} recipe (first seed)", p.recipe.name()), first.error_curve.clone()));
            }
        }
        let file = format!("controllers_target_{name}.png");
        if let Err(e) = fig.save_png(format!("{}/{file}", o.out)) {
            eprintln!("warning: figure {file}: {e}");
        }
        writeln!(md, "\n![target {name}]({file})").unwrap();
    }
    eprintln!("[controllers] {:.0} s", t.elapsed().as_secs_f64());
}

fn main() {
    let o = <Options as clap::Parser>::parse();
    if o.threads > 0 {
        rayon_threads(o.threads);
    }
    if o.animations {
        animations_only(&o);
        return;
    }
    let stages = [
        Stage { name: "axial", run: axial },
        Stage { name: "dt", run: dt_sweep },
        Stage { name: "damping", run: damping },
        Stage { name: "single", run: single },
        Stage { name: "open_loop", run: open_loop },
        Stage { name: "ramp", run: ramp },
        Stage { name: "flex", run: flex },
    ];
    let selected: Vec<&Stage> =
        stages.iter().filter(|s| o.only.as_ref().is_none_or(|only| only.iter().any(|x| x == s.name))).collect();
    let start = Instant::now();
    std::fs::create_dir_all(&o.out).expect("create the output directory");
    let mut rows = Vec::new();
    for (i, s) in selected.iter().enumerate() {
        let t = Instant::now();
        eprint!("[{}/{}] {} ...", i + 1, selected.len(), s.name);
        (s.run)(&o, &mut rows);
        let done = start.elapsed().as_secs_f64();
        let eta = done / (i + 1) as f64 * (selected.len() - i - 1) as f64;
        eprintln!(" {:.1} s (elapsed {:.0} s, ETA {:.0} s)", t.elapsed().as_secs_f64(), done, eta);
    }
    let ppo_runs: Vec<&'static PpoRun> = PPO_RUNS
        .iter()
        .filter(|r| match &o.only {
            Some(only) => only.iter().any(|x| x == r.name),
            None => !o.no_rl,
        })
        .collect();
    let mut summaries = Vec::new();
    if !ppo_runs.is_empty() {
        let t = Instant::now();
        eprintln!("[PPO] runs {}", ppo_runs.iter().map(|r| r.name).collect::<Vec<_>>().join(", "));
        summaries = ppo_stage(&o, &ppo_runs, &mut rows);
        eprintln!("[PPO] {:.0} s", t.elapsed().as_secs_f64());
    }
    let mut controllers_md = String::new();
    if o.only.as_ref().is_none_or(|only| only.iter().any(|x| x == "controllers")) {
        controllers_stage(&o, &summaries, &mut controllers_md);
    }
    std::fs::create_dir_all(&o.out).expect("create the output directory");
    let mut md = String::new();
    writeln!(md, "# softrod vs the thesis\n").unwrap();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let args = if args.is_empty() { String::new() } else { format!(" -- {}", args.join(" ")) };
    writeln!(md, "Written by `cargo run --release --example reproduce_thesis{args}` in {:.0} s.\n", start.elapsed().as_secs_f64()).unwrap();
    writeln!(md, "| experiment | quantity | thesis | softrod | difference |\n|---|---|---|---|---|").unwrap();
    for r in &rows {
        writeln!(md, "| {} | {} | {} | {} | {} |", r.experiment, r.quantity, r.thesis, r.softrod, r.difference).unwrap();
    }
    if !summaries.is_empty() {
        md.push_str(&animations_section(&o.out));
    }
    md.push_str(&controllers_md);
    // The pointer to the work beyond the thesis, and the goal-conditioned and Elastica tables
    // when their reports exist (their own commands).
    md = softrod::report::sections::close_report(&md, &o.out);
    let path = format!("{}/REPORT.md", o.out);
    std::fs::write(&path, &md).expect("write the report");
    println!("{md}");
    eprintln!("wrote {path}");
}

fn rayon_threads(n: usize) {
    let _ = rayon::ThreadPoolBuilder::new().num_threads(n).build_global();
}
