//! Contact (`obstacles:`): the thesis rod driven into a cylinder, a sphere and a wall, with and
//! without friction, and hit by a moving cylinder, against PyElastica 0.3.3's
//! `RodCylinderContact`, `RodSphereContact` and `InteractionPlane` (1e-8 m at every control
//! step, the simulator's gate).

use crate::{max_tip_deviation, observed_order, reference, reference_commands, reference_dir, thesis_with, Check, Section};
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

/// The propped cantilever under a uniform load q (Timoshenko): the prop's reaction at the tip
/// from compatibility, R = [q L^4/(8 EI) + q L^2/(2 kGA)] / [L^3/(3 EI) + L/(kGA)]
/// (-> 3 q L / 8 without shear).
pub fn propped_cantilever_reaction(beam: &crate::cantilever::Beam, q: f64) -> f64 {
    let (l, ei, kga) = (beam.l, beam.ei(), beam.kga());
    (q * l.powi(4) / (8.0 * ei) + q * l * l / (2.0 * kga)) / (l.powi(3) / (3.0 * ei) + l / kga)
}

/// The settled reaction (N, along +x) and penetration (m) of the thesis rod with n elements,
/// clamped upright, loaded by a weak gravity g across it (+x) and propped at the tip by a thin
/// cylinder (radius 1 mm, along y) touching its surface at rest, contact stiffness k.
pub fn settled_prop(n: usize, k: f64, g: f64) -> (f64, f64) {
    let (c, t) = (0.03, 6.0);
    let cfg = thesis_with(&[&format!("rod.n_elements={n}"), &format!("damping.constant={c}"), &format!("forcing.gravity=[{g:e}, 0, 0]")]);
    let mut sim = Simulation::new(&cfg).expect("valid");
    let (r, big_r) = (cfg.rod.radius, 1e-3);
    // The contact's own oscillation (the tip node's mass on the spring, ~5000 rad/s at k = 1e4)
    // is not damped by the rod's damper at c = 0.03: nu = sqrt(k m_tip), damping ratio 1/2.
    let m_tip = sim.rod.mass[n];
    let law = softrod::contact::ContactLaw::new(k, (k * m_tip).sqrt(), 0.0, 0.0).expect("valid law");
    let prop = softrod::contact::Obstacle::cylinder([r + big_r, -0.01, cfg.rod.length], [0.0, 1.0, 0.0], 0.02, big_r, law).expect("valid");
    sim.add_obstacle(prop);
    sim.run((t / cfg.dt()).round() as u64).expect("stable");
    let rep = *sim.obstacles()[0].report();
    (rep.force[0], rep.penetration)
}

