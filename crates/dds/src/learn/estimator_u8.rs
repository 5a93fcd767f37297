//! The exact 8-bit DDS learner: the same algorithm as
//! [`crate::estimator::DdsEstimator`] (φ(i) the argmin over the window of
//! `Σ |y_{k+1}[i] − y_k[i']|`, Γ the minimum mean cost, ties toward zero
//! displacement) for observations that are 8-bit images (cameras, quantised
//! logs). Sums are integers, so the result is exact and independent of
//! batching, order and thread count; Γ is reported in the [0, 1] scale
//! (`cost / 255`).
//!
//! Conventions (see [`crate::diffeo`]): φ is a pull-back,
//! `y_{k+1}[i] ≈ y_k[φ(i)]`; larger Γ means less certain.
//!
//! # Layout and speed
//! Tuples are buffered per command in batches of [`BATCH`] frames stored
//! *frame-minor*: for every cell its [`BATCH`] values are contiguous, so a
//! cell's history is four 64-byte vectors. The cost of one (cell, offset)
//! pair over a whole batch is then a sum of absolute differences *along
//! the frames*, which `vpsadbw` computes 64 bytes at a time (AVX-512BW);
//! four offsets' partial sums are packed into 16-bit fields and reduced
//! together. Per 64 cell × offset × frame triples that is one load and one
//! `vpsadbw` plus a share of the reduction, against four instructions per
//! 16 in the f32 learner. The source values are kept on a grid padded by
//! the window (wrapped on wrapping axes, 0 beyond bounded ones: those
//! entries are never chosen), so every offset of a row is contiguous.
//! Without AVX-512BW a portable loop computes the same integers.
//!
//! Memory: [`BYTES_PER_CELL_PER_WINDOW_CELL`] (8, a `u64` sum) bytes per
//! cell per window cell per command, plus `2 · BATCH` bytes per (padded)
//! cell per command of buffers.

use super::kernel::{KernelPath, sad_u8};
use crate::diffeo::Diffeo;
use crate::domain::Domain;
use crate::estimator::{SearchWindow, WindowError, check_window};
use rayon::prelude::*;

/// Frames per batch: four 64-byte vectors per cell. With at most
/// 255 · 4 · 64 per lane of `vpsadbw` and 8 lanes, a batch's sum of one
/// pair fits the 16-bit field it is packed into.
pub const BATCH: usize = 256;

/// Accumulator bytes per cell per window cell (one `u64` sum).
pub const BYTES_PER_CELL_PER_WINDOW_CELL: usize = 8;

/// Bytes a [`DdsEstimatorU8`] on `domain` with `window` and `n_commands`
/// commands would hold ([`DdsEstimatorU8::memory_bytes`] before
/// allocating), saturating instead of overflowing.
pub fn memory_bytes(domain: &Domain, window: &SearchWindow, n_commands: usize) -> u64 {
    let n = domain.len() as u64;
    let pr = (domain.rows.len as u64).saturating_add(2 * window.rows as u64);
    let pc = (domain.cols.len as u64).saturating_add(2 * window.cols as u64);
    let offsets = (2 * window.rows as u64 + 1).saturating_mul(2 * window.cols as u64 + 1);
    let b = BATCH as u64;
    let acc = n
        .saturating_mul(offsets)
        .saturating_mul(BYTES_PER_CELL_PER_WINDOW_CELL as u64);
    let buffers = n
        .saturating_mul(3 * b)
        .saturating_add(pr.saturating_mul(pc).saturating_mul(b));
    acc.saturating_add(buffers)
        .saturating_mul(n_commands as u64)
}

#[derive(Clone, Debug)]
struct Stats {
    /// Sums, laid out (cell, offset).
    acc: Vec<u64>,
    count: u64,
    pending: usize,
    /// Buffered tuples as they came, (frame, cell).
    in0: Vec<u8>,
    in1: Vec<u8>,
    /// At a flush, y0 on the padded grid, (padded cell, frame).
    y0: Vec<u8>,
    /// At a flush, y1, (cell, frame).
    y1: Vec<u8>,
}

