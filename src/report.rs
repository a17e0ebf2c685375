//! `rmsim figures --report FILE`: `docs/REPORT.md`, the report's figures beside ours.
//!
//! The report's claims, and the checks on our measures that decide whether each is
//! reproduced, are data: `assets/report_claims.json`. Verdicts are computed, never typed.

use crate::figures;
use rms_core::{Measures, Params, Scenario, Telemetry, measure};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

/// The claims file.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Claims {
    diagrams: Vec<Diagram>,
    configurations: Vec<Configuration>,
    groups: Vec<Group>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Diagram {
    figure: u32,
    caption: String,
    code: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Configuration {
    figure: u32,
    caption: String,
    angles: [f64; 3],
    payload: bool,
    equation: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Group {
    title: String,
    runs: Vec<String>,
    pairs: Vec<[String; 2]>,
    claims: Vec<Claim>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Claim {
    /// The report's words.
    report: String,
    checks: Vec<Check>,
    /// Why it is not reproduced and what would settle it (shown only when a check fails).
    #[serde(default)]
    analysis: Option<String>,
}

/// `run.metric op factor × (of.metric | value)`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Check {
    run: String,
    metric: String,
    op: String,
    #[serde(default = "one")]
    factor: f64,
    #[serde(default)]
    of: Option<String>,
    #[serde(default)]
    value: Option<f64>,
}

fn one() -> f64 {
    1.0
}

/// A named measure of a run, as the checks use it.
fn metric(m: &Measures, name: &str) -> Result<f64, String> {
    Ok(match name {
        "peak_uncommanded" => m.peak_uncommanded,
        "final_uncommanded" => m.uncommanded.iter().map(|d| d.last).fold(0.0, f64::max),
        "peak_uncommanded_rate" => m.uncommanded.iter().map(|d| d.peak_rate).fold(0.0, f64::max),
        "overshoot" => m.overshoot,
        "final_rate_error" => m.final_rate_error.abs(),
        "final_position_error" => m.final_position_error.abs(),
        "peak_torque_demand" => m.peak_torque_demand,
        "peak_torque" => m.peak_torque,
        "time_at_torque_limit" => m.time_at_torque_limit,
        other => return Err(format!("claims: unknown metric `{other}`")),
    })
}

impl Check {
    fn evaluate(&self, runs: &BTreeMap<String, Measures>) -> Result<(bool, String), String> {
        let get = |name: &str| runs.get(name).ok_or_else(|| format!("claims: no run `{name}`"));
        let lhs = metric(get(&self.run)?, &self.metric)?;
        let (rhs, rhs_text) = match (&self.of, self.value) {
            (Some(of), None) => {
                let v = metric(get(of)?, &self.metric)?;
                (v, format!("{} × {of} ({v:.3e})", self.factor))
            }
            (None, Some(v)) => (v, format!("{} × {v}", self.factor)),
            _ => return Err("claims: a check needs exactly one of `of` and `value`".into()),
        };
        let bound = self.factor * rhs;
        let ok = match self.op.as_str() {
            "<" => lhs < bound,
            ">" => lhs > bound,
            other => return Err(format!("claims: unknown comparison `{other}`")),
        };
        let text = format!("{} {} = {lhs:.3e} {} {rhs_text}", self.run, self.metric, self.op);
        Ok((ok, text))
    }
}

fn load_scenario(dir: &Path, name: &str) -> Result<Scenario, String> {
    let path = dir.join(format!("{name}.json"));
    let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    Scenario::from_json(&text).map_err(|e| format!("{}: {e}", path.display()))
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map_or("—".to_string(), |t| format!("{t:.2}"))
}

fn measures_table(out: &mut String, names: &[String], runs: &BTreeMap<String, Measures>) {
    out.push_str(
        "| run | peak uncommanded | final uncommanded | peak uncommanded rate | overshoot | settling (s) | final rate error | final position error | peak torque (N m) | peak demand (N m) | at torque limit (s) |\n",
    );
    out.push_str("|---|---|---|---|---|---|---|---|---|---|---|\n");
    for name in names {
        let m = &runs[name];
        let _ = writeln!(
            out,
            "| {name} | {:.3e} | {:.3e} | {:.3e} | {:.1} % | {} | {:.2e} | {:.2e} | {:.3} | {:.3} | {:.2} |",
            m.peak_uncommanded,
            metric(m, "final_uncommanded").unwrap_or(f64::NAN),
            metric(m, "peak_uncommanded_rate").unwrap_or(f64::NAN),
            100.0 * m.overshoot,
            fmt_opt(m.settling_time),
            m.final_rate_error,
            m.final_position_error,
            m.peak_torque,
            m.peak_torque_demand,
            m.time_at_torque_limit
        );
    }
}

/// The path of `target` as seen from the directory of `from` (a file), for links.
fn relative(target: &Path, from: &Path) -> String {
    let base = from.parent().unwrap_or(Path::new(""));
    let t = target.strip_prefix(base).unwrap_or(target);
    t.to_string_lossy().replace('\\', "/")
}

/// Renders every scenario of `scenarios_dir` into `out_dir`, the pairs and the
/// configurations, and, if `report` is given, writes the report there.
pub fn figures(
    scenarios_dir: &Path,
    out_dir: &Path,
    report: Option<&Path>,
    claims_text: &str,
) -> Result<usize, String> {
    let claims: Claims =
        serde_json::from_str(claims_text).map_err(|e| format!("invalid claims file: {e}"))?;
    std::fs::create_dir_all(out_dir).map_err(|e| format!("cannot create {}: {e}", out_dir.display()))?;
    let mut names: Vec<String> = std::fs::read_dir(scenarios_dir)
        .map_err(|e| format!("cannot read {}: {e}", scenarios_dir.display()))?
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().to_string();
            name.strip_suffix(".json").filter(|n| n.starts_with("fig")).map(str::to_string)
        })
        .collect();
    names.sort_by_key(|n| n.trim_start_matches("fig").parse::<u32>().unwrap_or(u32::MAX));
    let mut scenarios = BTreeMap::new();
    let mut traces: BTreeMap<String, Vec<Telemetry>> = BTreeMap::new();
    let mut runs = BTreeMap::new();
    for name in &names {
        let sc = load_scenario(scenarios_dir, name)?;
        let samples = crate::simulate(Params::default(), &sc).map_err(|e| format!("{name}: {e}"))?;
        figures::run_figure(out_dir, &sc, &samples)?;
        runs.insert(name.clone(), measure(&sc, &samples));
        traces.insert(name.clone(), samples);
        scenarios.insert(name.clone(), sc);
    }
    let mut count = names.len();
    for group in &claims.groups {
        for [a, b] in &group.pairs {
            let get = |n: &String| {
                scenarios.get(n).zip(traces.get(n)).ok_or_else(|| format!("claims: no run `{n}` to pair"))
            };
            let (sa, ta) = get(a)?;
            let (sb, tb) = get(b)?;
            figures::pair_figure(out_dir, (sa, ta), (sb, tb))?;
            count += 1;
        }
    }
    for c in &claims.configurations {
        figures::configuration_figure(out_dir, &format!("fig{}", c.figure), &c.caption, c.angles, c.payload)?;
        count += 1;
    }
    if let Some(report) = report {
        let text = write_report(&claims, &runs, &scenarios, out_dir, report)?;
        std::fs::write(report, text).map_err(|e| format!("cannot write {}: {e}", report.display()))?;
    }
    Ok(count)
}

