//! Simulator throughput behind `diffeolab bench sim`.
//!
//! Three rates on the default cluttered lab (10 m × 8 m, 28 obstacles) with
//! a 360° range-finder, all on the current rayon pool:
//! * `static_scans_per_s`: range-finder scans alone at random free poses,
//!   one scan per task (the baseline the other rates are divided by);
//! * `sim_frames_per_s`: whole simulator frames (policy, physics, scan),
//!   one simulator per worker thread, for the static world;
//! * `sim_movers_frames_per_s`: the same with `movers` pedestrians;
//! * `camera_2d_frames_per_s`: 64 × 48 camera-2d images alone at the same
//!   poses, one image per task.

use crate::dynamics::{Pose, Unicycle};
use crate::policy::{Policy, RandomHold};
use crate::sensor::{Appearance, Camera2d, Camera2dParams, RangeFinder, Sensor, SimRng};
use crate::sim::{SimSetup, Simulator, derive_seed, purpose};
use crate::world::{World, WorldParams};
use rand::SeedableRng;
use rayon::prelude::*;
use std::time::Instant;

/// What to measure.
#[derive(Clone, Debug)]
pub struct SimBench {
    /// Rays of the range-finder.
    pub rays: usize,
    /// Scans (static casting) and frames per simulator per repetition.
    pub frames: usize,
    /// Pedestrians in the moving world.
    pub movers: usize,
    /// Repetitions; the best is reported.
    pub repeat: usize,
}

/// What was measured.
#[derive(Clone, Debug)]
pub struct SimBenchResult {
    /// The setup.
    pub setup: SimBench,
    /// Worker threads.
    pub threads: usize,
    /// Range-finder scans per second, casting only.
    pub static_scans_per_s: f64,
    /// Simulator frames per second, static world.
    pub sim_frames_per_s: f64,
    /// Simulator frames per second with `movers` pedestrians.
    pub sim_movers_frames_per_s: f64,
    /// Camera-2d images (64 × 48) per second, rendering only.
    pub camera_2d_frames_per_s: f64,
}

impl std::fmt::Display for SimBenchResult {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let s = &self.setup;
        write!(
            f,
            "bench sim rays={} frames={} movers={} repeat={} threads={} static_scans_per_s={:.1} sim_frames_per_s={:.1} sim_movers_frames_per_s={:.1} camera_2d_frames_per_s={:.1} sim_over_static={:.3} movers_over_static={:.3} camera_2d_over_static={:.3}",
            s.rays,
            s.frames,
            s.movers,
            s.repeat,
            self.threads,
            self.static_scans_per_s,
            self.sim_frames_per_s,
            self.sim_movers_frames_per_s,
            self.camera_2d_frames_per_s,
            self.sim_frames_per_s / self.static_scans_per_s,
            self.sim_movers_frames_per_s / self.static_scans_per_s,
            self.camera_2d_frames_per_s / self.static_scans_per_s,
        )
    }
}

/// Most rays of the benchmark's range-finder (as a scenario's sensor).
pub const MAX_RAYS: usize = 100_000;
/// Most scans and frames per repetition.
pub const MAX_FRAMES: usize = 1_000_000;
/// Most pedestrians (as a scenario's `world.movers`).
pub const MAX_MOVERS: usize = 200;
/// Most ray casts per repetition (rays × frames): a few minutes.
pub const MAX_CASTS: f64 = 1e9;

