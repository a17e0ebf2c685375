//! `rmsim figures --report FILE`: `docs/REPORT.md`, the report's figures beside ours.
//!
//! The report's claims, and the checks on our measures that decide whether each is
//! reproduced, are data: `assets/report_claims.json`. Verdicts are computed, never typed.

use rms_core::measures::Measure;
use rms_core::{Measures, Params, Scenario, Telemetry, measure};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// The claims file.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Claims {
    pub(crate) words: Vec<Word>,
    /// What each quality the report names covers: a claim whose words name one checks all
    /// of its measures.
    pub(crate) qualities: Vec<Quality>,
    /// What changed in the verdicts and why, newest first: printed under the tally.
    pub(crate) changes: Vec<String>,
    /// The report's caption of each run's figure, by run (`fig11` …), as its text prints
    /// it; a run without one (Fig. 30: its caption is missing from the text) shows its
    /// scenario's title, marked as ours.
    pub(crate) captions: BTreeMap<String, String>,
    /// Runs the report describes but does not show (e.g. the RMS controller with its gains
    /// raised): a scenario of the directory under changed parameters.
    #[serde(default)]
    pub(crate) variants: Vec<Variant>,
    pub(crate) diagrams: Vec<Diagram>,
    pub(crate) configurations: Vec<Configuration>,
    pub(crate) groups: Vec<Group>,
}

