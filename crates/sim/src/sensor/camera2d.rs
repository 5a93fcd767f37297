//! A 2D pinhole camera: `width × height` pixels over a horizontal field of
//! view, mounted `mount_height` metres above a shaded floor, looking
//! level. Walls, obstacles and movers have heights and seeded textures
//! that vary along the surface (the world's [`Appearance`]) and up it (a
//! vertical wave per surface); above a surface's top is the sky.
//!
//! One ray per column: the column's ray is cast in the plane and its
//! distance `D` gives the depth `Z = D·cos α` (α the column's angle from
//! the optical axis); pixel row `r` at image height `v` (pixels above the
//! centre) sees height `z = h + Z·v/f` on the surface (`f` the focal
//! length in pixels, `h` the mount height): the surface where
//! `0 ≤ z ≤ top`, the sky above, and below (`z < 0`) the floor, at depth
//! `h·f/(−v)`. A surface hides only what is behind it in its own column
//! and below its top (one ray per column: a low box in front of a wall
//! shows sky above it).
//!
//! Readings are row-major, row 0 at the top, column 0 on the left (so a
//! left turn shifts the picture right); the domain is the bounded
//! `height × width` grid.

use super::texture::Appearance;
use super::{Sensor, SimRng};
use crate::dynamics::Pose;
use crate::world::World;
use dds::domain::Domain;
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, Normal};
use std::sync::Arc;

/// Wall height, metres.
pub const WALL_HEIGHT: f32 = 2.5;
/// Obstacle heights are drawn from this range, metres.
pub const OBSTACLE_HEIGHT: [f32; 2] = [0.8, 2.0];
/// Pedestrian height, metres.
pub const PEDESTRIAN_HEIGHT: f32 = 1.7;
/// Sky luminance.
pub const SKY: f32 = 0.9;

/// The camera's optics and mounting.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera2dParams {
    /// Horizontal field of view, radians, in (0, π).
    pub fov: f32,
    /// Image width, pixels.
    pub width: usize,
    /// Image height, pixels.
    pub height: usize,
    /// Height of the optical centre above the floor, metres.
    pub mount_height: f32,
    /// Longest ray, metres.
    pub max_range: f32,
    /// Luminance noise σ.
    pub noise_std: f32,
    /// Mounting pose on the robot: x, y (m), heading (rad).
    pub mount: [f32; 3],
}

impl Camera2dParams {
    /// Focal length, pixels.
    pub fn focal(&self) -> f32 {
        self.width as f32 / 2.0 / (self.fov / 2.0).tan()
    }

    /// Angle of column `c` from the optical axis, radians (positive to the
    /// left; column 0 is the leftmost).
    pub fn column_angle(&self, c: usize) -> f32 {
        ((self.width as f32 / 2.0 - c as f32 - 0.5) / self.focal()).atan()
    }

    /// Elevation of pixel (`row`, `col`)'s ray above the horizontal,
    /// radians (positive up; row 0 is the top): the ray through the pixel
    /// of the pinhole model `observe` follows.
    pub fn elevation(&self, row: usize, col: usize) -> f32 {
        let v = self.height as f32 / 2.0 - row as f32 - 0.5;
        let x = self.width as f32 / 2.0 - col as f32 - 0.5;
        v.atan2(self.focal().hypot(x))
    }
}

/// A 2D camera in one world (surface heights and textures are fixed when
/// it is built).
#[derive(Clone, Debug)]
pub struct Camera2d {
    /// Optics and mounting.
    pub params: Camera2dParams,
    appearance: Arc<Appearance>,
    /// Per surface: top (m), and the vertical wave (amplitude, rad/m, phase).
    surfaces: Vec<(f32, [f32; 3])>,
    /// The floor's two plane waves (amplitude, kx, ky, phase).
    floor: [[f32; 4]; 2],
}

impl Camera2d {
    /// A camera for `world` (its surfaces: walls, obstacles, pedestrians,
    /// boxes) with the world's `appearance`; heights and vertical textures
    /// from `seed`.
    pub fn new(
        params: Camera2dParams,
        world: &World,
        appearance: Arc<Appearance>,
        seed: u64,
    ) -> Self {
        let mut rng = SimRng::seed_from_u64(seed);
        let wp = world.params();
        let n_obst = world.obstacles().len();
        let surfaces = (0..world.surfaces())
            .map(|s| {
                let top = if s < 4 {
                    WALL_HEIGHT
                } else if s < 4 + n_obst {
                    rng.random_range(OBSTACLE_HEIGHT[0]..=OBSTACLE_HEIGHT[1])
                } else if s < 4 + n_obst + wp.movers {
                    PEDESTRIAN_HEIGHT
                } else {
                    wp.box_side
                };
                let wave = [
                    rng.random_range(0.08..0.2f32),
                    rng.random_range(3.0..10.0f32),
                    rng.random_range(0.0..std::f32::consts::TAU),
                ];
                (top, wave)
            })
            .collect();
        let mut floor_wave = || {
            let k = rng.random_range(2.0..6.0f32);
            let a = rng.random_range(0.0..std::f32::consts::TAU);
            [
                rng.random_range(0.05..0.12f32),
                k * a.cos(),
                k * a.sin(),
                rng.random_range(0.0..std::f32::consts::TAU),
            ]
        };
        let floor = [floor_wave(), floor_wave()];
        Camera2d {
            params,
            appearance,
            surfaces,
            floor,
        }
    }

