//! The timing and learning-grid flags shared by `learn`, `eval`, `rollout` and `timing`: the SMP's
//! timing (`--dwell`), the samples both models learn on (`--grid`), holds (`--hold`, eq. 6's
//! input term) and runs of several periods (`--periods`), checked here so that errors name the
//! flag (`docs/reference.md` §6). Without `--dwell` or `--grid`, the library's defaults
//! ([`ModelParams::default_timing`], [`ModelParams::default_grid`]), as in the app.

use clap::{Args, ValueEnum};
use saddlepath::noise::{Stream, seeded};
use saddlepath::system::MAX_STEPS;
use saddlepath::{
    Activations, Hold, LearningGrid, Model, ModelKind, ModelParams, Smp, TimingChoice, Trajectory,
    TransformationSystem,
};

use crate::csv;
use crate::error::{CliError, CliResult};

/// `--grid`: the samples both models learn on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum GridArg {
    /// The path's own points (the script's).
    Script,
    /// The path resampled at every integration step (`learn::step_grid`).
    Steps,
}

impl From<GridArg> for LearningGrid {
    fn from(g: GridArg) -> Self {
        match g {
            GridArg::Script => Self::Script,
            GridArg::Steps => Self::Steps,
        }
    }
}

/// `--dwell`, `--grid`, `--hold`, `--periods`.
#[derive(Debug, Clone, Default, Args)]
#[command(next_help_heading = "Timing and learning grid")]
pub struct TimingArgs {
    /// The SMP's timing: `paper` (the uniform --smp-alpha, --smp-beta, --smp-nu: the paper's
    /// parameters), `auto` (the K saddles fill the duration), one dwell time in seconds for
    /// every saddle, or K comma-separated times. For dwells the SMP's α (and ν where needed)
    /// are solved by simulation (`Smp::designed`). Default: `paper` at K = 10 over 10 s on a
    /// chain, else `auto` (the paper's parameters where `auto` cannot be designed). SMP only.
    #[arg(long, value_name = "paper|auto|T|T1,T2,...")]
    pub dwell: Option<String>,
    /// The samples both models learn on: `script` (the path's own points) or `steps` (the path
    /// resampled at every integration step, `learn::step_grid`). Default: `script` at K = 10
    /// over 10 s, else `steps`. Used where the command learns (learn, rollout --learn).
    #[arg(long, value_enum, value_name = "script|steps")]
    pub grid: Option<GridArg>,
    /// Holds saddle I (0-based) from T0 to T1 seconds after the start (eq. 6's input term);
    /// repeatable. Holds shape a run (rollout, eval, timing), not learning. SMP only.
    #[arg(long, value_name = "I@T0:T1")]
    pub hold: Vec<String>,
    /// Runs N periods of the system's duration (--steps × N steps), for a cycle (--topology
    /// cycle) to repeat; learning and dwell design use one period.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub periods: usize,
}

/// The timing flags, checked against the model.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The model parameters with the timing and the grid applied (one period).
    pub params: ModelParams,
    /// Whether the timing is the default (no `--dwell`): one that cannot be designed falls
    /// back to the paper's parameters.
    pub default_timing: bool,
    /// `--dwell` as given (`auto` for a default fitted timing), for messages.
    pub dwell_text: String,
    /// The holds, in the order given.
    pub holds: Vec<Hold>,
    /// How many periods a run lasts.
    pub periods: usize,
}

