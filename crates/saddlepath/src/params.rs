//! Every parameter of both models and of their shared system, in one value that front ends keep,
//! persist and turn into models in one place ([`ModelParams::models`], or one model at a time by
//! [`ModelParams::dmp`] and [`ModelParams::smp`]).

use alloc::vec::Vec;

use crate::dmp::{Dmp, KernelSpacing, KernelWidths};
use crate::error::Result;
use crate::model::{Model, ModelKind};
use crate::smp::{Clamp, DwellRequest, Smp, Topology};
use crate::system::TransformationSystem;
use crate::trajectory::Trajectory;

/// The paper's number of kernels `K` (Fig. 4).
pub const PAPER_KERNELS: usize = 10;

/// The paper's duration in seconds (1000 steps of 0.01 s, `docs/reference.md` §2.1).
pub const PAPER_DURATION_S: f64 = 10.0;

/// How the SMP's saddles are timed (eqs. 6-7, `docs/reference.md` §6): the one timing setting
/// of both front ends.
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum TimingChoice {
    /// The uniform `α, β, ν` of [`SmpParams`] for every saddle (the paper's: about 1.10 s a
    /// saddle at the paper's values).
    #[default]
    Parameters,
    /// The `K` saddles fill the system's duration: every dwell is `duration / K`, designed
    /// ([`DwellRequest::Auto`]).
    FitDuration,
    /// Every saddle dwells this long (seconds), designed ([`DwellRequest::Uniform`]).
    Uniform(f64),
    /// Saddle `i` dwells `dwells[i]` seconds (`K` values), designed
    /// ([`DwellRequest::PerSaddle`]).
    PerSaddle(Vec<f64>),
    /// Per-saddle parameters as given (`K` values each), not designed.
    Saddles {
        /// `α_i`.
        alpha: Vec<f64>,
        /// `β_i`.
        beta: Vec<f64>,
        /// `ν_i`.
        nu: Vec<f64>,
    },
}

impl TimingChoice {
    /// The dwell request this choice designs the saddles for, or `None` when it sets their
    /// parameters itself.
    #[must_use]
    pub fn request(&self) -> Option<DwellRequest> {
        match self {
            Self::Parameters | Self::Saddles { .. } => None,
            Self::FitDuration => Some(DwellRequest::Auto),
            Self::Uniform(t) => Some(DwellRequest::Uniform(*t)),
            Self::PerSaddle(list) => Some(DwellRequest::PerSaddle(list.clone())),
        }
    }

    /// The choice asking what `request` asks.
    #[must_use]
    pub fn from_request(request: &DwellRequest) -> Self {
        match request {
            DwellRequest::Auto => Self::FitDuration,
            DwellRequest::Uniform(t) => Self::Uniform(*t),
            DwellRequest::PerSaddle(list) => Self::PerSaddle(list.clone()),
        }
    }
}

/// The samples both models' batch learners fit (`docs/reference.md` §2.7): one setting for
/// both, so that neither model's result depends on the other's parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum LearningGrid {
    /// The path's own points, as the script learns (`docs/reference.md` §2.7).
    #[default]
    Script,
    /// The path resampled at every integration step ([`crate::learn::step_grid`]).
    Steps,
}

impl LearningGrid {
    /// The path the learners fit on this grid: `trajectory` itself, or resampled at every step
    /// of `system`.
    ///
    /// # Errors
    /// As [`crate::learn::step_grid`].
    pub fn samples(
        self,
        trajectory: &Trajectory,
        system: &TransformationSystem,
    ) -> Result<Trajectory> {
        match self {
            Self::Script => Ok(trajectory.clone()),
            Self::Steps => crate::learn::step_grid(trajectory, system),
        }
    }
}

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

/// The SMP's own parameters (eqs. 6-7): the same `α, β, ν, ε` for every saddle, or, with
/// another [`TimingChoice`], the saddles designed from them for the requested dwells
/// (`docs/reference.md` §6) or given their own `α_i, β_i, ν_i`.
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
    /// How the saddles are timed: [`TimingChoice::Parameters`] keeps `α` for every saddle (the
    /// paper's); a dwell choice designs per-saddle `α_i` (and `ν_i` where needed) by
    /// [`Smp::designed`]. [`ModelParams::default_timing`] is the front ends' default.
    #[cfg_attr(feature = "serde", serde(default))]
    pub timing: TimingChoice,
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
            timing: TimingChoice::Parameters,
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
    /// The samples both models learn on. [`ModelParams::default_grid`] is the front ends'
    /// default.
    #[cfg_attr(feature = "serde", serde(default))]
    pub grid: LearningGrid,
}

impl ModelParams {
    /// The paper's values with `K` kernels and seed 1: the uniform saddles, learned on the path's
    /// own points, whatever `K` (not validated: see [`ModelParams::models`]).
    #[must_use]
    pub fn paper(kernels: usize) -> Self {
        Self {
            system: TransformationSystem::default(),
            kernels,
            dmp: DmpParams::default(),
            smp: SmpParams::default(),
            seed: 1,
            grid: LearningGrid::Script,
        }
    }

    /// Whether these are the paper's setting: `K` = [`PAPER_KERNELS`] over
    /// [`PAPER_DURATION_S`] (the script's reference run, `docs/reference.md` §2.1).
    #[must_use]
    pub fn is_reference_setting(&self) -> bool {
        self.kernels == PAPER_KERNELS
            && (self.system.duration_secs() - PAPER_DURATION_S).abs() < 1e-9
    }

