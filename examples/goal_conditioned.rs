//! One policy for every target: a goal-conditioned checkpoint against the baselines on the 100
//! held-out targets (`data/heldout_targets.csv`) and the 20 held-out moving-target paths
//! (`data/heldout_paths.csv`), with the table (report/goal_conditioned.md) and figures.
//!
//!     cargo run --release --example goal_conditioned -- --checkpoint RUN/final.ckpt [--label TEXT]
//!     cargo run --release --example goal_conditioned -- --write-paths      (regenerates the paths file)
//!     cargo run --release --example goal_conditioned -- --write-table      (regenerates data/lattice_tips.csv)
//!     cargo run --release --example goal_conditioned -- --write-families   (regenerates data/targets/*.csv)
//!     ... --write-table --config FILE [--set K=V] --table-out TABLE        (the table of another model:
//!                                       env.observation.goal_table: TABLE encodes with it)
//!     ... --write-families --config FILE [--set K=V] --families-out DIR    (its target families)
//!     cargo run --release --example goal_conditioned -- --checkpoint CKPT --families [--floors N] [--ablation CKPT]
//!
//! `--families`: every controller on every target family's held-out file too
//! ([`softrod::control::families`]: ramps, walks, settled, thesis), into report/goal_families.md;
//! with `--floors N`, the optimum search (the simulator as the model, the MDP's actions) on the
//! first N targets of each family, from the nearer-ending of the encoder's and the nudge expert's
//! plans: what the action space allows there, per target in report/goal_floors.csv, and each
//! controller's distance to it (without `--floors`, the floors of that file are used).
//! `--ablation CKPT`: a row for a policy trained without the goal encoding. `--nudge-net FILE`:
//! a row for the encoder with a network's late nudges (`examples/nudge_net` fits it).
//!
//! The baselines (src/control): the goal encoder played directly (the lattice table's inverse
//! model that the policy observes, with no network), the probe + Broyden Jacobian, the
//! settled-secant Jacobian and the local-linear inverse model with settled-miss refinement (1200
//! training samples, disjoint from the held-out classes), all re-aiming at the current target
//! every control step when it moves.
//! Every controller sees the same targets and paths and the thesis model (no gravity).

