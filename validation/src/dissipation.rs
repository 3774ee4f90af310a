//! The rod's internal viscous dissipation of PyElastica 0.1-0.2 (`nu`; `softrod::dissipation`),
//! the damping of the Elastica RL benchmark's original code, against PyElastica 0.2.4
//! (`reference/dissipation/generate.py`): the benchmark's original arm under gravity and a tip
//! load, the tip every 50 steps.

use crate::{reference_dir, Check, Section};
use softrod::dissipation::ViscousDissipation;
use softrod::forcing::{Forcing, Gravity, TipForce};
use softrod::rod::Rod;
use softrod::{Config, RodParams, Simulation};

/// A constant torque on the last element (local frame), as the reference script's `TipLoad`.
#[derive(Debug)]
struct TipTorque([f64; 3]);

impl Forcing for TipTorque {
    fn apply(&self, rod: &mut Rod, _time: f64) {
        let k = rod.n - 1;
        rod.external_torques.x[k] += self.0[0];
        rod.external_torques.y[k] += self.0[1];
        rod.external_torques.z[k] += self.0[2];
    }
}

/// The runs of the reference script: name, nu, tip force, tip torque, steps.
const RUNS: [(&str, f64, [f64; 3], [f64; 3], u64); 3] = [
    ("nu30_force", 30.0, [0.5, 0.0, 0.0], [0.0, 0.0, 0.0], 5000),
    ("nu10_force_twist", 10.0, [0.3, 0.0, 0.2], [0.02, 0.0, 0.05], 5000),
    ("nu0_force", 0.0, [0.5, 0.0, 0.0], [0.0, 0.0, 0.0], 2500),
];

/// The reference script's rod and loads; `shear_correction` None is softrod's default (27/28).
fn simulation(nu: f64, force: [f64; 3], torque: [f64; 3], shear_correction: Option<f64>) -> Simulation {
    let mut cfg = Config::thesis();
    cfg.rod = RodParams {
        n_elements: 20,
        length: 1.0,
        radius: 0.05,
        density: 1000.0,
        youngs_modulus: 1e7,
        shear_modulus: Some(1e7 / 1.5),
        shear_correction,
        start: [0.0; 3],
        direction: [0.0, 1.0, 0.0],
        normal: [0.0, 0.0, 1.0],
    };
    cfg.time.dt = Some(2e-4);
    cfg.time.dt_factor = None;
    cfg.damping.constant = 0.0;
    let mut sim = Simulation::new(&cfg).unwrap();
    sim.add_forcing(Gravity::new([0.0, 0.0, -9.81]).unwrap());
    sim.add_forcing(TipForce::new(force).unwrap());
    sim.add_forcing(TipTorque(torque));
    sim.add_forcing(ViscousDissipation::new(nu).unwrap());
    sim
}

fn reference(name: &str) -> Vec<(u64, [f64; 3])> {
    let p = reference_dir().join("dissipation/data").join(format!("{name}.csv"));
    let path = p.display().to_string();
    let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{path}: {e}"));
    let records = softrod::io::csv_records(&text, &path).unwrap();
    records[1..]
        .iter()
        .map(|(_, c)| {
            let c: Vec<f64> = c.iter().map(|v| v.parse().unwrap()).collect();
            (c[0] as u64, [c[1], c[2], c[3]])
        })
        .collect()
}

fn max_deviation(r: &[(u64, [f64; 3])], mut sim: Simulation) -> (f64, [f64; 3]) {
    let mut dev = 0.0f64;
    let mut done = 0;
    for (step, tip) in r {
        sim.run(step - done).unwrap();
        done = *step;
        let t = sim.tip();
        dev = dev.max((0..3).map(|i| (t[i] - tip[i]).abs()).fold(0.0, f64::max));
    }
    (dev, sim.tip())
}

/// PyElastica 0.2.4's shear stiffness is 0.964 G A, 0.3's 27/28 G A (`RodParams::shear_correction`);
/// that factor is all that parts the two versions' undamped runs (1.3e-6 m). With 0.964 softrod
/// is held to 0.2.4 within the suite's 1e-8 m on the undamped and the damped runs; a wrong
/// dissipation (a factor in the quadrature, the torque's length) moves the tip by millimetres
/// (nu = 30 against nu = 0 part by 0.17 m).
pub fn against_pyelastica_0_2() -> Section {
    let mut s = Section::new("dissipation_reference", "Viscous dissipation (PyElastica 0.2's nu) against PyElastica 0.2.4");
    s.note("The Elastica RL benchmark's original arm (n = 20, 1 m, r = 0.05 m, E = 1e7 Pa, G = E/1.5), clamped along +y, gravity -z and a tip load, dt = 2e-4 s; softrod's AnalyticalLinearDamper off (c = 0), ViscousDissipation as a forcing, PyElastica 0.2's shear correction 0.964.");
    const ALPHA_C_0_2: Option<f64> = Some(0.964);
    let (_, nu0, f0, t0, _) = RUNS[2];
    let (dev03, _) = max_deviation(&reference("nu0_force_pyelastica033"), simulation(nu0, f0, t0, None));
    s.check(Check::at_most("nu = 0, alpha_c 27/28: max tip deviation from PyElastica 0.3.3 (m)", dev03, 1e-8));
    let (dev02, _) = max_deviation(&reference("nu0_force"), simulation(nu0, f0, t0, ALPHA_C_0_2));
    s.check(Check::at_most("nu = 0, alpha_c 0.964: max tip deviation from PyElastica 0.2.4 (m)", dev02, 1e-8));
    let (drift, _) = max_deviation(&reference("nu0_force"), simulation(nu0, f0, t0, None));
    s.check(Check::at_least("nu = 0: alpha_c 27/28 apart from PyElastica 0.2.4 (the versions' only difference here) (m)", drift, 1e-7));
    let mut finals = Vec::new();
    for (name, nu, force, torque, steps) in &RUNS[..2] {
        let (dev, tip) = max_deviation(&reference(name), simulation(*nu, *force, *torque, ALPHA_C_0_2));
        finals.push(tip);
        s.check(Check::at_most(&format!("{name}: max tip deviation from PyElastica 0.2.4 over {steps} steps (m)"), dev, 1e-8));
        s.note(format!("{name} (nu = {nu}): max deviation {dev:.2e} m; tip at the end {tip:?} m"));
    }
    let mut undamped = simulation(0.0, RUNS[0].2, RUNS[0].3, ALPHA_C_0_2);
    undamped.run(RUNS[0].4).unwrap();
    let part = (0..3).map(|i| (finals[0][i] - undamped.tip()[i]).abs()).fold(0.0, f64::max);
    s.check(Check::at_least("nu = 30 against nu = 0 after 1 s: tip apart (m)", part, 1e-3));
    s
}
