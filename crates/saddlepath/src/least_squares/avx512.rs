//! Four of the QR's dot products at once on AVX-512F.
//!
//! A reflection takes a dot product of `v` with every later column. One at a time, each is a
//! chain of additions that waits on itself (two registers of partial sums over a thousand rows);
//! four at a time, the chains overlap and `v` is read once for all four. Each dot product is
//! [`super::dot`] exactly: the same sixteen partial sums, the same tail, the same tree.

use core::arch::x86_64::{
    __m512d, _mm512_add_pd, _mm512_loadu_pd, _mm512_mul_pd, _mm512_setzero_pd, _mm512_storeu_pd,
};

use super::PARTIAL_SUMS;

/// Eight values from the start of `v` (which holds at least eight).
#[target_feature(enable = "avx512f")]
#[inline]
fn load(v: &[f64]) -> __m512d {
    let eight = &v[..8];
    // SAFETY: `eight` holds eight `f64`s, the unaligned load reads exactly those.
    #[allow(unsafe_code)]
    unsafe {
        _mm512_loadu_pd(eight.as_ptr())
    }
}

/// The lanes of `x`.
#[target_feature(enable = "avx512f")]
#[inline]
fn lanes(x: __m512d) -> [f64; 8] {
    let mut out = [0.0; 8];
    // SAFETY: `out` holds eight `f64`s, the unaligned store writes exactly those.
    #[allow(unsafe_code)]
    unsafe {
        _mm512_storeu_pd(out.as_mut_ptr(), x);
    }
    out
}

/// `[v · c₀, v · c₁, v · c₂, v · c₃]`, each exactly [`super::dot`]; the columns are as long as
/// `v`.
#[target_feature(enable = "avx512f")]
pub(super) fn dots4(v: &[f64], columns: [&[f64]; 4]) -> [f64; 4] {
    let n = v.len();
    let whole = n - n % PARTIAL_SUMS;
    let mut low = [_mm512_setzero_pd(); 4];
    let mut high = [_mm512_setzero_pd(); 4];
    let mut row = 0;
    while row < whole {
        let (v_low, v_high) = (load(&v[row..]), load(&v[row + 8..]));
        for ((low, high), column) in low.iter_mut().zip(&mut high).zip(&columns) {
            *low = _mm512_add_pd(*low, _mm512_mul_pd(v_low, load(&column[row..])));
            *high = _mm512_add_pd(*high, _mm512_mul_pd(v_high, load(&column[row + 8..])));
        }
        row += PARTIAL_SUMS;
    }
    core::array::from_fn(|g| {
        let column = columns[g];
        let tail: f64 = v[whole..]
            .iter()
            .zip(&column[whole..n])
            .map(|(a, b)| a * b)
            .sum();
        let mut partial = [0.0; PARTIAL_SUMS];
        partial[..8].copy_from_slice(&lanes(low[g]));
        partial[8..].copy_from_slice(&lanes(high[g]));
        super::pairwise_tree(&mut partial);
        partial[0] + tail
    })
}
