//! `SOFTROD_ISA` forces the instruction set of the physics and the PPO networks, so every path
//! runs on one machine: each must give the same bits (simulation output and trained checkpoint)
//! whatever the lane width and the thread count, and a value the CPU cannot run is refused.

use super::common::{softrod, tmp};

/// The instruction sets this CPU runs (the test covers each).
fn available() -> Vec<&'static str> {
    let mut v = vec!["scalar"];
    #[cfg(target_arch = "x86_64")]
    {
        if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
            v.push("avx2");
        }
        if is_x86_feature_detected!("avx512f") {
            v.push("avx512");
        }
    }
    v
}

/// Short runs through every part of training: three PPO updates of the tuned recipe (4 envs,
/// normalised observations, decays), and the goal recipe's demonstrations, a DAgger round and a
/// PPO update on 128-128 networks with the goal encoder in the observation.
const RUNS: [(&str, &[&str]); 2] = [
    ("tuned", &["--config", "configs/ppo_tuned.yaml", "--set", "ppo.total_timesteps=720", "--set", "ppo.seed=3"]),
    (
        "goal",
        &[
            "--config",
            "configs/goal_reaching.yaml",
            "--set",
            "train.n_envs=2",
            "--set",
            "train.moving_envs=1",
            "--set",
            "train.imitation.expert=drawn",
            "--set",
            "train.imitation.demonstrations=8",
            "--set",
            "train.imitation.demo_epochs=2",
            "--set",
            "train.imitation.rounds=1",
            "--set",
            "train.imitation.episodes_per_round=4",
            "--set",
            "train.imitation.epochs=1",
            "--set",
            "train.imitation.batch_size=64",
            "--set",
            "ppo.total_timesteps=120",
            "--set",
            "ppo.batch_size=60",
        ],
    ),
];

fn train_bytes(run: &str, args: &[&str], isa: &str, threads: &str) -> Vec<u8> {
    let dir = tmp("isa", &format!("train-{run}-{isa}-{threads}"));
    let _ = std::fs::remove_dir_all(&dir);
    let o = softrod()
        .env("SOFTROD_ISA", isa)
        .env("RAYON_NUM_THREADS", threads)
        .arg("train")
        .args(args)
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{run}, {isa}: {}", String::from_utf8_lossy(&o.stderr));
    std::fs::read(dir.join("final.ckpt")).unwrap()
}

fn same_checkpoint_everywhere(run: &str, args: &[&str]) {
    let reference = train_bytes(run, args, "scalar", "1");
    for isa in available() {
        for threads in ["1", "2"] {
            let got = train_bytes(run, args, isa, threads);
            assert!(got == reference, "{run}: SOFTROD_ISA={isa}, {threads} threads: the checkpoint differs from scalar's");
        }
    }
}

#[test]
fn every_instruction_set_and_thread_count_trains_the_same_checkpoint() {
    same_checkpoint_everywhere(RUNS[0].0, RUNS[0].1);
}

/// The report's run 4 (tuned recipe, seed 0) for its first 8 updates: its 25th episode (update
/// 7) is where an AVX2 and an AVX-512 machine once parted, and where scalar and AVX2 did on one
/// machine, while one fast-turning element chose the formula of its whole lane group.
#[test]
fn the_report_run_4_starts_the_same_everywhere() {
    same_checkpoint_everywhere("run4-start", &["--config", "report/ppo_run4_tuned_seed0/config.yaml", "--stop-after-updates", "8"]);
}

/// The goal recipe: demonstrations, DAgger and PPO with the goal encoder observed. (It differed
/// between lane widths while the rotation and the damper chose one formula for a whole lane
/// group: an element below the series threshold took the large-angle formula beside one above.)
#[test]
fn the_goal_recipe_trains_the_same_checkpoint_everywhere() {
    same_checkpoint_everywhere(RUNS[1].0, RUNS[1].1);
}

