//! Training survives Ctrl-C: SIGINT writes a final checkpoint, and `--resume` continues to a
//! result bit-identical to an uninterrupted run with the same seed.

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

#[cfg(unix)]
#[test]
fn sigint_then_resume_equals_an_uninterrupted_run() {
    let a = out("a");
    assert!(train(&a, None).stderr(Stdio::null()).status().unwrap().success());

    let b = out("b");
    let child = train(&b, None).stderr(Stdio::null()).stdout(Stdio::piped()).spawn().unwrap();
    let start = Instant::now();
    while episodes(&b) < 5 {
        assert!(start.elapsed() < Duration::from_secs(120), "training did not start");
        std::thread::sleep(Duration::from_millis(20));
    }
    let kill = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success());
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(said.contains("interrupted after"), "{said}");
    let stopped_at = episodes(&b);
    assert!(stopped_at < 30, "stopped at {stopped_at} of 30 episodes");

    let ck = b.join("final.ckpt");
    assert!(train(&b, Some(&ck)).stderr(Stdio::null()).status().unwrap().success());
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
