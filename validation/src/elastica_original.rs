//! The Elastica RL benchmark's cases 1-3 as its original code runs them
//! (GazzolaLab/Elastica-RL-control `Case1/`, `Case2/` and `Case3/ReacherSoft_Case3_main-text/`
//! `set_environment.py` on PyElastica 0.1.0.post5; `reference/elastica_original/generate.py`
//! made the data) against softrod's `OriginalEnv`: whole episodes (7142, 1428 and 3571 actions)
//! under the same action streams, the reward at every action, the tip and the target every
//! 10th, the observation every 50th.

use crate::{reference_dir, Check, Section};
use serde_json::Value;
use softrod::arm::{NestCylinder, OriginalCase, OriginalConfig, OriginalEnv};
use softrod::rng::SplitMix64;

/// The tip, target and observation positions: 1e-8 m, the bound.
pub const POSITION_TOLERANCE: f64 = 1e-8;
/// Case 3's predictability horizon: where a one-ulp perturbation of softrod's own run has grown
/// to 1e-13 m at the tip, 1e-5 of the tolerance.
pub const HORIZON_DEVIATION: f64 = 1e-13;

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
            "push" => (0..dim).map(|_| 0.6 + 0.4 * self.rng.next_f64()).collect(),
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
    /// Simulation steps with a cylinder touched (softrod's contact; case 3).
    pub contact_steps: u64,
    /// Case 3: the first action after which softrod's own twin (dt one ulp longer) is more than
    /// [`HORIZON_DEVIATION`] from it; the deviations above are up to there.
    pub horizon: Option<usize>,
    /// Case 3, past the horizon: the action at which softrod's run blew up while the original's
    /// went on.
    pub softrod_ended: Option<usize>,
    /// The largest tip deviation after the horizon (m).
    pub tip_after: f64,
    /// The tip velocity in the observation (m/s).
    pub velocity: f64,
    /// The episode's returns.
    pub return_softrod: f64,
    pub return_original: f64,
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
    let case = case_of(meta, name);
    let file = data(&format!("{name}.csv"));
    let text = softrod::io::read_text_or_gz(&file).unwrap();
    let records = softrod::io::csv_records(&text, &file.display().to_string()).unwrap();
    let f = |s: &String| s.parse::<f64>().unwrap();
    // An episode generated with the control points placed (generate.py's knots_at).
    let mut cfg = OriginalConfig::of(case);
    cfg.control_point_fractions = m["control_point_fractions"].as_array().map(|f| f.iter().map(num).collect());
    let mut env = OriginalEnv::with_config(cfg).unwrap();
    let dim = env.action_dim();
    let mut actions = Actions { kind: m["actions"].as_str().unwrap().into(), rng: SplitMix64::new(m["action_seed"].as_u64().unwrap()), walk: Vec::new() };
    let dev = |a: &[f64], b: &[f64]| a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    let obs0 = match case {
        OriginalCase::Tracking => env.reset_with_draws(start, &directions).unwrap(),
        OriginalCase::Reaching => env.reset_with_target(start, num(&m["target_theta_y"])).unwrap(),
        OriginalCase::StructuredObstacles => {
            let obs = env.reset(None);
            assert_eq!(env.target().position, start, "case 3's fixed target");
            obs
        }
        OriginalCase::RandomObstacles => {
            // The original's draws, made into cylinders by softrod: the same within round-off.
            let nest: Vec<NestCylinder> = m["cylinders"]
                .as_array()
                .unwrap()
                .iter()
                .map(|c| {
                    let st = v3(&c["start"]);
                    let n = NestCylinder::from_draws(num(&c["alpha"]), num(&c["beta"]), st[0], st[2], start);
                    let (d, nr) = (v3(&c["direction"]), v3(&c["normal"]));
                    let off = dev(&n.cylinder.direction, &d).max(dev(&n.normal, &nr)).max(dev(&n.cylinder.start, &st));
                    assert!(off < 1e-15, "{name}: the nest's cylinder {c} made as {n:?} ({off:e} off)");
                    n
                })
                .collect();
            env.reset_with_nest(nest).unwrap()
        }
    };
    let mut c = Comparison { name: name.into(), actions: 0, tip: 0.0, target: 0.0, obs: 0.0, reward: 0.0, bonus_actions: 0, contact_steps: 0, horizon: None, softrod_ended: None, velocity: 0.0, tip_after: 0.0, return_softrod: 0.0, return_original: 0.0, ends_alike: false };
    let rows = &records[1..];
    // Case 3's twin: softrod itself with dt one ulp longer (a perturbation at round-off), to find
    // where round-off alone parts two runs (the contact amplifies it).
    let mut twin = matches!(case, OriginalCase::StructuredObstacles | OriginalCase::RandomObstacles).then(|| {
        let mut cfg = env.config().clone();
        cfg.dt *= 1.0 + f64::EPSILON;
        let mut t = OriginalEnv::with_config(cfg).unwrap();
        t.reset(None);
        if case == OriginalCase::RandomObstacles {
            t.reset_with_nest(env.cylinders().iter().zip(env.nest_normals()).map(|(c, &normal)| NestCylinder { cylinder: c.clone(), normal }).collect()).unwrap();
        }
        t
    });
    for (k, (_, row)) in rows.iter().enumerate() {
        let obs = if k == 0 {
            obs0.clone()
        } else {
            let a = actions.next(dim);
            if c.softrod_ended.is_some() {
                // Past the horizon softrod's run ended first (chaos decides a blow-up there).
                break;
            }
            let s = env.step(&a).unwrap();
            if s.terminated && c.horizon.is_some() && row[2] != "1" {
                c.softrod_ended = Some(k);
            }
            if let Some(t) = &mut twin {
                let r = t.step(&a).unwrap();
                let d = dev(&t.simulation().tip(), &env.simulation().tip());
                if c.horizon.is_none() && (d > HORIZON_DEVIATION || r.terminated != s.terminated) {
                    c.horizon = Some(k);
                }
                if r.terminated || r.truncated {
                    twin = None;
                }
            }
            c.contact_steps += env.take_contact_steps();
            c.actions = k;
            let want = f(&row[1]);
            if c.horizon.is_none() {
                c.reward = c.reward.max((s.reward - want).abs());
            }
            c.return_softrod += s.reward;
            c.return_original += want;
            // The proximity bonuses (0.5 within 0.1 m, 2 within 0.05 m) the original paid.
            c.bonus_actions += usize::from(want + s.tip_target_distance.powi(2) > 0.25);
            let done = row[2] == "1";
            if s.terminated || s.truncated || done {
                c.ends_alike = s.truncated && done && k + 1 == rows.len() && k as u64 == env.config().episode_actions();
            }
            s.obs
        };
        if row.get(3).is_some_and(|v| !v.is_empty()) {
            let d = dev(&env.simulation().tip(), &row[3..6].iter().map(f).collect::<Vec<_>>());
            if c.horizon.is_none() {
                c.tip = c.tip.max(d);
            } else {
                c.tip_after = c.tip_after.max(d);
            }
            c.target = c.target.max(dev(&env.target().position, &row[6..9].iter().map(f).collect::<Vec<_>>()));
        }
        if row.len() > 9 && !row[9].is_empty() && c.horizon.is_none() {
            // The tip's speed and unit velocity (after the node positions) as the vector they
            // make (a direction is ill-conditioned where the tip is nearly at rest); the rest
            // entry by entry.
            let want: Vec<f64> = row[9..].iter().map(f).collect();
            let at = 3 * (env.config().n_elements / (env.config().n_elements / 10).max(1) + 1);
            let velocity = |o: &[f64]| [o[at] * o[at + 1], o[at] * o[at + 2], o[at] * o[at + 3]];
            c.velocity = c.velocity.max(dev(&velocity(&obs), &velocity(&want)));
            let others = |o: &[f64]| o.iter().enumerate().filter(|(i, _)| !(at..at + 4).contains(i)).map(|(_, v)| *v).collect::<Vec<_>>();
            c.obs = c.obs.max(dev(&others(&obs), &others(&want)));
        }
    }
    c
}