/// Why the simulator benchmark cannot run.
#[derive(Debug, thiserror::Error)]
pub enum SimBenchError {
    /// A count is zero.
    #[error("--{0} 0: give at least 1")]
    Zero(&'static str),
    /// A size beyond its maximum.
    #[error("--{flag} {value}: {message}")]
    TooLarge {
        /// Flag name.
        flag: &'static str,
        /// Value given.
        value: usize,
        /// The maximum and why.
        message: String,
    },
    /// The bench world has no free start.
    #[error("{0}")]
    Sim(#[from] crate::sim::SimError),
}

/// Refuse zero counts and sizes beyond the maxima ([`MAX_RAYS`],
/// [`MAX_FRAMES`], [`MAX_MOVERS`], [`crate::bench::MAX_REPEAT`],
/// [`MAX_CASTS`]), before anything is built.
fn check_sizes(b: &SimBench) -> Result<(), SimBenchError> {
    for (flag, v) in [("rays", b.rays), ("frames", b.frames), ("repeat", b.repeat)] {
        if v == 0 {
            return Err(SimBenchError::Zero(flag));
        }
    }
    let too_large = |flag, value, message| SimBenchError::TooLarge {
        flag,
        value,
        message,
    };
    for (flag, v, max) in [
        ("rays", b.rays, MAX_RAYS),
        ("frames", b.frames, MAX_FRAMES),
        ("movers", b.movers, MAX_MOVERS),
        ("repeat", b.repeat, crate::bench::MAX_REPEAT),
    ] {
        if v > max {
            return Err(too_large(flag, v, format!("at most {max}")));
        }
    }
    let casts = b.rays as f64 * b.frames as f64;
    if casts > MAX_CASTS {
        return Err(too_large(
            "frames",
            b.frames,
            format!(
                "--rays {} × --frames {} = {casts:.3e} ray casts per repetition; at most {MAX_CASTS:e}: fewer frames or rays",
                b.rays, b.frames
            ),
        ));
    }
    Ok(())
}

fn bench_world(movers: usize) -> World {
    let params = WorldParams {
        movers,
        ..WorldParams::default()
    };
    World::generate(&params, derive_seed(1, purpose::WORLD))
}

fn simulator(world: World, rays: usize, seed: u64) -> Result<Simulator, SimBenchError> {
    Ok(Simulator::new(SimSetup {
        world,
        dynamics: Box::new(Unicycle {
            max_linear: 0.3,
            max_angular: 0.4,
        }),
        radius: 0.2,
        alphabet: vec![[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0], [0.0, 0.0]],
        sensor: Box::new(RangeFinder::full_circle(rays)),
        policy: Policy::RandomHold(RandomHold {
            n_commands: 5,
            min_frames: 20,
            max_frames: 60,
        }),
        dt: 0.05,
        steps_per_frame: 2,
        seed,
        start: None,
    })?)
}

fn best(repeat: usize, mut f: impl FnMut() -> f64) -> f64 {
    (0..repeat).map(|_| f()).fold(0.0, f64::max)
}

/// Run the simulator benchmark on the current rayon pool.
pub fn sim(b: &SimBench) -> Result<SimBenchResult, SimBenchError> {
    check_sizes(b)?;
    let threads = rayon::current_num_threads();
    let world = bench_world(0);
    let rf = RangeFinder::full_circle(b.rays);
    let poses: Vec<Pose> = (0..b.frames.min(4096))
        .filter_map(|k| {
            let p = world.free_point(0.3, derive_seed(k as u64, purpose::START))?;
            Some(Pose {
                x: p[0] as f64,
                y: p[1] as f64,
                theta: k as f64 * 0.37,
            })
        })
        .collect();
    let rate = |sensor: &dyn Sensor| {
        best(b.repeat, || {
            let t = Instant::now();
            (0..b.frames).into_par_iter().for_each(|k| {
                let mut rng = SimRng::seed_from_u64(k as u64);
                let mut out = Vec::with_capacity(sensor.len());
                sensor.observe(&world, &poses[k % poses.len()], &mut rng, &mut out);
                std::hint::black_box(&out);
            });
            b.frames as f64 / t.elapsed().as_secs_f64()
        })
    };
    let static_scans_per_s = rate(&rf);
    let camera = Camera2d::new(
        Camera2dParams {
            fov: 70f32.to_radians(),
            width: 64,
            height: 48,
            mount_height: 0.5,
            max_range: 30.0,
            noise_std: 0.01,
            mount: [0.0; 3],
        },
        &world,
        std::sync::Arc::new(Appearance::generate(
            world.surfaces(),
            world.params().arena,
            0,
            5,
        )),
        6,
    );
    let camera_2d_frames_per_s = rate(&camera);
    let frames = |movers: usize| -> Result<f64, SimBenchError> {
        let mut sims: Vec<Simulator> = (0..threads)
            .map(|k| simulator(bench_world(movers), b.rays, k as u64 + 1))
            .collect::<Result<_, _>>()?;
        Ok(best(b.repeat, || {
            let t = Instant::now();
            sims.par_iter_mut().for_each(|s| {
                for _ in 0..b.frames / threads.max(1) {
                    std::hint::black_box(s.next_frame());
                }
            });
            (b.frames / threads.max(1) * threads) as f64 / t.elapsed().as_secs_f64()
        }))
    };
    Ok(SimBenchResult {
        setup: b.clone(),
        threads,
        static_scans_per_s,
        sim_frames_per_s: frames(0)?,
        sim_movers_frames_per_s: frames(b.movers)?,
        camera_2d_frames_per_s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_beyond_the_maxima_are_refused_before_building() {
        let b = SimBench {
            rays: 360,
            frames: 4000,
            movers: 10,
            repeat: 3,
        };
        assert!(check_sizes(&b).is_ok());
        let e = |b: SimBench| check_sizes(&b).unwrap_err().to_string();
        let rays = SimBench {
            rays: 100_000_000,
            ..b.clone()
        };
        assert_eq!(e(rays), "--rays 100000000: at most 100000");
        let frames = SimBench {
            frames: 1_000_000_000_000,
            ..b.clone()
        };
        assert_eq!(e(frames), "--frames 1000000000000: at most 1000000");
        let casts = SimBench {
            rays: 100_000,
            frames: 100_000,
            ..b.clone()
        };
        assert!(e(casts).contains("1.000e10 ray casts per repetition; at most 1e9"));
        assert_eq!(
            e(SimBench { repeat: 0, ..b }),
            "--repeat 0: give at least 1"
        );
    }
}
