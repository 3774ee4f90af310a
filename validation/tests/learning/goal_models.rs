//! The goal encoder for the model at hand (issue 38, "any model"): a robot hanging from its base
//! (gravity along the rod, `forcing.gravity = [0, 0, 9.80665]`), its lattice table
//! `data/lattice_tips_hanging.csv.gz` (`goal_conditioned --write-table --config configs/thesis.yaml
//! --set forcing.gravity=[0,0,9.80665] --table-out ...`, 11 min on 2 cores) and its target
//! families `data/targets/hanging/`.
//!
//! - The table is that model's: rows spread over it regenerate to the CSV's rounding, and
//!   they are millimetres from the thesis model's rows of the same classes.
//! - On the hanging robot's random-walk targets (forces inside the table's range) the encoder of
//!   its own table ends within the p90 bar (1 mm) and nearer than the compiled-in thesis
//!   table, which was made for another model.

use softrod::control::encoder_controller::EncoderController;
use softrod::control::{families, goal};
use softrod::episode::Controller;
use softrod::lattice::{table, GoalEncoder};
use softrod::Config;
use validation::Check;

const TABLE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../data/lattice_tips_hanging.csv.gz");
const FAMILIES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../data/targets/hanging");

fn hanging() -> Config {
    let yaml = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/thesis.yaml")).unwrap();
    Config::from_yaml_with_overrides(&yaml, "thesis.yaml", &["forcing.gravity=[0, 0, 9.80665]".into()]).unwrap()
}

/// The CSV's rounding (10 decimals per coordinate), and in `pyelastica-bits` the two
/// arithmetics' distance after an episode (the validation suite holds each within 1e-9 m of
/// its reference runs).
fn regeneration_tolerance() -> f64 {
    if softrod::sim::ARITHMETIC == "fma" { 3f64.sqrt() * 0.5e-10 } else { 1e-9 }
}

#[test]
fn the_hanging_table_is_the_hanging_models() {
    let cfg = hanging();
    let rows = table::parse_csv(&softrod::io::read_text_or_gz(TABLE).unwrap()).unwrap();
    let thesis = table::load_default().unwrap();
    assert_eq!(rows.len(), thesis.len(), "the same classes as the compiled-in table");
    let mut apart = Vec::new();
    for i in (0..rows.len()).step_by(rows.len() / 12) {
        let r = rows[i];
        let tip = table::episode_end_tip(&cfg, &r.k).unwrap();
        let d = softrod::vec3::norm(softrod::vec3::sub(tip, r.tip));
        assert!(Check::at_most(&format!("hanging table row {i} {:?}: regenerated tip (m)", r.k), d, regeneration_tolerance()).pass);
        let same = thesis.iter().find(|t| t.k == r.k).expect("the class in the thesis table");
        apart.push(1e3 * softrod::vec3::norm(softrod::vec3::sub(same.tip, r.tip)));
    }
    apart.sort_by(f64::total_cmp);
    println!("hanging against thesis table, the same classes: {apart:.3?} mm");
    // Gravity stretches the hanging rod by ~1 % (docs/model.md): 1 mm at the tip.
    assert!(Check::at_least("median distance of a hanging row from the thesis row of its class (mm)", apart[apart.len() / 2], 0.5).pass);
}

