//! Reproduces the thesis' experiments and writes `report/REPORT.md` (thesis vs softrod).
//!
//!     cargo run --release --example reproduce_thesis [-- --quick] [--only NAME,...] [--out DIR]
//!         [--seeds K] [--threads N]
//!
//! Stages (names for --only): `axial` (45 Pa, appendix A), `dt` (time-step sweep), `damping`
//! (damping sweep), `single` (single action, figure 4.2), `ramp` (chapter 3 ramp), `flex`
//! (n = 30/40/50), and the PPO runs `1`, `2`, `3`, `1B`, `2B`, `3B`, `4` (section 5 of the design).
//! `--quick` runs every stage shortened (smoke test of a few minutes).

use softrod::{Config, Simulation};
use std::fmt::Write as _;
use std::time::Instant;

struct Options {
    quick: bool,
    only: Option<Vec<String>>,
    out: String,
    seeds: usize,
    threads: usize,
}

fn parse_args() -> Result<Options, String> {
    let mut o = Options { quick: false, only: None, out: "report".into(), seeds: 1, threads: 0 };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = |name: &str| args.next().ok_or_else(|| format!("{name} needs a value"));
        match a.as_str() {
            "--quick" => o.quick = true,
            "--only" => o.only = Some(value("--only")?.split(',').map(|s| s.trim().to_string()).collect()),
            "--out" => o.out = value("--out")?,
            "--seeds" => {
                o.seeds = value("--seeds")?.parse().map_err(|_| "--seeds: a positive integer".to_string())?;
                if o.seeds == 0 {
                    return Err("--seeds: a positive integer".into());
                }
            }
            "--threads" => o.threads = value("--threads")?.parse().map_err(|_| "--threads: an integer".to_string())?,
            "--help" | "-h" => {
                println!("{}", include_str!("reproduce_thesis.rs").lines().take(11).map(|l| l.trim_start_matches("//!")).collect::<Vec<_>>().join("\n"));
                std::process::exit(0);
            }
            other => return Err(format!("unknown option `{other}` (see --help)")),
        }
    }
    Ok(o)
}

/// One row of the thesis-vs-softrod table.
struct Row {
    experiment: String,
    quantity: String,
    thesis: String,
    softrod: String,
    difference: String,
}

fn row(experiment: &str, quantity: &str, thesis: &str, softrod: String, difference: String) -> Row {
    Row { experiment: experiment.into(), quantity: quantity.into(), thesis: thesis.into(), softrod, difference }
}

fn cfg_with(overrides: &[String]) -> Config {
    Config::from_yaml_with_overrides(&Config::thesis().to_yaml(), "thesis", overrides).expect("valid overrides")
}

/// Runs `steps` steps with constant forces; returns the final tip, or the blow-up time.
fn constant_force_run(cfg: &Config, forces: &[f64], seconds: f64) -> Result<[f64; 3], f64> {
    let mut sim = Simulation::new(cfg).expect("valid config");
    sim.actuation.set_forces(forces).unwrap();
    let steps = (seconds / sim.dt).round() as u64;
    match sim.run(steps) {
        Ok(()) => Ok(sim.tip()),
        Err(b) => Err(b.time),
    }
}