/// The propped cantilever: as k grows the prop's reaction converges (first order in 1/k) and
/// the penetration falls as 1/k; the k -> infinity reaction converges to Timoshenko's value at
/// first order in 1/n.
pub fn propped_cantilever() -> Section {
    let mut s = Section::new("contact_propped_cantilever", "Contact: the propped cantilever (uniform load, prop at the tip) vs beam theory");
    let beam = crate::cantilever::Beam::thesis();
    // g = 1e-3 m/s^2 across the rod: deflection ~1e-4 L, linear (as the self-weight cantilever).
    let g = 1e-3;
    let q = beam.rho * beam.area() * g;
    let exact = propped_cantilever_reaction(&beam, q);
    s.note(format!(
        "q = rho A g = {q:.6e} N/m (g = {g:e} m/s^2 across the rod); prop: a cylinder of radius 1 mm across the tip, touching at rest, \
         nu = sqrt(k m_tip) (the settled state does not depend on it); Timoshenko reaction {exact:.6e} N ({:.5} q L; Euler-Bernoulli 3/8 = 0.375).",
        exact / (q * beam.l)
    ));
    // In k, at n = 30: the penetration R/k falls as 1/k, R(k) approaches its limit as 1/k.
    // (k = 1e4 N/m does not settle: the tip chatters on the prop at ~1e-8 m, a limit cycle of the
    // explicit penalty contact; docs/contact.md.)
    let ks = [1.0e1, 1.0e2, 1.0e3];
    let runs: Vec<(f64, f64)> = ks.iter().map(|&k| settled_prop(30, k, g)).collect();
    for (k, (f, p)) in ks.iter().zip(&runs) {
        s.note(format!("n = 30, k = {k:e} N/m: reaction {f:.9e} N, penetration {p:.4e} m"));
    }
    let pen_order = observed_order(runs[0].1, ks[1], runs[1].1, ks[0]);
    let pen_order2 = observed_order(runs[1].1, ks[2], runs[2].1, ks[1]);
    // delta = R(k)/k_eff, R(k) = R_inf / (1 + a/k) with a/k = (prop compliance 1/k) / (beam
    // compliance L^3/3EI = 1.3 m/N) = 0.077 at k = 10: order 1 to within log10(1 + a/k) < 0.05.
    s.check(Check::within("n = 30: order of the penetration in k, 1e1 -> 1e2 (delta ~ 1/k)", pen_order, 0.95, 1.05));
    s.check(Check::within("n = 30: order of the penetration in k, 1e2 -> 1e3", pen_order2, 0.95, 1.05));
    // R(k) = R_inf - R_inf a/k + O(1/k^2): successive differences shrink tenfold (order 1 in 1/k,
    // within the same second-order term).
    let d1 = (runs[1].0 - runs[0].0).abs();
    let d2 = (runs[2].0 - runs[1].0).abs();
    let k_order = (d1 / d2).log10();
    s.check(Check::within("n = 30: order of the reaction's convergence in 1/k", k_order, 0.95, 1.05));
    // In n: the k -> infinity reaction (Richardson in 1/k from k = 1e2, 1e3) against Timoshenko.
    let ns = [10usize, 20, 40, 80];
    let mut errs = Vec::new();
    for &n in &ns {
        let (f2, _) = settled_prop(n, 1.0e2, g);
        let (f3, _) = settled_prop(n, 1.0e3, g);
        let limit = f3 + (f3 - f2) / 9.0;
        let rel = (limit - exact) / exact;
        errs.push(rel.abs());
        s.note(format!("n = {n}: reaction (k -> inf) {limit:.9e} N, relative error to Timoshenko {rel:+.4e}"));
    }
    for i in 0..ns.len() - 1 {
        let p = observed_order(errs[i], 1.0 / ns[i] as f64, errs[i + 1], 1.0 / ns[i + 1] as f64);
        // First order: the clamp holds element 0 (first hinge at s = l0, as the tip-load
        // cantilever) and the prop acts through the last element's capsule with PyElastica's
        // 4/3, 2/3 node weights (about 2 l0 / 3 below the tip).
        s.check(Check::within(&format!("observed order in n, {} -> {} (first order)", ns[i], ns[i + 1]), p, 0.85, 1.15));
    }
    s.figure(
        "convergence",
        Figure::log_log("Propped cantilever: relative reaction error vs Timoshenko", "n (elements)", "|relative error|")
            .with(softrod::report::Series::line_points("softrod (k -> inf)", ns.iter().zip(&errs).map(|(&n, &e)| (n as f64, e)).collect()))
            .with(softrod::report::Series::dashed("order 1", ns.iter().map(|&n| (n as f64, errs[0] * 10.0 / n as f64)).collect())),
    );
    s
}