    /// The default timing of both front ends: the paper's parameters in the paper's setting
    /// ([`ModelParams::is_reference_setting`]) on a chain; else the saddles fitted to the
    /// duration, so that every saddle is visited and a cycle's period is the duration (a cycle's
    /// default is fitted even in the paper's setting). A front end falls back to
    /// [`TimingChoice::Parameters`] where this default cannot be designed (`duration / K` too
    /// short for the step `dt`).
    #[must_use]
    pub fn default_timing(&self) -> TimingChoice {
        if self.is_reference_setting() && self.smp.topology == Topology::Chain {
            TimingChoice::Parameters
        } else {
            TimingChoice::FitDuration
        }
    }

    /// The default learning grid of both front ends: the path's own points in the paper's
    /// setting ([`ModelParams::is_reference_setting`]), the step grid otherwise (where a
    /// saddle, or a DMP kernel, may last only a few of the path's points).
    #[must_use]
    pub fn default_grid(&self) -> LearningGrid {
        if self.is_reference_setting() {
            LearningGrid::Script
        } else {
            LearningGrid::Steps
        }
    }

    /// These parameters with the default timing and grid ([`ModelParams::default_timing`],
    /// [`ModelParams::default_grid`]).
    #[must_use]
    pub fn with_defaults(mut self) -> Self {
        self.smp.timing = self.default_timing();
        self.grid = self.default_grid();
        self
    }

    /// The path both models learn on: [`ModelParams::grid`]'s samples of `trajectory`.
    ///
    /// # Errors
    /// As [`LearningGrid::samples`].
    pub fn learning_path(&self, trajectory: &Trajectory) -> Result<Trajectory> {
        self.grid.samples(trajectory, &self.system)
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

    /// The SMP these parameters describe: with its [`TimingChoice`] applied, designed for the
    /// requested dwells if it asks for some (which simulates the channel: see
    /// [`Smp::designed`]).
    ///
    /// # Errors
    /// [`crate::error::Error::InvalidParameter`] for a bad system, `K`, `α`, `β`, `ν`, `ε` or clamp,
    /// bad per-saddle values, or a dwell request the system cannot meet.
    pub fn smp(&self) -> Result<Smp> {
        match self.smp_to_design()? {
            (smp, Some(request)) => smp.designed(&request, &self.system),
            (smp, None) => Ok(smp),
        }
    }

    /// The SMP before its design, and the dwell request to design it for: the uniform one and
    /// the request of a dwell choice, or the finished SMP (uniform, or with the given
    /// per-saddle values) and `None`. For front ends that run the design in pieces
    /// ([`crate::smp::DesignInPieces`]) or remember designs.
    ///
    /// # Errors
    /// As [`ModelParams::uniform_smp`], and for per-saddle values the SMP refuses.
    pub fn smp_to_design(&self) -> Result<(Smp, Option<DwellRequest>)> {
        let mut smp = self.uniform_smp()?;
        if let TimingChoice::Saddles { alpha, beta, nu } = &self.smp.timing {
            smp.alpha.clone_from(alpha);
            smp.beta.clone_from(beta);
            smp.nu.clone_from(nu);
            smp.validate()?;
        }
        Ok((smp, self.smp.timing.request()))
    }

    /// The SMP before any timing choice: every saddle with the same `α, β, ν, ε`.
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
            timing: TimingChoice::Parameters,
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
        p.smp.timing = TimingChoice::from_request(&request);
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
        p.smp.timing = TimingChoice::PerSaddle(alloc::vec![1.0; 5]);
        assert!(p.models().is_err(), "a per-saddle request needs K dwells");
        p.smp.timing = TimingChoice::Saddles {
            alpha: alloc::vec![8.0; 6],
            beta: alloc::vec![1.0; 6],
            nu: alloc::vec![1.3; 6],
        };
        let given = p.smp().expect("per-saddle values");
        assert!(given.alpha.iter().all(|a| *a == 8.0) && given.nu.iter().all(|n| *n == 1.3));
        p.smp.timing = TimingChoice::Saddles {
            alpha: alloc::vec![8.0; 5],
            beta: alloc::vec![1.0; 6],
            nu: alloc::vec![1.3; 6],
        };
        assert!(p.smp().is_err(), "per-saddle values are K long");
    }

    #[test]
    fn the_defaults_are_the_papers_only_in_the_papers_setting() {
        let paper = ModelParams::paper(10);
        assert_eq!(paper.default_timing(), TimingChoice::Parameters);
        assert_eq!(paper.default_grid(), LearningGrid::Script);
        assert_eq!(paper.clone().with_defaults(), paper, "the paper's values");
        let mut k = paper.clone();
        k.kernels = 11;
        assert_eq!(k.default_timing(), TimingChoice::FitDuration, "K");
        assert_eq!(k.default_grid(), LearningGrid::Steps, "K");
        let mut long = paper.clone();
        long.system.steps = 1200;
        assert_eq!(long.default_timing(), TimingChoice::FitDuration, "duration");
        assert_eq!(long.default_grid(), LearningGrid::Steps, "duration");
        let mut cycle = paper.clone();
        cycle.smp.topology = Topology::Cycle;
        assert_eq!(
            cycle.default_timing(),
            TimingChoice::FitDuration,
            "a cycle's period is the duration"
        );
        assert_eq!(
            cycle.default_grid(),
            LearningGrid::Script,
            "the paper's setting"
        );
    }

    #[test]
    fn the_grid_is_the_paths_points_or_every_step() {
        let p = ModelParams::paper(10);
        let path = crate::paper::presets::Preset::Heart.trajectory();
        assert_eq!(p.learning_path(&path), Ok(path.clone()), "the script's");
        let mut steps = p.clone();
        steps.grid = LearningGrid::Steps;
        let grid = steps.learning_path(&path).expect("resampled");
        assert_eq!(grid.len(), p.system.steps + 1, "every step");
        assert_eq!(
            grid,
            crate::learn::step_grid(&path, &p.system).expect("grid")
        );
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
