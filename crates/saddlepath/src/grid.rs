//! Grids: `linspace`, `logspace`, ranges `a:s:b` and `round(linspace(1, L, K))`, as Octave 7
//! computes them.
//!
//! Kernel centres and widths, learning times, cost samples and the reference script's preset
//! paths are built from these; they follow Octave 7 to the last bit so that the reference mode
//! reproduces the script (`docs/reference.md` §2.1).

use alloc::vec::Vec;

use crate::math;

/// `linspace(a, b, n)` as Octave 7 computes it: symmetric, with both end points exact.
///
/// Element `i < n/2` is `a + i·d`, the others `b − (n−1−i)·d`, with `d = (b − a)/(n − 1)`.
/// For `n = 1` the result is `[b]`, as in Octave.
#[must_use]
pub fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    if n == 1 {
        return alloc::vec![b];
    }
    let d = (b - a) / (n - 1) as f64;
    let half = n / 2;
    (0..n)
        .map(|i| {
            if i < half {
                a + i as f64 * d
            } else {
                b - (n - 1 - i) as f64 * d
            }
        })
        .collect()
}

/// `logspace(a, b, n) = 10 .^ linspace(a, b, n)`.
#[must_use]
pub fn logspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    linspace(a, b, n)
        .into_iter()
        .map(|e| math::pow(10.0, e))
        .collect()
}

/// The range `a:s:b`: `a + i·s` for `i = 0 .. floor((b − a)/s) + 1` (Octave allows 3 ulps of slack
/// in the count, so `0:.05:.5` has 11 elements).
#[must_use]
pub fn range(a: f64, step: f64, b: f64) -> Vec<f64> {
    let span = (b - a) / step;
    if !span.is_finite() || span < 0.0 {
        return Vec::new();
    }
    let n = math::floor(span * (1.0 + 3.0 * f64::EPSILON)) as usize + 1;
    (0..n).map(|i| a + i as f64 * step).collect()
}

/// `round(linspace(1, len, count))` as 0-based indices: `count` evenly spaced points of `len`.
///
/// This is how the script picks the trajectory points that seed the weights (`docs/reference.md` §2.6).
#[must_use]
pub fn evenly_spaced_indices(len: usize, count: usize) -> Vec<usize> {
    linspace(1.0, len as f64, count)
        .into_iter()
        .map(|x| (math::round(x) as usize).clamp(1, len.max(1)) - 1)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linspace_has_exact_end_points_and_even_steps() {
        let x = linspace(0.0, 10.0, 27);
        assert_eq!(x.len(), 27, "length");
        assert_eq!(x[0], 0.0, "first point is exact");
        assert_eq!(x[26], 10.0, "last point is exact");
        for w in x.windows(2) {
            assert!((w[1] - w[0] - 10.0 / 26.0).abs() < 1e-14, "even spacing");
        }
    }

    #[test]
    fn ranges_count_like_octave() {
        assert_eq!(range(0.0, 0.05, 0.5).len(), 11, "0:.05:.5");
        assert_eq!(
            range(core::f64::consts::FRAC_PI_2, -0.1, 0.0).len(),
            16,
            "pi/2:-.1:0"
        );
        let pi = core::f64::consts::PI;
        assert_eq!(range(pi / 2.0, 0.1, 2.6 * pi).len(), 66, "pi/2:.1:2.6pi");
        assert!(
            range(1.0, 0.1, 0.0).is_empty(),
            "empty when the step points away"
        );
    }

    #[test]
    fn evenly_spaced_indices_match_the_spec() {
        let one_based = |l, k| -> Vec<usize> {
            evenly_spaced_indices(l, k)
                .into_iter()
                .map(|i| i + 1)
                .collect()
        };
        assert_eq!(
            one_based(27, 10),
            [1, 4, 7, 10, 13, 15, 18, 21, 24, 27],
            "L = 27"
        );
        assert_eq!(
            one_based(77, 10),
            [1, 9, 18, 26, 35, 43, 52, 60, 69, 77],
            "L = 77"
        );
        assert_eq!(
            one_based(78, 10),
            [1, 10, 18, 27, 35, 44, 52, 61, 69, 78],
            "L = 78"
        );
    }

    #[test]
    fn logspace_matches_the_paper_widths() {
        let sigma = logspace(math::log10(0.3), math::log10(0.002), 10);
        assert!((sigma[0] - 0.3).abs() < 1e-15, "first width");
        assert!((sigma[9] - 0.002).abs() < 1e-17, "last width");
    }
}
