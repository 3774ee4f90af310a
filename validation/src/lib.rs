//! The model-validation suite's shared pieces: reference data, scenario runner, and a `Check`
//! that prints measured value, expected value and tolerance so every margin is visible.

use softrod::io::Trajectory;
use softrod::sim::Sample;
use softrod::{BlowUp, Config, Simulation};
use std::path::PathBuf;

/// `validation/reference/`.
pub fn reference_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("reference")
}

/// A committed reference trajectory (`data/NAME.full.csv`, PyElastica at full precision, or
/// `shared/NAME.csv`, the shared 9-digit files).
pub fn reference(path: &str) -> Trajectory {
    let p = reference_dir().join(path);
    Trajectory::read(p.to_str().unwrap()).unwrap_or_else(|e| panic!("reading reference {}: {e}", p.display()))
}

/// What a [`Check`] compares (for the report's "expected" and "tolerance" columns).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CheckKind {
    /// |measured - expected| <= tolerance.
    Close,
    /// measured <= expected (the bound; `tolerance` repeats it).
    AtMost,
    /// measured >= expected (the bound; `tolerance` is 0).
    AtLeast,
    /// A yes/no property (1 = true).
    Holds,
}

/// One figure checked against its expected value.
#[derive(Clone, Debug)]
pub struct Check {
    pub name: String,
    pub measured: f64,
    pub expected: f64,
    /// Allowed |measured - expected| (absolute), or for `at_most` the upper bound itself.
    pub tolerance: f64,
    pub pass: bool,
    pub kind: CheckKind,
}

impl Check {
    /// |measured - expected| <= tolerance.
    pub fn close(name: &str, measured: f64, expected: f64, tolerance: f64) -> Check {
        let pass = (measured - expected).abs() <= tolerance;
        Check { name: name.into(), measured, expected, tolerance, pass, kind: CheckKind::Close }.report()
    }

    /// |measured - expected| <= rel_tolerance |expected|.
    pub fn close_rel(name: &str, measured: f64, expected: f64, rel_tolerance: f64) -> Check {
        Check::close(name, measured, expected, rel_tolerance * expected.abs())
    }

    /// lo <= measured <= hi (a Close check about the middle of the range).
    pub fn within(name: &str, measured: f64, lo: f64, hi: f64) -> Check {
        let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
        let pass = measured >= lo && measured <= hi;
        Check { name: name.into(), measured, expected: mid, tolerance: half, pass, kind: CheckKind::Close }.report()
    }

    /// measured <= bound.
    pub fn at_most(name: &str, measured: f64, bound: f64) -> Check {
        Check { name: name.into(), measured, expected: bound, tolerance: bound, pass: measured <= bound, kind: CheckKind::AtMost }.report()
    }

    /// measured >= bound.
    pub fn at_least(name: &str, measured: f64, bound: f64) -> Check {
        Check { name: name.into(), measured, expected: bound, tolerance: 0.0, pass: measured >= bound, kind: CheckKind::AtLeast }.report()
    }

    /// A yes/no property; measured and expected are 1.0 for true.
    pub fn holds(name: &str, measured: bool, expected: bool) -> Check {
        let b = |x: bool| if x { 1.0 } else { 0.0 };
        Check { name: name.into(), measured: b(measured), expected: b(expected), tolerance: 0.0, pass: measured == expected, kind: CheckKind::Holds }
            .report()
    }

    fn report(self) -> Check {
        println!(
            "[{}] {}: measured {:.10e}, expected {:.10e}, tolerance {:.3e}",
            if self.pass { "pass" } else { "FAIL" },
            self.name,
            self.measured,
            self.expected,
            self.tolerance
        );
        self
    }

    /// Panics with the figure when the check failed.
    pub fn assert(self) -> Check {
        assert!(self.pass, "{}: measured {:e}, expected {:e}, tolerance {:e}", self.name, self.measured, self.expected, self.tolerance);
        self
    }

    /// The expected value as the report shows it: "x", "<= x", ">= x", "true".
    pub fn expected_text(&self) -> String {
        match self.kind {
            CheckKind::Close => format!("{:.6e}", self.expected),
            CheckKind::AtMost => format!("<= {:.3e}", self.expected),
            CheckKind::AtLeast => format!(">= {:.3e}", self.expected),
            CheckKind::Holds => (self.expected == 1.0).to_string(),
        }
    }

    /// The measured value as the report shows it.
    pub fn measured_text(&self) -> String {
        match self.kind {
            CheckKind::Holds => (self.measured == 1.0).to_string(),
            _ => format!("{:.6e}", self.measured),
        }
    }

