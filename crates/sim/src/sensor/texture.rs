//! What the camera and the field sampler see: a seeded luminance texture on
//! every surface of the world, and a smooth scalar field over the plane.

use rand::{RngExt, SeedableRng};

/// One surface's texture: two plane waves.
#[derive(Clone, Debug, PartialEq)]
struct Texture {
    base: f32,
    waves: [(f32, f32, f32, f32); 2], // (amplitude, kx, ky, phase)
}

/// Seeded textures for `surfaces` surfaces and a smooth scalar field.
#[derive(Clone, Debug, PartialEq)]
pub struct Appearance {
    textures: Vec<Texture>,
    /// Gaussian bumps of the field: (x, y, width, height).
    bumps: Vec<(f32, f32, f32, f32)>,
    field_scale: f32,
}

impl Appearance {
    /// Textures for `surfaces` surfaces and a field of `bumps` Gaussian
    /// bumps over an `arena`, from `seed`.
    pub fn generate(surfaces: usize, arena: [f32; 2], bumps: usize, seed: u64) -> Self {
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
        let textures = (0..surfaces)
            .map(|_| {
                let mut wave = || {
                    let k = rng.random_range(3.0..12.0f32); // rad/m: stripes 0.5–2 m apart
                    let a = rng.random_range(0.0..std::f32::consts::TAU);
                    (
                        rng.random_range(0.1..0.25f32),
                        k * a.cos(),
                        k * a.sin(),
                        rng.random_range(0.0..std::f32::consts::TAU),
                    )
                };
                let waves = [wave(), wave()];
                Texture {
                    base: rng.random_range(0.3..0.7),
                    waves,
                }
            })
            .collect();
        let bumps: Vec<_> = (0..bumps)
            .map(|_| {
                (
                    rng.random_range(0.0..arena[0]),
                    rng.random_range(0.0..arena[1]),
                    rng.random_range(0.4..1.5f32),
                    rng.random_range(-1.0..1.0f32),
                )
            })
            .collect();
        let field_scale = 1.0 / (bumps.iter().map(|b| b.3.abs()).sum::<f32>().max(1e-6)).sqrt();
        Appearance {
            textures,
            bumps,
            field_scale,
        }
    }

    /// Luminance in [0, 1] of `surface` at world point `p`.
    pub fn luminance(&self, surface: usize, p: [f32; 2]) -> f32 {
        let t = &self.textures[surface % self.textures.len()];
        let v = t.waves.iter().fold(t.base, |v, &(a, kx, ky, ph)| {
            v + a * (kx * p[0] + ky * p[1] + ph).sin()
        });
        v.clamp(0.0, 1.0)
    }

    /// The scalar field at world point `p`, in [0, 1] (a logistic squash
    /// of a sum of Gaussian bumps).
    pub fn field(&self, p: [f32; 2]) -> f32 {
        let s: f32 = self
            .bumps
            .iter()
            .map(|&(x, y, w, h)| {
                h * (-((p[0] - x).powi(2) + (p[1] - y).powi(2)) / (2.0 * w * w)).exp()
            })
            .sum();
        1.0 / (1.0 + (-3.0 * s * self.field_scale).exp())
    }
}
