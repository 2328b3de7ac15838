//! Kernel weights `w` (`D × K`) and the paper's ways of choosing them (`docs/reference.md` §2.6, eq. 9).

use alloc::vec;
use alloc::vec::Vec;

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::error::{Error, Result, ensure_finite, ensure_len};
use crate::grid::evenly_spaced_indices;
use crate::math;
use crate::system::TransformationSystem;
use crate::trajectory::Trajectory;

/// The most kernels a model may have.
pub const MAX_KERNELS: usize = 5000;

/// One weight per dimension and kernel, stored row-major: row `d` holds the `K` weights of
/// dimension `d`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(try_from = "Vec<Vec<f64>>", into = "Vec<Vec<f64>>")
)]
pub struct Weights {
    dimensions: usize,
    kernels: usize,
    values: Vec<f64>,
}

impl TryFrom<Vec<Vec<f64>>> for Weights {
    type Error = Error;
    fn try_from(rows: Vec<Vec<f64>>) -> Result<Self> {
        Self::from_rows(&rows)
    }
}

impl From<Weights> for Vec<Vec<f64>> {
    fn from(w: Weights) -> Self {
        w.rows().map(<[f64]>::to_vec).collect()
    }
}

/// Checks `1 ≤ K ≤ MAX_KERNELS`.
pub(crate) fn ensure_kernel_count(kernels: usize) -> Result<()> {
    if kernels == 0 || kernels > MAX_KERNELS {
        Err(Error::InvalidParameter {
            name: "K",
            reason: "the number of kernels must be between 1 and 5000",
        })
    } else {
        Ok(())
    }
}

impl Weights {
    /// All zero: the unforced system (the DMP and the SMP then roll out identically).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `K` out of range or no dimensions.
    pub fn zeros(dimensions: usize, kernels: usize) -> Result<Self> {
        ensure_kernel_count(kernels)?;
        if dimensions == 0 {
            return Err(Error::InvalidParameter {
                name: "dimensions",
                reason: "must be at least 1",
            });
        }
        Ok(Self {
            dimensions,
            kernels,
            values: vec![0.0; dimensions * kernels],
        })
    }

    /// Weights from one row of `K` values per dimension.
    ///
    /// # Errors
    /// [`Error::SizeMismatch`] for ragged rows, [`Error::NonFinite`] for NaN or infinities,
    /// [`Error::InvalidParameter`] for no rows or `K` out of range.
    pub fn from_rows(rows: &[Vec<f64>]) -> Result<Self> {
        let kernels = rows.first().map_or(0, Vec::len);
        let mut w = Self::zeros(rows.len(), kernels)?;
        for (d, row) in rows.iter().enumerate() {
            ensure_len("weights per dimension", kernels, row.len())?;
            w.row_mut(d).copy_from_slice(row);
        }
        ensure_finite("weights", &w.values)?;
        Ok(w)
    }

    /// `U(lo, hi)` for every weight; the script's random start is `U(−5, 5)` (`5 − 10·rand`).
    ///
    /// # Errors
    /// As [`Weights::zeros`].
    pub fn random_uniform<R: Rng + ?Sized>(
        dimensions: usize,
        kernels: usize,
        (lo, hi): (f64, f64),
        rng: &mut R,
    ) -> Result<Self> {
        let mut w = Self::zeros(dimensions, kernels)?;
        for v in &mut w.values {
            *v = lo + (hi - lo) * rng.random::<f64>();
        }
        Ok(w)
    }

    /// `N(mean, variance)` for every weight; the paper's random start is `N(5, 10)` (variance 10).
    ///
    /// # Errors
    /// As [`Weights::zeros`]; [`Error::InvalidParameter`] for a negative or non-finite variance.
    pub fn random_normal<R: Rng + ?Sized>(
        dimensions: usize,
        kernels: usize,
        (mean, variance): (f64, f64),
        rng: &mut R,
    ) -> Result<Self> {
        if !variance.is_finite() || variance < 0.0 || !mean.is_finite() {
            return Err(Error::InvalidParameter {
                name: "variance",
                reason: "mean and variance must be finite, variance at least 0",
            });
        }
        let mut w = Self::zeros(dimensions, kernels)?;
        let sd = math::sqrt(variance);
        for v in &mut w.values {
            let z: f64 = StandardNormal.sample(rng);
            *v = mean + sd * z;
        }
        Ok(w)
    }

    /// `factor · p` at `K` evenly spaced trajectory points (`round(linspace(1, L, K))`).
    ///
    /// The script uses `factor = α_y + β_y` (`docs/reference.md` §2.6), the same for the DMP and the SMP.
    ///
    /// # Errors
    /// As [`Weights::zeros`]; [`Error::NonFinite`] for a non-finite factor.
    pub fn scaled_from_trajectory(
        trajectory: &Trajectory,
        kernels: usize,
        factor: f64,
    ) -> Result<Self> {
        ensure_finite("scale factor", &[factor])?;
        let d = trajectory.dimensions();
        let mut w = Self::zeros(d, kernels)?;
        for (i, j) in evenly_spaced_indices(trajectory.len(), kernels)
            .into_iter()
            .enumerate()
        {
            for (dim, p) in trajectory.point(j).iter().enumerate() {
                w.values[dim * kernels + i] = factor * p;
            }
        }
        Ok(w)
    }