/// The exact 8-bit learner over a fixed command alphabet.
#[derive(Clone, Debug)]
pub struct DdsEstimatorU8 {
    domain: Domain,
    window: SearchWindow,
    /// Padded grid: (rows + 2R) × (cols + 2C).
    padded_cols: usize,
    /// For each padded cell, the domain cell it holds.
    padded_src: Vec<Option<u32>>,
    /// Offsets `(dr, dc, storage index)`, smallest displacement first.
    priority: Vec<(i32, i32, usize)>,
    stats: Vec<Stats>,
    pub(crate) kernel: KernelPath,
    still_preference: f32,
    aggregation: super::aggregate::Aggregation,
}

fn wrap_or_none(x: i64, len: usize, wraps: bool) -> Option<usize> {
    if wraps {
        Some(x.rem_euclid(len as i64) as usize)
    } else {
        (0..len as i64).contains(&x).then_some(x as usize)
    }
}

impl DdsEstimatorU8 {
    /// A learner for `n_commands` commands on `domain` with `window`.
    pub fn new(
        domain: Domain,
        window: SearchWindow,
        n_commands: usize,
    ) -> Result<Self, WindowError> {
        check_window(&domain, &window)?;
        let (rr, cr) = (window.rows as i32, window.cols as i32);
        let priority = window.by_displacement();
        let pr = domain.rows.len + 2 * window.rows;
        let pc = domain.cols.len + 2 * window.cols;
        let mut padded_src = Vec::with_capacity(pr * pc);
        for r in 0..pr {
            for c in 0..pc {
                let sr = wrap_or_none(r as i64 - rr as i64, domain.rows.len, domain.rows.wraps);
                let sc = wrap_or_none(c as i64 - cr as i64, domain.cols.len, domain.cols.wraps);
                padded_src.push(match (sr, sc) {
                    (Some(a), Some(b)) => Some(domain.cell(a, b) as u32),
                    _ => None,
                });
            }
        }
        let n = domain.len();
        let stats = (0..n_commands)
            .map(|_| Stats {
                acc: vec![0; n * priority.len()],
                count: 0,
                pending: 0,
                in0: vec![0; n * BATCH],
                in1: vec![0; n * BATCH],
                y0: vec![0; pr * pc * BATCH],
                y1: vec![0; n * BATCH],
            })
            .collect();
        Ok(DdsEstimatorU8 {
            domain,
            window,
            padded_cols: pc,
            padded_src,
            priority,
            stats,
            kernel: KernelPath::from_env()
                .unwrap_or_else(|_| KernelPath::best())
                .for_u8(),
            still_preference: 0.0,
            aggregation: Default::default(),
        })
    }

    /// Prefer zero displacement, as
    /// [`DdsEstimator::with_still_preference`](crate::estimator::DdsEstimator::with_still_preference).
    pub fn with_still_preference(mut self, p: f32) -> Self {
        self.still_preference = p.clamp(0.0, 0.999);
        self
    }

    /// Pool costs over neighbouring cells before the argmin, as
    /// [`DdsEstimator::with_aggregation`](crate::estimator::DdsEstimator::with_aggregation).
    pub fn with_aggregation(mut self, a: super::aggregate::Aggregation) -> Self {
        self.aggregation = a;
        self
    }

