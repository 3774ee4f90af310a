//! The baseline comparison behind `examples/controllers.rs` and the controller section of
//! `reproduce_thesis`: the optimum search on both thesis targets, the Jacobian controllers and
//! the inverse models on targets A, B and the 100 held-out targets, as one markdown table.

use crate::lattice::LatticeTip;
use super::inverse_model::{check_disjoint, make_samples, training_ramps, InverseModel, InverseModelController, LocalLinear, ModelKind, RefineController};
use super::jacobian_broyden::{BroydenJacobianController, BroydenJacobianParams, PROBE_STEPS};
use crate::lattice::vector::{from_coords, moment_sum, ramp_plan};
use super::jacobian_secant::{SecantJacobianController, SecantJacobianParams};
use super::optimum::{thesis_optimum, Budget, Cem, Objective, SearchResult};
use super::plan::evaluate_plan;
use super::{config_for, stats, ControlError};
use crate::episode::{self, Controller, Episode};
use crate::config::Config;
use crate::env::{Env, Reward, RewardScenario};
use crate::rl::thesis_runs::{TARGET_A, TARGET_B};
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// What [`baseline_report`] measured.
pub struct BaselineReport {
    /// The markdown table (header included).
    pub table: String,
    /// The optimum search's results (both targets, every objective).
    pub optimum: Vec<SearchResult>,
    /// The local-linear inverse model fitted on all samples (for [`super::error_trajectories`]).
    pub local_linear: LocalLinear,
    pub wall: Duration,
}

/// Options of [`baseline_report`].
#[derive(Clone, Copy, Debug, Default)]
pub struct ReportOptions {
    /// Smaller budgets and training set (a smoke run).
    pub quick: bool,
    /// Leave out the optimum search.
    pub skip_optimum: bool,
    /// Also print the previous Jacobian controller's lead sweep.
    pub sweep: bool,
}

pub(crate) struct Row {
    controller: String,
    set: String,
    outcomes: Vec<Episode>,
    budget: String,
    wall: Duration,
}

fn mm(v: Option<f64>) -> String {
    v.map_or("-".into(), |x| format!("{:.3}", x * 1e3))
}

fn row_line(r: &Row) -> String {
    let errs: Vec<f64> = r.outcomes.iter().map(Episode::final_error).collect();
    let ret = |s| stats::mean(&r.outcomes.iter().map(|o| o.return_under(&Reward::thesis(s))).collect::<Vec<_>>());
    let times: Vec<f64> = r.outcomes.iter().map(|o| o.time_to_near().map_or(f64::INFINITY, |t| t as f64)).collect();
    let reached = times.iter().filter(|t| t.is_finite()).count();
    let t_med = stats::median(&times).map_or("-".into(), |t| if t.is_finite() { format!("{t:.0}") } else { ">60".into() });
    let f = |v: Option<f64>| v.map_or("-".into(), |x| format!("{x:.3}"));
    format!(
        "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} ({}/{}) | {} | {:.1} |",
        r.controller,
        r.set,
        r.outcomes.len(),
        mm(stats::median(&errs)),
        mm(stats::quantile(&errs, 0.9)),
        mm(stats::max(&errs)),
        f(ret(RewardScenario::Distance)),
        f(ret(RewardScenario::Progress)),
        f(ret(RewardScenario::SettleBonus)),
        t_med,
        reached,
        r.outcomes.len(),
        r.budget,
        r.wall.as_secs_f64()
    )
}

/// Plays a policy made by `make` on each target (in parallel, collected by index).
fn run_on<P: Controller>(base: &Config, targets: &[[f64; 3]], make: impl Fn() -> P + Sync) -> Result<Vec<Episode>, ControlError> {
    targets
        .par_iter()
        .map(|&t| {
            let mut env = Env::new(&config_for(base, t, 3)?)?;
            let mut p = make();
            Ok(episode::run(&mut env, 0, &mut p)?)
        })
        .collect()
}

/// One row per target set (A, B, the held-out targets) for the policy `make` builds.
fn rows_on_every_set<P: Controller>(
    base: &Config,
    held_tips: &[[f64; 3]],
    controller: &str,
    budget: &str,
    make: impl Fn() -> P + Sync,
) -> Result<Vec<Row>, ControlError> {
    let mut rows = Vec::new();
    for (name, set) in [("A", vec![TARGET_A]), ("B", vec![TARGET_B]), ("held-out", held_tips.to_vec())] {
        let t = Instant::now();
        let outcomes = run_on(base, &set, &make)?;
        rows.push(Row { controller: controller.into(), set: name.into(), budget: budget.into(), outcomes, wall: t.elapsed() });
    }
    Ok(rows)
}

