//! `rmsim._core`: the simulator core for Python (PyO3, NumPy arrays out).
//!
//! The Python package `rmsim` (in `python/rmsim/`) re-exports what is here and adds the
//! Monte Carlo and sweep commands on Ray. Every entry point takes a scenario and a
//! parameter set as a path or a dict, and gives the numbers `rmsim` gives for the same
//! input, to the bit:
//!
//! - [`run`]: the telemetry of a run, one array per column of `rmsim run`'s CSV;
//! - [`measures`]: the section-5 measures of a run, as `rmsim compare --json` has them;
//! - [`sweep::Grid`]: the gain grid of `rmsim sweep`, cell by cell, as its CSV rows;
//! - [`simulation::PySimulation`]: a run stepped from Python with operator commands,
//!   settings, snapshots.
//!
//! Bad input raises `ValueError` with the CLI's message; a run that stops (a non-finite
//! or runaway value) raises `RunStopped` with the reason and the samples so far. No panic
//! crosses into Python: every entry point runs behind [`no_panic`], which turns one into
//! a `RuntimeError` naming it a bug.
//!
//! All quantities are SI; angles are in radians.

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rms_core::{Simulation, StopReason, sweep::MEASURE_COLUMNS};

mod columns;
mod flight;
mod input;
mod simulation;
mod sweep;

use columns::Columns;
use input::{Input, Refused, inputs, load_params, load_scenario, load_scenario_with, overrides, value_error};

// A run stopped before its end: a non-finite or runaway value. The class is the package's
// (`rmsim/errors.py`: picklable, under `rmsim.Error`), made here with the message, the
// core's stop reason as a dict and the telemetry up to the stop.
pyo3::import_exception!(rmsim.errors, RunStopped);
pyo3::import_exception!(rmsim.errors, Error);

/// Runs a scenario to its end into the CSV file `out`, as `rmsim run --csv` writes it (the
/// same text): the rows go to `OUT.partial`, renamed to `out` when the run completes. Raises
/// `InputError` or `InputNotFound` for bad input, and `rmsim.Error` with the message
/// `rmsim run` prints when `out` is an input file, cannot be written, or the run stops (its
/// rows then stay in `OUT.partial`, which the message names).
#[pyfunction]
#[pyo3(signature = (scenario, out, params=None, link_friction=None, governor=None, link_states=None))]
fn write_run_csv(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    out: std::path::PathBuf,
    params: Option<&Bound<'_, PyAny>>,
    link_friction: Option<String>,
    governor: Option<String>,
    link_states: Option<String>,
) -> PyResult<()> {
    let (scenario, params) = inputs(scenario, params)?;
    no_panic(|| {
        let loaded = load_params(params.as_ref())?;
        let sc = load_scenario_with(
            &scenario,
            &overrides(link_friction.as_deref(), governor.as_deref(), link_states.as_deref()),
        )?;
        let mut sim = Simulation::new(loaded, &sc).map_err(value_error)?;
        let files: Vec<&std::path::Path> = [Some(&scenario), params.as_ref()]
            .into_iter()
            .flatten()
            .filter_map(|i| match i {
                Input::File(path) => Some(path.as_path()),
                Input::Json(_) => None,
            })
            .collect();
        py.detach(|| rms_core::csv::write_run(&mut sim, sc.duration, &out, &files)).map_err(Error::new_err)
    })
}

/// Runs `f`, turning a panic into a `RuntimeError` (a panic is a bug of the simulator,
/// never the answer to bad input).
pub fn no_panic<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or_else(|payload| {
        let message = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".to_string());
        Err(internal(format!("panic: {message}")))
    })
}

/// An error that no input should cause: a `RuntimeError` that says so.
pub fn internal(e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(format!("internal error in the simulator (a bug, please report it): {e}"))
}

