//! `saddlepath.DMP`.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use saddlepath::learn;
use saddlepath::{
    CompatDmp, CompatLearner, CompatSchedule, Input, KernelSpacing, Model, Runner, Task,
    Trajectory, TransformationSystem, Weights, rollout,
};

use std::sync::{Arc, Mutex};

use crate::{
    array1, count, demonstration, dimensions, matrix, positive, times_and_positions, value_error,
    vector, weights_from,
};

/// Which DMP.
#[derive(Debug, Clone)]
enum Kind {
    /// movement_primitives' (`saddlepath::compat`), with the sub-steps of its default open
    /// loop tabulated at first use (`Some(None)` for a run too long to tabulate).
    Compat(CompatDmp, Option<Option<Arc<CompatSchedule>>>),
    /// The paper's (eqs. 1-4) on the library's transformation system.
    Paper {
        dmp: saddlepath::Dmp,
        system: TransformationSystem,
    },
}

/// A Dynamic Movement Primitive, with the interface of movement_primitives' ``DMP``.
///
/// ``variant="movement_primitives"`` (the default) is that library's DMP: gains
/// ``alpha_y = 25``, ``beta_y = 6.25``, the phase ``exp(-alpha_z t / T)``, its kernel placement
/// and forcing term, and its Euler integration in sub-steps of ``int_dt``; given the same
/// weights, its ``open_loop()`` is movement_primitives' ``open_loop(step_function="euler")``.
/// ``variant="paper"`` is the paper's DMP (Rouse and Daltorio, RA-L 2021, eqs. 1-4:
/// ``alpha_y = 4``, ``beta_y = 1``, ``alpha_x = 0.5``, logarithmic kernels) over
/// ``execution_time / dt`` steps of ``dt``; ``saddlepath.paper.dmp()`` makes it with the
/// paper's 10 s.
///
/// ``learner="fit"`` (the default) learns the weights whose open loop comes closest to the
/// demonstration; ``learner="forces"`` is the variant's own regression (movement_primitives'
/// ``dmp_imitate``, or the paper script's least squares).
#[pyclass(module = "saddlepath", name = "DMP")]
#[derive(Debug)]
pub struct Dmp {
    n_dims: usize,
    kind: Kind,
    learner: CompatLearner,
    weights: Weights,
    start_y: Vec<f64>,
    goal_y: Vec<f64>,
    /// Stepping: movement_primitives' `t`, `last_t`, `current_y`, `current_yd`.
    t: f64,
    last_t: Option<f64>,
    current_y: Vec<f64>,
    current_yd: Vec<f64>,
    initialized: bool,
    /// The paper variant's stepper, made at the first step.
    runner: Option<Runner>,
    /// The compat variant's storage for a step's sub-steps, reused from step to step.
    step_table: CompatSchedule,
}

/// The last tabulated default run and the DMP it is for: DMPs made with the same constants
/// (a loop that makes one per demonstration) share it. It depends on the constants only.
static LAST_SCHEDULE: Mutex<Option<(CompatDmp, Arc<CompatSchedule>)>> = Mutex::new(None);

/// `dmp`'s tabulated default run, from [`LAST_SCHEDULE`] when it is for the same constants.
fn shared_schedule(dmp: &CompatDmp) -> Option<Arc<CompatSchedule>> {
    if let Ok(last) = LAST_SCHEDULE.lock()
        && let Some((constants, schedule)) = last.as_ref()
        && constants == dmp
    {
        return Some(Arc::clone(schedule));
    }
    let schedule = Arc::new(dmp.schedule(None).ok()?);
    if let Ok(mut last) = LAST_SCHEDULE.lock() {
        *last = Some((dmp.clone(), Arc::clone(&schedule)));
    }
    Some(schedule)
}

impl Dmp {
    /// The compat variant's tabulated default run, made at the first call.
    fn schedule(&mut self) -> Option<&CompatSchedule> {
        match &mut self.kind {
            Kind::Compat(c, cached) => cached.get_or_insert_with(|| shared_schedule(c)).as_deref(),
            Kind::Paper { .. } => None,
        }
    }

    fn kernels(&self) -> usize {
        self.weights.kernels()
    }

