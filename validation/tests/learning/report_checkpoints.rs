//! The report's trained policies are what this code trains: every PPO run of `report/REPORT.md`
//! (`report/ppo_run*_seed0/`, 14 runs of 500-6000 episodes, ~10 min together on 2 cores) is
//! retrained from its own `config.yaml` for its first updates, and its learning curve and
//! per-update statistics must equal the committed ones to the last printed digit (17
//! significant digits: the bits). The report keeps those logs gzip-compressed
//! (`learning_curve.csv.gz`, `updates.csv.gz`; read here under their plain names) and each run's
//! policy checkpoint, which is not retrained here (the run-4 gate pins the checkpoints of its own
//! seeds 1-3). Training gives the same bits on every CPU, instruction set and thread count
//! (`tests/integration/isa.rs`), so a difference here is a change of the code's arithmetic:
//! regenerate the report (`cargo run --release --example reproduce_thesis`) and say why in the
//! CHANGELOG.

use softrod::rl::{train_until, TrainConfig};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// Updates retrained per run: the first rollouts, the first gradient steps on them and the
/// rollouts of the updated policies (4 or 1 episodes each).
const UPDATES: u64 = 8;

fn report_runs() -> Vec<PathBuf> {
    let report = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../report"));
    let mut runs: Vec<PathBuf> = std::fs::read_dir(report)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().unwrap().to_string_lossy().starts_with("ppo_run") && p.join("config.yaml").exists())
        .collect();
    runs.sort();
    runs
}

/// The header and the first rows of a CSV (the rows written by the first `updates` updates),
/// from `path` or, when only that exists, `path.gz`.
fn first_rows(path: &Path, updates: u64, update_column: usize) -> Vec<String> {
    let text = softrod::io::read_text_or_gz(path).unwrap_or_else(|e| panic!("{e}"));
    let mut lines = text.lines();
    let mut rows = vec![lines.next().unwrap_or_default().to_string()];
    rows.extend(
        lines
            .take_while(|l| l.split(',').nth(update_column).and_then(|u| u.parse::<u64>().ok()).is_some_and(|u| u <= updates))
            .map(str::to_string),
    );
    rows
}

#[test]
fn every_report_run_retrains_to_its_committed_curves() {
    if softrod::sim::ARITHMETIC != "fma" {
        println!("skipped: the report was trained in the default arithmetic, this build's is {}", softrod::sim::ARITHMETIC);
        return;
    }
    let runs = report_runs();
    assert_eq!(runs.len(), 14, "the report's 7 thesis runs x 2 recipes");
    for run in runs {
        let name = run.file_name().unwrap().to_string_lossy().into_owned();
        let cfg = TrainConfig::load(run.join("config.yaml"), &[]).unwrap();
        let out = std::env::temp_dir().join(format!("softrod-report-checkpoints-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        let stop = AtomicBool::new(false);
        let summary = train_until(&cfg, &out, None, &stop, |p| {
            if p.update >= UPDATES {
                stop.store(true, Ordering::SeqCst);
            }
        })
        .unwrap();
        assert!(summary.interrupted, "{name}: the run ended before {UPDATES} updates");
        // updates.csv: column 0 is the update; learning_curve.csv: column 2.
        for (file, column) in [("updates.csv", 0), ("learning_curve.csv", 2)] {
            let want = first_rows(&run.join(file), UPDATES, column);
            let got = first_rows(&out.join(file), UPDATES, column);
            assert!(want.len() > 2, "{name}/{file}: no rows to compare");
            assert_eq!(got.len(), want.len(), "{name}/{file}: rows of the first {UPDATES} updates");
            for (g, w) in got.iter().zip(&want) {
                assert_eq!(g, w, "{name}/{file}: retrained row differs from the committed one");
            }
        }
        let _ = std::fs::remove_dir_all(&out);
        println!("{name}: the first {UPDATES} updates equal the committed ones");
    }
}
