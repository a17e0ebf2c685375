//! `rmsim run`: one scenario to its end, one CSV row per controller sample.

use crate::{load_params, load_scenario_with};
use rms_core::{Simulation, csv};
use std::fs;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Whether `a` and `b` name the same file (`b` may not exist yet).
fn same_file(a: &Path, b: &Path) -> bool {
    let canonical = |p: &Path| {
        p.canonicalize().ok().or_else(|| {
            let parent = p.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
            Some(parent.canonicalize().ok()?.join(p.file_name()?))
        })
    };
    matches!((canonical(a), canonical(b)), (Some(x), Some(y)) if x == y)
}

/// `OUT.partial` beside `OUT`: where a run writes until it completes.
fn partial_path(out: &Path) -> PathBuf {
    let mut name = out.file_name().map(|n| n.to_os_string()).unwrap_or_default();
    name.push(".partial");
    out.with_file_name(name)
}

/// Runs `scenario` into `out`: rows go to `OUT.partial`, renamed to `out` only when the
/// run completes; a run that stops or fails leaves its rows there and names the file.
pub(crate) fn run(
    scenario_path: &Path,
    out: &Path,
    params_path: Option<&Path>,
    link_friction: Option<&str>,
) -> Result<(), String> {
    let partial = partial_path(out);
    for input in std::iter::once(scenario_path).chain(params_path) {
        if same_file(input, out) || same_file(input, &partial) {
            return Err(format!(
                "--csv {} is the input file {}: refusing to overwrite it",
                out.display(),
                input.display()
            ));
        }
    }
    let params = load_params(params_path)?;
    let scenario = load_scenario_with(scenario_path, link_friction)?;
    let mut sim = Simulation::new(params, &scenario).map_err(|e| e.to_string())?;
    let file = fs::File::create(&partial).map_err(|e| format!("cannot create {}: {e}", partial.display()))?;
    let mut w = BufWriter::new(file);
    let io = |e: std::io::Error| format!("cannot write {}: {e}", partial.display());
    writeln!(w, "{}", csv::HEADER).map_err(io)?;
    let mut written = Ok(());
    let stopped = sim.run_until(scenario.duration, |s| {
        if written.is_ok() {
            written = writeln!(w, "{}", csv::row(s)).map_err(io);
        }
    });
    let flushed = written.and_then(|()| w.flush().map_err(io));
    let kept = |e: String| format!("{e}; the rows so far are in {}", partial.display());
    flushed.map_err(kept)?;
    stopped.map_err(|e| kept(e.to_string()))?;
    fs::rename(&partial, out)
        .map_err(|e| format!("cannot rename {} to {}: {e}", partial.display(), out.display()))
}
