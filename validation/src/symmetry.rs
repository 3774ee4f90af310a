//! Symmetries of the thesis actuation and conservation laws that hold to round-off or exactly:
//! mirror images, the 90-degree actuator permutation, zero loads at rest, linear momentum.

use crate::states::{free_step, general, rigid_motion, rotation, stir, thesis_rod};
use crate::{reference_commands, thesis_with, Check, Drive, Run, Scenario, Section};
use softrod::vec3::norm;

/// The reference's mixed schedule (numpy default_rng(7): all four actuators, changing every
/// control step, some forces clamped at 0), with its columns rearranged: new u_i = u_{perm[i]}.
fn permuted(perm: [usize; 4]) -> Vec<Vec<i8>> {
    reference_commands("data/mixed_commands.csv").into_iter().map(|r| perm.iter().map(|&p| r[p]).collect()).collect()
}

fn run(perm: [usize; 4]) -> Run {
    run_rows(permuted(perm))
}

fn run_rows(rows: Vec<Vec<i8>>) -> Run {
    let mut s = Scenario::new(thesis_with(&[]), Drive::Schedule(rows), 60000);
    s.record_every = 100;
    s.run()
}

/// Largest |map(a) - b| over the recorded tips and the final nodes, and whether all are equal bit for bit.
fn compare(a: &Run, b: &Run, map: impl Fn([f64; 3]) -> [f64; 3]) -> (f64, bool) {
    let mut worst: f64 = 0.0;
    let mut exact = a.samples.len() == b.samples.len();
    let mut pairs: Vec<([f64; 3], [f64; 3])> = a.samples.iter().zip(&b.samples).map(|(x, y)| (x.tip_position, y.tip_position)).collect();
    pairs.extend((0..=a.sim.rod.n).map(|j| (a.sim.rod.position.get(j), b.sim.rod.position.get(j))));
    for (p, q) in pairs {
        let m = map(p);
        for i in 0..3 {
            worst = worst.max((m[i] - q[i]).abs());
            exact &= m[i] == q[i];
        }
    }
    (worst, exact)
}

/// Mirror and rotation symmetries of the four-actuator layout, over the reference's 10 s mixed
/// schedule. The rod is isotropic in its cross-section (B1 = B2, S1 = S2, J1 = J2 as doubles)
/// and the thesis layout's directions are exact at multiples of 90 degrees, so each image is a
/// sign change or swap of the same floating-point operations, with one exception: the tip force
/// is (((F1 + F2) + F3) + F4) t, summed in PyElastica's order (needed to match it bit for bit).
/// Swapping F1 and F2 leaves that sum's bits unchanged (a + b = b + a exactly), so the y mirror
/// is exact bit for bit. Swapping F3 and F4, or permuting all four, changes the rounding of the
/// sum by up to one ulp (2e-17 N of ~0.1 N) at some steps: the x mirror and the 90-degree image
/// then hold to the accumulated effect of those roundings. Measured: 3e-15 m and 4e-15 m after
/// 10 s. Tolerance 1e-12 m: 1e-10 of the 20 mm excursion, the same round-off scale as the
/// PyElastica comparisons, and 1e9 times below a sign or axis error.
pub fn actuator_symmetries() -> Section {
    let mut s = Section::new("symmetry", "Actuator symmetries (10 s mixed four-actuator schedule)");
    let base = run([0, 1, 2, 3]);
    assert!(base.blowup.is_none());
    let moved = base.samples.iter().map(|x| x.tip_position[0].abs().max(x.tip_position[1].abs())).fold(0.0, f64::max);
    s.note(format!("largest lateral tip excursion of the base run: {:.3} mm", moved * 1e3));
    // F3 <-> F4 mirrors x; F1 <-> F2 mirrors y.
    let mx = run([0, 1, 3, 2]);
    let (d, exact) = compare(&base, &mx, |p| [-p[0], p[1], p[2]]);
    s.check(Check::at_most("swap F3/F4: |(-x, y, z) - mirrored run| (m) (rounding of F1+F2+F3+F4 only)", d, 1e-12));
    if !exact {
        s.note(format!("swap F3/F4: the x mirror differs from bit-exact by {d:.2e} m (one-ulp roundings of the summed tip force)"));
    }
    // The cause, isolated: without F4 the sum's rounding is order-independent
    // ((a + F3) + 0 = (a + 0) + F3), and the x mirror of a three-actuator schedule is exact.
    let three: Vec<Vec<i8>> = permuted([0, 1, 2, 3]).into_iter().map(|r| vec![r[0], r[1], r[2], 0]).collect();
    let three_m: Vec<Vec<i8>> = three.iter().map(|r| vec![r[0], r[1], r[3], r[2]]).collect();
    let (a3, b3) = (run_rows(three), run_rows(three_m));
    let (d, exact) = compare(&a3, &b3, |p| [-p[0], p[1], p[2]]);
    s.check(Check::at_most("F4 unused, swap F3/F4: |(-x, y, z) - mirrored run| (m)", d, 0.0));
    s.check(Check::holds("F4 unused, swap F3/F4: mirror image of x exact bit for bit", exact, true));
    let my = run([1, 0, 2, 3]);
    let (d, exact) = compare(&base, &my, |p| [p[0], -p[1], p[2]]);
    s.check(Check::at_most("swap F1/F2: |(x, -y, z) - mirrored run| (m)", d, 0.0));
    s.check(Check::holds("swap F1/F2: mirror image of y exact bit for bit", exact, true));
    // Turning every actuator by +90 degrees about the axis (F4 at 0 -> where F1 is, F1 at 90 ->
    // F3 at 180, F3 -> F2 at 270, F2 -> F4): new (F1, F2, F3, F4) = old (F4, F3, F1, F2); the
    // trajectory turns by +90 degrees about z: (x, y) -> (-y, x).
    let r90 = run([3, 2, 0, 1]);
    let (d, exact) = compare(&base, &r90, |p| [-p[1], p[0], p[2]]);
    s.check(Check::at_most("90-degree actuator permutation: |R90 x - permuted run| (m) (rounding of F1+F2+F3+F4 only)", d, 1e-12));
    if !exact {
        s.note(format!("90-degree permutation: differs from bit-exact by {d:.2e} m (one-ulp roundings of the summed tip force)"));
    }
    s
}

