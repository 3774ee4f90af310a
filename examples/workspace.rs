//! The reachable workspace with and without gravity: the tip at the end of a 10 s episode
//! (60 control steps) after each actuator was raised for k ~ U{0..60} control steps and then
//! held (forces 0..0.6 N; the sampled-target pool's plan with the full range), for the thesis
//! rod without gravity, upright under gravity and hanging under gravity. Writes a figure (radial
//! distance from the axis vs height along the rest direction, so the three share one frame:
//! the hanging rod's targets are the upright ones mirrored) and prints, per model, the height
//! range and the distance from the thesis targets A and B (in that frame) to the nearest tip.
//!
//!     cargo run --release --example workspace [-- --points 300 --out report/workspace_gravity.png]

use rayon::prelude::*;
use softrod::env::TargetPool;
use softrod::report::{Figure, Series};
use softrod::rl::{TARGET_A, TARGET_B};
use softrod::{Config, Simulation};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).cloned();
    let points: usize = arg("--points").and_then(|s| s.parse().ok()).unwrap_or(300);
    let out = arg("--out").unwrap_or_else(|| "report/workspace_gravity.png".into());
    let g = 9.80665;
    let models: [(&str, [f64; 3], Option<[f64; 3]>, (u8, u8, u8)); 3] = [
        ("no gravity (the thesis)", [0.0, 0.0, 1.0], None, (40, 90, 200)),
        ("upright, gravity -z", [0.0, 0.0, 1.0], Some([0.0, 0.0, -g]), (200, 60, 40)),
        ("hanging, gravity -z", [0.0, 0.0, -1.0], Some([0.0, 0.0, -g]), (40, 150, 60)),
    ];
    let mut fig = Figure::new("Reachable tip positions after a 10 s episode", "distance from the rod's axis (mm)", "height along the rest direction (mm)");
    println!("model | height range along the rest direction (mm) | radial reach max (mm) | nearest to target A (mm) | nearest to target B (mm)");
    for (name, direction, gravity, color) in models {
        let mut cfg = Config::thesis();
        cfg.rod.direction = direction;
        cfg.forcing.gravity = gravity;
        let sim = Simulation::new(&cfg).expect("valid model");
        let pool = TargetPool::new(&sim, points, cfg.env.max_episode_steps, 60, 1);
        // In the rest-direction frame: z' = z d3_z (the rod's axis is the z axis either way).
        let tips: Vec<[f64; 3]> = (0..points).into_par_iter().map(|i| pool.point(i)).map(|p| [p[0], p[1], p[2] * direction[2]]).collect();
        let radial = |p: &[f64; 3]| (p[0] * p[0] + p[1] * p[1]).sqrt();
        let nearest = |t: [f64; 3]| tips.iter().map(|p| ((p[0] - t[0]).powi(2) + (p[1] - t[1]).powi(2) + (p[2] - t[2]).powi(2)).sqrt()).fold(f64::INFINITY, f64::min);
        let (zmin, zmax) = tips.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p[2]), b.max(p[2])));
        let rmax = tips.iter().map(radial).fold(0.0, f64::max);
        println!("{name} | {:.1} .. {:.1} | {:.1} | {:.2} | {:.2}", 1e3 * zmin, 1e3 * zmax, 1e3 * rmax, 1e3 * nearest(TARGET_A), 1e3 * nearest(TARGET_B));
        fig = fig.with(Series::points(name, tips.iter().map(|p| (1e3 * radial(p), 1e3 * p[2])).collect()).with_color(color));
    }
    let marks = |t: [f64; 3]| vec![(1e3 * (t[0] * t[0] + t[1] * t[1]).sqrt(), 1e3 * t[2])];
    fig = fig.with(Series::points("thesis target A", marks(TARGET_A)).with_color((0, 0, 0)));
    fig = fig.with(Series::points("thesis target B", marks(TARGET_B)).with_color((120, 120, 120)));
    fig.save_png(&out).unwrap_or_else(|e| panic!("writing {out}: {e}"));
    println!("wrote {out}");
}
