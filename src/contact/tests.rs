//! Contact's unit tests: the force law against hand values, action and reaction, pruning,
//! the config's checks, and the simulation's paths (run = steps, every ISA the same bits).

use super::*;
use crate::config::Config;
use crate::sim::Simulation;

fn law(k: f64, nu: f64) -> ContactLaw {
    ContactLaw::new(k, nu, 0.0, 0.0).unwrap()
}

/// The thesis rod at rest, its geometry computed.
fn rest_rod() -> Rod {
    let mut rod = Rod::straight(&Config::thesis().rod).unwrap();
    rod.compute_internal_loads();
    rod
}

fn total_rod_force(rod: &Rod) -> V3 {
    let f = &rod.external_forces;
    [f.x.iter().sum(), f.y.iter().sum(), f.z.iter().sum()]
}

fn apply_one(o: &mut Obstacle, rod: &mut Rod) {
    apply_all(std::slice::from_mut(o), rod, 0.0);
}

/// A sphere beside the straight rod, overlapping one element's capsule by delta: the spring
/// pushes it with k delta (PyElastica's 0.5 k gamma per element, applied twice), along -x on
/// the rod, and the obstacle feels the opposite.
#[test]
fn a_sphere_overlapping_one_element_pushes_with_k_times_the_overlap() {
    let mut rod = rest_rod();
    let (r, big_r, delta) = (rod.radius(15), 0.004, 1e-4);
    // Element 15's capsule runs from its centre up one element; put the sphere beside its middle.
    let c = 0.5 * (rod.position.z[15] + rod.position.z[16]) + 0.5 * rod.lengths[15];
    let mut o = Obstacle::sphere([-(r + big_r - delta), 0.0, c], big_r, law(1.0e3, 0.1)).unwrap();
    apply_one(&mut o, &mut rod);
    let rep = *o.report();
    // Elements 15 and 16 share the node at z = c's level... the sphere touches the capsules of
    // elements 15 (at its middle) and 16 (at its start, the same distance): both overlap.
    assert!(rep.elements_in_contact >= 1, "{rep:?}");
    assert!((rep.penetration - delta).abs() < 1e-12, "{rep:?}");
    let f_rod = total_rod_force(&rod);
    for i in 0..3 {
        assert!((f_rod[i] + rep.force[i]).abs() < 1e-15, "action and reaction: {f_rod:?} vs {:?}", rep.force);
    }
    // Each overlapping element contributes k gamma; gamma = delta for each here.
    let expected = 1.0e3 * delta * rep.elements_in_contact as f64;
    assert!((rep.force[0] + expected).abs() < 1e-12 * expected.max(1.0), "{rep:?}");
    assert!(f_rod[0] > 0.0 && f_rod[1].abs() < 1e-18 && f_rod[2].abs() < 1e-15);
}

/// A cylinder along y crossing the rod's axis line at x = -(r + R - delta): force k delta on
/// each overlapping element, the torque about the cylinder's centre zero (it is pushed at its
/// middle), and nothing at all once it is moved a millimetre farther.
#[test]
fn a_cylinder_across_the_rod_pushes_it_and_nothing_beyond_the_gap() {
    let mut rod = rest_rod();
    let (r, big_r, delta) = (rod.radius(10), 0.003, 2e-5);
    let z = 0.5 * (rod.position.z[10] + rod.position.z[11]) + 0.5 * rod.lengths[10];
    let start = [-(r + big_r - delta), -0.02, z];
    let mut o = Obstacle::cylinder(start, [0.0, 1.0, 0.0], 0.04, big_r, law(2.0e3, 0.0)).unwrap();
    apply_one(&mut o, &mut rod);
    let rep = *o.report();
    assert!(rep.touching());
    assert!((rep.penetration - delta).abs() < 1e-12);
    assert!((rep.force[0] + 2.0e3 * delta * rep.elements_in_contact as f64).abs() < 1e-12);
    assert!(norm(rep.torque) < 1e-15, "{rep:?}");
    let mut rod = rest_rod();
    let mut far = Obstacle::cylinder([start[0] - 1e-3, start[1], start[2]], [0.0, 1.0, 0.0], 0.04, big_r, law(2.0e3, 0.0)).unwrap();
    apply_one(&mut far, &mut rod);
    assert_eq!(*far.report(), ContactReport::default());
    assert_eq!(total_rod_force(&rod), [0.0; 3]);
}

