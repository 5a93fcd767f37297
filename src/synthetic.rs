//! Seeded generators of synthetic data, shared by tests, benchmarks and
//! the `bench` command: the same seed gives the same bytes.

use crate::diffeo::Diffeo;
use crate::domain::Domain;
use rand::{RngExt, SeedableRng};

/// A random image on `domain`, values uniform in [0, 1).
pub fn random_image(domain: Domain, seed: u64) -> Vec<f32> {
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
    (0..domain.len())
        .map(|_| rng.random_range(0.0..1.0f32))
        .collect()
}

/// `n` training pairs `(y0, y1 = truth.apply(y0))` from random images.
pub fn pairs(truth: &Diffeo, n: usize, seed: u64) -> Vec<(Vec<f32>, Vec<f32>)> {
    (0..n)
        .map(|k| {
            let y0 = random_image(truth.domain(), seed.wrapping_add(k as u64));
            let y1 = truth.apply(&y0);
            (y0, y1)
        })
        .collect()
}
