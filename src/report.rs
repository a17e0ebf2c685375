//! `rmsim figures --report FILE`: `docs/REPORT.md`, the report's figures beside ours.
//!
//! The report's claims, and the checks on our measures that decide whether each is
//! reproduced, are data: `assets/report_claims.json`. Verdicts are computed, never typed.

use crate::figures;
use rms_core::measures::Measure;
use rms_core::{Measures, Params, Scenario, Telemetry, measure};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

/// The claims file.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Claims {
    words: Vec<Word>,
    /// What changed in the verdicts and why, newest first: printed under the tally.
    changes: Vec<String>,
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
    /// The verdict this claim had when the claims file was last reviewed: a test fails
    /// when the computed verdict differs, so that a change of verdict is always seen.
    expected: Verdict,
    checks: Vec<Check>,
    /// Why it is not (fully) reproduced and what would settle it (shown unless reproduced).
    #[serde(default)]
    analysis: Option<String>,
}

/// A claim's verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Every check holds.
    Reproduced,
    /// The checks of some of the cases the claim names hold, those of others do not.
    Partly,
    /// No case holds in full.
    NotReproduced,
}

impl Verdict {
    fn label(self) -> &'static str {
        match self {
            Verdict::Reproduced => "Reproduced",
            Verdict::Partly => "Partly reproduced",
            Verdict::NotReproduced => "Not reproduced",
        }
    }
}

/// A word of the report and the factor that stands for it, stated once.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Word {
    word: String,
    factor: f64,
    meaning: String,
}

/// `run.metric op factor × (of.metric | value | param)`, for one case of the claim.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Check {
    /// The case of the claim this check belongs to (a controller, an axis); default the run.
    #[serde(default)]
    case: Option<String>,
    run: String,
    /// A measure, or `stated_measures` for every measure of the report's section 5.
    metric: String,
    op: String,
    /// A word of the claims file's `words`, whose factor multiplies the right side.
    #[serde(default)]
    word: Option<String>,
    #[serde(default)]
    of: Option<String>,
    #[serde(default)]
    value: Option<f64>,
    /// A parameter's dotted path, e.g. `servo.t_f`, taken from the default parameter set.
    #[serde(default)]
    param: Option<String>,
}

/// The report's "stated measures" (section 5): uncommanded motion (peak and steady-state
/// position and rate deviation), transient (settling time, overshoot), steady state (rate
/// and position error).
const STATED_MEASURES: [&str; 8] = [
    "peak_uncommanded",
    "final_uncommanded",
    "peak_uncommanded_rate",
    "final_uncommanded_rate",
    "settling_time",
    "overshoot",
    "final_rate_error",
    "final_position_error",
];

/// A named measure of a run, as the checks use it, and its resolution: two values both
/// under the resolution are equal (neither side of a comparison is worse).
fn metric(m: &Measures, name: &str) -> Result<(f64, f64), String> {
    let measure = Measure::named(name).ok_or_else(|| format!("claims: unknown metric `{name}`"))?;
    Ok(((measure.value)(m).unwrap_or(f64::INFINITY), measure.resolution))
}

/// A number of the default parameter set by its dotted path.
fn param(path: &str) -> Result<f64, String> {
    let v = serde_json::to_value(Params::default()).map_err(|e| e.to_string())?;
    v.pointer(&format!("/{}", path.replace('.', "/")))
        .and_then(serde_json::Value::as_f64)
        .ok_or_else(|| format!("claims: no parameter `{path}`"))
}

/// One evaluated check: its case, whether it holds, and how it reads.
struct Outcome {
    case: String,
    holds: bool,
    text: String,
}