    /// The accumulation path in use: "avx512bw" or "scalar".
    pub fn kernel_path(&self) -> &'static str {
        self.kernel.name()
    }

    /// Tuples seen for each command (including buffered ones).
    pub fn counts(&self) -> Vec<u64> {
        self.stats
            .iter()
            .map(|s| s.count + s.pending as u64)
            .collect()
    }

    /// Bytes of estimator state (accumulators and buffers).
    pub fn memory_bytes(&self) -> usize {
        self.stats
            .iter()
            .map(|s| {
                s.acc.len() * BYTES_PER_CELL_PER_WINDOW_CELL
                    + s.in0.len()
                    + s.in1.len()
                    + s.y0.len()
                    + s.y1.len()
            })
            .sum()
    }

    /// Feed one training tuple of 8-bit images.
    pub fn update(&mut self, command: usize, y0: &[u8], y1: &[u8]) {
        let n = self.domain.len();
        assert_eq!(y0.len(), n, "y0 size must equal the domain size");
        assert_eq!(y1.len(), n, "y1 size must equal the domain size");
        let s = &mut self.stats[command];
        let f = s.pending;
        s.in0[f * n..(f + 1) * n].copy_from_slice(y0);
        s.in1[f * n..(f + 1) * n].copy_from_slice(y1);
        s.pending += 1;
        if s.pending == BATCH {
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
        if s.pending == 0 {
            return;
        }
        let cols = self.domain.cols.len;
        let no = self.priority.len();
        let geom = sad_u8::Geom {
            rows_w: 2 * self.window.rows + 1,
            cols_w: 2 * self.window.cols + 1,
            padded_cols: self.padded_cols,
        };
        // transpose the buffered frames to (cell, frame), padding y0 by the
        // window; slots of a partial batch read 0 in both
        let n = self.domain.len();
        let pending = s.pending;
        let pc = self.padded_cols;
        let (in0, in1) = (&s.in0, &s.in1);
        let src = &self.padded_src;
        s.y0.par_chunks_mut(pc * BATCH)
            .enumerate()
            .for_each(|(pr, out)| {
                out.fill(0);
                for f in 0..pending {
                    let frame = &in0[f * n..(f + 1) * n];
                    for (x, s) in src[pr * pc..(pr + 1) * pc].iter().enumerate() {
                        if let Some(s) = s {
                            out[x * BATCH + f] = frame[*s as usize];
                        }
                    }
                }
            });
        s.y1.par_chunks_mut(cols * BATCH)
            .enumerate()
            .for_each(|(r, out)| {
                out.fill(0);
                for f in 0..pending {
                    let frame = &in1[f * n + r * cols..f * n + (r + 1) * cols];
                    for (x, &v) in frame.iter().enumerate() {
                        out[x * BATCH + f] = v;
                    }
                }
            });
        let (y0, y1) = (&s.y0, &s.y1);
        let kernel = self.kernel;
        s.acc
            .par_chunks_mut(cols * no)
            .enumerate()
            .for_each(|(r, acc_r)| {
                // tiles of cells: their source blocks for one dr stay in L1
                let mut c0 = 0;
                while c0 < cols {
                    let c1 = (c0 + sad_u8::TILE).min(cols);
                    sad_u8::tile(
                        kernel,
                        &geom,
                        &y1[(r * cols + c0) * BATCH..(r * cols + c1) * BATCH],
                        y0,
                        r,
                        c0,
                        &mut acc_r[c0 * no..c1 * no],
                    );
                    c0 = c1;
                }
            });
        s.count += s.pending as u64;
        s.pending = 0;
    }

    /// The summed cost of offset `(dr, dc)` at cell `i` (after a flush):
    /// `Σ_tuples |y1[i] − y0[i + (dr, dc)]|`, in 8-bit units.
    pub fn sum(&mut self, command: usize, i: usize, dr: i32, dc: i32) -> u64 {
        self.flush_command(command);
        self.stats[command].acc[i * self.priority.len() + self.window.index(dr, dc)]
    }

    /// The current estimate for `command`: φ the argmin of the cost over
    /// the window (ties toward the smallest displacement), Γ the minimum
    /// mean cost on the [0, 1] scale. `None` without tuples.
    pub fn estimate(&mut self, command: usize) -> Option<Diffeo> {
        self.estimate_with_margin(command).map(|(m, _)| m)
    }

    /// As [`DdsEstimatorU8::estimate`], with the margin of the argmin per
    /// cell (second-lowest minus lowest mean cost, [0, 1] scale), as
    /// [`DdsEstimator::estimate_with_margin`](crate::estimator::DdsEstimator::estimate_with_margin).
    pub fn estimate_with_margin(&mut self, command: usize) -> Option<(Diffeo, Vec<f32>)> {
        self.flush_command(command);
        let s = &self.stats[command];
        if s.count == 0 {
            return None;
        }
        let d = self.domain;
        let no = self.priority.len();
        let o0 = self.window.index(0, 0);
        let scale = 1.0 / (s.count as f64 * 255.0);
        let pref = self.still_preference as f64;
        let raw = |i: usize, o: usize| s.acc[i * no + o];
        let pooled = super::aggregate::aggregated(&self.aggregation, d, no, |i, o| {
            let (r, c) = d.coords(i);
            let (dr, dc) = self.window.offset_of(o);
            d.offset(r, c, dr, dc).map(|_| raw(i, o) as f64)
        });
        // the cost the argmin compares: pooled over neighbours, or the
        // cell's own (exact in f64: sums stay below 2^53)
        let cost = |i: usize, o: usize| match &pooled {
            Some(p) => p[i * no + o].unwrap_or(f64::INFINITY),
            None => raw(i, o) as f64,
        };
        let res: Vec<(u32, f32, f32)> = (0..d.len())
            .into_par_iter()
            .map(|i| {
                let (r, c) = d.coords(i);
                let mut best: Option<(f64, usize, usize)> = None;
                let mut second = f64::INFINITY;
                for &(dr, dc, o) in &self.priority {
                    let Some(src) = d.offset(r, c, dr, dc) else {
                        continue;
                    };
                    let v = cost(i, o);
                    match best {
                        Some((b, _, _)) if v >= b => second = second.min(v),
                        Some((b, _, _)) => {
                            second = b;
                            best = Some((v, src, o));
                        }
                        None => best = Some((v, src, o)),
                    }
                }
                // kept by the preference alone (a move was best): margin 0;
                // where staying is the plain argmin, the usual margin
                if let Some((b, _, o)) = best
                    && pref > 0.0
                    && o != o0
                    && b >= (1.0 - pref) * cost(i, o0)
                {
                    return (i as u32, (raw(i, o0) as f64 * scale) as f32, 0.0);
                }
                match best {
                    Some((v, src, o)) => {
                        let margin = if second == f64::INFINITY {
                            0.0
                        } else {
                            ((second - v) * scale) as f32
                        };
                        // Γ is the cell's own mean cost at the chosen source
                        (src as u32, (raw(i, o) as f64 * scale) as f32, margin)
                    }
                    None => (i as u32, f32::INFINITY, 0.0),
                }
            })
            .collect();
        Some((
            Diffeo::from_parts(
                d,
                res.iter().map(|x| x.0).collect(),
                res.iter().map(|x| x.1).collect(),
            ),
            res.iter().map(|x| x.2).collect(),
        ))
    }

    /// The sub-cell flow of `map` (this learner's estimate for `command`),
    /// as [`DdsEstimator::flow`](crate::estimator::DdsEstimator::flow).
    pub fn flow(&mut self, command: usize, map: &Diffeo) -> Option<crate::flow::Flow> {
        self.flush_command(command);
        let s = &self.stats[command];
        if s.count == 0 {
            return None;
        }
        let no = self.priority.len();
        Some(crate::estimator::refined_flow(map, self.window, |i, o| {
            s.acc[i * no + o] as f64 / (s.count as f64 * 255.0)
        }))
    }

    /// The mean one-step change of the signal, [0, 1] scale (the cost of
    /// the zero displacement averaged over cells), as
    /// [`DdsEstimator::still_cost`](crate::estimator::DdsEstimator::still_cost).
    pub fn still_cost(&mut self, command: usize) -> Option<f64> {
        self.flush_command(command);
        let s = &self.stats[command];
        if s.count == 0 {
            return None;
        }
        let no = self.priority.len();
        let o0 = self.window.index(0, 0);
        let total: u64 = (0..self.domain.len()).map(|i| s.acc[i * no + o0]).sum();
        Some(total as f64 / (s.count as f64 * 255.0 * self.domain.len() as f64))
    }
}