/// `json.loads(text)`.
fn from_json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// Serializes to JSON text (for values whose serialization cannot fail).
fn to_json<T: serde::Serialize>(value: &T) -> PyResult<String> {
    serde_json::to_string(value).map_err(internal)
}

/// The `RunStopped` error of a run that stopped: its message, `reason` and `columns`.
fn run_stopped(py: Python<'_>, reason: &StopReason, columns: Columns) -> PyResult<PyErr> {
    let reason_dict = from_json(py, &to_json(reason)?)?.unbind();
    let columns = columns.into_dict(py)?.unbind();
    Ok(RunStopped::new_err((reason.to_string(), reason_dict, columns)))
}

/// Runs a scenario to its end and returns its telemetry: `{column: numpy.ndarray}` with
/// the columns of `rmsim run`'s CSV (time `t` in s, poses in rad and m, rates in rad/s
/// and m/s, torques in N m, flags as 0.0 or 1.0), one element per 8.75 ms sample,
/// bit for bit the numbers of the CSV.
///
/// `scenario` and `params` are paths or dicts (`params=None`: the report's values);
/// `link_friction` overrides the scenario's (`"sticking"` or `"discontinuous"`), as
/// `rmsim run --link-friction` does. Raises `ValueError` on bad input (the CLI's message)
/// and `RunStopped` for a run that stops before its end.
#[pyfunction]
#[pyo3(signature = (scenario, params=None, link_friction=None, governor=None, link_states=None))]
fn run<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    params: Option<&Bound<'py, PyAny>>,
    link_friction: Option<String>,
    governor: Option<String>,
    link_states: Option<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let (scenario, params) = inputs(scenario, params)?;
    no_panic(|| {
        let (sim, duration) = (|| {
            let params = load_params(params.as_ref())?;
            let scenario = load_scenario_with(
                &scenario,
                &overrides(link_friction.as_deref(), governor.as_deref(), link_states.as_deref()),
            )?;
            let sim = Simulation::new(params, &scenario).map_err(|e| e.to_string())?;
            Ok::<_, Refused>((sim, scenario.duration))
        })()?;
        let (columns, stopped) = py.detach(|| no_panic(|| run_collecting(sim, duration)))?;
        match stopped {
            None => columns.into_dict(py),
            Some(reason) => Err(run_stopped(py, &reason, columns)?),
        }
    })
}

/// Steps `sim` to `duration` (s), collecting every sample; the stop reason of a run that
/// stopped.
fn run_collecting(mut sim: Simulation, duration: f64) -> PyResult<(Columns, Option<StopReason>)> {
    let expected = duration / sim.params().numerics.sample_period;
    let mut columns = Columns::with_capacity((expected as usize).min(1 << 20) + 2);
    let mut failed = Ok(());
    let stopped = sim.run_until(duration, |s| {
        if failed.is_ok() {
            failed = columns.push(s);
        }
    });
    failed.map_err(internal)?;
    Ok((columns, stopped.err()))
}

/// The measures of a run and its stop reason, as `rmsim compare` computes them (its
/// error messages too: a scenario the simulation refuses is prefixed with its path).
fn measured_run(
    scenario: &Input,
    params: Option<&Input>,
    overrides: &rms_core::inputs::Overrides<'_>,
) -> Result<(rms_core::Measures, Option<StopReason>), Refused> {
    let params = load_params(params)?;
    let sc = load_scenario_with(scenario, overrides)?;
    Ok(rms_core::sweep::measured(&params, &sc).map_err(|e| match scenario {
        Input::File(path) => format!("{}: {e}", path.display()),
        Input::Json(_) => e.to_string(),
    })?)
}