/// A wall the rod lies in (normal +x at x = -r + delta): every element penetrates by delta,
/// the spring's total is n k delta; the dashpot opposes a velocity into the wall; the reaction
/// term cancels a load pushing the rod into the wall and ignores one pulling it away.
#[test]
fn a_wall_pushes_back_with_spring_dashpot_and_reaction() {
    let mut rod = rest_rod();
    let r = rod.radius(0);
    let delta = 1e-5;
    let wall = Obstacle::plane([-r + delta, 0.0, 0.0], [1.0, 0.0, 0.0], law(1.0e3, 0.0)).unwrap();
    let mut o = wall.clone();
    apply_one(&mut o, &mut rod);
    let n = rod.n as f64;
    assert_eq!(o.report().elements_in_contact, rod.n);
    assert!((total_rod_force(&rod)[0] - 1.0e3 * delta * n).abs() < 1e-12);
    // Dashpot: the whole rod moving into the wall at 1 mm/s.
    let mut rod = rest_rod();
    rod.velocity.fill([-1e-3, 0.0, 0.0]);
    let mut o = Obstacle::plane([-r + delta, 0.0, 0.0], [1.0, 0.0, 0.0], law(1.0e3, 0.5)).unwrap();
    apply_one(&mut o, &mut rod);
    assert!((total_rod_force(&rod)[0] - (1.0e3 * delta + 0.5 * 1e-3) * n).abs() < 1e-12);
    // Reaction: 1 mN on every node toward the wall is cancelled; away from it, left alone.
    for sign in [-1.0, 1.0] {
        let mut rod = rest_rod();
        rod.external_forces.fill([sign * 1e-3, 0.0, 0.0]);
        let before = total_rod_force(&rod)[0];
        let mut o = wall.clone();
        apply_one(&mut o, &mut rod);
        let added = total_rod_force(&rod)[0] - before;
        let spring = 1.0e3 * delta * n;
        let reaction = if sign < 0.0 { 1e-3 * (n + 1.0) } else { 0.0 };
        assert!((added - spring - reaction).abs() < 1e-12, "sign {sign}: {added} vs {}", spring + reaction);
    }
}

/// Coulomb friction: a rod sliding along a wall at 1 cm/s, pressed by the spring, feels
/// mu times the normal force against the slip (the stiction term, large, is not the minimum).
#[test]
fn friction_is_the_smaller_of_stiction_and_coulomb() {
    let mut rod = rest_rod();
    rod.velocity.fill([0.0, 1e-2, 0.0]);
    let r = rod.radius(15);
    let z = 0.5 * (rod.position.z[15] + rod.position.z[16]) + 0.5 * rod.lengths[15];
    let delta = 1e-4;
    let sphere = |cv, mu| Obstacle::sphere([-(r + 0.004 - delta), 0.0, z], 0.004, ContactLaw::new(1.0e3, 0.0, cv, mu).unwrap()).unwrap();
    let mut o = sphere(1.0e4, 0.5);
    apply_one(&mut o, &mut rod);
    let f = o.report().force;
    // On the obstacle: normal -x (k delta per element), tangential +y (the rod drags it along).
    assert!((f[1] / -f[0] - 0.5).abs() < 1e-9, "{f:?}");
    let mut rod2 = rest_rod();
    rod2.velocity.fill([0.0, 1e-2, 0.0]);
    let mut o = sphere(1e-3, 0.5);
    apply_one(&mut o, &mut rod2);
    let f = o.report().force;
    // Stiction 1e-3 N s/m x 1e-2 m/s = 1e-5 N per element (times 2) is below Coulomb's 0.05 N.
    let per = 2.0 * 1e-3 * 1e-2 * (1.0 - 1e-14 / (1e-2 + 1e-14));
    assert!((f[1] - per * o.report().elements_in_contact as f64).abs() < 1e-15, "{f:?}");
}

