//! The bad-input catalogue: each hostile input to the command-line program gives a clear message
//! that names the field or line, and a non-zero exit, never a panic. The README's table is this
//! test's output (`cargo test --release --test integration bad_inputs:: -- --nocapture`).

use std::path::PathBuf;
use std::process::Command;

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("softrod-bad-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(name: &str, text: &str) -> String {
    let p = dir().join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

fn thesis_yaml() -> String {
    std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("configs/thesis.yaml")).unwrap()
}

struct Case {
    input: &'static str,
    args: Vec<String>,
    /// Every fragment must appear in stderr.
    expect: Vec<&'static str>,
    /// Expected exit status: 2 for errors, 0 for a warning.
    code: i32,
}

fn simulate(config: &str, commands: &str, extra: &[&str]) -> Vec<String> {
    let mut a: Vec<String> = vec!["simulate".into(), "--config".into(), config.into(), "--commands".into(), commands.into()];
    a.extend(extra.iter().map(|s| s.to_string()));
    if !extra.contains(&"--out") {
        a.extend(["--out".into(), dir().join("out.csv").to_str().unwrap().into()]);
    }
    a
}

/// `train` with one override, into a fresh directory (refused before training starts).
fn train_set(config: &str, kv: &str) -> Vec<String> {
    let out = dir().join(format!("train-{}", kv.len()));
    vec!["train".into(), "--config".into(), config.into(), "--out".into(), out.to_str().unwrap().into(), "--set".into(), kv.into()]
}

fn eval(checkpoint: &str) -> Vec<String> {
    vec!["eval".into(), "--checkpoint".into(), checkpoint.into()]
}

/// A real checkpoint (two episodes of training), written once per test run (the tests that use
/// it run in parallel: the first trains, the others wait for it).
fn real_checkpoint() -> PathBuf {
    static ONCE: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    ONCE.get_or_init(train_tiny_run).clone()
}

fn train_tiny_run() -> PathBuf {
    let out = dir().join("tiny-run");
    if !out.join("final.ckpt").exists() {
        let ok = Command::new(env!("CARGO_BIN_EXE_softrod"))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .args(["train", "--out"])
            .arg(&out)
            .args(["--set", "ppo.total_timesteps=120", "--set", "train.checkpoint_every=0"])
            .output()
            .unwrap();
        assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    }
    out.join("final.ckpt")
}

/// The real checkpoint with its format version changed to 2.
fn other_version() -> String {
    let text = std::fs::read_to_string(real_checkpoint()).unwrap();
    let (header, body) = text.split_once('\n').unwrap();
    let header = header.replacen("softrod-ppo-checkpoint 1", "softrod-ppo-checkpoint 2", 1);
    write("v2.ckpt", &format!("{header}\n{body}"))
}

/// The real checkpoint cut in half.
fn truncated() -> String {
    let text = std::fs::read_to_string(real_checkpoint()).unwrap();
    write("cut.ckpt", &text[..text.len() / 2])
}

