use softrod::integrator::{dynamic_step, kinematic_step};
use softrod::so3::exp_neg_skew;
use softrod::vec3::{matvec_t, matmul};
use softrod::{Rod, RodParams, Simulation};
use validation::{thesis_with, Drive, Scenario};

fn free_step(rod: &mut Rod, dt: f64) {
    kinematic_step(rod, 0.5 * dt);
    rod.compute_internal_loads();
    rod.update_accelerations();
    dynamic_step(rod, dt);
    kinematic_step(rod, 0.5 * dt);
    rod.zero_external_loads();
}

/// Deformed state: directors turned by phi(s), segments Q^T (g1, g2, 1 + eps) l0.
fn deform(rod: &mut Rod, amp: f64, keep_first: bool) {
    let n = rod.n;
    let l = rod.rest_lengths.iter().sum::<f64>();
    let mut s = 0.0;
    for k in 0..n {
        let sm = s + 0.5 * rod.rest_lengths[k];
        let u = sm / l;
        let phi = [amp * 3.0 * u * u, amp * 2.0 * (std::f64::consts::PI * u).sin(), amp * 1.5 * u];
        let phi = if keep_first && k == 0 { [0.0; 3] } else { phi };
        let q0 = rod.director.get(k);
        rod.director.set(k, matmul(&exp_neg_skew(phi), &q0));
        s += rod.rest_lengths[k];
    }
    for k in 0..n {
        let q = rod.director.get(k);
        let u = (k as f64 + 0.5) / n as f64;
        let loc = if keep_first && k == 0 { [0.0, 0.0, 1.0] } else { [amp * 0.01 * u, -amp * 0.02 * u, 1.0 + amp * 0.05 * (3.0 * u).cos()] };
        let d = matvec_t(&q, loc);
        let x = rod.position.get(k);
        let l0 = rod.rest_lengths[k];
        rod.position.set(k + 1, [x[0] + l0 * d[0], x[1] + l0 * d[1], x[2] + l0 * d[2]]);
    }
}

fn main() {
    let what = std::env::args().nth(1).unwrap_or_default();
    match what.as_str() {
        "static" => {
            let ei = 50000.0 * (std::f64::consts::PI * 0.009f64.powi(2)).powi(2) / (4.0 * std::f64::consts::PI);
            let ga = 27.0 / 28.0 * 50000.0 / 3.0 * std::f64::consts::PI * 0.009f64.powi(2);
            let f: f64 = std::env::args().nth(2).map(|s| s.parse().unwrap()).unwrap_or(1e-5);
            let c: &str = &std::env::args().nth(3).unwrap_or("0.04".into());
            let t: f64 = std::env::args().nth(4).map(|s| s.parse().unwrap()).unwrap_or(3.0);
            let timo = f * 1e-3 / (3.0 * ei) + f * 0.1 / ga;
            for n in [10, 20, 40, 80, 160] {
                let cfg = thesis_with(&[&format!("rod.n_elements={n}"), &format!("damping.constant={c}")]);
                let steps = (t / cfg.dt()).round() as u64;
                let t0 = std::time::Instant::now();
                let mut sim = Simulation::new(&cfg).unwrap();
                sim.tip_load = [f, 0.0, 0.0];
                let mut prev = 0.0;
                sim.run(steps - 1000).unwrap();
                prev = sim.tip()[0];
                sim.run(1000).unwrap();
                let x = sim.tip()[0];
                let nf = n as f64;
                let l0 = 0.1 / nf;
                let disc = f * l0.powi(3) * nf * (nf - 1.0) * (2.0 * nf - 1.0) / (6.0 * ei) + f * 0.1 / ga;
                println!(
                    "n={n} x={x:.12e} timo={timo:.12e} relerr={:.6e} disc={disc:.12e} rel_vs_disc={:.3e} settle={:.2e} v={:.2e} wall={:.2}s",
                    (x - timo) / timo,
                    (x - disc) / disc,
                    (x - prev) / x,
                    sim.rod.tip_velocity()[0],
                    t0.elapsed().as_secs_f64()
                );
            }
        }
        "freq" => {
            let f = 1e-5;
            for n in [30, 60, 120, 240] {
                let cfg = thesis_with(&[&format!("rod.n_elements={n}"), "damping.constant=0"]);
                let dt = cfg.dt();
                let mut sim = Simulation::new(&cfg).unwrap();
                sim.tip_load = [f, 0.0, 0.0];
                let half = (0.2865 / dt).round() as u64;
                sim.run(half).unwrap();
                sim.tip_load = [0.0; 3];
                let mut crossings = vec![];
                let mut prev = (sim.time, sim.tip()[0]);
                let total = (12.0 / dt) as u64;
                for _ in 0..total {
                    sim.step().unwrap();
                    let cur = (sim.time, sim.tip()[0]);
                    if prev.1 > 0.0 && cur.1 <= 0.0 || prev.1 < 0.0 && cur.1 >= 0.0 {
                        let t = prev.0 + (cur.0 - prev.0) * prev.1 / (prev.1 - cur.1);
                        crossings.push(t);
                    }
                    prev = cur;
                }
                let m = crossings.len();
                // least squares fit t_k = t0 + k T/2
                let ks: Vec<f64> = (0..m).map(|k| k as f64).collect();
                let km = ks.iter().sum::<f64>() / m as f64;
                let tm = crossings.iter().sum::<f64>() / m as f64;
                let slope = ks.iter().zip(&crossings).map(|(k, t)| (k - km) * (t - tm)).sum::<f64>() / ks.iter().map(|k| (k - km).powi(2)).sum::<f64>();
                let freq = 1.0 / (2.0 * slope);
                let resid = ks.iter().zip(&crossings).map(|(k, t)| (t - tm - slope * (k - km)).abs()).fold(0.0, f64::max);
                println!("n={n} crossings={m} f={freq:.8} resid={resid:.3e}");
            }
        }
        "dt01" => {
            for a in [0.01, 0.02, 0.05, 0.1, 0.12, 0.14] {
                let cfg = thesis_with(&[&format!("time.dt_factor={a}")]);
                let steps = (10.0 / cfg.dt()).round() as u64;
                let r = Scenario::new(cfg, Drive::ConstantForces(vec![0.0, 0.0, 0.1, 0.0]), steps).run();
                println!("a={a} tip={:?} {:?}", r.sim.tip(), r.blowup);
            }
        }
        "energy" => {
            let amp: f64 = std::env::args().nth(2).map(|s| s.parse().unwrap()).unwrap_or(0.02);
            for a in [0.05f64, 0.025, 0.0125] {
                let mut rod = Rod::straight(&RodParams::thesis()).unwrap();
                deform(&mut rod, amp, false);
                let dt = a * 0.1 / 30.0;
                let e0 = rod.energies();
                let mut maxd: f64 = 0.0;
                let steps = (1.0 / dt).round() as u64;
                let mut samples = vec![];
                for k in 1..=steps {
                    free_step(&mut rod, dt);
                    if k % (steps / 400) == 0 {
                        let e = rod.energies();
                        maxd = maxd.max((e.total() - e0.total()).abs());
                        samples.push(e.total());
                    }
                }
                let e = rod.energies();
                println!("a={a} E0={:.6e} {:?} maxdrift={:.3e} rel={:.3e} end={:.3e} p={:?}", e0.total(), e0, maxd, maxd / e0.total(), (e.total() - e0.total()) / e0.total(), rod.linear_momentum());
            }
        }
        _ => println!("?"),
    }
}