impl DdsEstimatorU8 {
    /// Every command's sums in 8-bit units, laid out (command, cell,
    /// offset) as [`DdsEstimator::sums`](crate::estimator::DdsEstimator::sums)
    /// (0 where the source is outside the domain), and the tuple counts.
    pub fn sums(&mut self) -> (Vec<u64>, Vec<u64>) {
        self.flush();
        let (d, no) = (self.domain, self.priority.len());
        let mut out = Vec::with_capacity(self.stats.len() * d.len() * no);
        for s in &self.stats {
            out.extend_from_slice(&s.acc);
        }
        for (k, v) in out.iter_mut().enumerate() {
            let (r, c) = d.coords(k / no % d.len());
            let (dr, dc) = self.window.offset_of(k % no);
            if d.offset(r, c, dr, dc).is_none() {
                *v = 0;
            }
        }
        (out, self.counts())
    }

    /// Replace every command's sums and counts, laid out as
    /// [`DdsEstimatorU8::sums`] gives them (buffered tuples are dropped).
    pub fn set_sums(&mut self, sums: &[u64], counts: &[u64]) {
        let per = self.domain.len() * self.priority.len();
        assert_eq!(sums.len(), self.stats.len() * per, "sums size");
        assert_eq!(counts.len(), self.stats.len(), "counts size");
        for (j, s) in self.stats.iter_mut().enumerate() {
            s.acc.copy_from_slice(&sums[j * per..(j + 1) * per]);
            s.count = counts[j];
            s.pending = 0;
        }
    }
}

