//! The `--network` forms of `learn`, `eval`, `rollout` and `timing`: a branching SMP read from
//! a network file (`crate::network_file`), one demonstration per route, decisions and the
//! route taken (`docs/reference.md` §8).

use std::path::{Path, PathBuf};

use saddlepath::learn::{RouteDemo, routes_fit};
use saddlepath::noise::{Stream, seeded};
use saddlepath::{
    Activations, Decision, ModelKind, Route, Smp, Task, TransformationSystem, Weights, cost,
    rollout,
};
use serde::Serialize;

use crate::cli::{Format, ModelArg, Params, Source};
use crate::commands::{Desired, blame, load};
use crate::error::{CliError, CliResult};
use crate::network_file::{self, Network};
use crate::output;
use crate::params::check_work;

/// Refuses what a network run does not take: a DMP, `--topology cycle`, the timing flags.
fn ensure_smp(model: ModelArg) -> CliResult<()> {
    if ModelKind::from(model) == ModelKind::Smp {
        Ok(())
    } else {
        Err(CliError::new(
            "--network: a network of saddles is an SMP's (use --model smp)",
        ))
    }
}

/// A network file and the `--dwell` its saddles are designed for.
#[derive(Debug, Clone, Copy)]
pub struct NetworkFile<'a> {
    /// `--network`.
    pub path: &'a Path,
    /// `--dwell`: `auto`, one time or one per saddle designs the saddles by simulation along
    /// the routes (`Smp::designed`); `paper` or none keeps the file's and the flags' timing.
    pub dwell: Option<&'a str>,
}

/// Reads the network file, designs its dwells if asked, and checks the work a run of it takes.
fn network(
    file: NetworkFile<'_>,
    params: &Params,
    system: &TransformationSystem,
) -> CliResult<Network> {
    let mut net = network_file::read(file.path, params)?;
    check_work(net.smp.kernels(), system.steps, 1)?;
    if let Some(text) = file.dwell
        && let Some(request) = crate::timing::parse_dwell(text, net.smp.kernels())?.request()
    {
        if let Some(i) = net.timed_saddle {
            return Err(CliError::flag(
                "--dwell",
                text,
                format_args!(
                    "{} sets saddle {i}'s alpha or dwell: design the dwells with --dwell or set \
                     them in the file, not both",
                    file.path.display()
                ),
            ));
        }
        net.smp = net
            .smp
            .designed(&request, system)
            .map_err(|e| CliError::flag("--dwell", text, e))?;
    }
    Ok(net)
}

/// One path per route: `--input` given once per route, in the network's order.
fn demonstrations(source: &Source, net: &Network, goal: Option<&str>) -> CliResult<Vec<Desired>> {
    if source.trajectory.is_some() || source.input.len() != net.routes.len() {
        return Err(CliError::new(format_args!(
            "--network: give one --input per route: the network has {} (found {} path{})",
            net.routes.len(),
            source.input.len() + usize::from(source.trajectory.is_some()),
            if source.input.len() == 1 { "" } else { "s" }
        )));
    }
    source
        .input
        .iter()
        .map(|path| {
            let one = Source {
                trajectory: None,
                input: vec![path.clone()],
            };
            load(&one, goal)
        })
        .collect()
}

/// The tasks of the paths: each path's start, and as the goal its first point (the routes
/// share the transformation system's goal; each end is reached through its own last saddles,
/// `docs/reference.md` §8.3). A learning and a later rollout of any route agree on it.
fn shared_goal_tasks(demos: &[Desired]) -> CliResult<Vec<Task>> {
    let dims = demos.first().map_or(0, |d| d.trajectory.dimensions());
    if let Some(d) = demos.iter().find(|d| d.trajectory.dimensions() != dims) {
        return Err(d.blame(CliError::new(format_args!(
            "has {} dimensions, the first path {dims}",
            d.trajectory.dimensions()
        ))));
    }
    Ok(demos
        .iter()
        .map(|d| Task {
            goal: d.trajectory.point(0).to_vec(),
            ..Task::reference(&d.trajectory)
        })
        .collect())
}

/// Learns the network's weights from one demonstration per route.
fn learn_routes(
    net: &Network,
    system: &TransformationSystem,
    demos: &[Desired],
    seed: u64,
) -> CliResult<(Weights, Vec<Route>, f64)> {
    let tasks = shared_goal_tasks(demos)?;
    let list: Vec<RouteDemo<'_>> = net
        .routes
        .iter()
        .zip(demos)
        .zip(&tasks)
        .map(|((route, d), task)| RouteDemo {
            route,
            trajectory: &d.trajectory,
            task,
        })
        .collect();
    let learned = routes_fit(system, &net.smp, &list, seed)?;
    let weights = learned
        .weights
        .first()
        .cloned()
        .ok_or_else(|| CliError::new("--network: no route to learn"))?;
    Ok((weights, learned.routes, learned.learned.residual))
}

