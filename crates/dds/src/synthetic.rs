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

/// A random 8-bit image on `domain`, values uniform in 0..=255.
pub fn random_image_u8(domain: Domain, seed: u64) -> Vec<u8> {
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
    (0..domain.len())
        .map(|_| rng.random_range(0..=255u8))
        .collect()
}

/// `n` training pairs `(y0, y1 = truth applied to y0)` of 8-bit images.
pub fn pairs_u8(truth: &Diffeo, n: usize, seed: u64) -> Vec<(Vec<u8>, Vec<u8>)> {
    (0..n)
        .map(|k| {
            let y0 = random_image_u8(truth.domain(), seed.wrapping_add(k as u64));
            let y1 = truth.map().iter().map(|&s| y0[s as usize]).collect();
            (y0, y1)
        })
        .collect()
}

/// A smooth random warp of `domain` whose displacements stay within
/// `±max` cells per axis: each axis's displacement is a rounded sum of two
/// sinusoids of the position (integer frequencies on wrapping axes, so the
/// warp is smooth across the seam), plus a constant shift. `max = (0, s)`
/// on a wrapping axis with no warp amplitude is a rotation of the torus.
/// On a bounded axis a source that falls off the edge is clamped to it, so
/// every cell has a source in the domain.
pub fn smooth_warp(domain: Domain, max: (i32, i32), shift: (i32, i32), seed: u64) -> Diffeo {
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
    let mut field = |len: usize, wraps: bool| {
        let f = |rng: &mut rand::rngs::ChaCha8Rng| {
            let k = rng.random_range(1..=2) as f64;
            let phase = rng.random_range(0.0..std::f64::consts::TAU);
            let amp = rng.random_range(0.0..1.0f64);
            (
                k,
                phase,
                amp,
                if wraps { len as f64 } else { 2.0 * len as f64 },
            )
        };
        [f(&mut rng), f(&mut rng)]
    };
    let fr = field(domain.rows.len, domain.rows.wraps);
    let fc = field(domain.cols.len, domain.cols.wraps);
    let disp = |f: &[(f64, f64, f64, f64); 2], r: usize, c: usize, m: i32, s: i32| {
        // the warp part takes what the constant shift leaves of the bound
        let room = (m - s.abs()).max(0) as f64;
        let (a, b) = (f[0], f[1]);
        let v = 0.5
            * room
            * (a.2 * (std::f64::consts::TAU * a.0 * r as f64 / a.3 + a.1).sin()
                + b.2 * (std::f64::consts::TAU * b.0 * c as f64 / b.3 + b.1).sin());
        s + (v.round() as i32).clamp(-(room as i32), room as i32)
    };
    let clamp = |x: i64, len: usize, wraps: bool| {
        if wraps {
            x.rem_euclid(len as i64) as usize
        } else {
            x.clamp(0, len as i64 - 1) as usize
        }
    };
    let map = (0..domain.len())
        .map(|i| {
            let (r, c) = domain.coords(i);
            let dr = disp(&fr, r, c, max.0, shift.0);
            let dc = disp(&fc, r, c, max.1, shift.1);
            let sr = clamp(r as i64 - dr as i64, domain.rows.len, domain.rows.wraps);
            let sc = clamp(c as i64 - dc as i64, domain.cols.len, domain.cols.wraps);
            domain.cell(sr, sc) as u32
        })
        .collect();
    Diffeo::from_parts(domain, map, vec![0.0; domain.len()])
}
