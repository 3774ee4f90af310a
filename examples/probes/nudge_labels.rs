//! What a goal policy does in the nudge expert's window: on training targets of a family, the
//! policy acts (argmax); at each of the last `lattice::nudge::WINDOW` steps it prints the nudge
//! expert's label on that state (as the DAgger rounds label it) and the policy's per-actuator
//! probabilities of raise / lower.
//!
//!     cargo run --release --example nudge_labels -- --checkpoint CKPT [--family walks] [--count 5]

use ndarray::Array2;
use softrod::control::families::{self, Family};
use softrod::env::Env;
use softrod::lattice::nudge::WINDOW;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |n: &str| args.iter().position(|a| a == n).and_then(|i| args.get(i + 1)).cloned();
    let (ppo, cfg) = softrod::rl::load_policy(arg("--checkpoint").expect("--checkpoint CKPT"), &[]).expect("checkpoint");
    let family = match arg("--family").as_deref().unwrap_or("walks") {
        "ramps" => Family::Ramps,
        "settled" => Family::Settled,
        _ => Family::Walks,
    };
    let count: usize = arg("--count").map(|v| v.parse().unwrap()).unwrap_or(5);
    let targets = families::targets(&cfg, family, 777, count).unwrap();
    let steps = cfg.env.max_episode_steps as usize;
    for (i, &x) in targets.iter().enumerate() {
        let fixed = softrod::control::config_for(&cfg, x, cfg.env.reward.scenario).unwrap();
        let mut env = Env::new(&fixed).unwrap();
        let (mut obs, _) = env.reset(Some(0));
        let mut nudges = 0;
        for t in 0..steps {
            let mut o = Array2::from_shape_fn((1, obs.len()), |(_, j)| obs[j]);
            ppo.normalize(&mut o);
            let mode = ppo.policy.act(o.view(), None).actions;
            let label = env.nudge_expert_action().unwrap().unwrap();
            if t + WINDOW >= steps {
                // Per actuator: log p(a) - log p(mode) over a, the others at the mode.
                let probs: Vec<String> = (0..4)
                    .map(|j| {
                        let lp: Vec<f64> = (0..3)
                            .map(|a| {
                                let mut acts = mode.clone();
                                acts[[0, j]] = a as f64;
                                ppo.policy.evaluate(o.view(), acts.view()).log_prob[0]
                            })
                            .collect();
                        let m = lp.iter().cloned().fold(f64::MIN, f64::max);
                        let z: f64 = lp.iter().map(|l| (l - m).exp()).sum();
                        format!("{:.2}/{:.2}", (lp[1] - m).exp() / z, (lp[2] - m).exp() / z)
                    })
                    .collect();
                let l: Vec<u8> = label[..4].to_vec();
                if l.iter().any(|&a| a != 0) {
                    nudges += 1;
                }
                println!("target {i} step {t}: expert {l:?}, policy {:?}, p(raise)/p(lower) {}", mode.row(0).to_vec(), probs.join(" "));
            }
            let a: Vec<u8> = mode.row(0).iter().map(|&v| v as u8).collect();
            let r = env.step(&a).unwrap();
            obs = r.obs;
            if r.terminated || r.truncated {
                println!("target {i}: final error {:.3} mm, {nudges} window steps with an expert nudge", 1e3 * r.info.tip_error);
                break;
            }
        }
    }
}
