//! The RL environment against the thesis MDP (docs/model.md, "The environment", issue 4).

use softrod::env::reward::{Reward, RewardScenario};
use softrod::env::spaces::{self, ActionError};
use softrod::env::{node_indices, Env, Observation, StepError, StepResult, TargetSource, VecEnv, OBS_DIM};
use softrod::vec3::{norm, sub, V3};
use softrod::{Config, Error};

const THESIS_YAML: &str = include_str!("../../configs/thesis.yaml");
const REFERENCE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/validation/reference/shared/exp4_single_action_thesis.csv");

fn config(overrides: &[&str]) -> Config {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Config::from_yaml_with_overrides(THESIS_YAML, "thesis.yaml", &o).unwrap()
}

fn env(overrides: &[&str]) -> Env {
    let mut e = Env::new(&config(overrides)).unwrap();
    e.reset(Some(0));
    e
}

fn temp(name: &str) -> String {
    std::env::temp_dir().join(format!("softrod-env-{}-{name}", std::process::id())).to_string_lossy().into_owned()
}

/// Every number of a step result as bits (f64 == is not bit identity: -0.0 == 0.0, NaN != NaN).
fn bits(r: &StepResult) -> Vec<u64> {
    let i = &r.info;
    let mut b: Vec<u64> = r.obs.iter().map(|x| x.to_bits()).collect();
    b.extend([r.reward.to_bits(), r.terminated as u64, r.truncated as u64, i.tip_error.to_bits(), i.tip_acceleration.to_bits()]);
    b.extend(i.tip.iter().chain(&i.target).chain(i.forces()).map(|x| x.to_bits()));
    b.extend([i.time.to_bits(), i.sim_steps, i.episode_step, i.bonus as u64, i.blowup.is_some() as u64]);
    if let Some(f) = &i.final_observation {
        b.extend(f.iter().map(|x| x.to_bits()));
    }
    b
}

fn assert_observation_of(env: &Env, obs: &Observation) {
    let rod = &env.simulation().rod;
    for (k, &j) in env.node_indices().iter().enumerate() {
        assert_eq!(&obs[3 * k..3 * k + 3], &rod.position.get(j), "node {j}");
    }
    assert_eq!(&obs[33..36], &env.target());
    let v = rod.tip_velocity();
    let speed = norm(v);
    assert_eq!(obs[36], speed);
    if speed == 0.0 {
        assert_eq!(&obs[37..40], &[0.0; 3]);
    } else {
        for c in 0..3 {
            assert!((obs[37 + c] - v[c] / speed).abs() <= 1e-16, "{c}");
        }
        assert!((norm([obs[37], obs[38], obs[39]]) - 1.0).abs() < 1e-15);
    }
}

#[test]
fn observation_has_40_values_in_the_documented_order() {
    let mut e = Env::new(&Config::thesis()).unwrap();
    let (obs, info) = e.reset(Some(0));
    assert_eq!(obs.len(), 40);
    assert_eq!(OBS_DIM, 40);
    assert_observation_of(&e, &obs);
    // At rest: node i n / 10 sits at z = 0.01 i; the target follows; speed 0, direction zeros.
    for i in 0..11 {
        assert_eq!(obs[3 * i], 0.0);
        assert_eq!(obs[3 * i + 1], 0.0);
        assert!((obs[3 * i + 2] - 0.01 * i as f64).abs() < 1e-15, "node {i}: {}", obs[3 * i + 2]);
    }
    assert_eq!(&obs[33..36], &[0.0592, 0.0, 0.0783]);
    assert_eq!(&obs[36..40], &[0.0; 4]);
    assert_eq!(info.tip_error, norm(sub([0.0592, 0.0, 0.0783], e.simulation().tip())));

    let r = e.step(&[0, 0, 1, 0]).unwrap();
    assert_observation_of(&e, &r.obs);
    assert!(r.obs[36] > 0.0, "the tip moves after raising F3");
    assert!(r.obs[30] > 0.0 && r.obs[37] > 0.0, "F3 bends the tip toward +x: {:?}", &r.obs[30..40]);
    assert!(e.observation_space().contains(&r.obs));
}

#[test]
fn observation_extras_append_forces_over_max_and_progress_after_the_thesis_values() {
    let mut plain = env(&[]);
    let mut rich = env(&["env.observation.forces=true", "env.observation.time=true"]);
    assert_eq!((plain.obs_dim(), rich.obs_dim()), (40, 45));
    assert_eq!(rich.observation_space().shape(), [45]);
    let (o0, _) = rich.reset(Some(0));
    assert_eq!(&o0[40..], &[0.0; 5], "zero forces and progress 0 at reset");
    plain.reset(Some(0));
    let max = rich.simulation().actuation.max_force;
    let actions = [[1u8, 0, 1, 0], [1, 0, 1, 0], [2, 1, 0, 0], [0, 0, 0, 1]];
    for (k, a) in actions.iter().enumerate() {
        let p = plain.step(a).unwrap();
        let r = rich.step(a).unwrap();
        let thesis: Vec<u64> = r.obs[..40].iter().map(|x| x.to_bits()).collect();
        assert_eq!(thesis, p.obs.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), "the extras leave the thesis values alone");
        let f = r.info.forces();
        for i in 0..4 {
            assert_eq!(r.obs[40 + i], f[i] / max, "force {i}, step {k}");
        }
        assert_eq!(r.obs[44], (k + 1) as f64 / 60.0);
        assert!(rich.observation_space().contains(&r.obs));
        assert!(!plain.observation_space().contains(&r.obs), "a 45-value observation is not in the 40-value space");
    }
    // After one increase and one decrease F1 is back to 0.01 N; F3 stays at 0.02 N, F4 at 0.01 N.
    assert!((rich.simulation().actuation.forces()[0] - 0.01).abs() < 1e-12);
    // Forces alone: 44 values, the time left out.
    assert_eq!(env(&["env.observation.forces=true"]).obs_dim(), 44);
    assert_eq!(env(&["env.observation.time=true"]).obs_dim(), 41);
    let bad = Config::from_yaml_with_overrides(THESIS_YAML, "t", &["env.observation.velocity=true".to_string()]);
    assert!(bad.unwrap_err().to_string().contains("velocity"));
}

