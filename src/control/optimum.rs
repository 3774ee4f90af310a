//! Optimal control with the simulator as the model, over the MDP's own action space.
//!
//! 1. Structured plans: per bending axis a signed ramp length, x: +k raises F3 for k control
//!    steps, -k raises F4; y: +k raises F2, -k raises F1; both ramps start at step 0, then keep.
//!    A coarse grid over [-R, R]^2, then pattern search around the best at spacings 5, 2, 1.
//! 2. Greedy local search: for t = 0..T (forward: measured better than last-step-first on
//!    target A, 0.11 vs 2.09 mm at the same budget, since the early ramp entries matter), try every single (step t, actuator i) entry at its two
//!    other values (8 candidates, replayed from the snapshot before t, in parallel) and take the
//!    best if it improves; passes repeat until one finds nothing or the budget is spent.
//! 3. Optionally a cross-entropy method (CEM) around the incumbent: independent categorical
//!    distributions per entry, sampled, the elite fraction refit with smoothing.
//!
//! Objective: the final tip error d_T (minimised) or the episode return under a reward
//! scenario (maximised). Cost is counted in simulated control steps (an episode = T).

use super::error::ControlError;
use super::plan::{Plan, Rollout};
use crate::episode::Episode;
use crate::lattice::vector::{ramp_plan, Ramps};
use super::{config_for, ACTUATORS};
use crate::config::Config;
use crate::rng::SplitMix64;
use crate::env::{Env, Reward};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// What a search minimises or maximises.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Objective {
    /// d_T, the tip error after the last control step.
    FinalError,
    /// The episode return under this reward (scenario and constants).
    Return { scenario: u8, reward: Reward },
    /// The env's own episode return, every term of its reward included (the obstacle task's
    /// contact penalties too), maximised.
    EnvReturn,
}

impl Objective {
    /// The return under scenario `scenario` with the reward constants of `cfg`.
    pub fn return_of(cfg: &Config, scenario: u8) -> Result<Self, ControlError> {
        let mut r = cfg.env.reward.clone();
        r.scenario = scenario;
        let reward = Reward::from_config(&r).ok_or_else(|| ControlError::Input(format!("reward scenario {scenario} is not 1, 2 or 3")))?;
        Ok(Self::Return { scenario, reward })
    }

    /// The cost minimised: d_T, or minus the return.
    pub fn cost(&self, o: &Episode) -> f64 {
        match self {
            Self::FinalError => o.final_error(),
            Self::Return { reward, .. } => -o.return_under(reward),
            Self::EnvReturn => -o.episode_return(),
        }
    }

    pub fn label(&self) -> String {
        match self {
            Self::FinalError => "final error".into(),
            Self::Return { scenario, .. } => format!("return s{scenario}"),
            Self::EnvReturn => "env return".into(),
        }
    }
}

/// CEM settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cem {
    pub iterations: usize,
    pub population: usize,
    pub elites: usize,
    /// Initial probability of the incumbent's value of each entry.
    pub keep_probability: f64,
    /// p <- smoothing * elite frequency + (1 - smoothing) p.
    pub smoothing: f64,
    pub seed: u64,
}

/// How much a search may simulate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Budget {
    /// Spacing of the coarse ramp grid (control steps).
    pub coarse_step: i32,
    /// Largest ramp |k| (control steps; 60 = 0.6 N, the force limit).
    pub max_ramp: i32,
    /// Most greedy passes.
    pub greedy_passes: usize,
    /// Most control steps the greedy stage may simulate.
    pub greedy_steps: usize,
    pub cem: Option<Cem>,
}

impl Default for Budget {
    fn default() -> Self {
        Self { coarse_step: 10, max_ramp: 60, greedy_passes: 2, greedy_steps: 600 * 60, cem: None }
    }
}

/// One stage of a search: its best cost and what it simulated.
#[derive(Clone, Debug, PartialEq)]
pub struct Stage {
    pub name: &'static str,
    pub cost: f64,
    pub control_steps: usize,
}