fn route_text(route: &Route) -> String {
    route
        .saddles
        .iter()
        .map(usize::to_string)
        .collect::<Vec<_>>()
        .join(" -> ")
}

/// `learn --network`.
///
/// # Errors
/// Bad flags, files or routes; a failure of the library.
pub fn learn(
    file: NetworkFile<'_>,
    source: &Source,
    goal: Option<&str>,
    model: ModelArg,
    params: &Params,
    format: Format,
) -> CliResult<String> {
    ensure_smp(model)?;
    let path = file.path;
    let system = params.system()?;
    let net = network(file, params, &system)?;
    let demos = demonstrations(source, &net, goal)?;
    let (weights, routes, residual) =
        learn_routes(&net, &system, &demos, params.seed).map_err(|e| blame(Some(path), e))?;
    let rows: Vec<String> = weights.rows().map(output::csv_row).collect();
    Ok(match format {
        Format::Json => {
            let mut s = crate::weights_file::to_json(&weights)?;
            s.push('\n');
            s
        }
        Format::Csv => rows.join("\n") + "\n",
        Format::Text => {
            let taken: Vec<String> = routes.iter().map(route_text).collect();
            format!(
                "# SMP weights for the network {}: K = {}, {} routes ({}), rollout fit, seed {}; least-squares residual {}\n\
                 # one row per dimension (this output is itself a CSV weights file)\n{}\n",
                path.display(),
                net.smp.kernels(),
                routes.len(),
                taken.join("; "),
                params.seed,
                output::number(residual),
                rows.join("\n")
            )
        }
    })
}

/// A `--decide SADDLE[@THRESHOLD][:STEPS]` flag.
///
/// # Errors
/// One line naming the flag's value.
pub fn parse_decision(spec: &str, bias: f64) -> CliResult<Decision> {
    let bad = |why: &str| CliError::flag("--decide", spec, why);
    let (rest, steps) = match spec.split_once(':') {
        Some((rest, steps)) => (
            rest,
            Some(
                steps
                    .parse::<usize>()
                    .map_err(|_| bad("STEPS must be a whole number of steps"))?,
            ),
        ),
        None => (spec, None),
    };
    let (saddle, threshold) = match rest.split_once('@') {
        Some((saddle, t)) => (
            saddle,
            t.parse::<f64>()
                .map_err(|_| bad("THRESHOLD must be a number"))?,
        ),
        None => (rest, 0.0),
    };
    let saddle = saddle
        .parse::<usize>()
        .map_err(|_| bad("SADDLE must be a saddle's 0-based index"))?;
    if !threshold.is_finite() || threshold < 0.0 {
        return Err(bad("THRESHOLD must be finite and at least 0"));
    }
    if !bias.is_finite() {
        return Err(CliError::flag("--bias", bias, "must be a finite number"));
    }
    Ok(Decision {
        saddle,
        threshold,
        steps,
        bias,
    })
}

/// A `--route S0,S1,...` flag: saddle indices.
fn parse_route(spec: &str) -> CliResult<Vec<usize>> {
    spec.split(',')
        .map(|s| {
            s.trim().parse::<usize>().map_err(|_| {
                CliError::flag(
                    "--route",
                    spec,
                    "give saddles' 0-based indices, comma-separated",
                )
            })
        })
        .collect()
}

/// Applies one `--end-goal SADDLE=X,Y,...` flag: the weights with which the network's route
/// to end `SADDLE` (steered as `learn` steers it) ends at the point, the end's arm moved
/// there (`Smp::place_end`, `docs/reference.md` §8.3).
fn end_goal(
    net: &Network,
    system: &TransformationSystem,
    seed: u64,
    weights: &Weights,
    task: &Task,
    spec: &str,
) -> CliResult<Weights> {
    let bad = |why: &dyn std::fmt::Display| CliError::flag("--end-goal", spec, why);
    let (saddle, point) = spec
        .split_once('=')
        .ok_or_else(|| bad(&"give SADDLE=X,Y,... (the end saddle, then the point)"))?;
    let end = saddle
        .trim()
        .parse::<usize>()
        .map_err(|_| bad(&"SADDLE must be a saddle's 0-based index"))?;
    let point = crate::csv::parse_list(point).map_err(|e| bad(&e))?;
    if point.len() != weights.dimensions() {
        return Err(bad(&format_args!(
            "the point has {} coordinates, the path {}",
            point.len(),
            weights.dimensions()
        )));
    }
    net.smp.arm(end).map_err(|e| bad(&e))?;
    let route = net
        .routes
        .iter()
        .find(|r| r.last() == Some(&end))
        .ok_or_else(|| bad(&"none of the network's routes ends there"))?;
    let decisions = net.smp.route_decisions(route).map_err(|e| bad(&e))?;
    let (activations, _) = run_deciding(&net.smp, system, seed, &decisions)?;
    net.smp
        .place_end(system, &activations, weights, task, end, &point)
        .map_err(|e| bad(&e))
}

