//! The Elastica RL benchmark's arm against its Gymnasium port (gym-softrobot 0.3.0 on PyElastica
//! 1.0; `reference/elastica_arm/generate.py` made the data): the muscle torque field, and whole
//! episodes of the tracking and reaching cases under recorded action sequences, compared action
//! by action (observation, reward, termination, tip).

use crate::{reference_dir, Check, Section};
use serde_json::Value;
use softrod::arm::{ArmEnv, ArmTask, Cylinder, MuscleAxis, MuscleTorques, TrackingPath};

/// The bound on the tip: 1e-8 m = 1e-5 mm (the port's length unit).
pub const TIP_TOLERANCE_MM: f64 = 1e-5;
/// Observations: 1e-8 m of position over L = 1 m ([`port_episodes`]).
pub const OBS_TOLERANCE: f64 = 1e-8;
/// Rewards: 2 d 1e-8 m with d < 2 m, plus the orientation term's 2e-8 ([`port_episodes`]).
pub const REWARD_TOLERANCE: f64 = 5e-8;

fn data(name: &str) -> std::path::PathBuf {
    reference_dir().join("elastica_arm/data").join(name)
}

fn num(v: &Value) -> f64 {
    match v {
        Value::String(s) => s.parse().unwrap_or_else(|_| panic!("not a number: {s}")),
        Value::Number(n) => n.as_f64().unwrap(),
        _ => panic!("not a number: {v}"),
    }
}

fn nums(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(num).collect()
}

/// The torque field for given control points and element lengths, against the port's class
/// applied to the same lengths. Both build the not-a-knot cubic through the same points (SciPy
/// by B-splines and a banded solve, softrod by second derivatives): they differ by round-off,
/// a few ulps of the largest torque.
pub fn muscle_torques() -> Section {
    let mut s = Section::new("elastica_arm_torques", "Elastica arm: the muscle torque field against gym-softrobot 0.3.0");
    let text = std::fs::read_to_string(data("muscle_torques.json")).unwrap();
    let cases: Vec<Value> = serde_json::from_str(&text).unwrap();
    for case in &cases {
        let points = nums(&case["points"]);
        let lengths = nums(&case["lengths"]);
        let scale = num(&case["scale"]);
        let total: f64 = lengths.iter().sum();
        for (name, axis) in [("normal", MuscleAxis::Normal), ("binormal", MuscleAxis::Binormal), ("tangent", MuscleAxis::Twist)] {
            let want = nums(&case["torques"][name]);
            let got = MuscleTorques::new(axis, 1000.0, &points, scale).unwrap().magnitudes_at(&lengths);
            let peak = want.iter().fold(0.0f64, |m, t| m.max(t.abs()));
            let dev = got.iter().zip(&want).fold(0.0f64, |m, (g, w)| m.max((g - w).abs()));
            // 64 ulps of the peak: the two solves' and evaluations' round-off, with margin.
            s.check(Check::at_most(&format!("p = {}, n = {}, {name}: max |tau - tau_port| / max |tau_port|", points.len(), lengths.len()), dev / peak, 64.0 * f64::EPSILON));
        }
        s.note(format!("p = {} control points on {} elements, arc length to {total:.1} mm (the spline extrapolated past L = 1000)", points.len(), lengths.len()));
    }
    s
}

/// The recorded episodes (validation/reference/elastica_arm/generate.py's EPISODES).
/// `obstacle_random_push` is run twice by the port: as it is, and with PyElastica's rod-cylinder
/// AABB pruning off (`_unpruned`); softrod is held to the second ([`pyelastica_pruning_skips_contact`]).
pub const EPISODES: [&str; 9] = [
    "tracking_uniform",
    "tracking_walk",
    "tracking_blowup",
    "reach_uniform",
    "reach_walk",
    "obstacle_walk",
    "obstacle_push",
    "obstacle_random_walk",
    "obstacle_random_push_unpruned",
];

/// One recorded episode of the port.
struct Recorded {
    name: String,
    task: ArmTask,
    seed: u64,
    path: Option<TrackingPath>,
    cylinders: Option<Vec<Cylinder>>,
    /// The port's arm came within the two radii of a cylinder's axis (obstacle cases).
    touched: Option<bool>,
    rows: Vec<Row>,
}

struct Row {
    action: Vec<f64>,
    reward: f64,
    terminated: bool,
    truncated: bool,
    obs: Vec<f64>,
    tip: [f64; 3],
}

