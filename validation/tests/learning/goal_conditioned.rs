//! Goal-conditioned reaching (issue 22's goal): one controller on the 100 held-out targets
//! (`data/heldout_targets.csv`, classes never in any training data) must end with median <= 0.5 mm
//! and p90 <= 2 mm, and track the 20 held-out paths with a lower RMS error than the Jacobian
//! baseline. The bounds are the issue's; the floor under any controller of the lattice plans is
//! the expert's own 0.14 mm median (docs/training.md).

use softrod::control::encoder_controller::EncoderController;
use softrod::control::goal::{self, MakeController};
use softrod::control::jacobian_broyden::{BroydenJacobianController, BroydenJacobianParams};
use softrod::control::jacobian_secant::{SecantJacobianController, SecantJacobianParams};
use softrod::episode::Controller;
use softrod::lattice::heldout;
use softrod::lattice::GoalEncoder;
use softrod::Config;
use validation::Check;

const MEDIAN_MM: f64 = 0.5;
const P90_MM: f64 = 2.0;

fn heldout_targets() -> Vec<[f64; 3]> {
    heldout::load_default().unwrap().iter().map(|t| t.tip).collect()
}

fn reaching(cfg: &Config, ctl: &MakeController, name: &str) -> (f64, f64) {
    let tracks = goal::reach(cfg, ctl, &heldout_targets()).unwrap();
    let fe: Vec<f64> = tracks.iter().map(|t| 1e3 * t.final_error()).collect();
    let (m, p90, max) = goal::summary(&fe);
    println!("{name}: held-out reaching median {m:.3} / p90 {p90:.3} / max {max:.3} mm");
    (m, p90)
}

fn tracking_rms(cfg: &Config, ctl: &MakeController) -> f64 {
    let paths = goal::load_paths(&goal::default_paths_file(), cfg.env.target.path_speed).unwrap();
    let rms: Vec<f64> = goal::track(cfg, ctl, &paths).unwrap().iter().map(|t| 1e3 * t.rms_error()).collect();
    goal::summary(&rms).0
}

/// The inverse model the policy observes, played alone, already meets the reaching goal.
#[test]
fn goal_encoder_alone_meets_the_reaching_goal() {
    let enc = GoalEncoder::shared().unwrap();
    let make = || Box::new(EncoderController::new(enc)) as Box<dyn Controller + '_>;
    let (m, p90) = reaching(&Config::thesis(), &&make, "goal encoder alone");
    assert!(Check::at_most("goal encoder alone: held-out reaching median (mm)", m, MEDIAN_MM).pass);
    assert!(Check::at_most("goal encoder alone: held-out reaching p90 (mm)", p90, P90_MM).pass);
}

/// The committed goal-conditioned policy (`report/goal_conditioned/policy.ckpt.gz`, the final policy
/// of one run of `configs/goal_reaching.yaml`) meets the reaching goal and tracks the held-out
/// paths better than both Jacobian baselines (probe + Broyden, and settled secants) and than the
/// goal encoder aimed at the moving target itself (the lead's gain, issue 38's tracking bar).
#[test]
fn committed_goal_policy_meets_the_reaching_and_tracking_goals() {
    let ckpt = concat!(env!("CARGO_MANIFEST_DIR"), "/../report/goal_conditioned/policy.ckpt.gz");
    let (ppo, cfg) = softrod::rl::load_policy(ckpt, &[]).unwrap();
    let greedy = || Box::new(softrod::rl::Greedy(&ppo)) as Box<dyn Controller + '_>;
    let (m, p90) = reaching(&cfg, &greedy, "committed policy");
    assert!(Check::at_most("goal-conditioned policy: held-out reaching median (mm)", m, MEDIAN_MM).pass);
    assert!(Check::at_most("goal-conditioned policy: held-out reaching p90 (mm)", p90, P90_MM).pass);
    let mut base = Config::thesis();
    base.env.max_episode_steps = cfg.env.max_episode_steps;
    let jac = || Box::new(BroydenJacobianController::new(BroydenJacobianParams::default())) as Box<dyn Controller>;
    let secants = || Box::new(SecantJacobianController::new(SecantJacobianParams::default())) as Box<dyn Controller>;
    let policy = tracking_rms(&cfg, &greedy);
    let (broyden, secant) = (tracking_rms(&base, &&jac), tracking_rms(&base, &&secants));
    // The encoder aimed at the target itself (no lead): what the policy tracked like before
    // env.observation.goal_lead (4.69 mm).
    let enc = GoalEncoder::shared().unwrap();
    let unled = || Box::new(EncoderController::new(enc)) as Box<dyn Controller + '_>;
    let encoder = tracking_rms(&base, &&unled);
    println!("held-out tracking RMS (median path): policy {policy:.3} mm, encoder aimed at the target {encoder:.3} mm, Jacobian probe + Broyden {broyden:.3} mm, settled secants {secant:.3} mm");
    assert!(Check::at_most("goal-conditioned policy: tracking RMS median path (mm), bound = the better Jacobian's", policy, broyden.min(secant)).pass);
    assert!(Check::at_most("goal-conditioned policy: tracking RMS median path (mm), bound = the encoder's aimed at the target itself", policy, encoder).pass);
}