/// Zero internal loads at rest, for several n and for a rigidly moved rest state.
/// PyElastica's 1e-14 m length guard cancels in the strain (sigma = e Q t - e3 = Q dx / l0 - e3,
/// since e t = dx / l0), so the rest strain is zero up to the rounding of dx / l0 and of the
/// moved positions: <= 16 eps X / l0 per element (X the largest coordinate; a factor ~3 over
/// the 6 eps X / l0 of the analysis in invariance.rs). Force bound: 2 EA 16 eps X / l0 (an end
/// node carries one element's stress, an interior node a difference of two). Torque bound: the
/// couples' rounding, 2 B 32 eps / D0, plus l0 times the force bound for (Q t x n) l0.
pub fn rest_loads() -> Section {
    let mut s = Section::new("rest", "Zero internal loads at rest");
    for n in [10usize, 30, 160] {
        for moved in [false, true] {
            let rod0 = thesis_rod(n);
            let (mut rod, x) = if moved {
                let t = [0.3, -0.7, 0.5];
                (rigid_motion(&rod0, &rotation([1.0, 2.0, -0.5], 2.1), t), 0.9)
            } else {
                (rod0, 0.1)
            };
            rod.compute_internal_loads();
            let l0 = rod.rest_lengths[0];
            let ea = rod.shear_matrix.z[0];
            let f = (0..=n).map(|j| norm(rod.internal_forces.get(j))).fold(0.0, f64::max);
            let t = (0..n).map(|k| norm(rod.internal_torques.get(k))).fold(0.0, f64::max);
            let label = format!("n = {n}{}", if moved { ", rotated and translated" } else { "" });
            let f_bound = 2.0 * ea * 16.0 * f64::EPSILON * x / l0;
            let b = rod.bend_matrix.x[0];
            let t_bound = 2.0 * b * 32.0 * f64::EPSILON / rod.rest_voronoi_lengths[0] + l0 * f_bound;
            s.check(Check::at_most(&format!("{label}: max |internal force| at rest (N)"), f, f_bound));
            s.check(Check::at_most(&format!("{label}: max |internal torque| at rest (N m)"), t, t_bound));
        }
    }
    s
}

/// A free rod with no external load keeps its linear momentum: the internal forces are a
/// difference (they sum to zero up to round-off) and the kick adds dt F_j to m_j v_j.
/// Bound: the rounding of each step's update, summed over the run, eps (sum m |v| + dt sum |F|) x 4.
pub fn free_momentum() -> Section {
    let mut s = Section::new("momentum", "Free rod, no external load: linear momentum");
    let mut rod = thesis_rod(30);
    general(&mut rod, 0.05);
    stir(&mut rod, 11, 0.05, 3.0);
    let dt = 0.05 * 0.1 / 30.0;
    let p0 = rod.linear_momentum();
    let mut bound = 0.0;
    let mut worst: f64 = 0.0;
    let scale = |rod: &softrod::Rod| (0..=rod.n).map(|j| rod.mass[j] * norm(rod.velocity.get(j))).sum::<f64>();
    let mut pmax: f64 = 0.0;
    for _ in 0..6000 {
        free_step(&mut rod, dt);
        let fsum: f64 = (0..=rod.n).map(|j| norm(rod.internal_forces.get(j))).sum();
        let mv = scale(&rod);
        pmax = pmax.max(mv);
        bound += 4.0 * f64::EPSILON * (mv + dt * fsum);
        let p = rod.linear_momentum();
        worst = worst.max(norm([p[0] - p0[0], p[1] - p0[1], p[2] - p0[2]]));
    }
    s.note(format!("sum m |v| up to {pmax:.3e} kg m/s; initial momentum {:?}", p0));
    s.check(Check::at_most("1 s (6000 steps): max |P(t) - P(0)| (kg m/s), bound: accumulated rounding", worst, bound));
    s
}
