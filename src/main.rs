//! `rmsim`: the command-line driver of the simulator core.
//!
//! - `rmsim run SCENARIO.json --csv OUT.csv` writes one row per controller sample;
//! - `rmsim compare SCENARIO…` prints the report's section-5 measures of each run;
//! - `rmsim bench` prints steps per second and the multiple of real time.

use clap::{Parser, Subcommand};
use rms_core::{Fidelity, Measures, Params, Scenario, Simulation, Telemetry, csv, measure};
use std::fs;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

mod figures;
mod report;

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
    fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))
}

fn load_params(path: Option<&Path>) -> Result<Params, String> {
    match path {
        None => Ok(Params::default()),
        Some(p) => Params::from_json(&read(p)?).map_err(|e| format!("{}: {e}", p.display())),
    }
}

fn load_scenario(path: &Path) -> Result<Scenario, String> {
    Scenario::from_json(&read(path)?).map_err(|e| format!("{}: {e}", path.display()))
}

/// Runs a scenario to its end, collecting every sample.
pub fn simulate(params: Params, scenario: &Scenario) -> Result<Vec<Telemetry>, String> {
    let mut sim = Simulation::new(params, scenario).map_err(|e| e.to_string())?;
    let mut samples = Vec::with_capacity((scenario.duration / 0.00875) as usize + 2);
    sim.run_until(scenario.duration, |s| samples.push(*s)).map_err(|e| e.to_string())?;
    Ok(samples)
}

fn run(scenario: &Path, out: &Path, params: Option<&Path>) -> Result<(), String> {
    let params = load_params(params)?;
    let scenario = load_scenario(scenario)?;
    let mut sim = Simulation::new(params, &scenario).map_err(|e| e.to_string())?;
    let file = fs::File::create(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let mut w = BufWriter::new(file);
    let io = |e: std::io::Error| format!("cannot write {}: {e}", out.display());
    writeln!(w, "{}", csv::HEADER).map_err(io)?;
    let mut result = Ok(());
    let stopped = sim.run_until(scenario.duration, |s| {
        if result.is_ok() {
            result = writeln!(w, "{}", csv::row(s)).map_err(io);
        }
    });
    result?;
    w.flush().map_err(io)?;
    stopped.map_err(|e| e.to_string())
}

fn print_table(all: &[Measures]) {
    println!(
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
    for m in all {
        let final_unc = m.uncommanded.iter().map(|d| d.last).fold(0.0, f64::max);
        let settle = m.settling_time.map_or("-".to_string(), |t| format!("{t:.2}"));
        println!(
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
            println!(
                "         {:<7} peak {:>11.4e}  final {:>11.4e}  peak rate {:>11.4e}",
                d.coordinate, d.peak, d.last, d.peak_rate
            );
        }
    }
}

fn compare(scenarios: &[PathBuf], params: Option<&Path>, json: bool) -> Result<(), String> {
    let params = load_params(params)?;
    let mut all = Vec::new();
    for path in scenarios {
        let scenario = load_scenario(path)?;
        let samples = simulate(params.clone(), &scenario).map_err(|e| format!("{}: {e}", path.display()))?;
        all.push(measure(&scenario, &samples));
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&all).map_err(|e| e.to_string())?);
    } else {
        print_table(&all);
    }
    Ok(())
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
    println!(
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
    println!(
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
                println!(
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

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Run { scenario, csv, params } => run(scenario, csv, params.as_deref()),
        Command::Compare { scenarios, params, json } => compare(scenarios, params.as_deref(), *json),
        Command::Bench { repeat, all, scenarios, reference, params } => {
            bench(*repeat, *all, scenarios, *reference, params.as_deref())
        }
        Command::Figures { out, report, scenarios, claims } => read(claims).and_then(|text| {
            let n = report::figures(scenarios, out, report.as_deref(), &text)?;
            println!("{n} figures written to {}", out.display());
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
