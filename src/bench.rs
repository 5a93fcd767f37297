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
    /// Frames to feed per repetition.
    pub frames: usize,
    /// Repetitions; the best is reported (and the median).
    pub repeat: usize,
    /// 8-bit images through the exact 8-bit learner
    /// ([`crate::estimator_u8`]) instead of f32 images.
    pub u8: bool,
}

/// What was measured.
#[derive(Clone, Debug)]
pub struct LearnBenchResult {
    /// The setup.
    pub setup: LearnBench,
    /// Worker threads used.
    pub threads: usize,
    /// Tuples per second through `update` (including the final flush),
    /// best repetition.
    pub frames_per_s: f64,
    /// The median repetition.
    pub frames_per_s_median: f64,
    /// Cell × window-cell pairs per second (absolute-difference-accumulates).
    pub pairs_per_s: f64,
    /// Peak of the same inner loop on cache-resident data, per core.
    pub kernel_peak_per_core: f64,
    /// Estimator memory, bytes.
    pub memory_bytes: usize,
    /// Whether the known shift was recovered on every cell.
    pub check_ok: bool,
    /// The accumulation kernel used.
    pub kernel: &'static str,
}

impl std::fmt::Display for LearnBenchResult {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let s = &self.setup;
        let limit = self.kernel_peak_per_core * self.threads as f64;
        write!(
            f,
            "bench learn height={} width={} window={} frames={} repeat={} images={} threads={} kernel={} frames_per_s={:.1} frames_per_s_median={:.1} pairs_per_s={:.3e} pairs_per_s_per_core={:.3e} kernel_peak_per_core={:.3e} fraction_of_peak={:.2} memory_bytes={} bytes_per_cell_per_window_cell={} check={}",
            s.height,
            s.width,
            s.window,
            s.frames,
            s.repeat,
            if s.u8 { "u8" } else { "f32" },
            self.threads,
            self.kernel,
            self.frames_per_s,
            self.frames_per_s_median,
            self.pairs_per_s,
            self.pairs_per_s / self.threads as f64,
            self.kernel_peak_per_core,
            self.pairs_per_s / limit,
            self.memory_bytes,
            if s.u8 {
                crate::estimator_u8::BYTES_PER_CELL_PER_WINDOW_CELL
            } else {
                BYTES_PER_CELL_PER_WINDOW_CELL
            },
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

/// Run the learner benchmark on the current rayon pool.
pub fn learn(b: &LearnBench) -> Result<LearnBenchResult, BenchError> {
    if b.window % 2 == 0 || b.window == 0 {
        return Err(BenchError::Invalid {
            flag: "window",
            value: b.window,
            message: "the window side must be odd (2r + 1)".into(),
        });
    }
    for (flag, v) in [("height", b.height), ("width", b.width)] {
        if v < b.window {
            return Err(BenchError::Invalid {
                flag,
                value: v,
                message: format!("must be at least the window side ({})", b.window),
            });
        }
    }
    if b.repeat == 0 {
        return Err(BenchError::Invalid {
            flag: "repeat",
            value: 0,
            message: "need at least one repetition".into(),
        });
    }
    if b.frames == 0 {
        return Err(BenchError::Invalid {
            flag: "frames",
            value: 0,
            message: "need at least one frame".into(),
        });
    }
    let d = Domain::new_2d(b.height, true, b.width, true);
    let r = b.window / 2;
    let w = SearchWindow { rows: r, cols: r };
    let shift = ((r as i32) / 2 + 1).min(r as i32);
    let truth = Diffeo::translation(d, shift, -(shift - 1).max(0));
    let threads = rayon::current_num_threads();
    let result =
        |(best, median): (f64, f64), phi: Diffeo, memory_bytes, peak, kernel| LearnBenchResult {
            setup: b.clone(),
            threads,
            frames_per_s: best,
            frames_per_s_median: median,
            pairs_per_s: best * d.len() as f64 * w.cells() as f64,
            kernel_peak_per_core: peak,
            memory_bytes,
            check_ok: phi.map() == truth.map(),
            kernel,
        };
    if b.u8 {
        use crate::estimator_u8::{DdsEstimatorU8, kernel_peak_pairs_per_s};
        let pool = crate::synthetic::pairs_u8(&truth, b.frames.min(16), 11);
        let mut est = DdsEstimatorU8::new(d, w, 1).expect("window fits the domain");
        let rates = measure(
            b,
            &mut est,
            &pool,
            |e, y0, y1| e.update(0, y0, y1),
            |e| e.flush(),
        );
        let phi = est.estimate(0).expect("tuples were fed");
        let kernel = est.kernel_path();
        return Ok(result(
            rates,
            phi,
            est.memory_bytes(),
            kernel_peak_pairs_per_s(),
            kernel,
        ));
    }
    let pool = crate::synthetic::pairs(&truth, b.frames.min(16), 11);
    let mut est = DdsEstimator::new(d, w, 1).expect("window fits the domain");
    let rates = measure(
        b,
        &mut est,
        &pool,
        |e, y0, y1| e.update(0, y0, y1),
        |e| e.flush(),
    );
    let phi = est.estimate(0).expect("tuples were fed");
    Ok(result(
        rates,
        phi,
        est.memory_bytes(),
        crate::estimator::kernel_peak_pairs_per_s(),
        kernel_path(),
    ))
}

/// Feed `b.frames` tuples from `pool` and flush, `b.repeat` times: the
/// best and the median rate, tuples per second.
fn measure<E, P>(
    b: &LearnBench,
    est: &mut E,
    pool: &[(Vec<P>, Vec<P>)],
    update: impl Fn(&mut E, &[P], &[P]),
    flush: impl Fn(&mut E),
) -> (f64, f64) {
    let mut rates = Vec::new();
    for _ in 0..b.repeat {
        let t = Instant::now();
        for k in 0..b.frames {
            let (y0, y1) = &pool[k % pool.len()];
            update(est, y0, y1);
        }
        flush(est);
        rates.push(b.frames as f64 / t.elapsed().as_secs_f64());
    }
    rates.sort_by(f64::total_cmp);
    (rates[rates.len() - 1], rates[rates.len() / 2])
}
