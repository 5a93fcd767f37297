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

use super::kernel::{KernelPath, sad_f32};
use crate::diffeo::Diffeo;
use crate::domain::{Axis, Domain};
use rayon::prelude::*;

/// A search window: the largest displacement considered along each axis.
/// The window has `(2·rows + 1) × (2·cols + 1)` cells.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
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

    /// Whether the offset `(dr, dc)` lies in the window.
    pub fn contains(&self, dr: i32, dc: i32) -> bool {
        dr.unsigned_abs() as usize <= self.rows && dc.unsigned_abs() as usize <= self.cols
    }

    /// Storage index of the offset `(dr, dc)` (in the window): row-major,
    /// `(dr + R)(2C + 1) + (dc + C)`.
    pub fn index(&self, dr: i32, dc: i32) -> usize {
        (dr + self.rows as i32) as usize * (2 * self.cols + 1) + (dc + self.cols as i32) as usize
    }

    /// The displacement `(dr, dc)` of storage index `o` (the inverse of
    /// [`SearchWindow::index`]).
    pub fn offset_of(&self, o: usize) -> (i32, i32) {
        let w = 2 * self.cols + 1;
        (
            (o / w) as i32 - self.rows as i32,
            (o % w) as i32 - self.cols as i32,
        )
    }

    /// Every offset `(dr, dc, storage index)`, smallest displacement first:
    /// the order in which a strict `<` argmin breaks ties toward zero
    /// displacement.
    pub fn by_displacement(&self) -> Vec<(i32, i32, usize)> {
        let (rr, cr) = (self.rows as i32, self.cols as i32);
        let mut list = Vec::with_capacity(self.cells());
        for dr in -rr..=rr {
            for dc in -cr..=cr {
                list.push((dr, dc, self.index(dr, dc)));
            }
        }
        list.sort_by_key(|&(dr, dc, _)| (dr * dr + dc * dc, dr.abs(), dc.abs(), dr, dc));
        list
    }
}

