//! From flags to library values: every flag is checked here, so errors name the flag.

use saddlepath::system::MAX_STEPS;
use saddlepath::weights::MAX_KERNELS;
use saddlepath::{
    Clamp, CostKind, DmpParams, Experiment, KernelSpacing, LearningGrid, Model, ModelKind,
    ModelParams, Smp, SmpParams, TimingChoice, TransformationSystem,
};

use crate::cli::Params;
use crate::error::{CliError, CliResult};

/// The most values (`K × steps`, `L × K` or `L × steps`) one command may compute with: it keeps
/// memory near 160 MB and run times to seconds for any accepted input.
pub const MAX_WORK: usize = 20_000_000;

/// The most point-step pairs the nearest-point cost may compare.
pub const MAX_COST_PAIRS: usize = 1_000_000_000;

/// Checks `--kernels`.
///
/// # Errors
/// Unless `1 ≤ K ≤ 5000`.
pub fn kernels(k: usize) -> CliResult<usize> {
    if (1..=MAX_KERNELS).contains(&k) {
        Ok(k)
    } else {
        Err(CliError::flag(
            "--kernels",
            k,
            format_args!("the number of kernels must be between 1 and {MAX_KERNELS}"),
        ))
    }
}

fn positive(flag: &str, value: f64) -> CliResult<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(CliError::flag(
            flag,
            value,
            "must be a finite number greater than 0",
        ))
    }
}

impl Params {
    /// The transformation system and time grid from `--alpha-y`, `--beta-y`, `--tau`, `--dt`,
    /// `--steps`.
    ///
    /// # Errors
    /// A [`CliError`] naming the first bad flag.
    pub fn system(&self) -> CliResult<TransformationSystem> {
        if !(1..=MAX_STEPS).contains(&self.steps) {
            return Err(CliError::flag(
                "--steps",
                self.steps,
                format_args!("must be between 1 and {MAX_STEPS}"),
            ));
        }
        let system = TransformationSystem::new(
            positive("--alpha-y", self.alpha_y)?,
            positive("--beta-y", self.beta_y)?,
            positive("--tau", self.tau)?,
            positive("--dt", self.dt)?,
            self.steps,
        )?;
        Ok(system)
    }

    /// `--noise`, checked.
    ///
    /// # Errors
    /// For a negative or non-finite value.
    pub fn noise(&self) -> CliResult<f64> {
        if self.noise.is_finite() && self.noise >= 0.0 {
            Ok(self.noise)
        } else {
            Err(CliError::flag(
                "--noise",
                self.noise,
                "the noise magnitude must be a finite number, at least 0",
            ))
        }
    }

    /// The library's parameters these flags give, with `K` kernels and `system` (from
    /// [`Params::system`]): the one mapping from flags to models. Nothing is checked here: see
    /// [`Params::model`] and [`Params::experiment`], which name the bad flag.
    #[must_use]
    pub fn model_params(&self, kernels: usize, system: TransformationSystem) -> ModelParams {
        ModelParams {
            system,
            kernels,
            dmp: DmpParams {
                alpha_x: self.alpha_x,
                spacing: KernelSpacing::Logarithmic,
                widths: self.dmp_widths.into(),
            },
            smp: SmpParams {
                alpha: self.smp_alpha,
                beta: self.smp_beta,
                nu: self.smp_nu,
                epsilon: self.noise,
                clamp: Some(Clamp::default()),
                topology: self.topology.into(),
                // `--dwell` and `--grid` are the timing flags' (`crate::timing::TimingArgs::plan`).
                timing: TimingChoice::Parameters,
            },
            seed: self.seed,
            grid: LearningGrid::Script,
        }
    }

    /// [`Params::model_params`] with `K` and the flags of a `kind` model checked (only its
    /// own), so an error names the flag.
    ///
    /// # Errors
    /// For a bad flag.
    pub fn checked(
        &self,
        kind: ModelKind,
        kernels: usize,
        system: &TransformationSystem,
    ) -> CliResult<ModelParams> {
        let kernels = crate::params::kernels(kernels)?;
        self.check_flags(kind)?;
        Ok(self.model_params(kernels, *system))
    }

    /// Checks the flags of one model's own parameters (`--alpha-x`; `--smp-alpha`,
    /// `--smp-beta`, `--smp-nu`, `--noise`), so an error names the flag.
    fn check_flags(&self, kind: ModelKind) -> CliResult<()> {
        match kind {
            ModelKind::Dmp => {
                positive("--alpha-x", self.alpha_x)?;
            }
            ModelKind::Smp => {
                positive("--smp-alpha", self.smp_alpha)?;
                positive("--smp-beta", self.smp_beta)?;
                positive("--smp-nu", self.smp_nu)?;
                self.noise()?;
            }
        }
        Ok(())
    }

