//! `rmsim run`: one scenario to its end, one CSV row per controller sample.

use crate::{load_params, load_scenario_with};
use rms_core::{Simulation, csv};
use std::path::Path;

/// Runs `scenario` into `out` ([`csv::write_run`]): rows go to `OUT.partial`, renamed to
/// `out` only when the run completes; a run that stops or fails leaves its rows there and
/// names the file.
pub(crate) fn run(
    scenario_path: &Path,
    out: &Path,
    params_path: Option<&Path>,
    overrides: &rms_core::inputs::Overrides<'_>,
) -> Result<(), String> {
    let params = load_params(params_path)?;
    let scenario = load_scenario_with(scenario_path, overrides)?;
    let mut sim = Simulation::new(params, &scenario).map_err(|e| e.to_string())?;
    let inputs: Vec<&Path> = std::iter::once(scenario_path).chain(params_path).collect();
    csv::write_run(&mut sim, scenario.duration, out, &inputs)
}