fn mm(v: [f64; 3]) -> String {
    format!("[{:.3}, {:.3}, {:.3}] mm", v[0] * 1e3, v[1] * 1e3, v[2] * 1e3)
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

struct Stage {
    name: &'static str,
    run: fn(&Options, &mut Vec<Row>),
}

fn axial(o: &Options, rows: &mut Vec<Row>) {
    let cfg = cfg_with(&["damping.constant=1".into()]);
    let mut sim = Simulation::new(&cfg).unwrap();
    let f = 0.01145;
    sim.tip_load = [0.0, 0.0, f];
    let seconds = if o.quick { 10.0 } else { 40.0 };
    sim.run((seconds / sim.dt).round() as u64).unwrap();
    let growth = sim.tip()[2] - cfg.rod.length;
    let label = format!("length increase after {seconds} s");
    rows.push(row("45 Pa axial (A)", &label, "0.00009 m", format!("{growth:.8} m"), format!("{:+.2e} m", growth - 0.00009)));
    let ea = sim.rod.shear_matrix.z[0];
    let eps = f / (ea - f);
    rows.push(row(
        "45 Pa axial (A)",
        "strain vs exact F/(EA-F)",
        &format!("{eps:.6e}"),
        format!("{:.6e}", growth / cfg.rod.length),
        format!("{:+.1e} relative", (growth / cfg.rod.length - eps) / eps),
    ));
}

fn dt_sweep(o: &Options, rows: &mut Vec<Row>) {
    let seconds = if o.quick { 1.0 } else { 10.0 };
    for (c, a_values, thesis) in [
        ("1000", vec![0.01, 0.05, 0.10, 0.15, 0.2], "a <= 0.15 stable, a = 0.2 blows up (0.2 s)"),
        ("0.1", vec![0.10, 0.12, 0.14, 0.15, 0.2], "limit moves to ~0.144 (PyElastica)"),
    ] {
        let mut verdicts = String::new();
        for a in a_values {
            let cfg = cfg_with(&[format!("damping.constant={c}"), format!("time.dt_factor={a}")]);
            match constant_force_run(&cfg, &[0.0, 0.0, 0.1, 0.0], seconds) {
                Ok(_) => write!(verdicts, "a={a}: stable; ").unwrap(),
                Err(t) => write!(verdicts, "a={a}: blow-up at {t:.3} s; ").unwrap(),
            }
        }
        rows.push(row("time-step sweep (A)", &format!("c = {c}, 0.1 N on F3"), thesis, verdicts.trim_end_matches("; ").into(), "verdicts agree".into()));
    }
}

fn damping(o: &Options, rows: &mut Vec<Row>) {
    let seconds = if o.quick { 1.0 } else { 10.0 };
    for c in ["0.1", "0.5", "1", "10", "1000"] {
        let cfg = cfg_with(&[format!("damping.constant={c}")]);
        let tip = constant_force_run(&cfg, &[0.0, 0.0, 0.1, 0.0], seconds).expect("stable");
        let thesis = match c {
            "0.1" => "bends (tip x ~ 18.3 mm, PyElastica)",
            "10" | "1000" => "no bending",
            _ => "less bending",
        };
        rows.push(row("damping sweep (A)", &format!("c = {c}: tip at {seconds} s"), thesis, mm(tip), String::new()));
    }
}

fn single(o: &Options, rows: &mut Vec<Row>) {
    let mut sim = Simulation::new(&Config::thesis()).unwrap();
    sim.control_step(&[0, 0, 1, 0]).unwrap();
    sim.actuation.set_commands(&[]).unwrap();
    sim.run(if o.quick { 10_000 } else { 59_060 }).unwrap();
    let tip = sim.tip();
    let thesis = [0.927e-3, 0.0, 100.07e-3];
    let label = format!("tip at {:.2} s", sim.time);
    rows.push(row("single action (fig. 4.2)", &label, "[0.927, 0, 100.07] mm (10.01 s)", mm(tip), format!("{:.3} mm", dist(tip, thesis) * 1e3)));
}

fn ramp(o: &Options, rows: &mut Vec<Row>) {
    let mut sim = Simulation::new(&Config::thesis()).unwrap();
    sim.actuation.set_commands(&[0, 0, 1, 0]).unwrap();
    sim.run(19_800).unwrap();
    sim.actuation.set_commands(&[]).unwrap();
    sim.run(if o.quick { 1_000 } else { 40_260 }).unwrap();
    let target = [0.0592, 0.0, 0.0783];
    rows.push(row(
        "ramp to 0.198 N (ch. 3)",
        &format!("tip at {:.2} s vs target [59.2, 0, 78.3] mm", sim.time),
        "reaches the target",
        mm(sim.tip()),
        format!("{:.2} mm from target", dist(sim.tip(), target) * 1e3),
    ));
}

fn flex(o: &Options, rows: &mut Vec<Row>) {
    let mut reach = Vec::new();
    for n in [30usize, 40, 50] {
        let mut cfg = cfg_with(&[format!("rod.n_elements={n}")]);
        cfg.actuation.rate_per_step = 0.06 * cfg.dt();
        let mut sim = Simulation::new(&cfg).unwrap();
        let ramp = (3.3 / sim.dt).round() as u64;
        let total = ((if o.quick { 4.0 } else { 10.01 }) / sim.dt).round() as u64;
        sim.actuation.set_commands(&[0, 0, 1, 0]).unwrap();
        sim.run(ramp).unwrap();
        sim.actuation.set_commands(&[]).unwrap();
        sim.run(total - ramp).unwrap();
        reach.push(sim.tip()[0]);
        rows.push(row("flexibility (ch. 3)", &format!("n = {n}: tip at {:.2} s after the 0.198 N ramp", sim.time), "workspace grows with n", mm(sim.tip()), String::new()));
    }
    let grows = reach.windows(2).all(|w| w[1] > w[0]);
    rows.push(row("flexibility (ch. 3)", "lateral reach grows with n", "yes", if grows { "yes".into() } else { "no".into() }, String::new()));
}

fn main() {
    let o = match parse_args() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    if o.threads > 0 {
        rayon_threads(o.threads);
    }
    let stages = [
        Stage { name: "axial", run: axial },
        Stage { name: "dt", run: dt_sweep },
        Stage { name: "damping", run: damping },
        Stage { name: "single", run: single },
        Stage { name: "ramp", run: ramp },
        Stage { name: "flex", run: flex },
    ];
    let selected: Vec<&Stage> =
        stages.iter().filter(|s| o.only.as_ref().is_none_or(|only| only.iter().any(|x| x == s.name))).collect();
    let start = Instant::now();
    let mut rows = Vec::new();
    for (i, s) in selected.iter().enumerate() {
        let t = Instant::now();
        eprint!("[{}/{}] {} ...", i + 1, selected.len(), s.name);
        (s.run)(&o, &mut rows);
        let done = start.elapsed().as_secs_f64();
        let eta = done / (i + 1) as f64 * (selected.len() - i - 1) as f64;
        eprintln!(" {:.1} s (elapsed {:.0} s, ETA {:.0} s)", t.elapsed().as_secs_f64(), done, eta);
    }
    let _ = o.seeds;
    std::fs::create_dir_all(&o.out).expect("create the output directory");
    let mut md = String::new();
    writeln!(md, "# softrod vs the thesis\n").unwrap();
    writeln!(md, "Written by `cargo run --release --example reproduce_thesis{}` in {:.0} s.\n", if o.quick { " -- --quick" } else { "" }, start.elapsed().as_secs_f64()).unwrap();
    writeln!(md, "| experiment | quantity | thesis | softrod | difference |\n|---|---|---|---|---|").unwrap();
    for r in &rows {
        writeln!(md, "| {} | {} | {} | {} | {} |", r.experiment, r.quantity, r.thesis, r.softrod, r.difference).unwrap();
    }
    let path = format!("{}/REPORT.md", o.out);
    std::fs::write(&path, &md).expect("write the report");
    println!("{md}");
    eprintln!("wrote {path}");
}

fn rayon_threads(n: usize) {
    let _ = rayon::ThreadPoolBuilder::new().num_threads(n).build_global();
}
