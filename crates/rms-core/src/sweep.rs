//! A grid over two of the modified controller's four gains, or of the factors of its model
//! of the plant ([`crate::params::ControllerModel`], the report's "Robustness Analysis"),
//! or one of each: every cell a full run of the scenario with those values, measured by
//! the section-5 measures ([`crate::metrics`]).
//! The CLI's `rmsim sweep` runs the cells on every core, the page on a pool of workers,
//! the Python package on Ray; each cell is the same run with the same digits everywhere.

use crate::scenario::GainChoice;
use crate::{
    ControllerKind, Gains, Invalid, Measurer, Measures, OutOfRange, ParamError, Params, Scenario, SimError,
    Simulation, StopReason,
};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

pub use crate::measures::MEASURE_COLUMNS;
use crate::measures::Measure;

/// The four gains' names, in [`Gains`]' order.
pub const GAIN_NAMES: [&str; 4] = ["kp_link", "kv_link", "kp_motor", "kv_motor"];

/// Every name a sweep axis takes: the four gains, then the controller-model factors
/// ([`crate::params::MODEL_FACTORS`]).
pub const AXIS_NAMES: [&str; 9] = [
    "kp_link",
    "kv_link",
    "kp_motor",
    "kv_motor",
    "mass",
    "spring",
    "backlash",
    "link_friction",
    "motor_friction",
];

/// Whether the axis name `name` is a factor of the controller's model (else a gain).
pub fn is_factor(name: &str) -> bool {
    crate::params::MODEL_FACTORS.contains(&name)
}

/// The range of an axis' values: a gain's `[0, Gains::MAX]`, a model factor's
/// [`crate::params::MODEL_FACTOR_RANGE`]; `None` for an unknown name.
fn axis_range(name: &str) -> Option<crate::Range> {
    if is_factor(name) {
        let (lo, hi) = crate::params::MODEL_FACTOR_RANGE;
        Some(crate::Range::new(lo, hi, ""))
    } else {
        gain_of(&Gains::default(), name).map(|_| crate::Range::new(0.0, Gains::MAX, ""))
    }
}

/// A measure by its name (any of [`crate::measures::MEASURES`], the sweep's columns among
/// them); `None` for a run that never settles or an unknown name.
pub fn measure_value(m: &Measures, name: &str) -> Option<f64> {
    Measure::named(name).and_then(|measure| (measure.value)(m))
}

/// The measure columns of one run, then `stopped` (the reason, or empty), as CSV fields:
/// numbers in the shortest form that reads back to the same bits, an empty field for a run
/// that never settles.
pub fn measure_fields(m: &Measures, stopped: Option<&StopReason>) -> String {
    let mut out = String::new();
    for name in MEASURE_COLUMNS {
        if let Some(v) = measure_value(m, name) {
            let _ = write!(out, "{v}");
        }
        out.push(',');
    }
    if let Some(reason) = stopped {
        out.push('"');
        out.push_str(&reason.to_string().replace('"', "'"));
        out.push('"');
    }
    out
}

/// The value of the gain named `name` (one of [`GAIN_NAMES`]).
pub fn gain_of(g: &Gains, name: &str) -> Option<f64> {
    Some(match name {
        "kp_link" => g.kp_link,
        "kv_link" => g.kv_link,
        "kp_motor" => g.kp_motor,
        "kv_motor" => g.kv_motor,
        _ => return None,
    })
}

/// Sets the gain named `name`; an unknown name changes nothing and returns `false`.
pub fn set_gain(g: &mut Gains, name: &str, v: f64) -> bool {
    match name {
        "kp_link" => g.kp_link = v,
        "kv_link" => g.kv_link = v,
        "kp_motor" => g.kp_motor = v,
        "kv_motor" => g.kv_motor = v,
        _ => return false,
    }
    true
}

