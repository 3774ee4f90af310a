//! Times the episode that `validation/reference/time_pyelastica.py` times in PyElastica:
//! n = 30, 60060 steps, raise F3 during the first 1000 steps, then hold; the 11-node
//! observation is copied after every control step. Best of `--reps` (default 5).
//!
//!     cargo run --release --example time_episode [-- --reps 5]
//!     cargo run --release --features pyelastica-bits --example time_episode   # PyElastica's arithmetic

use softrod::{Config, Simulation};
use std::time::Instant;

fn main() {
    let reps: usize = std::env::args().skip_while(|a| a != "--reps").nth(1).and_then(|s| s.parse().ok()).unwrap_or(5);
    let cfg = Config::thesis();
    let fresh = Simulation::new(&cfg).expect("thesis config");
    let nodes: Vec<usize> = (0..=10).map(|i| ((i * cfg.rod.n_elements) as f64 / 10.0).round() as usize).collect();
    let mut best = f64::INFINITY;
    let mut tip = [0.0; 3];
    let mut obs = vec![0.0; 36];
    for _ in 0..reps {
        let mut sim = fresh.clone();
        let start = Instant::now();
        for call in 0..61 {
            let u: &[i8] = if call == 0 { &[0, 0, 1, 0] } else { &[] };
            sim.actuation.set_commands(u).unwrap();
            sim.run(if call < 60 { 1000 } else { 60 }).expect("stable");
            for (i, &j) in nodes.iter().enumerate() {
                obs[3 * i..3 * i + 3].copy_from_slice(&sim.rod.position.get(j));
            }
            obs[33..36].copy_from_slice(&sim.rod.tip_velocity());
        }
        best = best.min(start.elapsed().as_secs_f64());
        tip = sim.tip();
        std::hint::black_box(&obs);
    }
    println!("softrod_episode_s={best:.6}");
    println!("softrod_steps_per_s={:.1}", 60060.0 / best);
    println!("final_tip={:.17e},{:.17e},{:.17e}", tip[0], tip[1], tip[2]);
    println!("softrod_simd={}", softrod::sim::simd_path());
    println!("softrod_arithmetic={}", softrod::sim::ARITHMETIC);
}
