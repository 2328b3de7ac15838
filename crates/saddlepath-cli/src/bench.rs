//! The benchmark cases, shared by `saddlepath bench` and the criterion benches
//! (`benches/primitives.rs`), and a small in-process timer.
//!
//! Every case uses `D = 2` (`pose_pipeline` a pose: 3 + 3), `N = 1000` steps of `dt = 0.01 s`
//! and the paper's constants. A case is prepared once ([`Prepared::new`]: paths, models, weights) and then run many times
//! ([`Prepared::run`]), which does exactly the timed work and returns a number derived from its
//! result so that nothing can be optimised away.

use std::fmt;
use std::hint::black_box;
use std::str::FromStr;
use std::time::{Duration, Instant};

use clap::ValueEnum;
use saddlepath::StepRule;
use saddlepath::learn;
use saddlepath::noise::{Stream, seeded};
use saddlepath::pose::{self, DVec3, Pose, PoseTask, PoseTrajectory, quat};
use saddlepath::work::Resumable;
use saddlepath::{
    Dmp, KernelSpacing, KernelWidths, LinearRollout, Model, ModelKind, ModelParams, Preset, Smp,
    Task, Trajectory, TransformationSystem, Weights, cost, rollout,
};

/// Steps of every case.
pub const STEPS: usize = 1000;
/// Step of every case, in seconds.
pub const DT_SECS: f64 = 0.01;
/// The kernel counts of the rollout, learning and pipeline cases.
pub const KERNELS: [usize; 5] = [10, 50, 100, 200, 1000];
/// The kernel counts of the canonical-system cases.
pub const CANONICAL_KERNELS: [usize; 5] = [10, 50, 100, 200, 1000];
/// The kernel count of the drag case.
pub const DRAG_KERNELS: usize = 50;
/// The seed of every random draw.
pub const SEED: u64 = 1;
/// The kernel count of the pose case.
pub const POSE_KERNELS: usize = 50;
/// Samples in the pose case's demonstration.
pub const POSE_SAMPLES: usize = 1001;
/// Samples in the pipeline's demonstration.
pub const DEMONSTRATION_SAMPLES: usize = 1000;

/// What a case times.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, ValueEnum)]
pub enum CaseKind {
    /// Activations plus a rollout of scaled weights on the circle preset.
    #[value(name = "rollout")]
    Rollout,
    /// As `rollout`, plus the script's cost.
    #[value(name = "rollout_cost")]
    RolloutCost,
    /// The script's batch learning on the circle preset.
    #[value(name = "learn")]
    Learn,
    /// Reference learning from a 1000-sample demonstration, then a 1000-step rollout.
    #[value(name = "pipeline")]
    Pipeline,
    /// As `pipeline`, with the DMP's Gaussians local to their spacing, learned with a ridge term
    /// (`saddlepath::learn::ridge_dmp` with [`saddlepath::learn::DEFAULT_RIDGE`]): a banded
    /// problem.
    #[value(name = "pipeline_local")]
    PipelineLocal,
    /// The learning of `pipeline` again with the goal moved (alternately two goals), on the
    /// last learning's factors (`saddlepath::learn::LearningInPieces::reusing`: the design matrix
    /// has not changed), then a rollout on the kept activations: what a goal drag or a change of
    /// the gains redoes in the app. Where the learner keeps no factors (`K ≤ 64`), it learns
    /// from scratch.
    #[value(name = "relearn_goal")]
    RelearnGoal,
    /// As `relearn_goal`, for the DMP of `pipeline_local` (local widths, the ridge learner):
    /// the banded problem's rotations replayed on the new targets.
    #[value(name = "relearn_goal_local")]
    RelearnGoalLocal,
    /// The SMP's channel with the `O(K)` product.
    #[value(name = "canonical_fast")]
    CanonicalFast,
    /// The SMP's channel with the dense `O(K²)` product.
    #[value(name = "canonical_dense")]
    CanonicalDense,
    /// As `canonical_fast` on a network with branches ([`branching_smp`]): a chain where every
    /// tenth saddle also hands over to the one after next (a branch, then a merge).
    #[value(name = "canonical_branches")]
    CanonicalBranches,
    /// One weight changed through [`LinearRollout::set_weight`].
    #[value(name = "drag_update")]
    DragUpdate,
    /// Pose learning and rollout (`saddlepath::pose`): the activations, the rollout fit of
    /// position and orientation together on [`pose_demonstration`] (1001 samples, a quarter
    /// turn), then a 1000-step pose rollout; the models with the front ends' default timing
    /// (designed once, before timing).
    #[value(name = "pose_pipeline")]
    PosePipeline,
}

