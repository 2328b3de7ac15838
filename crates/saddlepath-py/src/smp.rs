//! `saddlepath.SMP`.

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};

use saddlepath::{
    Activations, DwellRequest, Input, Model, Runner, Task, Topology, Trajectory,
    TransformationSystem, Weights, learn, rollout,
};

use crate::dmp::uniform_in_time;
use crate::{
    array1, count, demonstration, dimensions, float_list, floats, matrix, positive,
    times_and_positions, value_error, vector, weights_from,
};

/// An SHC-based Movement Primitive (Rouse and Daltorio, RA-L 2021, eqs. 5-7): a chain (or
/// cycle) of Lotka-Volterra saddles whose activations weight the forcing term.
///
/// The saddles' timing is designed so that each leads for its dwell: ``dwell="auto"`` (the
/// default) shares the execution time equally, a number gives every saddle that dwell (s), a
/// list gives one per saddle, ``"paper"`` keeps the paper's saddles (``alpha = 10``) undesigned.
/// The transformation system is the library's (eq. 1) with ``alpha_y = 25 / execution_time``
/// and ``beta_y = 6.25 / execution_time`` unless given: movement_primitives' gains on its time
/// scale. ``saddlepath.paper.smp()`` makes the paper's SMP (10 s, ``alpha_y = 4``,
/// ``beta_y = 1``, the script's learner).
#[pyclass(module = "saddlepath", name = "SMP")]
#[derive(Debug)]
pub struct Smp {
    n_dims: usize,
    smp: saddlepath::Smp,
    system: TransformationSystem,
    seed: u64,
    reference_learner: bool,
    activations: Activations,
    weights: Weights,
    start_y: Vec<f64>,
    goal_y: Vec<f64>,
    runner: Option<Runner>,
    hold: Option<usize>,
    t: f64,
}

/// The transformation system of an SMP (and a network) from Python: ``execution_time / dt``
/// steps, ``alpha_y = 25 / execution_time`` and ``beta_y = 6.25 / execution_time`` unless given.
pub(crate) fn smp_system(
    execution_time: f64,
    dt: f64,
    alpha_y: Option<f64>,
    beta_y: Option<f64>,
) -> PyResult<TransformationSystem> {
    let execution_time = positive(execution_time, "execution_time")?;
    let dt = positive(dt, "dt")?;
    let steps = (execution_time / dt).round();
    if !(1.0..=saddlepath::system::MAX_STEPS as f64).contains(&steps) {
        return Err(PyValueError::new_err(
            "execution_time / dt must be between 1 and 1000000 steps",
        ));
    }
    TransformationSystem::new(
        alpha_y.unwrap_or(saddlepath::compat::COMPAT_ALPHA_Y / execution_time),
        beta_y.unwrap_or(saddlepath::compat::COMPAT_BETA_Y / execution_time),
        1.0,
        dt,
        steps as usize,
    )
    .map_err(value_error)
}

/// A dwell request from Python: `"auto"` (or `None`), `"paper"` (no design), a number or a
/// sequence of numbers.
fn dwell_request(obj: Option<&Bound<'_, PyAny>>, kernels: usize) -> PyResult<Option<DwellRequest>> {
    let Some(obj) = obj else {
        return Ok(Some(DwellRequest::Auto));
    };
    if obj.is_none() {
        return Ok(Some(DwellRequest::Auto));
    }
    if obj.is_instance_of::<PyString>() {
        let s: String = obj.extract()?;
        return match s.as_str() {
            "auto" => Ok(Some(DwellRequest::Auto)),
            "paper" => Ok(None),
            _ => Err(PyValueError::new_err(format!(
                "dwell must be 'auto', 'paper', a number or {kernels} numbers, got {s:?}"
            ))),
        };
    }
    if let Ok(v) = obj.extract::<f64>() {
        return Ok(Some(DwellRequest::Uniform(positive(v, "dwell")?)));
    }
    let list = floats(obj, "dwell")?;
    if list.shape.len() != 1 || list.values.len() != kernels {
        return Err(PyValueError::new_err(format!(
            "dwell must have one value per saddle ({kernels}), got shape {:?}",
            list.shape
        )));
    }
    for v in &list.values {
        positive(*v, "every dwell")?;
    }
    Ok(Some(DwellRequest::PerSaddle(list.values)))
}

