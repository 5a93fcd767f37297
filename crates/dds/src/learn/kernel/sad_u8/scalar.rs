//! The portable path: plain sums over the batch.

use super::{BATCH, Geom};

/// As [`super::tile`], in plain code.
pub(super) fn tile(g: &Geom, y1: &[u8], y0: &[u8], r: usize, c0: usize, acc: &mut [u64]) {
    let n = y1.len() / BATCH;
    let no = g.rows_w * g.cols_w;
    for dr in 0..g.rows_w {
        for t in 0..n {
            let a = &y1[t * BATCH..(t + 1) * BATCH];
            let row = ((r + dr) * g.padded_cols + c0 + t) * BATCH;
            for dc in 0..g.cols_w {
                let src = &y0[row + dc * BATCH..row + (dc + 1) * BATCH];
                let s: u64 = a.iter().zip(src).map(|(&x, &y)| x.abs_diff(y) as u64).sum();
                acc[t * no + dr * g.cols_w + dc] += s;
            }
        }
    }
}
