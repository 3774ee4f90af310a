//! The environment under arbitrary (validated) parameters and arbitrary action sequences: every
//! step returns finite observations and rewards, or ends the episode (terminated, with a reason),
//! and never panics.
#![no_main]
use libfuzzer_sys::fuzz_target;
use softrod::{Config, Env};

fuzz_target!(|data: &[u8]| {
    if data.len() < 6 {
        return;
    }
    let mut cfg = Config::thesis();
    // Parameters within their validated ranges, from the first bytes.
    cfg.rod.n_elements = 2 + (data[0] as usize % 40);
    cfg.time.dt_factor = Some(0.01 + (data[1] as f64 / 255.0) * 0.5); // includes unstable steps
    cfg.damping.constant = [0.0, 0.1, 1.0, 10.0, 1000.0][data[2] as usize % 5];
    cfg.actuation.steps_per_control = 1 + (data[3] as u64 % 50);
    cfg.actuation.rate_per_step = (data[4] as f64) * 1e-4;
    cfg.env.max_episode_steps = 1 + (data[5] as u64 % 30);
    let Ok(mut env) = Env::new(&cfg) else { return };
    env.reset(Some(data[0] as u64));
    for chunk in data[6..].chunks(4) {
        let action: Vec<u8> = chunk.iter().map(|b| b % 4).collect(); // 3 is out of range on purpose
        match env.step(&action) {
            Ok(r) => {
                assert!(r.reward.is_finite() || r.terminated);
                if !r.terminated {
                    assert!(r.obs.iter().all(|x| x.is_finite()));
                }
                if r.terminated {
                    assert!(r.info.blowup.is_some());
                }
                if r.terminated || r.truncated {
                    env.reset(None);
                }
            }
            Err(_) => {
                if env.needs_reset() {
                    env.reset(None);
                }
            }
        }
    }
});
