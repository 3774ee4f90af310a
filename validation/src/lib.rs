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

/// One figure checked against its expected value.
#[derive(Clone, Debug)]
pub struct Check {
    pub name: String,
    pub measured: f64,
    pub expected: f64,
    /// Allowed |measured - expected| (absolute), or for `at_most` the upper bound itself.
    pub tolerance: f64,
    pub pass: bool,
}

impl Check {
    /// |measured - expected| <= tolerance.
    pub fn close(name: &str, measured: f64, expected: f64, tolerance: f64) -> Check {
        let pass = (measured - expected).abs() <= tolerance;
        Check { name: name.into(), measured, expected, tolerance, pass }.report()
    }

    /// measured <= bound.
    pub fn at_most(name: &str, measured: f64, bound: f64) -> Check {
        Check { name: name.into(), measured, expected: bound, tolerance: bound, pass: measured <= bound }.report()
    }

    /// A yes/no property; measured and expected are 1.0 for true.
    pub fn holds(name: &str, measured: bool, expected: bool) -> Check {
        let b = |x: bool| if x { 1.0 } else { 0.0 };
        Check { name: name.into(), measured: b(measured), expected: b(expected), tolerance: 0.0, pass: measured == expected }.report()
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

    pub fn run(&self) -> Run {
        let mut sim = Simulation::new(&self.config).expect("valid scenario config");
        sim.record(self.record_every, false);
        let mut blowup = None;
        let per_control = sim.steps_per_control;
        match &self.drive {
            Drive::ConstantForces(f) => sim.actuation.set_forces(f).unwrap(),
            Drive::TipLoad(f) => sim.tip_load = *f,
            _ => {}
        }
        for k in 0..self.steps {
            match &self.drive {
                Drive::CommandFor { u, steps } => {
                    if k == 0 {
                        sim.actuation.set_commands(u).unwrap();
                    } else if k == *steps {
                        sim.actuation.set_commands(&[]).unwrap();
                    }
                }
                Drive::Schedule(rows) => {
                    if k % per_control == 0 {
                        let row = (k / per_control) as usize;
                        sim.actuation.set_commands(rows.get(row).map(|r| r.as_slice()).unwrap_or(&[])).unwrap();
                    }
                }
                _ => {}
            }
            if let Err(b) = sim.step() {
                blowup = Some(b);
                break;
            }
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
