//! softrod against PyElastica 0.3.3, trajectory by trajectory: the tip every 100 steps over the
//! whole run. Tolerance 1e-8 m (the simulator issue's bound); the printed deviations show the
//! real margin (round-off: ~1e-11 m in the default fused arithmetic, ~1e-14 m with the feature
//! `pyelastica-bits`, which does PyElastica's arithmetic in its order).
//!
//! Every scenario runs with `Simulation::run` (leapfrog, what the environment uses: ~1e-12 m,
//! the round-off of one full drift in place of two half drifts, accumulated over 60000 steps);
//! two also run with `Simulation::step` (PyElastica's literal two half drifts: ~1e-14 m).
//!
//! `data/*.full.csv` come from `reference/generate.py` (17 digits); `shared/*.csv` are the
//! project's shared PyElastica runs (9 digits, so they agree to ~5e-11 m at best).

use validation::{max_tip_deviation, reference, reference_cases, reference_commands, thesis_with, Check, Drive, Scenario};

const TOL: f64 = 1e-8;

fn check(name: &str, scenario: Scenario, files: &[&str]) {
    check_run(name, scenario.run(), files);
}

fn check_run(name: &str, run: validation::Run, files: &[&str]) {
    assert!(run.blowup.is_none(), "{name}: {:?}", run.blowup);
    for f in files {
        let dev = max_tip_deviation(&reference(f), &run.samples);
        Check::at_most(&format!("{name} vs {f}: max tip deviation (m)"), dev, TOL).assert();
    }
}

#[test]
fn single_action_thesis() {
    let s = Scenario::new(thesis_with(&[]), Drive::CommandFor { u: vec![0, 0, 1, 0], steps: 1000 }, 60060);
    check("single action", s, &["data/exp4_single_action_thesis.full.csv", "shared/exp4_single_action_thesis.csv"]);
}

/// PyElastica's own sequence (two half drifts per step): the first and the last reference case
/// (single action, mixed commands), as in the validation report.
#[test]
fn step_by_step_single_action_and_mixed_commands() {
    let cases = reference_cases();
    for (name, scenario, files) in [&cases[0], &cases[cases.len() - 1]] {
        check_run(&format!("{name}, step by step"), scenario.run_step_by_step(), files);
    }
}

/// The round-off cross-check: with PyElastica's arithmetic (feature `pyelastica-bits`) the same
/// sequence does the same operations in the same order, so the only differences left are libm's
/// last-bit choices (exp, acos, sqrt) and they stay below 1e-13 m over 60000 steps (measured
/// ~3e-14 m). Reordering the rounding alone (the fused default build) gives ~6e-12 m, so this
/// bound tells "the same arithmetic" from "a different one". Compared with the 17-digit files
/// only; the shared 9-digit files are rounded to 5e-11 m.
#[test]
fn step_by_step_round_off_cross_check() {
    if softrod::sim::ARITHMETIC != "pyelastica" {
        println!("skipped: this build's arithmetic is {}; run with --features softrod/pyelastica-bits", softrod::sim::ARITHMETIC);
        return;
    }
    let cases = reference_cases();
    for (name, scenario, files) in [&cases[0], &cases[cases.len() - 1]] {
        let run = scenario.run_step_by_step();
        assert!(run.blowup.is_none(), "{name}: {:?}", run.blowup);
        for f in files.iter().filter(|f| f.ends_with(".full.csv")) {
            let dev = max_tip_deviation(&reference(f), &run.samples);
            Check::at_most(&format!("{name}, step by step, PyElastica's arithmetic, vs {f}: max tip deviation (m)"), dev, 1e-13).assert();
        }
    }
}

#[test]
fn ramp_n30() {
    let s = Scenario::new(thesis_with(&[]), Drive::CommandFor { u: vec![0, 0, 1, 0], steps: 19800 }, 60060);
    check("ramp n=30", s, &["data/exp_ramp_n30_time.full.csv", "shared/exp_ramp_n30_time.csv"]);
}

/// The same force-versus-time ramp at n = 40 and 50: du = 0.06 N/s * dt per step for 3.3 s.
fn ramp(n: usize, ramp_steps: u64, total: u64, file: &str) {
    let mut cfg = thesis_with(&[&format!("rod.n_elements={n}")]);
    cfg.actuation.rate_per_step = 0.06 * cfg.dt();
    let s = Scenario::new(cfg, Drive::CommandFor { u: vec![0, 0, 1, 0], steps: ramp_steps }, total);
    check(&format!("ramp n={n}"), s, &[file]);
}

#[test]
fn ramp_n40() {
    ramp(40, 26400, 80080, "data/exp_ramp_n40_time.full.csv");
}

#[test]
fn ramp_n50() {
    ramp(50, 33000, 100100, "data/exp_ramp_n50_time.full.csv");
}

#[test]
fn step_force_low_damping() {
    let s = Scenario::new(thesis_with(&[]), Drive::ConstantForces(vec![0.0, 0.0, 0.1, 0.0]), 60000);
    check("0.1 N step, c = 0.1", s, &["data/exp3_damp_c0.1.full.csv", "shared/exp3_damp_c0.1.csv"]);
}

#[test]
fn step_force_high_damping() {
    let s = Scenario::new(thesis_with(&["damping.constant=1000"]), Drive::ConstantForces(vec![0.0, 0.0, 0.1, 0.0]), 60000);
    check(
        "0.1 N step, c = 1000",
        s,
        &["data/exp3_damp_c1000.full.csv", "shared/exp3_damp_c1000.csv", "data/exp2_dt_a0.05.full.csv", "shared/exp2_dt_a0.05.csv"],
    );
}

#[test]
fn axial_45_pa() {
    let mut s = Scenario::new(thesis_with(&["damping.constant=1"]), Drive::TipLoad([0.0, 0.0, 0.01145]), 240000);
    s.record_every = 1000;
    check("45 Pa axial, c = 1", s, &["data/exp1_axial_c1.full.csv", "shared/exp1_axial_c1.csv"]);
}

/// All four actuators with changing commands (numpy default_rng(7)), 60 control steps.
#[test]
fn mixed_actuators() {
    let rows = reference_commands("data/mixed_commands.csv");
    assert_eq!(rows.len(), 60);
    let s = Scenario::new(thesis_with(&[]), Drive::Schedule(rows), 60000);
    check("mixed commands", s, &["data/exp_mixed_n30.full.csv"]);
}