/// `rollout --network`'s JSON: the rollout's and the route taken.
#[derive(Debug, Clone, Serialize)]
pub struct NetworkRolloutJson {
    /// The rollout, as `rollout` prints it.
    #[serde(flatten)]
    pub rollout: super::rollout::RolloutJson,
    /// The saddles the channel passed, in order.
    pub route: Vec<usize>,
    /// For each, the step whose state it first led.
    pub entered: Vec<usize>,
}

/// What `rollout --network` is given.
#[derive(Debug, Clone, Copy)]
pub struct RolloutRequest<'a> {
    /// The network file and `--dwell`.
    pub file: NetworkFile<'a>,
    /// The desired path (for the start, the cost and `--learn`'s demonstrations).
    pub source: &'a Source,
    /// `--goal`.
    pub goal: Option<&'a str>,
    /// `--model`.
    pub model: ModelArg,
    /// `--weights`.
    pub weights: Option<&'a PathBuf>,
    /// `--learn`.
    pub learn: bool,
    /// `--decide`.
    pub decide: &'a [String],
    /// `--route`.
    pub route: Option<&'a str>,
    /// `--end-goal`.
    pub end_goals: &'a [String],
    /// `--bias`.
    pub bias: f64,
    /// `--activations`.
    pub values: bool,
    /// The model flags.
    pub params: &'a Params,
}

/// `rollout --network`.
///
/// # Errors
/// Bad flags, files or decisions; a failure of the library.
pub fn rollout_network(req: &RolloutRequest<'_>, format: Format) -> CliResult<String> {
    ensure_smp(req.model)?;
    let system = req.params.system()?;
    let net = network(req.file, req.params, &system)?;
    let decisions: Vec<Decision> = match req.route {
        Some(spec) => {
            let route = parse_route(spec)?;
            net.smp
                .route_decisions(&route)
                .map_err(|e| CliError::flag("--route", spec, e))?
        }
        None => req
            .decide
            .iter()
            .map(|spec| parse_decision(spec, req.bias))
            .collect::<CliResult<_>>()?,
    };
    let (desired, weights) = if req.learn {
        let demos = demonstrations(req.source, &net, req.goal)?;
        let (weights, _, _) = learn_routes(&net, &system, &demos, req.params.seed)
            .map_err(|e| blame(Some(req.file.path), e))?;
        (demos.into_iter().next(), weights)
    } else {
        let desired = load(req.source, req.goal)?;
        let dims = desired.trajectory.dimensions();
        let weights = match (req.weights, &net.weights) {
            (Some(file), _) => crate::weights_file::read(file, dims, Some(net.smp.kernels()))?,
            (None, Some(w)) => w.clone(),
            (None, None) => Weights::zeros(dims, net.smp.kernels())?,
        };
        (Some(desired), weights)
    };
    let desired = desired.ok_or_else(|| CliError::new("--network: no path"))?;
    let (activations, route) = run_deciding(&net.smp, &system, req.params.seed, &decisions)
        .map_err(|e| blame(Some(req.file.path), e))?;
    let tasks = shared_goal_tasks(std::slice::from_ref(&desired))?;
    let task = tasks
        .first()
        .cloned()
        .unwrap_or_else(|| Task::reference(&desired.trajectory));
    let weights = req.end_goals.iter().try_fold(weights, |w, spec| {
        end_goal(&net, &system, req.params.seed, &w, &task, spec)
    })?;
    let run = rollout(&system, &activations, &weights, &task).map_err(|e| desired.blame(e))?;
    let columns = super::rollout::KernelColumns {
        activations: &activations,
        active: true,
        values: req.values,
    };
    match format {
        Format::Csv => Ok(super::rollout::csv(&run, &columns)),
        Format::Json => output::json(&NetworkRolloutJson {
            rollout: super::rollout::json_form(&run, &columns, "smp", &weights, &system),
            route: route.saddles.clone(),
            entered: route.entered.clone(),
        }),
        Format::Text => {
            let c = cost::script_cost(&run, &desired.trajectory).map_err(CliError::from)?;
            Ok(format!(
                "# route {}\n{}",
                route_text(&route),
                super::rollout::text(
                    &run,
                    columns.active_series().as_deref(),
                    &desired.label,
                    "smp",
                    net.smp.kernels(),
                    c.total,
                )
            ))
        }
    }
}

