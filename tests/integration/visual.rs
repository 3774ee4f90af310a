//! Recordings, animations and the HTML viewer end to end: `simulate --record-rod`,
//! `rollout --record`, `eval --record`, `animate`, `view`, and the viewer in a real headless
//! Chromium (skipped with a message when none is installed, unless SOFTROD_REQUIRE_BROWSER=1,
//! which CI sets).

use softrod::recording::Recording;
use std::path::{Path, PathBuf};
use super::common::softrod;
use std::process::{Command, Output};

fn tmp(name: &str) -> PathBuf {
    super::common::tmp("visual", name)
}

fn ok(o: Output) -> Output {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

fn err(o: Output) -> String {
    assert_eq!(o.status.code(), Some(2), "expected a usage error: {}", String::from_utf8_lossy(&o.stdout));
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A 20-step rollout of run 4's target, recorded every control step.
fn rollout_recording(name: &str, every: u64) -> (PathBuf, Vec<serde_json::Value>) {
    let actions = tmp(&format!("{name}_actions.csv"));
    let rows: String = (0..20).map(|k| if k < 12 { "0,0,1,0\n" } else { "0,1,0,0\n" }).collect();
    std::fs::write(&actions, format!("a1,a2,a3,a4\n{rows}")).unwrap();
    let (out, rec) = (tmp(&format!("{name}.jsonl")), tmp(&format!("{name}.rec.jsonl")));
    ok(softrod()
        .args(["rollout", "--config", "configs/thesis.yaml", "--actions"])
        .arg(&actions)
        .arg("--out")
        .arg(&out)
        .arg("--record")
        .arg(&rec)
        .args(["--record-every", &every.to_string()])
        .output()
        .unwrap());
    let lines = std::fs::read_to_string(&out).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    (rec, lines)
}

/// The recording holds what the rollout reported, bit for bit: the tip, the target, the tip
/// error and the forces of every step, and the reset state as frame 0.
#[test]
fn a_rollout_recording_holds_the_rollout() {
    let (rec, lines) = rollout_recording("every1", 1);
    let r = Recording::read(rec.to_str().unwrap()).unwrap();
    assert_eq!(r.header.source, "rollout");
    assert_eq!(r.header.n_elements, 30);
    assert_eq!(r.header.every_steps, 1000);
    assert_eq!(r.frames.len(), 21, "the reset and 20 steps");
    assert_eq!(r.frames[0].rod.step, 0);
    assert_eq!(r.frames[0].rod.forces, [0.0; 4]);
    for (f, l) in r.frames[1..].iter().zip(&lines) {
        let info = &l["info"];
        let v = |x: &serde_json::Value| x.as_f64().unwrap();
        let tip: Vec<f64> = info["tip"].as_array().unwrap().iter().map(v).collect();
        assert_eq!(f.tip().to_vec(), tip);
        assert_eq!(f.tip_error, Some(v(&info["tip_error"])));
        assert_eq!(f.target.unwrap().to_vec(), info["target"].as_array().unwrap().iter().map(v).collect::<Vec<_>>());
        assert_eq!(f.rod.forces, info["forces"].as_array().unwrap().iter().map(v).collect::<Vec<_>>());
        assert_eq!(f.rod.time, v(&info["time"]));
    }
    // Every 3rd control step, and the last.
    let (rec3, _) = rollout_recording("every3", 3);
    let r3 = Recording::read(rec3.to_str().unwrap()).unwrap();
    let steps: Vec<u64> = r3.frames.iter().map(|f| f.rod.step / 1000).collect();
    assert_eq!(steps, [0, 3, 6, 9, 12, 15, 18, 20]);
    assert_eq!(r3.frames.last(), r.frames.last());
}

/// Recording the rod from `simulate` does not change the trajectory, and its frames sit on the
/// chosen steps.
#[test]
fn simulate_records_the_rod_without_changing_the_run() {
    let commands = tmp("sim_commands.csv");
    std::fs::write(&commands, "u1,u2,u3,u4\n1,0,0,0\n0,0,1,0\n").unwrap();
    let run = |out: &Path, rod: Option<&Path>| {
        let mut c = softrod();
        c.args(["simulate", "--commands"]).arg(&commands).args(["--record-every", "50", "--hold-steps", "300", "--out"]).arg(out);
        if let Some(p) = rod {
            c.arg("--record-rod").arg(p).args(["--rod-every", "350"]);
        }
        ok(c.output().unwrap());
    };
    let (plain, recorded, rod) = (tmp("plain.csv"), tmp("recorded.csv"), tmp("rod.jsonl"));
    run(&plain, None);
    run(&recorded, Some(&rod));
    assert_eq!(std::fs::read(&plain).unwrap(), std::fs::read(&recorded).unwrap());
    let r = Recording::read(rod.to_str().unwrap()).unwrap();
    assert_eq!(r.header.source, "simulate");
    let steps: Vec<u64> = r.frames.iter().map(|f| f.rod.step).collect();
    assert_eq!(steps, [0, 350, 700, 1050, 1400, 1750, 2100]);
    assert!(r.frames.iter().all(|f| f.target.is_none() && f.tip_error.is_none()));
    // Every frame's tip is the tip CSV's row of that step (both sampled inside `run`).
    let csv = std::fs::read_to_string(&plain).unwrap();
    let rows: Vec<Vec<f64>> = csv.lines().skip(1).map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    for f in &r.frames[1..] {
        let row = rows.iter().find(|row| row[0] == f.rod.step as f64).unwrap();
        assert_eq!(f.tip().to_vec(), row[2..5].to_vec(), "step {}", f.rod.step);
        assert_eq!(f.rod.forces, row[5..9].to_vec());
    }
}

/// `eval --record` on a committed policy: the last frame's tip error is the one eval prints.
#[test]
fn eval_records_the_policy_episode() {
    let (rec, csv) = (tmp("eval.rec.jsonl"), tmp("eval.csv"));
    ok(softrod()
        .args(["eval", "--checkpoint", "report/ppo_run4_thesis_seed0/final.ckpt", "--out"])
        .arg(&csv)
        .arg("--record")
        .arg(&rec)
        .output()
        .unwrap());
    let r = Recording::read(rec.to_str().unwrap()).unwrap();
    assert_eq!(r.header.source, "eval");
    assert_eq!(r.frames.len(), 61);
    let text = std::fs::read_to_string(&csv).unwrap();
    let head: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let col = head.iter().position(|h| *h == "tip_error").unwrap();
    let last: f64 = text.lines().last().unwrap().split(',').nth(col).unwrap().parse().unwrap();
    assert_eq!(r.frames.last().unwrap().tip_error, Some(last));
    let e = err(softrod()
        .args(["eval", "--checkpoint", "report/ppo_run4_thesis_seed0/final.ckpt", "--models", "3", "--record"])
        .arg(tmp("no.jsonl"))
        .output()
        .unwrap());
    assert!(e.contains("--record records one episode"), "{e}");
}

/// Pixels of an indexed GIF frame that are not the background (index of white).
fn inked(frame: &[u8], white: u8) -> usize {
    frame.iter().filter(|&&i| i != white).count()
}

#[test]
fn animate_writes_a_gif_and_a_png_frame() {
    let (rec, _) = rollout_recording("anim", 1);
    let gif = tmp("anim.gif");
    ok(softrod().arg("animate").arg(&rec).arg("--out").arg(&gif).args(["--width", "600"]).output().unwrap());
    let decoder = |p: &Path| {
        let mut opts = gif::DecodeOptions::new();
        opts.set_color_output(gif::ColorOutput::Indexed);
        opts.read_info(std::fs::File::open(p).unwrap()).unwrap()
    };
    let mut d = decoder(&gif);
    assert_eq!((d.width(), d.height()), (600, 248));
    let white = 215; // the palette's cube entry (255, 255, 255)
    let mut frames = Vec::new();
    while let Some(f) = d.read_next_frame().unwrap() {
        frames.push((f.delay, f.buffer.to_vec()));
    }
    assert_eq!(frames.len(), 21);
    // One control step is 1/6 s of simulated time: 17 cs at 1x; the last frame is held 2 s.
    assert_eq!(frames[0].0, 17);
    assert_eq!(frames.last().unwrap().0, 200);
    for (_, f) in &frames {
        let ink = inked(f, white);
        assert!(ink > 2000 && ink < f.len() / 2, "a frame with {ink} inked pixels");
    }
    assert_ne!(frames[0].1, frames[20].1, "the rod moved");
    // Subsampled: at most 5 frames, the last kept.
    let small = tmp("small.gif");
    ok(softrod().arg("animate").arg(&rec).arg("--out").arg(&small).args(["--max-frames", "5", "--width", "300"]).output().unwrap());
    let mut d = decoder(&small);
    let mut n = 0;
    while d.read_next_frame().unwrap().is_some() {
        n += 1;
    }
    assert_eq!(n, 5, "frames 0, 5, 10, 15 and 20 (the last)");
    let png = tmp("frame.png");
    ok(softrod().arg("animate").arg(&rec).arg("--out").arg(&png).args(["--frame", "7"]).output().unwrap());
    assert_eq!(&std::fs::read(&png).unwrap()[..8], b"\x89PNG\r\n\x1a\n");
    // Bad input names the option and the allowed range.
    let e = err(softrod().arg("animate").arg(&rec).arg("--out").arg(&png).args(["--frame", "99"]).output().unwrap());
    assert!(e.contains("--frame = 99") && e.contains("21 frames"), "{e}");
    let e = err(softrod().arg("animate").arg(&rec).arg("--out").arg(&gif).args(["--width", "10"]).output().unwrap());
    assert!(e.contains("--width = 10") && e.contains("240..=4096"), "{e}");
    let e = err(softrod().arg("animate").arg(&rec).arg("--out").arg(tmp("x.mp4")).output().unwrap());
    assert!(e.contains(".gif") && e.contains(".png"), "{e}");
    let e = err(softrod().args(["animate", "configs/thesis.yaml", "--out"]).arg(&gif).output().unwrap());
    assert!(e.contains("configs/thesis.yaml:1") && e.contains("not a softrod recording"), "{e}");
}

/// The browser to test the viewer in: $SOFTROD_CHROMIUM, or Debian's chromium.
fn chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("SOFTROD_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    ["/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome"].iter().map(PathBuf::from).find(|p| p.exists())
}

/// Runs headless Chromium on `url` with `args`, killed after 120 s; returns (stdout, stderr).
/// The output goes to files: the page's DOM is larger than a pipe holds.
fn headless(browser: &Path, profile: &Path, args: &[&str], url: &str) -> (String, String) {
    let (out, err) = (tmp("chromium.stdout"), tmp("chromium.stderr"));
    let mut child = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            "--window-size=1000,900",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(args)
        .arg(url)
        .stdout(std::fs::File::create(&out).unwrap())
        .stderr(std::fs::File::create(&err).unwrap())
        .spawn()
        .expect("start chromium");
    let start = std::time::Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            let read = |p: &Path| String::from_utf8_lossy(&std::fs::read(p).unwrap_or_default()).into_owned();
            return (read(&out), read(&err));
        }
        if start.elapsed().as_secs() > 120 {
            let _ = child.kill();
            panic!("chromium did not finish in 120 s");
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
}

/// The viewer in a real browser: it loads the recording, draws a non-blank 3-D canvas and plot,
/// and scrubbing to the end shows the recording's final tip error. A screenshot is saved to
/// target/viewer-screenshot.png (docs/viewer.png is one).
#[test]
fn the_viewer_plays_the_recording_in_headless_chromium() {
    let (rec, _) = rollout_recording("viewer", 1);
    let page = tmp("viewer.html");
    ok(softrod().arg("view").arg(&rec).arg("--out").arg(&page).arg("--no-open").output().unwrap());
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(!html.contains("http://") && !html.contains("https://"), "the page loads nothing from the network");
    let Some(browser) = chromium() else {
        assert!(
            std::env::var("SOFTROD_REQUIRE_BROWSER").as_deref() != Ok("1"),
            "SOFTROD_REQUIRE_BROWSER=1 but no Chromium: install Debian's `chromium` package or set SOFTROD_CHROMIUM"
        );
        eprintln!("SKIPPED the headless-browser test: no Chromium (install Debian's `chromium` package, or set SOFTROD_CHROMIUM to a Chrome/Chromium binary)");
        return;
    };
    let r = Recording::read(rec.to_str().unwrap()).unwrap();
    let url = format!("file://{}#selftest", page.display());
    let profile = tmp("chromium-profile");
    let (dom, stderr) = headless(&browser, &profile, &["--virtual-time-budget=5000", "--dump-dom"], &url);
    let start = dom.find("<pre id=\"selftest\"").unwrap_or_else(|| panic!("no self-test output; chromium said: {stderr}"));
    let body = &dom[start..];
    let (a, b) = (body.find('>').unwrap() + 1, body.find("</pre>").unwrap());
    let json = body[a..b].replace("&quot;", "\"").replace("&amp;", "&");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap_or_else(|e| panic!("self-test output {json:?}: {e}"));
    assert_eq!(v["error"], "", "the page reported an error");
    assert_eq!(v["frames"], r.frames.len());
    assert_eq!(v["shown_frame"], r.frames.len() - 1);
    let pixels = 960 * 540;
    for k in ["inked_first", "inked_last"] {
        let n = v[k].as_u64().unwrap() as usize;
        assert!(n > pixels / 50 && n < pixels, "{k}: {n} of {pixels} pixels drawn");
    }
    assert!(v["inked_plot"].as_u64().unwrap() > 2000);
    // The page prints the error in mm to 4 significant digits.
    let want = r.frames.last().unwrap().tip_error.unwrap() * 1e3;
    let text = v["tip_error_text"].as_str().unwrap();
    let shown: f64 = text.trim_end_matches(" mm").parse().unwrap_or_else(|_| panic!("tip error text {text:?}"));
    assert!((shown - want).abs() <= 5e-4 * want, "the page shows {shown} mm, the recording holds {want} mm");
    assert_eq!(v["time_text"].as_str().unwrap(), format!("{:.4}", r.frames.last().unwrap().rod.time));
    // A screenshot of the scrubbed page.
    let shot = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/viewer-screenshot.png");
    let _ = std::fs::remove_file(&shot);
    let (_, stderr) = headless(&browser, &profile, &["--virtual-time-budget=5000", &format!("--screenshot={}", shot.display())], &url);
    let png = std::fs::read(&shot).unwrap_or_else(|_| panic!("no screenshot; chromium said: {stderr}"));
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert!(png.len() > 20_000, "a screenshot of {} bytes is blank", png.len());
}

#[test]
fn view_refuses_what_is_not_a_recording() {
    let e = err(softrod().args(["view", "configs/thesis.yaml", "--no-open", "--out"]).arg(tmp("bad.html")).output().unwrap());
    assert!(e.contains("not a softrod recording"), "{e}");
    let (rec, _) = rollout_recording("self", 1);
    let e = err(softrod().arg("view").arg(&rec).arg("--out").arg(&rec).arg("--no-open").output().unwrap());
    assert!(e.contains("is also the input"), "{e}");
    let e = err(softrod().args(["rollout", "--actions", "x.csv", "--out", "y.jsonl", "--record", "z.jsonl", "--record-every", "0"]).output().unwrap());
    assert!(e.contains("--record-every"), "{e}");
}

/// A recording whose text would break out of the page's script element ("</script>", "<!--<script>")
/// still plays: the page embeds it with every "<" escaped (issue: reliability round three, the viewer).
#[test]
fn hostile_text_in_a_recording_cannot_break_the_page() {
    let (rec, _) = rollout_recording("hostile", 1);
    let text = std::fs::read_to_string(&rec).unwrap();
    assert!(text.contains("\"source\":\"rollout\""), "the header's source field moved");
    let hostile = tmp("hostile.rec.jsonl");
    std::fs::write(&hostile, text.replacen("\"source\":\"rollout\"", "\"source\":\"<!--<script></script><b>\"", 1)).unwrap();
    let page = tmp("hostile.html");
    ok(softrod().arg("view").arg(&hostile).arg("--out").arg(&page).arg("--no-open").output().unwrap());
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(!html.contains("<!--<script>"));
    let Some(browser) = chromium() else {
        assert!(std::env::var("SOFTROD_REQUIRE_BROWSER").as_deref() != Ok("1"), "SOFTROD_REQUIRE_BROWSER=1 but no Chromium");
        eprintln!("SKIPPED the headless-browser part: no Chromium");
        return;
    };
    let r = Recording::read(hostile.to_str().unwrap()).unwrap();
    let url = format!("file://{}#selftest", page.display());
    let (dom, stderr) = headless(&browser, &tmp("chromium-profile-hostile"), &["--virtual-time-budget=5000", "--dump-dom"], &url);
    let start = dom.find("<pre id=\"selftest\"").unwrap_or_else(|| panic!("no self-test output; chromium said: {stderr}"));
    let body = &dom[start..];
    let (a, b) = (body.find('>').unwrap() + 1, body.find("</pre>").unwrap());
    let json = body[a..b].replace("&quot;", "\"").replace("&amp;", "&").replace("&lt;", "<").replace("&gt;", ">");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap_or_else(|e| panic!("self-test output {json:?}: {e}"));
    assert_eq!(v["error"], "", "the page reported an error");
    assert_eq!(v["frames"], r.frames.len());
}
