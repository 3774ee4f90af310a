//! The goal encoder of one model's lattice table played on another model's targets: the
//! compiled-in table (the thesis model) against a table written for the model at hand
//! (`goal_conditioned --write-table --config ... --table-out TABLE`), on that model's target
//! families (`goal_conditioned --write-families --config ... --families-out DIR`).
//!
//!     cargo run --release --example encoder_tables -- --config FILE [--set K=V ...] --table TABLE --families DIR

use softrod::control::encoder_controller::EncoderController;
use softrod::control::nudge_controller::NudgeController;
use softrod::control::{families, goal};
use softrod::episode::Controller;
use softrod::lattice::GoalEncoder;
use softrod::Config;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).cloned();
    let sets: Vec<String> = args.iter().enumerate().filter(|(i, _)| *i > 0 && args[i - 1] == "--set").map(|(_, v)| v.clone()).collect();
    let cfg = Config::load(&arg("--config").expect("--config FILE"), &sets).unwrap_or_else(|e| panic!("{e}"));
    let table = arg("--table").expect("--table TABLE");
    let dir = arg("--families").expect("--families DIR");
    let encoders = [("compiled-in table (thesis model)", GoalEncoder::shared().unwrap()), ("this model's table", GoalEncoder::for_table(Some(&table)).unwrap())];
    for family in families::Family::ALL {
        let file = std::path::Path::new(&dir).join(family.heldout_path().file_name().unwrap());
        if !file.exists() {
            continue; // e.g. the thesis' A and B, which belong to the thesis model
        }
        let targets = goal::load_targets(&file).unwrap_or_else(|e| panic!("{e}"));
        for (name, enc) in encoders {
            let make = move || Box::new(EncoderController::new(enc)) as Box<dyn Controller + '_>;
            let fe: Vec<f64> = goal::reach(&cfg, &make, &targets).unwrap().iter().map(|e| 1e3 * e.final_error()).collect();
            let (m, p90, max) = goal::summary(&fe);
            println!("{}: encoder alone, {name}: median {m:.3} / p90 {p90:.3} / max {max:.3} mm, {} of {} within 1 mm", family.name(), fe.iter().filter(|&&e| e <= 1.0).count(), fe.len());
        }
        let own = encoders[1].1;
        let nudge = || Box::new(NudgeController::new(own, &cfg).expect("the model")) as Box<dyn Controller + '_>;
        let fe: Vec<f64> = goal::reach(&cfg, &nudge, &targets).unwrap().iter().map(|e| 1e3 * e.final_error()).collect();
        let (m, p90, max) = goal::summary(&fe);
        println!("{}: nudge expert, this model's table and simulator: median {m:.3} / p90 {p90:.3} / max {max:.3} mm, {} of {} within 1 mm", family.name(), fe.iter().filter(|&&e| e <= 1.0).count(), fe.len());
    }
}