#[test]
fn every_bad_input_gives_a_clear_error_and_no_panic() {
    let good_cfg = write("good.yaml", &thesis_yaml());
    let cmds = write("cmds.csv", "u1,u2,u3,u4\n0,0,1,0\n");
    let set = |kv: &str| simulate(&good_cfg, &cmds, &["--set", Box::leak(kv.to_string().into_boxed_str())]);
    let cases = vec![
        Case { input: "missing field (`rod.density` absent)", args: simulate(&write("missing.yaml", &thesis_yaml().replace("  density:", "  # density:")), &cmds, &[]), expect: vec!["missing field `density`"], code: 2 },
        Case { input: "unknown field (`rod.colour`)", args: simulate(&write("unknown.yaml", &thesis_yaml().replace("  length:", "  colour: 3\n  length:")), &cmds, &[]), expect: vec!["unknown field `colour`"], code: 2 },
        Case { input: "duplicate section (`rod:` twice)", args: simulate(&write("dup.yaml", &format!("{}\nrod:\n  length: 0.2\n", thesis_yaml())), &cmds, &[]), expect: vec!["duplicate key `rod`", "first at line"], code: 2 },
        Case { input: "tab indentation (file starts with a tab)", args: simulate(&write("tab.yaml", &format!("\t{}", thesis_yaml())), &cmds, &[]), expect: vec!["line 1: a tab in the indentation"], code: 2 },
        Case { input: "wrong type (`rod.n_elements=abc`)", args: set("rod.n_elements=abc"), expect: vec!["n_elements", "invalid type"], code: 2 },
        Case { input: "NaN (`rod.length=.nan`)", args: set("rod.length=.nan"), expect: vec!["rod.length", "NaN", "> 0"], code: 2 },
        Case { input: "infinite (`rod.youngs_modulus=.inf`)", args: set("rod.youngs_modulus=.inf"), expect: vec!["rod.youngs_modulus", "finite"], code: 2 },
        Case { input: "negative (`rod.radius=-0.009`)", args: set("rod.radius=-0.009"), expect: vec!["rod.radius", "> 0"], code: 2 },
        Case { input: "zero (`rod.density=0`)", args: set("rod.density=0"), expect: vec!["rod.density", "> 0"], code: 2 },
        Case { input: "n_elements out of range (`rod.n_elements=1`)", args: set("rod.n_elements=1"), expect: vec!["rod.n_elements", "2..=10000"], code: 2 },
        Case { input: "zero direction (`rod.direction=[0,0,0]`)", args: set("rod.direction=[0,0,0]"), expect: vec!["rod.direction", "non-zero"], code: 2 },
        Case { input: "normal not perpendicular (`rod.normal=[0,0.5,1]`)", args: set("rod.normal=[0,0.5,1]"), expect: vec!["rod.normal", "perpendicular"], code: 2 },
        Case { input: "both `time.dt` and `time.dt_factor`", args: set("time.dt=1e-4"), expect: vec!["`time`", "exactly one"], code: 2 },
        Case { input: "negative damping (`damping.constant=-1`)", args: set("damping.constant=-1"), expect: vec!["damping.constant", ">= 0"], code: 2 },
        Case { input: "gravity not finite (`forcing.gravity=[0,0,.nan]`)", args: set("forcing.gravity=[0,0,.nan]"), expect: vec!["forcing.gravity", "1000 m/s^2"], code: 2 },
        Case { input: "gravity too large (`forcing.gravity=[0,0,-5000]`)", args: set("forcing.gravity=[0,0,-5000]"), expect: vec!["forcing.gravity", "|g| <= 1000"], code: 2 },
        Case { input: "misspelt forcing (`forcing.gravty=[0,0,-9.81]`)", args: set("forcing.gravty=[0,0,-9.81]"), expect: vec!["unknown field `gravty`"], code: 2 },
        Case { input: "randomisation range reversed (`domain_randomization.damping=[2,0.5]`)", args: set("domain_randomization.damping=[2,0.5]"), expect: vec!["domain_randomization.damping", "lo <= hi"], code: 2 },
        Case { input: "randomisation factor too large (`domain_randomization.youngs_modulus=[1,50]`)", args: set("domain_randomization.youngs_modulus=[1,50]"), expect: vec!["domain_randomization.youngs_modulus", "<= 10"], code: 2 },
        Case { input: "negative sensor noise (`domain_randomization.observation_noise=-1`)", args: set("domain_randomization.observation_noise=-1"), expect: vec!["domain_randomization.observation_noise", "[0, 0.01]"], code: 2 },
        Case { input: "rollout too large (`ppo.n_steps=1000000000`)", args: train_set(&good_cfg, "ppo.n_steps=1000000000"), expect: vec!["ppo.n_steps", "1..=1048576"], code: 2 },
        Case { input: "network too large (`ppo.policy_net=[100000,100000]`)", args: train_set(&good_cfg, "ppo.policy_net=[100000,100000]"), expect: vec!["ppo.policy_net", "16384"], code: 2 },
        Case { input: "too many epochs (`ppo.n_epochs=100000`)", args: train_set(&good_cfg, "ppo.n_epochs=100000"), expect: vec!["ppo.n_epochs", "1..=1000"], code: 2 },
        Case { input: "too many environments (`train.n_envs=1000000`)", args: train_set(&good_cfg, "train.n_envs=1000000"), expect: vec!["`train.n_envs`", "1..=1024"], code: 2 },
        Case { input: "recording too large (`--hold-steps 1000000000 --sample-every 1`)", args: simulate(&good_cfg, &cmds, &["--hold-steps", "1000000000", "--sample-every", "1"]), expect: vec!["--sample-every", "20000000"], code: 2 },
        Case { input: "nesting too deep (`rod.start` = 100000 nested lists)", args: simulate(&write("deep.yaml", &thesis_yaml().replace("  start: [0.0, 0.0, 0.0]", &format!("  start: {}{}", "[".repeat(100_000), "]".repeat(100_000)))), &cmds, &[]), expect: vec!["nested deeper than 64"], code: 2 },
        Case { input: "a 50 MB value (`rod.length` = 50 MB string)", args: simulate(&write("long.yaml", &thesis_yaml().replace("  length: 0.1", &format!("  length: {}", "a".repeat(50_000_000)))), &cmds, &[]), expect: vec!["bytes: a config is at most 1048576 bytes"], code: 2 },
        Case { input: "a long value is cut in the message (`rod.length` = 100 KB string)", args: simulate(&write("long2.yaml", &thesis_yaml().replace("  length: 0.1", &format!("  length: {}", "a".repeat(100_000)))), &cmds, &[]), expect: vec!["rod.length", "bytes in all"], code: 2 },
        Case { input: "initial force above the maximum (`--initial-forces 100,0,0,0`)", args: simulate(&good_cfg, &cmds, &["--initial-forces", "100,0,0,0"]), expect: vec!["--initial-forces", "[0, 0.6] N"], code: 2 },
        Case { input: "negative initial force (`--initial-forces -0.1,0,0,0`)", args: simulate(&good_cfg, &cmds, &["--initial-forces=-0.1,0,0,0"]), expect: vec!["--initial-forces", "-0.1", "[0, 0.6] N"], code: 2 },
        Case { input: "time step beyond the stability limit (`time.dt_factor=0.3`)", args: set("time.dt_factor=0.3"), expect: vec!["warning: dt", "stability limit", "blow-up"], code: 2 },
        Case { input: "a stiffer material at the thesis dt (`rod.youngs_modulus=1e9`)", args: set("rod.youngs_modulus=1e9"), expect: vec!["warning: dt", "sqrt(E/rho)", "blow-up"], code: 2 },
        Case { input: "a huge initial force is printed compactly (`--initial-forces 1e300,0,0,0`)", args: simulate(&good_cfg, &cmds, &["--initial-forces", "1e300,0,0,0"]), expect: vec!["--initial-forces", "= 1e300:", "[0, 0.6] N"], code: 2 },
        Case { input: "too few initial forces (`--initial-forces 0.1,0.2`)", args: simulate(&good_cfg, &cmds, &["--initial-forces", "0.1,0.2"]), expect: vec!["--initial-forces", "2 values", "exactly 4"], code: 2 },
        Case { input: "a record interval longer than the run (`--sample-every 18446744073709551615`)", args: simulate(&good_cfg, &cmds, &["--sample-every", "18446744073709551615"]), expect: vec!["--sample-every", "1000 steps", "no sample"], code: 2 },
        Case { input: "a blow-up at a huge time is printed compactly (`rod.length=1e300`)", args: set("rod.length=1e300"), expect: vec!["blow-up at step 1 (t = 1.667e297 s)"], code: 2 },
        Case { input: "imitation batch too large (`train.imitation.batch_size=1000000`)", args: train_set(&good_cfg, "train.imitation.batch_size=1000000"), expect: vec!["train.imitation.batch_size", "1..=65536"], code: 2 },
        Case { input: "environments too large for memory (`train.n_envs=1024 rod.n_elements=10000`)", args: { let mut a = train_set(&good_cfg, "train.n_envs=1024"); a.extend(["--set".to_string(), "rod.n_elements=10000".to_string()]); a }, expect: vec!["num_envs", "rod.n_elements + 1) <= 1048576"], code: 2 },
        Case { input: "shear modulus implausible (`rod.shear_modulus=1e-300`)", args: set("rod.shear_modulus=1e-300"), expect: vec!["rod.shear_modulus", "G/E in [0.3322, 10]"], code: 2 },
        Case { input: "radius above the length (`rod.radius=0.2`)", args: set("rod.radius=0.2"), expect: vec!["rod.radius", "at most rod.length"], code: 2 },
        Case { input: "base far from the origin (`rod.start=[1e15,0,0]`)", args: set("rod.start=[1e15,0,0]"), expect: vec!["rod.start", "1000 rod lengths"], code: 2 },
        Case { input: "empty command file", args: simulate(&good_cfg, &write("empty.csv", ""), &[]), expect: vec!["empty.csv:1", "empty file"], code: 2 },
        Case { input: "command header wrong", args: simulate(&good_cfg, &write("hdr.csv", "a,b,c,d\n0,0,0,0\n"), &[]), expect: vec!["hdr.csv:1", "expected `u1,u2,u3,u4`"], code: 2 },
        Case { input: "command row too short", args: simulate(&good_cfg, &write("short.csv", "u1,u2,u3,u4\n0,0,1\n"), &[]), expect: vec!["short.csv:2", "3 values: expected 4"], code: 2 },
        Case { input: "command outside {-1,0,1}", args: simulate(&good_cfg, &write("range.csv", "u1,u2,u3,u4\n0,0,1,0\n0,2,0,0\n"), &[]), expect: vec!["range.csv:3", "u2 = `2`", "-1, 0 or 1"], code: 2 },
        Case { input: "command not a number", args: simulate(&good_cfg, &write("nan.csv", "u1,u2,u3,u4\n0,x,0,0\n"), &[]), expect: vec!["nan.csv:2", "u2 = `x`"], code: 2 },
        Case {
            input: "action outside {0,1,2} (rollout)",
            args: vec!["rollout".into(), "--config".into(), good_cfg.clone(), "--actions".into(), write("act.csv", "a1,a2,a3,a4\n0,3,0,0\n"), "--out".into(), dir().join("r.jsonl").to_str().unwrap().into()],
            expect: vec!["act.csv:2", "a2 = `3`"],
            code: 2,
        },
        Case { input: "unwritable output path", args: simulate(&good_cfg, &cmds, &["--out", "/nonexistent-dir/out.csv"]), expect: vec!["/nonexistent-dir/out.csv", "No such file"], code: 2 },
        Case { input: "missing config file", args: simulate("/nonexistent.yaml", &cmds, &[]), expect: vec!["/nonexistent.yaml", "No such file"], code: 2 },
        Case { input: "checkpoint that is not one", args: eval(&write("garbage.ckpt", "not a checkpoint")), expect: vec!["garbage.ckpt", "not a softrod PPO checkpoint"], code: 2 },
        Case { input: "checkpoint from another version", args: eval(&other_version()), expect: vec!["v2.ckpt", "version"], code: 2 },
        Case { input: "checkpoint truncated", args: eval(&truncated()), expect: vec!["cut.ckpt"], code: 2 },
    ];
    println!("| input | message |\n|---|---|");
    for c in &cases {
        let o = Command::new(env!("CARGO_BIN_EXE_softrod")).args(&c.args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        assert!(!err.contains("panicked"), "{}: panicked: {err}", c.input);
        assert_eq!(o.status.code(), Some(c.code), "{}: {err}", c.input);
        for e in &c.expect {
            assert!(err.contains(e), "{}: expected `{e}` in: {err}", c.input);
        }
        let first = err.lines().filter(|l| l.starts_with("error") || l.starts_with("warning")).collect::<Vec<_>>().join(" / ");
        println!("| {} | `{}` |", c.input, first.replace(dir().to_str().unwrap(), "DIR").replace('|', "\\|"));
    }
}

/// Nothing the user had is destroyed: a failed `simulate` or `rollout` leaves an existing output
/// as it was (outputs appear only when complete), an input named as the output is refused, and
/// no temporary file is left behind.
#[test]
fn failed_runs_leave_existing_files_alone() {
    let d = dir().join("keep");
    std::fs::create_dir_all(&d).unwrap();
    let cfg = write("keep/good.yaml", &thesis_yaml());
    let bad = write("keep/bad.csv", "u1,u2,u3,u4\n0,0,9,0\n");
    let good = write("keep/good.csv", "u1,u2,u3,u4\n0,0,1,0\n");
    let actions = write("keep/actions.csv", "a1,a2,a3,a4\n0,0,1,0\n");
    let run = |args: Vec<String>| Command::new(env!("CARGO_BIN_EXE_softrod")).args(&args).output().unwrap();
    let kept = write("keep/o.csv", "keep\n");
    // 1. Bad commands: the run fails, o.csv keeps its contents.
    let o = run(simulate(&cfg, &bad, &["--out", &kept]));
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read_to_string(&kept).unwrap(), "keep\n");
    // 2. The commands file as the output: refused, the commands intact.
    let o = run(simulate(&cfg, &good, &["--out", &good]));
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("is also the input"), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read_to_string(&good).unwrap(), "u1,u2,u3,u4\n0,0,1,0\n");
    // 3. The config as the rollout output: refused, the config intact.
    let o = run(vec!["rollout".into(), "--config".into(), cfg.clone(), "--actions".into(), actions.clone(), "--out".into(), cfg.clone()]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read_to_string(&cfg).unwrap(), thesis_yaml());
    // 4. A good run replaces o.csv whole.
    let o = run(simulate(&cfg, &good, &["--out", &kept]));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::read_to_string(&kept).unwrap().starts_with("step,t,x,y,z"));
    let leftovers: Vec<_> = std::fs::read_dir(&d).unwrap().filter_map(|e| e.ok()).filter(|e| e.file_name().to_string_lossy().contains(".tmp-")).collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