fn read_episode(name: &str, meta: &Value) -> Recorded {
    let m = &meta[name];
    let env = m["env"].as_str().unwrap();
    let task = match env {
        "ElasticaArmTracking-v0" => ArmTask::Tracking,
        "ElasticaArmReach-v0" => ArmTask::reach(),
        "ElasticaArmObstacle-v0" => ArmTask::StructuredObstacles,
        "ElasticaArmObstacleRandom-v0" => ArmTask::RandomObstacles,
        _ => panic!("unknown env {env}"),
    };
    let cfg = task.port_config();
    let v3 = |v: &Value| {
        let x = nums(v);
        [x[0], x[1], x[2]]
    };
    let cylinders = m.get("cylinders").map(|cs| {
        cs.as_array().unwrap().iter().map(|c| Cylinder { start: v3(&c["start"]), direction: v3(&c["direction"]), length: num(&c["length"]), radius: num(&c["radius"]) }).collect()
    });
    let path = m.get("path").map(|p| {
        let f = p["frequencies"].as_array().unwrap().iter().map(nums).collect::<Vec<_>>();
        let signs = nums(&p["signs"]);
        TrackingPath::new(num(&p["offset"]), [[f[0][0], f[0][1], f[0][2]], [f[1][0], f[1][1], f[1][2]], [f[2][0], f[2][1], f[2][2]]], [signs[0], signs[1], signs[2]], cfg.final_time, cfg.dt)
    });
    let file = data(&format!("{name}.csv"));
    let text = softrod::io::read_text_or_gz(&file).unwrap();
    let records = softrod::io::csv_records(&text, &file.display().to_string()).unwrap();
    let header = &records[0].1;
    let na = header.iter().filter(|h| h.starts_with('a')).count();
    let no = header.iter().filter(|h| h.starts_with('o')).count();
    let f = |s: &str| if s.is_empty() { f64::NAN } else { s.parse::<f64>().unwrap() };
    let rows = records[1..]
        .iter()
        .map(|(_, c)| {
            let obs0 = 1 + na + 3;
            Row {
                action: c[1..=na].iter().map(|s| f(s)).collect(),
                reward: f(&c[1 + na]),
                terminated: c[2 + na] == "1",
                truncated: c[3 + na] == "1",
                obs: c[obs0..obs0 + no].iter().map(|s| f(s)).collect(),
                tip: [f(&c[obs0 + no]), f(&c[obs0 + no + 1]), f(&c[obs0 + no + 2])],
            }
        })
        .collect();
    Recorded { name: name.into(), task, seed: m["seed"].as_u64().unwrap(), path, cylinders, touched: m.get("touched").and_then(Value::as_bool), rows }
}

/// What an episode's comparison measured.
pub struct Comparison {
    pub name: String,
    pub steps: usize,
    pub port_steps: usize,
    /// Largest tip deviation over the compared actions (mm).
    pub tip: f64,
    /// Largest observation deviation, the reward's, relative to their scales.
    pub obs: f64,
    pub reward: f64,
    pub ends_alike: bool,
    /// Simulation steps with a cylinder touched (softrod's contact).
    pub contact_steps: u64,
    /// Compared actions (all of them unless the run blew up: then those before the last 20).
    pub compared: usize,
}

fn compare(rec: &Recorded) -> Comparison {
    let mut env = ArmEnv::new(rec.task.clone()).unwrap();
    let obs0 = match (&rec.path, &rec.cylinders) {
        (Some(p), _) => env.reset_with_path(p.clone()).unwrap(),
        (None, Some(c)) => env.reset_with_cylinders(c.clone()).unwrap(),
        (None, None) => env.reset(Some(rec.seed)),
    };
    let port_steps = rec.rows.len() - 1;
    let blew_up = rec.rows.last().unwrap().terminated;
    // Near a blow-up the two runs part (the instability amplifies round-off): compare up to 20
    // actions before the port's NaN.
    let compared = if blew_up { port_steps.saturating_sub(20) } else { port_steps };
    let dev = |a: &[f64], b: &[f64]| a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    let mut c = Comparison { name: rec.name.clone(), steps: 0, port_steps, tip: 0.0, obs: dev(&obs0, &rec.rows[0].obs), reward: 0.0, ends_alike: false, compared, contact_steps: 0 };
    for (k, row) in rec.rows.iter().enumerate().skip(1) {
        let s = env.step(&row.action).unwrap();
        c.steps = k;
        c.contact_steps += env.take_contact_steps();
        if k <= compared {
            let tip = env.simulation().tip();
            c.tip = c.tip.max(dev(&tip, &row.tip));
            c.obs = c.obs.max(dev(&s.obs, &row.obs));
            c.reward = c.reward.max((s.reward - row.reward).abs());
        }
        if s.terminated || s.truncated {
            c.ends_alike = if blew_up { s.terminated && k + 5 >= port_steps && k <= port_steps } else { s.truncated == row.truncated && k == port_steps && !s.terminated };
            break;
        }
    }
    c
}

