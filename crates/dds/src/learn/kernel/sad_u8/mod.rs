//! The 8-bit learner's tile kernel: sums of absolute differences of
//! frame-minor batches of [`BATCH`] bytes. One file per path: `scalar`,
//! `avx512bw` (x86_64 only); [`tile`] is the one dispatch.
#![allow(unsafe_code)]

use super::KernelPath;
pub use crate::learn::estimator_u8::BATCH;

#[cfg(target_arch = "x86_64")]
mod avx512bw;
mod scalar;
/// Window and padded-grid sizes.
pub struct Geom {
    /// Window rows (2R + 1).
    pub rows_w: usize,
    /// Window columns (2C + 1).
    pub cols_w: usize,
    /// Columns of the padded source grid.
    pub padded_cols: usize,
}

/// Cells per tile.
pub const TILE: usize = 16;

/// Add one batch's sums of the cells (r, c0..) whose histories are in
/// `y1` (one BATCH block each) for every offset into `acc` (per cell,
/// storage order: dr-major, dc contiguous). For each dr the tile's
/// source blocks (tile + window columns) stay in L1 while every cell
/// of the tile uses them.
pub fn tile(
    path: KernelPath,
    g: &Geom,
    y1: &[u8],
    y0: &[u8],
    r: usize,
    c0: usize,
    acc: &mut [u64],
) {
    let n = y1.len() / BATCH;
    let no = g.rows_w * g.cols_w;
    assert_eq!(y1.len(), n * BATCH);
    assert_eq!(acc.len(), n * no);
    let need = ((r + g.rows_w - 1) * g.padded_cols + c0 + n - 1 + g.cols_w) * BATCH;
    assert!(y0.len() >= need, "padded source grid covers the window");
    match path {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: an Avx512 path is only made when the CPU has AVX-512BW
        // (KernelPath); the asserts above bound every read and write.
        KernelPath::Avx512 => unsafe { avx512bw::tile(g, y1, y0, r, c0, acc) },
        _ => scalar::tile(g, y1, y0, r, c0, acc),
    }
}