/// Training that goes non-finite stops with an error naming the update and the quantity, keeps
/// the last finite state as a checkpoint that loads, and writes no final checkpoint; a crafted
/// checkpoint with a negative Adam second moment is refused on load.
#[test]
fn non_finite_training_stops_cleanly() {
    let out = dir().join("diverged");
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_softrod"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["train", "--out"])
        .arg(&out)
        .args(["--set", "ppo.learning_rate=1e300", "--set", "ppo.total_timesteps=600", "--set", "train.checkpoint_every=0"])
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{said}");
    assert!(said.contains("training diverged at update 1") && said.contains("not finite") && said.contains("last_finite.ckpt"), "{said}");
    assert!(!out.join("final.ckpt").exists(), "a checkpoint of the non-finite state was written");
    let e = Command::new(env!("CARGO_BIN_EXE_softrod")).args(eval(out.join("last_finite.ckpt").to_str().unwrap())).output().unwrap();
    assert!(e.status.success(), "the kept checkpoint does not load: {}", String::from_utf8_lossy(&e.stderr));

    let text = std::fs::read_to_string(real_checkpoint()).unwrap();
    let body = text.split_once('\n').unwrap().1;
    let mut v: serde_json::Value = serde_json::from_str(body).unwrap();
    v["adam"]["v"][0] = serde_json::json!(-1.0);
    let body = serde_json::to_string(&v).unwrap();
    let crafted = write("negative_v.ckpt", &format!("softrod-ppo-checkpoint 1 fnv1a64={:016x} bytes={}\n{body}", softrod::rl::checkpoint::fnv1a64(body.as_bytes()), body.len()));
    let e = Command::new(env!("CARGO_BIN_EXE_softrod")).args(eval(&crafted)).output().unwrap();
    let said = String::from_utf8_lossy(&e.stderr);
    assert_eq!(e.status.code(), Some(2), "{said}");
    assert!(said.contains("Adam second moment"), "{said}");
}

