//! Analytical cantilever checks: the static tip deflection under a small transverse tip load
//! (Timoshenko) and the first bending frequency (Euler-Bernoulli and Timoshenko).

use crate::{observed_order, thesis_with, Check, Section};
use softrod::report::{Figure, Series};
use softrod::forcing::TipForce;
use softrod::Simulation;
use std::f64::consts::PI;

/// The thesis rod's section and material (E, G = E/3, r0, rho, L, shear coefficient 27/28).
#[derive(Clone, Copy, Debug)]
pub struct Beam {
    pub e: f64,
    pub g: f64,
    pub r: f64,
    pub rho: f64,
    pub l: f64,
    pub shear_coefficient: f64,
}

impl Beam {
    pub fn thesis() -> Self {
        Self { e: 50000.0, g: 50000.0 / 3.0, r: 0.009, rho: 1040.5979, l: 0.1, shear_coefficient: 27.0 / 28.0 }
    }
    pub fn area(&self) -> f64 {
        PI * self.r * self.r
    }
    /// I = A^2 / (4 pi) = pi r^4 / 4.
    pub fn second_moment(&self) -> f64 {
        self.area() * self.area() / (4.0 * PI)
    }
    pub fn ei(&self) -> f64 {
        self.e * self.second_moment()
    }
    pub fn kga(&self) -> f64 {
        self.shear_coefficient * self.g * self.area()
    }

    /// Timoshenko tip deflection of a cantilever under a transverse tip load F:
    /// F L^3 / (3 E I) + F L / (k G A).
    pub fn timoshenko_deflection(&self, f: f64) -> f64 {
        f * self.l.powi(3) / (3.0 * self.ei()) + f * self.l / self.kga()
    }

    /// The same for the discrete rod with n elements, derived from its static equations (small
    /// load). The shear force F is the same in every element, so each element shears by
    /// F / (k G A): the shear part is exact. The couple at the Voronoi point between elements
    /// j and j+1 (s = (j+1) l0) is exactly F (L - s) (torque balance of the elements, from the
    /// free end), so element i is turned by sum_{j<i} l0 F (L - (j+1) l0) / EI, and the
    /// element-by-element sum of l0 times these angles is F l0^3 n (n-1) (2n-1) / (6 EI):
    /// the continuum F L^3 / (3 EI) times (1 - 3/(2n) + 1/(2n^2)). The clamp holds all of
    /// element 0 (its directors), so the first hinge sits at s = l0: first-order convergence.
    pub fn discrete_deflection(&self, f: f64, n: usize) -> f64 {
        let nf = n as f64;
        let l0 = self.l / nf;
        f * l0.powi(3) * nf * (nf - 1.0) * (2.0 * nf - 1.0) / (6.0 * self.ei()) + f * self.l / self.kga()
    }

    /// Euler-Bernoulli first cantilever frequency (Hz): (1.8751^2 / (2 pi)) sqrt(EI / (rho A L^4)).
    pub fn euler_bernoulli_f1(&self) -> f64 {
        1.875_104_068_711_961f64.powi(2) / (2.0 * PI) * (self.ei() / (self.rho * self.area() * self.l.powi(4))).sqrt()
    }