/// One run of a scene: the thesis rod mounted along `rot` applied to +z (normal `rot` +y), a
/// cylinder and a wall moved by `rot`, gravity 1 m/s^2 along `rot` (-z); the reference
/// cylinder run's commands. Returns the tip at every control step and the steps in contact.
fn scene_run(rot: &softrod::vec3::M3) -> (Vec<softrod::vec3::V3>, u64) {
    use softrod::vec3::matvec;
    let v = |p: [f64; 3]| {
        let q = matvec(rot, p);
        format!("[{:e}, {:e}, {:e}]", q[0], q[1], q[2])
    };
    let cfg = thesis_with(&[
        &format!("rod.direction={}", v([0.0, 0.0, 1.0])),
        &format!("rod.normal={}", v([0.0, 1.0, 0.0])),
        &format!("forcing.gravity={}", v([0.0, 0.0, -1.0])),
        &format!(
            "obstacles=[{{kind: cylinder, start: {}, direction: {}, length: 0.08, radius: 0.005, k: 1.0e3, nu: 0.1, \
             velocity_damping_coefficient: 1.0, friction_coefficient: 0.4}}, {{kind: plane, origin: {}, normal: {}, k: 1.0e3, nu: 0.1}}]",
            v([0.06, -0.04, 0.075]),
            v([0.0, 1.0, 0.0]),
            v([0.0, -0.02, 0.0]),
            v([0.0, 1.0, 0.0])
        ),
    ]);
    let rows = reference_commands("data/exp_contact_cylinder_friction_commands.csv");
    let mut sim = Simulation::new(&cfg).expect("valid scene");
    let (mut tips, mut touching) = (Vec::new(), 0);
    for row in &rows {
        sim.actuation.set_commands(row).unwrap();
        for _ in 0..sim.steps_per_control {
            sim.step().expect("no blow-up");
            touching += sim.obstacles().iter().any(|o| o.report().touching()) as u64;
        }
        tips.push(sim.tip());
    }
    (tips, touching)
}

/// Rotating the whole scene (rod, obstacles, gravity) rotates the result.
pub fn rotated_scene() -> Section {
    use softrod::vec3::{matvec, norm, sub};
    let mut s = Section::new("contact_invariance", "Contact: rotating the whole scene rotates the result");
    let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let (tips, touching) = scene_run(&identity);
    s.check(Check::at_least("steps in contact (cylinder or wall)", touching as f64, 6000.0));
    for (axis, angle) in [([1.0, 1.0, 1.0], 0.7), ([0.3, -1.0, 0.2], 2.1)] {
        let rot = crate::states::rotation(axis, angle);
        let (turned, _) = scene_run(&rot);
        let dev = tips.iter().zip(&turned).map(|(a, b)| norm(sub(matvec(&rot, *a), *b))).fold(0.0, f64::max);
        // Only round-off separates the two: the rotated inputs carry ~1e-17 m, and the reference
        // runs show round-off growing to <= 1e-9 m over 10 s of this scene's kind; 1e-8 m is the
        // simulator's gate. A frame error in the contact (a normal or velocity not rotated) is mm.
        s.check(Check::at_most(&format!("rotation {angle} rad about {axis:?}: max |R tip - tip_R| over the control steps (m)"), dev, 1e-8));
    }
    s
}

/// The thesis rod, undamped (damping 0), flung toward +x (v_j = v0 (z_j / L)^2, v0 = 5 cm/s)
/// at `obstacle` (a config entry with nu = 0), time step factor `a`.
fn flung(a: f64, obstacle: &str) -> Simulation {
    let cfg = thesis_with(&["damping.constant=0", &format!("time.dt_factor={a}"), &format!("obstacles=[{obstacle}]")]);
    let mut sim = Simulation::new(&cfg).expect("valid");
    let l = cfg.rod.length;
    for j in 1..=sim.rod.n {
        let z = sim.rod.position.z[j];
        sim.rod.velocity.x[j] = 0.05 * (z / l) * (z / l);
    }
    sim
}

/// Energy bookkeeping of a bounce over `t` seconds.
pub struct Bounce {
    /// E(0) (J): rod energy plus the penalty potential sum k gamma^2 / 2.
    pub e0: f64,
    /// max |E(t) - E(0)| (J).
    pub change: f64,
    /// max |E(t) - E(0) - W_nc(t)| (J), W_nc the work of the force's non-gradient part (capsules).
    pub residual: f64,
    /// Steps in contact.
    pub touching: u64,
}