impl CaseKind {
    /// Every case, in report order.
    pub const ALL: [Self; 12] = [
        Self::Rollout,
        Self::RolloutCost,
        Self::Learn,
        Self::Pipeline,
        Self::PipelineLocal,
        Self::RelearnGoal,
        Self::RelearnGoalLocal,
        Self::CanonicalFast,
        Self::CanonicalDense,
        Self::CanonicalBranches,
        Self::DragUpdate,
        Self::PosePipeline,
    ];

    /// The case's name, as in the JSON report (`"rollout_cost"`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Rollout => "rollout",
            Self::RolloutCost => "rollout_cost",
            Self::Learn => "learn",
            Self::Pipeline => "pipeline",
            Self::PipelineLocal => "pipeline_local",
            Self::RelearnGoal => "relearn_goal",
            Self::RelearnGoalLocal => "relearn_goal_local",
            Self::CanonicalFast => "canonical_fast",
            Self::CanonicalDense => "canonical_dense",
            Self::CanonicalBranches => "canonical_branches",
            Self::DragUpdate => "drag_update",
            Self::PosePipeline => "pose_pipeline",
        }
    }

    /// The models the case runs for (the canonical system is the SMP's alone, local kernels the
    /// DMP's).
    #[must_use]
    pub fn models(self) -> &'static [ModelKind] {
        match self {
            Self::CanonicalFast | Self::CanonicalDense | Self::CanonicalBranches => {
                &[ModelKind::Smp]
            }
            Self::PipelineLocal | Self::RelearnGoalLocal => &[ModelKind::Dmp],
            _ => &[ModelKind::Dmp, ModelKind::Smp],
        }
    }

    /// The kernel counts the case runs for.
    #[must_use]
    pub fn kernel_counts(self) -> &'static [usize] {
        match self {
            Self::CanonicalFast | Self::CanonicalDense | Self::CanonicalBranches => {
                &CANONICAL_KERNELS
            }
            Self::DragUpdate => &[DRAG_KERNELS],
            Self::PosePipeline => &[POSE_KERNELS],
            _ => &KERNELS,
        }
    }
}

impl fmt::Display for CaseKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for CaseKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| format!("unknown benchmark case {s:?}"))
    }
}

/// One benchmark: a case, a model and `K`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct CaseSpec {
    /// What is timed.
    pub kind: CaseKind,
    /// Which model.
    pub model: ModelKind,
    /// `K`.
    pub kernels: usize,
}

impl fmt::Display for CaseSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}/{}", self.kind, self.model, self.kernels)
    }
}

/// Every benchmark of the given cases, in report order.
#[must_use]
pub fn specs(kinds: &[CaseKind]) -> Vec<CaseSpec> {
    specs_with_kernel_counts(kinds, usize::MAX)
}

/// The smoke-test subset of [`specs`]: the two smallest `K` of each case and model.
#[must_use]
pub fn quick_specs(kinds: &[CaseKind]) -> Vec<CaseSpec> {
    specs_with_kernel_counts(kinds, 2)
}

/// The benchmarks of the given cases with at most `counts` kernel counts (the smallest) each.
fn specs_with_kernel_counts(kinds: &[CaseKind], counts: usize) -> Vec<CaseSpec> {
    kinds
        .iter()
        .flat_map(|&kind| {
            kind.models().iter().flat_map(move |&model| {
                kind.kernel_counts()
                    .iter()
                    .take(counts)
                    .map(move |&kernels| CaseSpec {
                        kind,
                        model,
                        kernels,
                    })
            })
        })
        .collect()
}

/// The time grid of every case.
#[must_use]
pub fn system() -> TransformationSystem {
    TransformationSystem {
        dt_secs: DT_SECS,
        steps: STEPS,
        ..TransformationSystem::default()
    }
}