impl Check {
    fn evaluate(&self, runs: &BTreeMap<String, Measures>, words: &[Word]) -> Result<Vec<Outcome>, String> {
        let get = |name: &str| runs.get(name).ok_or_else(|| format!("claims: no run `{name}`"));
        let (factor, word) = match &self.word {
            None => (1.0, String::new()),
            Some(w) => {
                let entry =
                    words.iter().find(|x| &x.word == w).ok_or_else(|| format!("claims: no word `{w}`"))?;
                (entry.factor, format!(" (\"{w}\")"))
            }
        };
        let metrics: Vec<&str> = if self.metric == "stated_measures" {
            STATED_MEASURES.to_vec()
        } else {
            vec![self.metric.as_str()]
        };
        let mut out = Vec::new();
        for name in metrics {
            let (lhs, resolution) = metric(get(&self.run)?, name)?;
            let (rhs, rhs_text) = match (&self.of, self.value, &self.param) {
                (Some(of), None, None) => {
                    let v = metric(get(of)?, name)?.0;
                    (v, format!("{factor} × {of} ({})", show(v)))
                }
                (None, Some(v), None) => (v, format!("{factor} × {v}")),
                (None, None, Some(p)) => {
                    let v = param(p)?;
                    (v, format!("{factor} × {p} ({v})"))
                }
                _ => return Err("claims: a check needs exactly one of `of`, `value` and `param`".into()),
            };
            let bound = factor * rhs;
            // Equal within the resolution, or both never settling: neither side is worse.
            let tie = (lhs <= resolution && bound <= resolution) || (lhs.is_infinite() && lhs == bound);
            let holds = match self.op.as_str() {
                "<" => lhs < bound || tie,
                ">" => lhs > bound,
                other => return Err(format!("claims: unknown comparison `{other}`")),
            };
            let tie_text = match (tie && lhs >= bound, lhs.is_infinite()) {
                (false, _) => "",
                (true, false) => " (both under the resolution: a tie)",
                (true, true) => " (neither settles: a tie)",
            };
            out.push(Outcome {
                case: self.case.clone().unwrap_or_else(|| self.run.clone()),
                holds,
                text: format!("{} {name} = {} {} {rhs_text}{word}{tie_text}", self.run, show(lhs), self.op),
            });
        }
        Ok(out)
    }
}

/// A measure in short form (`∞` for a run that never settles).
fn show(v: f64) -> String {
    if v.is_infinite() { "∞ (never)".to_string() } else { format!("{v:.3e}") }
}

/// A claim's verdict by the rule, with a one-line reason, and its checks.
fn judge(
    claim: &Claim,
    runs: &BTreeMap<String, Measures>,
    words: &[Word],
) -> Result<(Verdict, String, Vec<Outcome>), String> {
    let mut outcomes = Vec::new();
    for check in &claim.checks {
        outcomes.extend(check.evaluate(runs, words)?);
    }
    let mut cases: Vec<(String, bool)> = Vec::new();
    for o in &outcomes {
        match cases.iter_mut().find(|(c, _)| *c == o.case) {
            Some((_, all)) => *all &= o.holds,
            None => cases.push((o.case.clone(), o.holds)),
        }
    }
    let holding: Vec<&str> = cases.iter().filter(|c| c.1).map(|c| c.0.as_str()).collect();
    let failing: Vec<&str> = cases.iter().filter(|c| !c.1).map(|c| c.0.as_str()).collect();
    let (verdict, reason) = if failing.is_empty() {
        (Verdict::Reproduced, "every check holds".to_string())
    } else if holding.is_empty() {
        (Verdict::NotReproduced, format!("fails for {}", failing.join(", ")))
    } else {
        (Verdict::Partly, format!("holds for {}; fails for {}", holding.join(", "), failing.join(", ")))
    };
    Ok((verdict, reason, outcomes))
}

/// Every claim's computed and expected verdict, for `rmsim claims`.
#[derive(serde::Serialize)]
pub struct Judged {
    /// The report's words.
    pub report: String,
    /// The verdict computed now.
    pub verdict: Verdict,
    /// The verdict the claims file expects.
    pub expected: Verdict,
    /// The rule's one-line reason.
    pub reason: String,
    /// Each check as it reads.
    pub checks: Vec<String>,
}

