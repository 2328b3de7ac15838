//! A branching SMP in the app (`docs/reference.md` §8, §8.6): a second route drawn from a
//! point of the path, both routes learned by one saddle network, and the route decided live.
//!
//! The document keeps the [`Branch`] (where it leaves the path and the stroke drawn from there);
//! everything else is derived ([`RoutesView`]): the network, its weights, and one run per route.
//! The network is the document's chain SMP (its `K` saddles and their `α, β, ν, ε`, timing
//! included) with a second tail: saddle `s`, the one active where the branch leaves the path,
//! hands over either to `s + 1` (the first route) or to saddle `K` (the branch), and the branch
//! has as many saddles as the first route has after `s`, each timed as its counterpart, so both
//! routes last as long. Both routes are learned in one least-squares problem
//! (`saddlepath::learn::routes_fit`), each demonstration steered along its route. The DMP has
//! no saddles to branch at: it keeps learning the first route only.
//!
//! A decision is view state, never an edit ([`Decisions`]): from a step on, the branch saddle's
//! successor on the chosen route gets the bias the library steers a route with while learning
//! ([`Network::bias`], eq. 6's input) while the branch saddle is active; the run is stepped by
//! the library's `Runner` and reports the route taken.

use saddlepath::learn::{RouteDemo, routes_fit};
use saddlepath::{
    Graph, Input, Model, Runner, Smp, Task, Topology, Trajectory, TransformationSystem, Weights,
};

use crate::derived::Derived;
use crate::document::{DIMENSIONS, Document, MAX_STROKE_POINTS};
use crate::error::{AppError, AppResult};

/// The most kernels a document with a branch may have (the network has up to `2K − 1` saddles,
/// learned in one least-squares problem and searched for its decision deadline at every change).
pub const MAX_BRANCH_KERNELS: usize = 200;

/// The initial activation of a saddle that is not one of the first two (the script's `a0`).
const TAIL_A0: f64 = 1e-9;

/// A second route: it leaves the document's path at point `at` and follows `points`.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    /// The index of the path point the branch starts at (past the start, before the end).
    pub at: usize,
    /// The stroke drawn from there (resampled, at least 2 points); its last point is the
    /// branch's end.
    pub points: Vec<[f64; 2]>,
}

impl Branch {
    /// Checks the branch against the document's path `path`: it starts past the path's first
    /// point and leaves at least two of its points after it (the branch's own time), and its
    /// stroke is finite, of 2 to [`MAX_STROKE_POINTS`] points.
    ///
    /// # Errors
    /// [`AppError::Stroke`] saying what is wrong.
    pub fn check(&self, path: &Trajectory) -> AppResult<()> {
        let n = path.len();
        if self.at == 0 {
            return Err(AppError::Stroke(
                "a branch starts past the path's first point".into(),
            ));
        }
        if self.at + 2 >= n {
            return Err(AppError::Stroke(format!(
                "the branch starts at point {} of {n}: too close to the path's end to leave it",
                self.at + 1
            )));
        }
        if !(2..=MAX_STROKE_POINTS).contains(&self.points.len()) {
            return Err(AppError::Stroke(format!(
                "a branch has 2 to {MAX_STROKE_POINTS} points, this one {}",
                self.points.len()
            )));
        }
        if self.points.iter().flatten().any(|v| !v.is_finite()) {
            return Err(AppError::Stroke(
                "the branch has a non-finite coordinate".into(),
            ));
        }
        Ok(())
    }

    /// Where the branch ends: its stroke's last point, the second route's own goal.
    #[must_use]
    pub fn end(&self) -> Option<[f64; 2]> {
        self.points.last().copied()
    }

    /// The branch with its end moved by `delta` and the stroke bent to follow: point `j` of
    /// `n` moves by `delta · j/(n − 1)`, so the stroke still leaves the path where it did and
    /// keeps its shape near there. The first route, and the stem both share, are untouched.
    #[must_use]
    pub fn with_end_moved(&self, delta: [f64; 2]) -> Self {
        let last = self.points.len().saturating_sub(1).max(1) as f64;
        let points = self
            .points
            .iter()
            .enumerate()
            .map(|(j, p)| {
                let u = j as f64 / last;
                [p[0] + u * delta[0], p[1] + u * delta[1]]
            })
            .collect();
        Self {
            at: self.at,
            points,
        }
    }

