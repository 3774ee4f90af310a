//! The nudge expert: the goal encoder's lattice plan, corrected late in the episode with the
//! simulator as the model.
//!
//! The encoder holds the forces of one lattice class k, and at the end of the episode the tip
//! still creeps toward that class's rest shape, so where it is at step T depends on when the
//! forces got there. One lattice step (0.01 N) on one actuator j, made at control step t', moves
//! the end tip by a shift E_j(t') that shrinks as t' nears T (less time to respond): late in the
//! episode a whole lattice step buys a fraction of a class's spacing.
//!
//! In the last [`WINDOW`] steps the expert plans from the current state at step t: it follows k
//! to the end once, and from that trajectory's state before every step t' >= t it switches to
//! k + e_j (the expert law toward it, j = 1..4) and plays to the end, which gives the end-tip
//! shift E_j(t'); switching to k - e_j is taken to end at follow - E_j(t') (at the force limit
//! the probe is -e_j and the other sign is +). The plan is the (j, s, t') that ends nearest the
//! target, or no switch when none is nearer than following; it switches when t = t', and then
//! plans again around the new class, up to [`MAX_NUDGES`] times. The second sign is linear only
//! to ~10 % of the shift (`a_lattice_step_down_...` below), but simulating both signs gave the
//! same family medians and p90 (20 targets each) at twice the cost. A plan costs ~2 (T - t)^2
//! control steps (at most 220 with a window of 10); it stays valid while the state is the one
//! following k reaches (checked on the simulation's step count, tip and forces), so an expert
//! that is followed plans once a nudge.
//!
//! Measured on 20 training targets of each family (`cargo run --release --example
//! expert_oracles`), median / p90 end error from rest (mm), encoder -> nudge expert: ramps
//! 1.76 / 4.54 -> 0.92 / 3.64, settled 1.76 / 2.84 -> 0.42 / 1.57, walks 0.68 / 1.08 -> 0.20 /
//! 0.68. Nearly every nudge falls in the last 5 steps: a window from mid-episode with one nudge
//! ended farther (ramps 1.16, settled 0.83 mm median) at ~10x the cost, and a window of 20 or 8
//! nudges no nearer than 10 and 4.

use super::expert::action;
use super::vector::{Ramps, K_MAX};
use crate::sim::Simulation;
use crate::vec3::{add, norm, scale, sub, V3};

/// Where the rule starts and how often it may switch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NudgeRule {
    /// First control step at which a nudge is considered.
    pub from_step: usize,
    /// Switches allowed in one episode.
    pub max_nudges: usize,
}

/// Control steps before the end in which the expert nudges (1.7 s in the thesis model).
pub const WINDOW: usize = 10;
/// Nudges in an episode.
pub const MAX_NUDGES: usize = 4;

impl NudgeRule {
    /// The last [`WINDOW`] control steps of an episode of `steps`, [`MAX_NUDGES`] nudges.
    pub fn for_episode(steps: usize) -> Self {
        Self { from_step: steps.saturating_sub(WINDOW), max_nudges: MAX_NUDGES }
    }
}

/// A fingerprint of a state: simulation steps, tip and forces.
type Fingerprint = (u64, V3, [f64; 4]);

/// A plan (module doc): per step t' of the followed trajectory, ascending, the state before it
/// and per actuator the end-tip shift E_j(t') of a switch to +e_j at t' (a -e_j probe's shift
/// negated at the force limit: the linear rule).
#[derive(Clone, Debug)]
struct Plan {
    /// The end tip of following the class.
    follow: V3,
    ahead: Vec<(usize, Fingerprint, [Option<V3>; 4])>,
}

/// The nudge expert of one episode: the class it moves toward and its plan.
#[derive(Clone, Debug)]
pub struct NudgeExpert {
    rule: NudgeRule,
    class: Ramps,
    nudges: usize,
    plan: Option<Plan>,
    /// Every plan made, kept when recording ([`NudgeExpert::recording`]).
    records: Option<Vec<PlanRecord>>,
}