    /// Timoshenko first cantilever frequency (Hz): shear (k G A) and rotary inertia (rho I), by
    /// shooting. The linear equations at frequency omega,
    ///   k G A (w'' - psi') + rho A omega^2 w = 0,   E I psi'' + k G A (w' - psi) + rho I omega^2 psi = 0,
    /// with w = psi = 0 at the clamp and E I psi' = k G A (w' - psi) = 0 at the free end, are
    /// integrated (RK4, 4000 steps) from the clamp for the two free initial slopes; the frequency
    /// makes the 2x2 free-end determinant vanish (bisection). This is the linearised Cosserat rod
    /// with PyElastica's shear coefficient 27/28 and rotary inertia J = rho l0 I.
    pub fn timoshenko_f1(&self) -> f64 {
        let (ra, ri, kga, ei) = (self.rho * self.area(), self.rho * self.second_moment(), self.kga(), self.ei());
        let det = |f: f64| {
            let w2 = (2.0 * PI * f).powi(2);
            let rhs = |y: [f64; 4]| [y[1], y[3] - ra * w2 * y[0] / kga, y[3], -(kga * (y[1] - y[2]) + ri * w2 * y[2]) / ei];
            let n = 4000;
            let h = self.l / n as f64;
            let mut ends = [[0.0; 4]; 2];
            for (c, y0) in [[0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]].into_iter().enumerate() {
                let mut y = y0;
                let add = |y: [f64; 4], k: [f64; 4], s: f64| [y[0] + s * k[0], y[1] + s * k[1], y[2] + s * k[2], y[3] + s * k[3]];
                for _ in 0..n {
                    let k1 = rhs(y);
                    let k2 = rhs(add(y, k1, h / 2.0));
                    let k3 = rhs(add(y, k2, h / 2.0));
                    let k4 = rhs(add(y, k3, h));
                    for i in 0..4 {
                        y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                    }
                }
                ends[c] = y;
            }
            let (a, b) = (ends[0], ends[1]);
            a[3] * (b[1] - b[2]) - b[3] * (a[1] - a[2])
        };
        // The first root lies below the Euler-Bernoulli frequency (shear and rotary inertia only
        // soften): bracket it in (0.5 f_EB, f_EB].
        let feb = self.euler_bernoulli_f1();
        let (mut lo, mut hi) = (0.5 * feb, feb * 1.0000001);
        let dlo = det(lo);
        assert!(dlo * det(hi) < 0.0, "Timoshenko root not bracketed");
        for _ in 0..60 {
            let m = 0.5 * (lo + hi);
            if det(m) * dlo > 0.0 {
                lo = m;
            } else {
                hi = m;
            }
        }
        0.5 * (lo + hi)
    }
}

/// The settled tip deflection of the clamped rod with n elements under a transverse tip load f
/// (global +x), damping c, after t seconds.
pub fn settled_deflection(n: usize, f: f64, c: f64, t: f64) -> f64 {
    settled_tip_x(n, c, t, &[], [f, 0.0, 0.0])
}

/// The tip's x after t seconds of the clamped thesis rod with n elements, damping c, the extra
/// config `overrides` (e.g. gravity) and the constant tip load `tip_load`.
pub fn settled_tip_x(n: usize, c: f64, t: f64, overrides: &[&str], tip_load: [f64; 3]) -> f64 {
    let mut all = vec![format!("rod.n_elements={n}"), format!("damping.constant={c}")];
    all.extend(overrides.iter().map(|o| o.to_string()));
    let cfg = thesis_with(&all.iter().map(String::as_str).collect::<Vec<_>>());
    let mut sim = Simulation::new(&cfg).expect("valid");
    sim.add_forcing(TipForce::new(tip_load).expect("finite"));
    sim.run((t / cfg.dt()).round() as u64).expect("stable");
    sim.tip()[0]
}

