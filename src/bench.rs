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

pub use crate::memory::format_gb;

/// Most frames per repetition of `bench learn`.
pub const MAX_LEARN_FRAMES: usize = 1_000_000;
/// Most repetitions of a benchmark.
pub const MAX_REPEAT: usize = 100;
/// Most cell × window-cell pairs one repetition of `bench learn` feeds
/// (frames × height × width × window²): about two minutes on one core.
pub const MAX_LEARN_PAIRS: f64 = 1e12;

/// Why a benchmark cannot run.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// The learner would not fit in memory.
    #[error(
        "--height {height} --width {width} --window {window}: the {images} learner would need {}; the limit is {limit}; use a smaller --height, --width or --window",
        format_gb(*needed)
    )]
    Memory {
        /// Domain rows.
        height: usize,
        /// Domain columns.
        width: usize,
        /// Window side.
        window: usize,
        /// "f32" or "u8".
        images: &'static str,
        /// Bytes needed.
        needed: u64,
        /// Bytes allowed, and why.
        limit: crate::memory::Limit,
    },
    /// `DIFFEOLAB_MEMORY_LIMIT` is malformed.
    #[error("{0}")]
    Limit(String),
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
    check_sizes(b)?;
    let d = Domain::new_2d(b.height, true, b.width, true);
    let r = b.window / 2;
    let w = SearchWindow { rows: r, cols: r };
    check_memory(
        b,
        &d,
        &w,
        crate::memory::limit().map_err(BenchError::Limit)?,
    )?;
    check_work(b)?;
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

/// Refuse an even window and sizes below one or beyond the maxima
/// ([`MAX_LEARN_FRAMES`], [`MAX_REPEAT`]).
fn check_sizes(b: &LearnBench) -> Result<(), BenchError> {
    let invalid = |flag, value, message: String| BenchError::Invalid {
        flag,
        value,
        message,
    };
    if b.window % 2 == 0 || b.window == 0 {
        return Err(invalid(
            "window",
            b.window,
            "the window side must be odd (2r + 1)".into(),
        ));
    }
    for (flag, v) in [("height", b.height), ("width", b.width)] {
        if v < b.window {
            let m = format!("must be at least the window side ({})", b.window);
            return Err(invalid(flag, v, m));
        }
    }
    for (flag, v, max) in [
        ("repeat", b.repeat, MAX_REPEAT),
        ("frames", b.frames, MAX_LEARN_FRAMES),
    ] {
        if v == 0 || v > max {
            return Err(invalid(flag, v, format!("give 1 to {max}")));
        }
    }
    Ok(())
}

/// Refuse more work per repetition than [`MAX_LEARN_PAIRS`] (checked after
/// the memory, which is the first thing a huge domain exceeds).
fn check_work(b: &LearnBench) -> Result<(), BenchError> {
    let pairs = b.frames as f64 * b.height as f64 * b.width as f64 * (b.window as f64).powi(2);
    if pairs > MAX_LEARN_PAIRS {
        return Err(BenchError::Invalid {
            flag: "frames",
            value: b.frames,
            message: format!(
                "--frames × --height × --width × --window² = {pairs:.3e} cell × window-cell pairs per repetition; at most {MAX_LEARN_PAIRS:e}: fewer frames or a smaller domain"
            ),
        });
    }
    Ok(())
}

/// Refuse a setup whose learner and synthetic pairs would take more than
/// `limit` allows, before allocating anything.
fn check_memory(
    b: &LearnBench,
    d: &Domain,
    w: &SearchWindow,
    limit: crate::memory::Limit,
) -> Result<(), BenchError> {
    let (learner, value_bytes) = if b.u8 {
        (crate::estimator_u8::memory_bytes(d, w, 1), 1)
    } else {
        (crate::estimator::memory_bytes(d, w, 1), 4)
    };
    let pairs = (b.frames.min(16) as u64)
        .saturating_mul(2 * value_bytes)
        .saturating_mul(d.len() as u64);
    let needed = learner.saturating_add(pairs);
    if needed > limit.bytes {
        return Err(BenchError::Memory {
            height: b.height,
            width: b.width,
            window: b.window,
            images: if b.u8 { "u8" } else { "f32" },
            needed,
            limit,
        });
    }
    Ok(())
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn huge_learner_is_refused_before_allocating() {
        let b = LearnBench {
            height: 4000,
            width: 4000,
            window: 31,
            frames: 10,
            repeat: 1,
            u8: false,
        };
        let d = Domain::new_2d(4000, true, 4000, true);
        let w = SearchWindow { rows: 15, cols: 15 };
        let limit = crate::memory::Limit {
            bytes: 16 << 30,
            source: crate::memory::Source::Env,
        };
        let e = check_memory(&b, &d, &w, limit).unwrap_err().to_string();
        assert!(e.contains("--height 4000 --width 4000 --window 31"), "{e}");
        assert!(e.contains("f32 learner would need 71.0 GB"), "{e}");
        assert!(
            e.contains("the limit is 17.2 GB (DIFFEOLAB_MEMORY_LIMIT)"),
            "{e}"
        );
        let b8 = LearnBench { u8: true, ..b };
        let e = check_memory(&b8, &d, &w, limit).unwrap_err().to_string();
        assert!(e.contains("u8 learner would need"), "{e}");
        let small = LearnBench {
            height: 32,
            width: 32,
            window: 5,
            ..b
        };
        let d = Domain::new_2d(32, true, 32, true);
        let w = SearchWindow { rows: 2, cols: 2 };
        assert!(check_memory(&small, &d, &w, limit).is_ok());
    }

    #[test]
    fn estimates_match_the_learners() {
        for (d, r) in [
            (Domain::new_2d(9, true, 21, false), 2),
            (Domain::new_1d(37, true), 3),
        ] {
            let w = SearchWindow {
                rows: r.min(d.rows.len / 2),
                cols: r.min(d.cols.len / 2),
            };
            let f = DdsEstimator::new(d, w, 3).unwrap();
            assert_eq!(
                crate::estimator::memory_bytes(&d, &w, 3),
                f.memory_bytes() as u64
            );
            let u = crate::estimator_u8::DdsEstimatorU8::new(d, w, 3).unwrap();
            assert_eq!(
                crate::estimator_u8::memory_bytes(&d, &w, 3),
                u.memory_bytes() as u64
            );
        }
    }

    #[test]
    fn sizes_beyond_the_maxima_are_refused() {
        let b = LearnBench {
            height: 100,
            width: 100,
            window: 15,
            frames: 200,
            repeat: 3,
            u8: false,
        };
        assert!(check_sizes(&b).is_ok());
        let too_many = LearnBench {
            frames: MAX_LEARN_FRAMES + 1,
            ..b.clone()
        };
        let e = check_sizes(&too_many).unwrap_err().to_string();
        assert_eq!(
            e,
            format!("--frames {}: give 1 to 1000000", MAX_LEARN_FRAMES + 1)
        );
        let big = LearnBench {
            height: 2000,
            width: 2000,
            window: 31,
            frames: 1000,
            ..b
        };
        assert!(check_sizes(&big).is_ok());
        let e = check_work(&big).unwrap_err().to_string();
        assert!(e.contains("at most 1e12"), "{e}");
    }
}
