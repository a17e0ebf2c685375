//! The simulation core for JavaScript and TypeScript: [`Simulation`] over
//! [`rms_core::Simulation`] in WebAssembly, built by wasm-pack into an npm package with its
//! `.d.ts` types (`./scripts/test-npm.sh` builds and tests it; `README.md` beside this
//! crate shows its use from Node and from a web page).
//!
//! A simulation is made from a scenario's JSON text (and a parameter set's), steps whole
//! 8.75 ms controller samples, takes hand-controller commands and settings between them
//! (each from the next sample on, as in the core), and saves and restores itself as the
//! core's JSON snapshot, which continues with the same bits. The samples stepped come back
//! as a [`Telemetry`](columns) object: one `Float64Array` per column of `rmsim run`'s CSV,
//! under the CSV's names, holding the very numbers of the CSV.
//!
//! The bundled scenarios (the report's runs) come with the module: [`scenario_names`],
//! [`scenario`]; [`default_params`] is the report's parameter set. Scenarios, parameters,
//! settings and stop reasons are plain objects, typed by the interfaces in [`types`]'s
//! declarations (`Scenario`, `Params`, `Settings`, `StopReason`).
//!
//! Bad input throws a JavaScript `Error` whose message is the core's (as `rmsim` prints it
//! after the file name); a run that stops throws `RunStopped` (the package's subclass of
//! `Error`, see [`error`]) with the reason and the samples before it. The core does not panic on input, and nothing here
//! unwraps: in WebAssembly a panic would abort the module rather than throw.

mod columns;
mod error;
mod simulation;
mod types;

pub use simulation::Simulation;

use js_sys::JSON;
use wasm_bindgen::prelude::{JsValue, wasm_bindgen};

/// The names of the bundled scenarios, the report's runs (`fig11` … `fig41`), in figure
/// order.
#[wasm_bindgen(js_name = scenarioNames)]
pub fn scenario_names() -> Vec<String> {
    rms_core::scenario::BUNDLED.iter().map(|(name, _)| name.to_string()).collect()
}

/// A bundled scenario as an object (a fresh copy on each call), e.g. `scenario("fig13")`;
/// throws an `Error` naming the bundled ones for an unknown name.
#[wasm_bindgen(unchecked_return_type = "Scenario")]
pub fn scenario(name: &str) -> Result<JsValue, JsValue> {
    let text = rms_core::scenario::bundled(name).ok_or_else(|| {
        error::input(format!(
            "no bundled scenario {name:?}: the bundled ones are {}",
            scenario_names().join(", ")
        ))
    })?;
    JSON::parse(text)
}

/// The report's parameter set (Tables 1–5 and the numerics) as an object, every field
/// present: what `new Simulation` uses where a parameter set leaves a field out.
#[wasm_bindgen(js_name = defaultParams, unchecked_return_type = "Params")]
pub fn default_params() -> Result<JsValue, JsValue> {
    let text = serde_json::to_string(&rms_core::Params::default())
        .map_err(|e| error::input(format!("params: {e}")))?;
    JSON::parse(&text)
}

/// The names of the telemetry's columns, in the order of `rmsim run`'s CSV header
/// (`t`, `theta`, `x`, `y`, … `energy`): the keys of every `Telemetry` object.
#[wasm_bindgen(js_name = columnNames, unchecked_return_type = "Column[]")]
pub fn column_names() -> Vec<String> {
    columns::names().map(str::to_string).collect()
}
