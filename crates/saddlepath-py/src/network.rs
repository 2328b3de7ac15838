//! `saddlepath.Network`: a branching SMP (`docs/reference.md` §8) from Python.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use saddlepath::learn::{RouteDemo, routes_fit};
use saddlepath::noise::{Stream, seeded};
use saddlepath::{
    Activations, Decision, DwellRequest, Graph, Route, Task, Trajectory, TransformationSystem,
    Weights, rollout,
};

use crate::dmp::uniform_in_time;
use crate::smp::smp_system;
use crate::{
    array1, count, demonstration, dimensions, matrix, positive, times_and_positions, value_error,
    vector,
};

/// A branching SMP: saddles joined by directed edges (a saddle with several successors is a
/// branch, one with several predecessors a merge; saddle 0 starts), learned from one
/// demonstration per route and run along a route or with decisions (a bias on a successor).
///
/// Every saddle leads for ``dwell`` seconds along the routes: ``"auto"`` (the default) shares
/// the execution time along the longest route, a number gives every saddle that dwell, a list
/// one per saddle; the saddles are designed by simulation, each route run steered along it
/// (``docs/reference.md`` §8.5). A graph with a cycle is not designed: ``dwell="paper"`` keeps
/// the paper's saddles.
/// The transformation system is ``saddlepath.SMP``'s: ``alpha_y = 25 / execution_time``,
/// ``beta_y = 6.25 / execution_time`` unless given.
#[pyclass(module = "saddlepath", name = "Network")]
#[derive(Debug)]
pub struct Network {
    n_dims: usize,
    smp: saddlepath::Smp,
    system: TransformationSystem,
    seed: u64,
    weights: Weights,
    start_y: Vec<f64>,
    goal_y: Vec<f64>,
    routes: Vec<Vec<usize>>,
    last_route: Route,
}

/// A route from Python: its saddles as 0-based indices.
fn saddles(route: &[i64]) -> PyResult<Vec<usize>> {
    route
        .iter()
        .map(|&s| usize::try_from(s))
        .collect::<Result<_, _>>()
        .map_err(|_| PyValueError::new_err("a route's saddles are 0-based indices"))
}

/// `Network.open_loop`'s decisions: `(saddle, threshold, steps, bias)` tuples.
type DecisionTuple = (i64, f64, Option<i64>, f64);

impl Network {
    fn task(&self) -> Task {
        Task {
            start: self.start_y.clone(),
            start_velocity: vec![0.0; self.n_dims],
            goal: self.goal_y.clone(),
        }
    }

    fn run(&self, decisions: &[Decision]) -> PyResult<(Activations, Route)> {
        self.smp
            .activations_deciding(
                &self.system,
                &mut seeded(self.seed, Stream::RolloutNoise),
                decisions,
            )
            .map_err(value_error)
    }

    fn route_decisions(&self, route: &[i64]) -> PyResult<Vec<Decision>> {
        self.smp
            .route_decisions(&saddles(route)?)
            .map_err(value_error)
    }
}

