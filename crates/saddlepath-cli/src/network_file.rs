//! Network files (`--network FILE`): a branching SMP's saddles and edges as JSON
//! (`docs/reference.md` §8.5):
//!
//! ```json
//! {"saddles": [{"alpha": 10}, {}, {"nu": 1.5}, {}],
//!  "edges": [[0, 1], [1, 2], [1, 3]],
//!  "routes": [[0, 1, 2], [0, 1, 3]],
//!  "weights": [[...], [...]]}
//! ```
//!
//! `saddles` is a list (each with optional `alpha`, `beta`, `nu`, `epsilon`, or `dwell` in
//! seconds instead of `alpha`; the flags' values otherwise) or a count; `edges` are `[from, to]`, 0-based, saddle 0 the start;
//! `routes` (optional: by default every route from saddle 0 to a saddle with no successor,
//! for a network without cycles) are the walks `learn` takes one `--input` each for; `weights`
//! (optional) are `D` rows of `K`, used by `rollout` and `eval` without `--weights`.

use std::path::Path;

use saddlepath::smp::floor_alpha_estimate;
use saddlepath::{Graph, Smp, Weights};
use serde::Deserialize;

use crate::cli::Params;
use crate::error::{CliError, CliResult};
use crate::input::read_text;

/// The most routes a network's default enumeration gives (a guard against huge graphs).
pub const MAX_ROUTES: usize = 64;

/// One saddle's optional parameters.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct SaddleJson {
    alpha: Option<f64>,
    beta: Option<f64>,
    nu: Option<f64>,
    epsilon: Option<f64>,
    /// A dwell in seconds, which sets `alpha` (`docs/reference.md` §6.3's floor estimate).
    dwell: Option<f64>,
}

/// `saddles`: a list or a count.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
enum SaddlesJson {
    Count(usize),
    List(Vec<SaddleJson>),
}

#[derive(Debug, Clone, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "an object {\"saddles\": [...] or K, \"edges\": [[from, to], ...]}"
)]
struct NetworkJson {
    saddles: SaddlesJson,
    edges: Vec<(usize, usize)>,
    #[serde(default)]
    routes: Option<Vec<Vec<usize>>>,
    #[serde(default)]
    weights: Option<Vec<Vec<f64>>>,
}

/// A network file, read and checked.
#[derive(Debug, Clone)]
pub struct Network {
    /// The SMP: the flags' parameters, the file's per-saddle ones, and its graph.
    pub smp: Smp,
    /// The routes (given, or every route to a sink of an acyclic network).
    pub routes: Vec<Vec<usize>>,
    /// The file's weights, if it has them.
    pub weights: Option<Weights>,
    /// The first saddle whose `alpha` or `dwell` the file sets, if any.
    pub timed_saddle: Option<usize>,
}

/// Reads `path` with the SMP flags of `params` as the defaults.
///
/// # Errors
/// One line naming the file: unreadable, bad JSON, a bad graph (an edge from a saddle to
/// itself, a saddle no route reaches, ...), bad parameters, a route that is not a walk from
/// saddle 0, or ragged weights.
pub fn read(path: &Path, params: &Params) -> CliResult<Network> {
    let text = read_text(path)?;
    let file: NetworkJson = serde_json::from_str(&text).map_err(|e| CliError::in_file(path, e))?;
    let saddles = match file.saddles {
        SaddlesJson::Count(k) => vec![SaddleJson::default(); k],
        SaddlesJson::List(list) => list,
    };
    let k = saddles.len();
    let bad = |e: saddlepath::Error| CliError::in_file(path, e);
    let mut smp = Smp::uniform(
        k,
        params.smp_alpha,
        params.smp_beta,
        params.smp_nu,
        params.noise,
    )
    .map_err(bad)?;
    for (i, s) in saddles.iter().enumerate() {
        smp.alpha[i] = s.alpha.unwrap_or(smp.alpha[i]);
        smp.beta[i] = s.beta.unwrap_or(smp.beta[i]);
        smp.nu[i] = s.nu.unwrap_or(smp.nu[i]);
        smp.epsilon[i] = s.epsilon.unwrap_or(smp.epsilon[i]);
        if let Some(dwell) = s.dwell {
            if s.alpha.is_some() {
                return Err(CliError::in_file(
                    path,
                    format_args!("saddle {i}: give alpha or dwell, not both"),
                ));
            }
            if !dwell.is_finite() || dwell <= 0.0 {
                return Err(CliError::in_file(
                    path,
                    format_args!(
                        "saddle {i}: the dwell must be a finite number of seconds above 0"
                    ),
                ));
            }
            let floor = smp.clamp.map_or(0.0005, |c| c.lower);
            smp.alpha[i] = floor_alpha_estimate(smp.nu[i], smp.beta[i], floor, dwell);
        }
    }
    let graph = Graph::new(k, file.edges).map_err(bad)?;
    let routes = match file.routes {
        Some(routes) => {
            if let Some(n) = routes.iter().position(|r| !graph.is_route(r)) {
                return Err(CliError::in_file(
                    path,
                    format_args!(
                        "route {n} is not a walk along the edges from saddle 0: {:?}",
                        routes[n]
                    ),
                ));
            }
            routes
        }
        None => graph.end_routes(MAX_ROUTES),
    };
    smp.graph = Some(graph);
    smp.validate().map_err(bad)?;
    let weights = match file.weights {
        Some(rows) => Some(Weights::from_rows(&rows).map_err(bad)?),
        None => None,
    };
    if let Some(w) = &weights
        && w.kernels() != k
    {
        return Err(CliError::in_file(
            path,
            format_args!("has {} weights per dimension for {k} saddles", w.kernels()),
        ));
    }
    let timed_saddle = saddles
        .iter()
        .position(|s| s.alpha.is_some() || s.dwell.is_some());
    Ok(Network {
        smp,
        routes,
        weights,
        timed_saddle,
    })
}