/// Quantise a value of `[lo, hi]` to 8 bits (`round(255 (v − lo)/(hi − lo))`,
/// clamped; non-finite values read 0).
pub fn quantise(v: f32, lo: f32, hi: f32) -> u8 {
    if !v.is_finite() {
        return 0;
    }
    (((v - lo) / (hi - lo)).clamp(0.0, 1.0) * 255.0).round() as u8
}

/// The machine's limit for this learner's loop: (cell, offset, frame)
/// triples per second of the tile kernel on L1-resident data (4 cells, 16
/// offsets, one batch), one thread.
pub fn kernel_peak_pairs_per_s() -> f64 {
    let g = sad_u8::Geom {
        rows_w: 1,
        cols_w: 16,
        padded_cols: 20,
    };
    let y1: Vec<u8> = (0..4 * BATCH).map(|i| (i * 7 % 251) as u8).collect();
    let y0: Vec<u8> = (0..20 * BATCH).map(|i| (i * 13 % 241) as u8).collect();
    let mut acc = vec![0u64; 4 * 16];
    let path = KernelPath::from_env()
        .unwrap_or_else(|_| KernelPath::best())
        .for_u8();
    let calls = 20_000;
    let mut best = 0.0f64;
    for _ in 0..5 {
        let t = std::time::Instant::now();
        for _ in 0..calls {
            sad_u8::tile(path, &g, std::hint::black_box(&y1), &y0, 0, 0, &mut acc);
        }
        let secs = t.elapsed().as_secs_f64();
        best = best.max((calls * 4 * 16 * BATCH) as f64 / secs);
    }
    std::hint::black_box(&acc);
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    fn plain(
        d: Domain,
        w: SearchWindow,
        tuples: &[(Vec<u8>, Vec<u8>)],
        i: usize,
        dr: i32,
        dc: i32,
    ) -> Option<u64> {
        let (r, c) = d.coords(i);
        let src = d.offset(r, c, dr, dc)?;
        Some(
            tuples
                .iter()
                .map(|(a, b)| b[i].abs_diff(a[src]) as u64)
                .sum(),
        )
        .filter(|_| dr.unsigned_abs() as usize <= w.rows && dc.unsigned_abs() as usize <= w.cols)
    }

    /// The memory estimate by hand, equal to a built learner's: 3 × 20
    /// cells, window 1 × 3 (21 offsets, padded image 5 × 26), two
    /// commands: u64 sums 60·21·8 B, three 60-cell buffers and one padded
    /// image per batch slot (256).
    #[test]
    fn memory_estimate_by_hand() {
        let d = Domain::new_2d(3, true, 20, false);
        let w = SearchWindow { rows: 1, cols: 3 };
        let per = 60 * 21 * 8 + 60 * 3 * 256 + 5 * 26 * 256;
        assert_eq!(memory_bytes(&d, &w, 2), 2 * per);
        let est = DdsEstimatorU8::new(d, w, 2).unwrap();
        assert_eq!(est.memory_bytes() as u64, 2 * per);
        let huge = Domain::new_2d(1 << 40, false, 1 << 20, false);
        assert_eq!(memory_bytes(&huge, &w, 3), u64::MAX);
    }

    /// 8-bit quantisation: `round(255 (v − lo)/(hi − lo))`, clamped;
    /// non-finite values read 0.
    #[test]
    fn quantise_rounds_clamps_and_zeroes_non_finite_values() {
        assert_eq!(quantise(5.0, 0.0, 10.0), 128, "127.5 rounds up");
        assert_eq!(quantise(3.0, 2.0, 6.0), 64, "63.75");
        assert_eq!(quantise(9.0, 2.0, 6.0), 255);
        assert_eq!(quantise(-1.0, 2.0, 6.0), 0);
        assert_eq!(quantise(6.0, 2.0, 6.0), 255);
        assert_eq!(quantise(f32::NAN, 0.0, 1.0), 0);
        assert_eq!(quantise(f32::INFINITY, 0.0, 1.0), 0);
    }

    /// `still_cost`: the zero displacement's cost per cell and tuple on the
    /// [0, 1] scale, by hand: two tuples with changes 255 and 51 over 3
    /// cells give 306 / (2 · 255 · 3) = 0.2.
    #[test]
    fn still_cost_by_hand() {
        let d = Domain::new_1d(3, false);
        let mut e = DdsEstimatorU8::new(d, SearchWindow { rows: 0, cols: 1 }, 1).unwrap();
        assert_eq!(e.still_cost(0), None, "no tuple yet");
        e.update(0, &[0, 255, 0], &[255, 255, 0]);
        e.update(0, &[10, 10, 10], &[10, 61, 10]);
        assert!((e.still_cost(0).unwrap() - 0.2).abs() < 1e-12);
    }

    #[test]
    fn sums_equal_the_plain_algorithm_on_every_path() {
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(7);
        // says which paths run; under CI, fails if an expected one is missing
        crate::learn::kernel::tested_paths("u8 kernels compared with the plain sums");
        for (d, w, n) in [
            (
                Domain::new_2d(9, true, 13, false),
                SearchWindow { rows: 2, cols: 3 },
                300,
            ),
            (
                Domain::new_2d(7, false, 11, true),
                SearchWindow { rows: 3, cols: 5 },
                40,
            ),
            (
                Domain::new_1d(20, true),
                SearchWindow { rows: 0, cols: 4 },
                600,
            ),
        ] {
            let tuples: Vec<(Vec<u8>, Vec<u8>)> = (0..n)
                .map(|_| {
                    let a = (0..d.len()).map(|_| rng.random_range(0..=255u8)).collect();
                    let b = (0..d.len()).map(|_| rng.random_range(0..=255u8)).collect();
                    (a, b)
                })
                .collect();
            let mut fast = DdsEstimatorU8::new(d, w, 1).unwrap();
            #[cfg(target_arch = "x86_64")]
            if is_x86_feature_detected!("avx512bw") && std::env::var("DIFFEOLAB_KERNEL").is_err() {
                assert_eq!(fast.kernel_path(), "avx512");
            }
            for (a, b) in &tuples {
                fast.update(0, a, b);
            }
            // the portable path on the same data
            let mut slow = DdsEstimatorU8::new(d, w, 1).unwrap();
            slow.kernel = KernelPath::Scalar;
            for (a, b) in &tuples {
                slow.update(0, a, b);
            }
            eprintln!(
                "u8 kernels compared with the plain sums ({}x{}): {} and {}",
                d.rows.len,
                d.cols.len,
                fast.kernel_path(),
                slow.kernel_path()
            );
            if fast.kernel_path() == slow.kernel_path() {
                eprintln!("  (no AVX-512BW here: only the scalar path was tested)");
            }
            for i in 0..d.len() {
                for dr in -(w.rows as i32)..=w.rows as i32 {
                    for dc in -(w.cols as i32)..=w.cols as i32 {
                        if let Some(p) = plain(d, w, &tuples, i, dr, dc) {
                            assert_eq!(fast.sum(0, i, dr, dc), p, "cell {i} offset ({dr}, {dc})");
                            assert_eq!(slow.sum(0, i, dr, dc), p);
                        }
                    }
                }
            }
            assert_eq!(fast.estimate(0), slow.estimate(0));
            assert_eq!(fast.counts(), vec![n as u64]);
        }
    }

    /// Margins and `still_preference` of the 8-bit learner, exact: one
    /// tuple on a ring of 5, window ±1, costs per cell in the tie order
    /// (stay, from the left, from the right):
    /// cell 0: 200, 150, 100 — each a new best; margin 150 − 100;
    /// cell 2: 0, 90, 30 — the second is not the first runner-up: 30;
    /// cell 3: 35, 5, 5 — an exact tie with staying: stays, margin 0.
    #[test]
    fn margins_and_still_preference_are_exact() {
        let d = Domain::new_1d(5, true);
        let y0 = [0u8, 100, 10, 40, 50];
        let y1 = [200u8, 0, 10, 45, 0];
        let run = |p: f32| {
            let mut est = DdsEstimatorU8::new(d, SearchWindow { rows: 0, cols: 1 }, 1)
                .unwrap()
                .with_still_preference(p);
            est.update(0, &y0, &y1);
            assert_eq!(est.sum(0, 0, 0, 0), 200);
            assert_eq!(est.sum(0, 0, 0, -1), 150);
            assert_eq!(est.sum(0, 0, 0, 1), 100);
            est.estimate_with_margin(0).unwrap()
        };
        let s = |v: u32| (v as f64 / 255.0) as f32;
        let (m, margin) = run(0.0);
        assert_eq!((m.map()[0], m.gamma()[0], margin[0]), (1, s(100), s(50)));
        assert_eq!((m.map()[2], m.gamma()[2], margin[2]), (2, 0.0, s(30)));
        assert_eq!((m.map()[3], m.gamma()[3], margin[3]), (3, s(5), 0.0));
        // the f32 learner on the same values finds the same margins
        let f = |v: &[u8]| v.iter().map(|&x| x as f32 / 255.0).collect::<Vec<_>>();
        let mut e32 =
            crate::estimator::DdsEstimator::new(d, SearchWindow { rows: 0, cols: 1 }, 1).unwrap();
        e32.update(0, &f(&y0), &f(&y1));
        let (m32, margin32) = e32.estimate_with_margin(0).unwrap();
        assert_eq!(m32.map(), m.map());
        for (a, b) in margin32.iter().zip(&margin) {
            assert!((a - b).abs() < 1e-6, "{a} vs {b}");
        }
        // 100 < (1 − 0.49) · 200: moves; 100 ≥ (1 − 0.5) · 200: stays,
        // with the cost of staying as Γ and margin 0
        let (m, margin) = run(0.49);
        assert_eq!((m.map()[0], m.gamma()[0], margin[0]), (1, s(100), s(50)));
        let (m, margin) = run(0.5);
        assert_eq!((m.map()[0], m.gamma()[0], margin[0]), (0, s(200), 0.0));
        // cell 2's plain argmin is staying: it keeps its margin, so a
        // preference never makes a clearly still cell unknown
        assert_eq!((m.map()[2], m.gamma()[2], margin[2]), (2, 0.0, s(30)));
        // the f32 learner keeps and zeroes the same cells
        let mut e32 = crate::estimator::DdsEstimator::new(d, SearchWindow { rows: 0, cols: 1 }, 1)
            .unwrap()
            .with_still_preference(0.5);
        e32.update(0, &f(&y0), &f(&y1));
        let (m32, margin32) = e32.estimate_with_margin(0).unwrap();
        assert_eq!(m32.map(), m.map());
        for (a, b) in margin32.iter().zip(&margin) {
            assert!((a - b).abs() < 1e-6, "{a} vs {b}");
        }
    }

    #[test]
    fn recovers_a_shift_and_agrees_with_the_f32_learner() {
        let d = Domain::new_2d(12, true, 16, false);
        let w = SearchWindow { rows: 2, cols: 2 };
        let truth = Diffeo::translation(d, 1, -2);
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(3);
        let mut est = DdsEstimatorU8::new(d, w, 1).unwrap();
        let mut f32est = crate::estimator::DdsEstimator::new(d, w, 1).unwrap();
        for _ in 0..20 {
            let y0: Vec<u8> = (0..d.len()).map(|_| rng.random_range(0..=255u8)).collect();
            let y1: Vec<u8> = truth.map().iter().map(|&s| y0[s as usize]).collect();
            est.update(0, &y0, &y1);
            let f = |v: &[u8]| v.iter().map(|&x| x as f32 / 255.0).collect::<Vec<_>>();
            f32est.update(0, &f(&y0), &f(&y1));
        }
        let phi = est.estimate(0).unwrap();
        let (r, _) = (0..d.len()).partition::<Vec<_>, _>(|&i| truth.gamma()[i] == 0.0);
        for &i in &r {
            assert_eq!(phi.map()[i], truth.map()[i], "cell {i}");
            assert_eq!(phi.gamma()[i], 0.0);
        }
        assert_eq!(phi.map(), f32est.estimate(0).unwrap().map());
    }
}
