//! The Python package `saddlepath`: the library's DMPs and SMPs behind classes shaped like
//! movement_primitives' (`DMP(n_dims, execution_time, dt, n_weights_per_dim)`, `imitate`,
//! `configure`, `open_loop`, `step`), with numpy arrays in and out.
//!
//! A thin layer: every number comes from the `saddlepath` library ([`saddlepath::CompatDmp`]
//! for movement_primitives' DMP, [`saddlepath::Dmp`], [`saddlepath::Smp`] (chains, cycles and
//! branching networks),
//! [`saddlepath::Runner`], [`saddlepath::learn`], [`saddlepath::Experiment`]); this crate
//! converts arrays, checks their shapes and turns the library's errors into `ValueError`.
//! Python's own sources (the package's `__init__.py`, `paper.py` and the type stubs) are in
//! `python/saddlepath/`.

use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList, PyString};

mod dmp;
mod network;
mod paper;
mod smp;

/// A library error as a Python `ValueError`.
pub(crate) fn value_error(e: saddlepath::Error) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// An array of floats given from Python: its values (row-major) and its shape.
pub(crate) struct Floats {
    pub values: Vec<f64>,
    pub shape: Vec<usize>,
}

/// Reads any array-like of numbers (`TypeError` for `None`, a string or what numpy cannot turn
/// into floats), as float64 and C order.
pub(crate) fn floats(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Floats> {
    if obj.is_none() || obj.is_instance_of::<PyString>() || obj.is_instance_of::<PyBytes>() {
        return Err(PyTypeError::new_err(format!(
            "{name} must be an array of numbers, not {}",
            type_name(obj)
        )));
    }
    let array = match obj.cast::<PyArrayDyn<f64>>() {
        Ok(a) => a.clone(),
        Err(_) => {
            let numpy = obj.py().import("numpy")?;
            let converted = numpy
                .call_method1("asarray", (obj, "float64"))
                .map_err(|e| {
                    PyTypeError::new_err(format!(
                        "{name} must be an array of numbers, not {}: {e}",
                        type_name(obj)
                    ))
                })?;
            converted
                .cast_into::<PyArrayDyn<f64>>()
                .map_err(|_| PyTypeError::new_err(format!("{name} must be an array of numbers")))?
        }
    };
    let readonly = array.readonly();
    let shape = readonly.shape().to_vec();
    let values = match readonly.as_slice() {
        Ok(s) => s.to_vec(),
        Err(_) => readonly.as_array().iter().copied().collect(),
    };
    Ok(Floats { values, shape })
}

/// The name of an object's type, for messages.
fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "an unknown type".to_owned())
}

/// A vector of `len` finite floats (a 1-D array, or anything of that many elements).
pub(crate) fn vector(obj: &Bound<'_, PyAny>, name: &str, len: usize) -> PyResult<Vec<f64>> {
    if let Ok(a) = obj.cast::<numpy::PyArray1<f64>>()
        && let Ok(values) = a.to_vec()
        && values.len() == len
    {
        finite(&values, name)?;
        return Ok(values);
    }
    let a = floats(obj, name)?;
    if a.shape.len() > 1 || a.values.len() != len {
        return Err(PyValueError::new_err(format!(
            "{name} must have shape ({len},), got {:?}",
            a.shape
        )));
    }
    finite(&a.values, name)?;
    Ok(a.values)
}

/// `ValueError` naming the first value that is not finite.
pub(crate) fn finite(values: &[f64], name: &str) -> PyResult<()> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(PyValueError::new_err(format!(
            "{name} holds a non-finite value (NaN or infinity) at index {i}"
        ))),
        None => Ok(()),
    }
}

/// A demonstration `T` (`L` times) and `Y` (`L × D`) checked against `dims`: `(times, points)`.
pub(crate) fn demonstration(
    t: &Bound<'_, PyAny>,
    y: &Bound<'_, PyAny>,
    dims: usize,
) -> PyResult<(Vec<f64>, Vec<f64>)> {
    let times = floats(t, "T")?;
    let points = floats(y, "Y")?;
    if times.shape.len() != 1 {
        return Err(PyValueError::new_err(format!(
            "T must be 1-D (n_steps,), got shape {:?}",
            times.shape
        )));
    }
    let l = times.values.len();
    let ok = match points.shape.as_slice() {
        [rows, cols] => *rows == l && *cols == dims,
        [rows] => dims == 1 && *rows == l,
        _ => false,
    };
    if !ok {
        return Err(PyValueError::new_err(format!(
            "Y must have shape ({l}, {dims}) (n_steps, n_dims), got {:?}",
            points.shape
        )));
    }
    if l < 2 {
        return Err(PyValueError::new_err(
            "a demonstration needs at least two samples",
        ));
    }
    finite(&times.values, "T")?;
    finite(&points.values, "Y")?;
    if times.values.windows(2).any(|w| w[1] <= w[0]) {
        return Err(PyValueError::new_err("T must increase strictly"));
    }
    Ok((times.values, points.values))
}

