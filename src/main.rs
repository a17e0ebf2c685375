//! `rmsim`: the command-line driver of the simulator core.
//!
//! - `rmsim run SCENARIO.json --csv OUT.csv` writes one row per controller sample;
//! - `rmsim compare SCENARIO…` prints the report's section-5 measures of each run;
//! - `rmsim bench` prints steps per second and the multiple of real time;
//! - `rmsim soak` flies every controller for hours with random input;
//! - `rmsim claims` judges the report's claims on our runs;
//! - `rmsim sweep` maps a measure over two gains, `rmsim robust` over two errors of the
//!   controller's model;
//! - `rmsim task` scores a flight of a training task (or flies its reference pilot).

use clap::{Parser, Subcommand};
use rms_core::inputs::{self, Source};
use rms_core::{Params, Scenario, Simulation, Telemetry};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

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

mod bench;
mod claims;
mod compare;
mod figures;
mod linearize;
mod report;
mod run;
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

/// The options of `rmsim sweep` and `rmsim robust`.
#[derive(clap::Args)]
struct SweepArgs {
    /// Scenario file (JSON) with the modified controller; what is not swept keeps its
    /// values (and the parameters').
    scenario: PathBuf,
    /// Horizontal axis: `NAME=LO:HI:N`, NAME a gain (kp_link, kv_link, kp_motor, kv_motor)
    /// or a factor of the controller's model (mass, spring, backlash, link_friction,
    /// motor_friction).
    #[arg(long)]
    x: String,
    /// Vertical axis: `NAME=LO:HI:N`.
    #[arg(long)]
    y: String,
    /// Space the x values logarithmically.
    #[arg(long)]
    log_x: bool,
    /// Space the y values logarithmically.
    #[arg(long)]
    log_y: bool,
    /// Output CSV: the two axes' values, the measures, `stopped`.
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
    /// The command governor in every cell, overriding the scenario's: `off` or `on`.
    #[arg(long)]
    governor: Option<String>,
    /// The link states the modified controller reads in every cell, overriding the
    /// scenario's: `measured` or `observed` (the link-state observer's estimates).
    #[arg(long)]
    link_states: Option<String>,
}