/// The pipeline's demonstration: `t = 0, 0.01, …, 9.99`, `u = t / 9.99`,
/// `s = 10u³ − 15u⁴ + 6u⁵` (minimum jerk), `x = s + 0.3 sin 2πs`, `y = sin πs + 0.5 s²`;
/// the goal is the last point.
///
/// # Errors
/// Never for these fixed values (the library validates them anyway).
pub fn demonstration() -> saddlepath::Result<Trajectory> {
    use std::f64::consts::PI;
    let n = DEMONSTRATION_SAMPLES;
    let last_t = (n - 1) as f64 * DT_SECS;
    let mut points = Vec::with_capacity(2 * n);
    for j in 0..n {
        let u = j as f64 * DT_SECS / last_t;
        let s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
        points.push(s + 0.3 * (2.0 * PI * s).sin());
        points.push((PI * s).sin() + 0.5 * s * s);
    }
    let goal = points[2 * n - 2..].to_vec();
    Trajectory::new(2, points, goal)
}

/// The pose case's demonstration (and `tools/pose-vs-movement-primitives.py`'s): `u = j/1000`
/// for `j = 0..=1000`, `s = 10u³ − 15u⁴ + 6u⁵` (minimum jerk), position
/// `(0.35 s, 0.15 sin πs, 0.2 s²)`, orientation `R_z(πs/2) ⊗ R(0.3, −0.2, 0)` (a quarter turn
/// about the space z axis from a tilted start; `R(r)` the rotation of rotation vector `r`), at a
/// constant pace; the goal is the last pose.
///
/// # Errors
/// Never for these fixed values (the library validates them anyway).
pub fn pose_demonstration() -> saddlepath::Result<PoseTrajectory> {
    use std::f64::consts::PI;
    let n = POSE_SAMPLES;
    let tilt = quat::from_rotation_vector(DVec3::new(0.3, -0.2, 0.0));
    let poses = (0..n)
        .map(|j| {
            let u = j as f64 / (n - 1) as f64;
            let s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
            let turn = quat::from_rotation_vector(DVec3::new(0.0, 0.0, 0.5 * PI * s));
            Pose {
                position: DVec3::new(0.35 * s, 0.15 * (PI * s).sin(), 0.2 * s * s),
                orientation: quat::mul(turn, tilt),
            }
        })
        .collect();
    PoseTrajectory::uniform(poses)
}

/// The DMP of `pipeline_local`: `K` Gaussians on the logarithmic spacing, local to it.
fn local_dmp(k: usize, system: &TransformationSystem) -> saddlepath::Result<Model> {
    Dmp::with_widths(
        k,
        0.5,
        KernelSpacing::Logarithmic,
        KernelWidths::Local,
        system,
    )
    .map(Model::Dmp)
}

/// The `relearn_goal` case's inputs: the demonstration with two goals, the first learning's
/// factors and the model's activations.
#[derive(Debug)]
struct Relearn {
    system: TransformationSystem,
    model: Model,
    /// Whether the DMP learns with the ridge learner (`relearn_goal_local`).
    ridge: bool,
    paths: [Trajectory; 2],
    tasks: [Task; 2],
    activations: saddlepath::Activations,
    factored: Option<learn::Factored>,
    next: usize,
}

impl Relearn {
    fn new(system: TransformationSystem, model: Model, ridge: bool) -> saddlepath::Result<Self> {
        let path = demonstration()?;
        let mut goal = path.goal().to_vec();
        goal[0] += 0.1;
        let moved = path.with_goal(goal)?;
        let (_, factored) = Self::learning(&system, &model, ridge, &path)?.finish_factored()?;
        Ok(Self {
            activations: model.activations(&system, SEED)?,
            tasks: [Task::reference(&path), Task::reference(&moved)],
            paths: [path, moved],
            system,
            model,
            ridge,
            factored,
            next: 0,
        })
    }

