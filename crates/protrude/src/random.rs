//! The one source of repeatable randomness: a seeded generator and two integer hashes,
//! shared by the generated scenes and the OpenStreetMap importer.
//!
//! Nothing here reads the clock or the operating system: the same seed (or key) gives
//! the same numbers on every run and every machine, so generated scenes and imported
//! cities are bit-identical from run to run. None of it is meant for cryptography.
//!
//! - [`Rng`]: a splitmix64 sequence, for layout decisions taken one after another.
//! - [`mix64`]: splitmix64's output function on one value, for a choice that belongs
//!   to a key (an OSM element id) whatever order the keys come in.
//! - [`texel_hash`]: a cheap 32-bit hash of a texel and a salt to `[0, 1)`, the
//!   per-texel "noise" of the generated scenes (roof roughness, colour jitter).

/// splitmix64's increment: the golden ratio in 64-bit fixed point.
const GAMMA: u64 = 0x9e37_79b9_7f4a_7c15;

/// splitmix64's output function applied to `x + GAMMA`: a well-mixed 64-bit hash.
/// `mix64(s)` is the value a splitmix64 generator in state `s` returns next.
pub fn mix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(GAMMA);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A cheap integer hash of texel `(x, y)` and a `salt` to a value in `[0, 1)` (24 bits
/// of resolution).
pub fn texel_hash(x: u32, y: u32, salt: u32) -> f32 {
    let mut h = x.wrapping_mul(0x8da6_b343) ^ y.wrapping_mul(0xd816_3841) ^ salt.wrapping_mul(0xcb1a_b31f);
    h ^= h >> 13;
    h = h.wrapping_mul(0x5bd1_e995);
    h ^= h >> 15;
    (h & 0x00ff_ffff) as f32 / 16_777_216.0
}

/// A seeded splitmix64 generator: small, fast, and enough for layout decisions.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rng(u64);

impl Rng {
    /// A generator for `seed`. The seed is mixed with a constant first, so that seed 0
    /// does not start from the all-zero state.
    pub fn new(seed: u64) -> Self {
        Rng(seed ^ 0x6a09_e667_f3bc_c909)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let out = mix64(self.0);
        self.0 = self.0.wrapping_add(GAMMA);
        out
    }

    /// A value in `[0, 1)`, with 24 bits of resolution.
    pub fn unit(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / 16_777_216.0
    }

    /// A value in `[lo, hi)` (`lo` when the range is empty).
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }

    /// An integer in `lo..=hi` (`lo` when the range is empty).
    pub fn int(&mut self, lo: i32, hi: i32) -> i32 {
        if hi <= lo {
            return lo;
        }
        let span = (hi as i64 - lo as i64 + 1) as u64;
        (lo as i64 + (self.next_u64() % span) as i64) as i32
    }

    /// `true` with probability `p`.
    pub fn chance(&mut self, p: f32) -> bool {
        self.unit() < p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_generator_is_splitmix64() {
        // splitmix64 from state 0 (seed 0x6a09_e667_f3bc_c909 here), reference values
        // of the published algorithm.
        let mut rng = Rng::new(0x6a09_e667_f3bc_c909);
        assert_eq!(rng.next_u64(), 0xe220_a839_7b1d_cdaf);
        assert_eq!(rng.next_u64(), 0x6e78_9e6a_a1b9_65f4);
        assert_eq!(mix64(0), 0xe220_a839_7b1d_cdaf);
    }

    #[test]
    fn ranges_hold_their_bounds_and_repeat() {
        let (mut a, mut b) = (Rng::new(7), Rng::new(7));
        for _ in 0..10_000 {
            let (x, y) = (a.int(-3, 5), b.int(-3, 5));
            assert_eq!(x, y);
            assert!((-3..=5).contains(&x));
            let u = a.range(2.0, 3.0);
            assert_eq!(u, b.range(2.0, 3.0));
            assert!((2.0..3.0).contains(&u));
        }
        assert_eq!(a.int(4, 4), 4);
        assert_eq!(a.int(5, 1), 5);
        // The whole i32 range does not overflow.
        let _ = a.int(i32::MIN, i32::MAX);
        assert_ne!(Rng::new(1).next_u64(), Rng::new(2).next_u64());
    }

    #[test]
    fn texel_hashes_lie_in_the_unit_interval() {
        for (x, y, s) in [(0, 0, 0), (u32::MAX, 1, 2), (17, 99, 0xdead_beef)] {
            let h = texel_hash(x, y, s);
            assert!((0.0..1.0).contains(&h), "{h}");
        }
        assert_ne!(texel_hash(1, 2, 3), texel_hash(2, 1, 3));
    }
}