    /// The second route's demonstration: the path up to point `at`, then the branch's stroke
    /// spread over the path's remaining points (so both demonstrations have the same number of
    /// points, and the shared part is at the same times), ending at the stroke's end.
    ///
    /// # Errors
    /// As [`Branch::check`], or when the library refuses the points.
    pub fn demonstration(&self, path: &Trajectory) -> AppResult<Trajectory> {
        self.check(path)?;
        let n = path.len();
        let mut flat: Vec<f64> = path.points().take(self.at + 1).flatten().copied().collect();
        // The stroke over points at + 1 ..= n − 1, evenly in its own sample index.
        let tail = n - 1 - self.at;
        let last = self.points.len() - 1;
        for j in 1..=tail {
            let u = j as f64 * last as f64 / tail as f64;
            let i = (u.floor() as usize).min(last - 1);
            let f = u - i as f64;
            let (a, b) = (self.points[i], self.points[i + 1]);
            flat.push(a[0] + f * (b[0] - a[0]));
            flat.push(a[1] + f * (b[1] - a[1]));
        }
        let end = self.points[last];
        Ok(Trajectory::new(DIMENSIONS, flat, end.to_vec())?)
    }
}

/// The index of the point of `path` (past the first, leaving two after it) nearest `start`, if
/// one is within `radius` (model units): where a stroke starting at `start` branches off.
#[must_use]
pub fn branch_point(path: &Trajectory, start: [f64; 2], radius: f64) -> Option<usize> {
    let n = path.len();
    (1..n.saturating_sub(2))
        .map(|i| {
            let p = path.point(i);
            (i, (p[0] - start[0]).hypot(p[1] - start[1]))
        })
        .filter(|(_, d)| d.is_finite() && *d <= radius)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}

/// The branching network built from the chain SMP, and its two routes.
#[derive(Debug, Clone, PartialEq)]
pub struct Network {
    /// The SMP with its graph of saddles.
    pub smp: Smp,
    /// The saddle with two successors (0-based).
    pub branch_saddle: usize,
    /// The saddles of each route, from saddle 0 to its end.
    pub routes: [Vec<usize>; 2],
    /// The input a decision gives the chosen successor (eq. 6, per second): the one the
    /// library steers a demonstration's route with while learning (`Smp::route_decisions`).
    pub bias: f64,
}

impl Network {
    /// The network of the chain `chain` (K saddles) branching at saddle `s`: `0 → … → K − 1`
    /// and `s → K → … → 2K − 2 − s`, the branch's saddles timed as the first route's after `s`.
    ///
    /// # Errors
    /// [`AppError::Invalid`] for a cycle, or `s` not before the last saddle; the library's
    /// errors for the graph or the SMP.
    pub fn new(chain: &Smp, s: usize) -> AppResult<Self> {
        if chain.topology != Topology::Chain || chain.graph.is_some() {
            return Err(AppError::Invalid(
                "a branch needs the chain topology (a cycle has no end to branch towards)".into(),
            ));
        }
        let k = chain.kernels();
        if s + 1 >= k {
            return Err(AppError::Invalid(format!(
                "the branch leaves the path where the last saddle ({k}) is active: start it \
                 earlier on the path"
            )));
        }
        let tail: Vec<usize> = (s + 1..k).collect();
        let total = k + tail.len();
        let mut smp = chain.clone();
        let extend = |v: &mut Vec<f64>| {
            let copy: Vec<f64> = tail.iter().map(|&i| v[i]).collect();
            v.extend(copy);
        };
        extend(&mut smp.alpha);
        extend(&mut smp.beta);
        extend(&mut smp.nu);
        extend(&mut smp.epsilon);
        // The branch's first saddle starts as its rival does: neither route is favoured.
        let a0: Vec<f64> = (0..tail.len())
            .map(|j| if j == 0 { chain.a0[s + 1] } else { TAIL_A0 })
            .collect();
        smp.a0.extend(a0);
        let mut edges: Vec<(usize, usize)> = (1..k).map(|i| (i - 1, i)).collect();
        edges.push((s, k));
        edges.extend((k + 1..total).map(|i| (i - 1, i)));
        smp.graph = Some(Graph::new(total, edges)?);
        smp.validate()?;
        let first: Vec<usize> = (0..k).collect();
        let second: Vec<usize> = (0..=s).chain(k..total).collect();
        let bias = smp
            .route_decisions(&second)?
            .first()
            .map(|d| d.bias)
            .ok_or_else(|| AppError::Invalid("the network has no branch to decide".into()))?;
        Ok(Self {
            smp,
            branch_saddle: s,
            routes: [first, second],
            bias,
        })
    }