#[test]
fn node_indices_for_30_40_and_50_elements() {
    let expect = |n: usize| -> [usize; 11] { std::array::from_fn(|i| i * n / 10) };
    assert_eq!(node_indices(30), [0, 3, 6, 9, 12, 15, 18, 21, 24, 27, 30]);
    assert_eq!(node_indices(40), [0, 4, 8, 12, 16, 20, 24, 28, 32, 36, 40]);
    assert_eq!(node_indices(50), [0, 5, 10, 15, 20, 25, 30, 35, 40, 45, 50]);
    for n in [30usize, 40, 50] {
        let e = env(&[&format!("rod.n_elements={n}")]);
        assert_eq!(*e.node_indices(), expect(n));
        let mut obs = softrod::env::Observation::zeros(OBS_DIM);
        softrod::env::observation::observe(&e.simulation().rod, e.node_indices(), e.target(), &mut obs);
        assert_observation_of(&e, &obs);
        // Equidistant: node i n / 10 is at z = 0.01 i whatever n.
        for i in 0..11 {
            assert!((obs[3 * i + 2] - 0.01 * i as f64).abs() < 1e-15, "n = {n}, node {i}");
        }
    }
}

#[test]
fn action_coding_is_keep_increase_decrease() {
    assert_eq!(spaces::command(0), Some(0));
    assert_eq!(spaces::command(1), Some(1));
    assert_eq!(spaces::command(2), Some(-1));
    assert_eq!(spaces::command(3), None);
    let mut u = [9i8; 4];
    spaces::decode(&[0, 1, 2, 1], &mut u).unwrap();
    assert_eq!(u, [0, 1, -1, 1]);

    let mut e = Env::new(&Config::thesis()).unwrap();
    assert_eq!(e.step(&[0, 0, 0, 0]).unwrap_err(), StepError::NeedsReset);
    e.reset(None);
    assert_eq!(e.action_space().nvec, vec![3, 3, 3, 3]);
    assert_eq!(
        e.step(&[0, 0, 3, 0]).unwrap_err(),
        StepError::Action(ActionError::Value { index: 2, value: 3, nvec: 3 })
    );
    assert_eq!(e.step(&[0, 0, 0]).unwrap_err(), StepError::Action(ActionError::Length { got: 3, expected: 4 }));
    assert!(e.step(&[0, 0, 0, 9]).unwrap_err().to_string().contains("a4 = 9"));
    assert_eq!(e.simulation().steps, 0, "a refused action does not move the simulation");
}

/// F <- clamp(F + u 1e-5, 0, 0.6) once per simulation step, 1000 steps per control step.
fn control_step_model(f: &mut f64, u: i8) {
    for _ in 0..1000 {
        *f = (*f + f64::from(u) * 1e-5).clamp(0.0, 0.6);
    }
}

#[test]
fn forces_change_by_a_hundredth_per_control_step_and_clamp_to_0_and_0p6() {
    let mut e = env(&["env.max_episode_steps=62"]);
    let mut model = [0.0f64; 4];
    for t in 0..62 {
        // F1 = F2 rise together (no bending) past 0.6 N; F3 rises twice then falls past 0; F4 falls from 0.
        let action = [1u8, 1, if t < 2 { 1 } else { 2 }, 2];
        let r = e.step(&action).unwrap();
        for j in 0..4 {
            control_step_model(&mut model[j], spaces::command(action[j]).unwrap());
        }
        assert_eq!(r.info.forces(), &model, "control step {}", t + 1);
        if t == 0 {
            assert!((r.info.forces()[0] - 0.01).abs() < 1e-15, "{}", r.info.forces()[0]);
        }
        assert!(!r.terminated);
    }
    assert_eq!(model, [0.6, 0.6, 0.0, 0.0], "clamped exactly at both ends");
}

#[test]
fn rewards_match_hand_computed_values() {
    let s1 = Reward::thesis(RewardScenario::Distance);
    let s2 = Reward::thesis(RewardScenario::Progress);
    let s3 = Reward::thesis(RewardScenario::SettleBonus);
    // Eq. 4.1: -d.
    assert_eq!(s1.evaluate(0.0125, 0.02, 0.06, 0.001).reward, -0.0125);
    // Eq. 4.2: -d + (d_prev - d) = -0.0125 + 0.0075.
    assert!((s2.evaluate(0.0125, 0.02, 0.06, 0.001).reward - (-0.005)).abs() < 1e-16);
    assert!((s2.evaluate(0.03, 0.02, 0.06, 0.0).reward - (-0.04)).abs() < 1e-16);
    // Eq. 4.3 inside the ball: -0.001 + ((0.06 - 0.001) - 0.1 * 0.002) = 0.0578.
    let t = s3.evaluate(0.001, 0.02, 0.06, 0.002);
    assert!(t.bonus && (t.reward - 0.0578).abs() < 1e-16, "{t:?}");
    // Eq. 4.3 outside: -d.
    let t = s3.evaluate(0.05, 0.02, 0.06, 0.0);
    assert!(!t.bonus && t.reward == -0.05);
}