    fn dt(&self) -> f64 {
        match &self.kind {
            Kind::Compat(c, _) => c.dt,
            Kind::Paper { system, .. } => system.dt_secs,
        }
    }

    fn task(&self) -> Task {
        Task {
            start: self.start_y.clone(),
            start_velocity: vec![0.0; self.n_dims],
            goal: self.goal_y.clone(),
        }
    }

    /// The paper variant's positions at every step of `system`.
    fn paper_rollout(
        dmp: &saddlepath::Dmp,
        system: &TransformationSystem,
        weights: &Weights,
        task: &Task,
    ) -> PyResult<saddlepath::Rollout> {
        let activations = dmp.activations(system).map_err(value_error)?;
        rollout(system, &activations, weights, task).map_err(value_error)
    }
}

/// The demonstration on `samples` equally spaced times over its span (linear interpolation),
/// row-major; the points themselves when they are already equally spaced.
pub(crate) fn uniform_in_time(times: &[f64], points: &[f64], dims: usize) -> Vec<f64> {
    let l = times.len();
    let (t0, span) = (times[0], times[l - 1] - times[0]);
    let step = span / (l - 1) as f64;
    let uniform = times
        .iter()
        .enumerate()
        .all(|(j, t)| (t - (t0 + j as f64 * step)).abs() <= 1e-9 * span);
    if uniform {
        return points.to_vec();
    }
    let mut out = Vec::with_capacity(points.len());
    for j in 0..l {
        let s = t0 + j as f64 * step;
        let i = times.partition_point(|v| *v <= s).clamp(1, l - 1);
        let u = ((s - times[i - 1]) / (times[i] - times[i - 1])).clamp(0.0, 1.0);
        for d in 0..dims {
            out.push(points[(i - 1) * dims + d] * (1.0 - u) + points[i * dims + d] * u);
        }
    }
    out
}

/// The learner named `name`.
pub(crate) fn learner(name: &str) -> PyResult<CompatLearner> {
    match name {
        "fit" => Ok(CompatLearner::RolloutFit),
        "forces" => Ok(CompatLearner::Forces),
        _ => Err(PyValueError::new_err(format!(
            "learner must be 'fit' or 'forces', got {name:?}"
        ))),
    }
}

