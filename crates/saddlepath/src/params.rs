//! Every parameter of both models and of their shared system, in one value that front ends keep,
//! persist and turn into models in one place ([`ModelParams::models`]).

use crate::dmp::{Dmp, KernelSpacing, KernelWidths};
use crate::error::Result;
use crate::model::{Model, ModelKind};
use crate::smp::{Clamp, DwellRequest, Smp, Topology};
use crate::system::TransformationSystem;

/// The DMP's own parameters (eqs. 3-4).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DmpParams {
    /// Phase decay `α_x` of eq. (3) (paper: 0.5).
    pub alpha_x: f64,
    /// Where the Gaussian kernels sit on the phase.
    pub spacing: KernelSpacing,
    /// How wide they are (the paper's, or local to their spacing).
    #[cfg_attr(feature = "serde", serde(default))]
    pub widths: KernelWidths,
}

impl Default for DmpParams {
    /// The paper's: `α_x = 0.5`, logarithmic spacing.
    fn default() -> Self {
        Self {
            alpha_x: 0.5,
            spacing: KernelSpacing::Logarithmic,
            widths: KernelWidths::Paper,
        }
    }
}

/// The SMP's own parameters (eqs. 6-7): the same `α, β, ν, ε` for every saddle, or, with a
/// timing request, the saddles designed from them for the requested dwells
/// (`docs/reference.md` §6).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SmpParams {
    /// Growth rate `α` (paper: 10).
    pub alpha: f64,
    /// Saddle magnitude `β` (paper: 1).
    pub beta: f64,
    /// Saddle value `ν` (paper: 1.2).
    pub nu: f64,
    /// Noise magnitude `ε` (paper: 1e-9).
    pub epsilon: f64,
    /// The bounds put on every activation after each step (`docs/reference.md` §2.4), or none.
    pub clamp: Option<Clamp>,
    /// Open chain (the paper's) or closed cycle.
    pub topology: Topology,
    /// The dwells asked of the saddles: `None` keeps `α` for every saddle (the paper's); a
    /// request designs per-saddle `α_i` (and `ν_i` where needed) by [`Smp::designed`].
    #[cfg_attr(feature = "serde", serde(default))]
    pub dwell: Option<DwellRequest>,
}

impl Default for SmpParams {
    /// The paper's: `α = 10, β = 1, ν = 1.2, ε = 1e-9`, the script's clamp, a chain.
    fn default() -> Self {
        Self {
            alpha: 10.0,
            beta: 1.0,
            nu: 1.2,
            epsilon: 1e-9,
            clamp: Some(Clamp::default()),
            topology: Topology::Chain,
            dwell: None,
        }
    }
}

/// Both models, built from one [`ModelParams`].
#[derive(Debug, Clone, PartialEq)]
pub struct Models {
    /// The DMP (eqs. 2-4).
    pub dmp: Dmp,
    /// The SMP (eqs. 5-7).
    pub smp: Smp,
}

impl Models {
    /// One of the two, as a [`Model`] (a copy).
    #[must_use]
    pub fn model(&self, kind: ModelKind) -> Model {
        match kind {
            ModelKind::Dmp => Model::Dmp(self.dmp.clone()),
            ModelKind::Smp => Model::Smp(self.smp.clone()),
        }
    }
}

/// The transformation system (eq. 1), `K`, the DMP's and the SMP's parameters and the seed: all
/// a front end chooses. [`ModelParams::models`] validates them by building both models, once;
/// whoever keeps the [`Models`] never checks them again.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ModelParams {
    /// `α_y, β_y, τ, dt` and the number of steps of eq. (1).
    pub system: TransformationSystem,
    /// The number of kernels `K`, the same for both models.
    pub kernels: usize,
    /// The DMP's parameters.
    pub dmp: DmpParams,
    /// The SMP's parameters.
    pub smp: SmpParams,
    /// Seed of every random draw (SMP noise, random weights).
    pub seed: u64,
}

impl ModelParams {
    /// The paper's values with `K` kernels and seed 1 (not validated: see [`ModelParams::models`]).
    #[must_use]
    pub fn paper(kernels: usize) -> Self {
        Self {
            system: TransformationSystem::default(),
            kernels,
            dmp: DmpParams::default(),
            smp: SmpParams::default(),
            seed: 1,
        }
    }

    /// The DMP these parameters describe.
    ///
    /// # Errors
    /// [`crate::error::Error::InvalidParameter`] for a bad system, `K` or `α_x`.
    pub fn dmp(&self) -> Result<Dmp> {
        self.system.validate()?;
        Dmp::with_widths(
            self.kernels,
            self.dmp.alpha_x,
            self.dmp.spacing,
            self.dmp.widths,
            &self.system,
        )
    }

    /// The SMP these parameters describe: designed for the dwell request if there is one
    /// (which simulates the channel: see [`Smp::designed`]).
    ///
    /// # Errors
    /// [`crate::error::Error::InvalidParameter`] for a bad system, `K`, `α`, `β`, `ν`, `ε` or clamp,
    /// or a dwell request the system cannot meet.
    pub fn smp(&self) -> Result<Smp> {
        let smp = self.uniform_smp()?;
        match &self.smp.dwell {
            Some(request) => smp.designed(request, &self.system),
            None => Ok(smp),
        }
    }

