//! `rmsim task`: score a recorded flight of a training task headlessly, with the numbers
//! the page shows (the core's [`rms_tasks::Monitor`]), or fly the task's reference
//! pilot and write its flight.

use rms_core::{Event, Params};
use rms_protocol::Replay;
use rms_tasks::{Sheet, State, Task, pilot};
use std::path::Path;

/// The flight file of `events` flown on `task` from its start: a replay (the page loads
/// it), its operator events only (the faults come from the task).
pub fn flight(task: &Task, params: &Params, events: Vec<Event>, end: f64) -> Result<Replay, String> {
    let mut start = task.start(params).map_err(|e| e.to_string())?.snapshot();
    start.state.pending.clear();
    Ok(Replay { format: Replay::FORMAT.to_string(), scenario: task.name.clone(), start, events, end })
}

/// The sheet as `--json` prints it: `name`, `state` (`passed`, `failed`, `timed_out`),
/// `reason` for a failure, `elapsed_s`, `score`, `grade`, and every measure.
pub fn sheet_json(sheet: &Sheet) -> serde_json::Value {
    let mut v = serde_json::to_value(sheet).unwrap_or_default();
    if let Some(o) = v.as_object_mut() {
        o.insert("state".into(), sheet.state.name().into());
        if let State::Failed { reason } = &sheet.state {
            o.insert("reason".into(), reason.clone().into());
        }
    }
    v
}

/// The sheet as text.
pub fn sheet_text(sheet: &Sheet) -> String {
    let state = match &sheet.state {
        State::Failed { reason } => format!("failed: {reason}"),
        s => s.name().replace('_', " "),
    };
    format!(
        "{}: {state} in {:.1} s — score {:.1}, grade {}\n  path {:.2} m against a straight {:.2} m; peak uncommanded {:.3} m\n  \
         {:.1} s at the torque limit, {:.1} s under rate-limit scaling, {:.1} s in keep-out zones\n  \
         final error {:.2} tolerances; {} inputs, {:.0} % multi-axis, roughness {:.2}{}",
        sheet.name,
        sheet.elapsed_s,
        sheet.score,
        sheet.grade,
        sheet.path_m,
        sheet.straight_m,
        sheet.peak_uncommanded_m,
        sheet.torque_limit_s,
        sheet.rate_limit_s,
        sheet.keep_out_s,
        sheet.final_error,
        sheet.inputs,
        100.0 * sheet.multi_axis,
        sheet.roughness,
        if sheet.faults.is_empty() {
            String::new()
        } else {
            let f: Vec<String> =
                sheet.faults.iter().map(|(t, f)| format!("{} at {t:.2} s", f.label())).collect();
            format!("\n  faults: {}", f.join(", "))
        }
    )
}

/// `rmsim task`: score `replay` (or fly the reference pilot into `reference`).
pub fn task(path: &Path, replay: Option<&Path>, reference: Option<&Path>, json: bool) -> Result<(), String> {
    let task = Task::from_json(&crate::read(path)?).map_err(|e| format!("{}: {e}", path.display()))?;
    let params = Params::default();
    let sheet = match (replay, reference) {
        (Some(r), None) => {
            let flight: Replay = rms_core::json::from_str(&crate::read(r)?)
                .map_err(|e| format!("{}: not a flight: {e}", r.display()))?;
            rms_protocol::trace_replay(&task, &params, &flight)
                .map(|t| t.sheet)
                .map_err(|e| format!("{}: {e}", r.display()))?
        }
        (None, Some(out)) => {
            let (events, sheet) = pilot(&task, &params).map_err(|e| e.to_string())?;
            let f = flight(&task, &params, events, sheet.elapsed_s)?;
            let text = serde_json::to_string_pretty(&f).map_err(|e| e.to_string())? + "\n";
            std::fs::write(out, text).map_err(|e| format!("cannot write {}: {e}", out.display()))?;
            sheet
        }
        _ => return Err("give --replay FLIGHT.json (to score it) or --reference OUT.json (to fly it)".into()),
    };
    if json {
        out!("{}", serde_json::to_string_pretty(&sheet_json(&sheet)).map_err(|e| e.to_string())?);
    } else {
        out!("{}", sheet_text(&sheet));
    }
    Ok(())
}
