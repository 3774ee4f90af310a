//! Writes `validation/REPORT.md` (every check of the suite: expected, measured, tolerance, pass)
//! and the PNG figures under `validation/figures/`.
//!
//! `cargo run --release -p validation --bin validation-report [-- --out DIR] [--threads N]`
//! Exits with status 1 if any check failed (the report is written anyway).

use softrod::report::{Align, Table};
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Instant;
use validation::{contact, cantilever, dissipation, elastica_arm, elastica_original, energy, gravity, invariance, reference_section, sweeps, symmetry, Section};

type Suite = (&'static str, fn() -> Section);

fn suites() -> Vec<Suite> {
    vec![
        ("reference", reference_section),
        ("axial", sweeps::axial_45pa),
        ("chapter3", sweeps::chapter3),
        ("dt_c1000", sweeps::dt_sweep_c1000),
        ("dt_c0.1", sweeps::dt_sweep_c01),
        ("damping", sweeps::damping_sweep),
        ("flexibility", sweeps::flexibility),
        ("cantilever", cantilever::static_cantilever),
        ("frequency", cantilever::natural_frequency),
        ("gravity_reference", gravity::references),
        ("contact_reference", contact::references),
        ("contact_propped_cantilever", contact::propped_cantilever),
        ("contact_invariance", contact::rotated_scene),
        ("contact_energy", contact::bounce_energy_section),
        ("contact_tunnelling", contact::tunnelling),
        ("elastica_arm_torques", elastica_arm::muscle_torques),
        ("elastica_arm_port", elastica_arm::port_episodes),
        ("elastica_arm_pruning", elastica_arm::pyelastica_pruning_skips_contact),
        ("elastica_original", elastica_original::original_episodes),
        ("dissipation_reference", dissipation::against_pyelastica_0_2),
        ("gravity_cantilever", gravity::self_weight_cantilever),
        ("gravity_buckling", gravity::self_weight_buckling),
        ("energy_axial", energy::axial_conservation),
        ("energy_budget", energy::budget),
        ("energy_damped", energy::damped_decay),
        ("invariance", || invariance::sample(24)),
        ("symmetry", symmetry::actuator_symmetries),
        ("rest", symmetry::rest_loads),
        ("momentum", symmetry::free_momentum),
    ]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).cloned();
    let out = arg("--out").map(PathBuf::from).unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")));
    let threads: usize = arg("--threads").and_then(|s| s.parse().ok()).unwrap_or_else(|| std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1));
    let figdir = out.join("figures");
    std::fs::create_dir_all(&figdir).unwrap_or_else(|e| panic!("{}: {e}", figdir.display()));

    let start = Instant::now();
    let list = suites();
    let next = Mutex::new(0usize);
    let results: Mutex<Vec<Option<(Section, f64)>>> = Mutex::new((0..list.len()).map(|_| None).collect());
    std::thread::scope(|sc| {
        for _ in 0..threads.max(1) {
            sc.spawn(|| loop {
                let i = {
                    let mut n = next.lock().unwrap();
                    let i = *n;
                    *n += 1;
                    i
                };
                if i >= list.len() {
                    break;
                }
                let t = Instant::now();
                let sec = (list[i].1)();
                results.lock().unwrap()[i] = Some((sec, t.elapsed().as_secs_f64()));
            });
        }
    });
    let sections: Vec<(Section, f64)> = results.into_inner().unwrap().into_iter().map(|s| s.expect("every suite ran")).collect();
    let wall = start.elapsed().as_secs_f64();

    let total: usize = sections.iter().map(|(s, _)| s.checks.len()).sum();
    let failed: usize = sections.iter().map(|(s, _)| s.checks.iter().filter(|c| !c.pass).count()).sum();
    let mut md = String::new();
    md.push_str("# softrod model-validation report\n\n");
    md.push_str("Written by `cargo run --release -p validation --bin validation-report`. The same checks, from the same code ");
    md.push_str("(`validation/src`), are the physics gate `cargo test --release -p validation`. Each row gives the measured figure, the ");
    md.push_str("expected value (or bound) and the tolerance; the reasons for every tolerance are in the doc comments of the code ");
    md.push_str("that makes the check.\n\n");
    md.push_str(&format!("**{} of {total} checks pass{}.** Wall time {wall:.1} s on {threads} thread(s).\n\n", total - failed, if failed == 0 { "" } else { " — FAILURES below" }));
    let mut toc = Table::new(["section", "checks", "failed", "time (s)"]).with_align(&[Align::Left, Align::Right, Align::Right, Align::Right]);
    for (s, t) in &sections {
        toc.push([format!("[{}](#{})", s.title, s.id), s.checks.len().to_string(), s.checks.iter().filter(|c| !c.pass).count().to_string(), format!("{t:.1}")]);
    }
    md.push_str(&toc.to_markdown());
    md.push('\n');
    for (s, _) in &sections {
        md.push_str(&format!("<a id=\"{}\"></a>\n## {}\n\n", s.id, s.title));
        for n in &s.notes {
            md.push_str(&format!("- {n}\n"));
        }
        if !s.notes.is_empty() {
            md.push('\n');
        }
        let mut t = Table::new(["check", "expected", "measured", "tolerance", "pass"]).with_align(&[Align::Left, Align::Right, Align::Right, Align::Right, Align::Center]);
        for c in &s.checks {
            t.push([c.name.clone(), c.expected_text(), c.measured_text(), c.tolerance_text(), if c.pass { "yes".into() } else { "**NO**".into() }]);
        }
        md.push_str(&t.to_markdown());
        md.push('\n');
        for (stem, fig) in &s.figures {
            let file = format!("{}.png", stem.replace('.', "_"));
            match fig.save_png(figdir.join(&file)) {
                Ok(()) => md.push_str(&format!("![{}](figures/{file})\n\n", fig.title)),
                Err(e) => md.push_str(&format!("(figure `{file}` not drawn: {e})\n\n")),
            }
        }
    }
    let path = out.join("REPORT.md");
    std::fs::write(&path, md).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    println!("wrote {} ({total} checks, {failed} failed) and {} in {wall:.1} s", path.display(), figdir.display());
    if failed > 0 {
        std::process::exit(1);
    }
}
