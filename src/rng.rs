//! A small seedable random number generator: SplitMix64 (Steele, Lea and Flood, "Fast splittable
//! pseudorandom number generators", OOPSLA 2014). Its state is one u64 that advances by the
//! golden-ratio increment; the output is that state through a 64-bit finaliser. It passes
//! BigCrush, costs a few instructions, and any seed (including 0) is fine. Enough for drawing
//! targets and test actions; it is not for cryptography.

/// The golden-ratio increment 2^64 / phi.
const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// The SplitMix64 finaliser (a bijection of u64 with full avalanche).
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Uniform integer in 0..n (n >= 1) from a stream of u64 draws, without modulo bias: draws
/// below 2^64 mod n are rejected, so the accepted range holds a whole number of copies of 0..n.
/// Shared by [`SplitMix64`] and the PPO generator.
#[inline]
pub fn below_by(n: u64, mut next: impl FnMut() -> u64) -> u64 {
    let reject = n.wrapping_neg() % n;
    loop {
        let x = next();
        if x >= reject {
            return x % n;
        }
    }
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// An independent generator for sub-stream `index` of `seed` (its seed is a hash of both,
    /// so streams of neighbouring indices do not overlap as shifted copies).
    pub fn stream(seed: u64, index: u64) -> Self {
        Self::new(mix64(seed ^ mix64(index.wrapping_add(1).wrapping_mul(GAMMA))))
    }

    /// state += gamma; output = mix64(state).
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(GAMMA);
        mix64(self.state)
    }

    /// Uniform integer in 0..n (n >= 1), without modulo bias: outputs below 2^64 mod n are
    /// rejected, so the accepted range is a whole number of copies of 0..n.
    pub fn below(&mut self, n: u64) -> u64 {
        assert!(n > 0, "below(0)");
        below_by(n, || self.next_u64())
    }

    /// Uniform in [0, 1) with 53 random bits.
    #[inline]
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference outputs of SplitMix64 for seed 1234567 (the C reference implementation).
    #[test]
    fn matches_the_reference_sequence() {
        let mut r = SplitMix64::new(1234567);
        let expected = [6457827717110365317u64, 3203168211198807973, 9817491932198370423, 4593380528125082431, 16408922859458223821];
        for e in expected {
            assert_eq!(r.next_u64(), e);
        }
    }

    #[test]
    fn below_stays_in_range_and_hits_every_value() {
        let mut r = SplitMix64::new(7);
        let mut seen = [0u32; 21];
        for _ in 0..10_000 {
            seen[r.below(21) as usize] += 1;
        }
        // Each value expected ~476 times; 5 sigma is ~110.
        assert!(seen.iter().all(|&c| (360..600).contains(&c)), "{seen:?}");
        let x = r.next_f64();
        assert!((0.0..1.0).contains(&x));
    }

    #[test]
    fn streams_differ() {
        let a = SplitMix64::stream(0, 0).next_u64();
        let b = SplitMix64::stream(0, 1).next_u64();
        let c = SplitMix64::stream(1, 0).next_u64();
        assert!(a != b && a != c && b != c);
    }
}