    /// The SMP with `K` saddles before any `--dwell` design: its own flags checked.
    ///
    /// # Errors
    /// For a bad flag.
    pub fn smp(&self, kernels: usize, system: &TransformationSystem) -> CliResult<Smp> {
        let kernels = crate::params::kernels(kernels)?;
        self.check_flags(ModelKind::Smp)?;
        Ok(self.model_params(kernels, *system).uniform_smp()?)
    }

    /// The model of the given kind with `K` kernels: only its own flags are checked.
    ///
    /// # Errors
    /// For a bad flag.
    pub fn model(
        &self,
        kind: ModelKind,
        kernels: usize,
        system: &TransformationSystem,
    ) -> CliResult<Model> {
        let kernels = crate::params::kernels(kernels)?;
        self.check_flags(kind)?;
        Ok(self.model_params(kernels, *system).model(kind)?)
    }

    /// The Fig. 4 experiment with both models.
    ///
    /// # Errors
    /// For a bad flag.
    pub fn experiment(&self, kernels: usize, cost: CostKind) -> CliResult<Experiment> {
        let system = self.system()?;
        check_work(kernels, self.steps, 0)?;
        let kernels = crate::params::kernels(kernels)?;
        self.check_flags(ModelKind::Dmp)?;
        self.check_flags(ModelKind::Smp)?;
        Ok(saddlepath::Experiment::from_params(
            &self.model_params(kernels, system),
            cost,
        )?)
    }
}

/// Refuses problems too large to compute in reasonable memory and time (see [`MAX_WORK`]).
///
/// # Errors
/// A [`CliError`] naming the sizes.
pub fn check_work(kernels: usize, steps: usize, points: usize) -> CliResult<()> {
    let too_big = |a: usize, b: usize, limit: usize| a.checked_mul(b).is_none_or(|p| p > limit);
    if too_big(kernels, steps, MAX_WORK)
        || too_big(kernels, points, MAX_WORK)
        || too_big(points, steps, MAX_COST_PAIRS)
    {
        return Err(CliError::new(format_args!(
            "--kernels {kernels} --steps {steps} with {points} points: too large (at most \
             {MAX_WORK} kernel-steps and kernel-points)"
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    fn params(args: &[&str]) -> Params {
        #[derive(Parser)]
        struct P {
            #[command(flatten)]
            p: Params,
        }
        let mut all = vec!["test"];
        all.extend_from_slice(args);
        P::try_parse_from(all).expect("valid flags").p
    }

    #[test]
    fn defaults_are_the_papers() {
        let p = params(&[]);
        assert_eq!(
            p.system().expect("valid"),
            TransformationSystem::default(),
            "system"
        );
        let system = TransformationSystem::default();
        assert_eq!(
            p.model(ModelKind::Smp, 10, &system).expect("valid"),
            Model::paper(ModelKind::Smp, 10).expect("paper"),
            "SMP"
        );
        assert_eq!(
            p.model(ModelKind::Dmp, 10, &system).expect("valid"),
            Model::paper(ModelKind::Dmp, 10).expect("paper"),
            "DMP"
        );
        assert_eq!(
            p.model_params(10, system),
            ModelParams::paper(10),
            "the library's paper parameters"
        );
    }

    #[test]
    fn bad_values_name_their_flag() {
        let smp = |p: Params| p.model(ModelKind::Smp, 10, &TransformationSystem::default());
        let e = smp(params(&["--noise", "-1"])).expect_err("negative noise");
        assert!(e.message().starts_with("--noise -1: "), "{e}");
        let e = params(&["--dt", "0"]).system().expect_err("dt = 0");
        assert!(e.message().starts_with("--dt 0: "), "{e}");
        let e = params(&["--steps", "0"]).system().expect_err("no steps");
        assert!(e.message().starts_with("--steps 0: "), "{e}");
        let e = kernels(0).expect_err("K = 0");
        assert!(e.message().starts_with("--kernels 0: "), "{e}");
        let e = smp(params(&["--smp-nu", "nan"])).expect_err("NaN");
        assert!(e.message().starts_with("--smp-nu NaN: "), "{e}");
    }

    #[test]
    fn work_is_bounded() {
        assert!(check_work(10, 1000, 77).is_ok(), "paper sizes");
        assert!(check_work(5000, 1_000_000, 10).is_err(), "huge");
        assert!(check_work(usize::MAX, 2, 0).is_err(), "overflow");
    }
}