    /// The successor of the branch saddle on route `route` (0 or 1).
    #[must_use]
    pub fn choice(&self, route: usize) -> Option<usize> {
        self.routes
            .get(route)
            .and_then(|r| r.get(self.branch_saddle + 1))
            .copied()
    }
}

/// The saddle a branch from path point `at` leaves at: the chain's saddle with the largest
/// activation at that point's time (the path's points are spread evenly over the movement).
#[must_use]
pub fn branch_saddle(dominant: &[usize], at: usize, points: usize, steps: usize) -> usize {
    let step = if points > 1 {
        ((at as f64 / (points - 1) as f64) * steps as f64).round() as usize
    } else {
        0
    };
    // `dominant[k]` is the saddle after step k + 1.
    dominant
        .get(step.saturating_sub(1).min(dominant.len().saturating_sub(1)))
        .copied()
        .unwrap_or(0)
}

/// A choice of route from a step on: `(step, route)`, route 0 or 1.
pub type Decision = (usize, usize);

/// One run of the network with a list of decisions, stepped by the library's `Runner`.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteRun {
    /// The decisions it was run with, in order of their steps.
    pub decisions: Vec<Decision>,
    /// The end effector after every step (`steps + 1` points, the start first).
    pub positions: Vec<[f64; 2]>,
    /// The saddle with the largest activation after each step.
    pub dominant: Vec<usize>,
    /// The saddles it passed, in order.
    pub saddles: Vec<usize>,
    /// The route it took (0 or 1), or `None` when it took neither successor of the branch.
    pub taken: Option<usize>,
}

impl RouteRun {
    /// The position at sample `sample` (clamped to the run).
    #[must_use]
    pub fn position(&self, sample: usize) -> [f64; 2] {
        let last = self.positions.len().saturating_sub(1);
        self.positions
            .get(sample.min(last))
            .copied()
            .unwrap_or([0.0; 2])
    }
}

/// What the routes depend on: if it is the same, the derived routes are kept.
#[derive(Debug, Clone, PartialEq)]
struct RoutesKey {
    branch: Branch,
    trajectory: Trajectory,
    chain: Smp,
    system: TransformationSystem,
    seed: u64,
}

/// The derived state of a branch: the network, its learned weights, a run along each route
/// and the moments of the decision.
#[derive(Debug, Clone, PartialEq)]
pub struct RoutesView {
    key: RoutesKey,
    /// The network.
    pub network: Network,
    /// Its weights (`2 × saddles`), learned from both demonstrations.
    pub weights: Weights,
    /// Both demonstrations (the path, and the path with the branch).
    pub demonstrations: [Trajectory; 2],
    /// The task every run starts from (the path's start; its goal is the path's).
    pub task: Task,
    /// A run that takes each route when decided from the start (the other one's ghost).
    pub runs: [RouteRun; 2],
    /// The step from which the branch saddle leads (the earliest over both runs).
    pub branch_step: usize,
    /// The step at which the routes part: a successor of the branch saddle leads (the earliest
    /// over both runs).
    pub part_step: usize,
    /// The latest step from which a decision still takes either route.
    pub deadline_step: usize,
    /// The residual of the one least-squares problem.
    pub residual: f64,
    system: TransformationSystem,
    seed: u64,
}

impl RoutesView {
    /// Runs the network with `decisions` (`(step, route)`, in order): while the branch saddle
    /// leads, the successor on the route of the latest decision made by then gets
    /// [`Network::bias`]; with no decision yet, nothing does.
    ///
    /// # Errors
    /// A route other than 0 or 1, or the library's errors (divergence).
    pub fn run(&self, decisions: &[Decision]) -> AppResult<RouteRun> {
        let net = &self.network;
        let choices = decisions
            .iter()
            .map(|&(step, route)| {
                net.choice(route)
                    .map(|saddle| (step, saddle))
                    .ok_or_else(|| {
                        AppError::Invalid(format!("route {} does not exist: 1 or 2", route + 1))
                    })
            })
            .collect::<AppResult<Vec<_>>>()?;
        let model = Model::Smp(net.smp.clone());
        let mut runner = Runner::new(&model, &self.weights, &self.task, &self.system, self.seed)?;
        let steps = self.system.steps;
        let mut positions = Vec::with_capacity(steps + 1);
        let mut dominant = Vec::with_capacity(steps);
        let at = |r: &Runner| {
            let p = r.position();
            [p[0], p[1]]
        };
        positions.push(at(&runner));
        for step in 0..steps {
            if runner.active() == net.branch_saddle
                && let Some(&(_, saddle)) = choices.iter().rev().find(|(from, _)| *from <= step)
            {
                runner.bias(saddle, net.bias)?;
            }
            runner.step(self.system.dt_secs, &Input::NONE)?;
            positions.push(at(&runner));
            dominant.push(runner.active());
        }
        let saddles = runner
            .route()
            .map(|r| r.saddles.clone())
            .unwrap_or_default();
        let after = saddles
            .iter()
            .position(|&s| s == net.branch_saddle)
            .and_then(|i| saddles.get(i + 1).copied());
        let taken = (0..2).find(|&r| after.is_some() && net.choice(r) == after);
        Ok(RouteRun {
            decisions: decisions.to_vec(),
            positions,
            dominant,
            saddles,
            taken,
        })
    }