impl TimingArgs {
    /// Checks the flags for a `kind` model with the parameters `params` (one period): the
    /// plan's parameters are `params` with the timing and the grid applied.
    ///
    /// # Errors
    /// A one-line [`CliError`] naming the flag: dwells or holds for a DMP, a dwell that is not
    /// `paper`, `auto`, one positive time or `K` of them, a hold that is not `I@T0:T1` with
    /// `I < K` and `0 ≤ T0 ≤ T1` ([`Hold::validate`]), or `--periods 0`.
    pub fn plan(&self, kind: ModelKind, params: &ModelParams) -> CliResult<Plan> {
        let kernels = params.kernels;
        if kind == ModelKind::Dmp {
            let flag = if self.dwell.is_some() {
                Some("--dwell")
            } else if self.hold.is_empty() {
                None
            } else {
                Some("--hold")
            };
            if let Some(flag) = flag {
                return Err(CliError::new(format_args!(
                    "{flag}: a DMP has no saddles; --dwell and --hold are for --model smp"
                )));
            }
        }
        if self.periods == 0 {
            return Err(CliError::flag(
                "--periods",
                0,
                "a run lasts at least 1 period",
            ));
        }
        let mut params = params.clone();
        params.smp.timing = match self.dwell.as_deref() {
            Some(text) => parse_dwell(text, kernels)?,
            None => params.default_timing(),
        };
        params.grid = self
            .grid
            .map_or_else(|| params.default_grid(), LearningGrid::from);
        let holds = self
            .hold
            .iter()
            .map(|text| parse_hold(text, kernels))
            .collect::<CliResult<Vec<Hold>>>()?;
        Ok(Plan {
            params,
            default_timing: self.dwell.is_none(),
            dwell_text: self.dwell.clone().unwrap_or_else(|| "auto".to_owned()),
            holds,
            periods: self.periods,
        })
    }
}

/// Parses `--dwell paper|auto|T|T1,T2,...` for `kernels` saddles.
///
/// # Errors
/// A [`CliError`] naming the flag.
pub fn parse_dwell(text: &str, kernels: usize) -> CliResult<TimingChoice> {
    match text.trim() {
        "paper" => return Ok(TimingChoice::Parameters),
        "auto" => return Ok(TimingChoice::FitDuration),
        _ => {}
    }
    let times = csv::parse_list(text).map_err(|e| CliError::flag("--dwell", text, e))?;
    let choice = match times.as_slice() {
        [t] => TimingChoice::Uniform(*t),
        _ => TimingChoice::PerSaddle(times),
    };
    // The library's checks (positive times, one per saddle); the duration does not matter here.
    if let Some(request) = choice.request() {
        request
            .dwells_s(kernels, 1.0)
            .map_err(|e| CliError::flag("--dwell", text, e))?;
    }
    Ok(choice)
}

/// Parses `--hold I@T0:T1` for `kernels` saddles.
///
/// # Errors
/// A [`CliError`] naming the flag.
pub fn parse_hold(text: &str, kernels: usize) -> CliResult<Hold> {
    let bad = |problem: &str| CliError::flag("--hold", text, problem);
    let (saddle, times) = text.split_once('@').ok_or_else(|| {
        bad("expected I@T0:T1 (a 0-based saddle, then from and until in seconds)")
    })?;
    let (from, until) = times.split_once(':').ok_or_else(|| {
        bad("expected I@T0:T1 (a 0-based saddle, then from and until in seconds)")
    })?;
    let saddle: usize = saddle
        .trim()
        .parse()
        .map_err(|_| bad("the saddle must be a 0-based index"))?;
    let time = |s: &str| csv::parse_number(s, 1, 1).map_err(|e| CliError::flag("--hold", text, e));
    let hold = Hold {
        saddle,
        from_s: time(from)?,
        until_s: time(until)?,
    };
    hold.validate(kernels).map_err(|e| bad(&e.to_string()))?;
    Ok(hold)
}

impl Plan {
    /// The SMP of the plan's parameters, designed (one period) for a dwell choice by
    /// [`Smp::designed`]. A default fitted timing that cannot be designed becomes the paper's
    /// parameters (the plan's timing with it, for what the output says).
    ///
    /// # Errors
    /// A bad model value, or an explicit dwell the system cannot produce (naming `--dwell` and
    /// the saddle).
    pub fn smp(&mut self) -> CliResult<Smp> {
        let (smp, request) = self.params.smp_to_design()?;
        let Some(request) = request else {
            return Ok(smp);
        };
        match smp.designed(&request, &self.params.system) {
            Ok(designed) => Ok(designed),
            Err(_) if self.default_timing => {
                self.params.smp.timing = TimingChoice::Parameters;
                Ok(smp)
            }
            Err(e) => Err(CliError::flag("--dwell", &self.dwell_text, e)),
        }
    }