#[test]
fn scenario_3_bonus_switches_on_only_inside_1p3_mm_with_small_acceleration() {
    let s3 = Reward::thesis(RewardScenario::SettleBonus);
    let (r, a) = (1.3e-3f64, 0.0035f64);
    assert!(s3.evaluate(r, 0.0, 0.05, 0.0).bonus, "d = 1.3 mm is inside");
    assert!(!s3.evaluate(r.next_up(), 0.0, 0.05, 0.0).bonus, "just outside");
    assert_eq!(s3.evaluate(r.next_up(), 0.0, 0.05, 0.0).reward, -r.next_up());
    assert!(s3.evaluate(1e-3, 0.0, 0.05, a.next_down()).bonus);
    assert!(!s3.evaluate(1e-3, 0.0, 0.05, a).bonus, "|a_tip| = 0.0035 is not < 0.0035");
    assert_eq!(s3.evaluate(1e-3, 0.0, 0.05, a).reward, -1e-3);

    // In the environment: a target 1.2 mm beside the resting tip earns the bonus while the rod
    // rests; 1.4 mm does not; a pure axial pull keeps d < 1.3 mm but the tip then oscillates
    // with |a_tip| >> 0.0035 m/s^2, and the bonus is off.
    let rest = Env::new(&Config::thesis()).unwrap().simulation().tip();
    let target = |dy: f64| format!("env.target.position=[{}, {}, {}]", rest[0], rest[1] + dy, rest[2]);
    let mut e = env(&[&target(-1.2e-3)]);
    let r = e.step(&[0, 0, 0, 0]).unwrap();
    let (d, a, d0) = (r.info.tip_error, r.info.tip_acceleration, e.initial_distance());
    assert!(d <= 1.3e-3 && a < 0.0035 && r.info.bonus, "d = {d}, a = {a}");
    assert_eq!(r.reward, -d + ((d0 - d) - 0.1 * a));

    let mut e = env(&[&target(-1.4e-3)]);
    let r = e.step(&[0, 0, 0, 0]).unwrap();
    assert!(r.info.tip_error > 1.3e-3 && !r.info.bonus && r.reward == -r.info.tip_error);

    let mut e = env(&[&target(-1.2e-3)]);
    let r = e.step(&[1, 1, 1, 1]).unwrap();
    let (d, a) = (r.info.tip_error, r.info.tip_acceleration);
    assert!(d <= 1.3e-3 && a >= 0.0035 && !r.info.bonus, "d = {d}, a = {a}");
    assert_eq!(r.reward, -d);
}

#[test]
fn rewards_in_the_environment_use_d_after_d_before_and_d0() {
    for scenario in [1, 2, 3] {
        let mut e = env(&[&format!("env.reward.scenario={scenario}")]);
        let mut d_prev = e.initial_distance();
        for action in [[0u8, 0, 1, 0], [1, 0, 1, 0], [0, 0, 0, 0]] {
            let r = e.step(&action).unwrap();
            let d = r.info.tip_error;
            assert_eq!(d, norm(sub(e.target(), e.simulation().tip())));
            let expected = if scenario == 2 { -d + (d_prev - d) } else { -d };
            assert_eq!(r.reward, expected, "scenario {scenario}");
            d_prev = d;
        }
    }
}

#[test]
fn single_action_episode_ends_at_the_pyelastica_tip() {
    let reference = softrod::io::Trajectory::read(REFERENCE).unwrap();
    let col = |c: &str| reference.column(c).unwrap();
    let (step, x, y, z) = (col("step"), col("x"), col("y"), col("z"));
    let mut e = env(&[]);
    let mut last = None;
    for k in 1..=60u64 {
        let r = e.step(if k == 1 { &[0, 0, 1, 0] } else { &[0, 0, 0, 0] }).unwrap();
        assert_eq!(r.truncated, k == 60);
        assert!(!r.terminated);
        let row = reference.rows.iter().find(|row| row[step] == (1000 * k) as f64).unwrap();
        for (c, col) in [x, y, z].into_iter().enumerate() {
            // The reference is printed to 9 significant digits.
            assert!((r.info.tip[c] - row[col]).abs() < 1e-8, "control step {k}, axis {c}: {} vs {}", r.info.tip[c], row[col]);
        }
        last = Some(r);
    }
    let r = last.unwrap();
    assert_eq!(r.info.sim_steps, 60_000);
    assert!((r.info.tip[0] - 9.259918049e-04).abs() < 1e-8 && r.info.tip[1] == 0.0);
    assert!((r.info.tip[2] - 1.000735360e-01).abs() < 1e-8);
    assert!((r.info.time - 10.0).abs() < 1e-9);
    assert_eq!(e.step(&[0, 0, 0, 0]).unwrap_err(), StepError::NeedsReset);
}

#[test]
fn unstable_configuration_terminates_with_the_penalty_and_a_reason() {
    for (overrides, penalty) in [
        (vec!["time.dt_factor=0.2"], -500.0),
        (vec!["time.dt_factor=0.2", "env.reward.scenario=1", "env.reward.blowup_penalty=-123.5"], -123.5),
    ] {
        let mut e = env(&overrides);
        let (obs0, _) = e.reset(Some(0));
        let r = e.step(&[0, 0, 1, 0]).unwrap();
        assert!(r.terminated && !r.truncated, "{r:?}");
        assert_eq!(r.reward, penalty);
        let reason = r.info.blowup.as_deref().unwrap();
        assert!(reason.contains("blow-up") && reason.contains("node"), "{reason}");
        assert_eq!(r.obs, obs0, "the observation is the last finite one");
        assert!(r.info.sim_steps < 1000, "it blew up within the first control step");
        assert_eq!(e.step(&[0, 0, 0, 0]).unwrap_err(), StepError::NeedsReset);
        e.reset(None);
        assert!(e.step(&[0, 0, 0, 0]).unwrap().terminated, "a reset starts a new episode");
    }
}

#[test]
fn reset_restores_the_initial_state() {
    let mut e = Env::new(&Config::thesis()).unwrap();
    let (obs0, info0) = e.reset(Some(3));
    for _ in 0..3 {
        e.step(&[1, 0, 1, 0]).unwrap();
    }
    assert!(e.simulation().time > 0.0);
    let (obs, info) = e.reset(Some(3));
    let bits = |o: &softrod::env::Observation| o.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&obs), bits(&obs0));
    assert_eq!(info, info0);
    assert_eq!((e.simulation().steps, e.simulation().time, e.episode_step()), (0, 0.0, 0));
    assert_eq!(e.simulation().actuation.forces(), &[0.0; 4]);
    assert_eq!(e.simulation().rod.velocity, Env::new(&Config::thesis()).unwrap().simulation().rod.velocity);
}

#[test]
fn spaces_describe_the_thesis_mdp() {
    let e = env(&[]);
    assert_eq!(e.action_space().shape(), [4]);
    let o = e.observation_space();
    assert_eq!(o.shape(), [40]);
    // Positions within 10 L = 1 m of the base (the blow-up bound), speed >= 0, direction in [-1, 1].
    assert!(o.low[..36].iter().all(|&l| l == -1.0) && o.high[..36].iter().all(|&h| h == 1.0));
    assert_eq!((o.low[36], o.high[36]), (0.0, f64::INFINITY));
    assert!(o.low[37..].iter().all(|&l| l == -1.0) && o.high[37..].iter().all(|&h| h == 1.0));
    let three = env(&["actuation.layout=three_chamber"]);
    assert_eq!(three.action_space().nvec, vec![3, 3, 3]);
}