    /// The script's learning of `model` on `path` (the SMP's channel seeded from [`SEED`]), or
    /// with `ridge` the DMP's ridge learner.
    fn learning(
        system: &TransformationSystem,
        model: &Model,
        ridge: bool,
        path: &Trajectory,
    ) -> saddlepath::Result<learn::LearningInPieces> {
        match model {
            Model::Dmp(dmp) if ridge => {
                learn::LearningInPieces::dmp_ridge(system, dmp, path, learn::DEFAULT_RIDGE)
            }
            Model::Dmp(dmp) => learn::LearningInPieces::dmp_reference(system, dmp, path),
            Model::Smp(smp) => learn::LearningInPieces::smp_reference(system, smp, path, SEED),
        }
    }

    fn run(&mut self) -> saddlepath::Result<f64> {
        let (path, task) = (&self.paths[self.next], &self.tasks[self.next]);
        self.next = 1 - self.next;
        let (system, model) = (black_box(&self.system), black_box(&self.model));
        let learning = Self::learning(system, model, self.ridge, path)?;
        let learning = match &self.factored {
            Some(factored) => learning.reusing(factored),
            None => learning,
        };
        let learned = learning.finish()?;
        let r = rollout(&self.system, &self.activations, &learned.weights, task)?;
        Ok(r.position(0)[r.steps()] + r.position(1)[r.steps()])
    }
}

/// A case with its inputs built, ready to run again and again.
#[derive(Debug)]
pub struct Prepared {
    spec: CaseSpec,
    work: Work,
}

#[derive(Debug)]
enum Work {
    Rollout {
        system: TransformationSystem,
        model: Model,
        weights: Weights,
        task: Task,
        path: Trajectory,
        with_cost: bool,
    },
    Learn {
        system: TransformationSystem,
        model: Model,
        path: Trajectory,
    },
    Pipeline {
        system: TransformationSystem,
        model: Model,
        /// Whether the DMP learns with the ridge learner (`pipeline_local`) instead of the
        /// script's.
        ridge: bool,
        path: Trajectory,
        task: Task,
    },
    Relearn(Box<Relearn>),
    Canonical {
        system: TransformationSystem,
        smp: Smp,
        product: StepRule,
    },
    Pose {
        system: TransformationSystem,
        model: Model,
        demo: PoseTrajectory,
        task: PoseTask,
    },
    Drag {
        linear: Box<LinearRollout>,
        kernel: usize,
        values: [f64; 2],
        next: usize,
    },
}

impl Prepared {
    /// Builds the inputs of `spec` (not timed).
    ///
    /// # Errors
    /// A library error, which would be a bug for these fixed inputs.
    pub fn new(spec: CaseSpec) -> saddlepath::Result<Self> {
        let system = system();
        let k = spec.kernels;
        let model = Model::paper(spec.model, k)?;
        let circle = Preset::Circle.trajectory();
        let scaled = || Weights::scaled_from_trajectory(&circle, k, system.alpha_y + system.beta_y);
        let work = match spec.kind {
            CaseKind::Rollout | CaseKind::RolloutCost => Work::Rollout {
                system,
                model,
                weights: scaled()?,
                task: Task::reference(&circle),
                path: circle.clone(),
                with_cost: spec.kind == CaseKind::RolloutCost,
            },
            CaseKind::Learn => Work::Learn {
                system,
                model,
                path: circle.clone(),
            },
            CaseKind::Pipeline | CaseKind::PipelineLocal => {
                let path = demonstration()?;
                let ridge = spec.kind == CaseKind::PipelineLocal;
                let model = if ridge { local_dmp(k, &system)? } else { model };
                Work::Pipeline {
                    system,
                    model,
                    ridge,
                    task: Task::reference(&path),
                    path,
                }
            }
            CaseKind::RelearnGoal => Work::Relearn(Box::new(Relearn::new(system, model, false)?)),
            CaseKind::RelearnGoalLocal => {
                let model = local_dmp(k, &system)?;
                Work::Relearn(Box::new(Relearn::new(system, model, true)?))
            }
            CaseKind::CanonicalFast | CaseKind::CanonicalDense => Work::Canonical {
                system,
                smp: Smp::paper(k)?,
                product: if spec.kind == CaseKind::CanonicalFast {
                    StepRule::Fast
                } else {
                    StepRule::Definition
                },
            },
            CaseKind::CanonicalBranches => Work::Canonical {
                system,
                smp: branching_smp(k)?,
                product: StepRule::Fast,
            },
            CaseKind::PosePipeline => {
                let demo = pose_demonstration()?;
                Work::Pose {
                    model: ModelParams::paper(k).with_defaults().model(spec.model)?,
                    system,
                    task: PoseTask::demonstrated(&demo),
                    demo,
                }
            }
            CaseKind::DragUpdate => {
                let weights = scaled()?;
                let kernel = k / 2;
                let base = weights.get(0, kernel);
                let activations = model.activations(&system, SEED)?;
                let linear =
                    LinearRollout::new(system, activations, weights, Task::reference(&circle))?;
                Work::Drag {
                    linear: Box::new(linear),
                    kernel,
                    values: [base + 0.5, base - 0.5],
                    next: 0,
                }
            }
        };
        Ok(Self { spec, work })
    }

