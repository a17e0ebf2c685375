//! `rmsim`: the command-line driver of the simulator core.
//!
//! - `rmsim run SCENARIO.json --csv OUT.csv` writes one row per controller sample;
//! - `rmsim compare SCENARIO…` prints the report's section-5 measures of each run;
//! - `rmsim bench` prints steps per second and the multiple of real time;
//! - `rmsim soak` flies every controller for hours with random input;
//! - `rmsim claims` judges the report's claims on our runs;
//! - `rmsim sweep` maps a measure over two gains;
//! - `rmsim task` scores a flight of a training task (or flies its reference pilot).

use clap::{Parser, Subcommand};
use rms_core::inputs::{self, Source};
use rms_core::{Fidelity, Measures, Params, Scenario, Simulation, StopReason, Telemetry, csv};
use std::fs;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// `println!` that ends the program quietly (status 0) when its reader has gone, as in
/// `rmsim soak | head`, instead of panicking; another write error ends it with status 1.
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        if let Err(e) = writeln!(std::io::stdout(), $($arg)*) {
            if e.kind() == std::io::ErrorKind::BrokenPipe {
                std::process::exit(0);
            }
            eprintln!("rmsim: cannot write the output: {e}");
            std::process::exit(1);
        }
    }};
}

mod figures;
mod report;
mod soak;
mod sweep;
mod task;
mod tune;

