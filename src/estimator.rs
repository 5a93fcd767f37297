//! The DDS learner (paper Section II-B, II-C): for each command and each
//! cell `i`, accumulate `E{|y_{k+1}[i] − y_k[i']|}` over a search window of
//! candidate source cells `i'` around `i`; `φ(i)` is the argmin and the
//! minimum cost is the uncertainty `Γ(i)`.
//!
//! Conventions (see [`crate::diffeo`]): φ is a pull-back,
//! `y_{k+1}[i] ≈ y_k[φ(i)]`, and larger Γ means less certain.
//!
//! # Layout and speed
//! Window offsets `(dr, dc)` are stored on a grid, `o = (dr + R)(2C + 1) +
//! (dc + C)`. The accumulator of a command is row-major outer: for each
//! domain row `r`, for each offset, a contiguous run over the columns —
//! `acc[(r · offsets + o) · cols + c]`. Tuples are buffered per command and
//! flushed in batches. A flush goes row by row (rayon over rows); within a
//! row, for each `dr` the accumulator rows of all `dc` (`(2C+1) · cols`
//! floats) stay in L1 while every buffered tuple's two source rows stream
//! past, and the innermost loop over columns is contiguous and vectorises
//! (AVX-512 or AVX2 chosen at run time). Every accumulator entry is summed
//! in tuple order by one thread, so the result is bitwise identical to the
//! plain algorithm whatever the thread count or batch size.
//!
//! Memory is [`BYTES_PER_CELL_PER_WINDOW_CELL`] (4) bytes per cell per
//! window cell per command for the accumulator, plus `2 · 4 · batch` bytes
//! per cell per command for the buffered tuples.
//!
//! Window borders are explicit: on a wrapping axis the window wraps; on a
//! bounded axis, candidate sources outside the domain are never chosen.
//! Ties are broken toward the smallest displacement, so cells that never
//! see any signal (all-zero cost) map to themselves.

use crate::diffeo::Diffeo;
use crate::domain::{Axis, Domain};
use rayon::prelude::*;

/// A search window: the largest displacement considered along each axis.
/// The window has `(2·rows + 1) × (2·cols + 1)` cells.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct SearchWindow {
    /// Largest displacement along the rows axis, in cells.
    pub rows: usize,
    /// Largest displacement along the columns axis, in cells.
    pub cols: usize,
}

impl SearchWindow {
    /// Number of candidate offsets.
    pub fn cells(&self) -> usize {
        (2 * self.rows + 1) * (2 * self.cols + 1)
    }
}

/// Why a window does not fit a domain.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum WindowError {
    /// The window side exceeds the domain side.
    #[error(
        "search window of {side} cells along the {axis} axis is larger than the domain ({len} cells); the largest radius is {max}"
    )]
    TooLarge {
        /// "rows" or "columns".
        axis: &'static str,
        /// Window side (2r + 1).
        side: usize,
        /// Domain side.
        len: usize,
        /// Largest radius that fits.
        max: usize,
    },
}

/// Check a window against a domain: its side (2r+1) may not exceed the
/// domain side on any axis.
pub fn check_window(domain: &Domain, w: &SearchWindow) -> Result<(), WindowError> {
    for (axis, a, r) in [
        ("rows", domain.rows, w.rows),
        ("columns", domain.cols, w.cols),
    ] {
        if 2 * r + 1 > a.len {
            return Err(WindowError::TooLarge {
                axis,
                side: 2 * r + 1,
                len: a.len,
                max: (a.len - 1) / 2,
            });
        }
    }
    Ok(())
}

/// A contiguous run along one axis: destination start, source start, length.
#[derive(Clone, Copy, Debug)]
struct Run {
    dst: usize,
    src: usize,
    len: usize,
}

/// The runs of `x → x + d` that stay inside the axis (wrapping or not).
fn runs(axis: Axis, d: i32) -> Vec<Run> {
    let n = axis.len as i64;
    let d = d as i64;
    if axis.wraps {
        let s = d.rem_euclid(n);
        // x in [0, n - s) → x + s ; x in [n - s, n) → x + s - n
        let mut v = vec![Run {
            dst: 0,
            src: s as usize,
            len: (n - s) as usize,
        }];
        if s > 0 {
            v.push(Run {
                dst: (n - s) as usize,
                src: 0,
                len: s as usize,
            });
        }
        v
    } else {
        let lo = (-d).max(0);
        let hi = (n - d).min(n);
        if hi > lo {
            vec![Run {
                dst: lo as usize,
                src: (lo + d) as usize,
                len: (hi - lo) as usize,
            }]
        } else {
            vec![]
        }
    }
}