/// An obstacle beyond the rod's bounding box costs nothing and adds nothing.
#[test]
fn a_far_obstacle_is_pruned() {
    let mut rod = rest_rod();
    let mut os = vec![
        Obstacle::sphere([1.0, 0.0, 0.05], 0.01, law(1e3, 0.1)).unwrap(),
        Obstacle::cylinder([0.5, 0.5, 0.0], [0.0, 0.0, 1.0], 0.1, 0.01, law(1e3, 0.1)).unwrap(),
        Obstacle::plane([0.0, 0.0, -0.05], [0.0, 0.0, 1.0], law(1e3, 0.1)).unwrap(),
    ];
    apply_all(&mut os, &mut rod, 0.0);
    assert_eq!(total_rod_force(&rod), [0.0; 3]);
    assert!(os.iter().all(|o| *o.report() == ContactReport::default()));
    let b = Aabb::of_rod(&rod);
    assert!(b.above([0.0, 0.0, -0.05], [0.0, 0.0, 1.0]));
    assert!(!b.overlaps([1.0, 0.0, 0.05], [0.01; 3]));
}

/// A moving obstacle is where its velocity took it at the step's time.
#[test]
fn a_moving_obstacle_follows_its_path() {
    let mut rod = rest_rod();
    let mut o = Obstacle::sphere([0.1, 0.0, 0.05], 0.01, law(1e3, 0.1)).unwrap().with_velocity([-0.01, 0.0, 0.0]).unwrap();
    apply_all(std::slice::from_mut(&mut o), &mut rod, 2.0);
    match o.shape_now() {
        Shape::Sphere { center, .. } => assert!((center[0] - 0.08).abs() < 1e-15),
        s => panic!("{s:?}"),
    }
    o.set_motion([-0.1, 0.0, 0.0], [0.0; 3]).unwrap();
    apply_all(std::slice::from_mut(&mut o), &mut rod, 3.0);
    assert!(o.report().touching(), "driven into the rod: {:?}", o.report());
    assert!(o.set_motion([f64::NAN, 0.0, 0.0], [0.0; 3]).is_err());
}

fn with_obstacles(yaml: &str) -> Result<Config, crate::Error> {
    let mut text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/configs/thesis.yaml")).unwrap();
    text.push_str(yaml);
    Config::from_yaml(&text, "test")
}

/// The config's `obstacles:` list: the exact shape parses; each bad field is named.
#[test]
fn the_config_names_each_bad_obstacle_field() {
    let cfg = with_obstacles(
        "obstacles:\n  - {kind: cylinder, start: [0.03, -0.04, 0.05], direction: [0, 1, 0], length: 0.08, radius: 0.005, k: 1.0e3, nu: 0.1}\n  \
         - {kind: sphere, center: [0.0, 0.03, 0.09], radius: 0.008, k: 1.0e3, nu: 0.1, friction_coefficient: 0.3}\n  \
         - {kind: plane, origin: [0.02, 0, 0], normal: [-1, 0, 0], k: 1.0e3, nu: 0.1}\n",
    )
    .unwrap();
    assert_eq!(cfg.obstacles.len(), 3);
    let sim = Simulation::new(&cfg).unwrap();
    assert_eq!(sim.obstacles().len(), 3);
    // Round trip through YAML.
    assert_eq!(Config::from_yaml(&cfg.to_yaml(), "round trip").unwrap(), cfg);
    let bad = |entry: &str| match with_obstacles(&format!("obstacles:\n  - {entry}\n")) {
        Ok(c) => c.validate().map(|_| String::new()).unwrap_or_else(|e| e.to_string()),
        Err(e) => e.to_string(),
    };
    let cases = [
        ("{kind: sphere, center: [0.0, 0.03, 0.09], radius: -0.008, k: 1.0e3, nu: 0.1}", "obstacles[0].radius"),
        ("{kind: sphere, center: [0.0, 0.03, 0.09], radius: 0.008, k: 0.0, nu: 0.1}", "obstacles[0].k"),
        ("{kind: sphere, center: [0.0, 0.03, 0.09], radius: 0.008, k: 1.0e3, nu: .nan}", "obstacles[0].nu"),
        ("{kind: cylinder, start: [0.03, 0, 0], direction: [0, 0, 0], length: 0.08, radius: 0.005, k: 1.0e3, nu: 0.1}", "obstacles[0].direction"),
        ("{kind: cylinder, start: [0.03, 0, 0], direction: [0, 0, 1], length: 0, radius: 0.005, k: 1.0e3, nu: 0.1}", "obstacles[0].length"),
        ("{kind: plane, origin: [0.02, 0, 0], normal: [-1, 0, 0], k: 1.0e3, nu: 0.1, friction_coefficient: 0.2}", "friction_coefficient"),
        ("{kind: sphere, center: [0.0, 0.0, 0.05], radius: 0.008, k: 1.0e3, nu: 0.1}", "overlaps it by"),
        ("{kind: plane, origin: [0.0, 0, 0], normal: [-1, 0, 0], k: 1.0e3, nu: 0.1}", "overlaps it by"),
        ("{kind: sphere, center: [0.0, 0.03, 0.09], radius: 0.008, k: 1.0e3, nu: 0.1, friction_coefficient: -1}", "obstacles[0].friction_coefficient"),
        ("{kind: box, center: [0.0, 0.03, 0.09]}", "box"),
    ];
    for (entry, named) in cases {
        let msg = bad(entry);
        assert!(msg.contains(named), "{entry}: {msg}");
    }
}

