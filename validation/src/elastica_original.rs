//! The Elastica RL benchmark's cases 1 and 2 as its original code runs them
//! (GazzolaLab/Elastica-RL-control `Case{1,2}/set_environment.py` on PyElastica 0.1.0.post5;
//! `reference/elastica_original/generate.py` made the data) against softrod's `OriginalEnv`:
//! whole episodes (7142 and 1428 actions) under the same action streams, the reward at every
//! action, the tip and the target every 10th, the observation every 50th.

use crate::{reference_dir, Check, Section};
use serde_json::Value;
use softrod::arm::{OriginalCase, OriginalEnv};
use softrod::rng::SplitMix64;

/// The tip, target and observation positions: 1e-8 m, the bound.
pub const POSITION_TOLERANCE: f64 = 1e-8;

fn data(name: &str) -> std::path::PathBuf {
    reference_dir().join("elastica_original/data").join(name)
}

fn num(v: &Value) -> f64 {
    v.as_str().map(|s| s.parse().unwrap()).or_else(|| v.as_f64()).unwrap_or_else(|| panic!("not a number: {v}"))
}

/// The generator's action streams (generate.py's `actions`), from the same SplitMix64.
struct Actions {
    kind: String,
    rng: SplitMix64,
    walk: Vec<f64>,
}

impl Actions {
    fn next(&mut self, dim: usize) -> Vec<f64> {
        match self.kind.as_str() {
            "uniform" => (0..dim).map(|_| 2.0 * self.rng.next_f64() - 1.0).collect(),
            "walk" => {
                self.walk.resize(dim, 0.0);
                for c in &mut self.walk {
                    *c = (*c + 0.1 * (self.rng.next_f64() - 0.5)).clamp(-0.8, 0.8);
                }
                self.walk.clone()
            }
            k => panic!("unknown action kind {k}"),
        }
    }
}

/// One episode's deviations.
pub struct Comparison {
    pub name: String,
    pub actions: usize,
    pub tip: f64,
    pub target: f64,
    pub obs: f64,
    pub reward: f64,
    /// Actions the original paid a proximity bonus on.
    pub bonus_actions: usize,
    pub ends_alike: bool,
}

fn compare(name: &str, meta: &Value) -> Comparison {
    let m = &meta[name];
    let v3 = |v: &Value| {
        let a = v.as_array().unwrap();
        [num(&a[0]), num(&a[1]), num(&a[2])]
    };
    let start = v3(&m["target_start"]);
    let directions: Vec<[f64; 2]> = m["target_directions"].as_array().unwrap().iter().map(|d| [num(&d[0]), num(&d[1])]).collect();
    let case = if m["case"].as_u64() == Some(2) { OriginalCase::Reaching } else { OriginalCase::Tracking };
    let file = data(&format!("{name}.csv"));
    let text = softrod::io::read_text_or_gz(&file).unwrap();
    let records = softrod::io::csv_records(&text, &file.display().to_string()).unwrap();
    let f = |s: &String| s.parse::<f64>().unwrap();
    let mut env = OriginalEnv::new(case);
    let dim = env.action_dim();
    let mut actions = Actions { kind: m["actions"].as_str().unwrap().into(), rng: SplitMix64::new(m["action_seed"].as_u64().unwrap()), walk: Vec::new() };
    let obs0 = match case {
        OriginalCase::Tracking => env.reset_with_draws(start, &directions).unwrap(),
        OriginalCase::Reaching => env.reset_with_target(start, num(&m["target_theta_y"])).unwrap(),
    };
    let dev = |a: &[f64], b: &[f64]| a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    let mut c = Comparison { name: name.into(), actions: 0, tip: 0.0, target: 0.0, obs: 0.0, reward: 0.0, bonus_actions: 0, ends_alike: false };
    let rows = &records[1..];
    for (k, (_, row)) in rows.iter().enumerate() {
        let obs = if k == 0 {
            obs0.clone()
        } else {
            let s = env.step(&actions.next(dim)).unwrap();
            c.actions = k;
            let want = f(&row[1]);
            c.reward = c.reward.max((s.reward - want).abs());
            // The proximity bonuses (0.5 within 0.1 m, 2 within 0.05 m) the original paid.
            c.bonus_actions += usize::from(want + s.tip_target_distance.powi(2) > 0.25);
            let done = row[2] == "1";
            if s.terminated || s.truncated || done {
                c.ends_alike = s.truncated && done && k + 1 == rows.len() && k as u64 == env.config().episode_actions();
            }
            s.obs
        };
        if row.get(3).is_some_and(|v| !v.is_empty()) {
            let tip = env.simulation().tip();
            c.tip = c.tip.max(dev(&tip, &row[3..6].iter().map(f).collect::<Vec<_>>()));
            c.target = c.target.max(dev(&env.target().position, &row[6..9].iter().map(f).collect::<Vec<_>>()));
        }
        if row.len() > 9 && !row[9].is_empty() {
            c.obs = c.obs.max(dev(&obs, &row[9..].iter().map(f).collect::<Vec<_>>()));
        }
    }
    c
}

/// The episodes (generate.py's EPISODES), with tolerances from the 1e-8 m:
/// - tip and target within 1e-8 m at every 10th action;
/// - the observation within 1e-8: positions in metres; the velocities' directions and speeds
///   in m/s, for which 1e-8 m over a 7-step action (1.4 ms) would be 7e-6 m/s, so 1e-8 is
///   stricter than the positions ask; case 2's quaternion entries, whose rotation of the 0.1 m
///   last element by 1e-8 rad moves its end by 1e-9 m;
/// - rewards within 4e-8 (-d^2 moves by 2 d delta_d, d < 2 m; case 2's orientation terms by at
///   most 4 delta_o, delta_o <= 2 |delta_q| ~ 2e-8 at the tolerance); a bonus paid by one run
///   only would differ by 0.5 or more;
/// - truncated after 7142 actions, both.
pub fn original_episodes() -> Section {
    let mut s = Section::new("elastica_original", "Elastica cases 1-2, original code (Elastica-RL-control on PyElastica 0.1.0.post5)");
    let text = std::fs::read_to_string(data("episodes.json")).unwrap();
    let meta: Value = serde_json::from_str(&text).unwrap();
    for name in ["case1_uniform", "case1_walk", "case2_uniform", "case2_walk"] {
        let c = compare(name, &meta);
        s.check(Check::at_most(&format!("{name}: max |tip - tip_orig| (m), every 10th of {} actions", c.actions), c.tip, POSITION_TOLERANCE));
        s.check(Check::at_most(&format!("{name}: max |target - target_orig| (m)"), c.target, POSITION_TOLERANCE));
        s.check(Check::at_most(&format!("{name}: max |obs - obs_orig|, every 50th action"), c.obs, POSITION_TOLERANCE));
        s.check(Check::at_most(&format!("{name}: max |reward - reward_orig| (m^2), every action"), c.reward, 4.0 * POSITION_TOLERANCE));
        s.check(Check::holds(&format!("{name}: both truncated after the episode's {} actions", c.actions), c.ends_alike, true));
        s.note(format!("{name}: the original paid a bonus on {} of {} actions", c.bonus_actions, c.actions));
    }
    s
}
