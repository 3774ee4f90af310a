//! When the Elastica arm (gym-softrobot 0.3.0's numbers) blows up: 8 episodes of random control
//! points uniform in [-s, s], a new draw every `hold` actions, for cases 1 and 3.
//! `cargo run --release --example arm_blowups` (docs/elastica_benchmark.md has the table).

use softrod::arm::*;
fn main() {
    for case in [ArmTask::Tracking, ArmTask::StructuredObstacles] {
        for scale in [0.3, 0.5, 0.7, 1.0] {
            for hold in [1usize, 5, 20] {
                let mut env = ArmEnv::new(case.clone()).unwrap();
                let dim = env.action_dim();
                let mut rng = softrod::rng::SplitMix64::new(7);
                let (mut blow, mut lens) = (0, 0u64);
                for ep in 0..8 {
                    env.reset(Some(ep));
                    let mut a = vec![0.0; dim];
                    let mut k = 0;
                    loop {
                        if k % hold == 0 { a = (0..dim).map(|_| scale * (2.0 * rng.next_f64() - 1.0)).collect(); }
                        let s = env.step(&a).unwrap();
                        k += 1;
                        if s.terminated { blow += 1; break; }
                        if s.truncated { break; }
                    }
                    lens += k as u64;
                }
                println!("{:?} uniform +-{scale}, held {hold} actions: {blow}/8 blow up, mean length {}", case, lens / 8);
            }
        }
    }
}
