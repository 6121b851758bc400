//! The project's one seeded generator: SplitMix64 (Steele, Lea & Flood 2014), tiny,
//! allocation-free and the same on every target, so a seed gives the same numbers in firmware,
//! on the desktop and in Python. Sensor noise, reproducible test states and the property tests
//! all draw from it.

/// SplitMix64: a 64-bit state advanced by a Weyl sequence and mixed by two multiply–xorshift
/// rounds. Not cryptographic; every seed (0 included) gives a full-period stream.
///
/// ```
/// use flex_dyn::random::SplitMix64;
/// let mut a = SplitMix64::new(7);
/// let mut b = SplitMix64::new(7);
/// assert_eq!(a.next_u64(), b.next_u64());
/// let u = a.unit_f64();
/// assert!((0.0..1.0).contains(&u));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator seeded with `seed`.
    pub const fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1): the top 53 bits, so every value is an exact multiple of 2⁻⁵³.
    pub fn unit_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in (0, 1]: never 0, for logarithms (Box–Muller's radius).
    pub fn unit_f64_nonzero(&mut self) -> f64 {
        ((self.next_u64() >> 11) + 1) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit_f64()
    }

    /// Uniform in [−1, 1).
    pub fn symmetric(&mut self) -> f64 {
        2.0 * self.unit_f64() - 1.0
    }
}

#[cfg(test)]
mod tests {
    use super::SplitMix64;

    #[test]
    fn first_outputs_match_the_reference_implementation() {
        // Vigna's splitmix64.c from state 0: 0xe220a8397b1dcdaf, 0x6e789e6aa1b965f4, ...
        let mut g = SplitMix64::new(0);
        assert_eq!(g.next_u64(), 0xe220_a839_7b1d_cdaf);
        assert_eq!(g.next_u64(), 0x6e78_9e6a_a1b9_65f4);
    }

    #[test]
    fn unit_ranges_hold_their_ends() {
        let mut g = SplitMix64::new(1);
        for _ in 0..10_000 {
            let u = g.unit_f64();
            assert!((0.0..1.0).contains(&u));
            let v = g.unit_f64_nonzero();
            assert!(v > 0.0 && v <= 1.0);
            let s = g.symmetric();
            assert!((-1.0..1.0).contains(&s));
        }
    }
}
