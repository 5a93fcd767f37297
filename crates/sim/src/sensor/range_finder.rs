use super::{Sensor, SimRng};
use crate::dynamics::Pose;
use crate::world::World;
use rand::RngExt as _;
use rand_distr::{Distribution, Normal, StandardNormal};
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
/// small. Occluded rays read their occlusion's range.
///
/// # The reading model
/// Ray `i` is cast at its angle plus, with `angular_jitter_std` = `s_θ` >
/// 0, a Gaussian jitter of std `s_θ` (a spinning lidar's encoder and timing
/// error). A return at true range `ρ` reads `ρ + σ(ρ)·z`, `z` standard
/// normal, with `σ(ρ) = noise_std + noise_proportional · ρ` (a constant part
/// and one proportional to the range, as datasheets state accuracy), clamped
/// to `[min_range, max_range]`. With probability `dropout` a ray returns
/// nothing at all (dark or specular surfaces, grazing angles). What "nothing"
/// reads is [`NoReturn`]: `max_range` (the model of the paper's simulations
/// and the default), or *invalid* (`NaN`), as real logs mark it — the MIT
/// log's 81.91 m, BreezySLAM's 0 — and then a true range below `min_range`
/// is invalid too (too close to measure). The population code gives an
/// invalid reading no activation, exactly as for a real log. Each random
/// draw happens only when its parameter is on, so a sensor without jitter,
/// proportional noise or dropouts draws the same stream as before they
/// existed.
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
    /// The part of the noise std proportional to the range (σ = noise_std
    /// + noise_proportional · ρ), dimensionless.
    pub noise_proportional: f32,
    /// Probability that a ray returns nothing, in [0, 1).
    pub dropout: f32,
    /// What a ray without a return reads.
    pub no_return: NoReturn,
    /// Standard deviation of the angular jitter of each ray, radians.
    pub angular_jitter_std: f32,
}