#[derive(Parser)]
#[command(name = "rmsim", version, about = "Flexible-joint Shuttle RMS arm simulator (NASA-CR-188176)")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario and write its telemetry as CSV, one row per 8.75 ms sample.
    Run {
        /// Scenario file (JSON), e.g. assets/scenarios/fig13.json.
        scenario: PathBuf,
        /// Output CSV file.
        #[arg(long)]
        csv: PathBuf,
        /// Parameter file (JSON); missing fields keep the report's values.
        #[arg(long)]
        params: Option<PathBuf>,
        /// Link friction, overriding the scenario's: `sticking` or `discontinuous` (the
        /// report's friction function without stick logic).
        #[arg(long)]
        link_friction: Option<String>,
    },
    /// Print the report's section-5 measures for each scenario.
    Compare {
        /// Scenario files (JSON).
        #[arg(required = true)]
        scenarios: Vec<PathBuf>,
        /// Parameter file (JSON).
        #[arg(long)]
        params: Option<PathBuf>,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
        /// Link friction, overriding the scenarios': `sticking` or `discontinuous`.
        #[arg(long)]
        link_friction: Option<String>,
        /// Also write the measures as CSV: `run`, the measure columns of `sweep`, `stopped`.
        #[arg(long)]
        csv: Option<PathBuf>,
    },
    /// Sweep two of the modified controller's gains over a grid, every cell a full run of
    /// the scenario, on every core: the measures as CSV, and a heat map.
    Sweep {
        /// Scenario file (JSON) with the modified controller; the two gains not swept keep
        /// its values.
        scenario: PathBuf,
        /// Horizontal axis: `GAIN=LO:HI:N`, GAIN one of kp_link, kv_link, kp_motor, kv_motor.
        #[arg(long)]
        x: String,
        /// Vertical axis: `GAIN=LO:HI:N`.
        #[arg(long)]
        y: String,
        /// Space the x values logarithmically.
        #[arg(long)]
        log_x: bool,
        /// Space the y values logarithmically.
        #[arg(long)]
        log_y: bool,
        /// Output CSV: the two gains, the measures, `stopped`.
        #[arg(long)]
        csv: PathBuf,
        /// Heat map (PNG) of `--metric`.
        #[arg(long)]
        png: Option<PathBuf>,
        /// The measure of the heat map.
        #[arg(long, default_value = "peak_uncommanded")]
        metric: String,
        /// Parameter file (JSON).
        #[arg(long)]
        params: Option<PathBuf>,
    },
    /// Draw every scenario (PNG and SVG), the compared pairs and the configurations, and
    /// optionally write the report beside the report's claims.
    Figures {
        /// Output directory for the figures.
        #[arg(long)]
        out: PathBuf,
        /// Write the report (Markdown) to this file, with image links relative to it.
        #[arg(long)]
        report: Option<PathBuf>,
        /// Directory of the scenarios.
        #[arg(long, default_value = "assets/scenarios")]
        scenarios: PathBuf,
        /// The report's claims and their checks.
        #[arg(long, default_value = "assets/report_claims.json")]
        claims: PathBuf,
    },
    /// Fly every controller (RMS; modified with Gains 1, 2, 3) in both models for hours
    /// with random hand-controller input at full speed: reports divergence and resident
    /// memory.
    Soak {
        /// Simulated hours per run.
        #[arg(long, default_value_t = 10.0)]
        hours: f64,
        /// Seed of the random input.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Parameter file (JSON).
        #[arg(long)]
        params: Option<PathBuf>,
        /// Only the runs whose name contains this, e.g. `full` or `gain 2`.
        #[arg(long)]
        only: Option<String>,
    },
    /// Tune the modified controller's four gains automatically (Nelder–Mead on their
    /// logarithms): minimize each scenario's peak uncommanded deviation and final position
    /// error, relative to the starting gains', with a penalty for time at the torque limit
    /// beyond a bound.
    Tune {
        /// Scenario files (JSON) with the modified controller.
        #[arg(required = true)]
        scenarios: Vec<PathBuf>,
        /// Starting gain set: gain1, gain2 or gain3.
        #[arg(long, default_value = "gain2")]
        start: String,
        /// Seconds at the torque limit allowed per scenario before the penalty.
        #[arg(long, default_value_t = 0.5)]
        max_limit_time: f64,
        /// Nelder–Mead iterations at most.
        #[arg(long, default_value_t = 80)]
        iterations: u64,
        /// Seed of the initial simplex's orientation.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Parameter file (JSON).
        #[arg(long)]
        params: Option<PathBuf>,
        /// Print JSON (start, best, the whole path) instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Judge each of the report's claims on our runs: its verdict, the one the claims file
    /// expects, and why; fails when a verdict differs from the expected one.
    Claims {
        /// Directory of the scenarios.
        #[arg(long, default_value = "assets/scenarios")]
        scenarios: PathBuf,
        /// The report's claims and their checks.
        #[arg(long, default_value = "assets/report_claims.json")]
        claims: PathBuf,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Score a recorded flight of a training task (`assets/tasks/NAME.json`) as the page
    /// does, or fly the task's reference pilot and write its flight.
    Task {
        /// The task file.
        task: PathBuf,
        /// A flight of it (a replay file from the page, or a reference flight) to score.
        #[arg(long)]
        replay: Option<PathBuf>,
        /// Fly the reference pilot and write its flight here.
        #[arg(long)]
        reference: Option<PathBuf>,
        /// Print JSON: `name`, `state`, `elapsed_s`, `score`, `grade` and every measure.
        #[arg(long)]
        json: bool,
    },
    /// Measure simulation speed and accuracy on the 40 s loaded θ̇ step (Fig. 11), or on
    /// every scenario with `--all`, Simplified and Full.
    Bench {
        /// Repetitions per run (the best is reported).
        #[arg(long, default_value_t = 5)]
        repeat: u32,
        /// Every scenario of the directory, one line each, and the slowest per model.
        #[arg(long)]
        all: bool,
        /// Directory of the scenarios (with `--all`).
        #[arg(long, default_value = "assets/scenarios")]
        scenarios: PathBuf,
        /// Plant sub-steps per sample of the reference run the error is measured against.
        #[arg(long, default_value_t = 512)]
        reference: u32,
        /// Parameter file (JSON) for the measured runs; the reference takes the same with
        /// its sub-steps changed.
        #[arg(long)]
        params: Option<PathBuf>,
    },
}

fn read(path: &Path) -> Result<String, String> {
    inputs::read(path).map_err(|e| e.to_string())
}

fn load_params(path: Option<&Path>) -> Result<Params, String> {
    inputs::load_params(path.map(Source::File)).map_err(|e| e.to_string())
}

fn load_scenario(path: &Path) -> Result<Scenario, String> {
    inputs::load_scenario(Source::File(path)).map_err(|e| e.to_string())
}

/// A scenario file with the link friction overridden where `link_friction` names one.
fn load_scenario_with(path: &Path, link_friction: Option<&str>) -> Result<Scenario, String> {
    inputs::load_scenario_with(Source::File(path), link_friction).map_err(|e| e.to_string())
}

/// A progress bar of `len` steps on the terminal's standard error; hidden when that is not
/// a terminal (piped or redirected), so scripts and tests see nothing of it.
pub fn progress(len: u64, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    let template = format!("{{bar:40}} {{pos}}/{{len}} {what}, {{eta}} left");
    if let Ok(style) = indicatif::ProgressStyle::with_template(&template) {
        bar.set_style(style);
    }
    bar
}

/// Runs a scenario to its end, collecting every sample.
pub fn simulate(params: Params, scenario: &Scenario) -> Result<Vec<Telemetry>, String> {
    let mut sim = Simulation::new(params, scenario).map_err(|e| e.to_string())?;
    let expected = scenario.duration / sim.params().numerics.sample_period;
    let mut samples = Vec::with_capacity((expected as usize).min(1 << 20) + 2);
    sim.run_until(scenario.duration, |s| samples.push(*s)).map_err(|e| e.to_string())?;
    Ok(samples)
}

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
fn run(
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
    let (measures, stopped) = sweep::measured(&params, scenario)?;
    Ok(CompareRow { measures, stopped })
}

/// Prints the measures of each scenario; a run that stops is reported in its row and the
/// others go on; the exit status then says that some stopped.
fn compare(
    scenarios: &[PathBuf],
    params: Option<&Path>,
    json: bool,
    link_friction: Option<&str>,
    csv_out: Option<&Path>,
) -> Result<(), String> {
    let params = load_params(params)?;
    let mut rows = Vec::new();
    for path in scenarios {
        let scenario = load_scenario_with(path, link_friction)?;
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

/// One scenario in one model: its speed and its error against the fine-step reference.
struct BenchLine {
    name: String,
    fidelity: Fidelity,
    substeps: u32,
    samples: u64,
    seconds: f64,
    duration: f64,
    error: f64,
}

impl BenchLine {
    fn real_time(&self) -> f64 {
        self.duration / self.seconds
    }
}

/// The largest difference in link angles between two runs of the same scenario, in rad
/// (infinite where one run is shorter, that is, stopped early).
fn link_angle_error(a: &[Telemetry], b: &[Telemetry]) -> f64 {
    if a.len() != b.len() {
        return f64::INFINITY;
    }
    a.iter().zip(b).flat_map(|(x, y)| x.ql.iter().zip(&y.ql).map(|(p, q)| (p - q).abs())).fold(0.0, f64::max)
}

/// Times `scenario` in `fidelity` (best of `repeat`) and measures its link angles against
/// the same run at `reference` sub-steps per sample.
fn bench_one(
    params: &Params,
    scenario: &Scenario,
    fidelity: Fidelity,
    repeat: u32,
    reference: u32,
) -> Result<BenchLine, String> {
    let mut sc = scenario.clone();
    sc.fidelity = fidelity;
    let mut fine = params.clone();
    fine.numerics.substeps = reference;
    fine.numerics.substeps_full = reference;
    let (measured, fine) = std::thread::scope(|s| {
        let fine = s.spawn(|| simulate(fine, &sc));
        let measured = simulate(params.clone(), &sc);
        (measured, fine.join().unwrap_or_else(|_| Err("reference run panicked".into())))
    });
    let error = link_angle_error(&measured?, &fine?);
    let mut best = f64::INFINITY;
    let mut samples = 0;
    for _ in 0..repeat.max(1) {
        let mut sim = Simulation::new(params.clone(), &sc).map_err(|e| e.to_string())?;
        let start = Instant::now();
        sim.run_until(sc.duration, |_| {}).map_err(|e| e.to_string())?;
        best = best.min(start.elapsed().as_secs_f64());
        samples = sim.state().sample;
    }
    Ok(BenchLine {
        name: sc.name.clone(),
        fidelity,
        substeps: params.numerics.substeps_for(fidelity),
        samples,
        seconds: best,
        duration: sc.duration,
        error,
    })
}

fn print_bench_line(line: &BenchLine, reference: u32) {
    out!(
        "  {:<7} {:<10} {} sub-steps {:>9.0} samples/s {:>7.0}× real time; link angles within {:.1e} rad of {reference} sub-steps",
        line.name,
        format!("{:?}", line.fidelity),
        line.substeps,
        line.samples as f64 / line.seconds,
        line.real_time(),
        line.error
    );
}

fn bench(repeat: u32, all: bool, dir: &Path, reference: u32, params: Option<&Path>) -> Result<(), String> {
    let params = load_params(params)?;
    let scenarios = if all {
        let mut paths: Vec<PathBuf> = fs::read_dir(dir)
            .map_err(|e| format!("cannot read {}: {e}", dir.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .collect();
        paths.sort();
        paths.iter().map(|p| load_scenario(p)).collect::<Result<Vec<_>, _>>()?
    } else {
        vec![Scenario::from_json(include_str!("../assets/scenarios/fig11.json"))?]
    };
    out!(
        "{} scenario(s), one core, release build, best of {repeat}; error: the largest link-angle difference over the run",
        scenarios.len()
    );
    for fidelity in [Fidelity::Simplified, Fidelity::Full] {
        let mut lines = Vec::new();
        for sc in &scenarios {
            let line = bench_one(&params, sc, fidelity, repeat, reference)
                .map_err(|e| format!("{}: {e}", sc.name))?;
            print_bench_line(&line, reference);
            lines.push(line);
        }
        if lines.len() > 1 {
            let slowest = lines.iter().min_by(|a, b| a.real_time().total_cmp(&b.real_time()));
            let worst = lines.iter().max_by(|a, b| a.error.total_cmp(&b.error));
            if let (Some(slowest), Some(worst)) = (slowest, worst) {
                out!(
                    "  {fidelity:?}: slowest {} at {:.0}× real time; largest error {} at {:.1e} rad",
                    slowest.name,
                    slowest.real_time(),
                    worst.name,
                    worst.error
                );
            }
        }
    }
    Ok(())
}

/// Runs the tuner and prints what it found against the starting gains.
#[allow(clippy::too_many_arguments)]
fn run_tune(
    scenarios: &[PathBuf],
    start: &str,
    max_limit_time: f64,
    iterations: u64,
    seed: u64,
    params: Option<&Path>,
    json: bool,
) -> Result<(), String> {
    let params = load_params(params)?;
    let set: rms_core::GainSet = serde_json::from_value(serde_json::Value::String(start.to_string()))
        .map_err(|_| format!("--start `{start}`: one of gain1, gain2, gain3"))?;
    let scenarios = scenarios.iter().map(|p| load_scenario(p)).collect::<Result<Vec<_>, _>>()?;
    let tuned = tune::tune(&params, scenarios, set.gains(), max_limit_time, iterations, seed)?;
    if json {
        out!("{}", serde_json::to_string_pretty(&tuned).map_err(|e| e.to_string())?);
    } else {
        let g = |x: &rms_core::Gains| {
            format!(
                "kp_link {:.4}, kv_link {:.4}, kp_motor {:.4}, kv_motor {:.4}",
                x.kp_link, x.kv_link, x.kp_motor, x.kv_motor
            )
        };
        out!("tuned on {} ({} runs of each scenario)", tuned.scenarios.join(", "), tuned.path.len());
        out!("  start {}: cost {:.4}", g(&tuned.start.gains), tuned.start.cost);
        out!("  best  {}: cost {:.4}", g(&tuned.best.gains), tuned.best.cost);
        for o in &tuned.outcomes {
            out!(
                "  {}: peak uncommanded {:.3e} → {:.3e}, final position error {:.3e} → {:.3e}, at the torque limit {:.2} s → {:.2} s",
                o.scenario,
                o.start.0,
                o.best.0,
                o.start.1,
                o.best.1,
                o.start.2,
                o.best.2
            );
        }
    }
    Ok(())
}

/// Prints every claim's verdict; an error when any differs from the expected one.
fn judge_claims(scenarios: &Path, text: &str, json: bool) -> Result<(), String> {
    let judged = report::claims(scenarios, text)?;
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

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Run { scenario, csv, params, link_friction } => {
            run(scenario, csv, params.as_deref(), link_friction.as_deref())
        }
        Command::Compare { scenarios, params, json, link_friction, csv } => {
            compare(scenarios, params.as_deref(), *json, link_friction.as_deref(), csv.as_deref())
        }
        Command::Sweep { scenario, x, y, log_x, log_y, csv, png, metric, params } => (|| {
            sweep::sweep(sweep::Sweep {
                scenario: load_scenario(scenario)?,
                params: load_params(params.as_deref())?,
                x: sweep::GainAxis::parse(x, *log_x)?,
                y: sweep::GainAxis::parse(y, *log_y)?,
                metric: metric.clone(),
                csv,
                png: png.as_deref(),
            })
        })(),
        Command::Bench { repeat, all, scenarios, reference, params } => {
            bench(*repeat, *all, scenarios, *reference, params.as_deref())
        }
        Command::Tune { scenarios, start, max_limit_time, iterations, seed, params, json } => {
            run_tune(scenarios, start, *max_limit_time, *iterations, *seed, params.as_deref(), *json)
        }
        Command::Claims { scenarios, claims, json } => {
            read(claims).and_then(|text| judge_claims(scenarios, &text, *json))
        }
        Command::Task { task, replay, reference, json } => {
            task::task(task, replay.as_deref(), reference.as_deref(), *json)
        }
        Command::Soak { hours, seed, params, only } => {
            load_params(params.as_deref()).and_then(|p| soak::soak(&p, *hours, *seed, only.as_deref()))
        }
        Command::Figures { out, report, scenarios, claims } => read(claims).and_then(|text| {
            let n = report::figures(scenarios, out, report.as_deref(), &text)?;
            out!("{n} figures written to {}", out.display());
            Ok(())
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("rmsim: {e}");
            ExitCode::FAILURE
        }
    }
}
