//! Scenarios and parameter sets from Python: a path (read by the core's loader,
//! [`rms_core::inputs`], so that a bad or missing file reads exactly as in `rmsim`) or a
//! dict (as JSON).

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use rms_core::inputs::{self, Source};
use rms_core::{Params, Scenario};
use std::path::PathBuf;

/// Where an input comes from.
#[derive(Debug, Clone)]
pub enum Input {
    /// A JSON file, named as the caller named it.
    File(PathBuf),
    /// JSON text made from a dict.
    Json(String),
}

impl Input {
    /// A path (`str` or `os.PathLike`) or a dict; `what` names the argument in a type error.
    pub fn from_py(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Self> {
        if obj.is_instance_of::<PyDict>() {
            let json = obj.py().import("json")?;
            let text: String = json.call_method1("dumps", (obj,))?.extract()?;
            return Ok(Input::Json(text));
        }
        if obj.is_instance_of::<PyString>() || obj.hasattr("__fspath__")? {
            return Ok(Input::File(obj.extract::<PathBuf>()?));
        }
        let type_name = obj.get_type().name()?;
        Err(PyTypeError::new_err(format!("{what}: expected a path or a dict, got {type_name}")))
    }

    /// The core's view of it.
    fn source(&self) -> Source<'_> {
        match self {
            Input::File(path) => Source::File(path),
            Input::Json(text) => Source::Json(text),
        }
    }
}

/// A parameter set: the report's values when `input` is `None`.
pub fn load_params(input: Option<&Input>) -> Result<Params, String> {
    inputs::load_params(input.map(Input::source)).map_err(|e| e.to_string())
}

/// A scenario.
pub fn load_scenario(input: &Input) -> Result<Scenario, String> {
    inputs::load_scenario(input.source()).map_err(|e| e.to_string())
}

/// A scenario with the link friction overridden where `link_friction` names one.
pub fn load_scenario_with(input: &Input, link_friction: Option<&str>) -> Result<Scenario, String> {
    inputs::load_scenario_with(input.source(), link_friction).map_err(|e| e.to_string())
}

/// The two arguments every entry point takes, converted.
pub fn inputs(
    scenario: &Bound<'_, PyAny>,
    params: Option<&Bound<'_, PyAny>>,
) -> PyResult<(Input, Option<Input>)> {
    let scenario = Input::from_py(scenario, "scenario")?;
    let params = match params {
        Some(p) if !p.is_none() => Some(Input::from_py(p, "params")?),
        _ => None,
    };
    Ok((scenario, params))
}

/// A bad input as Python's `ValueError`.
pub fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}
