//! A load defined outside the crate, through the one forcing interface: a uniform body force on
//! every node (the shape of a distributed wind or a magnetic body force), in under 50 lines.

use softrod::forcing::{Footprint, Forcing, TipForce};
use softrod::rod::Rod;
use softrod::{Config, Simulation};

/// f_j += q l_j on node j, with l_j the node's share of the rod length (half an element at the ends).
#[derive(Debug)]
struct UniformLineLoad {
    q: [f64; 3], // N/m, global
}

impl Forcing for UniformLineLoad {
    fn apply(&self, rod: &mut Rod, _time: f64) {
        let n = rod.n;
        for j in 0..=n {
            let share = 0.5 * (if j > 0 { rod.rest_lengths[j - 1] } else { 0.0 } + if j < n { rod.rest_lengths[j] } else { 0.0 });
            rod.external_forces.x[j] += self.q[0] * share;
            rod.external_forces.y[j] += self.q[1] * share;
            rod.external_forces.z[j] += self.q[2] * share;
        }
    }
    // footprint: the default, Footprint::Anywhere.
}

/// `run` and `step` repeated agree to round-off with the load on (the bound of the crate's
/// run-vs-step test, 1e-9 m, while a load left un-zeroed for one step inside `run` would add
/// ~q L dt^2 / m per step and pile up to ~1e-5 m here); and the load bends the rod the right way.
#[test]
fn a_per_node_force_acts_the_same_in_run_and_in_step() {
    let mut a = Simulation::new(&Config::thesis()).unwrap();
    a.add_forcing(UniformLineLoad { q: [2e-3, 0.0, 0.0] });
    assert_eq!(a.forcing()[0].footprint(), Footprint::Anywhere);
    let mut b = a.clone();
    for _ in 0..5 {
        a.run(1000).unwrap();
        for _ in 0..1000 {
            b.step().unwrap();
        }
    }
    let d = (0..3).map(|k| (a.tip()[k] - b.tip()[k]).abs()).fold(0.0, f64::max);
    assert!(d < 1e-9, "run vs step: {d:e} m");
    // Static line-load deflection q L^4 / 8 EI = 9.7e-5 m; a step load overshoots it by up to 2x.
    assert!(a.tip()[0] > 0.0 && a.tip()[0] < 2.0 * 9.7e-5, "the +x load bends the rod toward +x: {:?}", a.tip());
    assert!(a.rod.external_forces.x.iter().all(|f| *f == 0.0), "every load is zeroed after the run");
}

/// The same total force spread along the rod bends it less than at the tip, and the two loads
/// superpose. Linear Timoshenko cantilever: bending q L^4 / 8 EI against F L^3 / 3 EI with
/// F = q L, shear q L^2 / 2 kGA against F L / kGA: a ratio of 0.377 for the thesis rod. The
/// tolerance, 5 %, is the discrete rod's first-order clamp error 3 / (2n) at n = 30 (its tip-load
/// deflection is the continuum's times 1 - 3/(2n) + 1/(2n^2), validation/src/cantilever.rs);
/// superposition holds to the nonlinearity (F L^2 / EI)^2 ~ 1e-7, checked at 1e-5. Loads of
/// 1e-5 N and c = 0.03 for 6 s, as the validation suite's static cantilever (settled to 3e-8).
#[test]
fn a_line_load_bends_less_than_the_same_force_at_the_tip_and_loads_superpose() {
    let (q, l) = (1e-4, 0.1);
    let mut cfg = Config::thesis();
    cfg.damping.constant = 0.03;
    let settle = |line: f64, tip: f64| {
        let mut s = Simulation::new(&cfg).unwrap();
        s.add_forcing(UniformLineLoad { q: [line, 0.0, 0.0] });
        s.add_forcing(TipForce::new([tip, 0.0, 0.0]).unwrap());
        s.run(36_000).unwrap();
        s.tip()[0]
    };
    let (line, tip, both) = (settle(q, 0.0), settle(0.0, q * l), settle(q, q * l));
    let p = &cfg.rod;
    let (area, inertia) = (std::f64::consts::PI * p.radius.powi(2), std::f64::consts::PI * p.radius.powi(4) / 4.0);
    let ei = p.youngs_modulus * inertia;
    let kga = softrod::rod::construction::SHEAR_CORRECTION * p.youngs_modulus / 3.0 * area;
    let expected = (q * l.powi(4) / (8.0 * ei) + q * l * l / (2.0 * kga)) / (q * l * l.powi(3) / (3.0 * ei) + q * l * l / kga);
    let ratio = line / tip;
    assert!((ratio / expected - 1.0).abs() < 0.05, "line / tip deflection = {ratio}, linear theory {expected}");
    assert!((both / (line + tip) - 1.0).abs() < 1e-5, "superposition: {both} against {}", line + tip);
}