fn fingerprint(sim: &Simulation) -> Fingerprint {
    let f = sim.actuation.forces();
    (sim.steps, sim.tip(), std::array::from_fn(|j| f.get(j).copied().unwrap_or(0.0)))
}

/// Control commands (+1 raise, -1 lower, 0 keep) of the expert law toward `k` for the first 4
/// actuators of `sim`.
pub fn commands(sim: &Simulation, k: &Ramps) -> [i8; 4] {
    let a = action(sim.actuation.forces(), sim.force_step_per_control(), k);
    std::array::from_fn(|j| match a[j] {
        1 => 1,
        2 => -1,
        _ => 0,
    })
}

/// The tip after one control step toward `first`, then toward `then` to control step `steps`
/// (the current step being `t`).
fn end_tip(sim: &Simulation, t: usize, steps: usize, first: &Ramps, then: &Ramps) -> Result<V3, crate::Error> {
    let mut s = sim.clone();
    for i in t..steps {
        let u = commands(&s, if i == t { first } else { then });
        s.control_step(&u)?;
    }
    Ok(s.tip())
}

fn with(k: &Ramps, j: usize, s: i64) -> Option<Ramps> {
    let v = i64::from(k[j]) + s;
    (0..=K_MAX).contains(&v).then(|| {
        let mut c = *k;
        c[j] = v as u32;
        c
    })
}

/// The plan from state `sim` at control step `t` toward class `k` (module doc); with `states`,
/// the followed state before every step t' is kept there.
fn plan(sim: &Simulation, t: usize, steps: usize, k: &Ramps, mut states: Option<&mut Vec<Simulation>>) -> Result<Plan, crate::Error> {
    let mut walk = sim.clone();
    let mut ends = Vec::with_capacity(steps - t);
    for tp in t..steps {
        let mut row = [(1.0, None); 4];
        for (j, slot) in row.iter_mut().enumerate() {
            let probe = if with(k, j, 1).is_some() { 1 } else { -1 };
            if let Some(c) = with(k, j, probe) {
                *slot = (probe as f64, Some(end_tip(&walk, tp, steps, &c, &c)?));
            }
        }
        ends.push((tp, fingerprint(&walk), row));
        if let Some(s) = states.as_deref_mut() {
            s.push(walk.clone());
        }
        let u = commands(&walk, k);
        walk.control_step(&u)?;
    }
    let follow = walk.tip();
    let ahead = ends.into_iter().map(|(tp, at, row)| (tp, at, row.map(|(p, e)| e.map(|e| scale(sub(e, follow), p))))).collect();
    Ok(Plan { follow, ahead })
}

/// The plan's choice (module doc): the step t' and class k + s e_j whose end tip, `follow` +
/// s E_j(t') with `shifts[j]` = E_j(t') the shift of +e_j, is nearest `target`; `None` when
/// none is nearer than `follow`. Switches off the lattice (k_j + s outside 0..=K_MAX) are
/// skipped.
pub fn choose<'a>(follow: V3, shifts: impl IntoIterator<Item = (usize, &'a [Option<V3>; 4])>, k: &Ramps, target: V3) -> Option<(usize, Ramps)> {
    let mut best: (f64, Option<(usize, Ramps)>) = (norm(sub(follow, target)), None);
    for (tp, row) in shifts {
        for (j, e) in row.iter().enumerate() {
            let Some(e) = *e else { continue };
            for s in [1i64, -1] {
                let Some(c) = with(k, j, s) else { continue };
                let d = norm(sub(add(follow, scale(e, s as f64)), target));
                if d < best.0 {
                    best = (d, Some((tp, c)));
                }
            }
        }
    }
    best.1
}