/// A UTF-8 byte-order mark before a command file's header is accepted (spreadsheets write one).
#[test]
fn a_byte_order_mark_is_accepted() {
    let cfg = write("bom.yaml", &thesis_yaml());
    let cmds = write("bom.csv", "\u{feff}u1,u2,u3,u4\n0,0,1,0\n");
    let o = Command::new(env!("CARGO_BIN_EXE_softrod")).args(simulate(&cfg, &cmds, &[])).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The targets and paths files of `eval` too (they said "the first line must be the header").
    let ckpt = real_checkpoint();
    let targets = write("bom_targets.csv", "\u{feff}x,y,z\n0.005,0,0.099\n");
    let paths = write("bom_paths.csv", "\u{feff}path,waypoint,x,y,z,k1,k2,k3,k4\n0,0,0,0,0.1,0,0,0,0\n0,1,0.004,0,0.1,0,0,0,0\n");
    for (flag, file) in [("--targets", &targets), ("--paths", &paths)] {
        let mut args = eval(ckpt.to_str().unwrap());
        args.extend([flag.to_string(), file.clone()]);
        let o = Command::new(env!("CARGO_BIN_EXE_softrod")).args(&args).output().unwrap();
        assert!(o.status.success(), "{flag}: {}", String::from_utf8_lossy(&o.stderr));
    }
}