/// The goal encoding: 4 more values, (0.01 N k_i - F_i) / F_max with k the encoder's lattice
/// vector; at a table tip k is that row's vector, so following the encoding's sign from rest
/// plays the row's ramp plan and ends on the target (to the table's rounding).
#[test]
fn goal_lattice_encoding_is_the_force_step_left_and_following_it_reaches_a_table_tip() {
    let table = softrod::lattice::table::load_default().unwrap();
    let row = table[12_345];
    let target = format!("env.target.position=[{}, {}, {}]", row.tip[0], row.tip[1], row.tip[2]);
    let all = ["env.observation.forces=true", "env.observation.time=true", "env.observation.error=true", "env.observation.goal_lattice=true"];
    let mut o: Vec<&str> = all.to_vec();
    o.push(&target);
    let mut e = Env::new(&config(&o)).unwrap();
    assert_eq!(e.obs_dim(), 52);
    assert_eq!(e.goal_offset(), Some(48));
    let (mut obs, _) = e.reset(Some(0));
    let max = e.simulation().actuation.max_force;
    for step in 0..60 {
        let f = e.simulation().actuation.forces().to_vec();
        for j in 0..4 {
            assert_eq!(obs[48 + j], (0.01 * f64::from(row.k[j]) - f[j]) / max, "actuator {j}, step {step}");
        }
        assert!(e.observation_space().contains(&obs));
        let a: Vec<u8> = (0..4).map(|j| if obs[48 + j] * max >= 0.005 { 1 } else if obs[48 + j] * max <= -0.005 { 2 } else { 0 }).collect();
        let r = e.step(&a).unwrap();
        obs = r.obs;
        if step == 59 {
            assert!(r.truncated);
            // The table holds tips to 10 decimals: at most sqrt(3) x 0.5e-10 m from the plan's tip.
            assert!(r.info.tip_error <= 3f64.sqrt() * 0.5e-10, "row {row:?}: {}", r.info.tip_error);
        }
    }
    // Without the flag nothing changes; a layout the table does not describe is refused.
    assert_eq!(env(&all[..3]).obs_dim(), 48);
    let err = Config::from_yaml_with_overrides(THESIS_YAML, "t", &["env.observation.goal_lattice=true".into(), "actuation.layout=three_chamber".into()]);
    let msg = err.unwrap_err().to_string();
    assert!(msg.contains("env.observation.goal_lattice") && msg.contains("4 actuators"), "{msg}");
}

fn sampled(extra: &[&str]) -> Config {
    let mut o = vec!["env.target.mode=sampled", "env.target.pool_size=6", "env.max_episode_steps=5", "env.target.max_ramp_steps=3"];
    o.extend_from_slice(extra);
    config(&o)
}

#[test]
fn sampled_targets_are_seeded_and_exactly_reachable() {
    let mut e = Env::new(&sampled(&[])).unwrap();
    let targets: Vec<V3> = (0..8).map(|s| e.reset(Some(s)).1.target).collect();
    assert_eq!(e.reset(Some(5)).1.target, targets[5], "the same seed gives the same target");
    let distinct = targets.iter().filter(|t| **t != targets[0]).count();
    assert!(distinct > 0, "{targets:?}");
    let pool = match e.targets() {
        TargetSource::Sampled(p) => p.clone(),
        _ => unreachable!(),
    };
    // Playing a point's ramp plan reaches it exactly at the end of the episode.
    for s in [1u64, 2] {
        let (_, info) = e.reset(Some(s));
        let i = (0..pool.len()).find(|&i| pool.point(i) == info.target).unwrap();
        let k = pool.ramp_steps(i);
        let mut r = None;
        for t in 0..5 {
            let a: Vec<u8> = (0..4).map(|j| u8::from(t < k[j])).collect();
            r = Some(e.step(&a).unwrap());
        }
        let r = r.unwrap();
        assert!(r.truncated);
        assert_eq!(r.info.tip_error, 0.0, "plan {:?}", &k[..4]);
    }
}

#[test]
fn excluded_pool_never_draws_a_heldout_class() {
    use softrod::lattice::{canonical, Ramps};
    let cfg = config(&["env.target.mode=sampled", "env.target.pool_size=2000", "env.target.exclude_heldout=true"]);
    let e = Env::new(&cfg).unwrap();
    let TargetSource::Sampled(pool) = e.targets().clone() else { unreachable!() };
    let banned = softrod::lattice::heldout::heldout_classes();
    let plain = softrod::env::TargetPool::new(e.simulation(), 2000, 60, 20, 0);
    let class = |k: [u64; 8]| -> Ramps { canonical(&std::array::from_fn(|j| k[j] as u32)) };
    let mut hits = 0;
    for i in 0..2000 {
        assert!(!banned.contains(&class(pool.ramp_steps(i))), "point {i}");
        // Without the exclusion the same draws do hit held-out classes now and then; the
        // excluding pool changes exactly those draws.
        if banned.contains(&class(plain.ramp_steps(i))) {
            hits += 1;
        } else {
            assert_eq!(pool.ramp_steps(i), plain.ramp_steps(i));
        }
    }
    assert!(hits > 0, "2000 draws of 21^4 vectors hit some of the 100 held-out classes");
}

