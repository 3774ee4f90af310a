//! Training survives Ctrl-C and SIGTERM: either writes a final checkpoint and exits 130 / 143,
//! `--resume` continues to a result bit-identical to an uninterrupted run with the same seed,
//! and the resumed run's summary covers the whole run. A run directory is never replaced
//! without `--overwrite`.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn out(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("softrod-interrupt-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

const SETS: [&str; 8] = [
    "--set", "ppo.total_timesteps=1800", "--set", "ppo.batch_size=15", "--set", "train.checkpoint_every=0", "--set", "ppo.seed=3",
];

fn train(dir: &Path, resume: Option<&Path>) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_softrod"));
    c.current_dir(env!("CARGO_MANIFEST_DIR")).args(["train", "--out"]).arg(dir).args(SETS);
    if let Some(r) = resume {
        c.arg("--resume").arg(r);
    }
    c
}

fn episodes(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("learning_curve.csv")).map(|t| t.lines().count().saturating_sub(1)).unwrap_or(0)
}

/// The "mean return (last 100) X" of a run's summary line.
fn mean_return(stdout: &[u8]) -> String {
    let s = String::from_utf8_lossy(stdout);
    let i = s.find("mean return (last 100) ").unwrap_or_else(|| panic!("no summary in {s}")) + 23;
    s[i..].split(';').next().unwrap().to_string()
}

/// Starts a run, sends `signal` after 5 episodes, checks the exit status and message; returns
/// the episodes done.
#[cfg(unix)]
fn interrupt(dir: &Path, signal: &str, code: i32) -> usize {
    let child = train(dir, None).stderr(Stdio::piped()).stdout(Stdio::null()).spawn().unwrap();
    let start = Instant::now();
    while episodes(dir) < 5 {
        assert!(start.elapsed() < Duration::from_secs(120), "training did not start");
        std::thread::sleep(Duration::from_millis(20));
    }
    let kill = Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(code), "exit status after kill {signal}");
    let said = String::from_utf8_lossy(&o.stderr);
    assert!(said.contains("interrupted by") && said.contains("--resume"), "{said}");
    let stopped_at = episodes(dir);
    assert!(stopped_at < 30, "stopped at {stopped_at} of 30 episodes");
    stopped_at
}

#[cfg(unix)]
#[test]
fn sigint_then_resume_equals_an_uninterrupted_run() {
    let a = out("a");
    let full = train(&a, None).stderr(Stdio::null()).output().unwrap();
    assert!(full.status.success());

    let b = out("b");
    let stopped_at = interrupt(&b, "-INT", 130);

    let ck = b.join("final.ckpt");
    let resumed = train(&b, Some(&ck)).stderr(Stdio::null()).output().unwrap();
    assert!(resumed.status.success());
    assert_eq!(mean_return(&resumed.stdout), mean_return(&full.stdout), "the resumed summary covers only part of the run");
    // Everything in the checkpoints is equal (weights, Adam moments, RNG, counters) except
    // `env_resets`, which counts resets and is one higher after a resume (fresh environments);
    // the header line carries the checksum of the body, so it differs with it.
    let body = |d: &Path| {
        let text = std::fs::read_to_string(d.join("final.ckpt")).unwrap();
        let body = text.split_once('\n').unwrap().1.to_string();
        let i = body.find("\"env_resets\":").expect("env_resets field");
        let j = i + body[i..].find(|c: char| c == ',' || c == '}').unwrap();
        (body[..i].to_string() + &body[j..], body[i..j].to_string())
    };
    let ((fa, ra), (fb, rb)) = (body(&a), body(&b));
    assert!(fa == fb, "the resumed run's final checkpoint differs from the uninterrupted one");
    assert_eq!((ra.as_str(), rb.as_str()), ("\"env_resets\":1", "\"env_resets\":2"));
    let curve = |d: &Path| std::fs::read_to_string(d.join("learning_curve.csv")).unwrap();
    assert_eq!(curve(&a), curve(&b), "learning curves differ");
    println!("interrupted at {stopped_at} episodes; resumed to 30; final checkpoints identical ({} bytes)", fa.len());
}

/// SIGTERM (a scheduler ending a job) writes a checkpoint like SIGINT, exits 143, and the run
/// resumes from it.
#[cfg(unix)]
#[test]
fn sigterm_writes_a_checkpoint_that_resumes() {
    let d = out("term");
    interrupt(&d, "-TERM", 143);
    let ck = d.join("final.ckpt");
    assert!(train(&d, Some(&ck)).stderr(Stdio::null()).status().unwrap().success());
    assert_eq!(episodes(&d), 30);
}