/// No command writes over one of its inputs, whatever path names it (`./x`, an absolute path, a
/// symlink), and a failed run leaves an existing output as it was: eval's trajectory, recording
/// and `--targets` table, rollout's and simulate's recordings, view's page and animate's image
/// (issue: reliability round three, data loss 1-3).
#[test]
fn no_command_writes_over_its_inputs() {
    let d = dir().join("inputs");
    std::fs::create_dir_all(&d).unwrap();
    let ckpt = d.join("c.ckpt");
    std::fs::copy(real_checkpoint(), &ckpt).unwrap();
    let ckpt = ckpt.to_str().unwrap().to_string();
    let before = std::fs::read(&ckpt).unwrap();
    let cfg = write("inputs/cfg.yaml", &thesis_yaml());
    let cmds = write("inputs/cmd.csv", "u1,u2,u3,u4\n0,0,1,0\n");
    let actions = write("inputs/act.csv", "a1,a2,a3,a4\n0,0,1,0\n");
    let targets = write("inputs/t.csv", "x,y,z\n0.0592,0,0.0783\n");
    let link = d.join("link.ckpt");
    let _ = std::fs::remove_file(&link);
    #[cfg(unix)]
    std::os::unix::fs::symlink(&ckpt, &link).unwrap();
    let run = |args: &[&str]| Command::new(env!("CARGO_BIN_EXE_softrod")).current_dir(&d).args(args).output().unwrap();
    let refused = |args: &[&str]| {
        let o = run(args);
        let said = String::from_utf8_lossy(&o.stderr).to_string();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {said}");
        assert!(said.contains("is also the input"), "{args:?}: {said}");
    };
    let dot = "./c.ckpt";
    let mut cases: Vec<Vec<&str>> = vec![
        vec!["eval", "--checkpoint", &ckpt, "--out", &ckpt],
        vec!["eval", "--checkpoint", &ckpt, "--out", dot],
        vec!["eval", "--checkpoint", &ckpt, "--record", dot],
        vec!["eval", "--checkpoint", &ckpt, "--targets", &targets, "--out", &targets],
        vec!["eval", "--checkpoint", &ckpt, "--targets", &targets, "--out", dot],
        vec!["rollout", "--config", &cfg, "--actions", &actions, "--out", "o.jsonl", "--record", &actions],
        vec!["rollout", "--config", &cfg, "--actions", &actions, "--out", "o.jsonl", "--record", &cfg],
        vec!["simulate", "--config", &cfg, "--commands", &cmds, "--out", "o.csv", "--record-rod", &cmds],
        vec!["simulate", "--config", &cfg, "--commands", &cmds, "--out", "o.csv", "--record-rod", "./cfg.yaml"],
    ];
    let link_s = link.to_str().unwrap().to_string();
    if cfg!(unix) {
        cases.push(vec!["eval", "--checkpoint", &ckpt, "--out", &link_s]);
    }
    for c in &cases {
        refused(c);
    }
    assert_eq!(std::fs::read(&ckpt).unwrap(), before, "the checkpoint changed");
    assert_eq!(std::fs::read_to_string(&cfg).unwrap(), thesis_yaml());
    assert_eq!(std::fs::read_to_string(&cmds).unwrap(), "u1,u2,u3,u4\n0,0,1,0\n");
    assert_eq!(std::fs::read_to_string(&actions).unwrap(), "a1,a2,a3,a4\n0,0,1,0\n");
    assert_eq!(std::fs::read_to_string(&targets).unwrap(), "x,y,z\n0.0592,0,0.0783\n");

    // A recording to view and animate; then the recording as their output, by other names.
    let o = run(&["rollout", "--config", &cfg, "--actions", &actions, "--out", "o.jsonl", "--record", "rec.jsonl"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rec = std::fs::read(d.join("rec.jsonl")).unwrap();
    let abs = d.join("rec.jsonl").to_str().unwrap().to_string();
    refused(&["view", "rec.jsonl", "--out", "./rec.jsonl", "--no-open"]);
    refused(&["view", "rec.jsonl", "--out", &abs, "--no-open"]);
    refused(&["animate", "rec.jsonl", "--out", "./rec.jsonl"]);
    // A failed rollout (a bad config) leaves the existing recording whole.
    let o = run(&["rollout", "--config", &cfg, "--actions", &actions, "--out", "o.jsonl", "--record", "rec.jsonl", "--set", "rod.n_elements=0"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read(d.join("rec.jsonl")).unwrap(), rec, "a failed rollout changed the recording");
    let leftovers: Vec<_> = std::fs::read_dir(&d).unwrap().filter_map(|e| e.ok()).filter(|e| e.file_name().to_string_lossy().contains(".tmp-")).collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

/// `eval --set` may change the model, not what the policy observes or how it acts: a checkpoint
/// evaluated with another observation or actuator layout is refused naming the field (it
/// panicked in the network before), and a model override still evaluates (issue: reliability
/// round three, crashes).
#[test]
fn eval_refuses_an_observation_the_policy_was_not_trained_on() {
    let ckpt = real_checkpoint();
    let ckpt = ckpt.to_str().unwrap();
    for (set, field) in [
        ("env.observation.forces=true", "env.observation.forces"),
        ("env.observation.goal_lattice=true", "env.observation.goal_lattice"),
        ("env.observation.error=true", "env.observation.error"),
        ("actuation.layout=three_chamber", "actuation.layout"),
    ] {
        let mut args = eval(ckpt);
        args.extend(["--set".to_string(), set.to_string()]);
        let o = Command::new(env!("CARGO_BIN_EXE_softrod")).args(&args).output().unwrap();
        let said = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{set}: {said}");
        assert!(said.contains(field) && said.contains("as the checkpoint was trained"), "{set}: {said}");
    }
    let mut args = eval(ckpt);
    args.extend(["--set".to_string(), "forcing.gravity=[0, 0, -1]".to_string()]);
    let o = Command::new(env!("CARGO_BIN_EXE_softrod")).args(&args).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Two trainings cannot share a run directory: while one runs (its `.lock` present), a second on
/// the same `--out` is refused even with `--overwrite`, naming the first's process; the first
/// finishes normally and leaves no lock (issue: reliability round three, data loss 5).
#[test]
fn two_trainings_cannot_share_a_run_directory() {
    let out = dir().join("shared-run");
    let _ = std::fs::remove_dir_all(&out);
    let mut first = Command::new(env!("CARGO_BIN_EXE_softrod"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["train", "--out"])
        .arg(&out)
        .args(["--set", "ppo.total_timesteps=9600", "--set", "train.checkpoint_every=0"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let lock = out.join(".lock");
    let t0 = std::time::Instant::now();
    while !lock.exists() && t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert!(lock.exists(), "the first training never locked its directory");
    let second = Command::new(env!("CARGO_BIN_EXE_softrod"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["train", "--overwrite", "--out"])
        .arg(&out)
        .args(["--set", "ppo.total_timesteps=240"])
        .output()
        .unwrap();
    let still_running = first.try_wait().unwrap().is_none();
    let said = String::from_utf8_lossy(&second.stderr);
    assert!(still_running, "the first training ended before the second was tried: lengthen it");
    assert_eq!(second.status.code(), Some(2), "{said}");
    assert!(said.contains("is in use by process"), "{said}");
    assert!(first.wait().unwrap().success());
    assert!(!lock.exists(), "the lock outlived its training");
    assert!(out.join("final.ckpt").exists());
}

/// Silent wrong results made errors: `--models 0` (ran one episode), a seed range past u64 (wrapped
/// around), a `--targets` row or a `--paths` waypoint farther than `env.target.position` allows
/// (evaluated, NaN rows), more episodes than an eval holds.
#[test]
fn eval_refuses_counts_seeds_and_targets_out_of_range() {
    let ckpt = real_checkpoint();
    let ckpt = ckpt.to_str().unwrap();
    let far = write("far_targets.csv", "x,y,z\n0.05,0,0.08\n1e9,0,0\n");
    // Coordinates of 1e308 (finite) gave NaN errors and exit 0.
    let far_paths = write("far_paths.csv", "path,waypoint,x,y,z,k1,k2,k3,k4\n0,0,0,0,0.1,0,0,0,0\n0,1,1e308,0,0.1,0,0,0,0\n");
    for (extra, needle) in [
        (vec!["--models", "0"], "--models"),
        (vec!["--models", "2", "--seed", "18446744073709551615"], "--seed"),
        (vec!["--targets", far.as_str()], "target 1"),
        (vec!["--paths", far_paths.as_str()], "path 0 waypoint 1"),
        (vec!["--models", "1000000000"], "1..=1000000"),
        // The header's interval in simulation steps wrapped to 18446744073709550616.
        (vec!["--record", "/tmp/softrod-never-written.rec.jsonl", "--record-every", "18446744073709551615"], "--record-every"),
    ] {
        let mut args = eval(ckpt);
        args.extend(extra.iter().map(|s| s.to_string()));
        let o = Command::new(env!("CARGO_BIN_EXE_softrod")).args(&args).output().unwrap();
        let said = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {said}");
        assert!(said.contains(needle), "{extra:?}: {said}");
    }
}

/// A temporary file that a killed run left beside an output (SIGKILL skips every clean-up path)
/// is removed by the next write there; one of a process that still runs, or one written a moment
/// ago, is kept.
#[cfg(target_os = "linux")]
#[test]
fn temporaries_of_killed_runs_are_removed_by_the_next_write() {
    let d = dir().join("stale");
    std::fs::create_dir_all(&d).unwrap();
    let mut gone = Command::new("true").spawn().unwrap();
    let dead = gone.id();
    gone.wait().unwrap();
    let stale = d.join(format!(".o.tmp-{dead}.csv"));
    let live = d.join(format!(".o.tmp-{}.csv", std::process::id()));
    let fresh = d.join(format!(".o.tmp-{}.csv", dead + 1_000_000));
    for f in [&stale, &live, &fresh] {
        std::fs::write(f, "half a file").unwrap();
    }
    // Not written for an hour (a dead process's temporary is removed once 10 minutes old).
    let hour_ago = std::time::SystemTime::now() - std::time::Duration::from_secs(3600);
    for f in [&stale, &live] {
        std::fs::File::options().write(true).open(f).unwrap().set_modified(hour_ago).unwrap();
    }
    let cfg = write("stale.yaml", &thesis_yaml());
    let cmds = write("stale_cmds.csv", "u1,u2,u3,u4\n0,0,1,0\n");
    let o = Command::new(env!("CARGO_BIN_EXE_softrod")).args(simulate(&cfg, &cmds, &["--out", d.join("o.csv").to_str().unwrap()])).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!stale.exists(), "the dead run's temporary is still there");
    assert!(live.exists(), "a running process's temporary was removed");
    assert!(fresh.exists(), "a temporary written a moment ago was removed (a writer in another PID namespace looks dead)");
}