/// The power of the non-gradient part of PyElastica's capsule force, at the current state. The
/// force on element k's nodes is -w (k gamma / 2) n (w = 1, 1; 2/3, 4/3 on the first element;
/// 4/3, 2/3 on the last), while the gradient of k gamma^2 / 2, with gamma = r_k + R - |d| and
/// the closest rod point p = c_k + t l_k t_k = (1/2 - t) x_k + (1/2 + t) x_(k+1), is
/// -k gamma [(1/2 - t) n + (r_k / 2 l_k) t_k] on node k and -k gamma [(1/2 + t) n - (r_k / 2 l_k) t_k]
/// on node k+1 (r_k = sqrt(V / pi l_k) shrinks as the element stretches: dr/dl = -r / 2l). Returns the power of
/// the difference on the node velocities, and the penalty potential.
fn capsule_nc_power(sim: &Simulation) -> (f64, f64) {
    use softrod::vec3::{dot, sub};
    let rod = &sim.rod;
    let o = &sim.obstacles()[0];
    let k_c = o.law().k;
    let (mut power, mut potential) = (0.0, 0.0);
    for p in o.contact_points(rod) {
        let k = p.element;
        let gamma = -p.gap;
        let c = [0.5 * (rod.position.x[k + 1] + rod.position.x[k]), 0.5 * (rod.position.y[k + 1] + rod.position.y[k]), 0.5 * (rod.position.z[k + 1] + rod.position.z[k])];
        let tk = rod.tangents.get(k);
        let l = rod.lengths[k];
        let t = dot(sub(p.on_rod, c), tk) / l;
        let d = sub(p.on_obstacle, p.on_rod);
        let dn = softrod::vec3::norm(d);
        let nrm = [d[0] / dn, d[1] / dn, d[2] / dn];
        let (w0, w1) = if k == 0 { (2.0 / 3.0, 4.0 / 3.0) } else if k == rod.n - 1 { (4.0 / 3.0, 2.0 / 3.0) } else { (1.0, 1.0) };
        let rr = rod.radius(k) / (2.0 * l);
        let (v0, v1) = (rod.velocity.get(k), rod.velocity.get(k + 1));
        for i in 0..3 {
            // applied - gradient, on each node.
            let f0 = -k_c * gamma * (0.5 * w0 * nrm[i] - ((0.5 - t) * nrm[i] + rr * tk[i]));
            let f1 = -k_c * gamma * (0.5 * w1 * nrm[i] - ((0.5 + t) * nrm[i] - rr * tk[i]));
            power += f0 * v0[i] + f1 * v1[i];
        }
        potential += 0.5 * k_c * gamma * gamma;
    }
    (power, potential)
}

/// Runs a bounce on a capsule obstacle (sphere or cylinder) with the energy bookkeeping.
pub fn capsule_bounce(a: f64, obstacle: &str, t: f64) -> Bounce {
    let mut sim = flung(a, obstacle);
    // The state's energies need its strains: computed by `energies()`, which also sets the
    // lengths and tangents the contact points use.
    let state = |sim: &mut Simulation| {
        let e = sim.rod.energies().total();
        let (p, u) = capsule_nc_power(sim);
        (e + u, p)
    };
    let (e0, mut p_prev) = state(&mut sim);
    let (mut work, mut change, mut residual, mut touching) = (0.0, 0.0f64, 0.0f64, 0);
    for _ in 0..(t / sim.dt).round() as u64 {
        sim.step().expect("stable");
        touching += sim.obstacles()[0].report().touching() as u64;
        let (e, p) = state(&mut sim);
        work += 0.5 * sim.dt * (p_prev + p);
        p_prev = p;
        change = change.max((e - e0).abs());
        residual = residual.max((e - e0 - work).abs());
    }
    Bounce { e0, change, residual, touching }
}

