//! Trained policies on other models than their own: the nominal thesis model, gravity on (the
//! upright rod under 9.80665 m/s^2 along -z) and K randomised models (the training section
//! below: E x [0.8, 1.2], damping x [0.5, 2], density x [0.9, 1.1], actuator gain x [0.8, 1.2],
//! 0.1 mm sensor noise), each policy's deterministic episode from its own target. Also the
//! nominally trained run-4 policy against the gravity magnitude. Writes report/robustness.md and
//! report/robustness_gravity.png.
//!
//!     cargo run --release --example robustness [-- --models 100 --policies report/robustness/policies.tsv]
//!
//! The policy list (tab-separated: label, checkpoint) defaults to report/robustness/policies.tsv.

use rayon::prelude::*;
use softrod::control::stats::quantile;
use softrod::env::DomainRandomization;
use softrod::report::{Figure, Series, Table};
use softrod::rl::{evaluate_models, evaluate_with, load_policy};
use softrod::Config;

const G: f64 = 9.80665;

/// The randomised-model set every policy is evaluated on (and the DR policies trained with).
fn randomization() -> DomainRandomization {
    DomainRandomization {
        youngs_modulus: Some([0.8, 1.2]),
        damping: Some([0.5, 2.0]),
        density: Some([0.9, 1.1]),
        actuator_gain: Some([0.8, 1.2]),
        observation_noise: 1e-4,
    }
}

