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
        c.args(["simulate", "--commands"]).arg(&commands).args(["--sample-every", "50", "--hold-steps", "300", "--out"]).arg(out);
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
        .args(["eval", "--checkpoint", "report/ppo_run4_thesis_seed0/policy.ckpt.gz", "--out"])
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
        .args(["eval", "--checkpoint", "report/ppo_run4_thesis_seed0/policy.ckpt.gz", "--models", "3", "--record"])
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
    // The pictures shown: the first frame whole, each later one drawn over the one before
    // (disposal Keep) where it is not transparent.
    let (w, h) = (d.width() as usize, d.height() as usize);
    let mut frames: Vec<(u16, Vec<u8>)> = Vec::new();
    let mut partial = 0;
    while let Some(f) = d.read_next_frame().unwrap() {
        let mut shown = frames.last().map_or_else(|| vec![white; w * h], |p| p.1.clone());
        assert!(frames.is_empty() || f.dispose == gif::DisposalMethod::Keep);
        partial += usize::from((f.width as usize) * (f.height as usize) < w * h);
        for y in 0..f.height as usize {
            for x in 0..f.width as usize {
                let v = f.buffer[y * f.width as usize + x];
                if Some(v) != f.transparent {
                    shown[(f.top as usize + y) * w + f.left as usize + x] = v;
                }
            }
        }
        frames.push((f.delay, shown));
    }
    assert_eq!(frames.len(), 21);
    assert!(partial > 0, "later frames hold only what changed");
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
    headless_within(browser, profile, args, url, 120)
}

