//! Tiles of dot products at once on AVX-512F, for the QR's reflections and the Gram matrix.
//!
//! One dot product at a time is a chain of additions that waits on itself (two registers of
//! partial sums over a thousand rows). A tile of `L × R` of them overlaps `L · R` chains and reads
//! each column once for the whole tile. Each dot product is [`super::dot`] exactly: the same
//! sixteen partial sums, the same tail, the same tree.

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

/// `left[l] · right[r]` for every pair, each exactly [`super::dot`]; every column is as long as
/// `left[0]`. `L · R` at most 8, so the sums and the loads fit in the registers.
#[target_feature(enable = "avx512f")]
pub(super) fn dots<const L: usize, const R: usize>(
    left: [&[f64]; L],
    right: [&[f64]; R],
) -> [[f64; R]; L] {
    let n = left.first().map_or(0, |v| v.len());
    let whole = n - n % PARTIAL_SUMS;
    let mut low = [[_mm512_setzero_pd(); R]; L];
    let mut high = [[_mm512_setzero_pd(); R]; L];
    let mut row = 0;
    while row < whole {
        let l_low: [__m512d; L] = core::array::from_fn(|l| load(&left[l][row..]));
        let l_high: [__m512d; L] = core::array::from_fn(|l| load(&left[l][row + 8..]));
        for (r, column) in right.iter().enumerate() {
            let (r_low, r_high) = (load(&column[row..]), load(&column[row + 8..]));
            for l in 0..L {
                low[l][r] = _mm512_add_pd(low[l][r], _mm512_mul_pd(l_low[l], r_low));
                high[l][r] = _mm512_add_pd(high[l][r], _mm512_mul_pd(l_high[l], r_high));
            }
        }
        row += PARTIAL_SUMS;
    }
    core::array::from_fn(|l| {
        core::array::from_fn(|r| {
            let tail: f64 = left[l][whole..n]
                .iter()
                .zip(&right[r][whole..n])
                .map(|(a, b)| a * b)
                .sum();
            let mut partial = [0.0; PARTIAL_SUMS];
            partial[..8].copy_from_slice(&lanes(low[l][r]));
            partial[8..].copy_from_slice(&lanes(high[l][r]));
            super::pairwise_tree(&mut partial);
            partial[0] + tail
        })
    })
}