/// One plan as data for a learned model of it: the end tip of following the class from the
/// plan's first state, and per followed step t' the state before it and the end-tip shift
/// E_j(t') of a switch to +e_j there (a -e_j probe's shift negated at the force limit).
#[derive(Clone, Debug)]
pub struct PlanRecord {
    /// The class followed.
    pub class: Ramps,
    /// The end tip of following it.
    pub follow: V3,
    /// (t', state before t', E_j(t')), t' ascending from the plan's first step.
    pub rows: Vec<(usize, Simulation, [Option<V3>; 4])>,
}

impl NudgeExpert {
    /// The expert of an episode whose encoder class is `k`.
    pub fn new(rule: NudgeRule, k: Ramps) -> Self {
        Self { rule, class: k, nudges: 0, plan: None, records: None }
    }

    /// The same expert keeping every plan it makes as a [`PlanRecord`] ([`NudgeExpert::records`]).
    pub fn recording(mut self) -> Self {
        self.records = Some(Vec::new());
        self
    }

    /// The plans made so far (empty when not recording).
    pub fn records(&self) -> &[PlanRecord] {
        self.records.as_deref().unwrap_or(&[])
    }

    /// The class the expert moves toward now.
    pub fn class(&self) -> Ramps {
        self.class
    }

    /// Nudges made this episode.
    pub fn nudges(&self) -> usize {
        self.nudges
    }

