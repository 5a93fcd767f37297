//! The accumulation kernels. A flush is split by domain row; within a row,
//! for each `dr` and each vector of [`LANES`] columns, groups of up to 8
//! window columns `dc` keep their accumulators in vector registers while
//! every buffered tuple streams past: per 16 cell × offset pairs, one load
//! of y0 and a sub, an abs and an add (y1 is loaded once per tuple and
//! group). Three implementations of the same arithmetic: AVX-512 and AVX2
//! intrinsics, chosen at run time, and portable scalar code. Each does, per
//! accumulator entry and in tuple order, `acc += |y1 − y0|` in f32, so all
//! are bitwise identical to the plain algorithm.
//!
//! Each path is its own file: `scalar`, `avx2`, `avx512` (x86_64 only);
//! [`accumulate_row`] is the one dispatch, on the learner's [`KernelPath`].
#![allow(unsafe_code)]

use super::KernelPath;
use crate::learn::estimator::{Geometry, LANES, step_axis};

#[cfg(target_arch = "x86_64")]
mod avx2;
#[cfg(target_arch = "x86_64")]
mod avx512;
mod scalar;
use scalar::Scalar;

/// One register-blocked group: `G` window columns starting at `g0`, the
/// column vector at `c0`, for `frames` buffered tuples.
struct Task {
    /// Accumulator of (g0, c0): entry k at `block + k · cols_p`.
    block: *mut f32,
    cols_p: usize,
    /// y1 of tuple f at `y1 + f · y1_stride`.
    y1: *const f32,
    y1_stride: usize,
    /// y0 source row of tuple f at `y0 + f · y0_stride` (entry k at +k).
    y0: *const f32,
    y0_stride: usize,
    frames: usize,
}

trait Kernel {
    /// The largest group that fits the vector registers.
    const MAX_G: usize;
    /// # Safety
    /// Every pointer of `t` must be valid for the reads and writes the
    /// group makes (16 lanes), and the CPU must have the kernel's
    /// features.
    unsafe fn group<const G: usize>(t: &Task);
    /// The same over 8 lanes.
    /// # Safety
    /// As for [`Kernel::group`], for 8 lanes.
    unsafe fn group8<const G: usize>(t: &Task);
}

/// One domain row of a flush, with kernel `K`: for each row offset (its
/// source rows for every buffered tuple stay in L1 while all column
/// vectors use them; measured ~6 % faster at 31×31 than columns
/// outermost), for each vector of columns, groups of column offsets.
#[inline(always)]
fn row_body<K: Kernel>(
    acc_r: &mut [f32],
    r: usize,
    g: &Geometry,
    y0s: &[f32],
    y1s: &[f32],
    frames: usize,
    batch: usize,
) {
    let rows = g.rows.len;
    let wc = 2 * g.radius.1 + 1;
    // The bounds every task below relies on.
    assert_eq!(acc_r.len(), g.row_stride(), "accumulator row size");
    assert_eq!(y1s.len(), batch * rows * g.cols_p, "buffered y1 size");
    assert_eq!(y0s.len(), batch * rows * g.src_w, "buffered y0 size");
    assert!(r < rows && frames <= batch && g.cols_p % 8 == 0 && g.src_w == g.cols_p + wc - 1);
    for (dri, dr) in (-(g.radius.0 as i32)..=g.radius.0 as i32).enumerate() {
        let Some(sr) = step_axis(g.rows, r, dr) else {
            continue;
        };
        for c0 in (0..g.cols_p).step_by(LANES) {
            let wide = c0 + LANES <= g.cols_p;
            let block = &mut acc_r[dri * wc * g.cols_p..(dri + 1) * wc * g.cols_p];
            let mut g0 = 0;
            while g0 < wc {
                // In bounds, with G ≤ wc − g0 and L = 16 or 8 lanes
                // (8 only for a last chunk with c0 + 8 = cols_p):
                // (g0 + G − 1)·cols_p + c0 + L ≤ wc·cols_p;
                // y1 at (r·batch + f)·cols_p + c0 + LANES ≤ len;
                // y0 at (sr·batch + f)·src_w + c0 + g0 + G − 1 + LANES ≤ len.
                let t = Task {
                    block: block[g0 * g.cols_p + c0..].as_mut_ptr(),
                    cols_p: g.cols_p,
                    y1: y1s[r * batch * g.cols_p + c0..].as_ptr(),
                    y1_stride: g.cols_p,
                    y0: y0s[sr * batch * g.src_w + c0 + g0..].as_ptr(),
                    y0_stride: g.src_w,
                    frames,
                };
                // SAFETY: bounds as above; features checked by the caller.
                unsafe {
                    let gn = (wc - g0).min(K::MAX_G);
                    macro_rules! dispatch {
                        ($($n:literal)*) => {
                            match gn {
                                $($n => if wide { K::group::<$n>(&t) } else { K::group8::<$n>(&t) },)*
                                _ => unreachable!("group sizes are 1..=16"),
                            }
                        };
                    }
                    dispatch!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16)
                }
                g0 += (wc - g0).min(K::MAX_G);
            }
        }
    }
}

/// Accumulate every buffered tuple into domain row `r`'s accumulator.
pub(crate) fn accumulate_row(
    acc_r: &mut [f32],
    r: usize,
    g: &Geometry,
    y0s: &[f32],
    y1s: &[f32],
    frames: usize,
    batch: usize,
) {
    match g.kernel {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `g.kernel` is Avx512 only when the CPU has it (KernelPath).
        KernelPath::Avx512 => unsafe { avx512::row(acc_r, r, g, y0s, y1s, frames, batch) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `g.kernel` is Avx2 only when the CPU has it (KernelPath).
        KernelPath::Avx2 => unsafe { avx2::row(acc_r, r, g, y0s, y1s, frames, batch) },
        _ => row_body::<Scalar>(acc_r, r, g, y0s, y1s, frames, batch),
    }
}

fn time_group<K: Kernel>(t: &Task, calls: usize) -> f64 {
    let start = std::time::Instant::now();
    for _ in 0..calls {
        // SAFETY: the caller made `t` valid and checked the features.
        unsafe { K::group::<16>(t) };
        std::hint::black_box(t.block);
    }
    start.elapsed().as_secs_f64()
}

/// The pair rate of the kernel's innermost block alone, one thread,
/// on data that stays in L1 (32 tuples, 16 window columns, 16 lanes):
/// the machine's limit for this loop.
pub(crate) fn peak_pairs_per_s(path: KernelPath) -> f64 {
    let frames = 32;
    let mut acc = vec![0.0f32; 16 * LANES];
    let y1: Vec<f32> = (0..frames * LANES).map(|i| (i % 13) as f32).collect();
    let y0: Vec<f32> = (0..frames * (LANES + 15))
        .map(|i| (i % 11) as f32)
        .collect();
    let t = Task {
        block: acc.as_mut_ptr(),
        cols_p: LANES,
        y1: y1.as_ptr(),
        y1_stride: LANES,
        y0: y0.as_ptr(),
        y0_stride: LANES + 15,
        frames,
    };
    let calls = 20_000;
    let pairs = (calls * frames * 16 * LANES) as f64;
    let mut best = 0.0f64;
    for _ in 0..5 {
        let secs = match path {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: a KernelPath other than Scalar is only made when the
            // CPU has it.
            KernelPath::Avx512 => unsafe { avx512::time(&t, calls) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as above.
            KernelPath::Avx2 => unsafe { avx2::time(&t, calls) },
            _ => time_group::<Scalar>(&t, calls),
        };
        best = best.max(pairs / secs);
    }
    best
}