/// Energy with an elastic obstacle (nu = 0, no damper).
pub fn bounce_energy_section() -> Section {
    let mut s = Section::new("contact_energy", "Contact: energy of an undamped rod bouncing on an elastic obstacle");
    s.note(
        "Finding. PyElastica's capsule contact force is not the gradient of a penalty potential: it puts k gamma / 2 on both \
         nodes of the element (2/3, 4/3 at the ends) wherever along the element the closest point lies, and leaves out the \
         radius' shrinking with stretch. So the energy is not conserved (16 % of the bounce's energy here, the same at every dt): \
         the work W_nc of that non-gradient part explains all but 1.7 % of the change; the rest (0.27 % of E(0), also the same at \
         every dt) is a model term not yet identified. The wall's model adds a reaction term (the cancelled normal load), which \
         does work too: its energy grows 2.2-fold in the same bounce.",
    );
    let sphere = "{kind: sphere, center: [0.0145, 0, 0.07], radius: 0.005, k: 1.0e3, nu: 0}";
    let mut res = Vec::new();
    for a in [0.05, 0.025, 0.0125] {
        let b = capsule_bounce(a, sphere, 1.0);
        s.note(format!(
            "sphere, dt factor {a}: E(0) = {:.6e} J, max |E - E(0)| = {:.4e} J ({:.3} relative), max |E - E(0) - W_nc| = {:.4e} J ({:.3e} relative), {} steps in contact",
            b.e0, b.change, b.change / b.e0, b.residual, b.residual / b.e0, b.touching
        ));
        s.check(Check::at_least(&format!("sphere, dt factor {a}: steps in contact"), b.touching as f64, 100.0));
        res.push((a, b));
    }
    // The change is the model's, not the integrator's: the same at every dt (position Verlet's
    // O(dt^2) part would fall 16-fold from the first to the last; 2 % allows a tenth of that).
    let (first, last) = (&res[0].1, &res[2].1);
    s.check(Check::close_rel("energy change at dt factor 0.0125 vs 0.05 (same: the model's)", last.change, first.change, 0.02));
    // The non-gradient work accounts for the change: the residual is a small part of it.
    for (a, b) in &res {
        s.check(Check::at_most(&format!("dt factor {a}: residual / change after the non-gradient work"), b.residual / b.change, 0.05));
    }
    s
}

/// The tip of the thesis rod (undamped, nu = 0) flung toward +x at speed `v0` (v_j = v0 (z_j/L)^2)
/// at a small sphere (radius `r_s`) in its path at height `z_s`, 0.5 mm clear of its surface at
/// rest; after `t` seconds, returns whether the rod passed it (its node nearest the sphere's
/// height beyond the sphere's centre in x) and the deepest overlap seen (m). None: it blew up.
pub fn fling_at_sphere(v0: f64, r_s: f64, z_s: f64, k: f64, t: f64) -> Option<(bool, f64)> {
    let (mut sim, xs, j) = flung_at_sphere(v0, r_s, z_s, k);
    let mut deepest = 0.0f64;
    for _ in 0..(t / sim.dt).round() as u64 {
        sim.step().ok()?;
        deepest = deepest.max(sim.obstacles_mut()[0].take_stats().peak_penetration);
    }
    Some((sim.rod.position.x[j] > xs, deepest))
}

/// The flung rod of [`fling_at_sphere`] before its first step, the sphere's centre x and the
/// node nearest its height.
fn flung_at_sphere(v0: f64, r_s: f64, z_s: f64, k: f64) -> (Simulation, f64, usize) {
    let xs = softrod::Config::thesis().rod.radius + r_s + 0.5e-3;
    let entry = format!("{{kind: sphere, center: [{xs}, 0, {z_s}], radius: {r_s}, k: {k}, nu: 0}}");
    let cfg = thesis_with(&["damping.constant=0", &format!("obstacles=[{entry}]")]);
    let mut sim = Simulation::new(&cfg).expect("valid");
    let l = cfg.rod.length;
    for j in 1..=sim.rod.n {
        let z = sim.rod.position.z[j];
        sim.rod.velocity.x[j] = v0 * (z / l) * (z / l);
    }
    let j = (0..=sim.rod.n).min_by(|&a, &b| (sim.rod.position.z[a] - z_s).abs().total_cmp(&(sim.rod.position.z[b] - z_s).abs())).unwrap();
    (sim, xs, j)
}

