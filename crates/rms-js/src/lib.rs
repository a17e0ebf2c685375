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
//! Bad input throws a JavaScript `Error` whose message is the core's (as `rmsim` prints it
//! after the file name); a run that stops throws an `Error` named `RunStopped` with the
//! reason and the samples before it. The core does not panic on input, and nothing here
//! unwraps: in WebAssembly a panic would abort the module rather than throw.

mod columns;
mod error;
mod simulation;
mod types;

pub use simulation::Simulation;

use wasm_bindgen::prelude::wasm_bindgen;

/// The names of the telemetry's columns, in the order of `rmsim run`'s CSV header
/// (`t`, `theta`, `x`, `y`, … `energy`): the keys of every `Telemetry` object.
#[wasm_bindgen(js_name = columnNames, unchecked_return_type = "Column[]")]
pub fn column_names() -> Vec<String> {
    columns::names().map(str::to_string).collect()
}