/// The sub-cell flow of a learned `map` from a learner's mean costs:
/// `mean_cost(i, o)` is the mean cost of storage offset `o` at cell `i`;
/// offsets outside the window or the domain have none.
pub(crate) fn refined_flow(
    map: &Diffeo,
    window: SearchWindow,
    mean_cost: impl Fn(usize, usize) -> f64,
) -> crate::flow::Flow {
    let d = map.domain();
    crate::flow::refined(map, |i, dr, dc| {
        if !window.contains(dr, dc) {
            return None;
        }
        let (r, c) = d.coords(i);
        d.offset(r, c, dr, dc)?;
        Some(mean_cost(i, window.index(dr, dc)))
    })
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

/// The precomputed geometry of the window.
#[derive(Clone, Debug)]
pub(crate) struct Geometry {
    pub(crate) rows: Axis,
    pub(crate) cols: Axis,
    /// Columns padded to a multiple of [`LANES`] (accumulator row stride).
    pub(crate) cols_p: usize,
    /// Padded source row width: `cols_p + 2C`.
    pub(crate) src_w: usize,
    /// Radii (R, C).
    pub(crate) radius: (usize, usize),
    /// Storage indices of the offsets, smallest displacement first.
    pub(crate) priority: Vec<usize>,
    /// The accumulation kernel for this CPU (see [`kernel_path`]).
    pub(crate) kernel: KernelPath,
}

/// Vector width of the kernels: 16 f32 lanes, with one 8-lane chunk for a
/// short remainder.
pub(crate) const LANES: usize = 16;

/// Columns padded for the kernels: whole 16-lane chunks, and a last 8-lane
/// chunk when the remainder fits in 8 (100 columns → 104, not 112).
fn padded_cols(cols: usize) -> usize {
    let full = cols / LANES * LANES;
    match cols - full {
        0 => full,
        1..=8 => full + 8,
        _ => full + LANES,
    }
}

impl Geometry {
    /// Accumulator floats per domain row (all offsets).
    pub(crate) fn row_stride(&self) -> usize {
        self.n_offsets() * self.cols_p
    }

    /// Write the padded source row of `row` (cols) into `out` (src_w):
    /// entry `C + x` holds column `x` for `x ∈ [-C, cols_p + C)`, wrapped on
    /// a wrapping axis and 0 outside a bounded one (those entries feed
    /// accumulator cells that the argmin never reads).
    fn write_source_row(&self, row: &[f32], out: &mut [f32]) {
        let c = self.radius.1;
        let n = self.cols.len;
        if self.cols.wraps {
            // contiguous pieces of the row, starting at column −C mod n
            let mut i = (n - c % n) % n;
            let mut x = 0;
            while x < out.len() {
                let len = (n - i).min(out.len() - x);
                out[x..x + len].copy_from_slice(&row[i..i + len]);
                x += len;
                i = 0;
            }
        } else {
            out[..c].fill(0.0);
            out[c..c + n].copy_from_slice(row);
            out[c + n..].fill(0.0);
        }
    }

    fn n_offsets(&self) -> usize {
        (2 * self.radius.0 + 1) * (2 * self.radius.1 + 1)
    }

    /// (dr, dc) of storage index `o`.
    fn offset(&self, o: usize) -> (i32, i32) {
        let w = 2 * self.radius.1 + 1;
        (
            (o / w) as i32 - self.radius.0 as i32,
            (o % w) as i32 - self.radius.1 as i32,
        )
    }
}

pub(crate) fn step_axis(axis: Axis, x: usize, d: i32) -> Option<usize> {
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
    /// Sums of |y1[i] − y0[i + o]|, laid out (row, offset, padded column).
    acc: Vec<f32>,
    /// Tuples accumulated.
    count: u64,
    /// Tuples buffered, not yet accumulated.
    pending: usize,
    /// Their y0 rows, padded for every column offset, laid out
    /// (row, tuple, src_w) so one row's tuples are contiguous.
    y0: Vec<f32>,
    /// Their y1 rows padded to cols_p, laid out (row, tuple, cols_p).
    y1: Vec<f32>,
}

/// The online DDS learner over a fixed command alphabet.
#[derive(Clone, Debug)]
pub struct DdsEstimator {
    domain: Domain,
    window: SearchWindow,
    geom: Geometry,
    stats: Vec<CommandStats>,
    batch: usize,
    /// A displacement must beat staying put by this fraction of the
    /// zero-displacement cost (0: the paper's plain argmin).
    still_preference: f32,
    /// Costs pooled over neighbouring cells before the argmin.
    aggregation: super::aggregate::Aggregation,
}

/// Accumulator bytes per cell per window cell (one f32 sum).
pub const BYTES_PER_CELL_PER_WINDOW_CELL: usize = 4;

/// Default number of tuples buffered per command before a flush.
pub const DEFAULT_BATCH: usize = 64;

/// Bytes a [`DdsEstimator`] on `domain` with `window`, `n_commands`
/// commands and the default batch would hold ([`DdsEstimator::memory_bytes`]
/// before allocating), saturating instead of overflowing.
pub fn memory_bytes(domain: &Domain, window: &SearchWindow, n_commands: usize) -> u64 {
    let rows = domain.rows.len as u64;
    let cols_p = padded_cols(domain.cols.len) as u64;
    let src_w = cols_p.saturating_add(2 * window.cols as u64);
    let offsets = (2 * window.rows as u64 + 1).saturating_mul(2 * window.cols as u64 + 1);
    let acc = rows
        .saturating_mul(offsets)
        .saturating_mul(cols_p)
        .saturating_mul(BYTES_PER_CELL_PER_WINDOW_CELL as u64);
    let buffers = (DEFAULT_BATCH as u64)
        .saturating_mul(rows)
        .saturating_mul(src_w.saturating_add(cols_p))
        .saturating_mul(4);
    acc.saturating_add(buffers)
        .saturating_mul(n_commands as u64)
}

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
        let list = window.by_displacement();
        let geom = Geometry {
            rows: domain.rows,
            cols: domain.cols,
            cols_p: padded_cols(domain.cols.len),
            src_w: padded_cols(domain.cols.len) + 2 * window.cols,
            radius: (window.rows, window.cols),
            priority: list.into_iter().map(|(_, _, o)| o).collect(),
            kernel: KernelPath::from_env().unwrap_or_else(|_| KernelPath::best()),
        };
        let n = domain.len();
        debug_assert!(n > 0);
        let stats = (0..n_commands)
            .map(|_| CommandStats {
                acc: vec![0.0; geom.row_stride() * domain.rows.len],
                count: 0,
                pending: 0,
                y0: vec![0.0; domain.rows.len * batch * geom.src_w],
                y1: vec![0.0; domain.rows.len * batch * geom.cols_p],
            })
            .collect();
        Ok(DdsEstimator {
            domain,
            window,
            geom,
            stats,
            batch,
            still_preference: 0.0,
            aggregation: Default::default(),
        })
    }

    /// Prefer zero displacement: a cell moves only if the best cost is
    /// below `(1 − p)` times the cost of staying put (`0 ≤ p < 1`). With
    /// `p = 0` (the default) this is the paper's plain argmin. A small `p`
    /// keeps cells whose few samples only fit noise (a real log's rare or
    /// still commands) from moving at random. A cell kept by the
    /// preference alone (some move was cheaper) has margin 0, unknown; a
    /// cell whose plain argmin is staying keeps its margin (how much
    /// staying beats the best move), so a still command stays known.
    pub fn with_still_preference(mut self, p: f32) -> Self {
        self.still_preference = p.clamp(0.0, 0.999);
        self
    }

    /// Pool each candidate's cost over neighbouring cells before the
    /// argmin ([`Aggregation`](super::aggregate::Aggregation)); the sums
    /// (and so states and merging) are unchanged.
    pub fn with_aggregation(mut self, a: super::aggregate::Aggregation) -> Self {
        self.aggregation = a;
        self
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
            .map(|s| s.count + s.pending as u64)
            .collect()
    }

    /// Bytes of estimator state: accumulators and tuple buffers. The
    /// accumulator takes [`BYTES_PER_CELL_PER_WINDOW_CELL`] bytes per cell
    /// per window cell per command (columns padded to a multiple of 8); the
    /// tuple buffers a little over `2 · 4 · batch` bytes per cell per
    /// command (rows padded by the window).
    pub fn memory_bytes(&self) -> usize {
        let g = &self.geom;
        let rows = self.domain.rows.len;
        let per_cmd = rows * g.row_stride() * BYTES_PER_CELL_PER_WINDOW_CELL
            + self.batch * rows * (g.src_w + g.cols_p) * 4;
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
        r * self.geom.row_stride() + o * self.geom.cols_p + c
    }

    /// Feed one training tuple `(y_k, u_k = command, y_{k+1})`.
    pub fn update(&mut self, command: usize, y0: &[f32], y1: &[f32]) {
        let n = self.domain.len();
        assert_eq!(y0.len(), n, "y0 size must equal the domain size");
        assert_eq!(y1.len(), n, "y1 size must equal the domain size");
        let s = &mut self.stats[command];
        let g = &self.geom;
        let (cols, b, f) = (g.cols.len, self.batch, s.pending);
        for (r, (r0, r1)) in y0.chunks_exact(cols).zip(y1.chunks_exact(cols)).enumerate() {
            g.write_source_row(r0, &mut s.y0[(r * b + f) * g.src_w..][..g.src_w]);
            s.y1[(r * b + f) * g.cols_p..][..cols].copy_from_slice(r1);
        }
        s.pending += 1;
        if s.pending >= self.batch {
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
        let s = &mut self.stats[j];
        let frames = s.pending;
        if frames == 0 {
            return;
        }
        let g = &self.geom;
        let batch = self.batch;
        let (y0s, y1s) = (&s.y0, &s.y1);
        s.acc
            .par_chunks_mut(g.row_stride())
            .enumerate()
            .for_each(|(r, acc_r)| sad_f32::accumulate_row(acc_r, r, g, y0s, y1s, frames, batch));
        s.count += frames as u64;
        s.pending = 0;
    }

    /// The current estimate for `command`: φ is the argmin of the mean cost
    /// over the window, Γ its minimum (the paper's Section II-C). `None` if
    /// the command has no tuples yet.
    pub fn estimate(&mut self, command: usize) -> Option<Diffeo> {
        self.estimate_with_margin(command).map(|(m, _)| m)
    }

    /// As [`DdsEstimator::estimate`], also returning per cell the margin of
    /// the argmin: the second-lowest mean cost minus the lowest. A large
    /// margin means the match is unambiguous; a cell that never sees any
    /// signal (all costs equal) has margin 0. It measures how well the data
    /// determine φ(i), where Γ measures how well φ(i) predicts.
    pub fn estimate_with_margin(&mut self, command: usize) -> Option<(Diffeo, Vec<f32>)> {
        self.flush_command(command);
        let s = &self.stats[command];
        if s.count == 0 {
            return None;
        }
        let n = self.domain.len();
        let inv = 1.0 / s.count as f32;
        let d = self.domain;
        let o0 = self.window.index(0, 0);
        let no = self.geom.n_offsets();
        let raw = |o: usize, i: usize| s.acc[self.acc_index(o, i)];
        let g = &self.geom;
        let pooled = super::aggregate::aggregated_planes(&self.aggregation, d, no, |o, r, c| {
            let (dr, dc) = g.offset(o);
            d.offset(r, c, dr, dc)?;
            Some(s.acc[r * g.row_stride() + o * g.cols_p + c] as f64)
        });
        // the cost the argmin compares: pooled over neighbours, or the cell's own
        let cost = |o: usize, i: usize| match &pooled {
            Some(p) => p[o * n + i],
            None => raw(o, i),
        };
        let results: Vec<(u32, f32, f32)> = (0..n)
            .into_par_iter()
            .map(|i| {
                let mut best = f32::INFINITY;
                let mut second = f32::INFINITY;
                let mut best_src = None;
                for &o in &self.geom.priority {
                    let Some(src) = self.source(o, i) else {
                        continue;
                    };
                    let v = cost(o, i);
                    if v < best || best_src.is_none() {
                        second = best;
                        best = v;
                        best_src = Some((src, o));
                    } else if v < second {
                        second = v;
                    }
                }
                // kept by the preference alone (a move was best): margin 0;
                // where staying is the plain argmin, the usual margin
                if self.still_preference > 0.0 && best_src.is_some_and(|(_, o)| o != o0) {
                    let v0 = cost(o0, i);
                    if best >= (1.0 - self.still_preference) * v0 {
                        return (i as u32, raw(o0, i) * inv, 0.0);
                    }
                }
                match best_src {
                    Some((src, o)) => {
                        let margin = if second.is_finite() {
                            (second - best) * inv
                        } else {
                            0.0
                        };
                        // Γ is the cell's own mean cost at the chosen source
                        (src as u32, raw(o, i) * inv, margin)
                    }
                    None => (i as u32, f32::INFINITY, 0.0),
                }
            })
            .collect();
        let map = results.iter().map(|r| r.0).collect();
        let gamma = results.iter().map(|r| r.1).collect();
        let margin = results.iter().map(|r| r.2).collect();
        Some((Diffeo::from_parts(d, map, gamma), margin))
    }

    /// The sub-cell flow of `map` (this learner's estimate for `command`),
    /// refined by the mean costs around each cell's argmin
    /// ([`crate::flow::refined`]). `None` without tuples.
    pub fn flow(&mut self, command: usize, map: &Diffeo) -> Option<crate::flow::Flow> {
        self.flush_command(command);
        let s = &self.stats[command];
        if s.count == 0 {
            return None;
        }
        Some(refined_flow(map, self.window, |i, o| {
            s.acc[self.acc_index(o, i)] as f64 / s.count as f64
        }))
    }

    /// The mean one-step change of the signal with `command`,
    /// `E{|y_{k+1}[i] − y_k[i]|}` averaged over cells (the cost of the zero
    /// displacement): the error of predicting "nothing changes". `None`
    /// without tuples. It is the signal's own scale for judging Γ.
    pub fn still_cost(&mut self, command: usize) -> Option<f64> {
        self.flush_command(command);
        let s = &self.stats[command];
        if s.count == 0 {
            return None;
        }
        let o0 = self.window.index(0, 0);
        let total: f64 = (0..self.domain.len())
            .map(|i| s.acc[self.acc_index(o0, i)] as f64)
            .sum();
        Some(total / (s.count as f64 * self.domain.len() as f64))
    }
}