fn write_report(
    claims: &Claims,
    runs: &BTreeMap<String, Measures>,
    scenarios: &BTreeMap<String, Scenario>,
    out_dir: &Path,
    report: &Path,
) -> Result<String, String> {
    let img = |stem: &str| relative(&out_dir.join(format!("{stem}.png")), report);
    let mut out = String::new();
    out.push_str("# The report's figures, and ours\n\n");
    out.push_str(
        "Generated by `cargo run --release -- figures --out docs/figures --report docs/REPORT.md`; do not edit by \
         hand (a test regenerates it and compares). The claims and the checks that decide each verdict are in \
         `assets/report_claims.json`; the model's interpretations are in `docs/MODEL_NOTES.md`. All runs use the \
         Simplified model (the report's MATLAB model of its comparisons) and the default parameters. Measures \
         (section 5): uncommanded motion is `actual − commanded` of the uncommanded coordinates (rad for θ, m for \
         x, y), overshoot and settling (5 % band) are of the commanded rate during the command, final errors are \
         at 40 s, torque is the motor torque. The captions of Figs. 11–23 are the report's; those of Figs. 24–41 are \
         not legible in the scanned text, and ours follow the report's style from the cases of its section 5.\n\n",
    );
    let (mut reproduced, mut total) = (0, 0);
    let mut body = String::new();
    body.push_str("## Model diagrams (Figs. 1–9)\n\n| Fig. | Caption | In the code |\n|---|---|---|\n");
    for d in &claims.diagrams {
        let _ = writeln!(body, "| {} | {} | {} |", d.figure, d.caption, d.code);
    }
    body.push_str("\n## Initial configurations (Figs. 10 and 15)\n\n");
    for c in &claims.configurations {
        let _ = writeln!(
            body,
            "### Fig. {}: {}\n\n{}\n\n![Fig. {}]({})\n",
            c.figure,
            c.caption,
            c.equation,
            c.figure,
            img(&format!("fig{}", c.figure))
        );
    }
    for g in &claims.groups {
        let _ = writeln!(body, "## {}\n", g.title);
        for name in &g.runs {
            let sc = scenarios.get(name).ok_or_else(|| format!("claims: no run `{name}`"))?;
            let fig = name.trim_start_matches("fig");
            let _ = writeln!(body, "### Fig. {fig}: {}\n\n![{name}]({})\n", sc.title, img(name));
        }
        for [a, b] in &g.pairs {
            let _ = writeln!(
                body,
                "Compared: {a} and {b}\n\n![{a} against {b}]({})\n",
                img(&format!("{a}_vs_{b}"))
            );
        }
        body.push_str("Measures (`rmsim compare`):\n\n");
        measures_table(&mut body, &g.runs, runs);
        body.push('\n');
        for claim in &g.claims {
            let mut ok = true;
            let mut lines = Vec::new();
            for check in &claim.checks {
                let (pass, text) = check.evaluate(runs)?;
                ok &= pass;
                lines.push(format!("{} {text}", if pass { "✓" } else { "✗" }));
            }
            total += 1;
            reproduced += usize::from(ok);
            let verdict = if ok { "**Reproduced.**" } else { "**Not reproduced.**" };
            let _ = writeln!(body, "- The report: {}\n  {verdict} {}", claim.report, lines.join("; "));
            if !ok {
                let analysis = claim
                    .analysis
                    .as_deref()
                    .unwrap_or("No analysis recorded yet: this is a new discrepancy.");
                let _ = writeln!(body, "  Analysis: {analysis}");
            }
        }
        body.push('\n');
    }
    let _ = writeln!(out, "**{reproduced} of {total} claims reproduced.**\n");
    out.push_str(&body);
    Ok(out)
}
