//! Running a hot loop in the widest vector unit the processor has: the one dispatch of this crate
//! and of `saddlepath`'s kernels (which call it from there), so that both pick the same width
//! (`saddlepath`'s `std` feature turns on this crate's).
//!
//! The crates are compiled for the target's baseline (SSE2 on x86-64), which gives two `f64` lanes.
//! With `std` on x86-64, [`widest`] runs a closure inside a function compiled for AVX-512F or
//! AVX2 when the processor has them, so the loops inlined into it use eight or four lanes.
//! Rust never fuses a multiply and an add on its own, and the loops fix their order of
//! summation, so the results are the same bits in every width.

/// Runs `work` compiled for AVX-512F or AVX2 if the processor has them, else as it is.
#[inline(always)]
pub fn widest<R>(work: impl FnOnce() -> R) -> R {
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    {
        if std::is_x86_feature_detected!("avx512f") {
            // SAFETY: the processor has AVX-512F, checked on the line above.
            #[allow(unsafe_code)]
            return unsafe { wide::avx512(work) };
        }
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2, checked on the line above.
            #[allow(unsafe_code)]
            return unsafe { wide::avx2(work) };
        }
    }
    work()
}

#[cfg(all(feature = "std", target_arch = "x86_64"))]
mod wide {
    /// `work`, compiled (once inlined) for AVX-512F.
    #[target_feature(enable = "avx512f")]
    pub(super) fn avx512<R>(work: impl FnOnce() -> R) -> R {
        work()
    }

    /// `work`, compiled (once inlined) for AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) fn avx2<R>(work: impl FnOnce() -> R) -> R {
        work()
    }
}

/// `work` run once in each vector width this processor has: the baseline, [`widest`], and (with
/// `std` on x86-64) AVX2 and AVX-512F where present, each result named. For tests that hold the
/// widths to the same bits; `work` should be `#[inline(always)]` so each copy is compiled for its
/// width.
pub fn in_every_width<R>(work: impl Fn() -> R) -> alloc::vec::Vec<(&'static str, R)> {
    #[cfg_attr(
        not(all(feature = "std", target_arch = "x86_64")),
        allow(unused_mut, reason = "only x86-64 with std adds widths")
    )]
    let mut results = alloc::vec![("baseline", work()), ("dispatched", widest(&work))];
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    {
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2, checked on the line above.
            #[allow(unsafe_code)]
            results.push(("AVX2", unsafe { wide::avx2(&work) }));
        }
        if std::is_x86_feature_detected!("avx512f") {
            // SAFETY: the processor has AVX-512F, checked on the line above.
            #[allow(unsafe_code)]
            results.push(("AVX-512F", unsafe { wide::avx512(&work) }));
        }
    }
    results
}