impl DdsEstimator {
    /// Every command's sums `Σ |y1[i] − y0[i + o]|`, laid out (command,
    /// cell, offset) with offsets in [`SearchWindow::index`] order and 0
    /// where the source is outside the domain, and the tuple counts. Flushes
    /// the buffered tuples first.
    pub fn sums(&mut self) -> (Vec<f32>, Vec<u64>) {
        self.flush();
        let (n, no) = (self.domain.len(), self.geom.n_offsets());
        let mut out = vec![0.0; self.stats.len() * n * no];
        for (j, block) in out.chunks_mut(n * no).enumerate() {
            let acc = &self.stats[j].acc;
            block.par_chunks_mut(no).enumerate().for_each(|(i, cell)| {
                for (o, v) in cell.iter_mut().enumerate() {
                    if self.source(o, i).is_some() {
                        *v = acc[self.acc_index(o, i)];
                    }
                }
            });
        }
        (out, self.counts())
    }

    /// Replace every command's sums and counts by `sums` and `counts`, as
    /// [`DdsEstimator::sums`] lays them out (buffered tuples are dropped).
    pub fn set_sums(&mut self, sums: &[f32], counts: &[u64]) {
        let (n, no) = (self.domain.len(), self.geom.n_offsets());
        assert_eq!(sums.len(), self.stats.len() * n * no, "sums size");
        assert_eq!(counts.len(), self.stats.len(), "counts size");
        for j in 0..self.stats.len() {
            let mut acc = std::mem::take(&mut self.stats[j].acc);
            acc.fill(0.0);
            for i in 0..n {
                for o in 0..no {
                    acc[self.acc_index(o, i)] = sums[(j * n + i) * no + o];
                }
            }
            let s = &mut self.stats[j];
            s.acc = acc;
            s.count = counts[j];
            s.pending = 0;
        }
    }
}

/// The machine's limit for the learner's loop: pairs per second of the
/// innermost register-blocked block on L1-resident data, one thread.
pub fn kernel_peak_pairs_per_s() -> f64 {
    sad_f32::peak_pairs_per_s(KernelPath::from_env().unwrap_or_else(|_| KernelPath::best()))
}

/// The vector path the learner's inner loop uses on this CPU.
pub fn kernel_path() -> &'static str {
    KernelPath::from_env()
        .unwrap_or_else(|_| KernelPath::best())
        .name()
}

#[cfg(test)]
#[path = "estimator_tests.rs"]
mod tests;
