//! The portable path: plain loops, the same arithmetic in the same order.
#![allow(unsafe_code)]

use super::{Kernel, LANES, Task};

/// Scalar group over `lanes` lanes.
#[inline(always)]
unsafe fn scalar_group<const G: usize>(t: &Task, lanes: usize) {
    for k in 0..G {
        for l in 0..lanes {
            // SAFETY: in bounds by the caller's contract.
            unsafe {
                let a = t.block.add(k * t.cols_p + l);
                let mut v = *a;
                for f in 0..t.frames {
                    let y1 = *t.y1.add(f * t.y1_stride + l);
                    let y0 = *t.y0.add(f * t.y0_stride + k + l);
                    v += (y1 - y0).abs();
                }
                *a = v;
            }
        }
    }
}

pub(super) struct Scalar;
impl Kernel for Scalar {
    const MAX_G: usize = 8;
    #[inline(always)]
    unsafe fn group<const G: usize>(t: &Task) {
        // SAFETY: the caller's contract.
        unsafe { scalar_group::<G>(t, LANES) }
    }
    #[inline(always)]
    unsafe fn group8<const G: usize>(t: &Task) {
        // SAFETY: the caller's contract.
        unsafe { scalar_group::<G>(t, 8) }
    }
}
