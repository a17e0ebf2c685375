//! JSON input with errors that name the field: a type error deep in a file says which
//! field it is in (`servo.n: invalid type: string "1.0", expected f64 at line 1 column 20`).

pub use crate::invalid::JsonError;
use serde::de::DeserializeOwned;

/// Parses `text` as a `T`; the error names the path of the field where parsing failed.
pub fn from_str<T: DeserializeOwned>(text: &str) -> Result<T, JsonError> {
    let mut de = serde_json::Deserializer::from_str(text);
    let value = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let path = (path != ".").then_some(path);
        JsonError { path, message: e.into_inner().to_string() }
    })?;
    de.end().map_err(|e| JsonError { path: None, message: e.to_string() })?;
    Ok(value)
}