#[test]
fn the_models_own_table_places_its_walk_targets() {
    let cfg = hanging();
    let file = std::path::Path::new(FAMILIES).join("walks.csv");
    let targets = goal::load_targets(&file).unwrap();
    // The committed file is this model's draws (its first rows regenerate).
    let fresh = families::targets(&cfg, families::Family::Walks, families::Family::Walks.heldout_seed(), 3).unwrap();
    for (a, b) in targets.iter().zip(&fresh) {
        assert!((0..3).all(|j| (a[j] - b[j]).abs() < 1e-9), "{a:?} against {b:?}");
    }
    let own = GoalEncoder::for_table(Some(TABLE)).unwrap();
    let compiled = GoalEncoder::shared().unwrap();
    let errors = |enc: &'static GoalEncoder| {
        let make = move || Box::new(EncoderController::new(enc)) as Box<dyn Controller>;
        let fe: Vec<f64> = goal::reach(&cfg, &make, &targets).unwrap().iter().map(|e| 1e3 * e.final_error()).collect();
        goal::summary(&fe)
    };
    let (m_own, p90_own, _) = errors(own);
    let (m_thesis, p90_thesis, _) = errors(compiled);
    println!("hanging walks: own table median {m_own:.3} / p90 {p90_own:.3} mm; thesis table {m_thesis:.3} / {p90_thesis:.3} mm");
    assert!(Check::at_most("hanging walks, the model's own table: p90 final error (mm), the issue's bar", p90_own, 1.0).pass);
    assert!(Check::at_most("hanging walks: own-table median (mm), bound = the thesis table's", m_own, m_thesis).pass);
    // The goal recipe trained on the hanging robot with that table (report/goal_conditioned_hanging/).
    let ckpt = concat!(env!("CARGO_MANIFEST_DIR"), "/../report/goal_conditioned_hanging/policy.ckpt.gz");
    let table = format!("env.observation.goal_table={TABLE}");
    let (ppo, pcfg) = softrod::rl::load_policy(ckpt, &[table]).unwrap();
    let greedy = || Box::new(softrod::rl::Greedy(&ppo)) as Box<dyn Controller + '_>;
    let fe: Vec<f64> = goal::reach(&pcfg, &greedy, &targets).unwrap().iter().map(|e| 1e3 * e.final_error()).collect();
    let (m, p90, _) = goal::summary(&fe);
    println!("hanging walks: the hanging policy median {m:.3} / p90 {p90:.3} mm");
    assert!(Check::at_most("hanging walks, the policy trained on the hanging robot: p90 final error (mm), the issue's bar", p90, 1.0).pass);
    assert!(Check::at_most("hanging walks: the hanging policy's median (mm), bound = the thesis table's encoder", m, m_thesis).pass);
}

/// The learned late nudges for the model at hand: the network the same command fits on the
/// hanging robot's nudge expert (`cargo run --release --example nudge_net -- --config
/// configs/thesis.yaml --set 'forcing.gravity=[0, 0, 9.80665]' --table
/// data/lattice_tips_hanging.csv.gz --families data/targets/hanging --count 500`,
/// `report/goal_conditioned_hanging/nudge_net.json.gz`) with the hanging table's encoder: nearer
/// than that encoder alone at the median and p90 on the hanging robot's ramps, walks and settled
/// families, and the bar on its walks.
#[test]
fn the_learned_nudges_of_the_model_place_its_family_targets_nearer_than_its_encoder() {
    use softrod::control::learned_nudge::LearnedNudgeController;
    use softrod::control::nudge_net::NudgeNet;
    let cfg = hanging();
    let own = GoalEncoder::for_table(Some(TABLE)).unwrap();
    let net = NudgeNet::load(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../report/goal_conditioned_hanging/nudge_net.json.gz"))).unwrap();
    let learned = || Box::new(LearnedNudgeController::new(own, &net, &cfg).unwrap()) as Box<dyn Controller + '_>;
    let plain = move || Box::new(EncoderController::new(own)) as Box<dyn Controller>;
    for family in [families::Family::Ramps, families::Family::Walks, families::Family::Settled] {
        let targets = goal::load_targets(&std::path::Path::new(FAMILIES).join(format!("{}.csv", family.name()))).unwrap();
        let summary = |make: &goal::MakeController| {
            let fe: Vec<f64> = goal::reach(&cfg, make, &targets).unwrap().iter().map(|e| 1e3 * e.final_error()).collect();
            goal::summary(&fe)
        };
        let (l, e) = (summary(&learned), summary(&plain));
        let name = family.name();
        println!("hanging {name}: median / p90 (mm): learned nudges {:.3} / {:.3}, its encoder alone {:.3} / {:.3}", l.0, l.1, e.0, e.1);
        assert!(Check::holds(&format!("hanging {name}: learned nudges median {:.3} mm < its encoder's {:.3} mm", l.0, e.0), l.0 < e.0, true).pass);
        assert!(Check::holds(&format!("hanging {name}: learned nudges p90 {:.3} mm < its encoder's {:.3} mm", l.1, e.1), l.1 < e.1, true).pass);
        if family == families::Family::Walks {
            assert!(Check::at_most(&format!("hanging {name}: learned nudges median (mm), issue 38's bar"), l.0, 0.3).pass);
            assert!(Check::at_most(&format!("hanging {name}: learned nudges p90 (mm), issue 38's bar"), l.1, 1.0).pass);
        }
    }
}
