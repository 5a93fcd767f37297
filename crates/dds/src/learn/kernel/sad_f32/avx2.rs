//! The AVX2 path: 8-lane `ymm` passes, two per 16-lane group.
#![allow(unsafe_code)]

use super::{Geometry, Kernel, Task};

/// One 8-lane pass of a group at lane offset `h` (AVX2 instructions,
/// also available under AVX-512).
#[inline(always)]
pub(super) unsafe fn pass8<const G: usize>(t: &Task, h: usize) {
    use std::arch::x86_64::*;
    // SAFETY: pointers in bounds by the caller's contract; the caller
    // runs with avx2 (or avx512f, which implies it) enabled.
    unsafe {
        let sign = _mm256_set1_ps(-0.0);
        let mut acc = [_mm256_setzero_ps(); G];
        for (k, a) in acc.iter_mut().enumerate() {
            *a = _mm256_loadu_ps(t.block.add(k * t.cols_p + h));
        }
        for f in 0..t.frames {
            let y1 = _mm256_loadu_ps(t.y1.add(f * t.y1_stride + h));
            let y0 = t.y0.add(f * t.y0_stride + h);
            for (k, a) in acc.iter_mut().enumerate() {
                let d = _mm256_sub_ps(y1, _mm256_loadu_ps(y0.add(k)));
                *a = _mm256_add_ps(*a, _mm256_andnot_ps(sign, d));
            }
        }
        for (k, a) in acc.iter().enumerate() {
            _mm256_storeu_ps(t.block.add(k * t.cols_p + h), *a);
        }
    }
}

pub(super) struct Avx2;
impl Kernel for Avx2 {
    // 8 accumulators + y1 + a temporary of the 16 ymm registers
    const MAX_G: usize = 8;
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn group<const G: usize>(t: &Task) {
        // SAFETY: the caller's contract, two 8-lane halves.
        unsafe {
            pass8::<G>(t, 0);
            pass8::<G>(t, 8);
        }
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn group8<const G: usize>(t: &Task) {
        // SAFETY: the caller's contract.
        unsafe { pass8::<G>(t, 0) }
    }
}

#[target_feature(enable = "avx2")]
pub(super) fn row(
    acc_r: &mut [f32],
    r: usize,
    g: &Geometry,
    y0s: &[f32],
    y1s: &[f32],
    frames: usize,
    batch: usize,
) {
    super::row_body::<Avx2>(acc_r, r, g, y0s, y1s, frames, batch)
}

#[target_feature(enable = "avx2")]
pub(super) fn time(t: &Task, calls: usize) -> f64 {
    super::time_group::<Avx2>(t, calls)
}
