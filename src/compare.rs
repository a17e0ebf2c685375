//! `rmsim compare`: the report's section-5 measures of each run, as a table, JSON or CSV.

use crate::sweep;
use crate::{load_params, load_scenario_with};
use rms_core::{Measures, Params, Scenario, StopReason};
use std::fs;
use std::path::{Path, PathBuf};

fn print_table(rows: &[CompareRow]) {
    out!(
        "{:<6} {:<5} {:>11} {:>11} {:>9} {:>8} {:>11} {:>11} {:>10} {:>10} {:>7}",
        "run",
        "axis",
        "peak_unc",
        "final_unc",
        "overshoot",
        "settle_s",
        "rate_err",
        "pos_err",
        "peak_tau",
        "peak_dem",
        "sat_s"
    );
    for row in rows {
        let m = &row.measures;
        let final_unc = m.final_uncommanded;
        let settle = m.settling_time.map_or("-".to_string(), |t| format!("{t:.2}"));
        out!(
            "{:<6} {:<5} {:>11.4e} {:>11.4e} {:>8.1}% {:>8} {:>11.3e} {:>11.3e} {:>10.4} {:>10.4} {:>7.2}",
            m.name,
            m.axis.label(),
            m.peak_uncommanded,
            final_unc,
            100.0 * m.overshoot,
            settle,
            m.final_rate_error,
            m.final_position_error,
            m.peak_torque,
            m.peak_torque_demand,
            m.time_at_torque_limit
        );
        for d in &m.uncommanded {
            out!(
                "         {:<7} peak {:>11.4e}  final {:>11.4e}  peak rate {:>11.4e}",
                d.coordinate,
                d.peak,
                d.last,
                d.peak_rate
            );
        }
        if let Some(reason) = &row.stopped {
            out!("         stopped: {reason}");
        }
    }
}

/// One run of `compare`: the measures of the samples it produced and, for a run that
/// stopped before its end, why.
#[derive(serde::Serialize)]
struct CompareRow {
    #[serde(flatten)]
    measures: Measures,
    /// Why the run stopped before its end; none when it ran to the end.
    stopped: Option<StopReason>,
}

/// Measures a run of `scenario` sample by sample, without storing it.
fn measure_run(params: Params, scenario: &Scenario) -> Result<CompareRow, String> {
    let (measures, stopped) = sweep::measured(&params, scenario).map_err(|e| e.to_string())?;
    Ok(CompareRow { measures, stopped })
}

/// Prints the measures of each scenario; a run that stops is reported in its row and the
/// others go on; the exit status then says that some stopped.
pub(crate) fn compare(
    scenarios: &[PathBuf],
    params: Option<&Path>,
    json: bool,
    overrides: &rms_core::inputs::Overrides<'_>,
    csv_out: Option<&Path>,
) -> Result<(), String> {
    let params = load_params(params)?;
    let mut rows = Vec::new();
    for path in scenarios {
        let scenario = load_scenario_with(path, overrides)?;
        rows.push(measure_run(params.clone(), &scenario).map_err(|e| format!("{}: {e}", path.display()))?);
    }
    if json {
        out!("{}", serde_json::to_string_pretty(&rows).map_err(|e| e.to_string())?);
    } else {
        print_table(&rows);
    }
    if let Some(out) = csv_out {
        let mut text = format!("run,{},stopped\n", sweep::MEASURE_COLUMNS.join(","));
        for r in &rows {
            text.push_str(&format!(
                "{},{}\n",
                r.measures.name,
                sweep::measure_fields(&r.measures, r.stopped.as_ref())
            ));
        }
        fs::write(out, text).map_err(|e| format!("cannot write {}: {e}", out.display()))?;
    }
    match rows.iter().filter(|r| r.stopped.is_some()).count() {
        0 => Ok(()),
        n => Err(format!("{n} of {} runs stopped before their end (see their rows)", rows.len())),
    }
}