#[test]
fn every_instruction_set_simulates_the_same_bits() {
    let commands = tmp("isa", "commands.csv");
    std::fs::write(&commands, "u1,u2,u3,u4\n1,-1,1,1\n0,1,-1,0\n").unwrap();
    let run = |isa: &str| {
        let out = tmp("isa", &format!("tip-{isa}.csv"));
        let o = softrod()
            .env("SOFTROD_ISA", isa)
            .args(["simulate", "--config", "configs/thesis.yaml", "--initial-forces", "0.05,0,0.3,0.01", "--sample-every", "50", "--commands"])
            .arg(&commands)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{isa}: {}", String::from_utf8_lossy(&o.stderr));
        std::fs::read(&out).unwrap()
    };
    let reference = run("scalar");
    assert!(reference.len() > 1000);
    for isa in available() {
        assert!(run(isa) == reference, "SOFTROD_ISA={isa}: the tip trajectory differs from scalar's");
    }
}

#[test]
fn an_unknown_instruction_set_is_refused_naming_the_variable() {
    let commands = tmp("isa", "refused-commands.csv");
    std::fs::write(&commands, "u1,u2,u3,u4\n0,0,1,0\n").unwrap();
    for bad in ["avx9", "AVX2 please"] {
        let out = tmp("isa", "refused.csv");
        let o = softrod()
            .env("SOFTROD_ISA", bad)
            .args(["simulate", "--config", "configs/thesis.yaml", "--commands"])
            .arg(&commands)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(!out.exists(), "a refused run writes nothing");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains("SOFTROD_ISA") && err.contains("scalar") && err.contains(bad), "{err}");
    }
}

/// The `softrod` binary imports no transcendental function from the platform's libm: every
/// sin, cos, acos, atan2, exp, log, pow and tanh on a result path is CORE-MATH's correctly
/// rounded one (`src/math.rs`), so its bits do not depend on the libm or the CPU's vendor.
/// The one import allowed is `pow` in indicatif's progress-bar ETA (display only); any other
/// caller of an imported libm function fails here, named. Reads the ELF with binutils' `nm`
/// and `objdump` (installed by `.ci/run`); on another OS the check is skipped, saying so.
#[test]
fn the_binary_calls_no_platform_transcendental_function() {
    if !cfg!(target_os = "linux") {
        eprintln!("skipped: the import check reads ELF binaries");
        return;
    }
    const LIBM: [&str; 24] = [
        "sin", "cos", "tan", "sincos", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh", "asinh", "acosh",
        "atanh", "exp", "exp2", "expm1", "exp10", "log", "log2", "log10", "log1p", "pow", "cbrt",
    ];
    let bin = env!("CARGO_BIN_EXE_softrod");
    let run = |tool: &str, args: &[&str]| -> String {
        let o = std::process::Command::new(tool).args(args).arg(bin).output();
        let o = o.unwrap_or_else(|e| panic!("running {tool} (binutils; .ci/run installs it): {e}"));
        assert!(o.status.success(), "{tool}: {}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let base = |sym: &str| sym.split('@').next().unwrap_or("").trim_end_matches('f').to_string();
    let imported: Vec<String> = run("nm", &["-D", "--undefined-only"])
        .lines()
        .filter_map(|l| l.split_whitespace().last().map(str::to_string))
        .filter(|s| LIBM.contains(&base(s).as_str()))
        .collect();
    if imported.is_empty() {
        return;
    }
    // Each imported function's GOT slot, and the functions whose code refers to it.
    let relocs = run("objdump", &["-R"]);
    let disasm = run("objdump", &["-d", "--no-show-raw-insn"]);
    for sym in &imported {
        let slot = relocs
            .lines()
            .find(|l| l.split_whitespace().last() == Some(sym.as_str()))
            .and_then(|l| l.split_whitespace().next())
            .map(|a| a.trim_start_matches('0').to_string())
            .unwrap_or_else(|| panic!("{sym} is imported but has no relocation"));
        let plt = format!("<{}@plt>", sym.split('@').next().unwrap());
        let mut function = "";
        let mut callers = std::collections::BTreeSet::new();
        for line in disasm.lines() {
            if line.ends_with(">:") {
                function = line;
            } else if line.contains(&slot) || line.contains(&plt) {
                callers.insert(function.to_string());
            }
        }
        let foreign: Vec<&String> = callers.iter().filter(|f| !(f.contains("indicatif") && sym.starts_with("pow@"))).collect();
        assert!(foreign.is_empty(), "{sym} from the platform libm is called by {foreign:?}: use softrod's math module");
    }
}