/// The nominal model of a policy's stored config: no gravity, no randomisation.
fn nominal(cfg: &Config) -> Config {
    let mut c = cfg.clone();
    c.forcing.gravity = None;
    c.domain_randomization = None;
    c
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).cloned();
    let k: usize = arg("--models").and_then(|s| s.parse().ok()).unwrap_or(100);
    let list = arg("--policies").unwrap_or_else(|| "report/robustness/policies.tsv".into());
    let text = std::fs::read_to_string(&list).unwrap_or_else(|e| panic!("{list}: {e}"));
    let policies: Vec<(String, String)> = text
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| {
            let (a, b) = l.split_once('\t').unwrap_or_else(|| panic!("{list}: `{l}` is not `label<TAB>checkpoint`"));
            (a.to_string(), b.to_string())
        })
        .collect();
    let mut table = Table::new([
        "policy (trained on)",
        "nominal model: final error (mm)",
        "gravity on: final error (mm)",
        &format!("{k} randomised models: median / p90 / max (mm)"),
        "randomised: blew up",
    ]);
    for (label, ckpt) in &policies {
        let (ppo, cfg) = load_policy(ckpt, &[]).unwrap_or_else(|e| panic!("{ckpt}: {e}"));
        let base = nominal(&cfg);
        let mut gravity = base.clone();
        gravity.forcing.gravity = Some([0.0, 0.0, -G]);
        let mut randomised = base.clone();
        randomised.domain_randomization = Some(randomization());
        let e_nominal = evaluate_with(&ppo, &base, 0).expect("nominal episode");
        let e_gravity = evaluate_with(&ppo, &gravity, 0).expect("gravity episode");
        let runs = evaluate_models(&ppo, &randomised, 1000, k).expect("randomised episodes");
        let errs: Vec<f64> = runs.iter().map(|r| 1e3 * r.episode.final_error()).collect();
        let q = |p| quantile(&errs, p).unwrap_or(f64::NAN);
        let blew = runs.iter().filter(|r| r.episode.blowup.is_some()).count();
        let mm = |e: &softrod::episode::Episode| format!("{:.3}{}", 1e3 * e.final_error(), if e.blowup.is_some() { " (blew up)" } else { "" });
        println!("{label}: nominal {}, gravity {}, randomised median {:.3} p90 {:.3} max {:.3} mm", mm(&e_nominal), mm(&e_gravity), q(0.5), q(0.9), q(1.0));
        table.push([label.clone(), mm(&e_nominal), mm(&e_gravity), format!("{:.3} / {:.3} / {:.3}", q(0.5), q(0.9), q(1.0)), format!("{blew} of {k}")]);
    }

    // The nominally trained run-4 policy (the first in the list) against the gravity magnitude.
    let (label0, ckpt0) = &policies[0];
    let (ppo, cfg) = load_policy(ckpt0, &[]).expect("first policy");
    let gs = [0.0, 0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 7.6254, 8.0, 9.0, G];
    let sweep: Vec<(f64, f64)> = gs
        .par_iter()
        .map(|&g| {
            let mut c = nominal(&cfg);
            c.forcing.gravity = (g > 0.0).then_some([0.0, 0.0, -g]);
            (g, 1e3 * evaluate_with(&ppo, &c, 0).expect("episode").final_error())
        })
        .collect();
    let fig = Figure::new(format!("{label0}: final tip error against gravity"), "gravity along -z (m/s^2)", "final tip error (mm)")
        .with_scales(softrod::report::Scale::Linear, softrod::report::Scale::Log)
        .with(Series::line_points("deterministic policy, one episode per g", sweep.clone()));
    fig.save_png("report/robustness_gravity.png").expect("writing report/robustness_gravity.png");

    // Is target B reachable under gravity? The open-loop optimum (search with the simulator as
    // the model: ramp grid, overshoot ramps, greedy; no CEM) on the thesis model and with gravity.
    let budget = softrod::control::optimum::Budget { coarse_step: 5, max_ramp: 60, greedy_passes: 1, greedy_steps: 60 * 60, cem: None };
    let mut reach = Table::new(["model", "target", "open-loop optimum: final tip error (mm)"]);
    for (model, gravity) in [("no gravity (the thesis)", None), ("upright, gravity on", Some([0.0, 0.0, -G]))] {
        for (name, target) in [("B (runs 1B-4)", softrod::rl::TARGET_B), ("A (runs 1-3)", softrod::rl::TARGET_A)] {
            let mut c = Config::thesis();
            c.forcing.gravity = gravity;
            let r = softrod::control::optimum::search(&c, target, &[softrod::control::optimum::Objective::FinalError], &budget).expect("search").remove(0);
            println!("optimum, {model}, target {name}: {:.3} mm", 1e3 * r.best.final_error());
            reach.push([model.to_string(), name.to_string(), format!("{:.3}", 1e3 * r.best.final_error())]);
        }
    }

    let mut md = String::from("# Policies on other models than their own\n\n");
    md.push_str("Written by `cargo run --release --example robustness` from the checkpoints in ");
    md.push_str(&format!("`{list}`. Each policy acts deterministically (argmax) from the thesis' initial state on its own target. "));
    md.push_str("*Nominal*: the thesis model. *Gravity on*: the same upright rod under 9.80665 m/s^2 along -z. ");
    md.push_str(&format!("*Randomised*: {k} models reset with seeds 1000..{}, each with E x U[0.8, 1.2], damping x U[0.5, 2], density x U[0.9, 1.1], ", 1000 + k - 1));
    md.push_str("actuator gain x U[0.8, 1.2] and 0.1 mm Gaussian noise on every observed node coordinate (the `domain_randomization` section the randomised policies trained with). ");
    md.push_str("Quantiles are nearest-rank. Every policy is its recipe's final policy for seed 0 (no selection).\n\n");
    md.push_str(&table.to_markdown());
    md.push_str(&format!(
        "\n\nThe thesis rod cannot stand upright under Earth gravity: its self-weight exceeds Greenhill's buckling load (q L^3 = 7.837 EI, \
         g_c = 7.63 m/s^2; `validation/REPORT.md`, gravity sections). `{label0}` against the gravity magnitude ![](robustness_gravity.png):\n\n"
    ));
    let mut t = Table::new(["g (m/s^2)", "final tip error (mm)"]);
    for (g, e) in &sweep {
        t.push([format!("{g:.4}"), format!("{e:.3}")]);
    }
    md.push_str(&t.to_markdown());
    md.push_str("\n\nCan the targets be reached with gravity on at all? The open-loop optimum, a search with the simulator as the model \
        (`softrod::control::optimum`: ramp grid every 5 control steps up to 0.6 N, overshoot ramps, one greedy pass; no CEM, so an upper bound on the best final error):\n\n");
    md.push_str(&reach.to_markdown());
    md.push('\n');
    std::fs::write("report/robustness.md", md).expect("writing report/robustness.md");
    println!("wrote report/robustness.md and report/robustness_gravity.png");
}