/// A sweep the core refuses: an axis, a grid or its inputs.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// Not one of the four gains or the model factors.
    #[error(
        "`{gain}`: a gain ({}) or a factor of the controller's model ({})",
        GAIN_NAMES.join(", "),
        crate::params::MODEL_FACTORS.join(", ")
    )]
    UnknownGain {
        /// The name given.
        gain: String,
    },
    /// An axis end outside the gains' (or the factors') range.
    #[error(transparent)]
    End(OutOfRange),
    /// An axis whose ends or count do not make a grid.
    #[error("{gain}: need LO < HI and N in [1, {MAX_AXIS}] (LO = HI with N = 1)")]
    Axis {
        /// The axis' gain.
        gain: String,
    },
    /// A logarithmic axis that starts at zero.
    #[error("{gain}: a logarithmic axis needs LO > 0")]
    LogAxis {
        /// The axis' gain.
        gain: String,
    },
    /// Text that is not `NAME=LO:HI:N`.
    #[error(
        "`{text}`: expected NAME=LO:HI:N, NAME a gain (kp_link, kv_link, kp_motor, kv_motor) or a factor of the \
         controller's model (mass, spring, backlash, link_friction, motor_friction)"
    )]
    Syntax {
        /// The text given.
        text: String,
    },
    /// `NAME=LO:HI:N` read, and not a valid axis.
    #[error("`{text}`: {error}")]
    Given {
        /// The text given.
        text: String,
        /// What is wrong with the axis.
        error: Box<SweepError>,
    },
    /// A scenario not of the modified controller.
    #[error(
        "{scenario}: the sweep varies the modified controller's gains and model, and this scenario uses the {controller:?} controller"
    )]
    NotModified {
        /// The scenario's name.
        scenario: String,
        /// Its controller.
        controller: ControllerKind,
    },
    /// Both axes on one gain or factor.
    #[error("x and y sweep the same `{gain}`")]
    SameGain {
        /// The gain.
        gain: String,
    },
    /// An axis (from JSON) whose values are not the spacing its ends and count give.
    #[error("{gain}: the values are not evenly spaced from LO to HI")]
    Uneven {
        /// The axis' gain.
        gain: String,
    },
    /// A bad parameter set.
    #[error(transparent)]
    Params(#[from] ParamError),
    /// A bad scenario.
    #[error(transparent)]
    Scenario(#[from] Invalid),
}

impl SweepError {
    /// The message as `rmsim sweep` and the Python package say it, where the axes are
    /// `--x` and `--y`.
    pub fn flagged(&self) -> String {
        match self {
            SweepError::SameGain { gain } => format!("--x and --y sweep the same `{gain}`"),
            other => other.to_string(),
        }
    }
}

/// One axis of the grid: a gain or a factor of the controller's model, its range and
/// spacing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainAxis {
    /// One of [`AXIS_NAMES`]: a gain (`kp_link`, `kv_link`, `kp_motor`, `kv_motor`) or a
    /// model factor (`mass`, `spring`, `backlash`, `link_friction`, `motor_friction`).
    pub gain: String,
    /// The values swept, in order (a gain's in its unit, see [`Gains`]; a factor's
    /// dimensionless: the controller's value over the plant's).
    pub values: Vec<f64>,
    /// Logarithmic spacing.
    pub log: bool,
}

/// Largest number of values on one axis.
pub const MAX_AXIS: usize = 64;

impl GainAxis {
    /// `n` values of `gain` (a gain or a model factor) from `lo` to `hi`, linearly or
    /// logarithmically spaced, checked: a known name, both ends in its range (a gain's or a
    /// factor's), `lo < hi` (or equal with `n` = 1), `n` in `[1, 64]`, `lo > 0` on a
    /// logarithmic axis.
    pub fn new(gain: &str, lo: f64, hi: f64, n: usize, log: bool) -> Result<Self, SweepError> {
        let Some(range) = axis_range(gain) else {
            return Err(SweepError::UnknownGain { gain: gain.to_string() });
        };
        range.check(format!("{gain} low end"), lo).map_err(SweepError::End)?;
        range.check(format!("{gain} high end"), hi).map_err(SweepError::End)?;
        if !(1..=MAX_AXIS).contains(&n) || hi < lo || (n > 1 && hi == lo) {
            return Err(SweepError::Axis { gain: gain.to_string() });
        }
        if log && lo <= 0.0 {
            return Err(SweepError::LogAxis { gain: gain.to_string() });
        }
        let values = (0..n)
            .map(|i| {
                let f = if n == 1 { 0.0 } else { i as f64 / (n - 1) as f64 };
                if log { lo * crate::math::pow(hi / lo, f) } else { lo + (hi - lo) * f }
            })
            .collect();
        Ok(Self { gain: gain.to_string(), values, log })
    }