/// The section-5 measures of a run, by the core's names (as `rmsim compare --json`
/// prints them and `assets/report_claims.json` names them): `peak_uncommanded` (rad or
/// m), `final_uncommanded`, `peak_uncommanded_rate` (rad/s or m/s), `overshoot` (a
/// fraction of the level), `settling_time` (s, `None` if it never settles),
/// `final_rate_error`, `final_position_error` (at the run's end), the steady-state
/// `steady_uncommanded`, `steady_uncommanded_rate`, `steady_rate_error` and
/// `steady_position_error` (means over the command's last second, `None` for a run that
/// stopped before it), `peak_torque` and `peak_torque_demand`
/// (N m), `time_at_torque_limit` (s), the high-frequency measures, the per-coordinate
/// `uncommanded` deviations, and `stopped`: `None`, or the reason (a dict) for a run
/// that stopped, whose measures then cover the samples before the stop.
///
/// Raises `ValueError` on bad input, with the message of `rmsim compare`.
#[pyfunction]
#[pyo3(signature = (scenario, params=None, link_friction=None, governor=None, link_states=None))]
fn measures<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    params: Option<&Bound<'py, PyAny>>,
    link_friction: Option<String>,
    governor: Option<String>,
    link_states: Option<String>,
) -> PyResult<Bound<'py, PyAny>> {
    let (scenario, params) = inputs(scenario, params)?;
    no_panic(|| {
        let (m, stopped) = py.detach(|| {
            no_panic(|| {
                Ok(measured_run(
                    &scenario,
                    params.as_ref(),
                    &overrides(link_friction.as_deref(), governor.as_deref(), link_states.as_deref()),
                ))
            })
        })??;
        let mut value = serde_json::to_value(&m).map_err(internal)?;
        let stopped = serde_json::to_value(&stopped).map_err(internal)?;
        if let Some(object) = value.as_object_mut() {
            object.insert("stopped".to_string(), stopped);
        }
        from_json(py, &to_json(&value)?)
    })
}

/// The measures of a run as the CSV fields of `rmsim compare --csv` (after its `run`
/// column): the measure columns in [`MEASURE_COLUMNS`]' order, then `stopped`, every
/// number in the shortest text that reads back to the same bits. What a Monte Carlo row
/// holds.
#[pyfunction]
#[pyo3(signature = (scenario, params=None, link_friction=None, governor=None, link_states=None))]
fn measure_fields(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    params: Option<&Bound<'_, PyAny>>,
    link_friction: Option<String>,
    governor: Option<String>,
    link_states: Option<String>,
) -> PyResult<String> {
    let (scenario, params) = inputs(scenario, params)?;
    no_panic(|| {
        let (m, stopped) = py.detach(|| {
            no_panic(|| {
                Ok(measured_run(
                    &scenario,
                    params.as_ref(),
                    &overrides(link_friction.as_deref(), governor.as_deref(), link_states.as_deref()),
                ))
            })
        })??;
        Ok(rms_core::sweep::measure_fields(&m, stopped.as_ref()))
    })
}

/// The whole parameter set, every field, as JSON text: `params` (a path or dict, missing
/// fields the report's values) checked, or the report's values for `None`.
#[pyfunction]
#[pyo3(signature = (params=None))]
fn params_json(params: Option<&Bound<'_, PyAny>>) -> PyResult<String> {
    let params = match params {
        Some(p) if !p.is_none() => Some(Input::from_py(p, "params")?),
        _ => None,
    };
    no_panic(|| to_json(&load_params(params.as_ref())?))
}

/// The scenario, checked, as JSON text with every field.
#[pyfunction]
fn scenario_json(scenario: &Bound<'_, PyAny>) -> PyResult<String> {
    let scenario = Input::scenario_from_py(scenario)?;
    no_panic(|| to_json(&load_scenario(&scenario)?))
}

/// The scenario's four gains of the modified controller (a named set resolved), as a
/// dict `{kp_link: 1/s², kv_link: 1/s, kp_motor: 1/s², kv_motor: 1/s}`.
#[pyfunction]
fn scenario_gains<'py>(py: Python<'py>, scenario: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let scenario = Input::scenario_from_py(scenario)?;
    no_panic(|| {
        let sc = load_scenario(&scenario)?;
        from_json(py, &to_json(&sc.gains.gains())?)
    })
}