    /// The class to move toward at control step `t` of `steps` from state `sim` for `target`:
    /// the current class, or the neighbour the plan switches to at this step (module doc).
    pub fn class_at(&mut self, sim: &Simulation, t: usize, steps: usize, target: V3) -> Result<Ramps, crate::Error> {
        if t < self.rule.from_step || self.nudges >= self.rule.max_nudges || t >= steps || sim.actuation.count() != 4 {
            return Ok(self.class);
        }
        let k = self.class;
        // The plan holds while this is the state it reached at step t by following k.
        let here = fingerprint(sim);
        let mut p = match self.plan.take() {
            Some(p) if p.ahead.first().is_some_and(|(tp, at, _)| *tp == t && *at == here) => p,
            _ => {
                let mut states = self.records.is_some().then(Vec::new);
                let p = plan(sim, t, steps, &k, states.as_mut())?;
                if let (Some(records), Some(states)) = (self.records.as_mut(), states) {
                    let rows = p.ahead.iter().zip(states).map(|((tp, _, row), s)| (*tp, s, *row)).collect();
                    records.push(PlanRecord { class: k, follow: p.follow, rows });
                }
                p
            }
        };
        match choose(p.follow, p.ahead.iter().map(|(tp, _, row)| (*tp, row)), &k, target) {
            Some((tp, c)) if tp == t => {
                self.class = c;
                self.nudges += 1;
            }
            _ => {
                p.ahead.remove(0);
                self.plan = Some(p);
            }
        }
        Ok(self.class)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;

    /// The thesis model with a 20-step episode (the window is its last 10).
    fn model() -> (Simulation, usize) {
        let mut cfg = Config::thesis();
        cfg.env.max_episode_steps = 20;
        (Simulation::new(&cfg).unwrap(), 20)
    }

    /// Plays the law toward `k` from `sim` at step `from` to `to`, switching to `then` at `switch`.
    fn play(mut sim: Simulation, from: usize, to: usize, k: &Ramps, switch: usize, then: &Ramps) -> Simulation {
        for t in from..to {
            let u = commands(&sim, if t >= switch { then } else { k });
            sim.control_step(&u).unwrap();
        }
        sim
    }

    /// The expert from rest to the end, its classes, and the end tip.
    fn expert_run(sim: &Simulation, steps: usize, k: Ramps, target: V3, fresh_plans: bool) -> (Vec<Ramps>, V3, usize) {
        let mut e = NudgeExpert::new(NudgeRule::for_episode(steps), k);
        let mut s = sim.clone();
        let mut classes = Vec::new();
        for t in 0..steps {
            if fresh_plans {
                e.plan = None;
            }
            let c = e.class_at(&s, t, steps, target).unwrap();
            classes.push(c);
            s = play(s, t, t + 1, &c, steps, &c);
        }
        (classes, s.tip(), e.nudges())
    }

    /// A target the followed plan reaches is never nudged: the end tip is the target's bits.
    #[test]
    fn a_target_the_plan_reaches_is_not_nudged() {
        let (sim, steps) = model();
        let k = [3, 0, 5, 1];
        let target = play(sim.clone(), 0, steps, &k, steps, &k).tip();
        let (classes, tip, nudges) = expert_run(&sim, steps, k, target, false);
        assert_eq!(nudges, 0);
        assert!(classes.iter().all(|c| *c == k));
        assert_eq!(tip, target);
    }

    /// A target one late nudge away (+e_2 three steps before the end, a rollout the plan
    /// simulates exactly) is found: one nudge, at that step, and the end tip is the target's bits.
    #[test]
    fn a_target_one_late_nudge_away_is_reached_exactly() {
        let (sim, steps) = model();
        let k = [3, 0, 5, 1];
        let up = [3, 1, 5, 1];
        let target = play(sim.clone(), 0, steps, &k, steps - 3, &up).tip();
        let (classes, tip, nudges) = expert_run(&sim, steps, k, target, false);
        assert_eq!(nudges, 1);
        assert_eq!(classes[steps - 4], k);
        assert_eq!(classes[steps - 3], up);
        assert_eq!(tip, target);
    }

    /// The cache only saves work: planning afresh at every step gives the same classes and bits.
    #[test]
    fn the_plan_cache_changes_no_decision() {
        let (sim, steps) = model();
        let k = [4, 0, 2, 0];
        // Between the plan's tip and that of the next class: nudges pay.
        let a = play(sim.clone(), 0, steps, &k, steps, &k).tip();
        let b = play(sim.clone(), 0, steps, &[4, 1, 3, 0], steps, &[4, 1, 3, 0]).tip();
        let target = std::array::from_fn(|i| 0.7 * a[i] + 0.3 * b[i]);
        let cached = expert_run(&sim, steps, k, target, false);
        let fresh = expert_run(&sim, steps, k, target, true);
        assert!(cached.2 > 0, "no nudge: the test target does not exercise the plan");
        assert_eq!(cached, fresh);
        assert!(norm(sub(cached.1, target)) < norm(sub(a, target)));
    }

    /// The linearity the plan takes for the second sign: a -e_j switch ends at follow - E_j to
    /// within a tenth of |E_j| over the window (a second-order term of a 0.01 N step; measured
    /// up to 8.5 % on this class).
    #[test]
    fn a_lattice_step_down_shifts_the_end_tip_opposite_to_a_step_up() {
        let (sim, steps) = model();
        let k = [6, 2, 9, 4];
        let follow = play(sim.clone(), 0, steps, &k, steps, &k).tip();
        let mut worst: f64 = 0.0;
        for switch in [steps - 10, steps - 5, steps - 1] {
            for j in 0..4 {
                let (up, down) = (with(&k, j, 1).unwrap(), with(&k, j, -1).unwrap());
                let e_up = sub(play(sim.clone(), 0, steps, &k, switch, &up).tip(), follow);
                let e_down = sub(play(sim.clone(), 0, steps, &k, switch, &down).tip(), follow);
                let residual = norm(add(e_up, e_down));
                assert!(norm(e_up) > 0.0);
                worst = worst.max(residual / norm(e_up));
                assert!(residual <= 0.1 * norm(e_up), "switch {switch}, actuator {j}: |E+ + E-| = {residual:.3e}, |E+| = {:.3e}", norm(e_up));
            }
        }
        println!("largest |E+ + E-| / |E+|: {worst:.3e}");
    }
}
