//! The `softrod simulate` command end to end.

use std::path::PathBuf;
use super::common::softrod;

fn tmp(name: &str) -> PathBuf {
    super::common::tmp("cli", name)
}

fn rows(path: &std::path::Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines().skip(1).map(|l| l.split(',').map(|f| f.parse().unwrap()).collect()).collect()
}

/// The output matches the reference CSV line by line (same steps, tip within 1e-8 m,
/// forces to the reference's 7 printed digits).
#[test]
fn simulate_reproduces_the_single_action_reference() {
    let commands = tmp("single.csv");
    std::fs::write(&commands, "u1,u2,u3,u4\n0,0,1,0\n").unwrap();
    let out = tmp("single_out.csv");
    let status = softrod()
        .args(["simulate", "--config", "configs/thesis.yaml", "--commands"])
        .arg(&commands)
        .args(["--sample-every", "100", "--hold-steps", "59060", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    let header = std::fs::read_to_string(&out).unwrap().lines().next().unwrap().to_string();
    assert_eq!(header, "step,t,x,y,z,F1,F2,F3,F4");
    let got = rows(&out);
    let want = rows(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("validation/reference/shared/exp4_single_action_thesis.csv"));
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(&want) {
        assert_eq!(g[0], w[0], "step");
        assert!((g[1] - w[1]).abs() < 1e-6, "t");
        for i in 2..5 {
            assert!((g[i] - w[i]).abs() < 1e-8, "step {} col {i}: {} vs {}", g[0], g[i], w[i]);
        }
        for i in 5..9 {
            assert!((g[i] - w[i]).abs() <= 5e-7 * w[i].abs() + 1e-18, "force col {i}");
        }
    }
}

#[test]
fn blow_up_stops_with_a_message_after_writing_what_was_recorded() {
    let commands = tmp("step.csv");
    std::fs::write(&commands, "u1,u2,u3,u4\n0,0,0,0\n").unwrap();
    let out = tmp("blow.csv");
    let o = softrod()
        .args(["simulate", "--commands"])
        .arg(&commands)
        // `--record-every` is simulate's old name of `--sample-every` (an alias).
        .args(["--record-every", "1", "--set", "time.dt_factor=0.2", "--initial-forces", "0,0,0.1,0", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("warning: dt") && err.contains("blow-up"), "{err}");
    let recorded = rows(&out);
    assert!(!recorded.is_empty() && recorded.len() < 1000);
    assert!(recorded.iter().all(|r| r.iter().all(|x| x.is_finite())), "no NaN is written");
}

#[test]
fn bad_inputs_name_the_field_or_line() {
    let commands = tmp("bad.csv");
    std::fs::write(&commands, "u1,u2,u3,u4\n0,0,3,0\n").unwrap();
    let out = tmp("bad_out.csv");
    let o = softrod().args(["simulate", "--commands"]).arg(&commands).arg("--out").arg(&out).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.csv:2") && err.contains("u3"), "{err}");

    std::fs::write(&commands, "u1,u2,u3,u4\n0,0,1,0\n").unwrap();
    let o = softrod()
        .args(["simulate", "--set", "rod.n_elements=0", "--commands"])
        .arg(&commands)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("rod.n_elements") && err.contains("2..=10000"), "{err}");
}
