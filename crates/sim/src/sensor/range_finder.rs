use super::{Sensor, SimRng};
use crate::dynamics::Pose;
use crate::world::World;
use rand_distr::{Distribution, Normal};
use serde::Serialize;

/// An angular interval blocked by the robot's own parts (for example an
/// antenna): rays in `[from, to]` (sensor frame, radians) read `range`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Occlusion {
    /// Start of the blocked interval, radians.
    pub from: f32,
    /// End of the blocked interval, radians.
    pub to: f32,
    /// The constant reading of a blocked ray, metres.
    pub range: f32,
}

/// A planar range-finder.
///
/// Ray `i` of `n` points at `α(θ_i)`, `θ_i = -fov/2 + (i + ½)·fov/n`, in the
/// sensor frame (counter-clockwise, 0 = straight ahead). The beam spacing is
/// uniform unless `beam_warp` = `w` ≠ 0: then
/// `α(θ) = θ + w·(fov/2π)·sin(2πθ/fov)`, a smooth monotone warp (|w| < 1)
/// that fixes the ends of the field of view (and is a circle diffeomorphism
/// for a full circle); beams are denser where `α' = 1 + w·cos(2πθ/fov)` is
/// small. A ray with no return reads
/// `max_range`; readings get additive Gaussian noise and are clamped to
/// `[min_range, max_range]`; occluded rays read their occlusion's range.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RangeFinder {
    /// Field of view, radians, in (0, 2π].
    pub fov: f32,
    /// Number of rays.
    pub rays: usize,
    /// Minimum range, metres.
    pub min_range: f32,
    /// Maximum range, metres.
    pub max_range: f32,
    /// Standard deviation of the range noise, metres.
    pub noise_std: f32,
    /// Mounting pose on the robot: x, y (m), heading (rad).
    pub mount: [f32; 3],
    /// Blocked angular intervals.
    pub occlusions: Vec<Occlusion>,
    /// Non-uniform beam spacing, in (-1, 1); 0 = uniform (see above).
    pub beam_warp: f32,
}

impl RangeFinder {
    /// The direction of ray `i` in the sensor frame, radians.
    pub fn ray_angle(&self, i: usize) -> f32 {
        let t = -self.fov / 2.0 + (i as f32 + 0.5) * self.fov / self.rays as f32;
        if self.beam_warp == 0.0 {
            return t;
        }
        let k = std::f32::consts::TAU / self.fov;
        t + self.beam_warp * (k * t).sin() / k
    }

    /// Whether this is a full circle.
    pub fn is_full_circle(&self) -> bool {
        (self.fov - std::f32::consts::TAU).abs() < 1e-4
    }

    /// A 360° range-finder with `rays` rays and an 8 m range.
    pub fn full_circle(rays: usize) -> Self {
        RangeFinder {
            fov: std::f32::consts::TAU,
            rays,
            min_range: 0.05,
            max_range: 8.0,
            noise_std: 0.01,
            mount: [0.0; 3],
            occlusions: vec![],
            beam_warp: 0.0,
        }
    }

    /// A Hokuyo-like 270° range-finder, 8 m, with two antenna stripes in
    /// front (at ±(28°..34°)) that read a constant 0.1 m.
    pub fn hokuyo(rays: usize) -> Self {
        let d = std::f32::consts::PI / 180.0;
        RangeFinder {
            fov: 270.0 * d,
            rays,
            min_range: 0.05,
            max_range: 8.0,
            noise_std: 0.01,
            mount: [0.0; 3],
            occlusions: vec![
                Occlusion {
                    from: -34.0 * d,
                    to: -28.0 * d,
                    range: 0.1,
                },
                Occlusion {
                    from: 28.0 * d,
                    to: 34.0 * d,
                    range: 0.1,
                },
            ],
            beam_warp: 0.0,
        }
    }
}

impl Sensor for RangeFinder {
    fn len(&self) -> usize {
        self.rays
    }

    fn wraps(&self) -> bool {
        self.is_full_circle()
    }

    fn range(&self) -> [f32; 2] {
        [self.min_range, self.max_range]
    }

    fn domain(&self) -> dds::domain::Domain {
        dds::domain::Domain::new_1d(self.rays, self.is_full_circle())
    }