    /// The movement's time step, in seconds.
    #[must_use]
    pub fn dt_secs(&self) -> f64 {
        self.system.dt_secs
    }

    /// The branch's first point (where it leaves the path).
    #[must_use]
    pub fn branch_point(&self) -> [f64; 2] {
        let p = self.demonstrations[0].point(self.key.branch.at);
        [p[0], p[1]]
    }
}

/// The routes of `doc` (with `derived`, its state without them), or `None` without a branch;
/// `current` is kept when nothing it depends on changed.
///
/// # Errors
/// [`AppError::Invalid`] for too many kernels, a cycle, a branch the network cannot learn or
/// decide (the library's reason in the message); nothing is learned then.
pub fn derive(
    doc: &Document,
    derived: &Derived,
    current: Option<&RoutesView>,
) -> AppResult<Option<RoutesView>> {
    let Some(branch) = &doc.routes else {
        return Ok(None);
    };
    let k = doc.params.kernels();
    if k > MAX_BRANCH_KERNELS {
        return Err(AppError::Invalid(format!(
            "a branch works with at most {MAX_BRANCH_KERNELS} kernels (K = {k}): remove the \
             branch first"
        )));
    }
    let key = RoutesKey {
        branch: branch.clone(),
        trajectory: doc.trajectory.clone(),
        chain: derived.models().smp.clone(),
        system: doc.params.model.system,
        seed: doc.params.model.seed,
    };
    if let Some(view) = current.filter(|v| v.key == key) {
        return Ok(Some(view.clone()));
    }
    learn(key, &derived.smp.dominant)
        .map(Some)
        .map_err(|e| AppError::Invalid(format!("the branch cannot be learned: {e}")))
}

fn learn(key: RoutesKey, dominant: &[usize]) -> AppResult<RoutesView> {
    let doc_points = key.trajectory.len();
    let s = branch_saddle(dominant, key.branch.at, doc_points, key.system.steps);
    let network = Network::new(&key.chain, s)?;
    let second = key.branch.demonstration(&key.trajectory)?;
    let task = Task::reference(&key.trajectory);
    let demonstrations = [key.trajectory.clone(), second];
    // One task for both: the shared saddles are places in task space (eq. 5), the same for
    // either route; each route ends at its last saddle's place.
    let demos: Vec<RouteDemo<'_>> = (0..2)
        .map(|r| RouteDemo {
            route: &network.routes[r],
            trajectory: &demonstrations[r],
            task: &task,
        })
        .collect();
    let learned = routes_fit(&key.system, &network.smp, &demos, key.seed)?;
    let mut view = RoutesView {
        network,
        // Both demonstrations share the task, so one set of weights serves both routes.
        weights: learned
            .weights
            .into_iter()
            .next()
            .ok_or_else(|| AppError::Invalid("the route learning gave no weights".into()))?,
        task,
        runs: [empty_run(), empty_run()],
        branch_step: 0,
        part_step: 0,
        deadline_step: 0,
        residual: learned.learned.residual,
        system: key.system,
        seed: key.seed,
        demonstrations,
        key,
    };
    for r in 0..2 {
        let run = view.run(&[(0, r)])?;
        if run.taken != Some(r) {
            return Err(AppError::Invalid(format!(
                "decided from the start, the network does not take route {}",
                r + 1
            )));
        }
        view.runs[r] = run;
    }
    let s = view.network.branch_saddle;
    let first = |run: &RouteRun, pred: &dyn Fn(usize) -> bool| {
        run.dominant
            .iter()
            .position(|&d| pred(d))
            .map_or(0, |i| i + 1)
    };
    let choices = [view.network.choice(0), view.network.choice(1)];
    view.branch_step = view
        .runs
        .iter()
        .map(|run| first(run, &|d| d == s))
        .min()
        .unwrap_or(0);
    view.part_step = view
        .runs
        .iter()
        .map(|run| first(run, &|d| choices.contains(&Some(d))))
        .min()
        .unwrap_or(0);
    view.deadline_step = deadline(&view)?;
    Ok(view)
}