    /// The SMP before any dwell request: every saddle with the same `α, β, ν, ε`.
    ///
    /// # Errors
    /// As [`ModelParams::smp`], apart from the dwell request.
    pub fn uniform_smp(&self) -> Result<Smp> {
        self.system.validate()?;
        let s = &self.smp;
        let mut smp = Smp::uniform(self.kernels, s.alpha, s.beta, s.nu, s.epsilon)?;
        smp.topology = s.topology;
        smp.clamp = s.clamp;
        smp.validate()?;
        Ok(smp)
    }

    /// Both models: the one check of every value.
    ///
    /// # Errors
    /// As [`ModelParams::dmp`] and [`ModelParams::smp`].
    pub fn models(&self) -> Result<Models> {
        Ok(Models {
            dmp: self.dmp()?,
            smp: self.smp()?,
        })
    }

    /// The model of the given kind.
    ///
    /// # Errors
    /// As [`ModelParams::dmp`] or [`ModelParams::smp`].
    pub fn model(&self, kind: ModelKind) -> Result<Model> {
        Ok(match kind {
            ModelKind::Dmp => Model::Dmp(self.dmp()?),
            ModelKind::Smp => Model::Smp(self.smp()?),
        })
    }

    /// `α_y β_y`: an SMP weight `w` puts its saddle's point `w / (α_y β_y)` from the goal
    /// (eqs. 1 and 5).
    #[must_use]
    pub fn stiffness(&self) -> f64 {
        self.system.alpha_y * self.system.beta_y
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cost::CostKind;

    #[test]
    fn the_papers_values_give_the_papers_models() {
        let m = ModelParams::paper(10).models().expect("valid");
        assert_eq!(m.dmp, Dmp::paper(10).expect("paper"), "DMP");
        assert_eq!(m.smp, Smp::paper(10).expect("paper"), "SMP");
        let e = crate::paper::experiment::Experiment::from_params(
            &ModelParams::paper(10),
            CostKind::Script,
        )
        .expect("valid");
        assert_eq!(
            e,
            crate::paper::experiment::Experiment::paper(10, 1, 1e-9).expect("paper"),
            "Fig. 4"
        );
    }

    #[test]
    fn every_value_reaches_its_model() {
        let mut p = ModelParams::paper(7);
        p.dmp = DmpParams {
            alpha_x: 0.8,
            spacing: KernelSpacing::EqualTime,
            widths: KernelWidths::Local,
        };
        p.smp = SmpParams {
            alpha: 6.0,
            beta: 2.0,
            nu: 1.5,
            epsilon: 0.0,
            clamp: None,
            topology: Topology::Cycle,
            dwell: None,
        };
        let m = p.models().expect("valid");
        assert_eq!(m.dmp.kernels(), 7, "K");
        assert_eq!(m.dmp.alpha_x.to_bits(), 0.8f64.to_bits(), "alpha_x");
        assert_eq!(
            m.dmp,
            Dmp::with_widths(
                7,
                0.8,
                KernelSpacing::EqualTime,
                KernelWidths::Local,
                &p.system
            )
            .expect("valid"),
            "spacing"
        );
        assert!(m.smp.alpha.iter().all(|a| *a == 6.0), "alpha");
        assert!(m.smp.beta.iter().all(|b| *b == 2.0), "beta");
        assert!(m.smp.nu.iter().all(|n| *n == 1.5), "nu");
        assert!(m.smp.epsilon.iter().all(|e| *e == 0.0), "epsilon");
        assert_eq!(
            (m.smp.clamp, m.smp.topology),
            (None, Topology::Cycle),
            "rest"
        );
        assert_eq!(m.model(ModelKind::Smp), Model::Smp(m.smp.clone()), "model");
    }

    #[test]
    fn a_dwell_request_designs_the_smp() {
        let mut p = ModelParams::paper(6);
        let request = DwellRequest::Uniform(0.8);
        p.smp.dwell = Some(request.clone());
        let designed = p.smp().expect("designed");
        let plain = p.uniform_smp().expect("valid");
        assert_eq!(
            designed,
            plain.designed(&request, &p.system).expect("designed"),
            "the library's design"
        );
        assert_ne!(
            designed.alpha, plain.alpha,
            "the growth rates were designed"
        );
        p.smp.dwell = Some(DwellRequest::PerSaddle(alloc::vec![1.0; 5]));
        assert!(p.models().is_err(), "a per-saddle request needs K dwells");
    }

    #[test]
    fn bad_values_are_refused() {
        let bad = |f: fn(&mut ModelParams)| {
            let mut p = ModelParams::paper(10);
            f(&mut p);
            p.models().is_err()
        };
        assert!(bad(|p| p.kernels = 0), "K = 0");
        assert!(bad(|p| p.system.dt_secs = f64::NAN), "dt");
        assert!(bad(|p| p.dmp.alpha_x = -1.0), "alpha_x");
        assert!(bad(|p| p.smp.nu = 0.0), "nu");
        assert!(bad(|p| p.smp.epsilon = -1e-9), "epsilon");
        assert!(
            bad(|p| {
                p.smp.clamp = Some(Clamp {
                    lower: 1.0,
                    upper: 0.5,
                });
            }),
            "clamp"
        );
    }
}