#[test]
fn a_moving_target_follows_its_path_and_the_reward_uses_it() {
    let cfg = config(&["env.target.mode=path", "env.target.path_pool_size=3", "env.observation.error=true", "env.reward.scenario=1"]);
    let mut e = Env::new(&cfg).unwrap();
    let (obs, info) = e.reset(Some(2));
    assert_eq!(obs.len(), 43);
    // Every path starts at the rest tip, so the episode starts on target.
    assert!(info.tip_error < 1e-12, "{}", info.tip_error);
    let TargetSource::Paths(pool) = e.targets().clone() else { unreachable!() };
    assert!((0..3).all(|p| pool.path(p).at(0.0) == info.target));
    let spc = cfg.actuation.steps_per_control as f64;
    let dt = spc * e.simulation().dt;
    // The env's time of control step k: k x steps_per_control x dt, in that order.
    let sim_dt = e.simulation().dt;
    let t = |k: u64| k as f64 * spc * sim_dt;
    // Which path this episode drew: the one whose position after the first step is the target.
    let first = e.step(&[0, 0, 0, 0]).unwrap();
    let path = (0..3).map(|p| pool.path(p)).find(|p| p.at(t(1)) == first.info.target).expect("a path of the pool");
    let mut moved = 0.0f64;
    for k in 2..=10u64 {
        let r = e.step(&[0, 0, 0, 0]).unwrap();
        let want = path.at(t(k));
        assert_eq!(r.info.target, want, "step {k}");
        assert_eq!(&r.obs[33..36], &want[..]);
        let err: Vec<f64> = (0..3).map(|j| want[j] - r.info.tip[j]).collect();
        assert_eq!(&r.obs[40..43], &err[..]);
        assert_eq!(r.reward, -r.info.tip_error);
        moved = moved.max(r.info.tip_error);
    }
    // Held at rest, the tip stays and the target walks away at about path_speed.
    let speed = cfg.env.target.path_speed;
    assert!(moved > 0.1 * speed * 10.0 * dt && moved < 1.01 * speed * 10.0 * dt, "{moved}");
}

/// `env.observation.goal_lead`: on a moving target the goal encoding is the encoder's vector of
/// T + lead (T - T_prev), the EncoderController's aim with the same lead, and the expert steps
/// toward it; at reset (no previous target) it encodes T. Without the goal encoding, or beyond
/// the episode, the field is refused by name.
#[test]
fn goal_lead_encodes_a_moving_target_ahead_of_itself() {
    use softrod::control::encoder_controller::EncoderController;
    use softrod::episode::Controller;
    let lead = 9u32;
    let set = format!("env.observation.goal_lead={lead}");
    let cfg = config(&["env.target.mode=path", "env.target.path_pool_size=3", "env.observation.forces=true", "env.observation.goal_lattice=true", &set]);
    let mut e = Env::new(&cfg).unwrap();
    let enc = softrod::lattice::GoalEncoder::shared().unwrap();
    let at = e.goal_offset().unwrap();
    let max = e.simulation().actuation.max_force;
    let mut ctl = EncoderController::new(enc).with_lead(lead);
    let (mut obs, mut info) = e.reset(Some(1));
    ctl.reset(&obs, &info);
    let mut previous: Option<[f64; 3]> = None;
    let mut ahead = 0;
    for step in 0..30 {
        let aim = softrod::lattice::lead_target(info.target, previous, lead);
        let k = enc.ramps(aim);
        let f = e.simulation().actuation.forces().to_vec();
        for j in 0..4 {
            assert_eq!(obs[at + j], (0.01 * f64::from(k[j]) - f[j]) / max, "step {step}, actuator {j}");
        }
        let expert = e.expert_action().unwrap();
        let mut a = [0u8; 4];
        ctl.act(&obs, &info, &mut a);
        assert_eq!(&expert[..4], &a[..], "step {step}: the expert and the controller aim alike");
        ahead += usize::from(aim != info.target);
        previous = Some(info.target);
        let r = e.step(&a).unwrap();
        (obs, info) = (r.obs, r.info);
    }
    assert!(ahead > 20, "the target moves, so the aim leads it ({ahead} of 30 steps)");
    for (sets, needle) in [
        (vec!["env.observation.goal_lead=9"], "without env.observation.goal_lattice"),
        (vec!["env.observation.goal_lattice=true", "env.observation.goal_lead=61"], "0..=60"),
    ] {
        let sets: Vec<String> = sets.into_iter().map(String::from).collect();
        let msg = Config::from_yaml_with_overrides(THESIS_YAML, "t", &sets).unwrap_err().to_string();
        assert!(msg.contains("env.observation.goal_lead") && msg.contains(needle), "{msg}");
    }
}

