//! Throughput of the AVX-512 operations the step is made of, on this CPU: eight independent
//! chains of one operation, time per operation in ns and in multiplies (the README's "a division
//! costs ~10 multiplies, a square root ~16"). Explains why a square root per element-step matters.
//!
//!     cargo run --release --example op_costs

#[cfg(target_arch = "x86_64")]
mod probe {
    use std::arch::x86_64::*;
    use std::time::Instant;

    pub const OPS: [&str; 4] = ["mul", "add", "div", "sqrt"];

    /// Best of 5 timings of `rounds` x 8 independent operations of kind `op`, in ns per operation.
    #[target_feature(enable = "avx512f")]
    pub unsafe fn ns_per_op(op: usize, rounds: usize) -> f64 {
        let mut best = f64::INFINITY;
        for _ in 0..5 {
            let mut a = [_mm512_set1_pd(1.0001); 8];
            let b = _mm512_set1_pd(1.000_000_1);
            let start = Instant::now();
            for _ in 0..rounds {
                for x in a.iter_mut() {
                    *x = match op {
                        0 => _mm512_mul_pd(*x, b),
                        1 => _mm512_add_pd(*x, b),
                        2 => _mm512_div_pd(b, *x),
                        _ => _mm512_sqrt_pd(*x),
                    };
                }
            }
            let t = start.elapsed().as_secs_f64();
            std::hint::black_box(&a);
            best = best.min(t / (8 * rounds) as f64 * 1e9);
        }
        best
    }
}

fn main() {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx512f") {
        // SAFETY: the CPU has AVX-512F (checked just above).
        let ns: Vec<f64> = (0..4).map(|op| unsafe { probe::ns_per_op(op, 5_000_000) }).collect();
        for (name, t) in probe::OPS.iter().zip(&ns) {
            println!("{name:>4}: {t:.3} ns per AVX-512 operation = {:.1} multiplies", t / ns[0]);
        }
        return;
    }
    println!("this probe needs AVX-512F");
}