/// Tunnelling: a penalty contact holds only while it can stop what comes at it. The force
/// k gamma grows until the rod's axis reaches the obstacle's (gamma = r + R); past it the normal
/// flips and pushes the rod through. So a rod passes when it brings more kinetic energy than the
/// barrier, at least k (r + R)^2 / 2 (one element fully in): with less kinetic energy in the
/// whole rod it cannot, whatever the time step. For the flung profile v_j = v0 (z_j / L)^2 that is
/// v0 < v_safe, where the rod's kinetic energy equals the barrier (computed from the discrete
/// state: about M v0^2 / 10).
/// Time-step tunnelling (a step jumping over the obstacle, v dt > 2 (r + R)) needs far faster
/// rods (v > 2 (r + R) / dt).
pub fn tunnelling() -> Section {
    let mut s = Section::new("contact_tunnelling", "Contact: a fast rod against a thin obstacle (tunnelling)");
    let cfg = softrod::Config::thesis();
    let (k, r_s, z_s, t) = (1.0e3, 1.0e-3, 0.09, 0.1);
    let big_r = cfg.rod.radius + r_s;
    let (mut sim, _, _) = flung_at_sphere(1.0, r_s, z_s, k);
    let mass = sim.rod.total_mass();
    // The kinetic energy is quadratic in v0: E(v0) = E(1) v0^2.
    let e1 = sim.rod.energies().translational;
    let v_safe = (0.5 * k * big_r * big_r / e1).sqrt();
    let v_step = 2.0 * big_r / sim.dt;
    s.note(format!(
        "thesis rod (M = {:.4} kg, r = {} m) flung at a sphere of radius {r_s} m at height {z_s} m, k = {k} N/m, nu = 0, no damper, {t} s: \
         v_safe = {v_safe:.3} m/s at the tip (the whole rod's kinetic energy {e1:.4e} v0^2 J equal to the barrier k (r + R)^2 / 2); its \
         translational energy alone counted, the rotational is zero at the start; a time step jumps the obstacle only beyond 2 (r + R) / dt = {v_step:.0} m/s. \
         The actuated tip moves at most a few cm/s, so the thesis task is two orders of magnitude from tunnelling.",
        mass, cfg.rod.radius
    ));
    for f in [0.25, 0.5] {
        match fling_at_sphere(f * v_safe, r_s, z_s, k, t) {
            Some((passed, deep)) => {
                s.note(format!("v0 = {f} v_safe: passed {passed}, deepest overlap {:.3e} m ({:.2} of r + R)", deep, deep / big_r));
                s.check(Check::at_most(&format!("v0 = {f} v_safe: passed (1) or held (0)"), f64::from(u8::from(passed)), 0.0));
                s.check(Check::at_most(&format!("v0 = {f} v_safe: deepest overlap / (r + R)"), deep / big_r, 1.0));
            }
            None => {
                s.check(Check::at_most(&format!("v0 = {f} v_safe: blew up (1)"), 1.0, 0.0));
            }
        }
    }
    // What the code does above the bound: the smallest factor (of a doubling ladder) at which
    // the rod passes; it must pass somewhere on the ladder (a penalty contact is passable).
    let mut first_pass = None;
    for f in [1.0, 2.0, 4.0, 8.0, 16.0] {
        match fling_at_sphere(f * v_safe, r_s, z_s, k, t) {
            Some((passed, deep)) => {
                s.note(format!("v0 = {f} v_safe: passed {passed}, deepest overlap {:.3e} m ({:.2} of r + R)", deep, deep / big_r));
                if passed {
                    first_pass = Some(f);
                    break;
                }
            }
            None => s.note(format!("v0 = {f} v_safe: blew up (reported, not a NaN)")),
        }
    }
    s.check(Check::at_most("smallest passing speed / v_safe on the ladder 1, 2, 4, 8, 16 (100: none)", first_pass.unwrap_or(100.0), 16.0));
    // The barrier bound: not at v_safe (the first rung), so the first pass is at 2 or above.
    s.check(Check::at_least("smallest passing speed / v_safe (the barrier bound: none at 1)", first_pass.unwrap_or(100.0), 2.0));
    s
}