/// [`headless`], killed (and the test failed) after `secs` seconds: a page that hangs fails the
/// test instead of stalling it. The output files are the profile's, so tests running at the same
/// time do not share them.
fn headless_within(browser: &Path, profile: &Path, args: &[&str], url: &str, secs: u64) -> (String, String) {
    let (out, err) = (profile.with_extension("stdout"), profile.with_extension("stderr"));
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
        if start.elapsed().as_secs() >= secs {
            let _ = child.kill();
            let _ = child.wait();
            panic!("chromium did not finish {url} in {secs} s (the page hangs?)");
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

/// The headless browser, or None (with a message) when there is none and none is required.
fn browser_or_skip(what: &str) -> Option<PathBuf> {
    let b = chromium();
    if b.is_none() {
        assert!(std::env::var("SOFTROD_REQUIRE_BROWSER").as_deref() != Ok("1"), "SOFTROD_REQUIRE_BROWSER=1 but no Chromium");
        eprintln!("SKIPPED {what}: no Chromium (install Debian's `chromium` package, or set SOFTROD_CHROMIUM)");
    }
    b
}

/// The text of the element with `id` in a DOM dump (the first element with it), unescaped.
fn element_text(dom: &str, id: &str) -> Option<String> {
    let body = &dom[dom.find(&format!(" id=\"{id}\""))?..];
    let (a, b) = (body.find('>')? + 1, body.find("</")?);
    Some(body[a..b].replace("&quot;", "\"").replace("&lt;", "<").replace("&gt;", ">").replace("&nbsp;", "\u{a0}").replace("&amp;", "&"))
}

/// What a page shows when loaded with `hash` (its self-test's report, Null when it wrote none, and
/// the text of its #error element), the browser killed after `secs` s; and the run's wall time.
fn load_page(browser: &Path, page: &Path, hash: &str, secs: u64) -> (serde_json::Value, String, f64) {
    let name = page.file_stem().unwrap().to_string_lossy().replace(|c: char| !c.is_ascii_alphanumeric(), "_");
    let profile = tmp(&format!("chromium-profile-{name}-{}", hash.replace(|c: char| !c.is_ascii_alphanumeric(), "_")));
    let url = format!("file://{}#{hash}", page.display());
    let start = std::time::Instant::now();
    let (dom, stderr) = headless_within(browser, &profile, &["--virtual-time-budget=5000", "--dump-dom"], &url, secs);
    let wall = start.elapsed().as_secs_f64();
    let error = element_text(&dom, "error").unwrap_or_else(|| panic!("no #error element in the page's DOM; chromium said: {stderr}"));
    let json = element_text(&dom, "selftest").unwrap_or_else(|| panic!("no #selftest element; chromium said: {stderr}"));
    let v = if json.is_empty() { serde_json::Value::Null } else { serde_json::from_str(&json).unwrap_or_else(|e| panic!("self-test output {json:?}: {e}")) };
    let _ = std::fs::remove_file(profile.with_extension("stdout"));
    let _ = std::fs::remove_dir_all(&profile);
    (v, error, wall)
}

/// The header of a real recording of a rod of `n` elements: `simulate --record-rod` on one row
/// (its files named after `name`: tests run at the same time).
fn simulate_header(name: &str, n: usize) -> String {
    let (commands, csv, rec) = (tmp(&format!("{name}_header_commands.csv")), tmp(&format!("{name}_header.csv")), tmp(&format!("{name}_header.rec.jsonl")));
    std::fs::write(&commands, "u1,u2,u3,u4\n1,0,0,0\n").unwrap();
    ok(softrod()
        .args(["simulate", "--commands"])
        .arg(&commands)
        .args(["--set", &format!("rod.n_elements={n}"), "--out"])
        .arg(&csv)
        .arg("--record-rod")
        .arg(&rec)
        .output()
        .unwrap());
    let text = std::fs::read_to_string(&rec).unwrap();
    let header = text.lines().next().unwrap().to_string();
    assert!(header.contains(&format!("\"n_elements\":{n},")) && header.contains("\"source\":\"simulate\""), "{header}");
    header
}

/// One frame line of a 2-element rod with 4 actuators: the nodes, straight directors, 9 mm radii.
fn frame2(step: u64, time: f64, nodes: [[f64; 3]; 3], force: f64, target: Option<[f64; 3]>) -> String {
    let id = "[1.0,0.0,0.0,0.0,1.0,0.0,0.0,0.0,1.0]";
    let tip = nodes[2];
    let (target, tip_error) = match target {
        Some(t) => (format!("{t:?}"), format!("{:?}", (tip[0] - t[0]).hypot(tip[1] - t[1]).hypot(tip[2] - t[2]))),
        None => ("null".to_string(), "null".to_string()),
    };
    format!(
        "{{\"step\":{step},\"time\":{time:?},\"positions\":{nodes:?},\"directors\":[{id},{id}],\"radii\":[0.009,0.009],\"forces\":[{force:?},0.0,0.0,0.0],\"target\":{target},\"tip_error\":{tip_error}}}"
    )
}

/// Writes `header` and `frames` as a recording at `path`; checks that the reader accepts it.
fn write_recording(path: &Path, header: &str, frames: impl Iterator<Item = String>) -> Recording {
    use std::io::Write;
    let mut w = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    writeln!(w, "{header}").unwrap();
    for f in frames {
        writeln!(w, "{f}").unwrap();
    }
    w.flush().unwrap();
    drop(w);
    Recording::read(path.to_str().unwrap()).unwrap_or_else(|e| panic!("the reader refuses the test's recording: {e}"))
}

/// Writes the viewer page of `rec`; returns its path.
fn view_page(rec: &Path) -> PathBuf {
    let page = rec.with_extension("html");
    ok(softrod().arg("view").arg(rec).arg("--out").arg(&page).arg("--no-open").output().unwrap());
    page
}

/// 200 001 frames (what `simulate --record-rod` records at most: 200 000 and the start) load,
/// draw and scrub to the end in a headless browser within 60 s, with no error on the page (the
/// plot's maximum once overflowed the call stack; the trail, the plot and the player's frame
/// search went through every frame on every redraw). Prints the page's load time and size.
#[test]
fn a_recording_of_200001_frames_plays_in_headless_chromium() {
    const FRAMES: u64 = 200_001;
    let header = simulate_header("long", 2);
    let rec = tmp("long.rec.jsonl");
    // The tip circles at 1 cm once every 3600 frames (rounded to 0.1 mm: short numbers), 500 s in all.
    let tip = |k: u64| {
        let a = (k % 3600) as f64 * std::f64::consts::PI / 1800.0;
        [(1e2 * a.cos()).round() / 1e4, (1e2 * a.sin()).round() / 1e4]
    };
    let r = write_recording(
        &rec,
        &header,
        (0..FRAMES).map(|k| {
            let [x, y] = tip(k);
            frame2(1000 * k, k as f64 / 400.0, [[0.0; 3], [x / 2.0, y / 2.0, 0.05], [x, y, 0.1]], (k % 600) as f64 / 1000.0, None)
        }),
    );
    assert_eq!(r.frames.len() as u64, FRAMES);
    let page = view_page(&rec);
    let (rec_bytes, html_bytes) = (std::fs::metadata(&rec).unwrap().len(), std::fs::metadata(&page).unwrap().len());
    assert!(html_bytes < rec_bytes + rec_bytes / 100 + 100_000, "the page is {html_bytes} bytes for a recording of {rec_bytes}");
    let Some(browser) = browser_or_skip("the headless-browser part") else { return };
    let (v, error, wall) = load_page(&browser, &page, "selftest", 60);
    eprintln!(
        "{FRAMES} frames: HTML {:.1} MB (recording {:.1} MB); page load {} ms (navigation start to the self-test's end, in the page), \
         {} ms to draw the last frame; headless run {wall:.1} s",
        html_bytes as f64 / 1e6,
        rec_bytes as f64 / 1e6,
        v["load_ms"],
        v["redraw_ms"]
    );
    assert_eq!(error, "", "the page reported an error");
    assert_eq!(v["error"], "");
    assert_eq!(v["frames"], FRAMES);
    assert_eq!(v["shown_frame"], FRAMES - 1);
    assert_eq!(v["frame_text"], format!("{FRAMES} / {FRAMES}"));
    assert_eq!(v["time_text"], "500.0000");
    assert!(v["title"].as_str().unwrap().contains("200001 frames"), "{}", v["title"]);
    let pixels = 960 * 540;
    for k in ["inked_first", "inked_last"] {
        let n = v[k].as_u64().unwrap() as usize;
        assert!(n > pixels / 50 && n < pixels, "{k}: {n} of {pixels} pixels drawn");
    }
    assert!(v["inked_plot"].as_u64().unwrap() > 2000);
    // Without a target the readout is the tip's distance from its first position, 4 digits.
    let ([x0, y0], [x1, y1]) = (tip(0), tip(FRAMES - 1));
    let want = 1e3 * (x1 - x0).hypot(y1 - y0);
    let shown: f64 = v["tip_error_text"].as_str().unwrap().trim_end_matches(" mm").parse().unwrap();
    assert!((shown - want).abs() <= 5e-4 * want, "the page shows {shown} mm, the recording {want} mm");
    let load_ms = v["load_ms"].as_f64().unwrap();
    assert!(load_ms < 30_000.0, "the page took {load_ms} ms to load and draw");
    // A redraw (the slider, each played frame) no longer goes through all the frames.
    let redraw_ms = v["redraw_ms"].as_f64().unwrap();
    assert!(redraw_ms < 1000.0, "drawing the last frame took {redraw_ms} ms");
    for p in [&rec, &page] {
        let _ = std::fs::remove_file(p);
    }
}

/// Recordings the reader accepts but that are degenerate: coordinates near 1e306 (the floor grid
/// once looped for ever; a target there threw in the canvas and left a blank page without a
/// word), the largest doubles (the scene's size overflows), every frame at the same time with no
/// motion, and a carriage return inside the lines (JSON whitespace, which the browser's HTML parser
/// made a line end). Each page finishes in the headless browser within 30 s, draws, and shows
/// every frame with no error.
#[test]
fn degenerate_recordings_draw_in_headless_chromium_without_hanging() {
    let header = simulate_header("degenerate", 2);
    let line = |z: f64| [[0.0, 0.0, 0.0], [0.0, 0.0, z / 2.0], [0.0, 0.0, z]];
    let cases: Vec<(&str, Vec<String>)> = vec![
        (
            "huge",
            (0..30u64)
                .map(|k| {
                    let (b, s) = (1e306, 1e305 * (1.0 + k as f64 / 30.0));
                    frame2(k, k as f64 / 6.0, [[b, -b, b], [b + s, -b, b + s], [b + 2.0 * s, -b, b + 3.0 * s]], 0.1, Some([1.2 * b, -b, 1.4 * b]))
                })
                .collect(),
        ),
        (
            "extreme",
            (0..30u64)
                .map(|k| {
                    let m = f64::MAX * (1.0 - k as f64 / 100.0);
                    // From -m to about m/2: the span is past the largest double; the tip error is not.
                    frame2(k, k as f64, [[-m, -m, -m], [0.0, 0.0, 0.0], [m / 2.0, m / 2.0, m / 2.0]], 0.6, Some([0.5 * f64::MAX, 0.5 * f64::MAX, 0.4 * f64::MAX]))
                })
                .collect(),
        ),
        ("still", (0..30u64).map(|_| frame2(0, 0.0, line(0.1), 0.0, None)).collect()),
        (
            "carriage_return",
            (0..30u64).map(|k| frame2(k, k as f64 / 6.0, line(0.1 + k as f64 / 1e3), 0.2, Some([0.01, 0.0, 0.1])).replacen(",\"positions\"", ",\r\"positions\"", 1) + "\r").collect(),
        ),
    ];
    let mut pages = Vec::new();
    for (name, frames) in &cases {
        let rec = tmp(&format!("degenerate_{name}.rec.jsonl"));
        let r = write_recording(&rec, &header, frames.iter().cloned());
        assert_eq!(r.frames.len(), frames.len());
        pages.push((name, frames.len(), view_page(&rec)));
    }
    let Some(browser) = browser_or_skip("the headless-browser part") else { return };
    for (name, n, page) in &pages {
        let (v, error, wall) = load_page(&browser, page, "selftest", 30);
        assert_eq!(error, "", "{name}: the page reported an error");
        assert_eq!(v["frames"], *n, "{name}: {v}");
        assert_eq!(v["frame_text"], format!("{n} / {n}"), "{name}");
        assert!(v["inked_last"].as_u64().unwrap() > 1000 && v["inked_plot"].as_u64().unwrap() > 1000, "{name}: {v}");
        eprintln!("{name}: drawn in {wall:.1} s");
    }
}

/// When the page cannot draw it says so on the page: a failure forced through the page's address
/// inside the 3-D drawing, inside the plot, and outside any guard (the page-wide handler) shows its
/// message in #error; after a drawing failure the readout and the slider still work.
#[test]
fn the_viewer_says_on_the_page_when_it_cannot_draw() {
    let header = simulate_header("fails", 2);
    let rec = tmp("fails.rec.jsonl");
    write_recording(&rec, &header, (0..10u64).map(|k| frame2(k, k as f64 / 6.0, [[0.0; 3], [0.0, 0.0, 0.05], [0.001 * k as f64, 0.0, 0.1]], 0.1, None)));
    let page = view_page(&rec);
    let Some(browser) = browser_or_skip("the headless-browser part") else { return };
    for (what, message) in [("draw", "Cannot draw the rod: "), ("plot", "Cannot draw the plot: ")] {
        let (v, error, _) = load_page(&browser, &page, &format!("selftest&fail={what}"), 30);
        assert!(error.starts_with(message) && error.contains(&format!("#fail={what}")), "{what}: the page shows {error:?}");
        assert_eq!(v["error"], error.as_str());
        assert_eq!(v["frame_text"], "10 / 10", "{what}: the readout follows the slider");
        assert_eq!(v["time_text"], "1.5000");
    }
    let (v, error, _) = load_page(&browser, &page, "selftest&fail=start", 30);
    assert!(error.starts_with("The viewer stopped: ") && error.contains("#fail=start"), "the page shows {error:?}");
    assert!(v.is_null(), "{v}");
    // Without a forced failure the same page draws and says nothing.
    let (v, error, _) = load_page(&browser, &page, "selftest", 30);
    assert_eq!((error.as_str(), &v["frame_text"]), ("", &serde_json::json!("10 / 10")));
}
