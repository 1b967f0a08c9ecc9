//! Random streams: one master seed, one independent ChaCha stream per (stage, case).
//!
//! The 32-byte ChaCha key is `blake3::derive_key` over (seed, stage, case id), so a case's
//! numbers do not depend on which other cases exist or in which order (or on how many
//! threads) they are computed. Variates are drawn from raw `u64`s here rather than through
//! `rand`'s distributions, whose values may change between minor versions.

use rand_chacha::ChaCha20Rng;
use rand_core::{Rng, SeedableRng};

/// The generator of case `case` of stage `stage` under master seed `seed`.
pub fn stream(seed: u64, stage: &str, case: &str) -> ChaCha20Rng {
    let mut h = blake3::Hasher::new_derive_key("repro 2026 case random stream");
    h.update(&seed.to_le_bytes());
    h.update(&(stage.len() as u64).to_le_bytes());
    h.update(stage.as_bytes());
    h.update(case.as_bytes());
    ChaCha20Rng::from_seed(*h.finalize().as_bytes())
}

/// A uniform variate on [0, 1) with 53 random bits.
pub fn uniform(rng: &mut impl Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: Vec<u64> = (0..4)
            .map({
                let mut r = stream(1, "profiles", "c1");
                move |_| r.next_u64()
            })
            .collect();
        let b: Vec<u64> = (0..4)
            .map({
                let mut r = stream(1, "profiles", "c1");
                move |_| r.next_u64()
            })
            .collect();
        let c: Vec<u64> = (0..4)
            .map({
                let mut r = stream(1, "profiles", "c2");
                move |_| r.next_u64()
            })
            .collect();
        let d: Vec<u64> = (0..4)
            .map({
                let mut r = stream(2, "profiles", "c1");
                move |_| r.next_u64()
            })
            .collect();
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_ne!(a, d);
    }

    #[test]
    fn uniform_is_in_range_with_the_right_mean() {
        let mut r = stream(7, "t", "u");
        let n = 100_000;
        let xs: Vec<f64> = (0..n).map(|_| uniform(&mut r)).collect();
        assert!(xs.iter().all(|x| (0.0..1.0).contains(x)));
        let mean = xs.iter().sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 4.0 * (1.0f64 / 12.0 / n as f64).sqrt(), "{mean}");
    }
}
