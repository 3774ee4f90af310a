//! Where the time of one simulation step goes, pass by pass (the AVX-512 or AVX2 kernels, thesis rod,
//! n = 30 or `--n N`, a bent state after 1000 steps of raising F3). Best of many rounds: the
//! machine is shared.
//!
//!     cargo run --release --example pass_costs [-- --n 30]

use softrod::{Config, Simulation};

fn main() {
    let mut cfg = Config::thesis();
    if let Some(n) = std::env::args().skip_while(|a| a != "--n").nth(1).and_then(|s| s.parse().ok()) {
        cfg.rod.n_elements = n;
    }
    let mut sim = Simulation::new(&cfg).expect("a valid number of elements");
    sim.actuation.set_commands(&[0, 0, 1, 0]).expect("commands");
    sim.run(1000).expect("stable");
    #[cfg(target_arch = "x86_64")]
    match softrod::sim::pass_costs::measure(&sim, 200, 300) {
        Some((kernels, rows)) => {
            println!("kernels: {kernels}");
            let step = rows.last().map(|r| r.1).unwrap_or(f64::NAN);
            for (name, ns) in &rows {
                println!("{ns:8.1} ns  {:5.1} %  {name}", 100.0 * ns / step);
            }
        }
        None => println!("this CPU has neither AVX-512 nor AVX2 + FMA: nothing measured"),
    }
}