/// Where `rmsim linearize` and `rmsim poles` take the model.
#[derive(clap::Args)]
struct LinearArgs {
    /// Scenario file (JSON).
    scenario: PathBuf,
    /// Simulated time in s at which the run is frozen: the state at the first sample at or
    /// after it, before that sample's own events (at 0: before the scenario's command).
    #[arg(long)]
    at: f64,
    /// Parameter file (JSON).
    #[arg(long)]
    params: Option<PathBuf>,
    /// Take the gear spring on its engaged branch (stiffness K_G) instead of its tangent at
    /// the present deflection (zero at rest).
    #[arg(long)]
    engaged: bool,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// Where `rmsim bode` takes the model, and what it writes.
#[derive(clap::Args)]
struct BodeArgs {
    #[command(flatten)]
    at: LinearArgs,
    /// Output CSV: `f_hz`, then each axis's magnitude (dB) and phase (degrees).
    #[arg(long)]
    csv: PathBuf,
    /// Bode plot (PNG).
    #[arg(long)]
    png: Option<PathBuf>,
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
        /// The command governor, overriding the scenario's: `off` or `on` (scales the
        /// commanded rates down ahead of torque saturation).
        #[arg(long)]
        governor: Option<String>,
        /// The link states the modified controller reads, overriding the scenario's: `measured` or
        /// `observed` (the link-state observer's estimates from the motor measurements).
        #[arg(long)]
        link_states: Option<String>,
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
        /// The command governor, overriding the scenarios': `off` or `on`.
        #[arg(long)]
        governor: Option<String>,
        /// The link states the modified controller reads, overriding the scenarios': `measured` or
        /// `observed` (the link-state observer's estimates from the motor measurements).
        #[arg(long)]
        link_states: Option<String>,
        /// Also write the measures as CSV: `run`, the measure columns of `sweep`, `stopped`.
        #[arg(long)]
        csv: Option<PathBuf>,
    },
    /// Sweep two of the modified controller's gains (or its model's factors) over a grid,
    /// every cell a full run of the scenario, on every core: the measures as CSV, and a
    /// heat map.
    Sweep(SweepArgs),
    /// Map the modified controller's robustness to errors in its model of the plant: two
    /// of its model's factors (`mass`, `spring`, `backlash`, `link_friction`,
    /// `motor_friction`: the controller's value over the plant's) over a grid, as `sweep`
    /// runs it, with the runs that diverge and those at the torque limit marked.
    Robust(SweepArgs),
    /// The sampled closed loop linearized at a time of a scenario's run, frozen there: the
    /// matrices `A`, `B`, `C`, `D` (`--json`), the states' names and the rules' choices.
    Linearize(LinearArgs),
    /// The closed-loop poles at a time of a scenario's run: `z`, and the frequency and
    /// damping of the continuous pole each samples.
    Poles(LinearArgs),
    /// Each joint's loop broken at its held digital output (the other two closed): gain
    /// and phase margins with their crossover frequencies.
    Margins(LinearArgs),
    /// The tachometer filters `H`, `H1`, `H2` (as simulated) against positive realness,
    /// `Re H(jω) ≥ 0`: where each fails; with a scenario, also the plant's motor ports at a
    /// time of its run (torque and held voltage to motor rate, continuous and sampled).
    Passivity {
        /// Scenario file (JSON) whose plant is checked at `--at`.
        scenario: Option<PathBuf>,
        /// Simulated time in s at which the run is frozen (as `rmsim linearize`; 0 when
        /// not given).
        #[arg(long, requires = "scenario")]
        at: Option<f64>,
        /// Take the gear spring on its engaged branch (stiffness K_G).
        #[arg(long, requires = "scenario")]
        engaged: bool,
        /// Parameter file (JSON).
        #[arg(long)]
        params: Option<PathBuf>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// The frequency response of the linearized closed loop (as `rmsim linearize`) from
    /// each commanded end-effector rate to the arm's: CSV and a Bode plot.
    Bode(BodeArgs),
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
        /// The command governor in every run, overriding the scenarios': `off` or `on`.
        #[arg(long)]
        governor: Option<String>,
        /// The link states the modified controller reads, overriding the scenarios': `measured` or
        /// `observed` (the link-state observer's estimates from the motor measurements).
        #[arg(long)]
        link_states: Option<String>,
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
        /// Parameter file (JSON) for the measured runs (the adaptive scheme takes its
        /// `numerics.tolerance`, the fixed one its sub-steps; `numerics.scheme` is
        /// `--scheme`'s); the reference takes the same
        /// with its sub-steps changed.
        #[arg(long)]
        params: Option<PathBuf>,
        /// Print one JSON object per run and model: `name`, `model`, `speed_x`,
        /// `fixed_speed_x`, `speedup`, `error_rad`, `fixed_error_rad`,
        /// `steps_per_sample_mean`, `steps_per_sample_max`, `samples_per_s`.
        #[arg(long)]
        json: bool,
        /// The scheme timed against the fixed one: `exponential` (exponential Runge–Kutta
        /// steps, the motors integrated exactly) or `adaptive` (error-controlled
        /// Dormand–Prince steps).
        #[arg(long, default_value = "exponential")]
        scheme: String,
        /// Instead: the page's sweep (`--cells` × `--cells` runs of Fig. 13, `kp_motor`
        /// 0.5–8 across and `kp_link` 0.5–10 up, under the scheme of `--params`: the
        /// exponential one by default, as in the page) on one thread and then on two, and the speed-up
        /// of two (with `--json`: `sweep`, `scheme`, `cells_per_axis`, `runs`,
        /// `one_thread_s`, `two_threads_s`, `one_thread_speed_x`, `two_threads_speed_x`,
        /// `one_thread_runs_per_s`, `two_threads_runs_per_s`, `scaling`).
        #[arg(long, conflicts_with_all = ["all", "scenarios", "reference", "repeat", "scheme"])]
        sweep: bool,
        /// Values per axis of `--sweep`, 2 to 64.
        #[arg(long, default_value_t = 32, requires = "sweep", value_parser = clap::value_parser!(u64).range(2..=64))]
        cells: u64,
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

/// A scenario file with the overrides of the command line applied.
fn load_scenario_with(path: &Path, overrides: &inputs::Overrides<'_>) -> Result<Scenario, String> {
    inputs::load_scenario_with(Source::File(path), overrides).map_err(|e| e.to_string())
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

/// `rmsim sweep`, and `rmsim robust` (`robust`: both axes must be model factors).
fn sweep_command(a: &SweepArgs, robust: bool) -> Result<(), String> {
    let overrides = inputs::Overrides {
        governor: a.governor.as_deref(),
        link_states: a.link_states.as_deref(),
        ..Default::default()
    };
    let x = sweep::GainAxis::parse(&a.x, a.log_x).map_err(|e| e.to_string())?;
    let y = sweep::GainAxis::parse(&a.y, a.log_y).map_err(|e| e.to_string())?;
    if robust {
        for (flag, axis) in [("--x", &x), ("--y", &y)] {
            if !axis.is_factor() {
                return Err(format!(
                    "{flag} `{}`: robust varies the controller's model (mass, spring, backlash, link_friction, \
                     motor_friction); a gain is swept by rmsim sweep",
                    axis.gain
                ));
            }
        }
    }
    sweep::sweep(sweep::Sweep {
        scenario: load_scenario_with(&a.scenario, &overrides)?,
        params: load_params(a.params.as_deref())?,
        x,
        y,
        metric: a.metric.clone(),
        csv: &a.csv,
        png: a.png.as_deref(),
    })
    .map(|_| ())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Run { scenario, csv, params, link_friction, governor, link_states } => {
            let overrides = inputs::Overrides {
                link_friction: link_friction.as_deref(),
                governor: governor.as_deref(),
                link_states: link_states.as_deref(),
            };
            run::run(scenario, csv, params.as_deref(), &overrides)
        }
        Command::Compare { scenarios, params, json, link_friction, governor, link_states, csv } => {
            let overrides = inputs::Overrides {
                link_friction: link_friction.as_deref(),
                governor: governor.as_deref(),
                link_states: link_states.as_deref(),
            };
            compare::compare(scenarios, params.as_deref(), *json, &overrides, csv.as_deref())
        }
        Command::Sweep(a) => sweep_command(a, false),
        Command::Linearize(a) => linearize::linearize(a),
        Command::Poles(a) => linearize::poles(a),
        Command::Margins(a) => linearize::margins(a),
        Command::Bode(a) => linearize::bode(a),
        Command::Passivity { scenario, at, engaged, params, json } => {
            let at = scenario.as_ref().map(|scenario| LinearArgs {
                scenario: scenario.clone(),
                at: at.unwrap_or(0.0),
                params: params.clone(),
                engaged: *engaged,
                json: *json,
            });
            linearize::passivity(params.as_deref(), at.as_ref(), *json)
        }
        Command::Robust(a) => sweep_command(a, true),
        Command::Bench { sweep: true, cells, params, json, .. } => {
            bench::bench_sweep(*cells as usize, params.as_deref(), *json)
        }
        Command::Bench { repeat, all, scenarios, reference, params, json, scheme, .. } => {
            bench::bench(*repeat, *all, scenarios, *reference, params.as_deref(), *json, scheme)
        }
        Command::Tune {
            scenarios,
            start,
            max_limit_time,
            iterations,
            seed,
            params,
            json,
            governor,
            link_states,
        } => {
            let overrides = inputs::Overrides {
                governor: governor.as_deref(),
                link_states: link_states.as_deref(),
                ..Default::default()
            };
            let budget = (*max_limit_time, *iterations, *seed);
            tune::run_tune(scenarios, start, budget, params.as_deref(), *json, &overrides)
        }
        Command::Claims { scenarios, claims, json } => {
            read(claims).and_then(|text| claims::judge_claims(scenarios, &text, *json))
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