/// The precomputed geometry of the window.
#[derive(Clone, Debug)]
struct Geometry {
    rows: Axis,
    cols: usize,
    /// Radii (R, C).
    radius: (usize, usize),
    /// For each `dc + C`, the column runs of `c → c + dc`.
    col_runs: Vec<Vec<Run>>,
    /// Storage indices of the offsets, smallest displacement first.
    priority: Vec<usize>,
}

impl Geometry {
    fn n_offsets(&self) -> usize {
        (2 * self.radius.0 + 1) * (2 * self.radius.1 + 1)
    }

    /// (dr, dc) of storage index `o`.
    fn offset(&self, o: usize) -> (i32, i32) {
        let w = 2 * self.radius.1 + 1;
        ((o / w) as i32 - self.radius.0 as i32, (o % w) as i32 - self.radius.1 as i32)
    }
}

fn step_axis(axis: Axis, x: usize, d: i32) -> Option<usize> {
    let n = axis.len as i64;
    let y = x as i64 + d as i64;
    if axis.wraps {
        Some(y.rem_euclid(n) as usize)
    } else {
        (0..n).contains(&y).then_some(y as usize)
    }
}

/// Accumulated statistics of one command.
#[derive(Clone, Debug)]
struct CommandStats {
    /// Sums of |y1[i] − y0[i + o]|, laid out (row, offset, column).
    acc: Vec<f32>,
    /// Tuples accumulated.
    count: u64,
    /// Buffered tuples not yet accumulated: (y0, y1) flattened.
    pending_y0: Vec<f32>,
    pending_y1: Vec<f32>,
}

/// The online DDS learner over a fixed command alphabet.
#[derive(Clone, Debug)]
pub struct DdsEstimator {
    domain: Domain,
    window: SearchWindow,
    geom: Geometry,
    stats: Vec<CommandStats>,
    batch: usize,
}

/// Accumulator bytes per cell per window cell (one f32 sum).
pub const BYTES_PER_CELL_PER_WINDOW_CELL: usize = 4;

/// Default number of tuples buffered per command before a flush.
pub const DEFAULT_BATCH: usize = 32;

impl DdsEstimator {
    /// A learner for `n_commands` commands on `domain` with `window`.
    pub fn new(
        domain: Domain,
        window: SearchWindow,
        n_commands: usize,
    ) -> Result<Self, WindowError> {
        Self::with_batch(domain, window, n_commands, DEFAULT_BATCH)
    }

    /// Same as [`DdsEstimator::new`] with an explicit batch size (≥ 1). The
    /// batch size changes speed and memory, never the result.
    pub fn with_batch(
        domain: Domain,
        window: SearchWindow,
        n_commands: usize,
        batch: usize,
    ) -> Result<Self, WindowError> {
        check_window(&domain, &window)?;
        let batch = batch.max(1);
        let (rr, cr) = (window.rows as i32, window.cols as i32);
        let mut list = Vec::new();
        for dr in -rr..=rr {
            for dc in -cr..=cr {
                let o = ((dr + rr) * (2 * cr + 1) + (dc + cr)) as usize;
                list.push((dr, dc, o));
            }
        }
        // Smallest displacement first, so strict `<` in the argmin breaks
        // ties toward zero displacement.
        list.sort_by_key(|&(dr, dc, _)| (dr * dr + dc * dc, dr.abs(), dc.abs(), dr, dc));
        let geom = Geometry {
            rows: domain.rows,
            cols: domain.cols.len,
            radius: (window.rows, window.cols),
            col_runs: (-cr..=cr).map(|dc| runs(domain.cols, dc)).collect(),
            priority: list.into_iter().map(|(_, _, o)| o).collect(),
        };
        let n = domain.len();
        let stats = (0..n_commands)
            .map(|_| CommandStats {
                acc: vec![0.0; geom.n_offsets() * n],
                count: 0,
                pending_y0: Vec::new(),
                pending_y1: Vec::new(),
            })
            .collect();
        Ok(DdsEstimator {
            domain,
            window,
            geom,
            stats,
            batch,
        })
    }

