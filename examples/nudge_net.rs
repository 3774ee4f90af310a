//! The learned late correction (`control::nudge_net`, `control::learned_nudge`): records the nudge
//! expert's plans on training targets of the ramps, settled and walks families (seed `--seed`,
//! not the held-out files' seeds), fits the network, and evaluates the encoder alone and the
//! encoder with the network's nudges on every family's held-out file and the held-out set.
//!
//!     cargo run --release --example nudge_net -- --count 1000 --out report/goal_conditioned/nudge_net.json.gz
//!         [--seed 2026] [--fit-seed 0] [--epochs 200] [--hidden 128] [--lr 1e-3]
//!         [--samples-out FILE | --samples-in FILE[,FILE...]]
//!         [--record-range MM] [--fit-range MM] [--squash MM] [--load NET] [--trust MM] [--eval-seed S] [--expert] [--per-target CSV]
//!
//!     ... --config FILE [--set K=V] --table ITS_TABLE --families ITS_DIR   (another model)
//!
//! The committed network is the first command with the defaults (fit seed 0): 15 min of
//! recording and 100 s of fitting on 2 cores (AMD Zen 5). `--samples-out` / `--samples-in` keep
//! and reuse the recorded samples (raw f64); `--load` skips recording and fit; `--eval-seed S`
//! evaluates on targets of training seed S instead of the held-out files (how the trust range
//! was chosen); `--expert` adds the nudge expert's row (the simulator in the loop).