/// The result of a search for one objective.
#[derive(Clone, Debug)]
pub struct SearchResult {
    pub target: [f64; 3],
    pub objective: Objective,
    /// The best structured plan's signed ramps (kx, ky) and its outcome.
    pub structured: (i32, i32),
    pub structured_outcome: Episode,
    pub best_plan: Plan,
    pub best: Episode,
    pub stages: Vec<Stage>,
    /// Control steps simulated for this result, the shared coarse grid included.
    pub control_steps: usize,
    /// Wall time of this result, the shared coarse grid included.
    pub wall: Duration,
}

impl SearchResult {
    /// Episode equivalents simulated (control steps / T).
    pub fn episodes(&self) -> f64 {
        self.control_steps as f64 / self.best.len().max(1) as f64
    }
}

/// Ramps of the signed axis lengths: x: +kx raises F3, -kx F4; y: +ky raises F2, -ky F1.
pub fn axis_ramps(kx: i32, ky: i32) -> Ramps {
    let p = |v: i32| v.max(0) as u32;
    [p(-ky), p(ky), p(kx), p(-kx)]
}

/// Cache of structured-plan outcomes for one target.
struct Grid<'a> {
    env: &'a Env,
    steps: usize,
    max_ramp: i32,
    cache: BTreeMap<(i32, i32), Episode>,
    control_steps: usize,
}

impl Grid<'_> {
    /// Evaluates the points not yet cached (in parallel, stored by key).
    fn eval(&mut self, points: &[(i32, i32)]) -> Result<(), ControlError> {
        let mut todo: Vec<(i32, i32)> = points
            .iter()
            .map(|&(x, y)| (x.clamp(-self.max_ramp, self.max_ramp), y.clamp(-self.max_ramp, self.max_ramp)))
            .filter(|p| !self.cache.contains_key(p))
            .collect();
        todo.sort_unstable();
        todo.dedup();
        let (env, steps) = (self.env, self.steps);
        let outs: Vec<Result<Episode, ControlError>> = todo
            .par_iter()
            .map(|&(x, y)| super::plan::evaluate_on(&mut env.clone(), &ramp_plan(&axis_ramps(x, y), steps)))
            .collect();
        for (p, o) in todo.into_iter().zip(outs) {
            self.control_steps += steps;
            self.cache.insert(p, o?);
        }
        Ok(())
    }

    /// The cached point of least cost (ties: the smallest key).
    fn best(&self, obj: &Objective) -> ((i32, i32), f64) {
        let mut best = ((0, 0), f64::INFINITY);
        for (&p, o) in &self.cache {
            let c = obj.cost(o);
            if c < best.1 {
                best = (p, c);
            }
        }
        best
    }

    /// Pattern search at spacings 5, 2, 1 from each of the three best cached points (the map
    /// from ramps to the tip folds over at large bends, so the cost has several basins); returns
    /// the best point found.
    fn refine(&mut self, obj: &Objective) -> Result<(i32, i32), ControlError> {
        let mut ranked: Vec<(f64, (i32, i32))> = self.cache.iter().map(|(&p, o)| (obj.cost(o), p)).collect();
        ranked.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let starts: Vec<(i32, i32)> = ranked.iter().take(3).map(|r| r.1).collect();
        for start in starts {
            let mut c = start;
            for h in [5, 2, 1] {
                for _ in 0..20 {
                    let pts: Vec<(i32, i32)> = (-1..=1).flat_map(|i| (-1..=1).map(move |j| (c.0 + i * h, c.1 + j * h))).collect();
                    self.eval(&pts)?;
                    let r = self.max_ramp;
                    let next = pts
                        .iter()
                        .map(|&(x, y)| (x.clamp(-r, r), y.clamp(-r, r)))
                        .min_by(|a, b| obj.cost(&self.cache[a]).total_cmp(&obj.cost(&self.cache[b])).then(a.cmp(b)))
                        .unwrap_or(c);
                    if obj.cost(&self.cache[&next]) >= obj.cost(&self.cache[&c]) {
                        break;
                    }
                    c = next;
                }
            }
        }
        Ok(self.best(obj).0)
    }
}

