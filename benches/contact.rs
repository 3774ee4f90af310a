//! The cost of obstacles: 100 steps of the bent thesis rod (as `step/n30` in episode.rs) with 0,
//! 1, 4 and 16 obstacles far from it (pruned by the bounding box), and 1 obstacle in contact
//! (a wall the rod presses, a sphere it lies on). Reported per step.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use softrod::contact::{ContactLaw, Obstacle};
use softrod::{Config, Simulation};
use std::hint::black_box;

fn bent(obstacles: Vec<Obstacle>) -> Simulation {
    let mut sim = Simulation::new(&Config::thesis()).unwrap();
    for o in obstacles {
        sim.add_obstacle(o);
    }
    sim.actuation.set_forces(&[0.0, 0.0, 0.3, 0.0]).unwrap();
    sim.run(40_000).unwrap();
    sim
}

/// `count` obstacles around the rod, 5-15 cm from it: cylinders, spheres and walls in turn.
fn far(count: usize) -> Vec<Obstacle> {
    let law = ContactLaw::new(1.0e3, 0.1, 0.0, 0.0).unwrap();
    (0..count)
        .map(|i| {
            let a = i as f64 * 2.4;
            let (x, y) = (0.25 * a.cos(), 0.25 * a.sin());
            match i % 3 {
                0 => Obstacle::cylinder([x, y, 0.0], [0.0, 0.0, 1.0], 0.1, 0.005, law).unwrap(),
                1 => Obstacle::sphere([x, y, 0.05], 0.01, law).unwrap(),
                _ => Obstacle::plane([x, y, 0.0], [-x, -y, 0.0], law).unwrap(),
            }
        })
        .collect()
}

fn contact(c: &mut Criterion) {
    let mut g = c.benchmark_group("contact_step");
    g.throughput(Throughput::Elements(100));
    let law = ContactLaw::new(1.0e3, 0.1, 1.0, 0.4).unwrap();
    let cases = vec![
        ("0_obstacles", bent(vec![])),
        ("1_far", bent(far(1))),
        ("4_far", bent(far(4))),
        ("16_far", bent(far(16))),
        ("1_wall_in_contact", bent(vec![Obstacle::plane([0.05, 0.0, 0.0], [-1.0, 0.0, 0.0], law).unwrap()])),
        ("1_sphere_in_contact", bent(vec![Obstacle::sphere([0.075, 0.0, 0.025], 0.008, law).unwrap()])),
    ];
    for (name, start) in cases {
        if name.ends_with("in_contact") {
            assert!(start.obstacles()[0].report().touching(), "{name}: the bench state touches");
        }
        g.bench_function(name, |b| b.iter_batched_ref(|| start.clone(), |sim| black_box(sim.run(100).unwrap()), BatchSize::SmallInput));
    }
    g.finish();
}

criterion_group!(benches, contact);
criterion_main!(benches);