use softrod::control::encoder_controller::EncoderController;
use softrod::control::families::{self, Family};
use softrod::control::goal::{self, MakeController};
use softrod::control::learned_nudge::LearnedNudgeController;
use softrod::control::nudge_controller::NudgeController;
use softrod::control::nudge_net::{expert_samples, Fit, NudgeNet, Sample};
use softrod::episode::Controller;
use softrod::lattice::{heldout, GoalEncoder};
use softrod::Config;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |n: &str| args.iter().position(|a| a == n).and_then(|i| args.get(i + 1)).cloned();
    let num = |n: &str, d: u64| arg(n).map(|v| v.parse().expect("a number")).unwrap_or(d);
    // Another model: --config FILE [--set K=V ...] --table ITS_TABLE --families ITS_DIR.
    let sets: Vec<String> = args.windows(2).filter(|w| w[0] == "--set").map(|w| w[1].clone()).collect();
    let cfg = Config::load(&arg("--config").unwrap_or_else(|| "configs/thesis.yaml".into()), &sets).unwrap_or_else(|e| panic!("{e}"));
    let encoder = GoalEncoder::for_table(arg("--table").as_deref()).expect("goal encoder");
    let family_file = |f: Family| match arg("--families") {
        Some(dir) => std::path::Path::new(&dir).join(f.heldout_path().file_name().expect("a file name")),
        None => f.heldout_path(),
    };
    let net = if let Some(path) = arg("--load") {
        let net = NudgeNet::load(std::path::Path::new(&path)).expect("nudge network");
        // With --samples-in: the loaded network's error on those samples.
        for path in arg("--samples-in").iter().flat_map(|p| p.split(',')) {
            let (t, v) = read_samples(path);
            let ((a, b), (c, d)) = (net.rms(&t), net.rms(&v));
            eprintln!("{path}: RMS (mm) follow offset / shifts: training part {a:.4} / {b:.4}, validation part {c:.4} / {d:.4}");
        }
        net
    } else {
        let count = num("--count", 1000) as usize;
        // Samples are kept to `--record-range` mm when recorded and fit to `--fit-range` mm.
        let mm = |n: &str| arg(n).map(|v| v.parse::<f64>().expect("mm")).unwrap_or(softrod::control::nudge_net::FIT_RANGE_MM);
        let (record_range, fit_range) = (mm("--record-range"), mm("--fit-range"));
        let seed = num("--seed", 2026);
        let t0 = Instant::now();
        let (mut train, mut val): (Vec<Sample>, Vec<Sample>) = (Vec::new(), Vec::new());
        if let Some(paths) = arg("--samples-in") {
            // One file or several, comma-separated (recordings of different seeds): their
            // training and validation parts are joined.
            for path in paths.split(',') {
                let (t, v) = read_samples(path);
                train.extend(t);
                val.extend(v);
            }
        } else {
            for fam in [Family::Ramps, Family::Settled, Family::Walks] {
                assert_ne!(seed, fam.heldout_seed());
                let targets = families::targets(&cfg, fam, seed, count).expect("targets");
                let per = expert_samples(&cfg, encoder, &targets, record_range).expect("expert plans");
                let cut = per.len() * 9 / 10;
                for (i, s) in per.into_iter().enumerate() {
                    if i < cut { train.extend(s) } else { val.extend(s) }
                }
                eprintln!("{}: {count} targets recorded ({:.0} s so far)", fam.name(), t0.elapsed().as_secs_f64());
            }
            if let Some(path) = arg("--samples-out") {
                write_samples(&path, &train, &val);
            }
        }
        let kept = |s: &mut Vec<Sample>| {
            let n = s.len();
            s.retain(|s| s.within(fit_range));
            n - s.len()
        };
        let dropped = kept(&mut train) + kept(&mut val);
        eprintln!("samples: {} training, {} validation ({dropped} beyond {fit_range} mm left out); recorded in {:.0} s", train.len(), val.len(), t0.elapsed().as_secs_f64());
        let lr: f64 = arg("--lr").map(|v| v.parse().expect("a rate")).unwrap_or(Fit::default().learning_rate);
        let fit = Fit { epochs: num("--epochs", 200) as usize, hidden: num("--hidden", 128) as usize, seed: num("--fit-seed", 0), learning_rate: lr, squash_mm: arg("--squash").map(|v| v.parse().expect("mm")), ..Fit::default() };
        let t1 = Instant::now();
        let mut net = NudgeNet::fit(&cfg, &train, fit).expect("the model");
        // `--trust MM` with a fit: the trust range kept with the network.
        net.trust_mm = arg("--trust").map(|v| v.parse().expect("mm"));
        let (a, b) = net.rms(&train);
        let (c, d) = net.rms(&val);
        eprintln!("fit in {:.0} s; RMS (mm) follow offset / shifts: training {a:.4} / {b:.4}, validation {c:.4} / {d:.4}", t1.elapsed().as_secs_f64());
        let spread = |s: &[Sample], lo: usize, hi: usize| {
            let n = s.len().max(1) as f64;
            (s.iter().map(|s| s.y[lo..hi].iter().map(|v| v * v).sum::<f64>()).sum::<f64>() / (n * (hi - lo) as f64)).sqrt()
        };
        let mut dn: Vec<f64> = train.iter().map(|s| s.y[..3].iter().map(|v| v * v).sum::<f64>().sqrt()).collect();
        let mut en: Vec<f64> = train.iter().flat_map(|s| (0..4).map(move |j| s.y[3 + 3 * j..6 + 3 * j].iter().map(|v| v * v).sum::<f64>().sqrt())).collect();
        dn.sort_by(f64::total_cmp);
        en.sort_by(f64::total_cmp);
        let q = |v: &[f64], p: f64| v[((v.len() - 1) as f64 * p) as usize];
        eprintln!("training |follow offset| (mm) p50 {:.3} p90 {:.3} p99 {:.3} max {:.3}; |E_j| p50 {:.3} p90 {:.3} p99 {:.3} max {:.3}", q(&dn, 0.5), q(&dn, 0.9), q(&dn, 0.99), q(&dn, 1.0), q(&en, 0.5), q(&en, 0.9), q(&en, 0.99), q(&en, 1.0));
        eprintln!("validation outputs' RMS (mm): follow offset {:.4}, shifts {:.4}", spread(&val, 0, 3), spread(&val, 3, 15));
        net
    };
    if let Some(out) = arg("--out") {
        net.save(std::path::Path::new(&out)).expect("write the net");
    }
    let trust: f64 = arg("--trust").map(|v| v.parse().expect("mm")).or(net.trust_mm).unwrap_or(softrod::control::learned_nudge::TRUST_MM);
    let encoded = || Box::new(EncoderController::new(encoder)) as Box<dyn Controller + '_>;
    let learned = || Box::new(LearnedNudgeController::new(encoder, &net, &cfg).expect("the net's model").with_trust(trust)) as Box<dyn Controller + '_>;
    let nudged = || Box::new(NudgeController::new(encoder, &cfg).expect("the model")) as Box<dyn Controller + '_>;
    let mut rows: Vec<(&str, &MakeController)> = vec![("encoder alone", &encoded), ("encoder + learned nudges", &learned)];
    if args.iter().any(|a| a == "--expert") {
        rows.push(("nudge expert (simulator)", &nudged));
    }
    let sets: Vec<(String, Vec<[f64; 3]>)> = if let Some(seed) = arg("--eval-seed") {
        // Targets of a training seed (to choose settings on), not the held-out files.
        let seed: u64 = seed.parse().expect("a seed");
        [Family::Ramps, Family::Walks, Family::Settled]
            .into_iter()
            .map(|f| (format!("{} (seed {seed})", f.name()), families::targets(&cfg, f, seed, num("--eval-count", 100) as usize).expect("targets")))
            .collect()
    } else {
        let held: Vec<[f64; 3]> = heldout::load_default().expect("held-out set").iter().map(|t| t.tip).collect();
        let mut sets: Vec<(String, Vec<[f64; 3]>)> = [Family::Ramps, Family::Walks, Family::Settled, Family::Thesis]
            .into_iter()
            // Another model's directory may hold no thesis file (targets A and B are the thesis model's).
            .filter(|&f| family_file(f).exists() || f != Family::Thesis)
            .map(|f| (f.name().to_string(), goal::load_targets(&family_file(f)).expect("family file")))
            .collect();
        if arg("--families").is_none() {
            sets.push(("held-out set".into(), held));
        }
        sets
    };
    println!("| controller | {} |", sets.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(" | "));
    // `--per-target FILE`: every row's final error on every target (CSV), and the control steps
    // at which its actions differ from the first row's (the encoder's): its nudges.
    let mut per_target: Vec<Vec<Vec<softrod::episode::Episode>>> = Vec::new();
    for (name, make) in &rows {
        let t0 = Instant::now();
        let mut eps_row = Vec::new();
        let cells: Vec<String> = sets
            .iter()
            .map(|(_, targets)| {
                let eps = goal::reach(&cfg, *make, targets).expect("reach");
                let fe: Vec<f64> = eps.iter().map(|e| 1e3 * e.final_error()).collect();
                eps_row.push(eps);
                let (m, p90, _) = goal::summary(&fe);
                let within = fe.iter().filter(|&&e| e <= 1.0).count();
                format!("{m:.3} / {p90:.3}, {within}/{}", fe.len())
            })
            .collect();
        println!("| {name} | {} |", cells.join(" | "));
        eprintln!("{name}: {:.0} s", t0.elapsed().as_secs_f64());
        per_target.push(eps_row);
    }
    if let Some(path) = arg("--per-target") {
        let mut csv = String::from("set,index,row,final_mm,nudged_steps\n");
        for (r, (name, _)) in rows.iter().enumerate() {
            for (si, (set, _)) in sets.iter().enumerate() {
                for (i, e) in per_target[r][si].iter().enumerate() {
                    let base = &per_target[0][si][i].actions;
                    let steps: Vec<String> = e.actions.chunks(4).zip(base.chunks(4)).enumerate().filter(|(_, (a, b))| a != b).map(|(t, _)| t.to_string()).collect();
                    csv.push_str(&format!("{set},{i},{name},{:.6},{}\n", 1e3 * e.final_error(), steps.join(" ")));
                }
            }
        }
        softrod::io::write_bytes_via_temp(std::path::Path::new(&path), csv.as_bytes()).expect("--per-target FILE");
    }
}