/// The plan of the structured ramps (kx, ky) whose dominant axis is raised for `u` steps and then
/// lowered for `d` steps (u - d net), the other axis as in the ramp.
pub fn overshoot_plan(k: (i32, i32), u: i32, d: i32, steps: usize) -> Plan {
    let mut p = ramp_plan(&axis_ramps(k.0, k.1), steps);
    let (along_x, v) = if k.0.abs() >= k.1.abs() { (true, k.0) } else { (false, k.1) };
    let act = match (along_x, v >= 0) {
        (true, true) => 2,
        (true, false) => 3,
        (false, true) => 1,
        (false, false) => 0,
    };
    for (t, a) in p.iter_mut().enumerate() {
        let t = t as i32;
        a[act] = if t < u { 1 } else if t < u + d { 2 } else { 0 };
    }
    p
}

/// Searches the overshoot family around the structured optimum k: u in |k|..=|k|+16, d in
/// 0..=u-|k|+4 (all in parallel). Returns the best (plan, outcome) and the control steps used.
fn overshoot(env: &Env, k: (i32, i32), obj: &Objective, steps: usize) -> Result<((Plan, Episode), usize), ControlError> {
    let m = k.0.abs().max(k.1.abs());
    let cands: Vec<(i32, i32)> = (m..=m + 16).flat_map(|u| (0..=(u - m + 4)).map(move |d| (u, d))).filter(|&(u, d)| u - d >= 0 && u + d <= steps as i32).collect();
    let outs: Vec<Result<(Plan, Episode), ControlError>> = cands
        .par_iter()
        .map(|&(u, d)| {
            let p = overshoot_plan(k, u, d, steps);
            super::plan::evaluate_on(&mut env.clone(), &p).map(|o| (p, o))
        })
        .collect();
    let mut best: Option<(Plan, Episode)> = None;
    for r in outs {
        let r = r?;
        if best.as_ref().is_none_or(|b| obj.cost(&r.1) < obj.cost(&b.1)) {
            best = Some(r);
        }
    }
    let best = best.ok_or_else(|| ControlError::Input("empty overshoot family".into()))?;
    Ok((best, cands.len() * steps))
}

/// Greedy single-entry improvement of `inc` (module doc). Returns the improved rollout and the
/// control steps simulated.
pub fn greedy(inc: Rollout, obj: &Objective, passes: usize, max_steps: usize) -> Result<(Rollout, usize), ControlError> {
    let mut inc = inc;
    let mut cost = obj.cost(&inc.outcome);
    let mut used = 0;
    let steps = inc.plan.len();
    'passes: for _ in 0..passes {
        let mut improved = false;
        for t in 0..steps {
            let per = inc.branch_cost(t);
            let candidates: Vec<Plan> = (0..ACTUATORS)
                .flat_map(|i| (0..3u8).map(move |v| (i, v)))
                .filter(|&(i, v)| inc.plan[t][i] != v)
                .map(|(i, v)| {
                    let mut p = inc.plan.clone();
                    p[t][i] = v;
                    p
                })
                .collect();
            if used + per * candidates.len() > max_steps {
                break 'passes;
            }
            used += per * candidates.len();
            let outs: Vec<Result<Rollout, ControlError>> = candidates.into_par_iter().map(|p| inc.branch(t, p)).collect();
            let mut best: Option<(f64, Rollout)> = None;
            for r in outs {
                let r = r?;
                let c = obj.cost(&r.outcome);
                if c < cost - 1e-12 && best.as_ref().is_none_or(|(b, _)| c < *b) {
                    best = Some((c, r));
                }
            }
            if let Some((c, r)) = best {
                cost = c;
                inc = r;
                improved = true;
            }
        }
        if !improved {
            break;
        }
    }
    Ok((inc, used))
}