/// Static cantilever vs Timoshenko for n = 10 .. 160.
pub fn static_cantilever() -> Section {
    let mut s = Section::new("cantilever", "Static cantilever: small transverse tip load vs Timoshenko");
    let beam = Beam::thesis();
    // F = 1e-5 N: tip deflection 1.3e-5 m = 1.3e-4 L. The geometric nonlinearity of the
    // cantilever is of relative size (F L^2 / EI)^2 = 1.5e-7, far below the discretisation
    // error at n = 160 (9e-3) and the tolerance of the closed-form check below.
    let f = 1e-5;
    // c = 0.03 damps the bending mode near critically (the rotational damper acts at 4 c / r0^2
    // = 1481 1/s on director rates); 6 s settles every n to < 3e-8 relative (measured:
    // the change over the last 1000 steps is < 1e-9 relative).
    let (c, t) = (0.03, 6.0);
    let exact = beam.timoshenko_deflection(f);
    s.note(format!(
        "F = {f:e} N; Timoshenko deflection {exact:.6e} m (bending {:.6e} m + shear {:.6e} m); E I = {:.6e} N m^2, k G A = {:.6e} N.",
        f * beam.l.powi(3) / (3.0 * beam.ei()),
        f * beam.l / beam.kga(),
        beam.ei(),
        beam.kga()
    ));
    let ns = [10usize, 20, 40, 80, 160];
    let mut errs = Vec::new();
    for &n in &ns {
        let x = settled_deflection(n, f, c, t);
        let rel = (x - exact) / exact;
        errs.push(rel.abs());
        // The discrete rod's own closed-form deflection (see Beam::discrete_deflection): matched
        // to 1e-6 relative, 30 times the settling residual and 7 times the nonlinearity.
        let disc = beam.discrete_deflection(f, n);
        s.check(Check::close_rel(&format!("n = {n}: tip deflection vs the discrete closed form F l0^3 n(n-1)(2n-1)/(6EI) + FL/(kGA) (m)"), x, disc, 1e-6));
        s.note(format!("n = {n}: deflection {x:.9e} m, relative error to Timoshenko {rel:+.4e}"));
    }
    let mut orders = Vec::new();
    for i in 0..ns.len() - 1 {
        let p = observed_order(errs[i], 1.0 / ns[i] as f64, errs[i + 1], 1.0 / ns[i + 1] as f64);
        orders.push(p);
        // First order (the clamp): the closed form gives the relative bending error
        // 3/(2n) - 1/(2n^2), whose observed order between n and 2n is log2((12n - 4)/(6n - 1))
        // = 0.975 at n = 10 and -> 1. Asserted: 1 +- 0.05.
        s.check(Check::within(&format!("observed order n = {} -> {}", ns[i], ns[i + 1]), p, 0.95, 1.05));
    }
    s.check(Check::at_most("n = 160: relative error to Timoshenko", errs[4], 0.01));
    s.note(format!("observed orders: {}", orders.iter().map(|p| format!("{p:.4}")).collect::<Vec<_>>().join(", ")));
    let ref_line: Vec<(f64, f64)> = ns.iter().map(|&n| (n as f64, errs[0] * 10.0 / n as f64)).collect();
    s.figure(
        "convergence",
        Figure::log_log("Static cantilever: relative tip-deflection error vs Timoshenko", "n (elements)", "|relative error|")
            .with(Series::line_points("softrod", ns.iter().zip(&errs).map(|(&n, &e)| (n as f64, e)).collect()))
            .with(Series::dashed("order 1", ref_line))
            .with(Series::dashed("discrete closed form", ns.iter().map(|&n| (n as f64, ((beam.discrete_deflection(f, n) - exact) / exact).abs())).collect())),
    );
    s
}

/// First bending frequency from the tip's zero crossings of a free, undamped vibration.
/// The tip is loaded by f along +x for `load_time` (half a period: it swings to ~2x the static
/// deflection), then released; the crossings over `t` seconds are fitted by t_k = t0 + k T/2.
pub fn measured_frequency(n: usize, t: f64) -> (f64, usize) {
    let cfg = thesis_with(&[&format!("rod.n_elements={n}"), "damping.constant=0"]);
    let dt = cfg.dt();
    let mut sim = Simulation::new(&cfg).expect("valid");
    sim.add_forcing(TipForce::new([1e-5, 0.0, 0.0]).expect("finite"));
    sim.run((0.2865 / dt).round() as u64).expect("stable");
    sim.clear_forcing();
    let mut crossings = Vec::new();
    let mut prev = (sim.time, sim.tip()[0]);
    for _ in 0..(t / dt).round() as u64 {
        sim.step().expect("stable");
        let cur = (sim.time, sim.tip()[0]);
        if (prev.1 > 0.0) != (cur.1 > 0.0) {
            crossings.push(prev.0 + (cur.0 - prev.0) * prev.1 / (prev.1 - cur.1));
        }
        prev = cur;
    }
    let m = crossings.len() as f64;
    let km = (m - 1.0) / 2.0;
    let tm = crossings.iter().sum::<f64>() / m;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (k, tk) in crossings.iter().enumerate() {
        sxy += (k as f64 - km) * (tk - tm);
        sxx += (k as f64 - km).powi(2);
    }
    (1.0 / (2.0 * sxy / sxx), crossings.len())
}