fn rows_of(meta: &Value, name: &str) -> u64 {
    meta[name]["rows"].as_u64().unwrap()
}

fn case_of(meta: &Value, name: &str) -> OriginalCase {
    match meta[name]["case"].as_u64() {
        Some(1) => OriginalCase::Tracking,
        Some(2) => OriginalCase::Reaching,
        Some(3) => OriginalCase::StructuredObstacles,
        Some(4) => OriginalCase::RandomObstacles,
        c => panic!("{name}: case {c:?}"),
    }
}

/// The episodes (generate.py's EPISODES), with tolerances from the 1e-8 m:
/// - tip and target within 1e-8 m at every 10th action;
/// - the observation within 1e-8: positions in metres, the target's speed and direction (exact
///   in both), case 2's quaternion entries (a rotation of the 0.1 m last element by 1e-8 rad
///   moves its end by 1e-9 m); the tip velocity, as the vector its speed and direction make,
///   within 1e-8 m over one action's time (7.1e-6 m/s);
/// - case 3 up to its predictability horizon: the contact amplifies round-off (the 0.1 kernel's
///   normal force switches on and off with the gap), so softrod's own run with dt one ulp longer
///   parts from it; the comparison stops where that twin's tip has moved 1e-13 m (1e-5 of the
///   tolerance: room for the implementations' own round-off, larger than one ulp of dt), and
///   after it the deviations are reported, not checked;
/// - rewards within 4e-8 (-d^2 moves by 2 d delta_d, d < 2 m; case 2's orientation terms by at
///   most 4 delta_o, delta_o <= 2 |delta_q| ~ 2e-8 at the tolerance); a bonus paid by one run
///   only would differ by 0.5 or more;
/// - truncated after 7142 actions, both.
pub fn original_episodes() -> Section {
    let mut s = Section::new("elastica_original", "Elastica cases 1-4, original code (Elastica-RL-control on PyElastica 0.1.0.post5)");
    let text = std::fs::read_to_string(data("episodes.json")).unwrap();
    let meta: Value = serde_json::from_str(&text).unwrap();
    for name in ["case1_uniform", "case1_walk", "case2_uniform", "case2_walk", "case3_walk", "case3_push", "case4_walk", "case4_push", "case3_walk_knots"] {
        let c = compare(name, &meta);
        if let Some(h) = c.horizon {
            s.note(format!("{name}: softrod's one-ulp twin passes {HORIZON_DEVIATION:e} m at action {h} of {}: compared up to there; after it the tip deviates by up to {:.2e} m (the twin by a similar amount: round-off amplified by the contact), and the returns are {:.1} (softrod) and {:.1} (original)", c.actions, c.tip_after, c.return_softrod, c.return_original));
            // Coverage, not a tolerance: at least 50 actions (700 steps, 0.07 s) compared.
            s.check(Check::at_least(&format!("{name}: actions compared before round-off alone parts the runs"), h as f64, 50.0));
            if let Some(e) = c.softrod_ended {
                s.note(format!("{name}: past the horizon softrod's run blew up at action {e} (the original's went on): chaos decides it there, as softrod's own twins show (docs/elastica_benchmark.md)"));
            }
        }
        if let Some(touched) = meta[name]["touched"].as_bool() {
            // The original's arm came within the two radii of a cylinder's axis: softrod's
            // contact must have acted too.
            s.check(Check::holds(&format!("{name}: the arm touched a cylinder in both runs ({} contact steps in softrod)", c.contact_steps), touched && c.contact_steps > 0, true));
        }
        s.check(Check::at_most(&format!("{name}: max |tip - tip_orig| (m), every 10th of {} actions", c.actions), c.tip, POSITION_TOLERANCE));
        s.check(Check::at_most(&format!("{name}: max |target - target_orig| (m)"), c.target, POSITION_TOLERANCE));
        s.check(Check::at_most(&format!("{name}: max |obs - obs_orig| but the tip velocity, every 50th action"), c.obs, POSITION_TOLERANCE));
        // 1e-8 m over one action's time.
        let cfg = OriginalConfig::of(case_of(&meta, name));
        s.check(Check::at_most(&format!("{name}: max |v_tip - v_tip_orig| in the observation (m/s)"), c.velocity, POSITION_TOLERANCE / (cfg.steps_per_action as f64 * cfg.dt)));
        s.check(Check::at_most(&format!("{name}: max |reward - reward_orig| (m^2), every action"), c.reward, 4.0 * POSITION_TOLERANCE));
        if c.horizon.is_none() {
            s.check(Check::holds(&format!("{name}: both truncated after the episode's {} actions", c.actions), c.ends_alike, true));
        } else {
            let original = rows_of(&meta, name) - 1;
            let full = OriginalConfig::of(case_of(&meta, name)).episode_actions();
            s.note(format!("{name}: the original's episode ends after {original} actions{}, softrod's after {}", if original < full { " (a blow-up)" } else { "" }, c.softrod_ended.unwrap_or(c.actions)));
        }
        s.note(format!("{name}: the original paid a bonus on {} of {} actions", c.bonus_actions, c.actions));
    }
    s
}