    /// Focal length, pixels.
    pub fn focal(&self) -> f32 {
        self.params.focal()
    }

    /// Angle of column `c` from the optical axis, radians (positive to the
    /// left; column 0 is the leftmost).
    pub fn column_angle(&self, c: usize) -> f32 {
        self.params.column_angle(c)
    }

    fn floor_luminance(&self, p: [f32; 2], d: f32) -> f32 {
        let v = self.floor.iter().fold(0.35, |v, &[a, kx, ky, ph]| {
            v + a * (kx * p[0] + ky * p[1] + ph).sin()
        });
        v * shade(d)
    }
}

/// Distance shading: far things are darker.
fn shade(d: f32) -> f32 {
    1.0 / (1.0 + 0.08 * d)
}

impl Sensor for Camera2d {
    fn len(&self) -> usize {
        self.params.width * self.params.height
    }

    fn wraps(&self) -> bool {
        false
    }

    fn range(&self) -> [f32; 2] {
        [0.0, 1.0]
    }

    fn domain(&self) -> Domain {
        Domain::new_2d(self.params.height, false, self.params.width, false)
    }

    fn observe(&self, world: &World, robot: &Pose, rng: &mut SimRng, out: &mut Vec<f32>) {
        let p = &self.params;
        let (s, c) = (robot.theta.sin() as f32, robot.theta.cos() as f32);
        let [mx, my, mt] = p.mount;
        let origin = [
            robot.x as f32 + c * mx - s * my,
            robot.y as f32 + s * mx + c * my,
        ];
        let heading = robot.theta as f32 + mt;
        let f = self.focal();
        let h = p.mount_height;
        out.clear();
        out.resize(self.len(), 0.0);
        for col in 0..p.width {
            let alpha = self.column_angle(col);
            let a = heading + alpha;
            let dir = [a.cos(), a.sin()];
            let hit = world.cast_hit(origin, dir, p.max_range);
            let cos_a = alpha.cos();
            for row in 0..p.height {
                let v = p.height as f32 / 2.0 - row as f32 - 0.5;
                let lum = match hit {
                    Some(hit) => {
                        let z = h + hit.distance * cos_a * v / f;
                        let (top, [amp, kz, ph]) = self.surfaces[hit.surface % self.surfaces.len()];
                        if z > top {
                            SKY
                        } else if z >= 0.0 {
                            let l = self.appearance.luminance(hit.surface, hit.point)
                                + amp * (kz * z + ph).sin();
                            l * shade(hit.distance)
                        } else {
                            let d = h * f / (-v) / cos_a;
                            let q = [origin[0] + dir[0] * d, origin[1] + dir[1] * d];
                            self.floor_luminance(q, d)
                        }
                    }
                    None if v > 0.0 => SKY,
                    None => {
                        let d = h * f / (-v) / cos_a;
                        let q = [origin[0] + dir[0] * d, origin[1] + dir[1] * d];
                        self.floor_luminance(q, d)
                    }
                };
                out[row * p.width + col] = lum;
            }
        }
        if p.noise_std > 0.0 {
            let noise = Normal::new(0.0f32, p.noise_std).expect("finite std");
            for v in out.iter_mut() {
                *v += noise.sample(rng);
            }
        }
        for v in out.iter_mut() {
            *v = v.clamp(0.0, 1.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::WorldParams;
    use dds::estimator::{DdsEstimator, SearchWindow};

    const W: usize = 32;
    const H: usize = 24;

    fn camera(world: &World) -> Camera2d {
        let params = Camera2dParams {
            fov: 70f32.to_radians(),
            width: W,
            height: H,
            mount_height: 0.5,
            max_range: 12.0,
            noise_std: 0.0,
            mount: [0.0; 3],
        };
        let app = Arc::new(Appearance::generate(
            world.surfaces(),
            world.params().arena,
            0,
            5,
        ));
        Camera2d::new(params, world, app, 6)
    }

    /// Learn one command's map from 80 pairs (pose, pose moved by `step`).
    fn learn(step: impl Fn(&Pose) -> Pose, window: SearchWindow) -> Vec<(usize, usize, i64, i64)> {
        let world = World::generate(
            &WorldParams {
                obstacles: 14,
                ..WorldParams::default()
            },
            3,
        );
        let cam = camera(&world);
        let mut est = DdsEstimator::new(cam.domain(), window, 1).unwrap();
        let mut rng = SimRng::seed_from_u64(0);
        let (mut y0, mut y1) = (vec![], vec![]);
        for k in 0..80u64 {
            let p = world.free_point(0.7, k).unwrap();
            let pose = Pose {
                x: p[0] as f64,
                y: p[1] as f64,
                theta: k as f64 * 2.4,
            };
            cam.observe(&world, &pose, &mut rng, &mut y0);
            cam.observe(&world, &step(&pose), &mut rng, &mut y1);
            est.update(0, &y0, &y1);
        }
        let phi = est.estimate(0).unwrap();
        (0..W * H)
            .map(|i| {
                let j = phi.map()[i] as usize;
                let (r, c) = (i / W, i % W);
                (r, c, (j / W) as i64 - r as i64, (j % W) as i64 - c as i64)
            })
            .collect()
    }

    /// Least squares `d = a·x + b`: slope and zero crossing.
    fn fit(points: &[(f64, f64)]) -> (f64, f64) {
        let n = points.len() as f64;
        let (mx, my) = points
            .iter()
            .fold((0.0, 0.0), |(a, b), &(x, y)| (a + x / n, b + y / n));
        let sxy: f64 = points.iter().map(|&(x, y)| (x - mx) * (y - my)).sum();
        let sxx: f64 = points.iter().map(|&(x, _)| (x - mx).powi(2)).sum();
        let a = sxy / sxx;
        (a, mx - my / a)
    }

    #[test]
    fn forward_motion_learns_an_expansion_about_the_image_centre() {
        let forward = |p: &Pose| Pose {
            x: p.x + 0.3 * p.theta.cos(),
            y: p.y + 0.3 * p.theta.sin(),
            theta: p.theta,
        };
        let d = learn(forward, SearchWindow { rows: 4, cols: 4 });
        let moved: Vec<_> = d.iter().filter(|x| x.2 != 0 || x.3 != 0).collect();
        assert!(moved.len() > W * H / 3, "{} cells move", moved.len());
        // the pull-back looks towards the centre: the picture grows
        let (cr, cc) = ((H as f64 - 1.0) / 2.0, (W as f64 - 1.0) / 2.0);
        let inward = moved
            .iter()
            .filter(|&&&(r, c, dr, dc)| {
                (dr as f64) * (r as f64 - cr) + (dc as f64) * (c as f64 - cc) < 0.0
            })
            .count();
        assert!(
            inward as f64 >= 0.8 * moved.len() as f64,
            "{inward} of {} inward",
            moved.len()
        );
        // the focus of expansion is the image centre (a level camera)
        let cols: Vec<(f64, f64)> = moved.iter().map(|x| (x.1 as f64, x.3 as f64)).collect();
        let rows: Vec<(f64, f64)> = moved.iter().map(|x| (x.0 as f64, x.2 as f64)).collect();
        let (a, c0) = fit(&cols);
        assert!(
            a < 0.0 && (c0 - cc).abs() < 2.0,
            "columns: slope {a}, centre {c0}"
        );
        let (a, r0) = fit(&rows);
        assert!(
            a < 0.0 && (r0 - cr).abs() < 2.5,
            "rows: slope {a}, centre {r0}"
        );
    }

    #[test]
    fn a_left_turn_learns_a_shift_to_the_right() {
        let turn = |p: &Pose| Pose {
            theta: p.theta + 0.1,
            ..*p
        };
        let d = learn(turn, SearchWindow { rows: 2, cols: 6 });
        let inside: Vec<_> = d.iter().filter(|x| x.1 >= 6).collect();
        let right = inside.iter().filter(|x| x.2 == 0 && x.3 < 0).count();
        // φ(r, c) = (r, c − k): y1[r, c] = y0[r, c − k], the picture moved right
        assert!(
            right as f64 >= 0.85 * inside.len() as f64,
            "{right} of {}",
            inside.len()
        );
        let (_, _, _, dc) = d[(H / 2) * W + W / 2];
        let want = -(0.1 * f64::from(camera_focal())).round() as i64;
        assert!((dc - want).abs() <= 1, "centre shift {dc}, want {want}");
    }

    fn camera_focal() -> f32 {
        W as f32 / 2.0 / 35f32.to_radians().tan()
    }
}