    /// The tolerance as the report shows it ("-" where the bound is the expected column).
    pub fn tolerance_text(&self) -> String {
        match self.kind {
            CheckKind::Close => format!("± {:.3e}", self.tolerance),
            _ => "-".into(),
        }
    }
}

/// Panics if any check failed, listing every failure (all were printed when made).
pub fn assert_all(checks: &[Check]) {
    let failed: Vec<String> = checks
        .iter()
        .filter(|c| !c.pass)
        .map(|c| format!("{}: measured {:e}, expected {}, tolerance {}", c.name, c.measured, c.expected_text(), c.tolerance_text()))
        .collect();
    assert!(failed.is_empty(), "{} of {} checks failed:\n{}", failed.len(), checks.len(), failed.join("\n"));
}

/// How the actuators are driven in a reference scenario.
#[derive(Clone, Debug)]
pub enum Drive {
    /// Constant forces from step 1 (no rate limit), e.g. the 0.1 N step on F3.
    ConstantForces(Vec<f64>),
    /// Command vector `u` for the first `steps` steps, then zero.
    CommandFor { u: Vec<i8>, steps: u64 },
    /// One row of commands per control step.
    Schedule(Vec<Vec<i8>>),
    /// A constant global force on the tip node and no actuation.
    TipLoad([f64; 3]),
}

/// A run of the simulator: config, drive and length.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub config: Config,
    pub drive: Drive,
    pub steps: u64,
    pub record_every: u64,
}

/// What a run produced.
pub struct Run {
    pub sim: Simulation,
    pub samples: Vec<Sample>,
    pub blowup: Option<BlowUp>,
}

impl Scenario {
    pub fn new(config: Config, drive: Drive, steps: u64) -> Self {
        Self { config, drive, steps, record_every: 100 }
    }

    /// Runs the scenario with [`Simulation::run`] (leapfrog: one drift between kicks), the
    /// stepping the environment and training use.
    pub fn run(&self) -> Run {
        self.run_with(|sim, n| sim.run(n))
    }

    /// Runs the scenario with [`Simulation::step`] repeated: PyElastica's literal sequence of
    /// two half drifts per step.
    pub fn run_step_by_step(&self) -> Run {
        self.run_with(|sim, n| (0..n).try_for_each(|_| sim.step()))
    }

    fn run_with(&self, mut advance: impl FnMut(&mut Simulation, u64) -> Result<(), BlowUp>) -> Run {
        let mut sim = Simulation::new(&self.config).expect("valid scenario config");
        sim.record(self.record_every, false);
        let mut blowup = None;
        let per_control = sim.steps_per_control;
        match &self.drive {
            Drive::ConstantForces(f) => sim.actuation.set_forces(f).unwrap(),
            Drive::TipLoad(f) => {
                sim.add_forcing(softrod::forcing::TipForce::new(*f).expect("a finite tip load"));
            }
            _ => {}
        }
        // From one drive event (a command change) to the next; the recorder samples on the way.
        let mut k = 0;
        while k < self.steps {
            let mut next = self.steps;
            match &self.drive {
                Drive::CommandFor { u, steps } => {
                    if k == 0 {
                        sim.actuation.set_commands(u).unwrap();
                    } else if k == *steps {
                        sim.actuation.set_commands(&[]).unwrap();
                    }
                    if k < *steps {
                        next = next.min(*steps);
                    }
                }
                Drive::Schedule(rows) => {
                    let row = (k / per_control) as usize;
                    sim.actuation.set_commands(rows.get(row).map(|r| r.as_slice()).unwrap_or(&[])).unwrap();
                    next = next.min((k / per_control + 1) * per_control);
                }
                _ => {}
            }
            if let Err(b) = advance(&mut sim, next - k) {
                blowup = Some(b);
                break;
            }
            k = next;
        }
        let samples = sim.recorder.take().map(|r| r.samples).unwrap_or_default();
        Run { sim, samples, blowup }
    }
}

/// Largest |x - x_ref| over the tip positions of every reference row (matched by step).
/// Panics when a reference step was not recorded.
pub fn max_tip_deviation(reference: &Trajectory, samples: &[Sample]) -> f64 {
    let (cs, cx) = (reference.column("step").unwrap(), reference.column("x").unwrap());
    let mut worst: f64 = 0.0;
    for row in &reference.rows {
        let step = row[cs] as u64;
        let s = samples
            .binary_search_by_key(&step, |s| s.step)
            .map(|i| &samples[i])
            .unwrap_or_else(|_| panic!("step {step} not recorded"));
        for i in 0..3 {
            worst = worst.max((s.tip_position[i] - row[cx + i]).abs());
        }
    }
    worst
}