    /// The domain learned on.
    pub fn domain(&self) -> Domain {
        self.domain
    }

    /// The search window.
    pub fn window(&self) -> SearchWindow {
        self.window
    }

    /// Number of commands.
    pub fn n_commands(&self) -> usize {
        self.stats.len()
    }

    /// Tuples seen for each command (including buffered ones).
    pub fn counts(&self) -> Vec<u64> {
        self.stats
            .iter()
            .map(|s| s.count + (s.pending_y0.len() / self.domain.len()) as u64)
            .collect()
    }

    /// Bytes of estimator state: accumulators and tuple buffers. The
    /// accumulator takes [`BYTES_PER_CELL_PER_WINDOW_CELL`] bytes per cell
    /// per window cell per command; the buffers `2 · 4 · batch` bytes per
    /// cell per command.
    pub fn memory_bytes(&self) -> usize {
        let n = self.domain.len();
        let per_cmd = self.geom.n_offsets() * n * BYTES_PER_CELL_PER_WINDOW_CELL + 2 * self.batch * n * 4;
        self.stats.len() * per_cmd
    }

    /// The source cell of offset `o` (storage index) from cell `i`, if it
    /// stays inside the domain.
    #[inline]
    fn source(&self, o: usize, i: usize) -> Option<usize> {
        let (r, c) = self.domain.coords(i);
        let (dr, dc) = self.geom.offset(o);
        self.domain.offset(r, c, dr, dc)
    }

    /// Index of the accumulator entry of offset `o` at cell `i`.
    #[inline]
    fn acc_index(&self, o: usize, i: usize) -> usize {
        let (r, c) = self.domain.coords(i);
        (r * self.geom.n_offsets() + o) * self.geom.cols + c
    }

    /// Feed one training tuple `(y_k, u_k = command, y_{k+1})`.
    pub fn update(&mut self, command: usize, y0: &[f32], y1: &[f32]) {
        let n = self.domain.len();
        assert_eq!(y0.len(), n, "y0 size must equal the domain size");
        assert_eq!(y1.len(), n, "y1 size must equal the domain size");
        let s = &mut self.stats[command];
        s.pending_y0.extend_from_slice(y0);
        s.pending_y1.extend_from_slice(y1);
        if s.pending_y0.len() >= self.batch * n {
            self.flush_command(command);
        }
    }

    /// Accumulate every buffered tuple.
    pub fn flush(&mut self) {
        for j in 0..self.stats.len() {
            self.flush_command(j);
        }
    }

    fn flush_command(&mut self, j: usize) {
        let n = self.domain.len();
        let s = &mut self.stats[j];
        let frames = s.pending_y0.len() / n;
        if frames == 0 {
            return;
        }
        let g = &self.geom;
        let (y0s, y1s) = (&s.pending_y0, &s.pending_y1);
        s.acc
            .par_chunks_mut(g.n_offsets() * g.cols)
            .enumerate()
            .for_each(|(r, acc_r)| kernel::accumulate_row(acc_r, r, g, y0s, y1s, frames, n));
        s.count += frames as u64;
        s.pending_y0.clear();
        s.pending_y1.clear();
    }

    /// The current estimate for `command`: φ is the argmin of the mean cost
    /// over the window, Γ its minimum (the paper's Section II-C). `None` if
    /// the command has no tuples yet.
    pub fn estimate(&mut self, command: usize) -> Option<Diffeo> {
        self.flush_command(command);
        let s = &self.stats[command];
        if s.count == 0 {
            return None;
        }
        let n = self.domain.len();
        let inv = 1.0 / s.count as f32;
        let d = self.domain;
        let results: Vec<(u32, f32)> = (0..n)
            .into_par_iter()
            .map(|i| {
                let mut best = f32::INFINITY;
                let mut best_src = None;
                for &o in &self.geom.priority {
                    let Some(src) = self.source(o, i) else { continue };
                    let v = s.acc[self.acc_index(o, i)];
                    if v < best {
                        best = v;
                        best_src = Some(src);
                    }
                }
                match best_src {
                    Some(src) => (src as u32, best * inv),
                    None => (i as u32, f32::INFINITY),
                }
            })
            .collect();
        let (map, gamma) = results.into_iter().unzip();
        Some(Diffeo::from_parts(d, map, gamma))
    }