/// Samples as raw little-endian f64: count of training samples, then x and y of each, training first.
fn write_samples(path: &str, train: &[Sample], val: &[Sample]) {
    let mut b: Vec<u8> = Vec::new();
    b.extend((train.len() as u64).to_le_bytes());
    for s in train.iter().chain(val) {
        for v in s.x.iter().chain(&s.y) {
            b.extend(v.to_le_bytes());
        }
    }
    softrod::io::write_bytes_via_temp(std::path::Path::new(path), &b).expect("write samples");
}

fn read_samples(path: &str) -> (Vec<Sample>, Vec<Sample>) {
    use softrod::control::nudge_net::{FEATURES, OUTPUTS};
    let b = std::fs::read(path).unwrap_or_else(|e| panic!("--samples-in {path}: {e}"));
    assert!(b.len() >= 8 && (b.len() - 8) % (8 * (FEATURES + OUTPUTS)) == 0, "--samples-in {path}: not a samples file of {FEATURES} inputs and {OUTPUTS} outputs");
    let n_train = u64::from_le_bytes(b[..8].try_into().unwrap()) as usize;
    let vals: Vec<f64> = b[8..].chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect();
    let all: Vec<Sample> = vals
        .chunks_exact(FEATURES + OUTPUTS)
        .map(|c| Sample { x: std::array::from_fn(|i| c[i]), y: std::array::from_fn(|i| c[FEATURES + i]) })
        .collect();
    let val = all[n_train..].to_vec();
    let mut train = all;
    train.truncate(n_train);
    (train, val)
}
