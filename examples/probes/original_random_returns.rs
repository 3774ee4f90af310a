//! Returns of an untrained policy in the original cases: softrod's side of
//! `validation/reference/elastica_original/random_returns.py` (the same actions: per entry
//! Irwin-Hall's sum of 12 SplitMix64 uniforms minus 6, clipped to [-1, 1]; episode e of case c
//! uses action seed 1000 c + e). Case 3's env is fixed, so its episodes pair with the original's
//! action for action; cases 1, 2 and 4 draw their target or nest from softrod's stream (seed e),
//! the original from np.random, so only their distributions compare.
//!
//! cargo run --release --example original_random_returns -- --cases 3 --episodes 20 [--knots 0.4,0.9] > returns.csv

use softrod::arm::{OriginalCase, OriginalConfig, OriginalEnv};
use softrod::rng::SplitMix64;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).cloned();
    let cases = arg("--cases").unwrap_or_else(|| "1,2,3,4".into());
    let episodes: u64 = arg("--episodes").and_then(|s| s.parse().ok()).unwrap_or(20);
    // --knots 0.4,0.9: the control points where cases 3-4's code had them before 2020-11-02.
    let knots: Option<Vec<f64>> = arg("--knots").map(|s| s.split(',').map(|v| v.parse().unwrap_or(f64::NAN)).collect());
    println!("case,episode,actions,return,blown_up");
    for c in cases.split(',') {
        let (case, k) = match c {
            "1" => (OriginalCase::Tracking, 1),
            "2" => (OriginalCase::Reaching, 2),
            "3" => (OriginalCase::StructuredObstacles, 3),
            "4" => (OriginalCase::RandomObstacles, 4),
            _ => {
                eprintln!("--cases: a comma-separated list of 1, 2, 3, 4");
                std::process::exit(2)
            }
        };
        for e in 0..episodes {
            let mut cfg = OriginalConfig::of(case);
            cfg.control_point_fractions = knots.clone();
            let mut env = OriginalEnv::with_config(cfg).unwrap_or_else(|e| {
                eprintln!("{e}");
                std::process::exit(2)
            });
            env.reset(Some(e));
            let dim = env.action_dim();
            let mut rng = SplitMix64::new(1000 * k + e);
            let (mut total, mut n) = (0.0, 0u64);
            loop {
                let a: Vec<f64> = (0..dim)
                    .map(|_| {
                        let mut s = 0.0;
                        for _ in 0..12 {
                            s += rng.next_f64();
                        }
                        (s - 6.0).clamp(-1.0, 1.0)
                    })
                    .collect();
                let s = env.step(&a).unwrap();
                total += s.reward;
                n += 1;
                if s.terminated || s.truncated {
                    println!("{k},{e},{n},{total:?},{}", u8::from(s.terminated));
                    break;
                }
            }
        }
    }
}
