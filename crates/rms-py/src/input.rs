//! Scenarios and parameter sets from Python: a path (read by the core's loader,
//! [`rms_core::inputs`], so that a bad or missing file reads exactly as in `rmsim`) or a
//! dict (as JSON). A refused input raises the package's own errors (`rmsim.errors`):
//! `InputNotFound` (a `FileNotFoundError`) for a file that does not exist, `InputError`
//! (a `ValueError`) for anything else, with the message `rmsim` prints.

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use rms_core::inputs::{self, InputError as CoreInputError, Source};
use rms_core::{Params, Scenario};
use std::path::PathBuf;

pyo3::import_exception!(rmsim.errors, InputError);
pyo3::import_exception!(rmsim.errors, InputNotFound);

/// Why an input was refused.
#[derive(Debug)]
pub enum Refused {
    /// The file does not exist: the core's message and the path as given.
    NotFound(String, PathBuf),
    /// Anything else: the message `rmsim` prints.
    Invalid(String),
}

impl From<String> for Refused {
    fn from(message: String) -> Self {
        Refused::Invalid(message)
    }
}

impl From<CoreInputError> for Refused {
    fn from(e: CoreInputError) -> Self {
        match &e {
            CoreInputError::Read { path, kind: std::io::ErrorKind::NotFound, .. } => {
                Refused::NotFound(e.to_string(), path.clone())
            }
            _ => Refused::Invalid(e.to_string()),
        }
    }
}

impl From<Refused> for PyErr {
    fn from(r: Refused) -> Self {
        match r {
            Refused::NotFound(message, path) => {
                InputNotFound::new_err((message, path.to_string_lossy().into_owned()))
            }
            Refused::Invalid(message) => InputError::new_err(message),
        }
    }
}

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

    /// A scenario: as [`Input::from_py`], and a bundled scenario's name (`"fig13"`) where no
    /// file of that name is here, as that scenario.
    pub fn scenario_from_py(obj: &Bound<'_, PyAny>) -> PyResult<Self> {
        if obj.is_instance_of::<PyString>() {
            let name: String = obj.extract()?;
            let here = std::path::Path::new(&name).is_file();
            if let Some(text) = rms_core::scenario::bundled(&name).filter(|_| !here) {
                return Ok(Input::Json(text.to_string()));
            }
        }
        Self::from_py(obj, "scenario")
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
pub fn load_params(input: Option<&Input>) -> Result<Params, Refused> {
    Ok(inputs::load_params(input.map(Input::source))?)
}

/// A scenario.
pub fn load_scenario(input: &Input) -> Result<Scenario, Refused> {
    Ok(inputs::load_scenario(input.source())?)
}

/// The overrides of a binding's `link_friction`, `governor` and `link_states` keywords.
pub fn overrides<'a>(
    link_friction: Option<&'a str>,
    governor: Option<&'a str>,
    link_states: Option<&'a str>,
) -> inputs::Overrides<'a> {
    inputs::Overrides { link_friction, governor, link_states }
}

/// A scenario with the link friction and the governor overridden where they are named.
pub fn load_scenario_with(input: &Input, overrides: &inputs::Overrides<'_>) -> Result<Scenario, Refused> {
    Ok(inputs::load_scenario_with(input.source(), overrides)?)
}

/// The two arguments every entry point takes, converted.
pub fn inputs(
    scenario: &Bound<'_, PyAny>,
    params: Option<&Bound<'_, PyAny>>,
) -> PyResult<(Input, Option<Input>)> {
    let scenario = Input::scenario_from_py(scenario)?;
    let params = match params {
        Some(p) if !p.is_none() => Some(Input::from_py(p, "params")?),
        _ => None,
    };
    Ok((scenario, params))
}

/// A bad input as `rmsim.InputError` (a `ValueError`).
pub fn value_error(e: impl std::fmt::Display) -> PyErr {
    InputError::new_err(e.to_string())
}
