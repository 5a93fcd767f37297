//! The AVX-512 path: 16-lane `zmm` groups of up to 16 window columns.
#![allow(unsafe_code)]

use super::{Geometry, Kernel, Task};

pub(super) struct Avx512;
impl Kernel for Avx512 {
    // 16 accumulators + y1 + a temporary of the 32 zmm registers
    const MAX_G: usize = 16;
    #[inline]
    #[target_feature(enable = "avx512f")]
    unsafe fn group<const G: usize>(t: &Task) {
        use std::arch::x86_64::*;
        // SAFETY: pointers in bounds by the caller's contract; avx512f
        // is enabled on this function.
        unsafe {
            let mut acc = [_mm512_setzero_ps(); G];
            for (k, a) in acc.iter_mut().enumerate() {
                *a = _mm512_loadu_ps(t.block.add(k * t.cols_p));
            }
            for f in 0..t.frames {
                let y1 = _mm512_loadu_ps(t.y1.add(f * t.y1_stride));
                let y0 = t.y0.add(f * t.y0_stride);
                for (k, a) in acc.iter_mut().enumerate() {
                    let d = _mm512_sub_ps(y1, _mm512_loadu_ps(y0.add(k)));
                    *a = _mm512_add_ps(*a, _mm512_abs_ps(d));
                }
            }
            for (k, a) in acc.iter().enumerate() {
                _mm512_storeu_ps(t.block.add(k * t.cols_p), *a);
            }
        }
    }
    #[inline]
    #[target_feature(enable = "avx512f")]
    unsafe fn group8<const G: usize>(t: &Task) {
        // SAFETY: the caller's contract; avx512f implies avx2.
        unsafe { super::avx2::pass8::<G>(t, 0) }
    }
}

#[target_feature(enable = "avx512f")]
pub(super) fn row(
    acc_r: &mut [f32],
    r: usize,
    g: &Geometry,
    y0s: &[f32],
    y1s: &[f32],
    frames: usize,
    batch: usize,
) {
    super::row_body::<Avx512>(acc_r, r, g, y0s, y1s, frames, batch)
}

#[target_feature(enable = "avx512f")]
pub(super) fn time(t: &Task, calls: usize) -> f64 {
    super::time_group::<Avx512>(t, calls)
}