impl Smp {
    fn kernels(&self) -> usize {
        self.smp.kernels()
    }

    fn task(&self) -> Task {
        Task {
            start: self.start_y.clone(),
            start_velocity: vec![0.0; self.n_dims],
            goal: self.goal_y.clone(),
        }
    }

    fn runner(&mut self) -> PyResult<&mut Runner> {
        if self.runner.is_none() {
            let r = Runner::new(
                &Model::Smp(self.smp.clone()),
                &self.weights,
                &self.task(),
                &self.system,
                self.seed,
            )
            .map_err(value_error)?;
            self.runner = Some(r);
        }
        self.runner
            .as_mut()
            .ok_or_else(|| PyValueError::new_err("no runner"))
    }
}

#[pymethods]
impl Smp {
    #[new]
    #[pyo3(signature = (n_dims, execution_time=1.0, dt=0.01, n_saddles=10, dwell=None, topology="chain", alpha_y=None, beta_y=None, seed=0, learner="fit"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        n_dims: i64,
        execution_time: f64,
        dt: f64,
        n_saddles: i64,
        dwell: Option<&Bound<'_, PyAny>>,
        topology: &str,
        alpha_y: Option<f64>,
        beta_y: Option<f64>,
        seed: u64,
        learner: &str,
    ) -> PyResult<Self> {
        let n_dims = dimensions(n_dims)?;
        let k = count(n_saddles, "n_saddles", 1)?;
        let reference_learner = match learner {
            "fit" => false,
            "reference" => true,
            _ => {
                return Err(PyValueError::new_err(format!(
                    "learner must be 'fit' or 'reference', got {learner:?}"
                )));
            }
        };
        let system = smp_system(execution_time, dt, alpha_y, beta_y)?;
        let mut smp = saddlepath::Smp::paper(k).map_err(value_error)?;
        smp.topology = match topology {
            "chain" => Topology::Chain,
            "cycle" => Topology::Cycle,
            _ => {
                return Err(PyValueError::new_err(format!(
                    "topology must be 'chain' or 'cycle', got {topology:?}"
                )));
            }
        };
        let request = dwell_request(dwell, k)?;
        let smp = match request {
            Some(r) => smp.designed(&r, &system).map_err(value_error)?,
            None => smp,
        };
        let activations = Model::Smp(smp.clone())
            .activations(&system, seed)
            .map_err(value_error)?;
        Ok(Self {
            n_dims,
            smp,
            system,
            seed,
            reference_learner,
            activations,
            weights: Weights::zeros(n_dims, k).map_err(value_error)?,
            start_y: vec![0.0; n_dims],
            goal_y: vec![0.0; n_dims],
            runner: None,
            hold: None,
            t: 0.0,
        })
    }

    /// Learns the weights from a demonstration ``T`` (n_steps,) and ``Y`` (n_steps, n_dims)
    /// and configures ``start_y = Y[0]``, ``goal_y = Y[-1]``; the demonstration's span is
    /// mapped onto the execution time.
    #[pyo3(signature = (T, Y))]
    #[allow(non_snake_case)]
    fn imitate(&mut self, T: &Bound<'_, PyAny>, Y: &Bound<'_, PyAny>) -> PyResult<()> {
        let dims = self.n_dims;
        let (times, points) = demonstration(T, Y, dims)?;
        let l = times.len();
        let start = points[..dims].to_vec();
        let goal = points[(l - 1) * dims..].to_vec();
        let path = Trajectory::new(dims, uniform_in_time(&times, &points, dims), goal.clone())
            .map_err(value_error)?;
        let task = Task {
            start: start.clone(),
            start_velocity: vec![0.0; dims],
            goal: goal.clone(),
        };
        let learned = if self.reference_learner {
            Model::Smp(self.smp.clone()).learn_reference(&self.system, &path, self.seed)
        } else {
            learn::rollout_fit(&self.system, &self.activations, &task, &path)
        }
        .map_err(value_error)?;
        self.weights = learned.weights;
        self.start_y = start;
        self.goal_y = goal;
        self.runner = None;
        Ok(())
    }

    /// Sets the start and the goal; ``None`` keeps a value. A new goal takes effect at the next
    /// step; a new start at the next ``reset()`` or ``open_loop()``.
    #[pyo3(signature = (start_y=None, goal_y=None))]
    fn configure(
        &mut self,
        start_y: Option<&Bound<'_, PyAny>>,
        goal_y: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let start = start_y
            .map(|s| vector(s, "start_y", self.n_dims))
            .transpose()?;
        let goal = goal_y
            .map(|g| vector(g, "goal_y", self.n_dims))
            .transpose()?;
        if let Some(s) = start {
            self.start_y = s;
            if self.t == 0.0 {
                self.runner = None;
            }
        }
        if let Some(g) = goal {
            if let Some(r) = self.runner.as_mut() {
                r.set_goal(&g).map_err(value_error)?;
            }
            self.goal_y = g;
        }
        Ok(())
    }

    /// The whole movement from ``start_y`` at rest: ``(T, Y)``, ``T = 0, dt, ..., N dt``.
    fn open_loop<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let dims = self.n_dims;
        let run = py
            .detach(|| rollout(&self.system, &self.activations, &self.weights, &self.task()))
            .map_err(value_error)?;
        let (t, y) = times_and_positions(&run, self.system.dt_secs);
        Ok((array1(py, &t), matrix(py, y, t.len(), dims)?))
    }

    /// The activations of the open loop: (n_steps - 1, n_saddles), row ``k`` after step ``k``.
    fn open_loop_activations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let (k, n) = (self.activations.kernels(), self.activations.steps());
        let mut values = vec![0.0; n * k];
        for i in 0..k {
            for (step, v) in self.activations.kernel(i).iter().enumerate() {
                values[step * k + i] = *v;
            }
        }
        matrix(py, values, n, k)
    }

    /// One step of ``dt`` (with the hold, if any): the next ``(y, yd)``. As in
    /// movement_primitives, the primitive integrates its own state; ``last_y`` and ``last_yd``
    /// are checked but not fed back. Stepping ``N`` times gives ``open_loop()`` exactly when
    /// nothing is held.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        last_y: &Bound<'py, PyAny>,
        last_yd: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        vector(last_y, "last_y", self.n_dims)?;
        vector(last_yd, "last_yd", self.n_dims)?;
        let dt = self.system.dt_secs;
        let input = match self.hold {
            Some(i) => Input::hold(i),
            None => Input::NONE,
        };
        let r = self.runner()?;
        r.step(dt, &input).map_err(value_error)?;
        let out = (array1(py, r.position()), array1(py, r.velocity()));
        self.t += dt;
        Ok(out)
    }

    /// Holds the channel at saddle ``i`` (0-based) from the next step on, until ``release()``.
    fn hold(&mut self, i: i64) -> PyResult<()> {
        let k = self.kernels();
        match usize::try_from(i) {
            Ok(i) if i < k => {
                self.hold = Some(i);
                Ok(())
            }
            _ => Err(PyValueError::new_err(format!(
                "saddle index must be between 0 and {}, got {i}",
                k - 1
            ))),
        }
    }

    /// Ends a hold: the next saddle takes over about one dwell later.
    fn release(&mut self) {
        self.hold = None;
    }

    /// The held saddle, or ``None``.
    #[getter]
    fn held(&self) -> Option<usize> {
        self.hold
    }

    /// Back to the start: ``t = 0``, ``start_y`` at rest, the channel's initial state. A hold
    /// stays until ``release()``.
    fn reset(&mut self) {
        self.runner = None;
        self.t = 0.0;
    }

    /// The weights, flat (``n_dims * n_saddles`` values, row by row). Weight ``w`` of a saddle
    /// puts its point at ``goal + w / (alpha_y beta_y)``.
    fn get_weights<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array1(py, self.weights.as_flat())
    }

    /// Sets the weights from ``n_dims * n_saddles`` values (flat or 2-D).
    fn set_weights(&mut self, weights: &Bound<'_, PyAny>) -> PyResult<()> {
        self.weights = weights_from(weights, self.n_dims, self.kernels())?;
        self.runner = None;
        Ok(())
    }

    /// The saddle with the largest activation after the last step (0 before the first).
    #[getter]
    fn active_saddle(&self) -> usize {
        self.runner.as_ref().map_or(0, Runner::active)
    }

    /// The activations ``a_i`` after the last step (n_saddles,).
    #[getter]
    fn activations<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        match &self.runner {
            Some(r) => array1(py, r.activations()),
            None => array1(py, &vec![0.0; self.kernels()]),
        }
    }

    /// ``"chain"`` or ``"cycle"``.
    #[getter]
    fn topology(&self) -> &'static str {
        match self.smp.topology {
            Topology::Chain => "chain",
            Topology::Cycle => "cycle",
        }
    }

    /// The saddle that saddle ``i`` hands over to, or ``None`` (the end of a chain).
    fn successor(&self, i: usize) -> Option<usize> {
        self.smp.successor(i)
    }

    /// Every saddle's timing in the open loop: a list of dicts with ``index``, ``alpha``,
    /// ``beta``, ``nu``, ``enter_s`` (``None`` if it never leads), ``predicted_s`` and
    /// ``measured_s``.
    fn timing<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let timing = self.smp.timing_of(&self.activations, &self.system);
        let list = PyList::empty(py);
        for s in &timing.saddles {
            let d = PyDict::new(py);
            d.set_item("index", s.index)?;
            d.set_item("alpha", s.alpha)?;
            d.set_item("beta", s.beta)?;
            d.set_item("nu", s.nu)?;
            d.set_item("enter_s", s.enter_s)?;
            d.set_item("predicted_s", s.predicted_s)?;
            d.set_item("measured_s", s.measured_s)?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// The measured dwell of every saddle in the open loop (s).
    fn dwell_times<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let timing = self.smp.timing_of(&self.activations, &self.system);
        let v: Vec<f64> = timing.saddles.iter().map(|s| s.measured_s).collect();
        float_list(py, &v)
    }

    /// The number of dimensions.
    #[getter]
    fn n_dims(&self) -> usize {
        self.n_dims
    }

    /// The number of saddles.
    #[getter]
    fn n_saddles(&self) -> usize {
        self.kernels()
    }

    /// Weights per dimension (one per saddle).
    #[getter]
    fn n_weights_per_dim(&self) -> usize {
        self.kernels()
    }

    /// All weights.
    #[getter]
    fn n_weights(&self) -> usize {
        self.n_dims * self.kernels()
    }

    /// The execution time (``N dt``, s).
    #[getter]
    fn execution_time_(&self) -> f64 {
        self.system.duration_secs()
    }

    /// The time step.
    #[getter]
    fn dt_(&self) -> f64 {
        self.system.dt_secs
    }

    /// The time stepped since the last reset.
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

    /// ``(alpha_y, beta_y)`` of the transformation system.
    #[getter]
    fn gains(&self) -> (f64, f64) {
        (self.system.alpha_y, self.system.beta_y)
    }

    fn __repr__(&self) -> String {
        format!(
            "SMP(n_dims={}, execution_time={}, dt={}, n_saddles={}, topology={:?})",
            self.n_dims,
            self.system.duration_secs(),
            self.system.dt_secs,
            self.kernels(),
            self.topology()
        )
    }
}

/// An SMP with the paper's system and channel, undesigned (`saddlepath.paper.smp`).
pub(crate) fn paper_smp(n_dims: usize, kernels: usize, seed: u64) -> PyResult<Smp> {
    let system = TransformationSystem::default();
    let smp = saddlepath::Smp::paper(kernels).map_err(value_error)?;
    let activations = Model::Smp(smp.clone())
        .activations(&system, seed)
        .map_err(value_error)?;
    if n_dims == 0 {
        return Err(PyTypeError::new_err("n_dims must be at least 1"));
    }
    Ok(Smp {
        n_dims,
        smp,
        system,
        seed,
        reference_learner: true,
        activations,
        weights: Weights::zeros(n_dims, kernels).map_err(value_error)?,
        start_y: vec![0.0; n_dims],
        goal_y: vec![0.0; n_dims],
        runner: None,
        hold: None,
        t: 0.0,
    })
}