    /// What this case is.
    #[must_use]
    pub fn spec(&self) -> CaseSpec {
        self.spec
    }

    /// Does the timed work once; returns a number computed from the result.
    ///
    /// # Errors
    /// A library error, which would be a bug for these fixed inputs.
    pub fn run(&mut self) -> saddlepath::Result<f64> {
        match &mut self.work {
            Work::Rollout {
                system,
                model,
                weights,
                task,
                path,
                with_cost,
            } => {
                let activations = black_box(&*model).activations(black_box(&*system), SEED)?;
                let r = rollout(
                    system,
                    &activations,
                    black_box(&*weights),
                    black_box(&*task),
                )?;
                if *with_cost {
                    Ok(cost::script_cost(&r, black_box(&*path))?.total)
                } else {
                    Ok(r.position(0)[r.steps()] + r.position(1)[r.steps()])
                }
            }
            Work::Learn {
                system,
                model,
                path,
            } => {
                let learned = black_box(&*model).learn_reference(
                    black_box(&*system),
                    black_box(&*path),
                    SEED,
                )?;
                Ok(learned.weights.get(0, 0) + learned.residual)
            }
            Work::Pipeline {
                system,
                model,
                ridge,
                path,
                task,
            } => {
                let model = black_box(&*model);
                let (system, path) = (black_box(&*system), black_box(&*path));
                let learned = match (*ridge, model) {
                    (true, Model::Dmp(dmp)) => {
                        learn::ridge_dmp(system, dmp, path, learn::DEFAULT_RIDGE)?
                    }
                    _ => model.learn_reference(system, path, SEED)?,
                };
                let activations = model.activations(system, SEED)?;
                let r = rollout(system, &activations, &learned.weights, black_box(&*task))?;
                Ok(r.position(0)[r.steps()] + r.position(1)[r.steps()])
            }
            Work::Relearn(relearn) => relearn.run(),
            Work::Canonical {
                system,
                smp,
                product,
            } => {
                let mut rng = seeded(SEED, Stream::RolloutNoise);
                let activations = black_box(&*smp).activations_with(
                    black_box(&*system),
                    &mut rng,
                    black_box(*product),
                )?;
                Ok(activations.at(activations.steps() - 1, activations.kernels() - 1))
            }
            Work::Pose {
                system,
                model,
                demo,
                task,
            } => {
                let (system, task) = (black_box(&*system), black_box(&*task));
                let activations = black_box(&*model).activations(system, SEED)?;
                let learned =
                    pose::learn_rollout_fit(system, &activations, task, black_box(&*demo))?;
                let r = pose::rollout(system, &activations, &learned.weights, task)?;
                let end = r.end();
                Ok(end.position.x + end.orientation.z)
            }
            Work::Drag {
                linear,
                kernel,
                values,
                next,
            } => {
                let value = values[*next];
                *next = 1 - *next;
                linear.set_weight(0, black_box(*kernel), black_box(value))?;
                let r = linear.rollout();
                Ok(r.position(0)[r.steps()])
            }
        }
    }
}

/// How long to time each case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Budget {
    /// Untimed runs before measuring, for at least this long (and at least one run).
    pub warm_up: Duration,
    /// Timed runs for at least this long...
    pub measure: Duration,
    /// ...and at least this many...
    pub min_runs: usize,
    /// ...but never more than this many.
    pub max_runs: usize,
}

