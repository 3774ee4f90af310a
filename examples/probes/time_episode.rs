//! Times the episode that `validation/reference/time_pyelastica.py` times in PyElastica:
//! n = 30, 60060 steps, raise F3 during the first 1000 steps, then hold; the 11-node
//! observation is copied after every control step. Best of `--reps` (default 5).
//!
//!     cargo run --release --example time_episode [-- --reps 5] [-- --obstacle cylinder|sphere|plane]
//!
//! With `--obstacle`, the contact episode of `time_pyelastica.py --obstacle`: the obstacle of the
//! reference contact run of that kind (validation/reference/generate.py, CYLINDER, SPHERE, the
//! wall) and F3 raised for the first 28 control steps instead of one, so the rod presses on it.
//!     cargo run --release --features pyelastica-bits --example time_episode   # PyElastica's arithmetic

use softrod::{Config, Simulation};
use std::time::Instant;

fn main() {
    let arg = |flag: &str| std::env::args().skip_while(|a| a != flag).nth(1);
    let reps: usize = arg("--reps").and_then(|s| s.parse().ok()).unwrap_or(5);
    let obstacle = arg("--obstacle");
    let entry = match obstacle.as_deref() {
        None => None,
        Some("cylinder") => Some("{kind: cylinder, start: [0.06, -0.04, 0.075], direction: [0, 1, 0], length: 0.08, radius: 0.005, k: 1.0e3, nu: 0.1}"),
        Some("sphere") => Some("{kind: sphere, center: [0.075, 0, 0.025], radius: 0.008, k: 1.0e3, nu: 0.1}"),
        Some("plane") => Some("{kind: plane, origin: [0.05, 0, 0], normal: [-1, 0, 0], k: 1.0e3, nu: 0.1}"),
        Some(o) => {
            eprintln!("--obstacle: {o} is not cylinder, sphere or plane");
            std::process::exit(2);
        }
    };
    let press = if entry.is_some() { 28 } else { 1 };
    let cfg = match entry {
        None => Config::thesis(),
        Some(e) => Config::from_yaml_with_overrides(&Config::thesis().to_yaml(), "thesis", &[format!("obstacles=[{e}]")]).expect("a valid obstacle"),
    };
    let fresh = Simulation::new(&cfg).expect("thesis config");
    let nodes: Vec<usize> = (0..=10).map(|i| ((i * cfg.rod.n_elements) as f64 / 10.0).round() as usize).collect();
    let mut best = f64::INFINITY;
    let mut tip = [0.0; 3];
    let mut obs = vec![0.0; 36];
    let mut contact_steps = 0;
    for _ in 0..reps {
        let mut sim = fresh.clone();
        let start = Instant::now();
        for call in 0..61 {
            let u: &[i8] = if call < press { &[0, 0, 1, 0] } else { &[0, 0, 0, 0] };
            sim.actuation.set_commands(u).unwrap();
            sim.run(if call < 60 { 1000 } else { 60 }).expect("stable");
            for (i, &j) in nodes.iter().enumerate() {
                obs[3 * i..3 * i + 3].copy_from_slice(&sim.rod.position.get(j));
            }
            obs[33..36].copy_from_slice(&sim.rod.tip_velocity());
        }
        best = best.min(start.elapsed().as_secs_f64());
        tip = sim.tip();
        contact_steps = sim.take_contact_steps();
        std::hint::black_box(&obs);
    }
    println!("softrod_episode_s={best:.6}");
    println!("softrod_steps_per_s={:.1}", 60060.0 / best);
    println!("final_tip={:.17e},{:.17e},{:.17e}", tip[0], tip[1], tip[2]);
    if obstacle.is_some() {
        println!("contact_steps={contact_steps}");
    }
    println!("softrod_simd={}", softrod::sim::simd_path());
    println!("softrod_arithmetic={}", softrod::sim::ARITHMETIC);
}