/// The sampled closed loop of `scenario`'s run linearized at `at` s (frozen there), as
/// JSON text: the model as `rmsim linearize --json` gives it (`A`, `B`, `C`, `D`, `K`,
/// `B_u` as row lists, `dt`, `states`, `inputs`, `outputs`, `operating_point`), with
/// `loop_poles`, `reference_poles` and each joint's `margins` (`rmsim poles`, `rmsim
/// margins`). `engaged` takes every spring on its engaged branch (`K_G`).
#[pyfunction]
#[pyo3(signature = (scenario, at, params=None, engaged=false))]
fn linearize_json(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    at: f64,
    params: Option<&Bound<'_, PyAny>>,
    engaged: bool,
) -> PyResult<String> {
    use rms_core::linear::{Rules, SpringBranch};
    let (scenario, params) = inputs(scenario, params)?;
    no_panic(|| {
        let spring = if engaged { SpringBranch::Engaged } else { SpringBranch::Tangent };
        let (params, scenario) = (load_params(params.as_ref())?, load_scenario(&scenario)?);
        let model = py
            .detach(|| Simulation::linearized_at(params, &scenario, at, Rules { spring }))
            .map_err(|e| Refused::from(e.to_string()))?;
        let mut value = serde_json::to_value(&model).map_err(internal)?;
        let margins: Vec<_> = (0..3).map(|j| model.margins(j)).collect();
        let passivity = model.plant_passivity_grid();
        if let Some(object) = value.as_object_mut() {
            for (key, v) in [
                ("loop_poles", serde_json::to_value(model.loop_poles())),
                ("reference_poles", serde_json::to_value(model.reference_poles())),
                ("margins", serde_json::to_value(margins)),
                ("plant_passivity", serde_json::to_value(passivity)),
            ] {
                object.insert(key.to_string(), v.map_err(internal)?);
            }
        }
        to_json(&value)
    })
}

/// The names of the scenarios bundled in the package (the report's runs), in figure order.
#[pyfunction]
fn bundled_names() -> Vec<&'static str> {
    rms_core::scenario::BUNDLED.iter().map(|(name, _)| *name).collect()
}

/// A bundled scenario's JSON text; `KeyError` naming the bundled ones for another name.
#[pyfunction]
fn bundled_scenario(name: &str) -> PyResult<&'static str> {
    rms_core::scenario::bundled(name).ok_or_else(|| {
        pyo3::exceptions::PyKeyError::new_err(format!(
            "no bundled scenario {name:?}: the bundled ones are {}",
            bundled_names().join(", ")
        ))
    })
}

/// The Python module `rmsim._core`.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("CSV_COLUMNS", PyList::new(py, columns::names())?)?;
    m.add("MEASURE_COLUMNS", PyList::new(py, MEASURE_COLUMNS)?)?;
    m.add("GAIN_NAMES", PyList::new(py, rms_core::sweep::GAIN_NAMES)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(write_run_csv, m)?)?;
    m.add_function(wrap_pyfunction!(columns::columns, m)?)?;
    m.add_function(wrap_pyfunction!(measures, m)?)?;
    m.add_function(wrap_pyfunction!(measure_fields, m)?)?;
    m.add_function(wrap_pyfunction!(params_json, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_json, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_gains, m)?)?;
    m.add_function(wrap_pyfunction!(bundled_names, m)?)?;
    m.add_function(wrap_pyfunction!(linearize_json, m)?)?;
    m.add_function(wrap_pyfunction!(bundled_scenario, m)?)?;
    m.add_class::<sweep::Grid>()?;
    m.add_class::<simulation::PySimulation>()?;
    m.add_class::<flight::PyFlight>()?;
    m.add_function(wrap_pyfunction!(flight::task_names, m)?)?;
    m.add_function(wrap_pyfunction!(flight::task_reference, m)?)?;
    Ok(())
}
