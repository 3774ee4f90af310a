//! The original case 3 pressed into its nest (validation's `case3_push` actions) run three times
//! by softrod: as it is, and with dt one ulp longer and shorter. Round-off alone parts the runs
//! (the 0.1 contact kernel's normal force switches on and off with the gap), node speeds reach
//! tens of m/s, and whether an episode blows up is decided by that chaos.
//!
//! cargo run --release --example original_twins

use softrod::arm::{OriginalCase, OriginalConfig, OriginalEnv};
use softrod::rng::SplitMix64;
fn main() {
    for (label, eps) in [("main", 0.0), ("twin", f64::EPSILON), ("twin2", -f64::EPSILON)] {
        let mut cfg = OriginalConfig::of(OriginalCase::StructuredObstacles);
        cfg.dt *= 1.0 + eps;
        let mut env = OriginalEnv::with_config(cfg).unwrap();
        env.reset(None);
        let mut rng = SplitMix64::new(301);
        let mut maxv: f64 = 0.0;
        for k in 1..=3571 {
            let a: Vec<f64> = (0..2).map(|_| 0.6 + 0.4 * rng.next_f64()).collect();
            let s = env.step(&a).unwrap();
            let v = env.simulation().rod.velocity.x.iter().map(|x| x.abs()).fold(0.0, f64::max);
            maxv = maxv.max(v);
            if s.terminated || s.truncated || k % 500 == 0 {
                println!("{label} {k}: term {} trunc {} tip {:?} reward {:.3} max |vx| so far {maxv:.3}", s.terminated, s.truncated, env.simulation().tip(), s.reward);
                if s.terminated || s.truncated { break; }
            }
        }
    }
}