/// The thesis config with `key=value` overrides.
pub fn thesis_with(overrides: &[&str]) -> Config {
    let text = Config::thesis().to_yaml();
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Config::from_yaml_with_overrides(&text, "thesis", &o).expect("valid overrides")
}

/// Reads a command schedule committed with the reference data.
pub fn reference_commands(name: &str) -> Vec<Vec<i8>> {
    let p = reference_dir().join(name);
    softrod::io::read_commands(p.to_str().unwrap(), 4).unwrap()
}

pub mod cantilever;
pub mod contact;
pub mod dissipation;
pub mod elastica_arm;
pub mod elastica_original;
pub mod energy;
pub mod gravity;
pub mod invariance;
pub mod ppo;
pub mod states;
pub mod sweeps;
pub mod symmetry;

use softrod::report::{Figure, Series};

/// A group of checks with its findings and figures: what a test asserts and what the report
/// (`validation-report`) prints, from the same code.
#[derive(Clone, Debug)]
pub struct Section {
    /// Short id (used for figure file names).
    pub id: String,
    pub title: String,
    /// Findings, as markdown paragraphs.
    pub notes: Vec<String>,
    pub checks: Vec<Check>,
    /// (file stem, figure).
    pub figures: Vec<(String, Figure)>,
}

impl Section {
    pub fn new(id: &str, title: &str) -> Self {
        println!("== {title}");
        Self { id: id.into(), title: title.into(), notes: Vec::new(), checks: Vec::new(), figures: Vec::new() }
    }

    /// Adds a check (it was printed when made) and returns whether it passed.
    pub fn check(&mut self, c: Check) -> bool {
        let p = c.pass;
        self.checks.push(c);
        p
    }

    /// Adds a finding (also printed).
    pub fn note(&mut self, text: impl Into<String>) {
        let t = text.into();
        println!("   note: {t}");
        self.notes.push(t);
    }

    pub fn figure(&mut self, stem: &str, fig: Figure) {
        self.figures.push((format!("{}_{stem}", self.id), fig));
    }

    /// Panics if any check failed (listing all failures).
    pub fn assert(&self) {
        assert_all(&self.checks);
    }
}

/// `validation/reference/data/summary.json` (PyElastica's summary of every reference run).
pub fn summary() -> &'static serde_json::Value {
    static S: std::sync::OnceLock<serde_json::Value> = std::sync::OnceLock::new();
    S.get_or_init(|| {
        let p = reference_dir().join("data/summary.json");
        let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        serde_json::from_str(&text).expect("summary.json parses")
    })
}

/// A value of `summary.json["experiments"]` by its key path.
pub fn experiment(path: &[&str]) -> &'static serde_json::Value {
    let mut v = &summary()["experiments"];
    for k in path {
        v = v.get(*k).unwrap_or_else(|| panic!("summary.json: no experiments/{}", path.join("/")));
    }
    v
}

/// A 3-vector of `summary.json["experiments"]`.
pub fn experiment_vec3(path: &[&str]) -> [f64; 3] {
    let v = experiment(path);
    let a = v.as_array().unwrap_or_else(|| panic!("summary.json: experiments/{} is not an array", path.join("/")));
    [a[0].as_f64().unwrap(), a[1].as_f64().unwrap(), a[2].as_f64().unwrap()]
}

/// max_i |a_i - b_i|.
pub fn max_abs_diff(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max)
}

/// A tip coordinate (0, 1, 2 = x, y, z) of recorded samples against time, scaled (e.g. 1e3 for mm).
pub fn tip_series(label: &str, samples: &[Sample], axis: usize, scale: f64) -> Series {
    Series::line(label, samples.iter().map(|s| (s.time, s.tip_position[axis] * scale)).collect())
}

/// Linear interpolation of a tip coordinate of recorded samples at time t (clamped at the ends).
pub fn interp_tip(samples: &[Sample], axis: usize, t: f64) -> f64 {
    let i = samples.partition_point(|s| s.time < t);
    if i == 0 {
        return samples[0].tip_position[axis];
    }
    if i >= samples.len() {
        return samples[samples.len() - 1].tip_position[axis];
    }
    let (a, b) = (&samples[i - 1], &samples[i]);
    let w = (t - a.time) / (b.time - a.time);
    a.tip_position[axis] + w * (b.tip_position[axis] - a.tip_position[axis])
}

