//! Contact (`obstacles:`): the thesis rod driven into a cylinder, a sphere and a wall, with and
//! without friction, and hit by a moving cylinder, against PyElastica 0.3.3's
//! `RodCylinderContact`, `RodSphereContact` and `InteractionPlane` (1e-8 m at every control
//! step, the simulator's gate).

use crate::{max_tip_deviation, reference, reference_commands, reference_dir, thesis_with, Check, Section};
use softrod::contact::Shape;
use softrod::report::Figure;
use softrod::sim::Sample;
use softrod::{Config, Simulation};

/// The reference runs: file stem and what each exercises.
pub const RUNS: [(&str, &str); 6] = [
    ("exp_contact_cylinder", "cylinder across the tip's path"),
    ("exp_contact_cylinder_friction", "the same with friction (c_v = 1 N s/m, mu = 0.4)"),
    ("exp_contact_sphere", "sphere under the curling rod"),
    ("exp_contact_sphere_friction", "the same with friction (c_v = 1 N s/m, mu = 0.4)"),
    ("exp_contact_plane", "wall at x = 5 cm"),
    ("exp_contact_moving_cylinder", "cylinder moving into the rod at 1 cm/s, with friction"),
];

fn contact_json() -> serde_json::Value {
    let p = reference_dir().join("data/contact.json");
    serde_json::from_str(&std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))).unwrap()
}

/// The config of one reference run: the thesis rod with the run's obstacle (its entry of
/// `data/contact.json` is the config's obstacle entry, JSON being YAML).
pub fn reference_config(stem: &str) -> Config {
    let spec = &contact_json()["runs"][stem]["obstacle"];
    thesis_with(&[&format!("obstacles=[{spec}]")])
}

/// One run's contact statistics, step by step.
pub struct ContactRun {
    pub sim: Simulation,
    pub samples: Vec<Sample>,
    /// Steps with an element overlapping the obstacle.
    pub steps_in_contact: u64,
    /// Largest |force on the obstacle| (N) and deepest overlap (m) over the steps.
    pub peak_force: f64,
    pub peak_penetration: f64,
    /// Steps in contact after the last step out of it, i.e. whether the run ends apart (0).
    pub contact_at_end: bool,
    /// For a sphere: the lowest height of a contact point on the rod above the centre (m).
    pub lowest_sphere_contact: f64,
}

/// Runs a reference scenario with `Simulation::run` one control step at a time (the path the
/// environment uses) and, on a copy, step by step for the contact statistics.
pub fn run(stem: &str) -> (Vec<Sample>, ContactRun) {
    let cfg = reference_config(stem);
    let rows = reference_commands(&format!("data/{stem}_commands.csv"));
    let mut sim = Simulation::new(&cfg).expect("valid reference config");
    sim.record(1000, false);
    let mut twin = sim.clone();
    twin.record(1000, false);
    for row in &rows {
        sim.control_step(row).expect("no blow-up");
    }
    let samples = sim.recorder.take().map(|r| r.samples).unwrap_or_default();
    let (mut steps_in_contact, mut peak_force, mut peak_penetration, mut lowest) = (0, 0.0f64, 0.0f64, f64::INFINITY);
    let mut touching = false;
    for row in &rows {
        twin.actuation.set_commands(row).unwrap();
        for _ in 0..twin.steps_per_control {
            twin.step().expect("no blow-up");
            let o = &twin.obstacles()[0];
            let rep = o.report();
            touching = rep.touching();
            if touching {
                steps_in_contact += 1;
                peak_force = peak_force.max(softrod::vec3::norm(rep.force));
                peak_penetration = peak_penetration.max(rep.penetration);
                if let Shape::Sphere { center, .. } = o.shape_now() {
                    for p in o.contact_points(&twin.rod) {
                        lowest = lowest.min(p.on_rod[2] - center[2]);
                    }
                }
            }
        }
    }
    let twin_samples = twin.recorder.take().map(|r| r.samples).unwrap_or_default();
    (
        samples,
        ContactRun {
            sim: twin,
            samples: twin_samples,
            steps_in_contact,
            peak_force,
            peak_penetration,
            contact_at_end: touching,
            lowest_sphere_contact: lowest,
        },
    )
}

/// softrod against PyElastica with one obstacle, every control step, 1e-8 m.
pub fn references() -> Section {
    let mut s = Section::new("contact_reference", "Contact: against PyElastica 0.3.3 (cylinder, sphere, wall; friction; a moving obstacle)");
    s.note(
        "The thesis rod, 60 control steps: the press command for the first steps, then random commands (numpy \
         default_rng(seed).integers(-1, 2, (60, 4))), then the press undone (validation/reference/generate.py, CONTACT_RUNS); \
         PyElastica's contact classes called as forcing after gravity and before the actuation, the obstacle held (or moved \
         on its path). The tip compared at every control step; run() and step() both checked.",
    );
    let mut fig = Figure::new("Tip x against time, in contact (softrod)", "t (s)", "tip x (mm)");
    for (stem, what) in RUNS {
        let (samples, st) = run(stem);
        let r = reference(&format!("data/{stem}.full.csv"));
        let dev = max_tip_deviation(&r, &samples);
        let dev_steps = max_tip_deviation(&r, &st.samples);
        s.check(Check::at_most(&format!("{stem}: max tip deviation from PyElastica, every control step, run() (m)"), dev, 1e-8));
        s.check(Check::at_most(&format!("{stem}: the same, step() (m)"), dev_steps, 1e-8));
        // The run exercises the contact: touching for at least 1 s of its 10, and apart at the end
        // except the moving cylinder, which ends pressed into the rod.
        s.check(Check::at_least(&format!("{stem}: steps in contact"), st.steps_in_contact as f64, 6000.0));
        if stem != "exp_contact_moving_cylinder" {
            s.check(Check::holds(&format!("{stem}: the rod has left the obstacle at the end"), st.contact_at_end, false));
        }
        if stem.contains("sphere") {
            // PyElastica 0.3.3 takes a sphere as the capsule from c - R e_z to c: a sphere only
            // above its centre (docs/contact.md). The run must stay there for the comparison to
            // test the sphere (softrod's is a true sphere).
            s.check(Check::at_least(&format!("{stem}: lowest contact point above the sphere's centre (m)"), st.lowest_sphere_contact, 0.0));
        }
        s.note(format!(
            "{stem} ({what}): max deviation {dev:.2e} m; in contact {:.2} s of 10; peak force on the obstacle {:.4} N; deepest overlap {:.3} mm",
            st.steps_in_contact as f64 * st.sim.dt,
            st.peak_force,
            st.peak_penetration * 1e3
        ));
        fig = fig.with(crate::tip_series(stem, &samples, 0, 1e3));
    }
    s.figure("tip_x", fig);
    s
}