/// Runs every baseline on `base` (the thesis model), reporting progress through `log`.
pub fn baseline_report(base: &Config, held: &[LatticeTip], o: ReportOptions, log: &mut dyn FnMut(String)) -> Result<BaselineReport, ControlError> {
    let quick = o.quick;
    let base = base.clone();
    let t_all = Instant::now();

    let held_tips: Vec<[f64; 3]> = held.iter().map(|t| t.tip).collect();
    let mut rows: Vec<Row> = Vec::new();

    // 1. Optimum search.
    let t0 = Instant::now();
    let budget = if quick {
        Budget { coarse_step: 15, max_ramp: 60, greedy_passes: 1, greedy_steps: 100 * 60, cem: None }
    } else {
        Budget {
            coarse_step: 10,
            max_ramp: 60,
            greedy_passes: 2,
            greedy_steps: 300 * 60,
            cem: Some(Cem { iterations: 2, population: 16, elites: 4, keep_probability: 0.97, smoothing: 0.7, seed: 1 }),
        }
    };
    let skip_optimum = o.skip_optimum;
    let results = if skip_optimum { Vec::new() } else { thesis_optimum(&base, &budget)? };
    log(format!("optimum search: {:.1} s", t0.elapsed().as_secs_f64()));
    for r in &results {
        let set = if r.target == TARGET_A { "A" } else { "B" };
        let stages: Vec<String> = r.stages.iter().map(|s| format!("{} {:.4e} ({} steps)", s.name, s.cost, s.control_steps)).collect();
        log(format!(
            "  target {set} {}: structured (kx, ky) = {:?} d_T {:.4} mm; best d_T {:.4} mm, return s{} {:.4}; {}",
            r.objective.label(),
            r.structured,
            r.structured_outcome.final_error() * 1e3,
            r.best.final_error() * 1e3,
            match r.objective {
                Objective::Return { scenario, .. } => scenario,
                Objective::FinalError | Objective::EnvReturn => 3,
            },
            match r.objective {
                Objective::Return { reward, .. } => r.best.return_under(&reward),
                Objective::FinalError => r.best.return_under(&Reward::thesis(RewardScenario::SettleBonus)),
                Objective::EnvReturn => r.best.episode_return(),
            },
            stages.join(", ")
        ));
        rows.push(Row {
            controller: format!("optimum, structured ramps ({})", r.objective.label()),
            set: set.into(),
            outcomes: vec![r.structured_outcome.clone()],
            budget: "(in the row below)".into(),
            wall: Duration::ZERO,
        });
        rows.push(Row {
            controller: format!("optimum, + greedy{} ({})", if budget.cem.is_some() { " + CEM" } else { "" }, r.objective.label()),
            set: set.into(),
            outcomes: vec![r.best.clone()],
            budget: format!("{:.0} episodes", r.episodes()),
            wall: r.wall,
        });
    }

    // 2. Jacobian controller.
    if o.sweep {
        for lead in [None, Some(0.0), Some(3.0), Some(6.0)] {
            for broyden in [false, true] {
                let p = BroydenJacobianParams { lead, broyden, ..Default::default() };
                let o = run_on(&base, &held_tips[..40], || BroydenJacobianController::new(p))?;
                let e: Vec<f64> = o.iter().map(Episode::final_error).collect();
                let b = run_on(&base, &[TARGET_A, TARGET_B], || BroydenJacobianController::new(p))?;
                log(format!(
                    "  jacobian lead {lead:?} broyden {broyden}: held-out[..40] median {} p90 {} mm; A {} B {} mm",
                    mm(stats::median(&e)),
                    mm(stats::quantile(&e, 0.9)),
                    mm(Some(b[0].final_error())),
                    mm(Some(b[1].final_error()))
                ));
            }
        }
    }
    let jp = BroydenJacobianParams::default();
    rows.extend(rows_on_every_set(&base, &held_tips, "Jacobian (probe + Broyden), previous", &format!("{PROBE_STEPS} probe steps/episode"), || BroydenJacobianController::new(jp))?);
    let np = SecantJacobianParams::default();
    rows.extend(rows_on_every_set(&base, &held_tips, "Jacobian, settled secants (dx, dy, c) + Levenberg", "4 probe steps + holds", || SecantJacobianController::new(np))?);
    log(format!("jacobian done at {:.1} s", t_all.elapsed().as_secs_f64()));

    // 3. Inverse model.
    let n_train = if quick { 300 } else { 1200 };
    let t_data = Instant::now();
    let held_k: Vec<_> = held.iter().map(|t| t.k).collect();
    let ks = training_ramps(n_train, 2024, &held_k);
    check_disjoint(&ks, held)?;
    let samples = make_samples(&base, &ks)?;
    let data_wall = t_data.elapsed();
    log(format!("inverse-model data: {} samples in {:.1} s", samples.len(), data_wall.as_secs_f64()));
    let (train, val): (Vec<(usize, &LatticeTip)>, Vec<(usize, &LatticeTip)>) = samples.iter().enumerate().partition(|(i, _)| i % 5 != 4);
    let train: Vec<LatticeTip> = train.into_iter().map(|(_, s)| *s).collect();
    let val: Vec<LatticeTip> = val.into_iter().map(|(_, s)| *s).collect();
    let kinds = [ModelKind::Knn { k: 4 }, ModelKind::RandomForest { trees: 100 }, ModelKind::Ridge { degree: 2 }, ModelKind::Ridge { degree: 3 }];
    let mut best: Option<(f64, ModelKind)> = None;
    for kind in kinds {
        let t = Instant::now();
        let m = InverseModel::fit(kind, &train)?;
        let fit_wall = t.elapsed();
        let pred = m.predict(&val.iter().map(|s| s.tip).collect::<Vec<_>>())?;
        let rmse: Vec<f64> = (0..3)
            .map(|o| {
                (val.iter().zip(&pred).map(|(s, p)| (p[o] - moment_sum(&s.k)[o]).powi(2)).sum::<f64>() / val.len() as f64).sqrt()
            })
            .collect();
        // Played open loop (ramp to the rounded prediction): the tip error that matters.
        let errs: Vec<f64> = val
            .par_iter()
            .map(|s| {
                let k = m.predict_ramps(s.tip)?;
                let cfg = config_for(&base, s.tip, 3)?;
                Ok(evaluate_plan(&cfg, &ramp_plan(&k, 60))?.final_error())
            })
            .collect::<Result<_, ControlError>>()?;
        let med = stats::median(&errs).unwrap_or(f64::INFINITY);
        log(format!(
            "  {}: validation ({} tips) force RMSE (F3-F4, F2-F1, sum) = ({:.4}, {:.4}, {:.4}) N; played tip error median {} p90 {} max {} mm; fit {:.2} s",
            kind.label(),
            val.len(),
            rmse[0],
            rmse[1],
            rmse[2],
            mm(Some(med)),
            mm(stats::quantile(&errs, 0.9)),
            mm(stats::max(&errs)),
            fit_wall.as_secs_f64()
        ));
        if best.is_none_or(|(b, _)| med < b) {
            best = Some((med, kind));
        }
    }
    // The local-linear forward model (inverted by Gauss-Newton), same protocol.
    {
        let ll = LocalLinear::fit(&train, 12)?;
        let errs: Vec<f64> = val
            .par_iter()
            .map(|s| {
                let q = ll.round(ll.invert(s.tip), s.tip);
                let k = from_coords(q[0], q[1], q[2]);
                let cfg = config_for(&base, s.tip, 3)?;
                Ok(evaluate_plan(&cfg, &ramp_plan(&k, 60))?.final_error())
            })
            .collect::<Result<_, ControlError>>()?;
        log(format!(
            "  local-linear forward model (12 neighbours), inverted: played tip error median {} p90 {} max {} mm",
            mm(stats::median(&errs)),
            mm(stats::quantile(&errs, 0.9)),
            mm(stats::max(&errs))
        ));
    }
    let (_, kind) = best.ok_or_else(|| ControlError::Input("no inverse model fitted".into()))?;
    log(format!("  winner on validation: {}", kind.label()));
    let model = InverseModel::fit(kind, &samples)?;
    for correction in [false] {
        rows.extend(rows_on_every_set(&base, &held_tips, &format!("inverse model, {}{}", kind.label(), if correction { " + miss correction" } else { "" }), &format!("{} samples ({:.0} s to simulate)", samples.len(), data_wall.as_secs_f64()), || InverseModelController::new(&model, correction, 12))?);
    }
    let ll = LocalLinear::fit(&samples, 12)?;
    for correction in [false, true] {
        rows.extend(rows_on_every_set(&base, &held_tips, &format!("inverse model, local-linear forward model (12 nb){}", if correction { " + settled-miss refinement" } else { "" }), &format!("{} samples ({:.0} s to simulate)", samples.len(), data_wall.as_secs_f64()), || RefineController::new(&ll, correction))?);
    }

    let mut table = String::new();
    table.push_str("| controller | targets | n | final error median (mm) | p90 (mm) | max (mm) | return s1 (mean) | return s2 (mean) | return s3 (mean) | time to 1 mm, median steps (reached) | data / budget | wall (s) |\n");
    table.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in &rows {
        table.push_str(&row_line(r));
        table.push('\n');
    }
    Ok(BaselineReport { table, optimum: results, local_linear: ll, wall: t_all.elapsed() })
}