    /// Whether the axis varies a factor of the controller's model (else a gain).
    pub fn is_factor(&self) -> bool {
        is_factor(&self.gain)
    }

    /// Parses `NAME=LO:HI:N` (the CLI's form).
    pub fn parse(text: &str, log: bool) -> Result<Self, SweepError> {
        let bad = || SweepError::Syntax { text: text.to_string() };
        let (gain, range) = text.split_once('=').ok_or_else(bad)?;
        let parts: Vec<&str> = range.split(':').collect();
        let [lo, hi, n] = parts.as_slice() else { return Err(bad()) };
        let lo: f64 = lo.parse().map_err(|_| bad())?;
        let hi: f64 = hi.parse().map_err(|_| bad())?;
        let n: usize = n.parse().map_err(|_| bad())?;
        if axis_range(gain).is_none() {
            return Err(bad());
        }
        Self::new(gain, lo, hi, n, log)
            .map_err(|error| SweepError::Given { text: text.to_string(), error: Box::new(error) })
    }
}

/// One cell's result: its two axis values, the measures of its run, and why it stopped,
/// if it did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// The x axis' value.
    pub x: f64,
    /// The y axis' value.
    pub y: f64,
    /// The run's measures (up to the stop, for a stopped run).
    pub measures: Measures,
    /// Why the run stopped, if it did.
    pub stopped: Option<StopReason>,
}

/// Runs `scenario` under `params` to its duration and measures it sample by sample (as
/// `rmsim compare` does).
pub fn measured(params: &Params, scenario: &Scenario) -> Result<(Measures, Option<StopReason>), SimError> {
    let mut m = Measurer::new(scenario, params);
    let mut sim = Simulation::new(params.clone(), scenario)?;
    let stopped = sim.run_until(scenario.duration, |s| m.push(s)).err();
    Ok((m.finish(), stopped))
}

/// A sweep: the scenario, its parameters and the two axes. Cells are numbered row by row,
/// `k = j · nx + i` for x value `i` and y value `j`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grid {
    /// The scenario, with the modified controller.
    pub scenario: Scenario,
    /// The parameters.
    pub params: Params,
    /// The horizontal axis.
    pub x: GainAxis,
    /// The vertical axis.
    pub y: GainAxis,
}

impl Cell {
    /// The cell's row of `rmsim sweep`'s CSV (without newline): its two axis values, the
    /// measures of [`MEASURE_COLUMNS`], `stopped`.
    pub fn csv_row(&self) -> String {
        format!("{},{},{}", self.x, self.y, measure_fields(&self.measures, self.stopped.as_ref()))
    }
}

impl Grid {
    /// The header of `rmsim sweep`'s CSV (without newline): the two axes' names, the
    /// measures of [`MEASURE_COLUMNS`], `stopped`.
    pub fn csv_header(&self) -> String {
        format!("{},{},{},stopped", self.x.gain, self.y.gain, MEASURE_COLUMNS.join(","))
    }

    /// A grid, checked: the modified controller, two different axes, valid inputs.
    pub fn new(scenario: Scenario, params: Params, x: GainAxis, y: GainAxis) -> Result<Self, SweepError> {
        let grid = Self { scenario, params, x, y };
        grid.validate()?;
        Ok(grid)
    }