    /// Eq. (9): `w = √((α_y v)² + (α_y β_y / 2 − τ v²/r)²) / r · y_desired` at `K` evenly spaced
    /// points, with the speed `v = path length / duration` and the radius `r = 1 / mean Menger
    /// curvature` computed from the path (the choice of `docs/reference.md` §4.4; [`eq9_factor`] documents it).
    ///
    /// # Errors
    /// As [`Weights::scaled_from_trajectory`].
    pub fn sampled_eq9(
        trajectory: &Trajectory,
        kernels: usize,
        system: &TransformationSystem,
    ) -> Result<Self> {
        Self::scaled_from_trajectory(trajectory, kernels, eq9_factor(trajectory, system))
    }

    /// `D`.
    #[must_use]
    pub fn dimensions(&self) -> usize {
        self.dimensions
    }

    /// `K`.
    #[must_use]
    pub fn kernels(&self) -> usize {
        self.kernels
    }

    /// Weight `w_{d,i}`.
    ///
    /// # Panics
    /// If `d ≥ D` or `i ≥ K`.
    #[must_use]
    pub fn get(&self, d: usize, i: usize) -> f64 {
        assert!(i < self.kernels, "kernel index out of range");
        self.values[d * self.kernels + i]
    }

    /// Sets `w_{d,i}`.
    ///
    /// # Errors
    /// [`Error::SizeMismatch`] for an index out of range, [`Error::NonFinite`] for a bad value.
    pub fn set(&mut self, d: usize, i: usize, value: f64) -> Result<()> {
        if d >= self.dimensions {
            return Err(Error::SizeMismatch {
                what: "dimensions",
                expected: self.dimensions,
                found: d + 1,
            });
        }
        if i >= self.kernels {
            return Err(Error::SizeMismatch {
                what: "kernels",
                expected: self.kernels,
                found: i + 1,
            });
        }
        ensure_finite("weight", &[value])?;
        self.values[d * self.kernels + i] = value;
        Ok(())
    }

    /// The `K` weights of dimension `d`.
    #[must_use]
    pub fn row(&self, d: usize) -> &[f64] {
        &self.values[d * self.kernels..(d + 1) * self.kernels]
    }

    fn row_mut(&mut self, d: usize) -> &mut [f64] {
        &mut self.values[d * self.kernels..(d + 1) * self.kernels]
    }

    /// One row per dimension.
    pub fn rows(&self) -> impl ExactSizeIterator<Item = &[f64]> + '_ {
        self.values.chunks_exact(self.kernels)
    }

    /// The row-major values.
    #[must_use]
    pub fn as_flat(&self) -> &[f64] {
        &self.values
    }
}

/// The scalar of eq. (9) for a path: `√((α_y v)² + (α_y β_y / 2 − τ v²/r)²) / r`.
///
/// `v` is the path length divided by the duration (uniform speed, as the paper says) and `r` is
/// one over the mean Menger curvature (averaged curvature). A straight path has `r = ∞`, where
/// the factor's limit is 0. With `v = r = 0.5` the factor is exactly `α_y + β_y = 5`, the script's
/// scaled start (`docs/reference.md` §3.7); on the circle preset this choice gives 4.81.
#[must_use]
pub fn eq9_factor(trajectory: &Trajectory, system: &TransformationSystem) -> f64 {
    let v = trajectory.path_length() / system.duration_secs();
    let curvature = trajectory.mean_curvature();
    if curvature == 0.0 {
        return 0.0;
    }
    eq9_factor_for(v, 1.0 / curvature, system)
}

/// Eq. (9)'s scalar for a given speed `v` and radius `r`.
#[must_use]
pub fn eq9_factor_for(v: f64, r: f64, system: &TransformationSystem) -> f64 {
    let (ay, by, tau) = (system.alpha_y, system.beta_y, system.tau);
    let a = ay * v;
    let b = ay * by / 2.0 - tau * v * v / r;
    math::sqrt(a * a + b * b) / r
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::presets::Preset;
    use alloc::vec;

    #[test]
    fn eq9_reduces_to_the_scripts_factor_at_half_speed_and_radius() {
        let f = eq9_factor_for(0.5, 0.5, &TransformationSystem::default());
        assert!(
            (f - 5.0).abs() < 1e-14,
            "factor 5 = alpha_y + beta_y, got {f}"
        );
    }

    #[test]
    fn eq9_on_the_circle_gives_the_spec_factor() {
        let f = eq9_factor(
            &Preset::Circle.trajectory(),
            &TransformationSystem::default(),
        );
        assert!((f - 4.81).abs() < 0.005, "reference §4.4: 4.81, got {f}");
    }

    #[test]
    fn scaled_weights_are_five_times_the_sampled_points() {
        let w =
            Weights::scaled_from_trajectory(&Preset::Convex.trajectory(), 10, 5.0).expect("valid");
        assert!(
            (w.get(0, 4) - 2.749_583_541_617_070_6).abs() < 1e-15,
            "x weight 5"
        );
        assert!(
            (w.get(1, 9) - 0.176_843_004_169_257_13).abs() < 1e-15,
            "y weight 10"
        );
    }

    #[test]
    fn bad_weights_are_refused() {
        assert!(Weights::zeros(2, 0).is_err(), "K = 0");
        assert!(
            Weights::from_rows(&[vec![1.0, 2.0], vec![1.0]]).is_err(),
            "ragged"
        );
        assert!(Weights::from_rows(&[vec![1.0, f64::NAN]]).is_err(), "NaN");
        let mut w = Weights::zeros(1, 2).expect("valid");
        assert!(w.set(0, 2, 1.0).is_err(), "kernel out of range");
        assert!(w.set(0, 1, f64::INFINITY).is_err(), "infinite");
    }
}