    /// The mean cost of every candidate offset at cell `i` for `command`, as
    /// `(dr, dc, cost)`; invalid offsets are left out. For diagnostics.
    pub fn costs_at(&mut self, command: usize, i: usize) -> Vec<(i32, i32, f32)> {
        self.flush_command(command);
        let s = &self.stats[command];
        let inv = 1.0 / s.count.max(1) as f32;
        self.geom
            .priority
            .iter()
            .filter(|&&o| self.source(o, i).is_some())
            .map(|&o| {
                let (dr, dc) = self.geom.offset(o);
                (dr, dc, s.acc[self.acc_index(o, i)] * inv)
            })
            .collect()
    }
}

/// The inner loop `acc[x] += |b[x] − c[x]|`, compiled for the widest
/// vector unit the CPU has (AVX-512, AVX2, or the baseline), chosen at run
/// time. Every variant does the same f32 operations in the same order per
/// element, so the result is bitwise identical on every path.
mod kernel {
    #[inline(always)]
    fn plain(a: &mut [f32], b: &[f32], c: &[f32]) {
        for ((a, &b), &c) in a.iter_mut().zip(b).zip(c) {
            *a += (b - c).abs();
        }
    }

    /// One domain row of a flush: for each `dr`, the accumulator rows of
    /// every `dc` stay in L1 while the buffered tuples stream past.
    #[inline(always)]
    fn row_body(acc_r: &mut [f32], r: usize, g: &super::Geometry, y0s: &[f32], y1s: &[f32], frames: usize, n: usize) {
        let cols = g.cols;
        let wc = 2 * g.radius.1 + 1;
        for (dri, dr) in (-(g.radius.0 as i32)..=g.radius.0 as i32).enumerate() {
            let Some(sr) = super::step_axis(g.rows, r, dr) else { continue };
            let block = &mut acc_r[dri * wc * cols..(dri + 1) * wc * cols];
            for f in 0..frames {
                let y1 = &y1s[f * n + r * cols..f * n + (r + 1) * cols];
                let y0 = &y0s[f * n + sr * cols..f * n + (sr + 1) * cols];
                for (dci, runs) in g.col_runs.iter().enumerate() {
                    let a = &mut block[dci * cols..(dci + 1) * cols];
                    for run in runs {
                        plain(
                            &mut a[run.dst..run.dst + run.len],
                            &y1[run.dst..run.dst + run.len],
                            &y0[run.src..run.src + run.len],
                        );
                    }
                }
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn row_avx512(acc_r: &mut [f32], r: usize, g: &super::Geometry, y0s: &[f32], y1s: &[f32], frames: usize, n: usize) {
        row_body(acc_r, r, g, y0s, y1s, frames, n)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn row_avx2(acc_r: &mut [f32], r: usize, g: &super::Geometry, y0s: &[f32], y1s: &[f32], frames: usize, n: usize) {
        row_body(acc_r, r, g, y0s, y1s, frames, n)
    }

    /// Accumulate every buffered tuple into domain row `r`'s accumulator.
    pub(super) fn accumulate_row(acc_r: &mut [f32], r: usize, g: &super::Geometry, y0s: &[f32], y1s: &[f32], frames: usize, n: usize) {
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx512f") {
                // SAFETY: the CPU supports avx512f (checked just above).
                return unsafe { row_avx512(acc_r, r, g, y0s, y1s, frames, n) };
            }
            if std::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU supports avx2 (checked just above).
                return unsafe { row_avx2(acc_r, r, g, y0s, y1s, frames, n) };
            }
        }
        row_body(acc_r, r, g, y0s, y1s, frames, n)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn avx512(a: &mut [f32], b: &[f32], c: &[f32]) {
        plain(a, b, c)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn avx2(a: &mut [f32], b: &[f32], c: &[f32]) {
        plain(a, b, c)
    }

    /// Which path [`abs_diff_acc`] takes on this machine.
    pub fn path() -> &'static str {
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx512f") {
                return "avx512f";
            }
            if std::is_x86_feature_detected!("avx2") {
                return "avx2";
            }
        }
        "baseline"
    }