/// The stiffness warning fires beyond the penalty spring's explicit bound and not below it.
#[test]
fn a_too_stiff_obstacle_is_warned_about() {
    let soft = with_obstacles("obstacles:\n  - {kind: plane, origin: [0.02, 0, 0], normal: [-1, 0, 0], k: 1.0e3, nu: 0.1}\n").unwrap();
    assert!(soft.stability_warning().is_none());
    let stiff = with_obstacles("obstacles:\n  - {kind: plane, origin: [0.02, 0, 0], normal: [-1, 0, 0], k: 1.0e6, nu: 0.1}\n").unwrap();
    let w = stiff.stability_warning().unwrap();
    assert!(w.contains("obstacles[0]") && w.contains("too stiff"), "{w}");
}

/// The rod pressed (F3 raised 1e-5 N a step from 0.1 N) into each of the reference runs'
/// obstacles: a cylinder across its path, a sphere under its curl (with friction), a wall.
fn pressed_scenes() -> Vec<Simulation> {
    [
        "{kind: cylinder, start: [0.06, -0.04, 0.075], direction: [0, 1, 0], length: 0.08, radius: 0.005, k: 1.0e3, nu: 0.1}",
        "{kind: sphere, center: [0.075, 0.0, 0.025], radius: 0.008, k: 1.0e3, nu: 0.1, velocity_damping_coefficient: 1, friction_coefficient: 0.4}",
        "{kind: plane, origin: [0.05, 0, 0], normal: [-1, 0, 0], k: 1.0e3, nu: 0.1}",
    ]
    .iter()
    .map(|o| {
        let mut sim = Simulation::new(&with_obstacles(&format!("obstacles:\n  - {o}\n")).unwrap()).unwrap();
        sim.actuation.set_forces(&[0.0, 0.0, 0.1, 0.0]).unwrap();
        sim.actuation.set_commands(&[0, 0, 1, 0]).unwrap();
        sim
    })
    .collect()
}

/// With obstacles, `run` equals repeated `step`s to round-off (the same bound as without), and
/// each scene does touch.
#[test]
fn run_equals_repeated_steps_with_obstacles() {
    for (i, mut a) in pressed_scenes().into_iter().enumerate() {
        let mut b = a.clone();
        let mut touched = false;
        for _ in 0..25 {
            a.run(1000).unwrap();
            for _ in 0..1000 {
                b.step().unwrap();
                touched |= b.obstacles()[0].report().touching();
            }
        }
        assert!(touched, "scene {i} touches its obstacle");
        let dev = (0..=a.rod.n).map(|j| norm(crate::vec3::sub(a.rod.position.get(j), b.rod.position.get(j)))).fold(0.0, f64::max);
        assert!(dev < 1e-9, "scene {i}: run vs steps: {dev:e} m");
    }
}

