//! softrod's half of the MuJoCo cable anchor (`benches/compare_mujoco.sh`): the thesis rod
//! (n = 30, clamped, actuators idle, thesis damping or `--damping C`) under a transverse tip force switched on
//! at t = 0 and held, run to `--T` seconds (default 20: with the thesis damping the bending creeps
//! to rest over ~10 s) at each time step of a scan. Per dt: stable or the
//! blow-up, the tip at T, and the wall time per simulated second (best of 3). The converged tip
//! is the smallest dt's; a dt passes when stable and within 1 % of the tip's displacement from it.
//!
//!     cargo run --release --example cable_anchor [-- --fx 0.005 --T 20 --damping 0.1 --json PATH]

use softrod::{Config, Simulation};
use std::time::Instant;

fn arg(name: &str, default: f64) -> f64 {
    std::env::args().skip_while(|a| a != name).nth(1).and_then(|s| s.parse().ok()).unwrap_or(default)
}

struct Row {
    dt: f64,
    outcome: Result<[f64; 3], String>,
    /// The tip every 0.1 s (the transient), from the last timed repeat.
    samples: Vec<[f64; 3]>,
    wall_per_sim_s: f64,
}

fn run(cfg: &Config, dt: f64, fx: f64, t_end: f64) -> Row {
    let mut cfg = cfg.clone();
    cfg.time.dt = Some(dt);
    cfg.time.dt_factor = None;
    // Sampled every 0.1 s, which dt need not divide: the run stops at the step nearest each
    // sample time (the same times for every dt to within dt / 2).
    let n_samples = (t_end / 0.1).round() as u64;
    let steps_at = |k: u64| ((k as f64 * 0.1) / dt).round() as u64;
    let steps = steps_at(n_samples);
    let mut best = f64::INFINITY;
    let mut outcome = Err("not run".to_string());
    let mut samples = Vec::new();
    for _ in 0..3 {
        let mut sim = match Simulation::new(&cfg) {
            Ok(s) => s,
            Err(e) => return Row { dt, outcome: Err(e.to_string()), samples, wall_per_sim_s: f64::NAN },
        };
        sim.add_forcing(softrod::forcing::TipForce::new([fx, 0.0, 0.0]).unwrap());
        samples.clear();
        let start = Instant::now();
        let mut r = Ok(());
        for k in 1..=n_samples {
            r = sim.run(steps_at(k) - steps_at(k - 1));
            if r.is_err() {
                break;
            }
            samples.push(sim.tip());
        }
        best = best.min(start.elapsed().as_secs_f64());
        outcome = r.map(|_| sim.tip()).map_err(|e| e.to_string());
        if outcome.is_err() {
            break;
        }
    }
    Row { dt, outcome, samples, wall_per_sim_s: best / (steps as f64 * dt) }
}

fn main() {
    let (fx, t_end) = (arg("--fx", 0.005), arg("--T", 20.0));
    let json = std::env::args().skip_while(|a| a != "--json").nth(1);
    let mut cfg = Config::thesis();
    cfg.damping.constant = arg("--damping", cfg.damping.constant);
    let rest = Simulation::new(&cfg).expect("thesis config").tip();
    let dts = [1e-5, 2e-5, 5e-5, 1e-4, 1.6667e-4, 2e-4, 3e-4, 4e-4, 4.5e-4, 5e-4, 7e-4, 1e-3, 2e-3];
    let rows: Vec<Row> = dts.iter().map(|&dt| run(&cfg, dt, fx, t_end)).collect();
    let converged = *rows[0].outcome.as_ref().expect("the smallest dt is stable");
    let moved = dist(converged, rest);
    println!("softrod {} ({} kernels, {} arithmetic), Fx = {fx} N, T = {t_end} s, damping constant {}", env!("CARGO_PKG_VERSION"), softrod::sim::simd_path(), softrod::sim::ARITHMETIC, cfg.damping.constant);
    println!("converged tip (dt = {:e} s): [{:.12e}, {:.12e}, {:.12e}] m, moved {:.6e} m", rows[0].dt, converged[0], converged[1], converged[2], moved);
    println!("dt (s) | stable | tip error / displacement | trajectory error / displacement (every 0.1 s) | wall s per simulated s");
    let mut largest = None;
    let mut largest_traj = None;
    let mut entries = Vec::new();
    for r in &rows {
        let (stable, rel, why) = match &r.outcome {
            Ok(tip) => (true, dist(*tip, converged) / moved, String::new()),
            Err(e) => (false, f64::NAN, e.clone()),
        };
        let traj = if stable { r.samples.iter().zip(&rows[0].samples).map(|(a, b)| dist(*a, *b)).fold(0.0, f64::max) / moved } else { f64::NAN };
        let pass = stable && rel <= 0.01;
        if pass {
            largest = Some(r);
        }
        if stable && traj <= 0.01 {
            largest_traj = Some(r);
        }
        println!(
            "{:e} | {} | {} | {} | {:.4e}",
            r.dt,
            if stable { "yes" } else { "no" },
            if stable { format!("{rel:.2e}") } else { why.clone() },
            if stable { format!("{traj:.2e}") } else { "-".into() },
            r.wall_per_sim_s
        );
        let tip = r.outcome.as_ref().map(|t| format!("[{:.12e}, {:.12e}, {:.12e}]", t[0], t[1], t[2])).unwrap_or_else(|_| "null".into());
        entries.push(format!(
            "{{\"dt\": {:e}, \"stable\": {stable}, \"passes\": {pass}, \"relative_tip_error\": {}, \"relative_trajectory_error\": {}, \"tip\": {tip}, \"wall_s_per_sim_s\": {:e}, \"blow_up\": {:?}}}",
            r.dt,
            if stable { format!("{rel:e}") } else { "null".into() },
            if stable { format!("{traj:e}") } else { "null".into() },
            r.wall_per_sim_s,
            why
        ));
    }
    let l = largest.expect("the smallest dt passes");
    let lt = largest_traj.expect("the smallest dt passes");
    println!("largest passing dt: {:e} s, {:.4e} wall s per simulated s", l.dt, l.wall_per_sim_s);
    println!("largest dt with the trajectory within 1 %: {:e} s, {:.4e} wall s per simulated s", lt.dt, lt.wall_per_sim_s);
    if let Some(path) = json {
        let text = format!(
            "{{\"code\": \"softrod\", \"version\": \"{}\", \"kernels\": \"{}\", \"arithmetic\": \"{}\", \"fx\": {fx}, \"T\": {t_end}, \"damping_constant\": {}, \"converged_tip\": [{:.12e}, {:.12e}, {:.12e}], \"largest_passing_dt\": {:e}, \"largest_passing_wall_s_per_sim_s\": {:e}, \"largest_trajectory_dt\": {:e}, \"largest_trajectory_wall_s_per_sim_s\": {:e}, \"rows\": [{}]}}\n",
            env!("CARGO_PKG_VERSION"),
            softrod::sim::simd_path(),
            softrod::sim::ARITHMETIC,
            cfg.damping.constant,
            converged[0],
            converged[1],
            converged[2],
            l.dt,
            l.wall_per_sim_s,
            lt.dt,
            lt.wall_per_sim_s,
            entries.join(", ")
        );
        std::fs::write(&path, text).unwrap_or_else(|e| panic!("writing {path}: {e}"));
    }
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}