/// What a ray without a return (nothing within `max_range`, or a dropout)
/// reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum NoReturn {
    /// `max_range`, and a return closer than `min_range` reads `min_range`
    /// (the paper's simulated sensor).
    MaxRange,
    /// `NaN`, as in real logs; a return closer than `min_range` is invalid
    /// too.
    Invalid,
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
            noise_proportional: 0.0,
            dropout: 0.0,
            no_return: NoReturn::MaxRange,
            angular_jitter_std: 0.0,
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
            noise_proportional: 0.0,
            dropout: 0.0,
            no_return: NoReturn::MaxRange,
            angular_jitter_std: 0.0,
        }
    }

    /// A cheap 360° spinning lidar after the Slamtec RPLIDAR A1M8 datasheet
    /// (Slamtec, "RPLIDAR A1 Low Cost 360 Degree Laser Range Scanner —
    /// Introduction and Datasheet", rev. 1.0): range 0.15–12 m, angular
    /// resolution ≤ 1° (360 rays), distance resolution < 1 % of the range
    /// (σ = 1 % · ρ here), scan rate 5.5 Hz typical, up to 10 Hz. Not in the
    /// datasheet, assumed: 3 % dropouts (dark and specular surfaces) and a
    /// 0.2° angular jitter (a belt-driven head); no return is invalid, as the
    /// driver reports it (distance 0).
    pub fn cheap_360() -> Self {
        RangeFinder {
            min_range: 0.15,
            max_range: 12.0,
            noise_std: 0.0,
            noise_proportional: 0.01,
            dropout: 0.03,
            no_return: NoReturn::Invalid,
            angular_jitter_std: 0.2f32.to_radians(),
            ..RangeFinder::full_circle(360)
        }
    }

    /// The SICK LMS 200 (SICK AG, "LMS200/211/221/291 Laser Measurement
    /// Systems, Technical Description", 2006): 180° at 0.5° (the MIT CSAIL
    /// log has 361 beams; 360 here so that 90 population-code rows divide
    /// them), statistical error 5 mm (1σ) and systematic error ±15 mm in
    /// mm mode, whose range ends at 8.191 m (the log's cm mode ends at
    /// 81.91 m, its no-return mark). σ = 1 cm here (the two errors
    /// together); no dropouts (a 10 %-reflectivity target is seen to 30 m);
    /// no return is invalid. The near limit is not specified: 0.05 m.
    pub fn sick_lms200() -> Self {
        RangeFinder {
            fov: std::f32::consts::PI,
            min_range: 0.05,
            max_range: 8.191,
            noise_std: 0.01,
            no_return: NoReturn::Invalid,
            ..RangeFinder::full_circle(360)
        }
    }

    /// The Hokuyo URG-04LX of BreezySLAM's logs (Hokuyo, "Scanning Laser
    /// Range Finder URG-04LX Specifications", C-42-3320A): 240° in 682
    /// steps of 0.36° (720 rays here, 0.33°, so that 90 rows divide them),
    /// detection 20–5600 mm, guaranteed 60–4095 mm, accuracy ±10 mm to 1 m
    /// and ±1 % of the range beyond (σ = 1 cm + 1 % · ρ here, the accuracy
    /// taken as 1σ), 100 ms per scan (10 Hz). Assumed: 1 % dropouts; no
    /// return is invalid (BreezySLAM logs write 0).
    pub fn hokuyo_urg04lx() -> Self {
        RangeFinder {
            fov: 240f32.to_radians(),
            min_range: 0.06,
            max_range: 5.6,
            noise_std: 0.01,
            noise_proportional: 0.01,
            dropout: 0.01,
            no_return: NoReturn::Invalid,
            ..RangeFinder::full_circle(720)
        }
    }

    /// The reading of a ray whose cast found `hit` (`None`: no return
    /// within `max_range`); see the type's docs. `noise` is N(0,
    /// `noise_std`).
    fn reading(&self, hit: Option<f32>, noise: &Normal<f32>, rng: &mut SimRng) -> f32 {
        let nothing = match self.no_return {
            NoReturn::MaxRange => self.max_range,
            NoReturn::Invalid => f32::NAN,
        };
        if self.dropout > 0.0 && rng.random::<f32>() < self.dropout {
            return nothing;
        }
        let Some(r) = hit else {
            return match self.no_return {
                // the paper's model: noise on the max-range reading, clamped
                NoReturn::MaxRange => self.noisy(self.max_range, noise, rng),
                NoReturn::Invalid => nothing,
            };
        };
        if self.no_return == NoReturn::Invalid && r < self.min_range {
            return nothing;
        }
        self.noisy(r, noise, rng)
    }

    /// `r` with the range noise σ(r), clamped to `[min_range, max_range]`.
    fn noisy(&self, r: f32, noise: &Normal<f32>, rng: &mut SimRng) -> f32 {
        let r = if self.noise_proportional > 0.0 {
            let z: f32 = StandardNormal.sample(rng);
            r + (self.noise_std + self.noise_proportional * r) * z
        } else if self.noise_std > 0.0 {
            r + noise.sample(rng)
        } else {
            r
        };
        r.clamp(self.min_range, self.max_range)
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
            let a = if self.angular_jitter_std > 0.0 {
                let z: f32 = StandardNormal.sample(rng);
                a + self.angular_jitter_std * z
            } else {
                a
            };
            let dir = [(heading + a).cos(), (heading + a).sin()];
            let hit = world.cast(origin, dir, self.max_range);
            out.push(self.reading(hit, &noise, rng));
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
    /// The reading model: no return and dropouts are NaN when invalid,
    /// `max_range` otherwise; proportional noise grows with the range; a
    /// return closer than `min_range` is invalid; jitter moves the rays.
    #[test]
    fn invalid_no_returns_dropouts_and_proportional_noise() {
        let p = WorldParams {
            arena: [10.0, 10.0],
            obstacles: 0,
            ..WorldParams::default()
        };
        let w = World::generate(&p, 0);
        let corner = Pose {
            x: 0.5,
            y: 0.5,
            theta: std::f64::consts::FRAC_PI_4,
        };
        let mut rng = SimRng::seed_from_u64(1);
        let mut out = vec![];
        let mut rf = RangeFinder::full_circle(360);
        rf.noise_std = 0.0;
        // ray 180 points along the diagonal: 12.7 m to the far corner
        rf.observe(&w, &corner, &mut rng, &mut out);
        assert_eq!(out[180], 8.0, "max-range model");
        rf.no_return = NoReturn::Invalid;
        rf.observe(&w, &corner, &mut rng, &mut out);
        assert!(out[180].is_nan(), "no return is invalid");
        // ray 0 points back at the corner: 0.71 m, a return
        assert!((out[0] - 0.5f32.hypot(0.5)).abs() < 0.01, "{}", out[0]);
        rf.min_range = 1.0;
        rf.observe(&w, &corner, &mut rng, &mut out);
        let near = (0..360).filter(|&i| out[i].is_nan()).count();
        assert!(near > 180, "returns under 1 m are invalid too: {near}");
        // dropouts: about the given fraction of valid rays, NaN
        let centre = Pose {
            x: 5.0,
            y: 5.0,
            theta: 0.0,
        };
        rf.min_range = 0.05;
        rf.dropout = 0.25;
        let mut lost = 0;
        for _ in 0..40 {
            rf.observe(&w, &centre, &mut rng, &mut out);
            lost += out.iter().filter(|r| r.is_nan()).count();
        }
        let f = lost as f64 / (40.0 * 360.0);
        assert!((f - 0.25).abs() < 0.02, "{f}");
        // proportional noise: σ = b·ρ, measured at two ranges
        rf.dropout = 0.0;
        rf.noise_proportional = 0.02;
        let (mut near, mut far) = (vec![], vec![]);
        for _ in 0..200 {
            rf.observe(&w, &centre, &mut rng, &mut out);
            far.push(out[180] as f64 - 5.0); // 5 m ahead
        }
        let off = Pose {
            x: 9.0,
            y: 5.0,
            theta: 0.0,
        };
        for _ in 0..200 {
            rf.observe(&w, &off, &mut rng, &mut out);
            near.push(out[180] as f64 - 1.0); // 1 m ahead
        }
        let sd = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
        assert!((sd(&far) - 0.1).abs() < 0.02, "{}", sd(&far));
        assert!((sd(&near) - 0.02).abs() < 0.005, "{}", sd(&near));
        // angular jitter: the same pose reads differently near a corner
        rf.noise_proportional = 0.0;
        rf.angular_jitter_std = 2f32.to_radians();
        let mut a = vec![];
        rf.observe(&w, &corner, &mut rng, &mut a);
        rf.observe(&w, &corner, &mut rng, &mut out);
        assert!(
            a.iter()
                .zip(&out)
                .any(|(x, y)| x.is_finite() && (x - y).abs() > 1e-3)
        );
    }

    #[test]
    fn presets_follow_their_datasheets() {
        let c = RangeFinder::cheap_360();
        assert_eq!((c.min_range, c.max_range, c.rays), (0.15, 12.0, 360));
        assert!(c.is_full_circle() && c.no_return == NoReturn::Invalid);
        let s = RangeFinder::sick_lms200();
        assert!((s.fov.to_degrees() - 180.0).abs() < 1e-3 && s.max_range == 8.191);
        let h = RangeFinder::hokuyo_urg04lx();
        assert!((h.fov.to_degrees() - 240.0).abs() < 1e-3 && h.max_range == 5.6);
        assert!(!h.is_full_circle() && h.rays % 90 == 0 && s.rays % 90 == 0);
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