#[pymethods]
impl Dmp {
    #[new]
    #[pyo3(signature = (n_dims, execution_time=1.0, dt=0.01, n_weights_per_dim=10, int_dt=0.001, alpha_y=None, beta_y=None, variant="movement_primitives", learner="fit"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        n_dims: i64,
        execution_time: f64,
        dt: f64,
        n_weights_per_dim: i64,
        int_dt: f64,
        alpha_y: Option<f64>,
        beta_y: Option<f64>,
        variant: &str,
        learner: &str,
    ) -> PyResult<Self> {
        let n_dims = dimensions(n_dims)?;
        let execution_time = positive(execution_time, "execution_time")?;
        let dt = positive(dt, "dt")?;
        let int_dt = positive(int_dt, "int_dt")?;
        let learner = self::learner(learner)?;
        let (kind, kernels) = match variant {
            "movement_primitives" | "compat" => {
                let k = count(n_weights_per_dim, "n_weights_per_dim", 2)?;
                let dmp = CompatDmp::with_gains(
                    k,
                    execution_time,
                    dt,
                    int_dt,
                    alpha_y.unwrap_or(saddlepath::compat::COMPAT_ALPHA_Y),
                    beta_y.unwrap_or(saddlepath::compat::COMPAT_BETA_Y),
                )
                .map_err(value_error)?;
                (Kind::Compat(dmp, None), k)
            }
            "paper" => {
                let k = count(n_weights_per_dim, "n_weights_per_dim", 1)?;
                let steps = (execution_time / dt).round();
                if !(1.0..=saddlepath::system::MAX_STEPS as f64).contains(&steps) {
                    return Err(PyValueError::new_err(
                        "execution_time / dt must be between 1 and 1000000 steps",
                    ));
                }
                let defaults = TransformationSystem::default();
                let system = TransformationSystem::new(
                    alpha_y.unwrap_or(defaults.alpha_y),
                    beta_y.unwrap_or(defaults.beta_y),
                    1.0,
                    dt,
                    steps as usize,
                )
                .map_err(value_error)?;
                let dmp = saddlepath::Dmp::spaced(k, 0.5, KernelSpacing::Logarithmic, &system)
                    .map_err(value_error)?;
                (Kind::Paper { dmp, system }, k)
            }
            _ => {
                return Err(PyValueError::new_err(format!(
                    "variant must be 'movement_primitives' or 'paper', got {variant:?}"
                )));
            }
        };
        Ok(Self {
            n_dims,
            kind,
            learner,
            weights: Weights::zeros(n_dims, kernels).map_err(value_error)?,
            start_y: vec![0.0; n_dims],
            goal_y: vec![0.0; n_dims],
            t: 0.0,
            last_t: None,
            current_y: vec![0.0; n_dims],
            current_yd: vec![0.0; n_dims],
            initialized: false,
            runner: None,
            step_table: CompatSchedule::default(),
        })
    }

    /// Learns the weights from a demonstration ``T`` (n_steps,) and ``Y`` (n_steps, n_dims),
    /// and configures ``start_y = Y[0]``, ``goal_y = Y[-1]``. The demonstration's span is
    /// mapped onto the execution time.
    #[pyo3(signature = (T, Y, regularization_coefficient=0.0, allow_final_velocity=false))]
    #[allow(non_snake_case)]
    fn imitate(
        &mut self,
        T: &Bound<'_, PyAny>,
        Y: &Bound<'_, PyAny>,
        regularization_coefficient: f64,
        allow_final_velocity: bool,
    ) -> PyResult<()> {
        if allow_final_velocity {
            return Err(PyValueError::new_err(
                "allow_final_velocity=True is not supported: the DMP ends at rest",
            ));
        }
        if !(regularization_coefficient.is_finite() && regularization_coefficient >= 0.0) {
            return Err(PyValueError::new_err(
                "Regularization coefficient must be >= 0 (and finite)",
            ));
        }
        let dims = self.n_dims;
        let (times, points) = demonstration(T, Y, dims)?;
        let l = times.len();
        let start = points[..dims].to_vec();
        let goal = points[(l - 1) * dims..].to_vec();
        let learner = self.learner;
        let weights = match &mut self.kind {
            Kind::Compat(c, cached) => {
                let schedule = match learner {
                    CompatLearner::RolloutFit => {
                        cached.get_or_insert_with(|| shared_schedule(c)).as_deref()
                    }
                    CompatLearner::Forces => None,
                };
                match schedule {
                    Some(schedule) => c.imitate_scheduled(
                        schedule,
                        &times,
                        &points,
                        dims,
                        regularization_coefficient,
                    ),
                    None => c.imitate(&times, &points, dims, regularization_coefficient, learner),
                }
                .map_err(value_error)?
            }
            Kind::Paper { dmp, system } => {
                let path =
                    Trajectory::new(dims, uniform_in_time(&times, &points, dims), goal.clone())
                        .map_err(value_error)?;
                let task = Task {
                    start: start.clone(),
                    start_velocity: vec![0.0; dims],
                    goal: goal.clone(),
                };
                let learned = match self.learner {
                    CompatLearner::Forces if regularization_coefficient > 0.0 => {
                        learn::ridge_dmp(system, dmp, &path, regularization_coefficient)
                    }
                    CompatLearner::Forces => learn::reference_dmp(system, dmp, &path),
                    CompatLearner::RolloutFit => {
                        let act = dmp.activations(system).map_err(value_error)?;
                        learn::rollout_fit(system, &act, &task, &path)
                    }
                }
                .map_err(value_error)?;
                learned.weights
            }
        };
        self.weights = weights;
        self.start_y = start;
        self.goal_y = goal;
        self.runner = None;
        Ok(())
    }

    /// Sets the start and the goal (and the current time ``t``); ``None`` keeps a value.
    /// movement_primitives' ``start_yd``, ``start_ydd``, ``goal_yd`` and ``goal_ydd`` are taken
    /// when they are zero (the movement starts and ends at rest); other values are refused.
    #[pyo3(signature = (
        t=None, start_y=None, start_yd=None, start_ydd=None, goal_y=None, goal_yd=None,
        goal_ydd=None
    ))]
    #[allow(clippy::too_many_arguments)]
    fn configure(
        &mut self,
        t: Option<f64>,
        start_y: Option<&Bound<'_, PyAny>>,
        start_yd: Option<&Bound<'_, PyAny>>,
        start_ydd: Option<&Bound<'_, PyAny>>,
        goal_y: Option<&Bound<'_, PyAny>>,
        goal_yd: Option<&Bound<'_, PyAny>>,
        goal_ydd: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        for (name, value) in [
            ("start_yd", start_yd),
            ("start_ydd", start_ydd),
            ("goal_yd", goal_yd),
            ("goal_ydd", goal_ydd),
        ] {
            if let Some(value) = value
                && vector(value, name, self.n_dims)?.iter().any(|v| *v != 0.0)
            {
                return Err(PyValueError::new_err(format!(
                    "{name} must be zero: saddlepath.DMP starts and ends at rest"
                )));
            }
        }
        let start = start_y
            .map(|s| vector(s, "start_y", self.n_dims))
            .transpose()?;
        let goal = goal_y
            .map(|g| vector(g, "goal_y", self.n_dims))
            .transpose()?;
        if let Some(t) = t
            && !t.is_finite()
        {
            return Err(PyValueError::new_err("t must be finite"));
        }
        if let Some(s) = start {
            self.start_y = s;
            self.runner = None;
        }
        if let Some(g) = goal {
            if let Some(r) = self.runner.as_mut() {
                r.set_goal(&g).map_err(value_error)?;
            }
            self.goal_y = g;
        }
        if let Some(t) = t {
            self.t = t;
        }
        Ok(())
    }

    /// Runs the whole movement from ``start_y`` at rest: ``(T, Y)`` with ``T`` (n_steps,) and
    /// ``Y`` (n_steps, n_dims), ``T = 0, dt, 2 dt, ...`` up to ``run_t`` (the execution time by
    /// default). Only Euler integration: ``step_function`` may be ``"euler"`` or
    /// ``"euler-cython"`` (movement_primitives' names for it).
    #[pyo3(signature = (run_t=None, step_function="euler"))]
    fn open_loop<'py>(
        &mut self,
        py: Python<'py>,
        run_t: Option<f64>,
        step_function: &str,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        if !matches!(step_function, "euler" | "euler-cython") {
            return Err(PyValueError::new_err(format!(
                "Step function must be 'euler' (or 'euler-cython'), got {step_function:?}"
            )));
        }
        if let Some(r) = run_t {
            positive(r, "run_t")?;
        }
        let dims = self.n_dims;
        if run_t.is_none() {
            self.schedule();
        }
        let (times, positions) = match &self.kind {
            Kind::Compat(c, schedule) => {
                let run = match (schedule.as_ref().and_then(Option::as_deref), run_t) {
                    (Some(s), None) => {
                        c.open_loop_scheduled(s, &self.weights, &self.start_y, &self.goal_y)
                    }
                    _ => {
                        py.detach(|| c.open_loop(&self.weights, &self.start_y, &self.goal_y, run_t))
                    }
                }
                .map_err(value_error)?;
                (run.times, run.positions)
            }
            Kind::Paper { dmp, system } => {
                let mut system = *system;
                if let Some(r) = run_t {
                    system.steps = ((r / system.dt_secs).round() as usize).max(1);
                }
                let run = Self::paper_rollout(dmp, &system, &self.weights, &self.task())?;
                times_and_positions(&run, system.dt_secs)
            }
        };
        let rows = times.len();
        Ok((array1(py, &times), matrix(py, positions, rows, dims)?))
    }

    /// One step of ``dt``: returns the next ``(y, yd)``. As in movement_primitives, the
    /// primitive integrates its own state (from ``start_y`` at the first step after creation or
    /// ``reset()``); ``last_y`` and ``last_yd`` are checked (shape, finite values) but not fed
    /// back.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        last_y: &Bound<'py, PyAny>,
        last_yd: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        vector(last_y, "last_y", self.n_dims)?;
        vector(last_yd, "last_yd", self.n_dims)?;
        match &self.kind {
            Kind::Compat(c, _) => {
                if !self.initialized {
                    self.current_y.clone_from(&self.start_y);
                    self.current_yd.fill(0.0);
                    self.initialized = true;
                }
                let last = self.t;
                let next = self.t + c.dt;
                // Bad input changes nothing; after a divergence, `reset()` starts again.
                c.step_reusing(
                    &mut self.step_table,
                    &self.weights,
                    last,
                    next,
                    &self.goal_y,
                    &mut self.current_y,
                    &mut self.current_yd,
                )
                .map_err(value_error)?;
                self.last_t = Some(last);
                self.t = next;
                Ok((array1(py, &self.current_y), array1(py, &self.current_yd)))
            }
            Kind::Paper { dmp, system } => {
                if self.runner.is_none() {
                    let r = Runner::new(
                        &Model::Dmp(dmp.clone()),
                        &self.weights,
                        &self.task(),
                        system,
                        0,
                    )
                    .map_err(value_error)?;
                    self.runner = Some(r);
                }
                let dt = system.dt_secs;
                let Some(r) = self.runner.as_mut() else {
                    return Err(PyValueError::new_err("no runner"));
                };
                r.step(dt, &Input::NONE).map_err(value_error)?;
                self.last_t = Some(self.t);
                self.t += dt;
                Ok((array1(py, r.position()), array1(py, r.velocity())))
            }
        }
    }

    /// Back to the start: ``t = 0``, the state at ``start_y`` at rest.
    fn reset(&mut self) {
        self.t = 0.0;
        self.last_t = None;
        self.current_y.clone_from(&self.start_y);
        self.current_yd.fill(0.0);
        self.runner = None;
    }

    /// The weights, flat (``n_dims * n_weights_per_dim`` values, row by row).
    fn get_weights<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array1(py, self.weights.as_flat())
    }

    /// Sets the weights from ``n_dims * n_weights_per_dim`` values (flat or 2-D).
    fn set_weights(&mut self, weights: &Bound<'_, PyAny>) -> PyResult<()> {
        self.weights = weights_from(weights, self.n_dims, self.kernels())?;
        self.runner = None;
        Ok(())
    }

    /// The number of dimensions.
    #[getter]
    fn n_dims(&self) -> usize {
        self.n_dims
    }

    /// Weights per dimension.
    #[getter]
    fn n_weights_per_dim(&self) -> usize {
        self.kernels()
    }

    /// All weights (``n_dims * n_weights_per_dim``).
    #[getter]
    fn n_weights(&self) -> usize {
        self.n_dims * self.kernels()
    }

    /// The execution time in seconds.
    #[getter]
    fn execution_time_(&self) -> f64 {
        match &self.kind {
            Kind::Compat(c, _) => c.execution_time,
            Kind::Paper { system, .. } => system.duration_secs(),
        }
    }

    /// The time between two steps.
    #[getter]
    fn dt_(&self) -> f64 {
        self.dt()
    }

    /// The current time of ``step()``.
    #[getter]
    fn t(&self) -> f64 {
        self.t
    }

    /// The start position.
    #[getter]
    fn start_y<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array1(py, &self.start_y)
    }

    /// The goal position.
    #[getter]
    fn goal_y<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array1(py, &self.goal_y)
    }

    /// ``"movement_primitives"`` or ``"paper"``.
    #[getter]
    fn variant(&self) -> &'static str {
        match self.kind {
            Kind::Compat(..) => "movement_primitives",
            Kind::Paper { .. } => "paper",
        }
    }

    /// ``(alpha_y, beta_y)``.
    #[getter]
    fn gains(&self) -> (f64, f64) {
        match &self.kind {
            Kind::Compat(c, _) => (c.alpha_y, c.beta_y),
            Kind::Paper { system, .. } => (system.alpha_y, system.beta_y),
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "DMP(n_dims={}, execution_time={}, dt={}, n_weights_per_dim={}, variant={:?})",
            self.n_dims,
            self.execution_time_(),
            self.dt(),
            self.kernels(),
            self.variant()
        )
    }
}