/// Every recorded episode replayed in softrod's env, with tolerances from the bound on
/// the tip, 1e-8 m at every action:
/// - observations within 1e-8: they are lengths over L = 1 m (tip), metres (target) and
///   curvatures times L / 2 pi, so 1e-8 m of position is 1e-8 of observation;
/// - rewards within 5e-8 m^2: -d^2 moves by 2 d delta_d <= 4e-8 with d < 2 m, and the reaching
///   case's 0.5 (1 - c^2)^2 by at most 2 |delta_c| (a quaternion entry's deviation, <= 1e-8);
/// - the same end: truncated after 500 actions, or a blow-up terminated within 5 actions of
///   the port's NaN (not later).
pub fn port_episodes() -> Section {
    let mut s = Section::new("elastica_arm_port", "Elastica arm: episodes against gym-softrobot 0.3.0 (cases 1-4)");
    let meta: Value = serde_json::from_str(&std::fs::read_to_string(data("episodes.json")).unwrap()).unwrap();
    s.note(format!("Reference: {}", meta["versions"]));
    for name in EPISODES {
        let rec = read_episode(name, &meta);
        let c = compare(&rec);
        s.check(Check::at_most(&format!("{name}: max tip deviation over {} actions (mm)", c.compared), c.tip, TIP_TOLERANCE_MM));
        s.check(Check::at_most(&format!("{name}: max observation deviation"), c.obs, OBS_TOLERANCE));
        s.check(Check::at_most(&format!("{name}: max reward deviation (m^2)"), c.reward, REWARD_TOLERANCE));
        s.check(Check::holds(&format!("{name}: ends as the port's episode ({} actions, port {})", c.steps, c.port_steps), c.ends_alike, true));
        if let Some(touched) = rec.touched {
            // The port's flag is node based (a node within the two radii of an axis), softrod
            // counts element overlaps: a touch the port saw must be one softrod felt.
            if touched {
                s.check(Check::at_least(&format!("{name}: simulation steps with a cylinder touched"), c.contact_steps as f64, 1.0));
            }
        }
        s.note(format!("{name}: {} actions (port {}), compared {}, tip {:.2e} mm, obs {:.2e}, reward {:.2e}, contact in {} of {} simulation steps", c.steps, c.port_steps, c.compared, c.tip, c.obs, c.reward, c.contact_steps, c.steps * 50));
    }
    s
}


/// PyElastica 1.0's broad phase for rod-cylinder contact bounds a cylinder by |Q^T (r, r, L/2)|
/// per axis, the absolute value of a signed sum, where a box holding the cylinder needs
/// sum_j |Q_ji| dims_j: for a tilted cylinder (case 4's) the box is too small and overlapping
/// elements get no contact force. softrod prunes only what cannot touch, so it follows the
/// model, which the port run without its prune gives (`obstacle_random_push_unpruned`, checked
/// within the tolerances by [`port_episodes`]). Here: the port as it is parts from both by far
/// more than round-off, and from softrod as from its own unpruned run.
pub fn pyelastica_pruning_skips_contact() -> Section {
    let mut s = Section::new("elastica_arm_pruning", "Elastica arm: PyElastica's rod-cylinder pruning skips contacts on tilted cylinders");
    let meta: Value = serde_json::from_str(&std::fs::read_to_string(data("episodes.json")).unwrap()).unwrap();
    let pruned = read_episode("obstacle_random_push", &meta);
    let unpruned = read_episode("obstacle_random_push_unpruned", &meta);
    let port_gap = pruned.rows.iter().zip(&unpruned.rows).fold(0.0f64, |m, (a, b)| m.max((0..3).map(|i| (a.tip[i] - b.tip[i]).abs()).fold(0.0, f64::max)));
    let c = compare(&pruned);
    s.check(Check::at_least("port with its pruning against the port without: max tip deviation (mm)", port_gap, 1e3 * TIP_TOLERANCE_MM));
    s.check(Check::at_least("softrod against the port with its pruning: max tip deviation (mm)", c.tip, 1e3 * TIP_TOLERANCE_MM));
    s.note(format!(
        "Case 4, seed 5, the arm pressed into the nest: the port's run with and without its AABB prune part by up to {port_gap:.3} mm at the tip; \
         softrod parts from the pruned run by {:.3} mm and follows the unpruned one within the 1e-5 mm bound.",
        c.tip
    ));
    s
}