/// A scenario run under changed parameters, named as a run of its own.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Variant {
    /// The run's name, e.g. `fig11_rms_gains_x2`.
    pub(crate) name: String,
    /// The scenario it changes, e.g. `fig11`.
    pub(crate) scenario: String,
    /// Its title (figures and the report).
    pub(crate) title: String,
    /// The parameters that differ from the defaults, as in a parameter file.
    #[serde(default)]
    pub(crate) params: serde_json::Map<String, serde_json::Value>,
    /// Other gains for the modified controller, as in a scenario.
    #[serde(default)]
    pub(crate) gains: Option<rms_core::scenario::GainChoice>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Diagram {
    pub(crate) figure: u32,
    pub(crate) caption: String,
    pub(crate) code: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Configuration {
    pub(crate) figure: u32,
    pub(crate) caption: String,
    pub(crate) angles: [f64; 3],
    pub(crate) payload: bool,
    pub(crate) equation: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Group {
    pub(crate) title: String,
    pub(crate) runs: Vec<String>,
    pub(crate) pairs: Vec<[String; 2]>,
    pub(crate) claims: Vec<Claim>,
    /// The group's sentences without a claim of their own (a statement of the setup, a plan,
    /// an explanation whose outcome another claim checks), each with the reason.
    #[serde(default)]
    pub(crate) unchecked: Vec<Unchecked>,
}

/// A sentence of the report without a claim of its own, and why.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Unchecked {
    /// The report's words.
    pub(crate) report: String,
    /// Why it has none.
    pub(crate) reason: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Claim {
    /// The report's words.
    pub(crate) report: String,
    /// The verdict this claim had when the claims file was last reviewed: a test fails
    /// when the computed verdict differs, so that a change of verdict is always seen.
    pub(crate) expected: Verdict,
    pub(crate) checks: Vec<Check>,
    /// Why it is not (fully) reproduced and what would settle it (shown unless reproduced).
    #[serde(default)]
    pub(crate) analysis: Option<String>,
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
    pub(crate) fn label(self) -> &'static str {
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
pub(crate) struct Word {
    pub(crate) word: String,
    pub(crate) factor: f64,
    pub(crate) meaning: String,
}

/// A quality of a run the report names ("uncommanded motion", "steady state error"): the
/// measures it covers. A check may name it for all of them, and a claim whose words contain
/// one of its phrases must check, in each of its cases, all of its measures or none.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Quality {
    /// Its name as a check's `metric`, e.g. `uncommanded_motion`.
    pub(crate) quality: String,
    /// The report's words for it, lower case, as they appear in a claim's `report`.
    pub(crate) phrases: Vec<String>,
    /// The measures it covers.
    pub(crate) measures: Vec<String>,
}

/// `run.metric op factor × (of.metric | value | param)`, for one case of the claim.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Check {
    /// The case of the claim this check belongs to (a controller, an axis); default the run.
    #[serde(default)]
    pub(crate) case: Option<String>,
    pub(crate) run: String,
    /// A measure, or a quality of the claims file's `qualities` for each of its measures.
    pub(crate) metric: String,
    pub(crate) op: String,
    /// A word of the claims file's `words`, whose factor multiplies the right side.
    #[serde(default)]
    pub(crate) word: Option<String>,
    #[serde(default)]
    pub(crate) of: Option<String>,
    #[serde(default)]
    pub(crate) value: Option<f64>,
    /// A parameter's dotted path, e.g. `servo.t_f`, taken from the default parameter set.
    #[serde(default)]
    pub(crate) param: Option<String>,
    /// A comparative sentence ("even more striking", "even more pronounced"): the run's
    /// measure divided by this run's (the contrast between two controllers) …
    #[serde(default)]
    pub(crate) over: Option<String>,
    /// … against `of`'s divided by this one's (the contrast it is compared with).
    #[serde(default)]
    pub(crate) of_over: Option<String>,
}

/// The numbers of a named measure of a run, each with its uncommanded coordinate (empty for
/// a measure of the whole run) and its resolution. The uncommanded-motion measures give one
/// number per uncommanded coordinate, each in its own unit (rad for θ, m for x and y), so
/// that no comparison takes one maximum across units.
pub(crate) fn values(m: &Measures, name: &str) -> Result<Vec<(String, f64, f64)>, String> {
    let measure = Measure::named(name).ok_or_else(|| format!("claims: unknown metric `{name}`"))?;
    Ok(match measure.per_coordinate {
        Some(f) => m
            .uncommanded
            .iter()
            .map(|d| (d.coordinate.clone(), f(d).unwrap_or(f64::INFINITY), measure.resolution))
            .collect(),
        None => vec![(String::new(), (measure.value)(m).unwrap_or(f64::INFINITY), measure.resolution)],
    })
}

/// A number of the default parameter set by its dotted path.
pub(crate) fn param(path: &str) -> Result<f64, String> {
    let v = serde_json::to_value(Params::default()).map_err(|e| e.to_string())?;
    v.pointer(&format!("/{}", path.replace('.', "/")))
        .and_then(serde_json::Value::as_f64)
        .ok_or_else(|| format!("claims: no parameter `{path}`"))
}

/// One evaluated check: its case, whether it holds, and how it reads.
pub(crate) struct Outcome {
    pub(crate) case: String,
    pub(crate) holds: bool,
    pub(crate) text: String,
}

impl Check {
    /// The measures this check compares: its metric, or every measure of the quality it names.
    fn measures<'a>(&'a self, qualities: &'a [Quality]) -> Vec<&'a str> {
        match qualities.iter().find(|q| q.quality == self.metric) {
            Some(q) => q.measures.iter().map(String::as_str).collect(),
            None => vec![self.metric.as_str()],
        }
    }

    /// The case this check belongs to.
    fn case(&self) -> &str {
        self.case.as_deref().unwrap_or(&self.run)
    }

    fn evaluate(
        &self,
        runs: &BTreeMap<String, Measures>,
        words: &[Word],
        qualities: &[Quality],
    ) -> Result<Vec<Outcome>, String> {
        let get = |name: &str| runs.get(name).ok_or_else(|| format!("claims: no run `{name}`"));
        let (factor, word) = match &self.word {
            None => (1.0, String::new()),
            Some(w) => {
                let entry =
                    words.iter().find(|x| &x.word == w).ok_or_else(|| format!("claims: no word `{w}`"))?;
                (entry.factor, format!(" (\"{w}\")"))
            }
        };
        // One side's number for a coordinate: a run's, or a contrast (the ratio of two runs')
        // with whether its denominator is under the resolution (then it says nothing).
        let side = |run: &str, over: Option<&String>, name: &str, coordinate: &str| {
            let pick = |run: &str| -> Result<(f64, f64), String> {
                values(get(run)?, name)?
                    .into_iter()
                    .find(|(c, ..)| c == coordinate)
                    .map(|(_, v, r)| (v, r))
                    .ok_or_else(|| format!("claims: {run} has no uncommanded {coordinate}"))
            };
            let (v, resolution) = pick(run)?;
            match over {
                None => Ok::<_, String>((v, format!("{run} ({})", show(v)), false)),
                Some(o) => {
                    let (d, _) = pick(o)?;
                    // A contrast says nothing over a denominator under the resolution or with a
                    // side that never settles.
                    let void = d <= resolution || !v.is_finite() || !d.is_finite();
                    Ok((v / d, format!("{run}/{o} ({}/{} = {:.3})", show(v), show(d), v / d), void))
                }
            }
        };
        let ratio = self.over.is_some();
        if ratio != self.of_over.is_some() || (ratio && self.of.is_none()) {
            return Err("claims: a comparison of contrasts needs `over`, `of` and `of_over`".into());
        }
        let mut out = Vec::new();
        for name in self.measures(qualities) {
            let per_coordinate = Measure::named(name).is_some_and(|m| m.per_coordinate.is_some());
            if per_coordinate && self.of.is_none() {
                return Err(format!(
                    "claims: `{name}` is compared per coordinate (θ in rad, x and y in m): compare it with a run, \
                     not with one value for every unit"
                ));
            }
            for (coordinate, _, resolution) in values(get(&self.run)?, name)? {
                let (l, l_text, l_void) = side(&self.run, self.over.as_ref(), name, &coordinate)?;
                let (r, r_text, r_void) = match (&self.of, self.value, &self.param) {
                    (Some(of), None, None) => side(of, self.of_over.as_ref(), name, &coordinate)?,
                    (None, Some(v), None) => (v, format!("{v}"), false),
                    (None, None, Some(p)) => {
                        let v = param(p)?;
                        (v, format!("{p} ({v})"), false)
                    }
                    _ => return Err("claims: a check needs exactly one of `of`, `value` and `param`".into()),
                };
                // Contrasts compare as written: their resolution is that of their denominators.
                let (holds, tie_text) = if l_void || r_void {
                    (
                        false,
                        " (a contrast over a value under the resolution or one that never settles: a tie, which is no pass)",
                    )
                } else {
                    compare(l, &self.op, factor, r, if ratio { 0.0 } else { resolution })?
                };
                let of_what = if coordinate.is_empty() { String::new() } else { format!(" of {coordinate}") };
                let lhs = if ratio { l_text } else { format!("{} = {}", self.run, show(l)) };
                out.push(Outcome {
                    case: self.case().to_string(),
                    holds,
                    text: format!("{name}{of_what}: {lhs} {} {factor} × {r_text}{word}{tie_text}", self.op),
                });
            }
        }
        Ok(out)
    }
}

/// Whether `lhs op factor × rhs` holds (`op` is `<` or `>`), and the text that marks a tie:
/// two values (`lhs` and `rhs` themselves, before the factor) both under the measure's
/// `resolution`, or two runs that never settle, are a tie, and a comparison that cannot
/// tell its sides apart never holds.
pub(crate) fn compare(
    lhs: f64,
    op: &str,
    factor: f64,
    rhs: f64,
    resolution: f64,
) -> Result<(bool, &'static str), String> {
    let bound = factor * rhs;
    let strictly = match op {
        "<" => lhs < bound,
        ">" => lhs > bound,
        other => return Err(format!("claims: unknown comparison `{other}`")),
    };
    let tie = (lhs <= resolution && rhs <= resolution) || (lhs.is_infinite() && lhs == rhs);
    Ok(match (tie, lhs.is_infinite()) {
        (false, _) => (strictly, ""),
        (true, false) => (false, " (both under the resolution: a tie, which is no pass)"),
        (true, true) => (false, " (neither settles: a tie, which is no pass)"),
    })
}

/// A measure in short form (`∞` for a run that never settles).
pub(crate) fn show(v: f64) -> String {
    if v.is_infinite() { "∞ (never)".to_string() } else { format!("{v:.3e}") }
}

/// A claim's verdict by the rule, with a one-line reason, and its checks.
pub(crate) fn judge(
    claim: &Claim,
    runs: &BTreeMap<String, Measures>,
    claims: &Claims,
) -> Result<(Verdict, String, Vec<Outcome>), String> {
    let mut outcomes = Vec::new();
    for check in &claim.checks {
        outcomes.extend(check.evaluate(runs, &claims.words, &claims.qualities)?);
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

pub(crate) fn load_scenario(dir: &Path, name: &str) -> Result<Scenario, String> {
    let path = dir.join(format!("{name}.json"));
    rms_core::inputs::load_scenario(rms_core::inputs::Source::File(&path)).map_err(|e| e.to_string())
}

/// Every scenario of a directory run to its end: the scenarios, their samples and measures.
pub(crate) struct Runs {
    pub(crate) names: Vec<String>,
    pub(crate) scenarios: BTreeMap<String, Scenario>,
    pub(crate) traces: BTreeMap<String, Vec<Telemetry>>,
    pub(crate) measures: BTreeMap<String, Measures>,
    /// Each run's parameters (a claims variant's own, else the report's).
    pub(crate) params: BTreeMap<String, Params>,
}

pub(crate) fn run_all(scenarios_dir: &Path, variants: &[Variant]) -> Result<Runs, String> {
    let mut names: Vec<String> = std::fs::read_dir(scenarios_dir)
        .map_err(|e| format!("cannot read {}: {e}", scenarios_dir.display()))?
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().to_string();
            name.strip_suffix(".json").filter(|n| n.starts_with("fig")).map(str::to_string)
        })
        .collect();
    names.sort_by_key(|n| n.trim_start_matches("fig").parse::<u32>().unwrap_or(u32::MAX));
    let mut cases = Vec::new();
    for name in &names {
        cases.push((load_scenario(scenarios_dir, name)?, Params::default()));
    }
    for v in variants {
        let mut sc = load_scenario(scenarios_dir, &v.scenario)?;
        (sc.name, sc.title) = (v.name.clone(), v.title.clone());
        if let Some(g) = v.gains {
            sc.gains = g;
        }
        let text = serde_json::Value::Object(v.params.clone()).to_string();
        let params = rms_core::inputs::load_params(Some(rms_core::inputs::Source::Json(&text)))
            .map_err(|e| format!("claims: variant {}: {e}", v.name))?;
        cases.push((sc, params));
    }
    let mut runs = Runs {
        names: cases.iter().map(|(sc, _)| sc.name.clone()).collect(),
        scenarios: BTreeMap::new(),
        traces: BTreeMap::new(),
        measures: BTreeMap::new(),
        params: BTreeMap::new(),
    };
    let progress = crate::progress(cases.len() as u64, "runs");
    for (sc, params) in cases {
        let name = sc.name.clone();
        let samples = crate::simulate(params.clone(), &sc).map_err(|e| format!("{name}: {e}"))?;
        runs.measures.insert(name.clone(), measure(&sc, &params, &samples));
        runs.traces.insert(name.clone(), samples);
        runs.params.insert(name.clone(), params);
        runs.scenarios.insert(name, sc);
        progress.inc(1);
    }
    progress.finish_and_clear();
    Ok(runs)
}

pub(crate) fn parse_claims(text: &str) -> Result<Claims, String> {
    let claims: Claims = rms_core::json::from_str(text).map_err(|e| format!("invalid claims file: {e}"))?;
    match partial_qualities(&claims).as_slice() {
        [] => Ok(claims),
        found => Err(format!("invalid claims file: {}", found.join("; "))),
    }
}

/// The claims that check part of a quality their words name: for each, the case and the
/// measures of the quality it leaves out. A claim cannot pick the measures of "uncommanded
/// motion" that favour it.
pub(crate) fn partial_qualities(claims: &Claims) -> Vec<String> {
    let mut found = Vec::new();
    for claim in claims.groups.iter().flat_map(|g| &g.claims) {
        let words = claim.report.to_lowercase();
        for quality in &claims.qualities {
            let Some(phrase) = quality.phrases.iter().find(|p| words.contains(p.as_str())) else { continue };
            let mut cases: Vec<&str> = claim.checks.iter().map(Check::case).collect();
            cases.sort_unstable();
            cases.dedup();
            for case in cases {
                let checked: Vec<&str> = claim
                    .checks
                    .iter()
                    .filter(|c| c.case() == case)
                    .flat_map(|c| c.measures(&claims.qualities))
                    .collect();
                let (covered, left): (Vec<&String>, Vec<&String>) =
                    quality.measures.iter().partition(|m| checked.contains(&m.as_str()));
                if !covered.is_empty() && !left.is_empty() {
                    let left: Vec<&str> = left.iter().map(|m| m.as_str()).collect();
                    found.push(format!(
                        "the claim \"{}…\" names \"{phrase}\" and checks only part of it for {case} (without {})",
                        claim.report.chars().take(60).collect::<String>(),
                        left.join(", ")
                    ));
                }
            }
        }
    }
    found
}

/// Every claim judged on the runs of `scenarios_dir`.
pub fn claims(scenarios_dir: &Path, claims_text: &str) -> Result<Vec<Judged>, String> {
    let claims = parse_claims(claims_text)?;
    let runs = run_all(scenarios_dir, &claims.variants)?;
    let mut out = Vec::new();
    for g in &claims.groups {
        for c in &g.claims {
            let (verdict, reason, outcomes) = judge(c, &runs.measures, &claims)?;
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

/// Prints every claim's verdict; an error when any differs from the expected one.
pub(crate) fn judge_claims(scenarios: &Path, text: &str, json: bool) -> Result<(), String> {
    let judged = claims(scenarios, text)?;
    if json {
        out!("{}", serde_json::to_string_pretty(&judged).map_err(|e| e.to_string())?);
    } else {
        for j in &judged {
            let mark = if j.verdict == j.expected { "  " } else { "!!" };
            out!("{mark} {:?} (expected {:?}): {}\n     {}", j.verdict, j.expected, j.reason, j.report);
        }
    }
    let changed = judged.iter().filter(|j| j.verdict != j.expected).count();
    match changed {
        0 => Ok(()),
        n => Err(format!("{n} verdict(s) differ from the claims file's expected ones")),
    }
}

#[cfg(test)]
mod tests {
    use super::{compare, parse_claims};

    const CLAIMS: &str = include_str!("../assets/report_claims.json");

    #[test]
    fn the_claims_file_checks_every_quality_it_names_whole() {
        let claims = parse_claims(CLAIMS).unwrap();
        assert!(claims.qualities.iter().any(|q| q.quality == "uncommanded_motion" && q.measures.len() == 4));
    }

    #[test]
    fn a_claim_that_checks_part_of_a_quality_is_refused() {
        // Fig. 14's "uncommanded motion … much improved" on the peak deviation alone, leaving
        // out the uncommanded rates (the measures it fails on).
        let mut v: serde_json::Value = serde_json::from_str(CLAIMS).unwrap();
        let claim = v["groups"]
            .as_array_mut()
            .unwrap()
            .iter_mut()
            .flat_map(|g| g["claims"].as_array_mut().unwrap())
            .find(|c| c["report"].as_str().unwrap().contains("steady state error are much improved"))
            .unwrap();
        for check in claim["checks"].as_array_mut().unwrap() {
            if check["metric"] == "uncommanded_motion" {
                check["metric"] = "peak_uncommanded".into();
            }
        }
        let e = parse_claims(&v.to_string()).err().unwrap();
        assert!(
            e.contains("names \"uncommanded motion\" and checks only part of it for Gain 2, torque limit"),
            "{e}"
        );
        assert!(
            e.contains("without steady_uncommanded, peak_uncommanded_rate, steady_uncommanded_rate"),
            "{e}"
        );
    }

    #[test]
    fn a_tie_is_never_a_pass_either_way() {
        // Both rate errors zero (a step read after its command stopped): no side is better.
        for op in ["<", ">"] {
            let (holds, text) = compare(0.0, op, 0.5, 0.0, 1e-6).unwrap();
            assert!(!holds && text.contains("a tie"), "{op}");
            let (holds, text) = compare(4e-7, op, 1.0, 2e-7, 1e-6).unwrap();
            assert!(!holds && text.contains("a tie"), "{op} under the resolution");
        }
        let (holds, text) = compare(f64::INFINITY, "<", 1.0, f64::INFINITY, 0.00875).unwrap();
        assert!(!holds && text.contains("neither settles"));
        // The tie is of the two values, not of the scaled bound: 3e-8 against half of 1.2e-6
        // (above the resolution) is a comparison, and holds.
        assert_eq!(compare(3e-8, "<", 0.5, 1.2e-6, 1e-6).unwrap(), (true, ""));
    }

    #[test]
    fn distinct_values_compare_as_written() {
        assert_eq!(compare(1.0, "<", 1.0, 2.0, 1e-3).unwrap(), (true, ""));
        assert_eq!(compare(3.0, "<", 1.0, 2.0, 1e-3).unwrap(), (false, ""));
        assert_eq!(compare(3.0, ">", 0.5, 2.0, 1e-3).unwrap(), (true, ""));
        assert_eq!(compare(1.0, "<", 1.0, f64::INFINITY, 0.00875).unwrap(), (true, ""));
        assert!(compare(1.0, "<=", 1.0, 2.0, 1e-3).is_err());
    }
}
