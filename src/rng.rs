//! Reproducible random streams.
//!
//! Every random draw in primtrack comes from a stream derived from the user's
//! seed and a path of integers naming where it is used (filter, frame,
//! particle...). Streams do not depend on thread scheduling, so parallel runs
//! give the same output as serial ones.

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// The random generator used everywhere: value-stable across versions.
pub type Rng = Xoshiro256PlusPlus;

/// The SplitMix64 finaliser: a bijective mix of 64 bits.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A generator for the stream named by `seed` and `path`.
pub fn stream(seed: u64, path: &[u64]) -> Rng {
    let mut h = mix(seed);
    for &p in path {
        h = mix(h ^ mix(p));
    }
    Rng::seed_from_u64(h)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng as _;

    #[test]
    fn streams_differ_by_path_and_repeat_by_seed() {
        let a: u64 = stream(1, &[0, 1]).next_u64();
        let b: u64 = stream(1, &[1, 0]).next_u64();
        let c: u64 = stream(1, &[0, 1]).next_u64();
        let d: u64 = stream(2, &[0, 1]).next_u64();
        assert_ne!(a, b);
        assert_eq!(a, c);
        assert_ne!(a, d);
    }
}