    #[inline]
    pub fn abs_diff_acc(a: &mut [f32], b: &[f32], c: &[f32]) {
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx512f") {
                // SAFETY: the CPU supports avx512f (checked just above).
                return unsafe { avx512(a, b, c) };
            }
            if std::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU supports avx2 (checked just above).
                return unsafe { avx2(a, b, c) };
            }
        }
        plain(a, b, c)
    }
}

/// The learner's inner loop, `acc[x] += |b[x] − c[x]|`, for benchmarks.
pub fn abs_diff_acc(acc: &mut [f32], b: &[f32], c: &[f32]) {
    kernel::abs_diff_acc(acc, b, c)
}

/// The vector path the learner's inner loop uses on this CPU.
pub fn kernel_path() -> &'static str {
    kernel::path()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    fn random_image(n: usize, seed: u64) -> Vec<f32> {
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
        (0..n).map(|_| rng.random_range(0.0..1.0f32)).collect()
    }

    #[test]
    fn recovers_known_shift_exactly_on_torus() {
        let d = Domain::new_2d(12, true, 10, true);
        let truth = Diffeo::translation(d, 2, -1);
        let mut est = DdsEstimator::with_batch(d, SearchWindow { rows: 3, cols: 3 }, 1, 4).unwrap();
        for k in 0..10 {
            let y0 = random_image(d.len(), k);
            let y1 = truth.apply(&y0);
            est.update(0, &y0, &y1);
        }
        let phi = est.estimate(0).unwrap();
        assert_eq!(phi.map(), truth.map());
        assert!(phi.gamma().iter().all(|&g| g == 0.0));
    }

    #[test]
    fn bounded_borders_give_large_uncertainty() {
        // Content moves right by 2 columns; the first 2 columns come from
        // outside the domain and cannot be predicted.
        let d = Domain::new_2d(6, true, 12, false);
        let mut est = DdsEstimator::new(d, SearchWindow { rows: 1, cols: 3 }, 1).unwrap();
        for k in 0..20 {
            let wide = random_image(6 * 14, 100 + k);
            let y0: Vec<f32> = (0..6)
                .flat_map(|r| wide[r * 14 + 2..r * 14 + 14].to_vec())
                .collect();
            let y1: Vec<f32> = (0..6)
                .flat_map(|r| wide[r * 14..r * 14 + 12].to_vec())
                .collect();
            est.update(0, &y0, &y1);
        }
        let phi = est.estimate(0).unwrap();
        let max_inside = (0..d.len())
            .filter(|&i| d.coords(i).1 >= 2)
            .map(|i| phi.gamma()[i])
            .fold(0.0f32, f32::max);
        let min_border = (0..d.len())
            .filter(|&i| d.coords(i).1 < 2)
            .map(|i| phi.gamma()[i])
            .fold(f32::INFINITY, f32::min);
        assert_eq!(max_inside, 0.0);
        assert!(min_border > 0.1, "border Γ {min_border}");
        for i in 0..d.len() {
            let (r, c) = d.coords(i);
            if c >= 2 {
                assert_eq!(phi.map()[i] as usize, d.cell(r, c - 2));
            }
        }
    }

    #[test]
    fn empty_cells_map_to_themselves() {
        let d = Domain::new_2d(5, true, 5, false);
        let mut est = DdsEstimator::new(d, SearchWindow { rows: 2, cols: 2 }, 1).unwrap();
        let z = vec![0.0; d.len()];
        est.update(0, &z, &z);
        let phi = est.estimate(0).unwrap();
        assert_eq!(phi.map(), Diffeo::identity(d).map());
    }

    #[test]
    fn batch_size_and_threads_do_not_change_the_result() {
        let d = Domain::new_2d(9, true, 11, false);
        let w = SearchWindow { rows: 2, cols: 3 };
        let truth = Diffeo::translation(d, 1, 1);
        let run = |batch: usize| {
            let mut est = DdsEstimator::with_batch(d, w, 2, batch).unwrap();
            for k in 0..13 {
                let y0 = random_image(d.len(), k);
                let mut y1 = truth.apply(&y0);
                for (j, v) in y1.iter_mut().enumerate() {
                    *v += 0.01 * ((j * 31 + k as usize) % 7) as f32;
                }
                est.update((k % 2) as usize, &y0, &y1);
            }
            (est.estimate(0).unwrap(), est.estimate(1).unwrap())
        };
        let a = run(1);
        let b = run(5);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let c = pool.install(|| run(64));
        assert_eq!(a, b);
        assert_eq!(a, c);
    }

    /// The plain algorithm, straight from the definition: per tuple, per
    /// cell, per offset.
    fn plain_estimate(d: Domain, w: SearchWindow, tuples: &[(Vec<f32>, Vec<f32>)]) -> Diffeo {
        let mut offs = Vec::new();
        for dr in -(w.rows as i32)..=w.rows as i32 {
            for dc in -(w.cols as i32)..=w.cols as i32 {
                offs.push((dr, dc));
            }
        }
        offs.sort_by_key(|&(dr, dc)| (dr * dr + dc * dc, dr.abs(), dc.abs(), dr, dc));
        let mut acc = vec![vec![0.0f32; offs.len()]; d.len()];
        for (y0, y1) in tuples {
            for i in 0..d.len() {
                let (r, c) = d.coords(i);
                for (o, &(dr, dc)) in offs.iter().enumerate() {
                    if let Some(j) = d.offset(r, c, dr, dc) {
                        acc[i][o] += (y1[i] - y0[j]).abs();
                    }
                }
            }
        }
        let inv = 1.0 / tuples.len() as f32;
        let mut map = Vec::new();
        let mut gamma = Vec::new();
        for i in 0..d.len() {
            let (r, c) = d.coords(i);
            let mut best = (f32::INFINITY, i);
            for (o, &(dr, dc)) in offs.iter().enumerate() {
                if let Some(j) = d.offset(r, c, dr, dc)
                    && acc[i][o] < best.0
                {
                    best = (acc[i][o], j);
                }
            }
            map.push(best.1 as u32);
            gamma.push(best.0 * inv);
        }
        Diffeo::from_parts(d, map, gamma)
    }

    #[test]
    fn fast_update_equals_plain_algorithm_bitwise() {
        for (d, w) in [
            (Domain::new_2d(13, true, 11, false), SearchWindow { rows: 3, cols: 2 }),
            (Domain::new_2d(9, false, 17, true), SearchWindow { rows: 2, cols: 4 }),
            (Domain::new_1d(40, true), SearchWindow { rows: 0, cols: 6 }),
        ] {
            // a warp that is not a pure shift, plus noise, so costs differ
            let truth = Diffeo::translation(d, 1, -1);
            let mut tuples = crate::synthetic::pairs(&truth, 21, 7);
            for (k, (_, y1)) in tuples.iter_mut().enumerate() {
                for (i, v) in y1.iter_mut().enumerate() {
                    *v += 0.05 * (((i * 13 + k * 7) % 11) as f32 / 11.0 - 0.5);
                }
            }
            let mut est = DdsEstimator::with_batch(d, w, 1, 8).unwrap();
            for (y0, y1) in &tuples {
                est.update(0, y0, y1);
            }
            let fast = est.estimate(0).unwrap();
            let plain = plain_estimate(d, w, &tuples);
            assert_eq!(fast.map(), plain.map());
            let bits = |g: &[f32]| g.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(fast.gamma()), bits(plain.gamma()), "kernel path {}", kernel_path());
        }
    }

    #[test]
    fn window_larger_than_domain_is_an_error() {
        let d = Domain::new_2d(10, true, 5, false);
        let e = DdsEstimator::new(d, SearchWindow { rows: 2, cols: 3 }, 1).unwrap_err();
        assert!(e.to_string().contains("columns"), "{e}");
    }

    #[test]
    fn one_dimensional_domain() {
        let d = Domain::new_1d(30, false);
        let truth = Diffeo::translation(d, 0, -2);
        let mut est = DdsEstimator::new(d, SearchWindow { rows: 0, cols: 4 }, 1).unwrap();
        for k in 0..8 {
            let y0 = random_image(30, k);
            est.update(0, &y0, &truth.apply(&y0));
        }
        let phi = est.estimate(0).unwrap();
        for i in 0..28 {
            assert_eq!(phi.map()[i], truth.map()[i]);
        }
    }
}