    fn observe(&self, world: &World, robot: &Pose, rng: &mut SimRng, out: &mut Vec<f32>) {
        let (s, c) = (robot.theta.sin() as f32, robot.theta.cos() as f32);
        let [mx, my, mt] = self.mount;
        let origin = [
            robot.x as f32 + c * mx - s * my,
            robot.y as f32 + s * mx + c * my,
        ];
        let heading = robot.theta as f32 + mt;
        let noise = Normal::new(0.0f32, self.noise_std.max(0.0)).expect("finite std");
        out.clear();
        for i in 0..self.rays {
            let a = self.ray_angle(i);
            if let Some(o) = self.occlusions.iter().find(|o| a >= o.from && a <= o.to) {
                out.push(o.range);
                continue;
            }
            let dir = [(heading + a).cos(), (heading + a).sin()];
            let r = world
                .cast(origin, dir, self.max_range)
                .unwrap_or(self.max_range);
            let r = if self.noise_std > 0.0 {
                r + noise.sample(rng)
            } else {
                r
            };
            out.push(r.clamp(self.min_range, self.max_range));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::WorldParams;
    use rand::SeedableRng;

    #[test]
    fn reads_walls_and_occlusions() {
        let p = WorldParams {
            arena: [10.0, 10.0],
            obstacles: 0,
            ..WorldParams::default()
        };
        let w = World::generate(&p, 0);
        let mut rf = RangeFinder::hokuyo(270);
        rf.noise_std = 0.0;
        let pose = Pose {
            x: 5.0,
            y: 5.0,
            theta: 0.0,
        };
        let mut out = vec![];
        rf.observe(&w, &pose, &mut SimRng::seed_from_u64(0), &mut out);
        assert_eq!(out.len(), 270);
        // ray 135 points at +0.5°: wall at 5 m
        assert!((out[135] - 5.0).abs() < 0.01);
        // a warped fan keeps its ends and its order, and is denser ahead
        let mut warped = rf.clone();
        warped.beam_warp = -0.5;
        let a: Vec<f32> = (0..270).map(|i| warped.ray_angle(i)).collect();
        assert!(a.windows(2).all(|w| w[1] > w[0]));
        assert!((a[0] - rf.ray_angle(0)).abs() < 0.01);
        assert!((a[269] - rf.ray_angle(269)).abs() < 0.01);
        let mid = a[136] - a[134];
        let end = a[2] - a[0];
        assert!(mid < 0.6 * end, "{mid} {end}");
        // ray at +30°: antenna
        let i = (0..270)
            .find(|&i| (rf.ray_angle(i).to_degrees() - 30.5).abs() < 0.01)
            .unwrap();
        assert_eq!(out[i], 0.1);
        // beyond max range reads max range: shift the robot to a corner
        let pose = Pose {
            x: 0.5,
            y: 0.5,
            theta: std::f64::consts::FRAC_PI_4,
        };
        rf.observe(&w, &pose, &mut SimRng::seed_from_u64(0), &mut out);
        assert_eq!(out[135], 8.0);
    }
    /// The pull-back sign end to end, sensor to learner. Rays go
    /// counter-clockwise (pinned with a scene that is not left-right
    /// symmetric: one box on the robot's left), and a counter-clockwise
    /// turn by `k` ray spacings makes `y1[i] = y0[i + k]`, which the learner
    /// finds as the pull-back `φ(i) = i + k (mod n)` on every ray, across
    /// the 0/360° seam too. A flipped sign in the sensor (clockwise rays)
    /// or in the learner (a push-forward) learns `i − k`.
    #[test]
    fn rays_go_counter_clockwise_and_a_left_turn_learns_a_shift_up() {
        use dds::estimator::DdsEstimator;
        use dds::estimator::SearchWindow;
        use std::f64::consts::PI;
        let square = |cx: f32, cy: f32, h: f32| crate::world::Obstacle {
            parts: vec![vec![
                [cx - h, cy - h],
                [cx + h, cy - h],
                [cx + h, cy + h],
                [cx - h, cy + h],
            ]],
            nonconvex: false,
            center: [cx, cy],
            radius: h * 1.5,
        };
        let params = WorldParams {
            arena: [10.0, 8.0],
            obstacles: 1,
            ..WorldParams::default()
        };
        // a box 1.5 m to the left of a robot at (5, 4) facing +x; the walls
        // are 4 m away on both sides
        let w = World::from_obstacles(params.clone(), vec![square(5.0, 5.5, 0.25)]);
        let n = 360;
        let mut rf = RangeFinder::full_circle(n);
        rf.noise_std = 0.0;
        let mut rng = SimRng::seed_from_u64(0);
        let mut y = vec![];
        let pose = |x: f64, y: f64, theta: f64| Pose { x, y, theta };
        rf.observe(&w, &pose(5.0, 4.0, 0.0), &mut rng, &mut y);
        // ray i points at -180° + (i + ½)°: ray 270 at +90.5° (left), ray 90 at -89.5°
        assert!((rf.ray_angle(270).to_degrees() - 90.5).abs() < 1e-3);
        assert!((y[270] - 1.25).abs() < 0.02, "left: the box, {}", y[270]);
        assert!((y[90] - 4.0).abs() < 0.02, "right: the wall, {}", y[90]);
        // a left (counter-clockwise) turn of k = 5 rays, from poses in a
        // cluttered world: the pull-back is i + 5, across the seam too
        let k = 5;
        let w = World::generate(
            &WorldParams {
                obstacles: 12,
                ..params
            },
            3,
        );
        let d = rf.domain();
        assert!(d.cols.wraps);
        let mut est = DdsEstimator::new(d, SearchWindow { rows: 0, cols: 8 }, 1).unwrap();
        let (mut y0, mut y1) = (vec![], vec![]);
        for j in 0..40 {
            let (x, yy, th) = (1.0 + 0.2 * j as f64, 1.0 + 0.15 * j as f64, 0.7 * j as f64);
            rf.observe(&w, &pose(x, yy, th), &mut rng, &mut y0);
            rf.observe(
                &w,
                &pose(x, yy, th + k as f64 * PI / 180.0),
                &mut rng,
                &mut y1,
            );
            for i in 0..n {
                let want = y0[(i + k) % n];
                assert!((y1[i] - want).abs() < 1e-3, "y1[{i}] = y0[{i} + {k}]");
            }
            est.update(0, &y0, &y1);
        }
        let phi = est.estimate(0).unwrap();
        let want: Vec<u32> = (0..n).map(|i| ((i + k) % n) as u32).collect();
        assert_eq!(phi.map(), &want[..], "the pull-back of a left turn");
        assert_eq!(&phi.map()[n - k..], &[0, 1, 2, 3, 4][..], "across the seam");

        // through the population code (rows = groups of 4 rays, wrapping):
        // a left turn of 8 rays is the row shift φ(r, c) = (r + 2 mod 90, c)
        let code = dds::popcode::PopCode {
            readings: n,
            rows: 90,
            cells: 32,
            lo: rf.min_range,
            hi: rf.max_range,
            sigma: 0.25,
            wraps: true,
            centres: dds::popcode::Centres::Uniform,
        };
        let d = code.domain();
        let mut est = DdsEstimator::new(d, SearchWindow { rows: 3, cols: 2 }, 1).unwrap();
        let (mut c0, mut c1) = (vec![], vec![]);
        let mut active = vec![false; d.len()];
        for j in 0..40 {
            let (x, yy, th) = (1.0 + 0.2 * j as f64, 1.0 + 0.15 * j as f64, 0.7 * j as f64);
            rf.observe(&w, &pose(x, yy, th), &mut rng, &mut y0);
            rf.observe(&w, &pose(x, yy, th + 8.0 * PI / 180.0), &mut rng, &mut y1);
            code.encode(&y0, &mut c0);
            code.encode(&y1, &mut c1);
            for (a, v) in active.iter_mut().zip(&c1) {
                *a |= *v > 1e-3;
            }
            est.update(0, &c0, &c1);
        }
        let phi = est.estimate(0).unwrap();
        let cells = code.cells;
        let mut right = 0;
        let mut seam_rows = [0usize; 4];
        for i in (0..d.len()).filter(|&i| active[i]) {
            let (r, c) = (i / cells, i % cells);
            let want = ((r + 2) % 90) * cells + c;
            if phi.map()[i] as usize == want {
                right += 1;
                if let Some(s) = [88, 89, 0, 1].iter().position(|&x| x == r) {
                    seam_rows[s] += 1;
                }
            }
        }
        let total = active.iter().filter(|a| **a).count();
        assert!(
            total > 500 && right as f64 >= 0.99 * total as f64,
            "{right} of {total}"
        );
        assert!(
            seam_rows.iter().all(|&m| m >= 3),
            "rows 88, 89, 0, 1 shift by +2: {seam_rows:?}"
        );
    }
}