/// `n_dims`, checked: at least 1 and at most the library's largest.
pub(crate) fn dimensions(n_dims: i64) -> PyResult<usize> {
    let n_dims = count(n_dims, "n_dims", 1)?;
    if n_dims > saddlepath::trajectory::MAX_DIMENSIONS {
        return Err(PyValueError::new_err(format!(
            "n_dims must be at most {}",
            saddlepath::trajectory::MAX_DIMENSIONS
        )));
    }
    Ok(n_dims)
}

/// A rollout's sample times (`0, dt, …, N dt`) and its positions, row-major `(N + 1) × D`: the
/// `(T, Y)` of an `open_loop`.
pub(crate) fn times_and_positions(run: &saddlepath::Rollout, dt_secs: f64) -> (Vec<f64>, Vec<f64>) {
    let (dims, n) = (run.dimensions(), run.steps());
    let mut y = vec![0.0; (n + 1) * dims];
    for d in 0..dims {
        for (k, v) in run.position(d).iter().enumerate() {
            y[k * dims + d] = *v;
        }
    }
    let t = (0..=n).map(|k| k as f64 * dt_secs).collect();
    (t, y)
}

/// A row-major `rows × cols` array.
pub(crate) fn matrix<'py>(
    py: Python<'py>,
    values: Vec<f64>,
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, values)
        .reshape([rows, cols])?
        .into_any())
}

/// A 1-D array.
pub(crate) fn array1<'py>(py: Python<'py>, values: &[f64]) -> Bound<'py, PyAny> {
    PyArray1::from_slice(py, values).into_any()
}

/// A positive count given as an `int`, with a clear error for zero or a negative value.
pub(crate) fn count(value: i64, name: &str, least: i64) -> PyResult<usize> {
    if value < least {
        return Err(PyValueError::new_err(format!(
            "{name} must be at least {least}, got {value}"
        )));
    }
    usize::try_from(value).map_err(|_| PyValueError::new_err(format!("{name} is too large")))
}

/// A finite, positive time.
pub(crate) fn positive(value: f64, name: &str) -> PyResult<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(PyValueError::new_err(format!(
            "{name} must be finite and greater than zero, got {value}"
        )))
    }
}

/// The `n_dims` rows of weights from a flat or `(n_dims, K)` array.
pub(crate) fn weights_from(
    obj: &Bound<'_, PyAny>,
    dims: usize,
    kernels: usize,
) -> PyResult<saddlepath::Weights> {
    let a = floats(obj, "weights")?;
    let ok = a.values.len() == dims * kernels
        && match a.shape.as_slice() {
            [_] => true,
            [r, c] => *r == dims && *c == kernels,
            _ => false,
        };
    if !ok {
        return Err(PyValueError::new_err(format!(
            "weights must have {} values ({dims} x {kernels}, flat or 2-D), got shape {:?}",
            dims * kernels,
            a.shape
        )));
    }
    finite(&a.values, "weights")?;
    let rows: Vec<Vec<f64>> = a.values.chunks(kernels).map(<[f64]>::to_vec).collect();
    saddlepath::Weights::from_rows(&rows).map_err(value_error)
}

/// A dict of a cost's terms.
pub(crate) fn cost_dict<'py>(
    py: Python<'py>,
    c: &saddlepath::CostBreakdown,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("total", c.total)?;
    d.set_item("goal", c.goal)?;
    d.set_item("velocity", c.velocity)?;
    d.set_item("acceleration", c.acceleration)?;
    d.set_item("trajectory", c.trajectory)?;
    Ok(d)
}

/// A list of floats.
pub(crate) fn float_list<'py>(py: Python<'py>, values: &[f64]) -> PyResult<Bound<'py, PyList>> {
    PyList::new(py, values)
}

/// The extension module `saddlepath._saddlepath`.
#[pymodule]
fn _saddlepath(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<dmp::Dmp>()?;
    m.add_class::<smp::Smp>()?;
    m.add_class::<network::Network>()?;
    paper::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