/// Dynamic cantilever: the first bending frequency vs Euler-Bernoulli and Timoshenko.
pub fn natural_frequency() -> Section {
    let mut s = Section::new("frequency", "Dynamic cantilever: first bending frequency");
    let beam = Beam::thesis();
    let feb = beam.euler_bernoulli_f1();
    let ft = beam.timoshenko_f1();
    s.note(format!(
        "Euler-Bernoulli f1 = {feb:.6} Hz; Timoshenko (shear + rotary inertia, r/L = 0.09) f1 = {ft:.6} Hz: {:+.3} % (shear and rotary inertia lower it).",
        100.0 * (ft / feb - 1.0)
    ));
    let ns = [30usize, 60, 120];
    let mut fs = Vec::new();
    for &n in &ns {
        let (f, crossings) = measured_frequency(n, 7.0);
        s.note(format!("n = {n}: f1 = {f:.6} Hz from {crossings} zero crossings; {:+.3} % vs Euler-Bernoulli, {:+.3} % vs Timoshenko", 100.0 * (f / feb - 1.0), 100.0 * (f / ft - 1.0)));
        fs.push(f);
    }
    // The error against the Timoshenko beam converges at first order (the clamp, as in the static case).
    for i in 0..2 {
        let p = observed_order((fs[i] - ft).abs(), 1.0 / ns[i] as f64, (fs[i + 1] - ft).abs(), 1.0 / ns[i + 1] as f64);
        s.check(Check::within(&format!("frequency: observed order vs Timoshenko, n = {} -> {}", ns[i], ns[i + 1]), p, 0.9, 1.1));
    }
    // Richardson (order 1) from n = 60, 120 removes the O(1/n) term; what is left is O(1/n^2),
    // ~ (relative error at n = 120)^2 = 7e-5. Tolerance 3e-4 relative. The zero-crossing fit
    // over ~24 crossings is accurate to ~1e-4 of the period (higher modes shift single crossings by ~1e-3 s).
    let f_inf = 2.0 * fs[2] - fs[1];
    s.check(Check::close_rel("frequency: Richardson limit (n = 60, 120) vs Timoshenko f1 (Hz)", f_inf, ft, 3e-4));
    // Against Euler-Bernoulli the converged rod is lower by the Timoshenko correction (1.87 %);
    // 2.5 % allows it plus the Richardson residual.
    s.check(Check::close_rel("frequency: Richardson limit vs Euler-Bernoulli f1 (Hz)", f_inf, feb, 0.025));
    s.check(Check::holds("frequency: converged rod below Euler-Bernoulli (shear and rotary inertia soften)", f_inf < feb, true));
    // The thesis discretisation (n = 30): Timoshenko -1.87 % and the first-order clamp error
    // C/30 (C from n = 60, 120: +3.3 %) nearly cancel. Tolerance 5 % = the sum of their sizes.
    s.check(Check::close_rel("frequency: n = 30 vs Euler-Bernoulli f1 (Hz)", fs[0], feb, 0.05));
    s.figure(
        "convergence",
        Figure::log_log("First bending frequency: relative error vs Timoshenko", "n (elements)", "|f(n) - f_T| / f_T")
            .with(Series::line_points("softrod", ns.iter().zip(&fs).map(|(&n, &f)| (n as f64, ((f - ft) / ft).abs())).collect()))
            .with(Series::dashed("order 1", ns.iter().map(|&n| (n as f64, ((fs[0] - ft) / ft).abs() * 30.0 / n as f64)).collect())),
    );
    s
}