impl Budget {
    /// The default: 0.3 s of timed runs per case, at least 5 (at least 3 for cases slower than
    /// [`Budget::slow_run`]).
    pub const DEFAULT: Self = Self {
        warm_up: Duration::from_millis(50),
        measure: Duration::from_millis(300),
        min_runs: 5,
        max_runs: 200_000,
    };

    /// Runs longer than this (the warm-up run tells) need only [`SLOW_MIN_RUNS`] timed runs,
    /// which keeps the whole default bench under a minute.
    #[must_use]
    pub fn slow_run(&self) -> Duration {
        self.measure
    }

    /// A smoke run: a few runs per case.
    pub const QUICK: Self = Self {
        warm_up: Duration::ZERO,
        measure: Duration::from_millis(5),
        min_runs: 3,
        max_runs: 1000,
    };
}

/// The fewest timed runs of a case slower than [`Budget::slow_run`].
pub const SLOW_MIN_RUNS: usize = 3;

/// The timing of one case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// What was timed.
    pub spec: CaseSpec,
    /// The median run, in nanoseconds.
    pub median_ns: u64,
    /// The fastest run, in nanoseconds.
    pub min_ns: u64,
    /// How many runs were timed.
    pub runs: usize,
}

/// Times `case` within `budget`: warm-up runs, then timed runs, each timed on its own.
///
/// # Errors
/// A library error from the case.
pub fn measure(case: &mut Prepared, budget: &Budget) -> saddlepath::Result<Measurement> {
    let start = Instant::now();
    let mut slowest_warm_up = Duration::ZERO;
    loop {
        let t = Instant::now();
        black_box(case.run()?);
        slowest_warm_up = slowest_warm_up.max(t.elapsed());
        if start.elapsed() >= budget.warm_up {
            break;
        }
    }
    let min_runs = if slowest_warm_up > budget.slow_run() {
        budget.min_runs.min(SLOW_MIN_RUNS)
    } else {
        budget.min_runs
    };
    let mut samples: Vec<u64> = Vec::new();
    let start = Instant::now();
    while samples.len() < budget.max_runs
        && (samples.len() < min_runs || start.elapsed() < budget.measure)
    {
        let t = Instant::now();
        black_box(case.run()?);
        let ns = t.elapsed().as_nanos();
        samples.push(u64::try_from(ns).unwrap_or(u64::MAX));
    }
    samples.sort_unstable();
    let n = samples.len();
    let median_ns = if n % 2 == 1 {
        samples[n / 2]
    } else {
        (samples[n / 2 - 1] + samples[n / 2]) / 2
    };
    Ok(Measurement {
        spec: case.spec,
        median_ns,
        min_ns: samples[0],
        runs: n,
    })
}