    /// Checks what [`Grid::new`] checks (for a grid that came as JSON).
    pub fn validate(&self) -> Result<(), SweepError> {
        if self.scenario.controller != ControllerKind::Modified {
            return Err(SweepError::NotModified {
                scenario: self.scenario.name.clone(),
                controller: self.scenario.controller,
            });
        }
        if self.x.gain == self.y.gain {
            return Err(SweepError::SameGain { gain: self.x.gain.clone() });
        }
        for axis in [&self.x, &self.y] {
            let (lo, hi) = (axis.values.first().copied().unwrap_or(f64::NAN), axis.values.last().copied());
            let again = GainAxis::new(&axis.gain, lo, hi.unwrap_or(f64::NAN), axis.values.len(), axis.log)?;
            if again.values != axis.values {
                return Err(SweepError::Uneven { gain: axis.gain.clone() });
            }
        }
        self.params.validate()?;
        Ok(self.scenario.validate()?)
    }

    /// The number of cells.
    pub fn len(&self) -> usize {
        self.x.values.len() * self.y.values.len()
    }

    /// Whether the grid has no cell (never, once checked).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The scenario's own gains: those not swept keep these.
    pub fn base_gains(&self) -> Gains {
        self.scenario.gains.gains()
    }

    /// The gains of cell `k` (the scenario's where an axis is a model factor).
    pub fn gains(&self, k: usize) -> Gains {
        let n = self.x.values.len();
        let mut g = self.base_gains();
        set_gain(&mut g, &self.x.gain, self.x.values[k % n]);
        set_gain(&mut g, &self.y.gain, self.y.values[k / n]);
        g
    }

    /// The parameters of cell `k`: the grid's (with the scenario's model of the plant where
    /// it has one), with the controller-model factors its axes set.
    pub fn params(&self, k: usize) -> Params {
        let n = self.x.values.len();
        let mut p = self.params.clone();
        if let Some(model) = &self.scenario.model {
            p.controller = model.clone();
        }
        for (axis, v) in [(&self.x, self.x.values[k % n]), (&self.y, self.y.values[k / n])] {
            p.controller.set_factor(&axis.gain, v);
        }
        p
    }

    /// The scenario of cell `k`: its gains set, its model of the plant moved into
    /// [`Grid::params`] (which then holds the cell's factors).
    pub fn scenario(&self, k: usize) -> Scenario {
        let mut sc = self.scenario.clone();
        sc.gains = GainChoice::Custom(self.gains(k));
        sc.model = None;
        sc
    }

    /// Runs cell `k` (`k < len()`).
    pub fn run(&self, k: usize) -> Result<Cell, SimError> {
        let n = self.x.values.len();
        let sc = self.scenario(k);
        let (measures, stopped) = measured(&self.params(k), &sc)?;
        Ok(Cell { x: self.x.values[k % n], y: self.y.values[k / n], measures, stopped })
    }
}

/// Cost of a run that stopped (diverged), per scenario: above the ratios of any run that
/// did not, short of one that spends most of its time beyond the torque-limit bound.
pub const STOPPED_COST: f64 = 1e3;
/// Penalty per second at the torque limit beyond the bound, in cost units.
pub const LIMIT_PENALTY: f64 = 10.0;
/// Least reference value of a measure in [`cost`] (so that a measure already near zero
/// does not dominate), in the measure's unit.
pub const COST_FLOOR: f64 = 1e-6;

/// The weighted cost of a run, as `rmsim tune` minimizes it and the sweep's `cost` metric
/// maps it: the peak uncommanded deviation and the final position error, each over the
/// same measure of a reference run (floored at [`COST_FLOOR`]), plus [`LIMIT_PENALTY`] per
/// second at the torque limit beyond `max_limit_time` s; [`STOPPED_COST`] for a stopped
/// run. Dimensionless.
pub fn cost(m: &Measures, stopped: bool, reference: &Measures, max_limit_time: f64) -> f64 {
    if stopped {
        return STOPPED_COST;
    }
    m.peak_uncommanded / reference.peak_uncommanded.max(COST_FLOOR)
        + m.final_position_error / reference.final_position_error.max(COST_FLOOR)
        + LIMIT_PENALTY * (m.time_at_torque_limit - max_limit_time).max(0.0)
}