#[pymethods]
impl Network {
    #[new]
    #[pyo3(signature = (n_dims, n_saddles, edges, execution_time=1.0, dt=0.01, dwell=None, alpha_y=None, beta_y=None, seed=0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        n_dims: i64,
        n_saddles: i64,
        edges: Vec<(i64, i64)>,
        execution_time: f64,
        dt: f64,
        dwell: Option<&Bound<'_, PyAny>>,
        alpha_y: Option<f64>,
        beta_y: Option<f64>,
        seed: u64,
    ) -> PyResult<Self> {
        let n_dims = dimensions(n_dims)?;
        let k = count(n_saddles, "n_saddles", 1)?;
        let edges = edges
            .into_iter()
            .map(|(f, t)| Ok((usize::try_from(f)?, usize::try_from(t)?)))
            .collect::<Result<Vec<_>, std::num::TryFromIntError>>()
            .map_err(|_| PyValueError::new_err("edges join 0-based saddle indices"))?;
        let graph = Graph::new(k, edges).map_err(value_error)?;
        let request = match dwell {
            None => Some(DwellRequest::Auto),
            Some(obj) => match obj.extract::<String>() {
                Ok(text) if text == "auto" => Some(DwellRequest::Auto),
                Ok(text) if text == "paper" => None,
                Ok(text) => {
                    return Err(PyValueError::new_err(format!(
                        "dwell must be 'auto', 'paper', a number or {k} numbers, got {text:?}"
                    )));
                }
                Err(_) => match obj.extract::<f64>() {
                    Ok(v) => Some(DwellRequest::Uniform(positive(v, "dwell")?)),
                    Err(_) => {
                        let list = vector(obj, "dwell", k)?;
                        for v in &list {
                            positive(*v, "every dwell")?;
                        }
                        Some(DwellRequest::PerSaddle(list))
                    }
                },
            },
        };
        let system = smp_system(execution_time, dt, alpha_y, beta_y)?;
        let mut smp = saddlepath::Smp::paper(k).map_err(value_error)?;
        smp.graph = Some(graph);
        smp.validate().map_err(value_error)?;
        let smp = match request {
            Some(r) => smp.designed(&r, &system).map_err(value_error)?,
            None => smp,
        };
        Ok(Self {
            n_dims,
            smp,
            system,
            seed,
            weights: Weights::zeros(n_dims, k).map_err(value_error)?,
            start_y: vec![0.0; n_dims],
            goal_y: vec![0.0; n_dims],
            routes: Vec::new(),
            last_route: Route::default(),
        })
    }

    /// Learns the weights from one demonstration per route, in one least-squares problem:
    /// ``routes[r]`` (the saddles from 0 along the edges) is shown by ``Ts[r]``, ``Ys[r]``. The
    /// routes share the transformation system's goal, the first demonstration's first point;
    /// ``start_y`` becomes it too (each route ends through its own last saddles).
    #[pyo3(signature = (routes, Ts, Ys))]
    #[allow(non_snake_case)]
    fn imitate(
        &mut self,
        routes: Vec<Vec<i64>>,
        Ts: Vec<Bound<'_, PyAny>>,
        Ys: Vec<Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        if routes.len() != Ts.len() || routes.len() != Ys.len() {
            return Err(PyValueError::new_err(format!(
                "give one demonstration per route: {} routes, {} Ts, {} Ys",
                routes.len(),
                Ts.len(),
                Ys.len()
            )));
        }
        let dims = self.n_dims;
        let mut paths = Vec::with_capacity(routes.len());
        for (t, y) in Ts.iter().zip(&Ys) {
            let (times, points) = demonstration(t, y, dims)?;
            let goal = points[(times.len() - 1) * dims..].to_vec();
            paths.push(
                Trajectory::new(dims, uniform_in_time(&times, &points, dims), goal)
                    .map_err(value_error)?,
            );
        }
        let routes = routes
            .iter()
            .map(|r| saddles(r))
            .collect::<PyResult<Vec<_>>>()?;
        let goal = paths
            .first()
            .map(|p| p.point(0).to_vec())
            .ok_or_else(|| PyValueError::new_err("at least one demonstration is needed"))?;
        let tasks: Vec<Task> = paths
            .iter()
            .map(|p| Task {
                goal: goal.clone(),
                ..Task::reference(p)
            })
            .collect();
        let demos: Vec<RouteDemo<'_>> = routes
            .iter()
            .zip(&paths)
            .zip(&tasks)
            .map(|((route, trajectory), task)| RouteDemo {
                route,
                trajectory,
                task,
            })
            .collect();
        let learned =
            routes_fit(&self.system, &self.smp, &demos, self.seed).map_err(value_error)?;
        self.weights = learned
            .weights
            .into_iter()
            .next()
            .ok_or_else(|| PyValueError::new_err("no route learned"))?;
        self.start_y = goal.clone();
        self.goal_y = goal;
        self.routes = routes;
        Ok(())
    }

    /// The whole movement from ``start_y`` at rest, ``(T, Y)``: steered along ``route`` (as
    /// ``imitate`` steers each demonstration), or with ``decisions``, a list of
    /// ``(saddle, threshold, steps, bias)`` (bias ``saddle``, a successor, from the step its
    /// predecessor leads with at least ``threshold``, for ``steps`` steps or, with ``None``,
    /// while it leads; ``bias`` per second), or left to the noise. ``last_route`` is then the
    /// saddles the run passed.
    #[pyo3(signature = (route=None, decisions=None))]
    fn open_loop<'py>(
        &mut self,
        py: Python<'py>,
        route: Option<Vec<i64>>,
        decisions: Option<Vec<DecisionTuple>>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let decisions = match (route, decisions) {
            (Some(_), Some(_)) => {
                return Err(PyValueError::new_err("give a route or decisions, not both"));
            }
            (Some(r), None) => self.route_decisions(&r)?,
            (None, Some(list)) => list
                .into_iter()
                .map(|(saddle, threshold, steps, bias)| {
                    let index = |v: i64, what: &str| {
                        usize::try_from(v).map_err(|_| {
                            PyValueError::new_err(format!("a decision's {what} must be >= 0"))
                        })
                    };
                    Ok(Decision {
                        saddle: index(saddle, "saddle")?,
                        threshold,
                        steps: steps.map(|s| index(s, "steps")).transpose()?,
                        bias,
                    })
                })
                .collect::<PyResult<_>>()?,
            (None, None) => Vec::new(),
        };
        let (activations, taken) = self.run(&decisions)?;
        let run = rollout(&self.system, &activations, &self.weights, &self.task())
            .map_err(value_error)?;
        self.last_route = taken;
        let (t, y) = times_and_positions(&run, self.system.dt_secs);
        Ok((array1(py, &t), matrix(py, y, t.len(), self.n_dims)?))
    }

    /// Gives end ``end`` (a saddle with no successor) its own goal: the weights of the saddles
    /// that lead only to it move so that the learned route to it ends exactly at ``point``
    /// (``docs/reference.md`` §8.3); the other routes keep their ends.
    fn set_end_goal(&mut self, end: i64, point: &Bound<'_, PyAny>) -> PyResult<()> {
        let point = vector(point, "point", self.n_dims)?;
        let end = usize::try_from(end)
            .map_err(|_| PyValueError::new_err("end must be a 0-based saddle index"))?;
        self.smp.arm(end).map_err(value_error)?;
        let route = self
            .routes
            .iter()
            .find(|r| r.last() == Some(&end))
            .cloned()
            .ok_or_else(|| {
                PyValueError::new_err(format!(
                    "no learned route ends at saddle {end}: imitate one first"
                ))
            })?;
        let decisions = self.smp.route_decisions(&route).map_err(value_error)?;
        let (activations, _) = self.run(&decisions)?;
        self.weights = self
            .smp
            .place_end(
                &self.system,
                &activations,
                &self.weights,
                &self.task(),
                end,
                &point,
            )
            .map_err(value_error)?;
        Ok(())
    }

    /// The saddles with no successor, where a route can end.
    fn ends(&self) -> Vec<usize> {
        self.smp.ends()
    }

    /// The edges, ``(from, to)``.
    #[getter]
    fn edges(&self) -> Vec<(usize, usize)> {
        self.smp
            .graph
            .as_ref()
            .map(|g| g.edges().to_vec())
            .unwrap_or_default()
    }

    /// The saddles the last ``open_loop`` passed, in order.
    #[getter]
    fn last_route(&self) -> Vec<usize> {
        self.last_route.saddles.clone()
    }

    /// When each saddle of ``last_route`` first led (seconds from the start).
    #[getter]
    fn last_entries(&self) -> Vec<f64> {
        self.last_route
            .entered
            .iter()
            .map(|&step| step as f64 * self.system.dt_secs)
            .collect()
    }

    /// The start (``imitate`` sets it to the first demonstration's first point).
    #[getter]
    fn start_y<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array1(py, &self.start_y)
    }

    /// The weights, (n_dims, n_saddles).
    fn get_weights<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let values: Vec<f64> = self.weights.rows().flatten().copied().collect();
        matrix(py, values, self.n_dims, self.smp.kernels())
    }
}
