//! Parameter sets and scenarios read from files or JSON text: the one loader that the
//! command line, the Python package and the report use, so that a bad input reads the same
//! wherever it is given. A file's error starts with its path, then the core's message,
//! which names the field.

use crate::invalid::Invalid;
use crate::params::{ParamError, Params};
use crate::scenario::Scenario;
use crate::settings::{Governor, LinkFriction, LinkStates};
use std::path::{Path, PathBuf};

/// Where an input comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source<'a> {
    /// A JSON file, named as the caller named it.
    File(&'a Path),
    /// JSON text (e.g. made from a Python dict).
    Json(&'a str),
}

/// An input that could not be read or is not what it should be.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InputError {
    /// The file could not be read.
    #[error("cannot read {}: {message}", path.display())]
    Read {
        /// The file as named.
        path: PathBuf,
        /// The system's reason.
        message: String,
        /// Its kind (`NotFound` for a file that does not exist).
        kind: std::io::ErrorKind,
    },
    /// Not a valid parameter set (the error names the field).
    #[error("{}{error}", at(path))]
    Params {
        /// The file, if the input was one.
        path: Option<PathBuf>,
        /// What is wrong.
        error: ParamError,
    },
    /// Not a valid scenario (the error names the field).
    #[error("{}{error}", at(path))]
    Scenario {
        /// The file, if the input was one.
        path: Option<PathBuf>,
        /// What is wrong.
        error: Invalid,
    },
    /// A link friction model that does not exist (named as `rmsim`'s `--link-friction`
    /// and Python's `link_friction`).
    #[error("--link-friction `{name}`: must be `sticking` or `discontinuous`")]
    LinkFriction {
        /// The name given.
        name: String,
    },
    /// A command governor setting that does not exist (`rmsim`'s `--governor`, Python's
    /// `governor`).
    #[error("--governor `{name}`: must be `off` or `on`")]
    Governor {
        /// The name given.
        name: String,
    },
    /// A source of link states that does not exist (`rmsim`'s `--link-states`, Python's
    /// `link_states`).
    #[error("--link-states `{name}`: must be `measured` or `observed`")]
    LinkStates {
        /// The name given.
        name: String,
    },
}

/// `PATH: ` for a file, nothing for text.
fn at(path: &Option<PathBuf>) -> String {
    path.as_ref().map(|p| format!("{}: ", p.display())).unwrap_or_default()
}

impl Source<'_> {
    /// The input's text.
    fn text(&self) -> Result<String, InputError> {
        match self {
            Source::File(path) => read(path),
            Source::Json(text) => Ok((*text).to_string()),
        }
    }

    fn path(&self) -> Option<PathBuf> {
        match self {
            Source::File(path) => Some(path.to_path_buf()),
            Source::Json(_) => None,
        }
    }
}

/// A file's text; `cannot read PATH: …` when it cannot be read.
pub fn read(path: &Path) -> Result<String, InputError> {
    std::fs::read_to_string(path).map_err(|e| InputError::Read {
        path: path.to_path_buf(),
        message: e.to_string(),
        kind: e.kind(),
    })
}

/// A parameter set: the report's values (Tables 1–5) when `source` is `None`.
pub fn load_params(source: Option<Source<'_>>) -> Result<Params, InputError> {
    match source {
        None => Ok(Params::default()),
        Some(s) => {
            Params::from_json(&s.text()?).map_err(|error| InputError::Params { path: s.path(), error })
        }
    }
}

/// A scenario.
pub fn load_scenario(source: Source<'_>) -> Result<Scenario, InputError> {
    Scenario::from_json(&source.text()?).map_err(|error| InputError::Scenario { path: source.path(), error })
}

/// What a command line or a binding changes in a scenario it reads: each by name, `None`
/// keeping the scenario's own.
#[derive(Debug, Clone, Copy, Default)]
pub struct Overrides<'a> {
    /// Link friction, `sticking` or `discontinuous` (`--link-friction`).
    pub link_friction: Option<&'a str>,
    /// The command governor, `off` or `on` (`--governor`).
    pub governor: Option<&'a str>,
    /// The link states, `measured` or `observed` (`--link-states`).
    pub link_states: Option<&'a str>,
}

impl Overrides<'_> {
    /// Applies the overrides to `scenario`.
    pub fn apply(&self, scenario: &mut Scenario) -> Result<(), InputError> {
        if let Some(name) = self.link_friction {
            scenario.link_friction = link_friction_named(name)?;
        }
        if let Some(name) = self.governor {
            scenario.governor = governor_named(name)?;
        }
        if let Some(name) = self.link_states {
            scenario.link_states = link_states_named(name)?;
        }
        Ok(())
    }
}

/// A scenario with the overrides applied.
pub fn load_scenario_with(source: Source<'_>, overrides: &Overrides<'_>) -> Result<Scenario, InputError> {
    let mut scenario = load_scenario(source)?;
    overrides.apply(&mut scenario)?;
    Ok(scenario)
}

/// The command governor of that name (`off` or `on`).
pub fn governor_named(name: &str) -> Result<Governor, InputError> {
    serde_json::from_value(serde_json::Value::String(name.to_string()))
        .map_err(|_| InputError::Governor { name: name.to_string() })
}

/// The link states of that name (`measured` or `observed`).
pub fn link_states_named(name: &str) -> Result<LinkStates, InputError> {
    serde_json::from_value(serde_json::Value::String(name.to_string()))
        .map_err(|_| InputError::LinkStates { name: name.to_string() })
}

/// The link friction model of that name (`sticking` or `discontinuous`).
pub fn link_friction_named(name: &str) -> Result<LinkFriction, InputError> {
    serde_json::from_value(serde_json::Value::String(name.to_string()))
        .map_err(|_| InputError::LinkFriction { name: name.to_string() })
}