use softrod::control::encoder_controller::EncoderController;
use softrod::control::learned_nudge::LearnedNudgeController;
use softrod::control::nudge_controller::NudgeController;
use softrod::lattice::nudge;
use softrod::control::families;
use softrod::control::goal::{self, MakeController};
use softrod::episode::{Controller, Episode};
use softrod::lattice::{heldout, table};
use softrod::control::inverse_model::{check_disjoint, make_samples, training_ramps, LocalLinear, RefineController};
use softrod::control::jacobian_broyden::{BroydenJacobianController, BroydenJacobianParams};
use softrod::control::jacobian_secant::{SecantJacobianController, SecantJacobianParams};
use softrod::report::{Figure, Series};
use softrod::Config;
use std::fmt::Write as _;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).cloned();
    let thesis = Config::thesis();
    if args.iter().any(|a| a == "--write-paths") {
        let paths = goal::heldout_paths(&thesis).expect("held-out paths");
        softrod::io::write_bytes_via_temp(goal::default_paths_file(), goal::paths_to_csv(&paths).as_bytes()).expect("writing data/heldout_paths.csv");
        for (p, path) in paths.iter().enumerate() {
            println!("path {p}: {} waypoints, {:.1} s at {} m/s", path.waypoints().len(), path.duration(), thesis.env.target.path_speed);
        }
        return;
    }
    // `--config FILE [--set K=V ...]`: the model the table or the families are made for
    // (default the thesis model), e.g. with gravity or another horizon.
    let sets: Vec<String> = args.iter().enumerate().filter(|(i, _)| *i > 0 && args[i - 1] == "--set").map(|(_, v)| v.clone()).collect();
    let model = match arg("--config") {
        Some(path) => Config::load(&path, &sets).unwrap_or_else(|e| panic!("{e}")),
        None => thesis.clone(),
    };
    if args.iter().any(|a| a == "--write-table") {
        let held = heldout::load_default().expect("held-out targets");
        let held_k: Vec<_> = held.iter().map(|t| t.k).collect();
        let out = arg("--table-out").map(std::path::PathBuf::from).unwrap_or_else(table::default_path);
        // `--max-ramp R --stride S`: the classes with ramps <= R whose (dx, dy, c) are multiples
        // of S (a coarse table of the whole force range); with `--dense D` every class with
        // ramps <= D first (the whole-range table: `--dense 20 --max-ramp 60 --stride 3`).
        // `--reuse FILE` (repeatable): rows of an earlier table of this model are taken, not
        // simulated again (every 500th is checked).
        let max_ramp: u32 = arg("--max-ramp").map(|v| v.parse().expect("--max-ramp R")).unwrap_or(heldout::HELDOUT_MAX_RAMP);
        let stride: i64 = arg("--stride").map(|v| v.parse().expect("--stride S")).unwrap_or(1);
        let ks = match arg("--dense") {
            Some(d) => table::wide_classes(d.parse().expect("--dense D"), max_ramp, stride, &held_k),
            None => table::strided_classes(max_ramp, stride, &held_k),
        };
        let reused: Vec<table::LatticeTip> = args
            .iter()
            .enumerate()
            .filter(|(i, _)| *i > 0 && args[i - 1] == "--reuse")
            .flat_map(|(_, f)| table::parse_csv(&softrod::io::read_text_or_gz(std::path::Path::new(f)).unwrap_or_else(|e| panic!("{f}: {e}"))).unwrap_or_else(|e| panic!("{f}: {e}")))
            .collect();
        let t0 = Instant::now();
        let rows = table::rows_reusing(&model, ks, &reused, 500).expect("lattice table");
        // A `.gz` name is written compressed (gzip, no time stamp: the same bytes every run).
        let csv = table::to_csv(&rows).into_bytes();
        let bytes = if out.extension().is_some_and(|e| e == "gz") { softrod::io::gzip(&csv) } else { csv };
        softrod::io::write_bytes_via_temp(&out, &bytes).unwrap_or_else(|e| panic!("writing {}: {e}", out.display()));
        println!("{}: {} classes in {:.1} s", out.display(), rows.len(), t0.elapsed().as_secs_f64());
        return;
    }
    if args.iter().any(|a| a == "--write-families") {
        let dir = arg("--families-out").unwrap_or_else(|| "data/targets".into());
        std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{dir}: {e}"));
        for family in families::Family::ALL {
            let t0 = Instant::now();
            let targets = families::targets(&model, family, family.heldout_seed(), families::FAMILY_COUNT).expect("family targets");
            let file = std::path::Path::new(&dir).join(family.heldout_path().file_name().expect("a family file name"));
            softrod::io::write_bytes_via_temp(&file, families::to_csv(&targets).as_bytes()).unwrap_or_else(|e| panic!("writing {}: {e}", file.display()));
            println!("{}: {} targets in {:.1} s", file.display(), targets.len(), t0.elapsed().as_secs_f64());
        }
        return;
    }
    let checkpoint = arg("--checkpoint").expect("--checkpoint RUN/final.ckpt");
    let label = arg("--label").unwrap_or_else(|| format!("PPO goal-conditioned ({checkpoint})"));
    let out_md = arg("--md").unwrap_or_else(|| "report/goal_conditioned.md".into());
    let (ppo, cfg) = softrod::rl::load_policy(&checkpoint, &[]).expect("checkpoint");
    let held = heldout::load_default().expect("held-out targets");
    let targets: Vec<[f64; 3]> = held.iter().map(|t| t.tip).collect();
    let paths = goal::load_paths(&goal::default_paths_file(), thesis.env.target.path_speed).expect("held-out paths");

    // Baseline environments: the thesis model with the policy's episode length.
    let mut base = thesis.clone();
    base.env.max_episode_steps = cfg.env.max_episode_steps;
    let t_data = Instant::now();
    let held_k: Vec<_> = held.iter().map(|t| t.k).collect();
    let ks = training_ramps(1200, 2024, &held_k);
    check_disjoint(&ks, &held).expect("disjoint");
    let samples = make_samples(&base, &ks).expect("inverse-model samples");
    let model = LocalLinear::fit(&samples, 12).expect("local-linear model");
    eprintln!("inverse-model data: {} samples in {:.1} s", samples.len(), t_data.elapsed().as_secs_f64());

    let jac = || Box::new(BroydenJacobianController::new(BroydenJacobianParams::default())) as Box<dyn Controller>;
    let newton = || Box::new(SecantJacobianController::new(SecantJacobianParams::default())) as Box<dyn Controller>;
    let inverse = || Box::new(RefineController::new(&model, true)) as Box<dyn Controller + '_>;
    let encoder = softrod::lattice::GoalEncoder::shared().expect("goal encoder");
    let encoded = || Box::new(EncoderController::new(encoder)) as Box<dyn Controller + '_>;
    let lead = cfg.env.observation.goal_lead;
    let encoded_lead = move || Box::new(EncoderController::new(encoder).with_lead(lead)) as Box<dyn Controller + '_>;
    let greedy = || Box::new(softrod::rl::Greedy(&ppo)) as Box<dyn Controller + '_>;
    // The ablation: a policy trained without the goal encoding (`--ablation CKPT`).
    let ablation = arg("--ablation").map(|c| softrod::rl::load_policy(&c, &[]).expect("ablation checkpoint"));
    let ablated = || Box::new(softrod::rl::Greedy(&ablation.as_ref().expect("--ablation").0)) as Box<dyn Controller + '_>;
    let mut rows: Vec<(String, &MakeController, &Config)> = vec![
        (label.clone(), &greedy, &cfg),
        (format!("goal encoder alone (lattice table, {} classes; no network)", encoder.len()), &encoded, &base),
    ];
    if lead > 0 {
        rows.push((format!("goal encoder alone, aimed {lead} control steps ahead of a moving target (the policy's env.observation.goal_lead)"), &encoded_lead, &base));
    }
    // The nudge expert (train.imitation.expert: nudge): the encoder's plan with late one-step
    // nudges planned on a twin simulation.
    let nudged = || Box::new(NudgeController::new(encoder, &base).expect("the model").with_lead(lead)) as Box<dyn Controller + '_>;
    rows.push((
        format!("nudge expert alone: the encoder's plan, up to {} one-step nudges in the last {} control steps planned with the simulator as the model (the DAgger expert; no network)", nudge::MAX_NUDGES, nudge::WINDOW),
        &nudged,
        &base,
    ));
    // The encoder with a network's late nudges (`--nudge-net FILE`, examples/nudge_net): the
    // lookahead learned from the nudge expert's plans, no simulator in the loop.
    let net = arg("--nudge-net").map(|f| softrod::control::nudge_net::NudgeNet::load(std::path::Path::new(&f)).expect("--nudge-net FILE"));
    let learned = || Box::new(LearnedNudgeController::new(encoder, net.as_ref().expect("--nudge-net"), &base).expect("the network's model").with_lead(lead)) as Box<dyn Controller + '_>;
    if net.is_some() {
        rows.push((
            format!("goal encoder + learned late nudges: up to {} one-step nudges in the last {} control steps where a network fit on the nudge expert's plans predicts a nearer end (no simulator)", nudge::MAX_NUDGES, nudge::WINDOW),
            &learned,
            &base,
        ));
    }
    // The encoder of the 0.2 N part alone (data/lattice_tips.csv): the encoder before the
    // whole-range table.
    let dense = softrod::lattice::GoalEncoder::for_table(Some(table::default_path().to_str().expect("a UTF-8 path"))).expect("the 0.2 N table");
    let encoded_dense = move || Box::new(EncoderController::new(dense).with_lead(lead)) as Box<dyn Controller + '_>;
    rows.push((format!("goal encoder alone, the 0.2 N part of the table only ({} classes, ramps <= 20; aimed as the policy aims)", dense.len()), &encoded_dense, &base));
    if let Some((_, c)) = &ablation {
        rows.push(("the same kind of policy without the goal encoding (--ablation)".into(), &ablated, c));
    }
    rows.push(("Jacobian (probe + Broyden)".into(), &jac, &base));
    rows.push(("Jacobian (settled secants + Levenberg)".into(), &newton, &base));
    rows.push(("inverse model (local-linear, 1200 samples) + settled-miss refinement".into(), &inverse, &base));
    let mut md = String::new();
    writeln!(md, "# Goal-conditioned reaching and tracking\n").unwrap();
    writeln!(md, "Generated by `cargo run --release --example goal_conditioned -- --checkpoint {checkpoint}`.").unwrap();
    writeln!(md, "Reaching: the 100 held-out targets, final tip error after {} control steps. Tracking: the 20 held-out paths at {} m/s, error at every control step. Every number is from the final policy (no selection).\n", cfg.env.max_episode_steps, thesis.env.target.path_speed).unwrap();
    writeln!(md, "| controller | reaching: median (mm) | p90 (mm) | max (mm) | within 0.5 mm | tracking: RMS median (mm) | RMS worst path (mm) | max error (mm) | wall (s) |").unwrap();
    writeln!(md, "|---|---|---|---|---|---|---|---|---|").unwrap();
    let mut policy_reach: Vec<Episode> = Vec::new();
    let mut tracking: Vec<(String, Episode)> = Vec::new();
    for (name, ctl, c) in &rows {
        let t0 = Instant::now();
        let reach = goal::reach(c, ctl, &targets).expect("reaching");
        let track = goal::track(c, ctl, &paths).expect("tracking");
        let fe: Vec<f64> = reach.iter().map(|t| 1e3 * t.final_error()).collect();
        let (m, p90, max) = goal::summary(&fe);
        let within = fe.iter().filter(|&&e| e <= 0.5).count();
        let rms: Vec<f64> = track.iter().map(|t| 1e3 * t.rms_error()).collect();
        let (rm, _, rmax) = goal::summary(&rms);
        let (_, _, emax) = goal::summary(&track.iter().map(|t| 1e3 * t.max_error()).collect::<Vec<_>>());
        writeln!(md, "| {name} | {m:.3} | {p90:.3} | {max:.3} | {within}/100 | {rm:.3} | {rmax:.3} | {emax:.3} | {:.1} |", t0.elapsed().as_secs_f64()).unwrap();
        eprintln!("{name}: reach median {m:.3} p90 {p90:.3} max {max:.3} mm; track RMS median {rm:.3} worst {rmax:.3} mm");
        if policy_reach.is_empty() {
            policy_reach = reach;
        }
        tracking.push((name.clone(), track[0].clone()));
    }
    if args.iter().any(|a| a == "--families") {
        let floors: usize = arg("--floors").and_then(|v| v.parse().ok()).unwrap_or(0);
        // The optimum search starts from the better of the encoder's and the nudge expert's plans.
        let seeds: Vec<usize> = (0..rows.len()).filter(|&i| i == 1 || rows[i].0.starts_with("nudge expert")).collect();
        family_table(&rows, floors, &base, &seeds);
    }
    // Figures: the held-out targets coloured by the policy's final error, two projections.
    let bins: [(&str, f64, f64, (u8, u8, u8)); 3] =
        [("<= 0.5 mm", 0.0, 0.5, (40, 150, 60)), ("0.5 - 2 mm", 0.5, 2.0, (230, 150, 30)), ("> 2 mm", 2.0, f64::INFINITY, (200, 40, 40))];
    for (file, (a, b), (la, lb)) in [("report/goal_workspace_xy.png", (0, 1), ("x (mm)", "y (mm)")), ("report/goal_workspace_xz.png", (0, 2), ("x (mm)", "z (mm)"))] {
        let mut fig = Figure::new("Held-out targets by the policy's final tip error", la, lb).with_size(640, 560);
        for (name, lo, hi, color) in bins {
            let pts: Vec<(f64, f64)> = targets
                .iter()
                .zip(&policy_reach)
                .filter(|(_, r)| (lo..hi).contains(&(1e3 * r.final_error())) || (lo == 0.0 && r.final_error() == 0.0))
                .map(|(t, _)| (1e3 * t[a], 1e3 * t[b]))
                .collect();
            fig = fig.with(Series::points(format!("{name} ({})", pts.len()), pts).with_color(color));
        }
        fig.save_png(file).unwrap_or_else(|e| panic!("{file}: {e}"));
    }
    // Tracking plot: held-out path 0, target and tip x, y, z against time (policy), and the
    // error of every controller.
    let (_, p) = &tracking[0];
    let mut fig = Figure::new("Held-out path 0: target and the policy's tip", "time (s)", "position (mm)").with_size(760, 480);
    for (k, axis, color) in [(0, "x", (200, 40, 40)), (1, "y", (40, 150, 60)), (2, "z", (40, 90, 200))] {
        fig = fig.with(Series::dashed(format!("target {axis}"), p.time.iter().zip(&p.target).map(|(t, x)| (*t, 1e3 * x[k])).collect()).with_color(color));
        fig = fig.with(Series::line(format!("tip {axis}"), p.time.iter().zip(&p.tip).map(|(t, x)| (*t, 1e3 * x[k])).collect()).with_color(color));
    }
    fig.save_png("report/goal_tracking_path0.png").expect("tracking figure");
    let mut fig = Figure::new("Held-out path 0: tracking error", "time (s)", "|target - tip| (mm)").with_size(760, 480);
    for (name, t) in &tracking {
        fig = fig.with(Series::line(name.clone(), (0..t.tip.len()).map(|i| (t.time[i], 1e3 * t.error[i])).collect()));
    }
    fig.save_png("report/goal_tracking_error_path0.png").expect("tracking error figure");
    writeln!(md, "\n![held-out targets, x-y](goal_workspace_xy.png) ![held-out targets, x-z](goal_workspace_xz.png)\n").unwrap();
    writeln!(md, "![path 0](goal_tracking_path0.png) ![path 0 error](goal_tracking_error_path0.png)").unwrap();
    writeln!(md, "\nHow the policy was trained, the expert's floor (0.14 mm median on pool targets) and what this table says: [docs/training.md](../docs/training.md#goal-conditioned-reaching-and-tracking).").unwrap();
    softrod::io::write_bytes_via_temp(&out_md, md.as_bytes()).expect("writing the table");
    // The same table and figures in REPORT.md, next to it (replaced in place).
    let report = std::path::Path::new(&out_md).with_file_name("REPORT.md");
    if let Ok(old) = std::fs::read_to_string(&report) {
        let new = softrod::report::sections::splice(&old, softrod::report::sections::GOAL_HEADING, &softrod::report::sections::goal_section(&md));
        softrod::io::write_bytes_via_temp(&report, new.as_bytes()).expect("updating REPORT.md");
        eprintln!("updated the goal-conditioned section of {}", report.display());
    }
    println!("{md}");
}

