//! The transformation system shared by DMPs and SMPs (paper eq. 1) and its time grid.

use crate::error::{Result, ensure_positive};

/// Eq. (1), `τ ÿ = α_y (β_y (g − y) − ẏ) + f`, integrated with semi-implicit Euler on a fixed grid.
///
/// Every dimension is an independent copy of the same scalar system.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TransformationSystem {
    /// Damping `α_y` (paper: 4).
    pub alpha_y: f64,
    /// Stiffness `β_y` (paper: 1).
    pub beta_y: f64,
    /// Time scale `τ` (paper: 1).
    pub tau: f64,
    /// Integration step in seconds (script: 0.01).
    pub dt_secs: f64,
    /// Number of integration steps (script: 1000, so 10 s).
    pub steps: usize,
}

impl Default for TransformationSystem {
    /// The paper's and the script's values: `α_y = 4, β_y = 1, τ = 1, dt = 0.01 s, 1000 steps`.
    fn default() -> Self {
        Self {
            alpha_y: 4.0,
            beta_y: 1.0,
            tau: 1.0,
            dt_secs: 0.01,
            steps: 1000,
        }
    }
}

/// The most steps a simulation may take (keeps memory bounded for hostile inputs).
pub const MAX_STEPS: usize = 1_000_000;

impl TransformationSystem {
    /// A validated system.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`](crate::error::Error::InvalidParameter) unless every constant is finite
    /// and positive and `1 ≤ steps ≤ MAX_STEPS`.
    pub fn new(alpha_y: f64, beta_y: f64, tau: f64, dt_secs: f64, steps: usize) -> Result<Self> {
        let system = Self {
            alpha_y,
            beta_y,
            tau,
            dt_secs,
            steps,
        };
        system.validate()?;
        Ok(system)
    }

    /// Checks the constants (see [`TransformationSystem::new`]).
    ///
    /// # Errors
    /// As [`TransformationSystem::new`].
    pub fn validate(&self) -> Result<()> {
        ensure_positive("alpha_y", self.alpha_y)?;
        ensure_positive("beta_y", self.beta_y)?;
        ensure_positive("tau", self.tau)?;
        ensure_positive("dt", self.dt_secs)?;
        if self.steps == 0 || self.steps > MAX_STEPS {
            return Err(crate::error::Error::InvalidParameter {
                name: "steps",
                reason: "must be between 1 and 1000000",
            });
        }
        Ok(())
    }

    /// Simulated time, `steps · dt`, in seconds.
    #[must_use]
    pub fn duration_secs(&self) -> f64 {
        self.steps as f64 * self.dt_secs
    }

    /// Whether `other` is this system with at most its gains `α_y`, `β_y` changed: then the
    /// phase (eq. 3), the SMP's channel (eqs. 6-7), so both models' activations, and the
    /// learning problems' design matrices (`docs/reference.md` §2.7) are the same; only the
    /// spring-damper of eq. (1) and the learning targets differ.
    #[must_use]
    pub fn same_apart_from_gains(&self, other: &Self) -> bool {
        Self {
            alpha_y: other.alpha_y,
            beta_y: other.beta_y,
            ..*self
        } == *other
    }

    /// The acceleration of eq. (1) for one dimension.
    ///
    /// It multiplies by `1/τ` rather than dividing by `τ`: the same bits for the paper's `τ = 1`,
    /// and no division in the chain from one step to the next.
    #[inline]
    #[must_use]
    pub fn acceleration(&self, position: f64, velocity: f64, goal: f64, forcing: f64) -> f64 {
        self.acceleration_with(1.0 / self.tau, position, velocity, goal, forcing)
    }

    #[inline]
    pub(crate) fn acceleration_with(
        &self,
        inverse_tau: f64,
        position: f64,
        velocity: f64,
        goal: f64,
        forcing: f64,
    ) -> f64 {
        (self.alpha_y * (self.beta_y * (goal - position) - velocity) + forcing) * inverse_tau
    }

    /// Integrates `L` independent dimensions together (`docs/reference.md` §2.3): for each, `ÿ_k` from
    /// `y_k, ẏ_k, f_k`; `ẏ_{k+1} = ẏ_k + ÿ_k dt`; `y_{k+1} = y_k + ẏ_{k+1} dt` (the new velocity
    /// moves the position).
    ///
    /// Each step of one dimension waits on the one before it, so a single dimension runs at the
    /// latency of that chain; `L` interleaved chains fill the pipeline instead. The numbers are
    /// those of integrating each dimension alone.
    ///
    /// `forcing[l]` has `steps` values; `out[l]` gets `steps + 1` positions and velocities and
    /// `steps` accelerations. Returns the first step at which any state is not finite or beyond
    /// 1e12, if any.
    pub(crate) fn integrate_lanes<const L: usize>(
        &self,
        start: [(f64, f64); L],
        goal: [f64; L],
        forcing: [&[f64]; L],
        out: [Trace<'_>; L],
    ) -> Option<usize> {
        let mut y: [f64; L] = core::array::from_fn(|l| start[l].0);
        let mut yd: [f64; L] = core::array::from_fn(|l| start[l].1);
        for l in 0..L {
            out[l].position[0] = y[l];
            out[l].velocity[0] = yd[l];
        }
        let steps = forcing.iter().map(|f| f.len()).min().unwrap_or(0);
        let (dt, inverse_tau) = (self.dt_secs, 1.0 / self.tau);
        let mut bad = None;
        // Step `k` reads lane `l`'s forcing and writes its traces: one index into `L` buffers.
        #[allow(clippy::needless_range_loop)]
        for k in 0..steps {
            let mut diverged = false;
            for l in 0..L {
                let ydd = self.acceleration_with(inverse_tau, y[l], yd[l], goal[l], forcing[l][k]);
                yd[l] += ydd * dt;
                y[l] += yd[l] * dt;
                out[l].acceleration[k] = ydd;
                out[l].velocity[k + 1] = yd[l];
                out[l].position[k + 1] = y[l];
                diverged |= crate::error::diverged(y[l]) || crate::error::diverged(yd[l]);
            }
            if diverged && bad.is_none() {
                bad = Some(k);
            }
        }
        bad
    }
}

/// Output buffers of one dimension's integration.
pub(crate) struct Trace<'a> {
    pub position: &'a mut [f64],
    pub velocity: &'a mut [f64],
    pub acceleration: &'a mut [f64],
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec;

    #[test]
    fn unforced_system_settles_at_the_goal() {
        let system = TransformationSystem::default();
        let n = system.steps;
        let (mut p, mut v, mut a) = (vec![0.0; n + 1], vec![0.0; n + 1], vec![0.0; n]);
        let bad = system.integrate_lanes(
            [(0.3, 0.0)],
            [-1.0],
            [&vec![0.0; n]],
            [Trace {
                position: &mut p,
                velocity: &mut v,
                acceleration: &mut a,
            }],
        );
        assert_eq!(bad, None, "no divergence");
        assert!((p[n] + 1.0).abs() < 1e-6, "reaches the goal, got {}", p[n]);
    }

    #[test]
    fn invalid_constants_are_refused() {
        assert!(
            TransformationSystem::new(0.0, 1.0, 1.0, 0.01, 10).is_err(),
            "alpha_y = 0"
        );
        assert!(
            TransformationSystem::new(4.0, 1.0, 1.0, f64::NAN, 10).is_err(),
            "dt NaN"
        );
        assert!(
            TransformationSystem::new(4.0, 1.0, 1.0, 0.01, 0).is_err(),
            "no steps"
        );
    }
}