fn load_scenario(dir: &Path, name: &str) -> Result<Scenario, String> {
    let path = dir.join(format!("{name}.json"));
    rms_core::inputs::load_scenario(rms_core::inputs::Source::File(&path)).map_err(|e| e.to_string())
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map_or("—".to_string(), |t| format!("{t:.2}"))
}

fn measures_table(out: &mut String, names: &[String], runs: &BTreeMap<String, Measures>) {
    out.push_str(
        "| run | peak uncommanded | final uncommanded | peak uncommanded rate | overshoot | settling (s) | final rate error | final position error | θ̇ above the cut-off (RMS) | peak torque (N m) | peak demand (N m) | at torque limit (s) |\n",
    );
    out.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for name in names {
        let m = &runs[name];
        let _ = writeln!(
            out,
            "| {name} | {:.3e} | {:.3e} | {:.3e} | {:.1} % | {} | {:.2e} | {:.2e} | {:.2e} | {:.3} | {:.3} | {:.2} |",
            m.peak_uncommanded,
            m.final_uncommanded,
            m.peak_uncommanded_rate,
            100.0 * m.overshoot,
            fmt_opt(m.settling_time),
            m.final_rate_error,
            m.final_position_error,
            m.hf_theta_rate_rms,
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

/// Every scenario of a directory run to its end: the scenarios, their samples and measures.
struct Runs {
    names: Vec<String>,
    scenarios: BTreeMap<String, Scenario>,
    traces: BTreeMap<String, Vec<Telemetry>>,
    measures: BTreeMap<String, Measures>,
}

fn run_all(scenarios_dir: &Path) -> Result<Runs, String> {
    let mut names: Vec<String> = std::fs::read_dir(scenarios_dir)
        .map_err(|e| format!("cannot read {}: {e}", scenarios_dir.display()))?
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().to_string();
            name.strip_suffix(".json").filter(|n| n.starts_with("fig")).map(str::to_string)
        })
        .collect();
    names.sort_by_key(|n| n.trim_start_matches("fig").parse::<u32>().unwrap_or(u32::MAX));
    let mut runs = Runs {
        names: names.clone(),
        scenarios: BTreeMap::new(),
        traces: BTreeMap::new(),
        measures: BTreeMap::new(),
    };
    let progress = crate::progress(names.len() as u64, "runs");
    for name in &names {
        let sc = load_scenario(scenarios_dir, name)?;
        let samples = crate::simulate(Params::default(), &sc).map_err(|e| format!("{name}: {e}"))?;
        runs.measures.insert(name.clone(), measure(&sc, &Params::default(), &samples));
        runs.traces.insert(name.clone(), samples);
        runs.scenarios.insert(name.clone(), sc);
        progress.inc(1);
    }
    progress.finish_and_clear();
    Ok(runs)
}

fn parse_claims(text: &str) -> Result<Claims, String> {
    rms_core::json::from_str(text).map_err(|e| format!("invalid claims file: {e}"))
}

/// Every claim judged on the runs of `scenarios_dir`.
pub fn claims(scenarios_dir: &Path, claims_text: &str) -> Result<Vec<Judged>, String> {
    let claims = parse_claims(claims_text)?;
    let runs = run_all(scenarios_dir)?;
    let mut out = Vec::new();
    for g in &claims.groups {
        for c in &g.claims {
            let (verdict, reason, outcomes) = judge(c, &runs.measures, &claims.words)?;
            out.push(Judged {
                report: c.report.clone(),
                verdict,
                expected: c.expected,
                reason,
                checks: outcomes
                    .iter()
                    .map(|o| format!("{} {}", if o.holds { "✓" } else { "✗" }, o.text))
                    .collect(),
            });
        }
    }
    Ok(out)
}

/// Renders every scenario of `scenarios_dir` into `out_dir`, the pairs and the
/// configurations, and, if `report` is given, writes the report there.
pub fn figures(
    scenarios_dir: &Path,
    out_dir: &Path,
    report: Option<&Path>,
    claims_text: &str,
) -> Result<usize, String> {
    let claims = parse_claims(claims_text)?;
    std::fs::create_dir_all(out_dir).map_err(|e| format!("cannot create {}: {e}", out_dir.display()))?;
    let runs = run_all(scenarios_dir)?;
    for name in &runs.names {
        figures::run_figure(out_dir, &runs.scenarios[name], &runs.traces[name])?;
    }
    let mut count = runs.names.len();
    for group in &claims.groups {
        for [a, b] in &group.pairs {
            let get = |n: &String| {
                runs.scenarios
                    .get(n)
                    .zip(runs.traces.get(n))
                    .ok_or_else(|| format!("claims: no run `{n}` to pair"))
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
        let mut text = write_report(&claims, &runs.measures, &runs.scenarios, out_dir, report)?;
        let factor = claims
            .words
            .iter()
            .find(|w| w.word == "exhibits a high frequency oscillation")
            .map_or(2.0, |w| w.factor);
        link_friction_section(&mut text, &runs, factor)?;
        tuning_section(&mut text, &runs)?;
        std::fs::write(report, text).map_err(|e| format!("cannot write {}: {e}", report.display()))?;
    }
    Ok(count)
}
/// The tuner from Gain 2 on the loaded θ̇ step without and with the torque limit, as
/// `rmsim tune assets/scenarios/fig13.json assets/scenarios/fig14.json` runs it.
fn tuning_section(out: &mut String, runs: &Runs) -> Result<(), String> {
    let (Some(a), Some(b)) = (runs.scenarios.get("fig13"), runs.scenarios.get("fig14")) else {
        return Ok(());
    };
    let (bound, iterations, seed) = (0.5, 80, 1);
    let t = crate::tune::tune(
        &Params::default(),
        vec![a.clone(), b.clone()],
        rms_core::GainSet::Gain2.gains(),
        bound,
        iterations,
        seed,
    )?;
    let g = |x: &rms_core::Gains| {
        format!("{:.3}, {:.3}, {:.3}, {:.3}", x.kp_link, x.kv_link, x.kp_motor, x.kv_motor)
    };
    let _ = write!(
        out,
        "\n## Automatic tuning\n\n`rmsim tune assets/scenarios/fig13.json assets/scenarios/fig14.json` (Nelder–Mead on the \
         logarithms of the four gains, from Gain 2, seed {seed}, {iterations} iterations at most): the cost is, per \
         scenario, the peak uncommanded deviation and the final position error, each relative to Gain 2's, plus {} per \
         second at the torque limit beyond {bound} s. {} evaluations.\n\n\
         | gains (K_pℓ, K_vℓ, k_p, k_v) | cost |\n|---|---|\n| Gain 2: {} | {:.3} |\n| tuned: {} | {:.3} |\n\n\
         | run | peak uncommanded, Gain 2 → tuned | final position error, Gain 2 → tuned | at the torque limit (s), Gain 2 → tuned |\n|---|---|---|---|\n",
        crate::tune::LIMIT_PENALTY,
        t.path.len(),
        g(&t.start.gains),
        t.start.cost,
        g(&t.best.gains),
        t.best.cost
    );
    for o in &t.outcomes {
        let _ = writeln!(
            out,
            "| {} | {:.3e} → {:.3e} | {:.3e} → {:.3e} | {:.2} → {:.2} |",
            o.scenario, o.start.0, o.best.0, o.start.1, o.best.1, o.start.2, o.best.2
        );
    }
    out.push_str(
        "\nWhat the tuner finds is a local minimum of this cost from this start, not the best gains overall; with the \
         torque limit on (fig14) the time at the limit weighs most in it.\n",
    );
    Ok(())
}

/// Sub-steps of the finer discontinuous-friction runs of the link-friction section.
const FINE_SUBSTEPS: u32 = 64;

/// The unloaded runs again with the report's discontinuous link friction, at the default
/// sub-steps and at [`FINE_SUBSTEPS`], beside the sticking default: the high-frequency θ̇
/// measure and the transient.
fn link_friction_section(out: &mut String, runs: &Runs, oscillation_factor: f64) -> Result<(), String> {
    let unloaded: Vec<&String> = runs.names.iter().filter(|n| !runs.scenarios[*n].payload).collect();
    out.push_str(
        "## The report's link friction\n\nThe report's links have no stick logic (sec. 2.3: \"the friction function without \
         the logic is used for the links\"); ours stick by default. With `link_friction: discontinuous` (scenario field, \
         `--link-friction` in `rmsim run` and `compare`, the page's settings) the links get `T_of sgn(θ̇ℓ)` at every \
         Runge–Kutta stage, with no stick logic and no event location. A discontinuous right-hand side converges only \
         to first order, so those runs are shown at two step sizes. θ̇ HF is the RMS of θ̇ above the high-frequency cut-off (rad/s).\n\n\
         | run | θ̇ HF, sticking | θ̇ HF, discontinuous | θ̇ HF, discontinuous, 64 sub-steps | overshoot, sticking | overshoot, discontinuous | peak uncommanded, sticking | peak uncommanded, discontinuous |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    // θ̇ HF per run: sticking, discontinuous, discontinuous fine; the largest relative
    // difference of the transient measures between the frictions.
    let mut hf: BTreeMap<&str, [f64; 3]> = BTreeMap::new();
    let (mut overshoot_points, mut peak_relative): (f64, f64) = (0.0, 0.0);
    for name in unloaded {
        let mut sc = runs.scenarios[name].clone();
        sc.link_friction = rms_core::LinkFriction::Discontinuous;
        let mut fine = Params::default();
        fine.numerics.substeps = FINE_SUBSTEPS;
        fine.numerics.substeps_full = FINE_SUBSTEPS;
        let coarse_m = measure(&sc, &Params::default(), &crate::simulate(Params::default(), &sc)?);
        let fine_m = measure(&sc, &fine, &crate::simulate(fine.clone(), &sc)?);
        let m = &runs.measures[name];
        hf.insert(name, [m.hf_theta_rate_rms, coarse_m.hf_theta_rate_rms, fine_m.hf_theta_rate_rms]);
        overshoot_points = overshoot_points.max(100.0 * (m.overshoot - coarse_m.overshoot).abs());
        let (a, b) = (m.peak_uncommanded, coarse_m.peak_uncommanded);
        peak_relative = peak_relative.max((a - b).abs() / a.max(b).max(f64::MIN_POSITIVE));
        let _ = writeln!(
            out,
            "| {name} | {:.2e} | {:.2e} | {:.2e} | {:.1} % | {:.1} % | {:.3e} | {:.3e} |",
            m.hf_theta_rate_rms,
            coarse_m.hf_theta_rate_rms,
            fine_m.hf_theta_rate_rms,
            100.0 * m.overshoot,
            100.0 * coarse_m.overshoot,
            m.peak_uncommanded,
            coarse_m.peak_uncommanded
        );
    }
    let (Some(rms), Some(modified)) = (hf.get("fig36"), hf.get("fig37")) else { return Ok(()) };
    let ratios: Vec<f64> = (0..3).map(|k| modified[k] / rms[k]).collect();
    let oscillates = ratios[1].max(ratios[2]) > oscillation_factor;
    let _ = writeln!(
        out,
        "\nAbove {} Hz the modified controller's unloaded θ̇ ramp (fig37) has {:.2} times the θ̇ content of the RMS \
         controller's (fig36) with the discontinuous friction at the default step, {:.2} times at {FINE_SUBSTEPS} sub-steps, \
         and {:.2} times with the sticking links (converged). {} Between the two frictions the unloaded runs' overshoots \
         differ by at most {:.1} percentage points and their peak uncommanded deviations by at most {:.0} %.",
        rms_core::metrics::HF_CUTOFF,
        ratios[1],
        ratios[2],
        ratios[0],
        if oscillates {
            "The discontinuous friction makes it oscillate (beyond the factor of \"exhibits a high frequency oscillation\"): \
             the report's \"high frequency oscillation in θ̇\" is consistent with that friction's numerical oscillation."
        } else {
            "The discontinuous friction does not make it oscillate (within the factor of \
             \"exhibits a high frequency oscillation\"): the oscillation the report saw is not the numerical oscillation of \
             that friction as integrated here (classical Runge–Kutta, fixed steps); the report's own integrator, which it \
             does not name, remains a candidate."
        },
        overshoot_points,
        100.0 * peak_relative
    );
    Ok(())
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
    let mut tally: BTreeMap<&str, usize> = BTreeMap::new();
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
            let (verdict, reason, outcomes) = judge(claim, runs, &claims.words)?;
            *tally.entry(verdict.label()).or_insert(0) += 1;
            let lines: Vec<String> =
                outcomes.iter().map(|o| format!("{} {}", if o.holds { "✓" } else { "✗" }, o.text)).collect();
            let changed = if verdict == claim.expected {
                String::new()
            } else {
                format!(" (changed: the claims file expects {})", claim.expected.label().to_lowercase())
            };
            let _ = writeln!(
                body,
                "- The report: {}\n  **{}**{changed}: {reason}. {}",
                claim.report,
                verdict.label(),
                lines.join("; ")
            );
            if verdict != Verdict::Reproduced {
                let analysis = claim
                    .analysis
                    .as_deref()
                    .unwrap_or("No analysis recorded yet: this is a new discrepancy.");
                let _ = writeln!(body, "  Analysis: {analysis}");
            }
        }
        body.push('\n');
    }
    let _ = writeln!(
        out,
        "**Of {} claims: {} reproduced, {} partly reproduced, {} not reproduced.**\n",
        tally.values().sum::<usize>(),
        tally.get("Reproduced").unwrap_or(&0),
        tally.get("Partly reproduced").unwrap_or(&0),
        tally.get("Not reproduced").unwrap_or(&0)
    );
    out.push_str(
        "Verdicts follow one rule: a claim is *reproduced* when every check holds, *partly reproduced* when the \
         checks of some of the cases it names (a controller, an axis, a run) hold and those of others do not (the \
         verdict says which), *not reproduced* otherwise. A check compares one measure of a run with another run's, \
         a value or a parameter, times the factor of the report's word it stands for; two values both under the \
         measure's resolution, or two runs that both never settle, are a tie (\"less\" then holds). A claim that says \
         several things of one case (\"the uncommanded motion and steady state error\") holds for it only when all \
         hold. Final values are at the end of the run (40 s), after the command has ended in the step runs, where the \
         rate errors are zero for both controllers (a tie). The words and their factors, stated once:\n\n\
         | The report's word | Factor | Read as |\n|---|---|---|\n",
    );
    for w in &claims.words {
        let _ = writeln!(out, "| {} | {} | {} |", w.word, w.factor, w.meaning);
    }
    if let Some((first, rest)) = claims.changes.split_first() {
        let _ = writeln!(out, "\n{first}\n");
        for c in rest {
            let _ = writeln!(out, "- {c}");
        }
    }
    let _ = writeln!(
        out,
        "\n\"The stated measures\" (section 5) are all of: {}. The high-frequency measures are the RMS of θ̇ and of θ \
         above {} Hz (second-order Butterworth high-pass).\n",
        STATED_MEASURES.join(", "),
        rms_core::metrics::HF_CUTOFF
    );
    out.push_str(&body);
    Ok(out)
}
