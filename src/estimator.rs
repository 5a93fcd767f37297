//! The DDS learner (paper Section II-B, II-C): for each command and each
//! cell `i`, accumulate `E{|y_{k+1}[i] − y_k[i']|}` over a search window of
//! candidate source cells `i'` around `i`; `φ(i)` is the argmin and the
//! minimum cost is the uncertainty `Γ(i)`.
//!
//! Conventions (see [`crate::diffeo`]): φ is a pull-back,
//! `y_{k+1}[i] ≈ y_k[φ(i)]`, and larger Γ means less certain.
//!
//! # Layout and speed
//! The accumulator of a command is stored offset-major: for each window
//! offset `(dr, dc)` a contiguous slice over all cells. An update walks an
//! offset's slice row by row with contiguous, vectorisable inner loops.
//! Tuples are buffered per command and flushed in batches, so each
//! accumulator slice is read once per batch; rayon splits a flush over
//! offsets. Every accumulator entry is summed in tuple order by one thread,
//! so the result is identical whatever the thread count or batch size.
//!
//! Memory is `4 · cells · window_cells` bytes per command for the
//! accumulator, plus `2 · 4 · cells · batch` for the buffered tuples.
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

/// The precomputed geometry of one window offset.
#[derive(Clone, Debug)]
struct Offset {
    dr: i32,
    dc: i32,
    row_runs: Vec<Run>,
    col_runs: Vec<Run>,
}

/// Accumulated statistics of one command.
#[derive(Clone, Debug)]
struct CommandStats {
    /// offsets × cells sums of |y1[i] − y0[i + o]|.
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
    offsets: Vec<Offset>,
    /// valid[o * cells + i]: whether offset o stays in the domain from cell i.
    valid: Vec<bool>,
    stats: Vec<CommandStats>,
    batch: usize,
}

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
        let mut list = Vec::new();
        for dr in -(window.rows as i32)..=window.rows as i32 {
            for dc in -(window.cols as i32)..=window.cols as i32 {
                list.push((dr, dc));
            }
        }
        // Smallest displacement first, so strict `<` in the argmin breaks
        // ties toward zero displacement.
        list.sort_by_key(|&(dr, dc)| (dr * dr + dc * dc, dr.abs(), dc.abs(), dr, dc));
        let offsets: Vec<Offset> = list
            .into_iter()
            .map(|(dr, dc)| Offset {
                dr,
                dc,
                row_runs: runs(domain.rows, dr),
                col_runs: runs(domain.cols, dc),
            })
            .collect();
        let n = domain.len();
        let mut valid = vec![false; offsets.len() * n];
        for (o, off) in offsets.iter().enumerate() {
            for rr in &off.row_runs {
                for r in 0..rr.len {
                    for cr in &off.col_runs {
                        let start = o * n + (rr.dst + r) * domain.cols.len + cr.dst;
                        valid[start..start + cr.len].fill(true);
                    }
                }
            }
        }
        let stats = (0..n_commands)
            .map(|_| CommandStats {
                acc: vec![0.0; offsets.len() * n],
                count: 0,
                pending_y0: Vec::new(),
                pending_y1: Vec::new(),
            })
            .collect();
        Ok(DdsEstimator {
            domain,
            window,
            offsets,
            valid,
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

    /// Bytes of estimator state: accumulators, validity mask, buffers.
    pub fn memory_bytes(&self) -> usize {
        let n = self.domain.len();
        let per_cmd = self.offsets.len() * n * 4 + 2 * self.batch * n * 4;
        self.valid.len() + self.stats.len() * per_cmd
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
        let cols = self.domain.cols.len;
        let s = &mut self.stats[j];
        let frames = s.pending_y0.len() / n;
        if frames == 0 {
            return;
        }
        let y0s = &s.pending_y0;
        let y1s = &s.pending_y1;
        let offsets = &self.offsets;
        s.acc
            .par_chunks_mut(n)
            .zip(offsets.par_iter())
            .for_each(|(acc, off)| {
                for f in 0..frames {
                    let y0 = &y0s[f * n..(f + 1) * n];
                    let y1 = &y1s[f * n..(f + 1) * n];
                    for rr in &off.row_runs {
                        for r in 0..rr.len {
                            let dst_row = (rr.dst + r) * cols;
                            let src_row = (rr.src + r) * cols;
                            for cr in &off.col_runs {
                                let a = &mut acc[dst_row + cr.dst..dst_row + cr.dst + cr.len];
                                let b = &y1[dst_row + cr.dst..dst_row + cr.dst + cr.len];
                                let c = &y0[src_row + cr.src..src_row + cr.src + cr.len];
                                for ((a, &b), &c) in a.iter_mut().zip(b).zip(c) {
                                    *a += (b - c).abs();
                                }
                            }
                        }
                    }
                }
            });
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
                let mut best_o = usize::MAX;
                for o in 0..self.offsets.len() {
                    if !self.valid[o * n + i] {
                        continue;
                    }
                    let v = s.acc[o * n + i];
                    if v < best {
                        best = v;
                        best_o = o;
                    }
                }
                if best_o == usize::MAX {
                    return (i as u32, f32::INFINITY);
                }
                let off = &self.offsets[best_o];
                let (r, c) = d.coords(i);
                let src = d.offset(r, c, off.dr, off.dc).expect("valid offset");
                (src as u32, best * inv)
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
        let n = self.domain.len();
        let inv = 1.0 / s.count.max(1) as f32;
        self.offsets
            .iter()
            .enumerate()
            .filter(|(o, _)| self.valid[o * n + i])
            .map(|(o, off)| (off.dr, off.dc, s.acc[o * n + i] * inv))
            .collect()
    }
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
