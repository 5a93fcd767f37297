//! The AVX-512BW path: `vpsadbw` along 256 frames, four offsets packed
//! into 16-bit fields of one reduction.
#![allow(unsafe_code)]

use super::{BATCH, Geom};
use std::arch::x86_64::*;

#[inline(always)]
unsafe fn sad4(a: &[__m512i; 4], p: *const u8) -> __m512i {
    // SAFETY: p is valid for BATCH bytes (caller).
    unsafe {
        let s0 = _mm512_sad_epu8(a[0], _mm512_loadu_si512(p as *const _));
        let s1 = _mm512_sad_epu8(a[1], _mm512_loadu_si512(p.add(64) as *const _));
        let s2 = _mm512_sad_epu8(a[2], _mm512_loadu_si512(p.add(128) as *const _));
        let s3 = _mm512_sad_epu8(a[3], _mm512_loadu_si512(p.add(192) as *const _));
        _mm512_add_epi64(_mm512_add_epi64(s0, s1), _mm512_add_epi64(s2, s3))
    }
}

/// # Safety
/// AVX-512BW available; bounds checked by the caller.
#[target_feature(enable = "avx512bw,avx512f")]
pub unsafe fn tile(g: &Geom, y1: &[u8], y0: &[u8], r: usize, c0: usize, acc: &mut [u64]) {
    let n = y1.len() / BATCH;
    let no = g.rows_w * g.cols_w;
    // SAFETY: bounds asserted by the caller; unaligned loads.
    unsafe {
        for dr in 0..g.rows_w {
            let base = y0.as_ptr().add(((r + dr) * g.padded_cols + c0) * BATCH);
            for t in 0..n {
                let p1 = y1.as_ptr().add(t * BATCH);
                let a = [
                    _mm512_loadu_si512(p1 as *const _),
                    _mm512_loadu_si512(p1.add(64) as *const _),
                    _mm512_loadu_si512(p1.add(128) as *const _),
                    _mm512_loadu_si512(p1.add(192) as *const _),
                ];
                let row = base.add(t * BATCH);
                let out = acc.as_mut_ptr().add(t * no + dr * g.cols_w);
                let mut k = 0;
                // four offsets at a time: each field sums at most
                // 8 lanes · 32 bytes · 255 = 65280, so 16-bit
                // fields do not carry
                while k + 4 <= g.cols_w {
                    let s0 = sad4(&a, row.add(k * BATCH));
                    let s1 = sad4(&a, row.add((k + 1) * BATCH));
                    let s2 = sad4(&a, row.add((k + 2) * BATCH));
                    let s3 = sad4(&a, row.add((k + 3) * BATCH));
                    let p = _mm512_add_epi64(
                        _mm512_add_epi64(s0, _mm512_slli_epi64(s1, 16)),
                        _mm512_add_epi64(_mm512_slli_epi64(s2, 32), _mm512_slli_epi64(s3, 48)),
                    );
                    let t = _mm512_reduce_add_epi64(p) as u64;
                    *out.add(k) += t & 0xffff;
                    *out.add(k + 1) += (t >> 16) & 0xffff;
                    *out.add(k + 2) += (t >> 32) & 0xffff;
                    *out.add(k + 3) += t >> 48;
                    k += 4;
                }
                // the 1–3 leftover offsets, packed and reduced together
                let left = g.cols_w - k;
                if left > 0 {
                    let mut p = sad4(&a, row.add(k * BATCH));
                    if left > 1 {
                        let s1 = sad4(&a, row.add((k + 1) * BATCH));
                        p = _mm512_add_epi64(p, _mm512_slli_epi64(s1, 16));
                    }
                    if left > 2 {
                        let s2 = sad4(&a, row.add((k + 2) * BATCH));
                        p = _mm512_add_epi64(p, _mm512_slli_epi64(s2, 32));
                    }
                    let t = _mm512_reduce_add_epi64(p) as u64;
                    for m in 0..left {
                        *out.add(k + m) += (t >> (16 * m)) & 0xffff;
                    }
                }
            }
        }
    }
}
