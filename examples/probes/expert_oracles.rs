//! How much a better expert than the goal encoder gains, per target family (training seed,
//! not the held-out files), median / p90 end error from rest: the encoder's class; with
//! `--cube`, the best class in the +-1 cube around it (iterated); with `--oracle`, the best
//! single late nudge (one actuator one lattice step up or down at any step t >= T/2, every
//! one simulated) after the encoder's plan; and the nudge expert (`lattice::nudge`) with a
//! window of the last W steps and N nudges, for (W, N) = (20, 4) and (10, 8) and `--rule W,N`.
//!
//!     cargo run --release --example expert_oracles -- [--count 20] [--seed 777] [--cube] [--oracle] [--rule 10,4]

use rayon::prelude::*;
use softrod::control::families::{self, Family};
use softrod::lattice::vector::{balanced_of, canonical_coords, Ramps, STEP_N};
use softrod::lattice::nudge::{NudgeExpert, NudgeRule};
use softrod::lattice::GoalEncoder;
use softrod::sim::Simulation;
use softrod::vec3::{norm, sub, V3};
use softrod::Config;

fn play_from(mut sim: Simulation, k: &Ramps, from: usize, steps: usize) -> Simulation {
    for _ in from..steps {
        let f = sim.actuation.forces().to_vec();
        let a = softrod::lattice::expert::action(&f, STEP_N, k);
        let u: [i8; 4] = std::array::from_fn(|j| match a[j] { 1 => 1, 2 => -1, _ => 0 });
        sim.control_step(&u).unwrap();
    }
    sim
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |n: &str| args.iter().position(|a| a == n).and_then(|i| args.get(i + 1)).cloned();
    let count: usize = arg("--count").map(|v| v.parse().unwrap()).unwrap_or(20);
    let seed: u64 = arg("--seed").map(|v| v.parse().unwrap()).unwrap_or(777);
    let cfg = Config::load("configs/thesis.yaml", &[]).unwrap();
    let steps = cfg.env.max_episode_steps as usize;
    let enc = GoalEncoder::shared().unwrap();
    for fam in [Family::Ramps, Family::Settled, Family::Walks] {
        let targets = families::targets(&cfg, fam, seed, count).unwrap();
        let rows: Vec<[f64; 5]> = targets
            .par_iter()
            .map(|&g: &V3| {
                let d = |s: &Simulation| 1e3 * norm(sub(s.tip(), g));
                let (k, _) = enc.encode(g);
                let base = Simulation::new(&cfg).unwrap();
                let d_enc = d(&play_from(base.clone(), &k, 0, steps));
                // Cube search at stride 1, re-centred until no improvement.
                let (mut q, mut best) = (canonical_coords(&k), d_enc);
                for _ in 0..usize::from(std::env::args().any(|a| a == "--cube")) * 4 {
                    let mut moved = false;
                    let c = q;
                    for o in 0..27i64 {
                        let p = (c.0 + o % 3 - 1, c.1 + (o / 3) % 3 - 1, c.2 + o / 9 - 1);
                        if p.2 < 0 || p == c {
                            continue;
                        }
                        let kk = balanced_of(p.0, p.1, p.2);
                        if canonical_coords(&kk) != p {
                            continue;
                        }
                        let e = d(&play_from(base.clone(), &kk, 0, steps));
                        if e < best {
                            best = e;
                            q = p;
                            moved = true;
                        }
                    }
                    if !moved {
                        break;
                    }
                }
                let d_cube = best;
                // Late nudges after the encoder's plan.
                let mut snaps = Vec::new();
                let mut s = base.clone();
                for t in 0..steps {
                    if t >= steps / 2 {
                        snaps.push((t, s.clone()));
                    }
                    s = play_from(s, &k, t, t + 1);
                }
                let mut d_nudge = d_enc;
                for (t, snap) in snaps.iter().filter(|_| std::env::args().any(|a| a == "--oracle")) {
                    for j in 0..4 {
                        for sgn in [1i64, -1] {
                            let mut kk = k;
                            let v = i64::from(kk[j]) + sgn;
                            if !(0..=60).contains(&v) {
                                continue;
                            }
                            kk[j] = v as u32;
                            d_nudge = d_nudge.min(d(&play_from(snap.clone(), &kk, *t, steps)));
                        }
                    }
                }
                // The nudge expert (lattice::nudge) played from rest.
                let rule = |from: usize, max_nudges| {
                    let mut e = NudgeExpert::new(NudgeRule { from_step: from, max_nudges }, k);
                    let mut s = base.clone();
                    for t in 0..steps {
                        let c = e.class_at(&s, t, steps, g).unwrap();
                        s = play_from(s, &c, t, t + 1);
                    }
                    d(&s)
                };
                let (w, n) = arg("--rule").map(|v| {
                    let p: Vec<usize> = v.split(',').map(|x| x.parse().expect("--rule W,N")).collect();
                    (p[0], p[1])
                }).unwrap_or((20, 4));
                let d_rule = rule(steps - w.min(steps), n);
                let d_rule2 = rule(steps - 10, 8);
                [d_enc, d_cube, d_nudge, d_rule, d_rule2]
            })
            .collect();
        let col = |i: usize| {
            let mut v: Vec<f64> = rows.iter().map(|r| r[i]).collect();
            v.sort_by(f64::total_cmp);
            (v[v.len() / 2], v[(v.len() * 9) / 10])
        };
        let (e, c, n, r, r2) = (col(0), col(1), col(2), col(3), col(4));
        println!("{}: encoder {:.3} / {:.3}, cube {:.3} / {:.3}, late nudge {:.3} / {:.3}, nudge expert (--rule, default last 20, 4) {:.3} / {:.3}, (last 10, 8) {:.3} / {:.3} mm (median / p90 of {count})", fam.name(), e.0, e.1, c.0, c.1, n.0, n.1, r.0, r.1, r2.0, r2.1);
    }
}