/// `env.observation.goal_table`: the encoder fitted on a table file. The committed table read
/// from a (gzip-compressed) copy encodes as the compiled-in one, bit for bit; a missing file, a
/// malformed one and the field without the goal encoding are errors naming the field.
#[test]
fn goal_table_from_a_file_encodes_as_the_compiled_in_table() {
    let text = softrod::io::read_text_or_gz(concat!(env!("CARGO_MANIFEST_DIR"), "/data/lattice_tips_wide.csv.gz")).unwrap();
    let dir = temp("goal_table");
    std::fs::create_dir_all(&dir).unwrap();
    let file = format!("{dir}/table.csv.gz");
    std::fs::write(&file, softrod::io::gzip(text.as_bytes())).unwrap();
    let base = ["env.target.mode=path", "env.target.path_pool_size=2", "env.observation.goal_lattice=true", "env.observation.goal_lead=9"];
    let with = format!("env.observation.goal_table={file}");
    let mut a = Env::new(&config(&base)).unwrap();
    let mut o = base.to_vec();
    o.push(&with);
    let mut b = Env::new(&config(&o)).unwrap();
    let (oa, _) = a.reset(Some(3));
    let (ob, _) = b.reset(Some(3));
    assert_eq!(oa.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), ob.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
    for step in 0..20u8 {
        let act = [step % 3, 1, (step / 3) % 3, 0];
        assert_eq!(bits(&a.step(&act).unwrap()), bits(&b.step(&act).unwrap()), "step {step}");
    }
    let bad = format!("{dir}/bad.csv");
    std::fs::write(&bad, "x,y,z,k1,k2,k3,k4\n0.1,0.2\n").unwrap();
    for (file, needle) in [(format!("{dir}/missing.csv"), "missing.csv"), (bad, "line 2")] {
        let mut o = base.to_vec();
        let set = format!("env.observation.goal_table={file}");
        o.push(&set);
        let msg = Env::new(&config(&o)).unwrap_err().to_string();
        assert!(msg.contains("env.observation.goal_table") && msg.contains(needle), "{msg}");
    }
    let msg = Config::from_yaml_with_overrides(THESIS_YAML, "t", &[with]).unwrap_err().to_string();
    assert!(msg.contains("env.observation.goal_table") && msg.contains("without env.observation.goal_lattice"), "{msg}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `env.observation.goal_miss`: 3 more values after the goal encoding, the aim minus the tip the
/// encoder's table predicts for the vector it encodes (at a table tip: zero); refused without
/// the goal encoding.
#[test]
fn goal_miss_is_the_encoders_predicted_shortfall() {
    let table = softrod::lattice::table::load_default().unwrap();
    let enc = softrod::lattice::GoalEncoder::shared().unwrap();
    for (target, at_row) in [(table[777].tip, true), ([0.07, 0.02, 0.06], false)] {
        let set = format!("env.target.position=[{}, {}, {}]", target[0], target[1], target[2]);
        let mut e = Env::new(&config(&["env.observation.goal_lattice=true", "env.observation.goal_miss=true", &set])).unwrap();
        assert_eq!(e.obs_dim(), 47);
        let at = e.miss_offset().unwrap();
        assert_eq!(at, 44);
        let (obs, _) = e.reset(Some(0));
        let want: Vec<f64> = (0..3).map(|j| target[j] - enc.class(target).1[j]).collect();
        assert_eq!(&obs[at..at + 3], &want[..]);
        assert_eq!(e.goal_miss(target).unwrap().to_vec(), want);
        assert!(e.observation_space().contains(&obs));
        if at_row {
            assert!(want.iter().all(|&m| m == 0.0), "{want:?}");
        } else {
            assert!(want.iter().any(|&m| m != 0.0), "{want:?}");
        }
    }
    let msg = Config::from_yaml_with_overrides(THESIS_YAML, "t", &["env.observation.goal_miss=true".into()]).unwrap_err().to_string();
    assert!(msg.contains("env.observation.goal_miss") && msg.contains("without env.observation.goal_lattice"), "{msg}");
}

/// Steps a VecEnv on a local pool of `threads` threads with a fixed random action sequence.
fn vec_run(cfg: &Config, threads: usize, n: usize, steps: usize) -> Vec<Vec<u64>> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let mut v = VecEnv::new(cfg, n).unwrap();
        let (obs, _) = v.reset(Some(10));
        let mut out: Vec<Vec<u64>> = obs.iter().map(|o| o.iter().map(|x| x.to_bits()).collect()).collect();
        let mut rng = softrod::env::SplitMix64::new(99);
        let mut actions = vec![0u8; n * v.action_len()];
        for _ in 0..steps {
            actions.iter_mut().for_each(|a| *a = rng.below(3) as u8);
            out.extend(v.step(&actions).unwrap().iter().map(bits));
        }
        out
    })
}

#[test]
fn vec_env_is_bit_identical_with_1_and_2_threads() {
    let cfg = sampled(&[]);
    let one = vec_run(&cfg, 1, 3, 12);
    let two = vec_run(&cfg, 2, 3, 12);
    assert_eq!(one.len(), 3 + 3 * 12);
    assert!(one == two, "1 and 2 threads differ");
    let fixed = config(&["env.max_episode_steps=4"]);
    assert!(vec_run(&fixed, 1, 2, 6) == vec_run(&fixed, 2, 2, 6));
}

#[test]
fn vec_env_matches_independent_envs_and_auto_resets() {
    let cfg = sampled(&[]);
    let n = 2;
    let mut v = VecEnv::new(&cfg, n).unwrap();
    assert_eq!(v.step(&[0; 8]).unwrap_err(), StepError::NeedsReset);
    v.reset(Some(7));
    let mut singles: Vec<Env> = (0..n).map(|_| Env::new(&cfg).unwrap()).collect();
    for (i, e) in singles.iter_mut().enumerate() {
        e.reset(Some(7 + i as u64));
    }
    let mut rng = softrod::env::SplitMix64::new(5);
    let mut resets = 0;
    for _ in 0..11 {
        let actions: Vec<u8> = (0..4 * n).map(|_| rng.below(3) as u8).collect();
        let results = v.step(&actions).unwrap().to_vec();
        for (i, e) in singles.iter_mut().enumerate() {
            let mut r = e.step(&actions[4 * i..4 * i + 4]).unwrap();
            if r.done() {
                resets += 1;
                assert!(r.truncated && r.info.episode_step == 5);
                r.info.final_observation = Some(r.obs);
                r.obs = e.reset(None).0;
            } else {
                assert!(results[i].info.final_observation.is_none());
            }
            assert_eq!(bits(&results[i]), bits(&r), "env {i}");
        }
    }
    assert_eq!(resets, 2 * n, "each env finished two 5-step episodes in 11 steps");
    assert_eq!(v.step(&[0; 7]).unwrap_err(), StepError::Action(ActionError::Length { got: 7, expected: 8 }));
}

/// Next-step auto-reset (Gymnasium's default, RLlib's convention): the step that ends an episode
/// returns its last observation; the next step resets that env, ignores its action, pays 0.
#[test]
fn vec_env_next_step_autoreset_matches_independent_envs() {
    let cfg = sampled(&[]);
    let n = 2;
    let mut v = VecEnv::new(&cfg, n).unwrap().with_autoreset(softrod::env::AutoReset::NextStep);
    v.reset(Some(3));
    let mut singles: Vec<Env> = (0..n).map(|_| Env::new(&cfg).unwrap()).collect();
    for (i, e) in singles.iter_mut().enumerate() {
        e.reset(Some(3 + i as u64));
    }
    let mut rng = softrod::env::SplitMix64::new(9);
    let (mut ends, mut resets) = (0, 0);
    for _ in 0..13 {
        let actions: Vec<u8> = (0..4 * n).map(|_| rng.below(3) as u8).collect();
        let results = v.step(&actions).unwrap().to_vec();
        for (i, e) in singles.iter_mut().enumerate() {
            let r = if e.needs_reset() {
                resets += 1;
                let (obs, info) = e.reset(None);
                StepResult { obs, reward: 0.0, terminated: false, truncated: false, info }
            } else {
                let r = e.step(&actions[4 * i..4 * i + 4]).unwrap();
                ends += r.done() as usize;
                r
            };
            assert!(results[i].info.final_observation.is_none());
            assert_eq!(bits(&results[i]), bits(&r), "env {i}");
        }
    }
    // 5-step episodes: steps 1-5 end on 5, step 6 resets, steps 7-11 end on 11, step 12 resets.
    assert_eq!((ends, resets), (2 * n, 2 * n));
}