/// CEM around `inc` (module doc); returns the best plan seen (the incumbent if none is better).
pub fn cem(env: &Env, inc: Rollout, obj: &Objective, p: &Cem) -> Result<(Rollout, usize), ControlError> {
    let steps = inc.plan.len();
    let off = (1.0 - p.keep_probability.clamp(0.0, 1.0)) / 2.0;
    let mut prob: Vec<[[f64; 3]; ACTUATORS]> = inc
        .plan
        .iter()
        .map(|a| std::array::from_fn(|i| std::array::from_fn(|v| if a[i] as usize == v { 1.0 - 2.0 * off } else { off })))
        .collect();
    let mut rng = SplitMix64::new(p.seed);
    let mut best_cost = obj.cost(&inc.outcome);
    let mut best_plan = inc.plan.clone();
    let mut used = 0;
    for _ in 0..p.iterations {
        let pop: Vec<Plan> = (0..p.population)
            .map(|_| {
                prob.iter()
                    .map(|pa| {
                        std::array::from_fn(|i| {
                            let u = rng.next_f64();
                            if u < pa[i][0] {
                                0
                            } else if u < pa[i][0] + pa[i][1] {
                                1
                            } else {
                                2
                            }
                        })
                    })
                    .collect()
            })
            .collect();
        let costs: Vec<Result<f64, ControlError>> =
            pop.par_iter().map(|plan| super::plan::evaluate_on(&mut env.clone(), plan).map(|o| obj.cost(&o))).collect();
        used += p.population * steps;
        let mut ranked: Vec<(f64, usize)> = Vec::with_capacity(pop.len() + 1);
        for (i, c) in costs.into_iter().enumerate() {
            ranked.push((c?, i));
        }
        ranked.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        if ranked[0].0 < best_cost - 1e-12 {
            best_cost = ranked[0].0;
            best_plan = pop[ranked[0].1].clone();
        }
        // Elites: the incumbent best and the best of the population.
        let mut elites: Vec<&Plan> = vec![&best_plan];
        elites.extend(ranked.iter().take(p.elites.max(1)).map(|&(_, i)| &pop[i]));
        for (t, pa) in prob.iter_mut().enumerate() {
            for (i, pi) in pa.iter_mut().enumerate() {
                let mut freq = [0.0; 3];
                for e in &elites {
                    freq[e[t][i] as usize] += 1.0 / elites.len() as f64;
                }
                for v in 0..3 {
                    pi[v] = p.smoothing * freq[v] + (1.0 - p.smoothing) * pi[v];
                }
            }
        }
    }
    if best_plan == inc.plan {
        return Ok((inc, used));
    }
    let r = Rollout::new(env, best_plan)?;
    used += steps;
    Ok((r, used))
}

/// Searches one target for each objective; the coarse ramp grid is shared (its cost and wall
/// time are counted in every result).
pub fn search(base: &Config, target: [f64; 3], objectives: &[Objective], budget: &Budget) -> Result<Vec<SearchResult>, ControlError> {
    let cfg = config_for(base, target, base.env.reward.scenario)?;
    search_env(&Env::new(&cfg)?, target, objectives, budget, None)
}

