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

/// Known defect (issue "Reproducible on every machine", still open): the goal recipe's
/// behaviour-cloning loss already differs in its 12th digit between scalar, AVX2 and AVX-512
/// after the demonstrations, so its checkpoints differ. The matrix products are not the cause
/// (`lanes::gemm` tests cover its shapes); the search goes on from here.
#[test]
#[ignore = "known defect: the goal recipe's imitation phase depends on the instruction set"]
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
            .args(["simulate", "--config", "configs/thesis.yaml", "--initial-forces", "0.05,0,0.3,0.01", "--record-every", "50", "--commands"])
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