#[test]
fn env_section_loads_with_thesis_defaults_and_names_bad_fields() {
    let cfg = Config::from_yaml(THESIS_YAML, "thesis.yaml").unwrap();
    assert_eq!(cfg.env, softrod::EnvConfig::thesis());
    assert_eq!(cfg, Config::thesis());
    let without = THESIS_YAML.split("\nenv:").next().unwrap();
    assert_eq!(Config::from_yaml(without, "t").unwrap(), Config::thesis(), "no env section: thesis defaults");
    let partial = format!("{without}\nenv:\n  reward:\n    scenario: 1\n");
    let c = Config::from_yaml(&partial, "t").unwrap();
    assert_eq!((c.env.reward.scenario, c.env.max_episode_steps, c.env.reward.blowup_penalty), (1, 60, -500.0));
    for (o, field) in [
        (&["env.max_episode_steps=0"][..], "env.max_episode_steps"),
        (&["env.reward.scenario=4"], "env.reward.scenario"),
        (&["env.reward.blowup_penalty=.nan"], "env.reward.blowup_penalty"),
        (&["env.reward.bonus_radius=-1"], "env.reward.bonus_radius"),
        (&["env.target.position=[2.0, 0.0, 0.0]"], "env.target.position"),
        (&["env.target.pool_size=0"], "env.target.pool_size"),
        (&["env.target.mode=sampled", "env.target.max_ramp_steps=61"], "env.target.max_ramp_steps"),
    ] {
        let o: Vec<String> = o.iter().map(|s| s.to_string()).collect();
        match Config::from_yaml_with_overrides(THESIS_YAML, "t", &o) {
            Err(Error::Config(e)) => assert_eq!(e.field, field, "{o:?}: {e}"),
            other => panic!("{o:?}: expected a config error, got {other:?}"),
        }
    }
    assert!(Config::from_yaml_with_overrides(THESIS_YAML, "t", &["env.target.max_ramp_steps=61".into()]).is_ok(), "only checked when sampled");
    let other = env(&["env.target.position=[0.0, -0.0836, 0.0462]", "env.reward.scenario=1"]);
    assert_eq!(other.target(), softrod::env::config::THESIS_TARGET_REWARD_RUNS);
    for o in ["env.target.mode=bogus", "env.nope=1"] {
        let e = Config::from_yaml_with_overrides(THESIS_YAML, "t", &[o.to_string()]).unwrap_err();
        assert!(matches!(e, Error::Yaml { .. }), "{o}: {e}");
    }
}

#[test]
fn actions_csv_parses_and_rejects_bad_rows_by_line() {
    use softrod::episode::rollout::parse_actions;
    let ok = parse_actions("a1,a2,a3,a4\n0,0,1,0\n\n# hold\n2, 0, 0, 1\n", "a.csv", 4).unwrap();
    assert_eq!(ok, vec![vec![0, 0, 1, 0], vec![2, 0, 0, 1]]);
    for (text, msg) in [
        ("", "a.csv:1: empty"),
        ("u1,u2,u3,u4\n0,0,0,0", "a.csv:1: header"),
        ("a1,a2,a3,a4\n0,0,1,0\n0,3,0,0", "a.csv:3: a2 = `3`"),
        ("a1,a2,a3,a4\n0,0,-1,0", "a.csv:2: a3 = `-1`"),
        ("a1,a2,a3,a4\n0,0,0", "a.csv:2: 3 values"),
        ("a1,a2,a3,a4\n0,x,0,0", "a.csv:2: a2 = `x`"),
        ("a1,a2,a3,a4\n", "no action rows"),
    ] {
        let e = parse_actions(text, "a.csv", 4).unwrap_err().to_string();
        assert!(e.contains(msg), "{text:?}: {e}");
    }
}

fn softrod_cli(args: &[&str]) -> std::process::Output {
    super::common::softrod().args(args).output().unwrap()
}

#[test]
fn rollout_command_writes_one_json_line_per_control_step() {
    let (actions, out) = (temp("actions.csv"), temp("rollout.jsonl"));
    std::fs::write(&actions, "a1,a2,a3,a4\n0,0,1,0\n1,0,0,0\n0,0,0,2\n0,0,0,0\n0,0,0,0\n").unwrap();
    let o = softrod_cli(&["rollout", "--actions", &actions, "--out", &out, "--set", "env.max_episode_steps=3", "--set", "env.reward.scenario=2"]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.contains("2 action rows were not played"), "{stderr}");
    let text = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<serde_json::Value> = text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), 3);

    let mut e = env(&["env.max_episode_steps=3", "env.reward.scenario=2"]);
    for (k, (line, action)) in lines.iter().zip([[0u8, 0, 1, 0], [1, 0, 0, 0], [0, 0, 0, 2]]).enumerate() {
        let r = e.step(&action).unwrap();
        assert_eq!(line["step"], k as u64 + 1);
        let obs: Vec<f64> = line["obs"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        assert_eq!(obs.len(), 40);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * b.abs().max(1e-300);
        assert!(obs.iter().zip(&r.obs).all(|(a, b)| close(*a, *b)), "line {k}");
        assert!(close(line["reward"].as_f64().unwrap(), r.reward));
        assert_eq!(line["terminated"], false);
        assert_eq!(line["truncated"], k == 2);
        let info = &line["info"];
        assert!(close(info["tip_error"].as_f64().unwrap(), r.info.tip_error));
        assert_eq!(info["forces"].as_array().unwrap().len(), 4);
        assert!(close(info["forces"][0].as_f64().unwrap(), r.info.forces[0]));
        assert_eq!(info["sim_steps"], 1000 * (k as u64 + 1));
        assert!(info["blowup"].is_null());
    }
    let _ = std::fs::remove_file(&actions);
    let _ = std::fs::remove_file(&out);
}