/// An existing run is not replaced by accident; `--overwrite` replaces it; resuming a finished
/// run is an error naming `ppo.total_timesteps`.
#[test]
fn a_run_directory_is_kept_unless_overwrite() {
    let d = out("keep");
    assert!(train(&d, None).stderr(Stdio::null()).status().unwrap().success());
    let before = std::fs::read_to_string(d.join("learning_curve.csv")).unwrap();
    let o = train(&d, None).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let said = String::from_utf8_lossy(&o.stderr);
    assert!(said.contains("not empty") && said.contains("--overwrite") && said.contains("--resume"), "{said}");
    assert_eq!(std::fs::read_to_string(d.join("learning_curve.csv")).unwrap(), before);
    let o = train(&d, Some(&d.join("final.ckpt"))).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("ppo.total_timesteps"), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read_to_string(d.join("learning_curve.csv")).unwrap(), before, "a refused resume changed the run");
    assert!(train(&d, None).arg("--overwrite").stderr(Stdio::null()).status().unwrap().success());
    // A failed --overwrite leaves none of the old run's files beside its own (it left
    // final.ckpt, which looked like the new run's result); a file the trainer does not write stays.
    std::fs::write(d.join("notes.txt"), "mine").unwrap();
    let o = train(&d, None).args(["--overwrite", "--set", "ppo.learning_rate=1e300"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!d.join("final.ckpt").exists(), "the old run's final.ckpt is beside the failed run's files");
    assert!(d.join("last_finite.ckpt").exists() && d.join("notes.txt").exists());
}

/// `--stop-after-updates N` stops like Ctrl-C after exactly N updates, exits 0 saying so, and
/// `--resume` continues to the uninterrupted run's learning curve.
#[test]
fn stop_after_updates_then_resume_equals_an_uninterrupted_run() {
    let a = out("stop-full");
    assert!(train(&a, None).stderr(Stdio::null()).output().unwrap().status.success());
    let b = out("stop-part");
    let o = train(&b, None).args(["--stop-after-updates", "7"]).stderr(Stdio::null()).output().unwrap();
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && said.contains("stopped after 7 updates"), "{said}");
    assert_eq!(episodes(&b), 7, "one episode an update (n_steps 60)");
    let resumed = train(&b, Some(&b.join("final.ckpt"))).stderr(Stdio::null()).output().unwrap();
    assert!(resumed.status.success());
    let curve = |d: &Path| std::fs::read_to_string(d.join("learning_curve.csv")).unwrap();
    assert_eq!(curve(&a), curve(&b), "learning curves differ");
    for bad in ["0", "-1", "x"] {
        let o = train(&out("stop-bad"), None).arg(format!("--stop-after-updates={bad}")).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains("--stop-after-updates"), "{bad}: {err}");
    }
}

/// A small goal-conditioned recipe: 60 hindsight demonstrations (30 batches of 2 envs), three
/// DAgger rounds, then two PPO updates.
fn imitation_run(dir: &Path, resume: Option<&Path>) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_softrod"));
    c.current_dir(env!("CARGO_MANIFEST_DIR")).args(["train", "--config", "configs/goal_reaching.yaml", "--out"]).arg(dir);
    for s in [
        "train.n_envs=2", "train.moving_envs=1", "train.imitation.expert=drawn", "train.imitation.demonstrations=60", "train.imitation.demo_epochs=3",
        "train.imitation.rounds=3", "train.imitation.episodes_per_round=8", "train.imitation.epochs=2",
        "ppo.total_timesteps=240", "ppo.batch_size=60", "ppo.seed=4",
    ] {
        c.args(["--set", s]);
    }
    if let Some(r) = resume {
        c.arg("--resume").arg(r);
    }
    c
}

fn imitation_rows(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("imitation.csv")).map(|t| t.lines().count().saturating_sub(1)).unwrap_or(0)
}