fn empty_run() -> RouteRun {
    RouteRun {
        decisions: Vec::new(),
        positions: Vec::new(),
        dominant: Vec::new(),
        saddles: Vec::new(),
        taken: None,
    }
}

/// The latest step from which a decision for either route still takes it, after the other
/// route was decided from the start: a search over the steps while the branch saddle can lead
/// (a decision later than that gives no input at all).
fn deadline(view: &RoutesView) -> AppResult<usize> {
    let s = view.network.branch_saddle;
    let last_lead = view
        .runs
        .iter()
        .filter_map(|run| run.dominant.iter().rposition(|&d| d == s))
        .max()
        .unwrap_or(0)
        + 1;
    let mut latest = usize::MAX;
    for r in 0..2 {
        let takes =
            |t: usize| -> AppResult<bool> { Ok(view.run(&[(0, 1 - r), (t, r)])?.taken == Some(r)) };
        // Invariant: switching at `lo` takes route r; at `hi` it does not (or hi is past the
        // branch saddle's lead, where a decision gives no input).
        let (mut lo, mut hi) = (0, last_lead + 1);
        if takes(hi)? {
            latest = latest.min(hi);
            continue;
        }
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            if takes(mid)? {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        latest = latest.min(lo);
    }
    Ok(latest)
}

/// The decisions during playback (view state): the list the run was made with, and whether the
/// pointer decides.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Decisions {
    /// The derived generation the run belongs to.
    pub generation: u64,
    /// The run shown: the route taken, the other one a ghost. `None` until the first frame
    /// with a branch (then the run decided for route 1 from the start).
    pub run: Option<RouteRun>,
    /// "Let state decide": the branch nearest the pointer gets the bias.
    pub by_state: bool,
}

impl Decisions {
    /// Brings the run up to date with `routes` (a new derived state starts from route 1
    /// decided from the start).
    pub fn sync(&mut self, generation: u64, routes: Option<&RoutesView>) {
        match routes {
            None => self.run = None,
            Some(view) => {
                if self.generation != generation || self.run.is_none() {
                    self.generation = generation;
                    self.run = Some(view.runs[0].clone());
                }
            }
        }
    }

    /// The route the shown run takes (0 or 1).
    #[must_use]
    pub fn taken(&self) -> Option<usize> {
        self.run.as_ref().and_then(|r| r.taken)
    }

    /// Decides `route` at sample `sample`: the run from the decisions made before it and this
    /// one. Refused, with nothing changed, when the route does not exist or the decision comes
    /// too late to take it.
    ///
    /// # Errors
    /// [`AppError::Invalid`] saying why.
    pub fn decide(&mut self, view: &RoutesView, route: usize, sample: usize) -> AppResult<()> {
        if route > 1 {
            return Err(AppError::Invalid(format!(
                "there is no route {}: the branch has routes 1 and 2",
                route + 1
            )));
        }
        let late = |taken: Option<usize>| {
            AppError::Invalid(format!(
                "too late to decide route {} at t = {:.2} s: the channel has passed the branch \
                 (the last moment was t = {:.2} s); it stays on route {}",
                route + 1,
                sample as f64 * view.dt_secs(),
                view.deadline_step as f64 * view.dt_secs(),
                taken.map_or_else(|| "?".into(), |r| (r + 1).to_string()),
            ))
        };
        if sample > view.deadline_step {
            return Err(late(self.taken()));
        }
        let mut decisions: Vec<Decision> = self
            .run
            .as_ref()
            .map(|r| r.decisions.clone())
            .unwrap_or_default();
        decisions.retain(|(from, _)| *from < sample);
        decisions.push((sample, route));
        let run = view.run(&decisions)?;
        if run.taken != Some(route) {
            return Err(late(self.taken()));
        }
        self.run = Some(run);
        Ok(())
    }
}

#[cfg(test)]
pub(crate) mod tests;
