//! Scenarios and parameter sets from Python: a path (read here, so that a missing file
//! reads exactly as in `rmsim`) or a dict (as JSON). Errors carry the CLI's messages: the
//! path, then the core's message, as `load_scenario` and `load_params` of `src/main.rs`
//! write them.

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use rms_core::{Params, Scenario};
use std::path::{Path, PathBuf};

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

    /// The text of the input; for a file, the CLI's `cannot read PATH: …` when it cannot
    /// be read.
    fn text(&self) -> Result<String, String> {
        match self {
            Input::File(path) => read(path),
            Input::Json(text) => Ok(text.clone()),
        }
    }

    /// Prefixes an error with the file's path, as the CLI does; a dict's error is the
    /// core's message alone.
    fn context(&self, e: impl std::fmt::Display) -> String {
        match self {
            Input::File(path) => format!("{}: {e}", path.display()),
            Input::Json(_) => e.to_string(),
        }
    }
}

/// Reads a file as the CLI does.
fn read(path: &Path) -> Result<String, String> {
    std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))
}

/// A parameter set: the report's values when `input` is `None`.
pub fn load_params(input: Option<&Input>) -> Result<Params, String> {
    match input {
        None => Ok(Params::default()),
        Some(i) => Params::from_json(&i.text()?).map_err(|e| i.context(e)),
    }
}

/// A scenario.
pub fn load_scenario(input: &Input) -> Result<Scenario, String> {
    Scenario::from_json(&input.text()?).map_err(|e| input.context(e))
}

/// A scenario with the link friction overridden where `link_friction` names one (the
/// CLI's `--link-friction`, whose message this keeps).
pub fn load_scenario_with(input: &Input, link_friction: Option<&str>) -> Result<Scenario, String> {
    let mut sc = load_scenario(input)?;
    if let Some(name) = link_friction {
        sc.link_friction = serde_json::from_value(serde_json::Value::String(name.to_string()))
            .map_err(|_| format!("--link-friction `{name}`: must be `sticking` or `discontinuous`"))?;
    }
    Ok(sc)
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
pub fn value_error(e: String) -> PyErr {
    PyValueError::new_err(e)
}