/// As [`search`] on an existing env, whose episode from reset (seed 0) is the one searched
/// (for the obstacle task: [`Env::fix_obstacles`] first); `target` is only reported. With
/// `seed_plan` (a controller's actions, say), the greedy stage starts from it where it is better
/// than the structured and overshoot plans (a stage "seed plan" in the result).
pub fn search_env(env: &Env, target: [f64; 3], objectives: &[Objective], budget: &Budget, seed_plan: Option<&Plan>) -> Result<Vec<SearchResult>, ControlError> {
    let steps = env.max_episode_steps() as usize;
    let t0 = Instant::now();
    let (r, h) = (budget.max_ramp.clamp(0, 60), budget.coarse_step.max(1));
    let axis: Vec<i32> = (-r / h..=r / h).map(|i| i * h).collect();
    let coarse: Vec<(i32, i32)> = axis.iter().flat_map(|&x| axis.iter().map(move |&y| (x, y))).collect();
    let mut grid = Grid { env: &env, steps, max_ramp: r, cache: BTreeMap::new(), control_steps: 0 };
    grid.eval(&coarse)?;
    let (coarse_steps, coarse_wall) = (grid.control_steps, t0.elapsed());
    let mut results = Vec::with_capacity(objectives.len());
    for obj in objectives {
        let t1 = Instant::now();
        let before = grid.control_steps;
        let mut stages = vec![Stage { name: "coarse grid", cost: grid.best(obj).1, control_steps: coarse_steps }];
        let k = grid.refine(obj)?;
        stages.push(Stage { name: "structured refine", cost: grid.best(obj).1, control_steps: grid.control_steps - before });
        let structured_outcome = grid.cache[&k].clone();
        // Overshoot family: the dominant axis raised u >= |k| steps, then lowered d steps.
        let (plan0, o_steps) = overshoot(&env, k, obj, steps)?;
        stages.push(Stage { name: "overshoot ramps", cost: obj.cost(&plan0.1), control_steps: o_steps });
        let start = if obj.cost(&plan0.1) < obj.cost(&structured_outcome) { plan0.0 } else { ramp_plan(&axis_ramps(k.0, k.1), steps) };
        let mut inc = Rollout::new(&env, start)?;
        let mut used = coarse_steps + (grid.control_steps - before) + steps + o_steps;
        if let Some(p) = seed_plan {
            let mut p = p.clone();
            p.resize(steps, [0; 4]);
            let r = Rollout::new(&env, p)?;
            used += steps;
            stages.push(Stage { name: "seed plan", cost: obj.cost(&r.outcome), control_steps: steps });
            if obj.cost(&r.outcome) < obj.cost(&inc.outcome) {
                inc = r;
            }
        }
        let (inc, g) = greedy(inc, obj, budget.greedy_passes, budget.greedy_steps)?;
        used += g;
        stages.push(Stage { name: "greedy", cost: obj.cost(&inc.outcome), control_steps: g });
        let inc = match &budget.cem {
            Some(c) => {
                let (r, u) = cem(&env, inc, obj, c)?;
                used += u;
                stages.push(Stage { name: "cem", cost: obj.cost(&r.outcome), control_steps: u });
                r
            }
            None => inc,
        };
        results.push(SearchResult {
            target,
            objective: *obj,
            structured: k,
            structured_outcome,
            best_plan: inc.plan.clone(),
            best: inc.outcome,
            stages,
            control_steps: used,
            wall: coarse_wall + t1.elapsed(),
        });
    }
    Ok(results)
}

/// The thesis cases: target A with the final error and the returns of scenarios 1, 2, 3 (runs
/// 1-3), target B with the final error and the return of scenario 3 (runs 1B-4).
pub fn thesis_optimum(base: &Config, budget: &Budget) -> Result<Vec<SearchResult>, ControlError> {
    use crate::rl::thesis_runs::{TARGET_A, TARGET_B};
    let mut out = Vec::new();
    let a: Vec<Objective> =
        std::iter::once(Ok(Objective::FinalError)).chain((1..=3).map(|s| Objective::return_of(base, s))).collect::<Result<_, _>>()?;
    out.extend(search(base, TARGET_A, &a, budget)?);
    let b = [Objective::FinalError, Objective::return_of(base, 3)?];
    out.extend(search(base, TARGET_B, &b, budget)?);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::thesis_runs::TARGET_B;

    #[test]
    fn overshoot_plan_raises_then_lowers_the_dominant_axis() {
        let p = overshoot_plan((3, -10), 12, 2, 20);
        assert_eq!(p.len(), 20);
        assert!(p[..12].iter().all(|a| a[0] == 1) && p[12..14].iter().all(|a| a[0] == 2) && p[14..].iter().all(|a| a[0] == 0));
        assert!(p[..3].iter().all(|a| a[2] == 1) && p[3..].iter().all(|a| a[2] == 0));
    }

    /// A small search on target B: the greedy stage can only improve the structured plan, and
    /// the structured plan is the known one, F3 raised for 20 steps (kx = 20, ky = 0).
    #[test]
    fn search_improves_on_structured_plan_target_b() {
        let base = Config::thesis();
        let budget = Budget { coarse_step: 10, max_ramp: 30, greedy_passes: 1, greedy_steps: 60 * 60, cem: None };
        let r = search(&base, TARGET_B, &[Objective::FinalError], &budget).unwrap().remove(0);
        assert_eq!(r.structured, (20, 0));
        assert!(r.best.final_error() <= r.structured_outcome.final_error());
        assert!(r.best.final_error() < 0.05e-3, "{}", r.best.final_error());
        // The best plan replays to the reported outcome.
        let cfg = config_for(&base, TARGET_B, 3).unwrap();
        let o = super::super::plan::evaluate_plan(&cfg, &r.best_plan).unwrap();
        assert_eq!(o.final_error(), r.best.final_error());
    }
}