    /// The model of `kind`, an SMP as [`Plan::smp`].
    ///
    /// # Errors
    /// As [`Plan::smp`] and [`ModelParams::dmp`].
    pub fn model(&mut self, kind: ModelKind) -> CliResult<Model> {
        match kind {
            ModelKind::Smp => Ok(Model::Smp(self.smp()?)),
            ModelKind::Dmp => Ok(Model::Dmp(self.params.dmp()?)),
        }
    }

    /// The timing's words in text output: `None` for the paper's parameters, else
    /// `dwell …` as given (`dwell auto` for the default fitted timing).
    #[must_use]
    pub fn dwell_words(&self) -> Option<String> {
        (self.params.smp.timing != TimingChoice::Parameters)
            .then(|| format!("dwell {}", self.dwell_text))
    }

    /// What a learning's text output adds about the timing and the grid for a `kind` model:
    /// nothing for the script's grid with the paper's parameters (or a DMP on the script's
    /// grid), else `, dwell … (learned on the step grid)` and the like.
    #[must_use]
    pub fn learning_note(&self, kind: ModelKind) -> String {
        let grid = match self.params.grid {
            LearningGrid::Script => "the path's points",
            LearningGrid::Steps => "the step grid",
        };
        let dwell = match kind {
            ModelKind::Smp => self.dwell_words(),
            ModelKind::Dmp => None,
        };
        match (dwell, self.params.grid) {
            (None, LearningGrid::Script) => String::new(),
            (None, LearningGrid::Steps) => format!(", learned on {grid}"),
            (Some(dwell), _) => format!(", {dwell} (learned on {grid})"),
        }
    }

    /// The system of a run: `system` for `--periods` × its steps.
    ///
    /// # Errors
    /// When the run would exceed the library's step limit.
    pub fn run_system(&self, system: &TransformationSystem) -> CliResult<TransformationSystem> {
        let steps = system
            .steps
            .checked_mul(self.periods)
            .filter(|s| *s <= MAX_STEPS)
            .ok_or_else(|| {
                CliError::flag(
                    "--periods",
                    self.periods,
                    format_args!(
                        "{} steps × {} periods is more than the {MAX_STEPS} steps a run may have",
                        system.steps, self.periods
                    ),
                )
            })?;
        Ok(TransformationSystem { steps, ..*system })
    }

    /// The path both models learn on: the plan's grid of `trajectory`
    /// ([`ModelParams::learning_path`], one period).
    ///
    /// # Errors
    /// As [`saddlepath::learn::step_grid`].
    pub fn learning_path(&self, trajectory: &Trajectory) -> CliResult<Trajectory> {
        Ok(self.params.learning_path(trajectory)?)
    }

    /// The activations of a run in `run_system` with the holds (an SMP's noise from `seed`'s
    /// rollout stream, as [`Model::activations`]).
    ///
    /// # Errors
    /// As [`Model::activations`] and [`Smp::activations_with_holds`].
    pub fn activations(
        &self,
        model: &Model,
        run_system: &TransformationSystem,
        seed: u64,
    ) -> CliResult<Activations> {
        match model {
            Model::Smp(smp) => self.smp_activations(smp, run_system, seed),
            Model::Dmp(_) => Ok(model.activations(run_system, seed)?),
        }
    }

