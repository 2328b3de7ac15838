//! `saddlepath.paper`'s native part: the paper's presets, the script's cost and the Fig. 4
//! table (the library's [`saddlepath::Preset`], [`saddlepath::cost::script_cost`] and
//! [`saddlepath::Experiment`]).

use core::str::FromStr;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use saddlepath::{Experiment, Model, ModelCosts, ModelKind, Preset, Trajectory};

use crate::{array1, cost_dict, count, matrix, value_error, weights_from};

fn preset_named(name: &str) -> PyResult<Preset> {
    Preset::from_str(name).map_err(|_| {
        let names: Vec<&str> = Preset::ALL.iter().map(|p| p.name()).collect();
        PyValueError::new_err(format!(
            "unknown preset {name:?}: expected one of {}",
            names.join(", ")
        ))
    })
}

fn kind_named(name: &str) -> PyResult<ModelKind> {
    ModelKind::from_str(name).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// The preset names, in the paper's order.
#[pyfunction]
fn presets() -> Vec<&'static str> {
    Preset::ALL.iter().map(|p| p.name()).collect()
}

/// A preset path: ``(T, Y, goal)``, its ``L`` points on the script's learning grid
/// ``T = linspace(0, 10, L)``, ``Y`` (L, 2) and the goal (2,).
#[pyfunction]
#[allow(clippy::type_complexity)]
fn preset<'py>(
    py: Python<'py>,
    name: &str,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let path: Trajectory = preset_named(name)?.trajectory();
    let system = saddlepath::TransformationSystem::default();
    let t = saddlepath::learn::learning_times(&system, path.len());
    Ok((
        array1(py, &t),
        matrix(py, path.as_flat().to_vec(), path.len(), path.dimensions())?,
        array1(py, path.goal()),
    ))
}

/// The script's cost of a model with ``weights`` (n_dims x K, flat or 2-D) on a preset, from
/// the script's start (the first point + 0.001), with the paper's settings.
#[pyfunction]
#[pyo3(signature = (model, weights, preset="circle", seed=1, noise=1e-9))]
fn script_cost<'py>(
    py: Python<'py>,
    model: &str,
    weights: &Bound<'py, PyAny>,
    preset: &str,
    seed: u64,
    noise: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let kind = kind_named(model)?;
    let path = preset_named(preset)?.trajectory();
    let w = crate::floats(weights, "weights")?;
    let d = path.dimensions();
    let k = w.values.len() / d.max(1);
    count(k as i64, "weights per dimension", 1)?;
    let weights = weights_from(weights, d, k)?;
    let experiment = Experiment::paper(k, seed, noise).map_err(value_error)?;
    let model: &Model = match kind {
        ModelKind::Dmp => &experiment.dmp,
        ModelKind::Smp => &experiment.smp,
    };
    let c = experiment
        .evaluate(model, &path, &weights)
        .map_err(value_error)?;
    cost_dict(py, &c)
}

/// The script's batch-learned weights (n_dims, K) of a model on a preset.
#[pyfunction]
#[pyo3(signature = (model, preset="circle", n_weights=10, seed=1))]
fn learn_reference<'py>(
    py: Python<'py>,
    model: &str,
    preset: &str,
    n_weights: i64,
    seed: u64,
) -> PyResult<Bound<'py, PyAny>> {
    let kind = kind_named(model)?;
    let path = preset_named(preset)?.trajectory();
    let k = count(n_weights, "n_weights", 1)?;
    let system = saddlepath::TransformationSystem::default();
    let learned = Model::paper(kind, k)
        .and_then(|m| m.learn_reference(&system, &path, seed))
        .map_err(value_error)?;
    matrix(
        py,
        learned.weights.as_flat().to_vec(),
        learned.weights.dimensions(),
        k,
    )
}

fn model_costs<'py>(py: Python<'py>, m: &ModelCosts) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("zero", cost_dict(py, &m.zero)?)?;
    d.set_item("random_uniform", cost_dict(py, &m.random_uniform)?)?;
    d.set_item("random_normal", cost_dict(py, &m.random_normal)?)?;
    d.set_item("scaled", cost_dict(py, &m.scaled)?)?;
    d.set_item("eq9", cost_dict(py, &m.eq9)?)?;
    d.set_item("learned", cost_dict(py, &m.learned)?)?;
    Ok(d)
}

/// The paper's Fig. 4 table on a preset: ``{"dmp": {...}, "smp": {...}}``, each with the
/// script's cost of zero, uniform random, normal random, scaled, eq. (9) and learned weights.
#[pyfunction]
#[pyo3(signature = (preset="circle", n_weights=10, seed=1, noise=1e-9))]
fn fig4_table<'py>(
    py: Python<'py>,
    preset: &str,
    n_weights: i64,
    seed: u64,
    noise: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let path = preset_named(preset)?.trajectory();
    let k = count(n_weights, "n_weights", 1)?;
    let table = py
        .detach(|| Experiment::paper(k, seed, noise).and_then(|e| e.cost_table(&path)))
        .map_err(value_error)?;
    let d = PyDict::new(py);
    d.set_item("dmp", model_costs(py, &table.dmp)?)?;
    d.set_item("smp", model_costs(py, &table.smp)?)?;
    Ok(d)
}

/// The paper's SMP (10 s of 0.01 s, ``alpha_y = 4``, ``beta_y = 1``, the paper's saddles
/// undesigned, the script's learner).
#[pyfunction]
#[pyo3(signature = (n_dims=2, n_saddles=10, seed=1))]
fn smp(n_dims: i64, n_saddles: i64, seed: u64) -> PyResult<crate::smp::Smp> {
    crate::smp::paper_smp(
        count(n_dims, "n_dims", 1)?,
        count(n_saddles, "n_saddles", 1)?,
        seed,
    )
}

/// Adds the functions to the extension module, prefixed `_paper_` (``saddlepath.paper``
/// re-exports them under their own names).
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let sub = PyModule::new(py, "_paper")?;
    sub.add_function(wrap_pyfunction!(presets, &sub)?)?;
    sub.add_function(wrap_pyfunction!(preset, &sub)?)?;
    sub.add_function(wrap_pyfunction!(script_cost, &sub)?)?;
    sub.add_function(wrap_pyfunction!(learn_reference, &sub)?)?;
    sub.add_function(wrap_pyfunction!(fig4_table, &sub)?)?;
    sub.add_function(wrap_pyfunction!(smp, &sub)?)?;
    let _ = PyList::empty(py);
    m.add_submodule(&sub)?;
    Ok(())
}