/// The observed order p of an error e ~ C h^p from two resolutions: log(e1/e2) / log(h1/h2).
pub fn observed_order(e1: f64, h1: f64, e2: f64, h2: f64) -> f64 {
    (e1 / e2).ln() / (h1 / h2).ln()
}

/// The reference trajectories (as `tests/suite/reference_trajectories.rs` runs them, for the report):
/// name, scenario, reference files.
pub fn reference_cases() -> Vec<(String, Scenario, Vec<&'static str>)> {
    let mut v = vec![
        (
            "single action".to_string(),
            Scenario::new(thesis_with(&[]), Drive::CommandFor { u: vec![0, 0, 1, 0], steps: 1000 }, 60060),
            vec!["data/exp4_single_action_thesis.full.csv", "shared/exp4_single_action_thesis.csv"],
        ),
        (
            "ramp n=30".to_string(),
            Scenario::new(thesis_with(&[]), Drive::CommandFor { u: vec![0, 0, 1, 0], steps: 19800 }, 60060),
            vec!["data/exp_ramp_n30_time.full.csv", "shared/exp_ramp_n30_time.csv"],
        ),
    ];
    for (n, ramp, total, file) in [(40, 26400, 80080, "data/exp_ramp_n40_time.full.csv"), (50, 33000, 100100, "data/exp_ramp_n50_time.full.csv")] {
        let mut cfg = thesis_with(&[&format!("rod.n_elements={n}")]);
        cfg.actuation.rate_per_step = 0.06 * cfg.dt();
        v.push((format!("ramp n={n}"), Scenario::new(cfg, Drive::CommandFor { u: vec![0, 0, 1, 0], steps: ramp }, total), vec![file]));
    }
    v.push((
        "0.1 N step, c = 0.1".into(),
        Scenario::new(thesis_with(&[]), Drive::ConstantForces(vec![0.0, 0.0, 0.1, 0.0]), 60000),
        vec!["data/exp3_damp_c0.1.full.csv", "shared/exp3_damp_c0.1.csv"],
    ));
    v.push((
        "0.1 N step, c = 1000".into(),
        Scenario::new(thesis_with(&["damping.constant=1000"]), Drive::ConstantForces(vec![0.0, 0.0, 0.1, 0.0]), 60000),
        vec!["data/exp3_damp_c1000.full.csv", "shared/exp3_damp_c1000.csv", "data/exp2_dt_a0.05.full.csv", "shared/exp2_dt_a0.05.csv"],
    ));
    let mut axial = Scenario::new(thesis_with(&["damping.constant=1"]), Drive::TipLoad([0.0, 0.0, 0.01145]), 240000);
    axial.record_every = 1000;
    v.push(("45 Pa axial, c = 1".into(), axial, vec!["data/exp1_axial_c1.full.csv", "shared/exp1_axial_c1.csv"]));
    v.push((
        "mixed commands".into(),
        Scenario::new(thesis_with(&[]), Drive::Schedule(reference_commands("data/mixed_commands.csv")), 60000),
        vec!["data/exp_mixed_n30.full.csv"],
    ));
    v
}

/// Every reference trajectory against its PyElastica files (1e-8 m), as a report section.
pub fn reference_section() -> Section {
    let mut s = Section::new("reference", "PyElastica 0.3.3 reference trajectories (tip every 100 steps)");
    s.note(format!("Tolerance 1e-8 m (the simulator issue's bound). This build's arithmetic: `{}`. With the feature `pyelastica-bits` the two codes do the same arithmetic, so the full-precision files agree to round-off (~1e-14 m step by step); the default build fuses multiply-adds (~1e-11 m). The shared 9-digit files agree to their print rounding (5e-11 m). Every case runs with `Simulation::run` (leapfrog: one full drift between kicks, ~1e-12 m from PyElastica's two half drifts after 60000 steps); the first and the last also with `Simulation::step`, PyElastica's literal sequence.", softrod::sim::ARITHMETIC));
    let cases = reference_cases();
    let last = cases.len() - 1;
    for (i, (name, scenario, files)) in cases.into_iter().enumerate() {
        let mut runs = vec![(name.to_string(), scenario.run())];
        if i == 0 || i == last {
            runs.push((format!("{name}, step by step"), scenario.run_step_by_step()));
        }
        for (name, run) in runs {
            s.check(Check::holds(&format!("{name}: no blow-up"), run.blowup.is_none(), true));
            for f in &files {
                let dev = max_tip_deviation(&reference(f), &run.samples);
                s.check(Check::at_most(&format!("{name} vs {f}: max tip deviation (m)"), dev, 1e-8));
            }
        }
    }
    s
}