/// Per-target floors of `report/goal_floors.csv`, per family in the order of `sets`, when the
/// file holds the same first targets of every family (else none: the floor row is left out).
fn read_floors(file: &str, sets: &[(families::Family, Vec<[f64; 3]>)]) -> Option<Vec<Vec<f64>>> {
    let text = std::fs::read_to_string(file).ok()?;
    let mut out: Vec<Vec<f64>> = vec![Vec::new(); sets.len()];
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let name = *f.first()?;
        let fi = sets.iter().position(|(fam, _)| fam.name() == name)?;
        let i: usize = f.get(1)?.parse().ok()?;
        let x: Vec<f64> = f.get(2..5)?.iter().map(|v| v.parse().ok()).collect::<Option<_>>()?;
        // The file must describe these targets (a regenerated family file makes it stale).
        if i != out[fi].len() || sets[fi].1.get(i).map(|t| t.to_vec()) != Some(x) {
            eprintln!("{file}: stale for {} target {i}; rerun with --floors N", sets[fi].0.name());
            return None;
        }
        out[fi].push(f.get(7)?.parse().ok()?);
    }
    out.iter().all(|v| !v.is_empty()).then_some(out)
}

/// Every controller on every family's held-out file, and the optimum search's floor on the first
/// `floors` targets of each (seeded, per target, with the nearest-ending plan of the rows
/// `seeds`) and each controller's distance to it: report/goal_families.md.
fn family_table<'a>(rows: &[(String, &'a MakeController<'a>, &Config)], floors: usize, base: &Config, seeds: &[usize]) {
    let sets: Vec<(families::Family, Vec<[f64; 3]>)> = families::Family::ALL
        .into_iter()
        .map(|f| (f, goal::load_targets(&f.heldout_path()).expect("family file (--write-families)")))
        .collect();
    let mut md = String::new();
    writeln!(md, "# Goal-conditioned reaching on the target families\n").unwrap();
    let command: Vec<String> = std::env::args().skip(1).map(|a| if a.contains(' ') { format!("\"{a}\"") } else { a }).collect();
    writeln!(md, "Generated by `cargo run --release --example goal_conditioned -- {}`{}.", command.join(" "), if floors == 0 { " (the optimum search's row kept from the last run with `--floors`: it does not depend on the policy)" } else { "" }).unwrap();
    writeln!(md, "Final tip error after {} control steps from rest, final policies, no selection. Families (`data/targets/`, [`softrod::control::families`]):\n", base.env.max_episode_steps).unwrap();
    for (f, t) in &sets {
        writeln!(md, "- **{}** ({} targets): {}", f.name(), t.len(), f.describe()).unwrap();
    }
    let head: Vec<String> = sets.iter().map(|(f, _)| format!("{}: median / p90 / max (mm), within 1 mm", f.name())).collect();
    writeln!(md, "\n| controller | {} |", head.join(" | ")).unwrap();
    writeln!(md, "|---|{}", "---|".repeat(sets.len())).unwrap();
    let cell = |fe: &[f64]| {
        let (m, p90, max) = goal::summary(fe);
        format!("{m:.3} / {p90:.3} / {max:.3}, {}/{}", fe.iter().filter(|&&e| e <= 1.0).count(), fe.len())
    };
    // Per row and family: every episode (the floor search is seeded from some of them).
    let mut episodes: Vec<Vec<Vec<Episode>>> = Vec::new();
    for (name, ctl, c) in rows {
        let per: Vec<Vec<Episode>> = sets.iter().map(|(_, t)| goal::reach(c, ctl, t).expect("reaching")).collect();
        let cells: Vec<String> = per.iter().map(|e| cell(&e.iter().map(|e| 1e3 * e.final_error()).collect::<Vec<_>>())).collect();
        eprintln!("families, {name}: {}", cells.join(" | "));
        writeln!(md, "| {name} | {} |", cells.join(" | ")).unwrap();
        episodes.push(per);
    }
    // The floor: the optimum search on the first `floors` targets of each family (its per-target
    // results go to report/goal_floors.csv), or, without `--floors`, that file's last results.
    let floors_file = "report/goal_floors.csv";
    let floor_mm: Option<Vec<Vec<f64>>> = if floors > 0 {
        // The search from the structured ramps and the overshoot plans, and from the nearest-
        // ending plan of the seed rows (the encoder, the nudge expert) where that is better: a
        // floor no higher than any of them on these targets.
        use softrod::control::optimum::{search_env, Budget, Objective};
        let budget = Budget { coarse_step: 5, max_ramp: 60, greedy_passes: 2, greedy_steps: 60 * 120, cem: None };
        let mut csv = String::from("family,index,x,y,z,seed_row,seed_mm,floor_mm\n");
        let mut all = Vec::new();
        for (fi, (f, t)) in sets.iter().enumerate() {
            let t0 = Instant::now();
            let mut fe = Vec::new();
            for (i, &x) in t.iter().take(floors).enumerate() {
                let best = seeds.iter().copied().min_by(|&a, &b| episodes[a][fi][i].final_error().total_cmp(&episodes[b][fi][i].final_error())).expect("a seed row");
                let seed = &episodes[best][fi][i];
                let plan: Vec<[u8; 4]> = seed.actions.chunks(4).map(|a| [a[0], a[1], a[2], a[3]]).collect();
                let cfg = softrod::control::config_for(base, x, base.env.reward.scenario).expect("target config");
                let env = softrod::env::Env::new(&cfg).expect("env");
                let floor = 1e3 * search_env(&env, x, &[Objective::FinalError], &budget, Some(&plan)).expect("search").remove(0).best.final_error();
                writeln!(csv, "{},{i},{:e},{:e},{:e},{best},{:.6},{floor:.6}", f.name(), x[0], x[1], x[2], 1e3 * seed.final_error()).unwrap();
                fe.push(floor);
            }
            eprintln!("floor, {}: {} targets in {:.0} s", f.name(), fe.len(), t0.elapsed().as_secs_f64());
            all.push(fe);
            // Written after every family: the search takes a while.
            softrod::io::write_bytes_via_temp(floors_file, csv.as_bytes()).expect("writing report/goal_floors.csv");
        }
        Some(all)
    } else {
        read_floors(floors_file, &sets)
    };
    if let Some(floor_mm) = &floor_mm {
        let n = floor_mm[0].len();
        let cells: Vec<String> = floor_mm.iter().map(|fe| cell(fe)).collect();
        writeln!(md, "| optimum search, first {n} targets of each (structured and overshoot ramps, or the nearest-ending of the encoder's and the nudge expert's plans where better, then 2 passes of greedy entry search; a local search, so an upper bound on the floor; per target in goal_floors.csv) | {} |", cells.join(" | ")).unwrap();
        writeln!(md, "\nDistance to that floor on the same {n} targets of each family (the controller's final error minus the search's, target by target; median / p90, mm):\n").unwrap();
        let names: Vec<String> = sets.iter().map(|(f, _)| f.name().to_string()).collect();
        writeln!(md, "| controller | {} |", names.join(" | ")).unwrap();
        writeln!(md, "|---|{}", "---|".repeat(sets.len())).unwrap();
        for (r, (name, _, _)) in rows.iter().enumerate() {
            let cells: Vec<String> = floor_mm
                .iter()
                .enumerate()
                .map(|(fi, fl)| {
                    let d: Vec<f64> = fl.iter().enumerate().map(|(i, f)| 1e3 * episodes[r][fi][i].final_error() - f).collect();
                    let (m, p90, _) = goal::summary(&d);
                    format!("{m:.3} / {p90:.3}")
                })
                .collect();
            writeln!(md, "| {name} | {} |", cells.join(" | ")).unwrap();
        }
    }
    softrod::io::write_bytes_via_temp("report/goal_families.md", md.as_bytes()).expect("writing report/goal_families.md");
    println!("{md}");
}