/// Ctrl-C in the imitation warm start (in the demonstrations, and in a DAgger round) stops at
/// once with exit 130, names the phase, writes no final.ckpt but `imitation.state`, and
/// `--resume DIR/imitation.state` continues to the uninterrupted run's bytes (imitation log and
/// final checkpoint); before this, the signal was ignored until the phase ended and the run then
/// exited 0 with an unresumable "final checkpoint".
#[cfg(unix)]
#[test]
fn sigint_in_the_imitation_warm_start_resumes_to_the_same_bits() {
    let full = out("im-full");
    let o = imitation_run(&full, None).stderr(Stdio::null()).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stdout));
    let read = |d: &Path, f: &str| std::fs::read(d.join(f)).unwrap_or_else(|e| panic!("{}/{f}: {e}", d.display()));
    for (name, rows_before_signal, phase) in [("im-demo", 0, "demonstrations collected"), ("im-round", 1, "DAgger rounds done")] {
        let d = out(name);
        let child = imitation_run(&d, None).stderr(Stdio::piped()).stdout(Stdio::null()).spawn().unwrap();
        let start = Instant::now();
        // Started (the log's header exists) and `rows_before_signal` phases done.
        while !(d.join("imitation.csv").exists() && imitation_rows(&d) >= rows_before_signal) {
            assert!(start.elapsed() < Duration::from_secs(120), "the warm start did not start");
            std::thread::sleep(Duration::from_millis(10));
        }
        let signalled = Instant::now();
        assert!(Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap().success());
        let o = child.wait_with_output().unwrap();
        let said = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(130), "{said}");
        assert!(signalled.elapsed() < Duration::from_secs(5), "the signal took {:?} to act", signalled.elapsed());
        assert!(said.contains("imitation warm start") && said.contains(phase) && said.contains("--resume"), "{said}");
        assert!(!d.join("final.ckpt").exists(), "an interrupted warm start wrote final.ckpt");
        let state = d.join("imitation.state");
        assert!(state.exists());
        let r = imitation_run(&d, Some(&state)).stderr(Stdio::null()).output().unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stdout));
        assert!(!state.exists(), "the finished warm start left its state behind");
        assert!(read(&d, "imitation.csv") == read(&full, "imitation.csv"), "{name}: imitation logs differ");
        assert!(read(&d, "final.ckpt") == read(&full, "final.ckpt"), "{name}: the resumed run's final checkpoint differs");
        println!("{name}: stopped with `{}`; resumed to the same final checkpoint", said.trim());
    }
    // With no PPO phase (ppo.total_timesteps 0, as configs/goal_reaching.yaml): the resumed warm
    // start is the whole run; it was refused after the warm start ("more than the checkpoint's 0
    // timesteps") with its state already deleted.
    let only = |d: &Path, r: Option<&Path>| {
        let mut c = imitation_run(d, r);
        c.args(["--set", "ppo.total_timesteps=0"]);
        c
    };
    let full0 = out("im-full0");
    assert!(only(&full0, None).stderr(Stdio::null()).status().unwrap().success());
    let d = out("im-only");
    let child = only(&d, None).stderr(Stdio::null()).stdout(Stdio::null()).spawn().unwrap();
    while !d.join("imitation.csv").exists() {
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap().success());
    assert_eq!(child.wait_with_output().unwrap().status.code(), Some(130));
    let r = only(&d, Some(&d.join("imitation.state"))).output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(read(&d, "final.ckpt") == read(&full0, "final.ckpt"), "no PPO phase: the resumed run's final checkpoint differs");
    // A state is refused by a run with another config, naming the reason.
    let d = out("im-other");
    let child = imitation_run(&d, None).stderr(Stdio::null()).stdout(Stdio::null()).spawn().unwrap();
    while !d.join("imitation.csv").exists() {
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap().success());
    child.wait_with_output().unwrap();
    let o = imitation_run(&d, Some(&d.join("imitation.state"))).args(["--set", "train.imitation.rounds=4"]).output().unwrap();
    let said = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{said}");
    assert!(said.contains("imitation.state") && said.contains("another config"), "{said}");
}

/// A policy checkpoint (`softrod::rl::checkpoint::write_policy`, gzip-compressed as the report
/// keeps it) evaluates exactly as the run's final.ckpt, and `--resume` refuses it, naming what it
/// lacks and what to give instead.
#[test]
fn a_policy_checkpoint_evaluates_like_final_ckpt_and_does_not_resume() {
    let d = out("policy");
    assert!(train(&d, None).stderr(Stdio::null()).status().unwrap().success());
    let policy = d.join("policy.ckpt.gz");
    softrod::rl::checkpoint::write_policy(d.join("final.ckpt"), &policy).unwrap();
    assert!(std::fs::metadata(&policy).unwrap().len() * 4 < std::fs::metadata(d.join("final.ckpt")).unwrap().len());
    let eval = |ck: &Path, csv: &str| {
        let o = Command::new(env!("CARGO_BIN_EXE_softrod")).args(["eval", "--checkpoint"]).arg(ck).arg("--out").arg(d.join(csv)).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        (o.stdout, std::fs::read(d.join(csv)).unwrap())
    };
    assert_eq!(eval(&d.join("final.ckpt"), "final.csv"), eval(&policy, "policy.csv"), "eval prints and writes the same");
    let o = train(&d, Some(&policy)).args(["--set", "ppo.total_timesteps=3600"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let said = String::from_utf8_lossy(&o.stderr);
    assert!(said.contains("policy.ckpt.gz") && said.contains("policy checkpoint") && said.contains("no optimizer state") && said.contains("DIR/final.ckpt"), "{said}");
}