    /// [`Plan::activations`] of an SMP.
    ///
    /// # Errors
    /// As [`Smp::activations_with_holds`].
    pub fn smp_activations(
        &self,
        smp: &Smp,
        run_system: &TransformationSystem,
        seed: u64,
    ) -> CliResult<Activations> {
        Ok(smp.activations_with_holds(
            run_system,
            &mut seeded(seed, Stream::RolloutNoise),
            &self.holds,
        )?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(dwell: Option<&str>, hold: &[&str], periods: usize) -> TimingArgs {
        TimingArgs {
            dwell: dwell.map(str::to_owned),
            grid: None,
            hold: hold.iter().map(|s| (*s).to_owned()).collect(),
            periods,
        }
    }

    #[test]
    fn dwells_parse_as_paper_auto_uniform_or_per_saddle() {
        assert_eq!(
            parse_dwell("paper", 10),
            Ok(TimingChoice::Parameters),
            "paper"
        );
        assert_eq!(
            parse_dwell("auto", 10),
            Ok(TimingChoice::FitDuration),
            "auto"
        );
        assert_eq!(
            parse_dwell("0.5", 10),
            Ok(TimingChoice::Uniform(0.5)),
            "one time"
        );
        assert_eq!(
            parse_dwell("1,2,3", 3),
            Ok(TimingChoice::PerSaddle(vec![1.0, 2.0, 3.0])),
            "K times"
        );
        let e = parse_dwell("1,2", 10).expect_err("2 of 10");
        assert_eq!(
            e.message(),
            "--dwell 1,2: wrong number of dwell times (one per saddle): expected 10, found 2",
            "count"
        );
        let e = parse_dwell("0", 10).expect_err("zero");
        assert!(e.message().starts_with("--dwell 0: "), "{e}");
        let e = parse_dwell("soon", 10).expect_err("word");
        assert!(e.message().contains("is not a number"), "{e}");
        assert!(parse_dwell("nan", 10).is_err(), "NaN");
    }

    #[test]
    fn holds_parse_and_bad_ones_name_the_problem() {
        assert_eq!(
            parse_hold("3@2:4.5", 10),
            Ok(Hold {
                saddle: 3,
                from_s: 2.0,
                until_s: 4.5
            }),
            "valid"
        );
        for (text, problem) in [
            ("3@2:1", "in order"),
            ("10@1:2", "below K"),
            ("3", "expected I@T0:T1"),
            ("3@2", "expected I@T0:T1"),
            ("x@1:2", "0-based index"),
            ("3@-1:2", "at least 0"),
            ("3@1:inf", "not a finite number"),
        ] {
            let e = parse_hold(text, 10).expect_err(text);
            assert!(
                e.message().starts_with(&format!("--hold {text}: "))
                    && e.message().contains(problem),
                "{text}: {e}"
            );
        }
    }

    #[test]
    fn plans_refuse_dmps_and_zero_periods() {
        let e = args(Some("auto"), &[], 1)
            .plan(ModelKind::Dmp, &ModelParams::paper(10))
            .expect_err("DMP dwell");
        assert!(
            e.message().starts_with("--dwell: a DMP has no saddles"),
            "{e}"
        );
        let e = args(None, &["1@0:1"], 1)
            .plan(ModelKind::Dmp, &ModelParams::paper(10))
            .expect_err("DMP hold");
        assert!(e.message().starts_with("--hold: "), "{e}");
        let e = args(None, &[], 0)
            .plan(ModelKind::Smp, &ModelParams::paper(10))
            .expect_err("no periods");
        assert!(e.message().starts_with("--periods 0: "), "{e}");
        let plan = args(None, &[], 3)
            .plan(ModelKind::Dmp, &ModelParams::paper(10))
            .expect("a DMP may run several periods");
        let long = plan
            .run_system(&TransformationSystem::default())
            .expect("fits");
        assert_eq!(long.steps, 3000, "steps × periods");
        let mut plan = args(None, &[], 1)
            .plan(ModelKind::Smp, &ModelParams::paper(170))
            .expect("parses");
        assert_eq!(
            (plan.params.smp.timing.clone(), plan.params.grid),
            (TimingChoice::FitDuration, LearningGrid::Steps),
            "the defaults off the paper's K"
        );
        plan.smp().expect("the default falls back");
        assert_eq!(
            plan.params.smp.timing,
            TimingChoice::Parameters,
            "to the paper's parameters where 170 saddles cannot fill 10 s"
        );
        let mut explicit = args(Some("auto"), &[], 1)
            .plan(ModelKind::Smp, &ModelParams::paper(170))
            .expect("parses");
        let e = explicit
            .smp()
            .expect_err("an explicit request is not replaced");
        assert!(e.message().starts_with("--dwell auto: "), "{e}");
        let plan = args(None, &[], usize::MAX)
            .plan(ModelKind::Smp, &ModelParams::paper(10))
            .expect("parses");
        assert!(
            plan.run_system(&TransformationSystem::default()).is_err(),
            "overflow is an error"
        );
    }
}