/// Every instruction set gives the same bits with obstacles (the contact code is scalar; the
/// kernels around it are tested without).
#[cfg(target_arch = "x86_64")]
#[test]
fn every_path_gives_the_same_bits_with_obstacles() {
    for mut a in pressed_scenes() {
        let mut b = a.clone();
        for _ in 0..25 {
            a.run(1000).unwrap();
            b.run_portable(1000).unwrap();
        }
        assert!(a.obstacles()[0].report().touching() || a.obstacles()[0].clearance(&a.rod) < 1e-3);
        assert_eq!(a.rod.fingerprint(), b.rod.fingerprint());
    }
}

/// The simulation counts the steps with some obstacle touched: exactly the steps whose reports
/// show a touch, whichever obstacle it was (not the most of any one obstacle).
#[test]
fn contact_steps_count_every_step_with_some_touch() {
    let cfg = with_obstacles(
        "obstacles:\n  - {kind: cylinder, start: [0.06, -0.04, 0.075], direction: [0, 1, 0], length: 0.08, radius: 0.005, k: 1.0e3, nu: 0.1}\n  \
         - {kind: plane, origin: [0.0, 0.012, 0], normal: [0, -1, 0], k: 1.0e3, nu: 0.1}\n",
    )
    .unwrap();
    let mut sim = Simulation::new(&cfg).unwrap();
    sim.actuation.set_forces(&[0.0, 0.05, 0.1, 0.0]).unwrap();
    sim.actuation.set_commands(&[0, 1, 1, 0]).unwrap();
    let (mut any, mut each) = (0u64, [0u64; 2]);
    for _ in 0..25_000 {
        sim.step().unwrap();
        let t: Vec<bool> = sim.obstacles().iter().map(|o| o.report().touching()).collect();
        any += t.iter().any(|&b| b) as u64;
        for (e, b) in each.iter_mut().zip(&t) {
            *e += *b as u64;
        }
    }
    assert!(each.iter().all(|&e| e > 0), "both obstacles touched: {each:?}");
    assert_eq!(sim.take_contact_steps(), any);
    assert_eq!(sim.take_contact_steps(), 0, "taking starts a new count");
}

/// PyElastica 0.1's kernel on the last element only (a short cylinder along y beside its
/// middle, overlapping by delta): the penalty 0.5 k delta on both of its nodes (its weights 1
/// and 1, the last element's branch never running there), and a push into the cylinder on those
/// nodes cancelled by the balancing normal force; a sphere cannot take the kernel.
#[test]
fn the_pyelastica01_kernel_adds_the_balancing_normal_force() {
    let (k, delta, push) = (1.0e3, 1e-6, 0.02);
    for with_push in [false, true] {
        let mut rod = rest_rod();
        let n = rod.n;
        let (r, big_r) = (rod.radius(n - 1), 0.005);
        let z = 0.5 * (rod.position.z[n - 1] + rod.position.z[n]);
        let x0 = r + big_r - delta;
        let normal = [0.0, 0.0, 1.0];
        let mut o = Obstacle::cylinder([x0, -0.01, z], [0.0, 1.0, 0.0], 0.02, big_r, law(k, 0.0)).unwrap().with_kernel(ContactKernel::PyElastica01 { normal }).unwrap();
        if with_push {
            rod.external_forces.x[n - 1] += push;
            rod.external_forces.x[n] += push;
        }
        let before: Vec<f64> = rod.external_forces.x.to_vec();
        apply_one(&mut o, &mut rod);
        for j in 0..=n {
            let change = rod.external_forces.x[j] - before[j];
            let want = if j >= n - 1 { -(0.5 * k * delta + if with_push { push } else { 0.0 }) } else { 0.0 };
            assert!((change - want).abs() < 1e-12, "push {with_push}, node {j}: {change} vs {want}");
        }
        assert!(rod.external_forces.z.iter().all(|f| f.abs() < 1e-12), "along the rod: nothing");
    }
    let sphere = Obstacle::sphere([0.0; 3], 0.01, law(k, 0.0)).unwrap();
    assert!(sphere.with_kernel(ContactKernel::PyElastica01 { normal: [1.0, 0.0, 0.0] }).unwrap_err().to_string().contains("obstacle.kernel"));
}
