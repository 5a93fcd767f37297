//! Learner throughput measurement behind `diffeolab bench learn`.
//!
//! Synthetic frames with a known shift on an H×W torus are fed to the
//! learner; the result is checked (every cell must recover the shift), and
//! the rates are reported beside the measured peak of the inner kernel on
//! cache-resident data, the machine's arithmetic limit for this loop.

use crate::diffeo::Diffeo;
use crate::domain::Domain;
use crate::estimator::{BYTES_PER_CELL_PER_WINDOW_CELL, DdsEstimator, SearchWindow, kernel_path};
use std::time::Instant;

/// What to measure.
#[derive(Clone, Debug)]
pub struct LearnBench {
    /// Domain rows.
    pub height: usize,
    /// Domain columns.
    pub width: usize,
    /// Window side (odd).
    pub window: usize,
    /// Frames to feed.
    pub frames: usize,
}

/// What was measured.
#[derive(Clone, Debug)]
pub struct LearnBenchResult {
    /// The setup.
    pub setup: LearnBench,
    /// Worker threads used.
    pub threads: usize,
    /// Tuples per second through `update` (including the final flush).
    pub frames_per_s: f64,
    /// Cell × window-cell pairs per second (absolute-difference-accumulates).
    pub pairs_per_s: f64,
    /// Peak of the same inner loop on cache-resident data, per core.
    pub kernel_peak_per_core: f64,
    /// Estimator memory, bytes.
    pub memory_bytes: usize,
    /// Whether the known shift was recovered on every cell.
    pub check_ok: bool,
}

impl std::fmt::Display for LearnBenchResult {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let s = &self.setup;
        let limit = self.kernel_peak_per_core * self.threads as f64;
        write!(
            f,
            "bench learn height={} width={} window={} frames={} threads={} kernel={} frames_per_s={:.1} pairs_per_s={:.3e} pairs_per_s_per_core={:.3e} kernel_peak_per_core={:.3e} fraction_of_peak={:.2} memory_bytes={} bytes_per_cell_per_window_cell={} check={}",
            s.height,
            s.width,
            s.window,
            s.frames,
            self.threads,
            kernel_path(),
            self.frames_per_s,
            self.pairs_per_s,
            self.pairs_per_s / self.threads as f64,
            self.kernel_peak_per_core,
            self.pairs_per_s / limit,
            self.memory_bytes,
            BYTES_PER_CELL_PER_WINDOW_CELL,
            if self.check_ok { "ok" } else { "FAILED" }
        )
    }
}

/// Why a benchmark cannot run.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// Bad size.
    #[error("--{flag} {value}: {message}")]
    Invalid {
        /// Flag name.
        flag: &'static str,
        /// Value given.
        value: usize,
        /// What would be valid.
        message: String,
    },
}

/// The peak rate of the inner loop on L1-resident data, one thread.
pub fn kernel_peak() -> f64 {
    let n = 1024;
    let b: Vec<f32> = (0..n).map(|i| (i % 7) as f32).collect();
    let c: Vec<f32> = (0..n).map(|i| (i % 5) as f32).collect();
    let mut a = vec![0.0f32; n];
    let mut reps = 1usize;
    loop {
        let t = Instant::now();
        for _ in 0..reps {
            crate::estimator::abs_diff_acc(&mut a, &b, &c);
            std::hint::black_box(&mut a);
        }
        let dt = t.elapsed().as_secs_f64();
        if dt > 0.2 {
            return (reps * n) as f64 / dt;
        }
        reps *= 2;
    }
}

/// Run the learner benchmark on the current rayon pool.
pub fn learn(b: &LearnBench) -> Result<LearnBenchResult, BenchError> {
    if b.window % 2 == 0 || b.window == 0 {
        return Err(BenchError::Invalid { flag: "window", value: b.window, message: "the window side must be odd (2r + 1)".into() });
    }
    for (flag, v) in [("height", b.height), ("width", b.width)] {
        if v < b.window {
            return Err(BenchError::Invalid { flag, value: v, message: format!("must be at least the window side ({})", b.window) });
        }
    }
    if b.frames == 0 {
        return Err(BenchError::Invalid { flag: "frames", value: 0, message: "need at least one frame".into() });
    }
    let d = Domain::new_2d(b.height, true, b.width, true);
    let r = b.window / 2;
    let w = SearchWindow { rows: r, cols: r };
    let shift = ((r as i32) / 2 + 1).min(r as i32);
    let truth = Diffeo::translation(d, shift, -(shift - 1).max(0));
    let pool = crate::synthetic::pairs(&truth, b.frames.min(16), 11);
    let mut est = DdsEstimator::new(d, w, 1).expect("window fits the domain");
    let t = Instant::now();
    for k in 0..b.frames {
        let (y0, y1) = &pool[k % pool.len()];
        est.update(0, y0, y1);
    }
    est.flush();
    let dt = t.elapsed().as_secs_f64();
    let phi = est.estimate(0).expect("tuples were fed");
    let frames_per_s = b.frames as f64 / dt;
    Ok(LearnBenchResult {
        setup: b.clone(),
        threads: rayon::current_num_threads(),
        frames_per_s,
        pairs_per_s: frames_per_s * d.len() as f64 * w.cells() as f64,
        kernel_peak_per_core: kernel_peak(),
        memory_bytes: est.memory_bytes(),
        check_ok: phi.map() == truth.map(),
    })
}