/// The paper's `K` saddles as a chain in which every tenth saddle `i` also hands over to
/// `i + 2`: `K/10` branches (rivals `i + 1` and `i + 2`) that merge again at once.
///
/// # Errors
/// For `K` out of range.
pub fn branching_smp(kernels: usize) -> saddlepath::Result<Smp> {
    let mut smp = Smp::paper(kernels)?;
    let mut edges: Vec<(usize, usize)> = (1..kernels).map(|i| (i - 1, i)).collect();
    edges.extend(
        (0..kernels)
            .step_by(10)
            .filter(|i| i + 2 < kernels)
            .map(|i| (i, i + 2)),
    );
    smp.graph = Some(saddlepath::Graph::new(kernels, edges)?);
    Ok(smp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_demonstration_follows_its_formula() {
        let d = demonstration().expect("valid");
        assert_eq!(d.len(), 1000, "1000 samples");
        assert_eq!(d.point(0), [0.0, 0.0], "starts at rest at the origin");
        // u = 1: s = 1, x = 1 + 0.3 sin 2π ≈ 1, y = sin π + 0.5 ≈ 0.5.
        assert!((d.goal()[0] - 1.0).abs() < 1e-12, "goal x");
        assert!((d.goal()[1] - 0.5).abs() < 1e-12, "goal y");
        assert_eq!(d.goal(), d.point(999), "goal is the last point");
    }

    #[test]
    fn specs_cover_every_case_model_and_kernel_count() {
        let all = specs(&CaseKind::ALL);
        let count = |kind| all.iter().filter(|s| s.kind == kind).count();
        assert_eq!(count(CaseKind::Rollout), 10, "2 models x 5 K");
        assert_eq!(count(CaseKind::CanonicalFast), 5, "SMP x 5 K");
        assert_eq!(count(CaseKind::DragUpdate), 2, "2 models at K = 50");
        assert_eq!(count(CaseKind::PipelineLocal), 5, "DMP x 5 K");
        assert_eq!(count(CaseKind::RelearnGoal), 10, "2 models x 5 K");
        assert_eq!(count(CaseKind::RelearnGoalLocal), 5, "DMP x 5 K");
        assert_eq!(count(CaseKind::CanonicalBranches), 5, "SMP x 5 K");
        assert_eq!(count(CaseKind::PosePipeline), 2, "2 models at K = 50");
        assert_eq!(all.len(), 10 * 5 + 5 + 5 + 5 + 5 * 2 + 2 + 2, "total");
        assert!(
            quick_specs(&CaseKind::ALL).len() < all.len(),
            "quick is a subset"
        );
    }

    #[test]
    fn the_relearn_cases_learn_on_factors_from_k_100_on_and_banded_at_any_k() {
        for (kernels, factored) in [(10, false), (100, true)] {
            for model in [ModelKind::Dmp, ModelKind::Smp] {
                let model_k = Model::paper(model, kernels).expect("model");
                let relearn = Relearn::new(system(), model_k, false).expect("prepare");
                assert_eq!(
                    relearn.factored.is_some(),
                    factored,
                    "{model} K = {kernels}"
                );
            }
        }
        // The banded problem of local widths keeps its rotations at any K.
        for kernels in [10, 1000] {
            let local = local_dmp(kernels, &system()).expect("model");
            let relearn = Relearn::new(system(), local, true).expect("prepare");
            assert!(relearn.factored.is_some(), "local K = {kernels}");
        }
    }

    #[test]
    fn the_pose_demonstration_follows_its_formula() {
        let d = pose_demonstration().expect("valid");
        assert_eq!(d.len(), POSE_SAMPLES);
        let end = d.goal();
        assert!(
            (end.position - DVec3::new(0.35, 0.0, 0.2)).length() < 1e-12,
            "goal"
        );
        let start = d.poses()[0].orientation;
        let turn = quat::rotation_vector(quat::mul(end.orientation, quat::conjugate(start)));
        let quarter = DVec3::new(0.0, 0.0, 0.5 * std::f64::consts::PI);
        assert!(
            (turn - quarter).length() < 1e-12,
            "a quarter turn about z: {turn:?}"
        );
    }

    #[test]
    fn names_round_trip() {
        for kind in CaseKind::ALL {
            assert_eq!(kind.name().parse::<CaseKind>(), Ok(kind), "{kind}");
        }
    }

    #[test]
    fn every_case_runs_and_drag_alternates() {
        for spec in quick_specs(&CaseKind::ALL) {
            let mut case = Prepared::new(spec).expect("prepare");
            let a = case.run().expect("first run");
            let b = case.run().expect("second run");
            assert!(a.is_finite() && b.is_finite(), "{spec}: finite result");
            if matches!(
                spec.kind,
                CaseKind::DragUpdate | CaseKind::RelearnGoal | CaseKind::RelearnGoalLocal
            ) {
                assert_ne!(
                    a, b,
                    "{spec}: the two weight values or goals give different rollouts"
                );
                assert_eq!(case.run().expect("third run"), a, "{spec}: deterministic");
            } else {
                assert_eq!(a, b, "{spec}: deterministic");
            }
        }
    }

    #[test]
    fn measurements_respect_the_budget() {
        let spec = CaseSpec {
            kind: CaseKind::DragUpdate,
            model: ModelKind::Dmp,
            kernels: DRAG_KERNELS,
        };
        let mut case = Prepared::new(spec).expect("prepare");
        let m = measure(&mut case, &Budget::QUICK).expect("measure");
        assert!(m.runs >= Budget::QUICK.min_runs, "at least min_runs");
        assert!(m.runs <= Budget::QUICK.max_runs, "at most max_runs");
        assert!(m.min_ns <= m.median_ns, "min <= median");
    }
}
