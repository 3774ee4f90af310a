//! The encoder's velocity feed-forward ([`softrod::lattice::lead`]): tracking RMS against the
//! lead in control steps, on 20 training paths
//! (the config's path seed, held-out classes banned) and on the 20 held-out paths.
//!
//!     cargo run --release --example tracking_lead -- [LEAD ...]

use softrod::control::encoder_controller::EncoderController;
use softrod::control::goal;
use softrod::env::target::{path_ramps, path_through, PathSpec};
use softrod::episode::Controller;
use softrod::lattice::{heldout, GoalEncoder};
use softrod::{Config, Simulation};
use std::sync::Arc;

fn main() {
    let leads: Vec<u32> = std::env::args().skip(1).map(|a| a.parse().expect("a lead in control steps")).collect();
    let cfg = Config::thesis();
    let t = &cfg.env.target;
    let spec = PathSpec { waypoints: t.path_waypoints, step: t.path_step, max_ramp_steps: t.max_ramp_steps, speed: t.path_speed, seed: t.path_seed };
    let banned = heldout::load_default().unwrap().iter().map(|h| softrod::lattice::vector::canonical(&h.k)).collect();
    let initial = Simulation::new(&cfg).unwrap();
    let train: Vec<_> = (0..20).map(|p| Arc::new(path_through(&initial, path_ramps(&spec, p, 4, &banned), cfg.env.max_episode_steps, spec.speed))).collect();
    let held = goal::load_paths(&goal::default_paths_file(), t.path_speed).unwrap();
    let enc = GoalEncoder::shared().unwrap();
    for lead in if leads.is_empty() { vec![0, 3, 6, 7, 8, 9, 10, 11, 12] } else { leads } {
        let make = move || Box::new(EncoderController::new(enc).with_lead(lead)) as Box<dyn Controller + '_>;
        let rms = |paths: &[Arc<_>]| {
            let r: Vec<f64> = goal::track(&cfg, &make, paths).unwrap().iter().map(|e| 1e3 * e.rms_error()).collect();
            goal::summary(&r)
        };
        let (a, b) = (rms(&train), rms(&held));
        println!("lead {lead} steps: training paths RMS median {:.3} / worst {:.3} mm; held-out median {:.3} / worst {:.3} mm", a.0, a.2, b.0, b.2);
    }
}