/// The channel run from `seed`'s rollout stream with `decisions`.
fn run_deciding(
    smp: &Smp,
    system: &TransformationSystem,
    seed: u64,
    decisions: &[Decision],
) -> CliResult<(Activations, Route)> {
    Ok(smp.activations_deciding(system, &mut seeded(seed, Stream::RolloutNoise), decisions)?)
}

/// `eval --network`: the weights' cost on each route, each path run along its route.
///
/// # Errors
/// Bad flags or files; a failure of the library.
pub fn eval(
    file: NetworkFile<'_>,
    source: &Source,
    goal: Option<&str>,
    model: ModelArg,
    weights_path: &Path,
    params: &Params,
    format: Format,
) -> CliResult<String> {
    ensure_smp(model)?;
    let path = file.path;
    let system = params.system()?;
    let net = network(file, params, &system)?;
    let demos = demonstrations(source, &net, goal)?;
    let tasks = shared_goal_tasks(&demos)?;
    let dims = demos.first().map_or(0, |d| d.trajectory.dimensions());
    let weights = crate::weights_file::read(weights_path, dims, Some(net.smp.kernels()))?;
    let mut costs = Vec::new();
    for ((route, d), task) in net.routes.iter().zip(&demos).zip(&tasks) {
        let decisions = net
            .smp
            .route_decisions(route)
            .map_err(|e| blame(Some(path), e))?;
        let (act, _) = run_deciding(&net.smp, &system, params.seed, &decisions)?;
        let run = rollout(&system, &act, &weights, task).map_err(|e| d.blame(e))?;
        costs.push(cost::script_cost(&run, &d.trajectory)?.total);
    }
    let total: f64 = costs.iter().sum();
    Ok(match format {
        Format::Json => output::json_pretty(&serde_json::json!({
            "routes": net.routes,
            "costs": costs,
            "total": total,
        }))?,
        _ => {
            let mut s = format!(
                "script cost of {} on the network {} (K = {})\n",
                weights_path.display(),
                path.display(),
                net.smp.kernels()
            );
            for (route, c) in net.routes.iter().zip(&costs) {
                s.push_str(&format!("  route {route:?}  {c:>14.6}\n"));
            }
            s.push_str(&format!("  total  {total:>14.6}\n"));
            s
        }
    })
}

/// `timing --network`: each saddle's parameters and, along the plain run, when it led.
///
/// # Errors
/// Bad flags or files; a failure of the library.
pub fn timing(file: NetworkFile<'_>, params: &Params, format: Format) -> CliResult<String> {
    let path = file.path;
    let system = params.system()?;
    let net = network(file, params, &system)?;
    let (_, route) = run_deciding(&net.smp, &system, params.seed, &[])?;
    let smp = &net.smp;
    let dwell = |n: usize| {
        let end = route.entered.get(n + 1).copied().unwrap_or(system.steps);
        route
            .entered
            .get(n)
            .map(|start| (end - start) as f64 * system.dt_secs)
    };
    Ok(match format {
        Format::Json => output::json_pretty(&serde_json::json!({
            "alpha": smp.alpha, "beta": smp.beta, "nu": smp.nu,
            "edges": smp.graph.as_ref().map(|g| g.edges().to_vec()),
            "route": route.saddles,
            "entered": route.entered,
            "dwell_s": (0..route.saddles.len()).map(dwell).collect::<Vec<_>>(),
        }))?,
        _ => {
            let mut s = format!(
                "# network {} (K = {}): the plain run's route and each saddle's time as the largest\n\
                 saddle   alpha    beta      nu   entered   dwell_s\n",
                path.display(),
                smp.kernels()
            );
            for (n, &i) in route.saddles.iter().enumerate() {
                s.push_str(&format!(
                    "{i:>6} {:>7} {:>7} {:>7} {:>9} {:>9.3}\n",
                    smp.alpha[i],
                    smp.beta[i],
                    smp.nu[i],
                    route.entered[n],
                    dwell(n).unwrap_or(0.0)
                ));
            }
            s
        }
    })
}
