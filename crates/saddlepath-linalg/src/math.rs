//! The elementary functions, always from `libm`.
//!
//! Every call site goes through this module, so the numbers are the same bit for bit with or
//! without `std`, natively and in WebAssembly.

#[inline]
pub(crate) fn sqrt(x: f64) -> f64 {
    libm::sqrt(x)
}

#[inline]
pub(crate) fn abs(x: f64) -> f64 {
    libm::fabs(x)
}
