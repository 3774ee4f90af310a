//! Analytical solutions (validation::cantilever): the static cantilever against Timoshenko with
//! the observed convergence order, and the first bending frequency against Euler-Bernoulli and
//! Timoshenko.

use validation::cantilever;

#[test]
fn static_cantilever_converges_to_timoshenko() {
    cantilever::static_cantilever().assert();
}

#[test]
fn first_bending_frequency() {
    cantilever::natural_frequency().assert();
}

/// The Timoshenko shooting solver reduces to Euler-Bernoulli without shear flexibility and rotary
/// inertia (stiff shear, near-zero radius of gyration effect): a check of the reference itself.
#[test]
fn timoshenko_solver_reduces_to_euler_bernoulli() {
    let mut b = cantilever::Beam::thesis();
    b.g *= 1e6;
    let (feb, ft) = (b.euler_bernoulli_f1(), b.timoshenko_f1());
    // The rotary inertia alone still lowers f1 by ~ (r_g/L)^2 lambda^2 / 2 ~ 0.3 % here, so compare
    // with a slender rod too: r/L = 0.009 -> rotary and shear effects ~1e-5.
    assert!(ft < feb && ft > 0.99 * feb, "{ft} vs {feb}");
    let mut slender = cantilever::Beam::thesis();
    slender.l = 1.0;
    let (feb, ft) = (slender.euler_bernoulli_f1(), slender.timoshenko_f1());
    validation::Check::close_rel("slender rod (r/L = 0.009): Timoshenko f1 vs Euler-Bernoulli", ft, feb, 2e-4).assert();
}