/// The target families of the whole reachable set (issue 38; `data/targets/`, drawn from their
/// own seeds): one-to-three-actuator ramps up to the force limit from delayed starts, random
/// action walks, and the settled tips of ramp plans. The ramps and settled families leave the
/// 0.2 N table's range (forces to 0.6 N): the whole-range table's encoder (compiled in) places
/// them at least 3x nearer at p90 than the encoder of the 0.2 N part alone, and on the walks
/// (forces inside 0.2 N) no farther. The committed policy follows its encoder: within 25 % of
/// the encoder's median and p90 on every family (it does not beat it: docs/training.md).
#[test]
fn the_whole_range_table_places_the_family_targets_and_the_policy_follows_it() {
    use softrod::control::families::Family;
    let cfg = Config::thesis();
    let wide = GoalEncoder::shared().unwrap();
    let dense = GoalEncoder::for_table(Some(softrod::lattice::table::default_path().to_str().unwrap())).unwrap();
    let ckpt = concat!(env!("CARGO_MANIFEST_DIR"), "/../report/goal_conditioned/policy.ckpt.gz");
    let (ppo, pcfg) = softrod::rl::load_policy(ckpt, &[]).unwrap();
    let summary = |c: &Config, make: &MakeController, targets: &[[f64; 3]]| {
        let fe: Vec<f64> = goal::reach(c, make, targets).unwrap().iter().map(|e| 1e3 * e.final_error()).collect();
        let (m, p90, _) = goal::summary(&fe);
        (m, p90)
    };
    for family in [Family::Ramps, Family::Walks, Family::Settled] {
        let targets = goal::load_targets(&family.heldout_path()).unwrap();
        let w = summary(&cfg, &|| Box::new(EncoderController::new(wide)) as Box<dyn Controller>, &targets);
        let d = summary(&cfg, &|| Box::new(EncoderController::new(dense)) as Box<dyn Controller>, &targets);
        let p = summary(&pcfg, &|| Box::new(softrod::rl::Greedy(&ppo)) as Box<dyn Controller + '_>, &targets);
        let name = family.name();
        println!("{name}: median / p90 (mm): whole-range encoder {:.3} / {:.3}, 0.2 N encoder {:.3} / {:.3}, policy {:.3} / {:.3}", w.0, w.1, d.0, d.1, p.0, p.1);
        if family == Family::Walks {
            assert!(Check::at_most(&format!("{name}: whole-range encoder p90 (mm), bound = the 0.2 N table's"), w.1, d.1).pass);
        } else {
            assert!(Check::at_most(&format!("{name}: whole-range encoder p90 (mm), bound = a third of the 0.2 N table's"), w.1, d.1 / 3.0).pass);
        }
        assert!(Check::at_most(&format!("{name}: policy median (mm), bound = 1.25 x its encoder's"), p.0, 1.25 * w.0).pass);
        assert!(Check::at_most(&format!("{name}: policy p90 (mm), bound = 1.25 x its encoder's"), p.1, 1.25 * w.1).pass);
    }
}

/// The nudge expert (`lattice::nudge`: the encoder's plan with up to 4 one-step nudges in the
/// last 10 control steps, planned with the simulator as the model; the expert of
/// `train.imitation.expert: nudge`) against the encoder alone on the families' held-out files
/// and the held-out set. It plays the encoder's plan unless its lookahead finds a nudge that ends
/// nearer (only the second sign's end tip is predicted, linearly), so it must be nearer at the
/// median and p90 on ramps, walks and settled; on the walks and the held-out set it must meet
/// issue 38's bar (median <= 0.3 mm, p90 <= 1 mm).
#[test]
fn the_nudge_expert_places_the_family_targets_nearer_than_its_encoder() {
    use softrod::control::families::Family;
    use softrod::control::nudge_controller::NudgeController;
    let cfg = Config::thesis();
    let enc = GoalEncoder::shared().unwrap();
    let summary = |make: &MakeController, targets: &[[f64; 3]]| {
        let fe: Vec<f64> = goal::reach(&cfg, make, targets).unwrap().iter().map(|e| 1e3 * e.final_error()).collect();
        let (m, p90, _) = goal::summary(&fe);
        (m, p90)
    };
    let nudge = || Box::new(NudgeController::new(enc, &cfg).unwrap()) as Box<dyn Controller + '_>;
    let plain = || Box::new(EncoderController::new(enc)) as Box<dyn Controller + '_>;
    for family in [Family::Ramps, Family::Walks, Family::Settled] {
        let targets = goal::load_targets(&family.heldout_path()).unwrap();
        let (n, e) = (summary(&nudge, &targets), summary(&plain, &targets));
        let name = family.name();
        println!("{name}: median / p90 (mm): nudge expert {:.3} / {:.3}, encoder alone {:.3} / {:.3}", n.0, n.1, e.0, e.1);
        assert!(Check::holds(&format!("{name}: nudge expert median {:.3} mm < the encoder's {:.3} mm", n.0, e.0), n.0 < e.0, true).pass);
        assert!(Check::holds(&format!("{name}: nudge expert p90 {:.3} mm < the encoder's {:.3} mm", n.1, e.1), n.1 < e.1, true).pass);
        if family == Family::Walks {
            assert!(Check::at_most(&format!("{name}: nudge expert median (mm), issue 38's bar"), n.0, 0.3).pass);
            assert!(Check::at_most(&format!("{name}: nudge expert p90 (mm), issue 38's bar"), n.1, 1.0).pass);
        }
    }
    let (m, p90) = reaching(&cfg, &nudge, "nudge expert");
    assert!(Check::at_most("nudge expert: held-out reaching median (mm), issue 38's bar", m, 0.3).pass);
    assert!(Check::at_most("nudge expert: held-out reaching p90 (mm), issue 38's bar", p90, 1.0).pass);
}

/// The learned late nudges (`control::learned_nudge`: the encoder's plan with up to 4 one-step
/// nudges in the last 10 control steps, chosen on the predictions of the committed network
/// `report/goal_conditioned/nudge_net.json.gz`, fit by `examples/nudge_net` on the nudge
/// expert's plans of training-seed targets; no simulator in the loop) against the encoder alone
/// on the families' held-out files: nearer at the median and p90 on ramps, walks and settled
/// (issue 38 asks for two families; all three held for each of the three fit seeds measured),
/// issue 38's bar (median <= 0.3 mm, p90 <= 1 mm) on the walks and the held-out set, and the
/// thesis targets A and B no farther than the encoder's.
#[test]
fn the_learned_nudges_place_the_family_targets_nearer_than_the_encoder() {
    use softrod::control::families::Family;
    use softrod::control::learned_nudge::LearnedNudgeController;
    use softrod::control::nudge_net::NudgeNet;
    let cfg = Config::thesis();
    let enc = GoalEncoder::shared().unwrap();
    let net = NudgeNet::load(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../report/goal_conditioned/nudge_net.json.gz"))).unwrap();
    let ends = |make: &MakeController, targets: &[[f64; 3]]| -> Vec<f64> { goal::reach(&cfg, make, targets).unwrap().iter().map(|e| 1e3 * e.final_error()).collect() };
    let learned = || Box::new(LearnedNudgeController::new(enc, &net, &cfg).unwrap()) as Box<dyn Controller + '_>;
    let plain = || Box::new(EncoderController::new(enc)) as Box<dyn Controller + '_>;
    for family in [Family::Ramps, Family::Walks, Family::Settled] {
        let targets = goal::load_targets(&family.heldout_path()).unwrap();
        let (l, e) = (goal::summary(&ends(&learned, &targets)), goal::summary(&ends(&plain, &targets)));
        let name = family.name();
        println!("{name}: median / p90 (mm): learned nudges {:.3} / {:.3}, encoder alone {:.3} / {:.3}", l.0, l.1, e.0, e.1);
        assert!(Check::holds(&format!("{name}: learned nudges median {:.3} mm < the encoder's {:.3} mm", l.0, e.0), l.0 < e.0, true).pass);
        assert!(Check::holds(&format!("{name}: learned nudges p90 {:.3} mm < the encoder's {:.3} mm", l.1, e.1), l.1 < e.1, true).pass);
        if family == Family::Walks {
            assert!(Check::at_most(&format!("{name}: learned nudges median (mm), issue 38's bar"), l.0, 0.3).pass);
            assert!(Check::at_most(&format!("{name}: learned nudges p90 (mm), issue 38's bar"), l.1, 1.0).pass);
        }
    }
    let thesis = goal::load_targets(&Family::Thesis.heldout_path()).unwrap();
    let (l, e) = (ends(&learned, &thesis), ends(&plain, &thesis));
    println!("thesis A, B (mm): learned nudges {l:.3?}, encoder alone {e:.3?}");
    for (i, (l, e)) in l.iter().zip(&e).enumerate() {
        assert!(Check::at_most(&format!("thesis target {}: learned nudges (mm), bound = the encoder's", ["A", "B"][i]), *l, *e).pass);
    }
    let (m, p90) = reaching(&cfg, &learned, "learned nudges");
    assert!(Check::at_most("learned nudges: held-out reaching median (mm), issue 38's bar", m, 0.3).pass);
    assert!(Check::at_most("learned nudges: held-out reaching p90 (mm), issue 38's bar", p90, 1.0).pass);
}