#[test]
fn rollout_command_reports_bad_actions_and_blowups_without_panicking() {
    let (actions, out) = (temp("bad.csv"), temp("bad.jsonl"));
    std::fs::write(&actions, "a1,a2,a3,a4\n0,0,1,0\n0,3,0,0\n").unwrap();
    let o = softrod_cli(&["rollout", "--actions", &actions, "--out", &out]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && !stderr.contains("panicked"), "{stderr}");
    assert!(stderr.contains(&format!("{actions}:3:")) && stderr.contains("a2 = `3`"), "{stderr}");

    std::fs::write(&actions, "a1,a2,a3,a4\n0,0,1,0\n0,0,1,0\n").unwrap();
    let o = softrod_cli(&["rollout", "--actions", &actions, "--out", &out, "--set", "time.dt_factor=0.2"]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "a blow-up is an episode end, not a failure: {stderr}");
    assert!(stderr.contains("terminated") && stderr.contains("1 action rows were not played"), "{stderr}");
    let text = std::fs::read_to_string(&out).unwrap();
    let line: serde_json::Value = serde_json::from_str(text.lines().next().unwrap()).unwrap();
    assert_eq!(line["terminated"], true);
    assert_eq!(line["reward"], -500.0);
    assert!(line["info"]["blowup"].as_str().unwrap().contains("blow-up"));
    let _ = std::fs::remove_file(&actions);
    let _ = std::fs::remove_file(&out);
}

/// `env.residual`: action 0 plays the goal encoder's expert, 1 and 2 override it. All zeros is
/// the encoder controller, bit for bit (the same env without the residual stepped with
/// `encoder_expert_action`); a 1 where the expert keeps raises that force; the expert of a
/// residual env is all zeros; the field needs the goal encoding (the error names it).
#[test]
fn residual_action_zero_follows_the_encoder_expert() {
    let base = ["env.target.mode=sampled", "env.target.max_ramp_steps=60", "env.observation.forces=true", "env.observation.goal_lattice=true"];
    let mut plain = Env::new(&config(&base)).unwrap();
    let mut with = base.to_vec();
    with.push("env.residual=true");
    let mut residual = Env::new(&config(&with)).unwrap();
    let (a, _) = plain.reset(Some(11));
    let (b, _) = residual.reset(Some(11));
    assert_eq!(a.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), b.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
    for step in 0..60 {
        let expert = plain.encoder_expert_action().unwrap();
        assert_eq!(residual.encoder_expert_action().unwrap(), [0; softrod::actuation::MAX_ACTUATORS]);
        let ra = plain.step(&expert[..4]).unwrap();
        let rb = residual.step(&[0, 0, 0, 0]).unwrap();
        assert_eq!(bits(&ra), bits(&rb), "step {step}");
    }
    // Overrides: from rest the expert raises each actuator (k_j > 0) or keeps it; 1 on a kept
    // one raises it by a lattice step, 2 on a raised one leaves it at zero (forces are >= 0).
    residual.reset(Some(11));
    let law = {
        let mut p = Env::new(&config(&base)).unwrap();
        p.reset(Some(11));
        p.encoder_expert_action().unwrap()
    };
    let act: Vec<u8> = (0..4).map(|j| if law[j] == 0 { 1 } else { 2 }).collect();
    let r = residual.step(&act).unwrap();
    for j in 0..4 {
        let expect = if law[j] == 0 { 0.01 } else { 0.0 };
        assert!((r.info.forces()[j] - expect).abs() < 1e-12, "actuator {j}: {} N, expert {}", r.info.forces()[j], law[j]);
    }
    let msg = Config::from_yaml_with_overrides(THESIS_YAML, "t", &["env.residual=true".into()]).unwrap_err().to_string();
    assert!(msg.contains("env.residual") && msg.contains("goal_lattice"), "{msg}");
}

/// `train.imitation.expert: nudge`: on a sampled (fixed) target the env's nudge expert plays
/// what the nudge controller (the same expert on a twin simulation) plays on that target, action
/// for action, and ends no farther than the encoder's plan; on a moving target it is the
/// encoder's expert; without the goal encoding there is none.
#[test]
fn the_nudge_expert_of_the_env_is_the_nudge_controller() {
    use softrod::control::encoder_controller::EncoderController;
    use softrod::control::goal;
    use softrod::control::nudge_controller::NudgeController;
    use softrod::episode::Controller;
    use softrod::lattice::GoalEncoder;
    let base = ["env.target.mode=sampled", "env.target.max_ramp_steps=60", "env.observation.forces=true", "env.observation.goal_lattice=true"];
    let cfg = config(&base);
    let mut e = Env::new(&cfg).unwrap();
    let encoder = GoalEncoder::shared().unwrap();
    let mut nudged_any = false;
    for seed in [3, 8, 21] {
        e.reset(Some(seed));
        let target = e.target();
        let mut played = Vec::new();
        let mut last: Option<StepResult> = None;
        while last.as_ref().is_none_or(|r| !(r.terminated || r.truncated)) {
            let a = e.nudge_expert_action().unwrap().unwrap();
            played.extend_from_slice(&a[..4]);
            last = Some(e.step(&a[..4]).unwrap());
        }
        let thesis = Config::thesis();
        let nudge = || Box::new(NudgeController::new(encoder, &thesis).unwrap()) as Box<dyn Controller + '_>;
        let plain = || Box::new(EncoderController::new(encoder)) as Box<dyn Controller + '_>;
        let by_controller = goal::reach(&thesis, &nudge, &[target]).unwrap().remove(0);
        let by_encoder = goal::reach(&thesis, &plain, &[target]).unwrap().remove(0);
        assert_eq!(played, by_controller.actions, "seed {seed}");
        assert_eq!(last.unwrap().info.tip_error.to_bits(), by_controller.final_error().to_bits());
        assert!(by_controller.final_error() <= by_encoder.final_error(), "seed {seed}: {} > {}", by_controller.final_error(), by_encoder.final_error());
        nudged_any |= by_controller.actions != by_encoder.actions;
    }
    assert!(nudged_any, "no target was nudged: the test does not exercise the expert");
    let mut moving = Env::new(&config(&[&base[..], &["env.target.mode=path"]].concat())).unwrap();
    moving.reset(Some(1));
    assert_eq!(moving.nudge_expert_action().unwrap(), moving.encoder_expert_action());
    let mut bare = Env::new(&config(&base[..3])).unwrap();
    bare.reset(Some(1));
    assert_eq!(bare.nudge_expert_action().unwrap(), None);
}
