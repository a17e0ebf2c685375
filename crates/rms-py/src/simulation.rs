//! A run stepped from Python: `rmsim.Simulation`, over the core's [`Simulation`]. It
//! steps whole 8.75 ms controller samples, takes hand-controller commands and settings
//! between them (each from the next sample on, as in the core), and saves and restores
//! itself as a JSON snapshot that continues with the same bits.

use crate::columns::{self, Columns};
use crate::input::{Refused, inputs, load_params, load_scenario_with, overrides, value_error};
use crate::{from_json, internal, no_panic, run_stopped, to_json};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rms_core::{ControlSettings, OperatorCommand, Simulation, Snapshot};

/// A running simulation of the arm: `Simulation(scenario, params=None,
/// link_friction=None)`, at rest at the scenario's initial angles, with the scenario's
/// commands scheduled. Raises `ValueError` on bad input, as `rmsim run` does.
#[pyclass(module = "rmsim._core", name = "Simulation")]
pub struct PySimulation {
    sim: Simulation,
}

impl PySimulation {
    /// Steps up to `samples` samples (stopping early at a stop), collecting them.
    fn collect<'py>(&mut self, py: Python<'py>, samples: u64) -> PyResult<Bound<'py, PyDict>> {
        let sim = &mut self.sim;
        let (columns, stopped) = py.detach(|| {
            no_panic(|| {
                let mut columns = Columns::with_capacity(samples.min(1 << 20) as usize);
                for _ in 0..samples {
                    match sim.step_sample() {
                        Ok(s) => columns.push(s).map_err(internal)?,
                        Err(reason) => return Ok((columns, Some(reason))),
                    }
                }
                Ok((columns, None))
            })
        })?;
        match stopped {
            None => columns.into_dict(py),
            Some(reason) => Err(run_stopped(py, &reason, columns)?),
        }
    }

    /// The number of whole samples in `seconds` (rounded to the nearest, as the core's
    /// `run_for` counts them).
    fn samples_in(&self, seconds: f64) -> PyResult<u64> {
        let period = self.sim.params().numerics.sample_period;
        let samples = (seconds / period).round();
        if !(samples.is_finite() && samples >= 0.0 && samples <= rms_core::sim::MAX_SAMPLES as f64) {
            return Err(value_error(format!(
                "{seconds} s is not a duration of 0 to {:e} samples",
                rms_core::sim::MAX_SAMPLES
            )));
        }
        Ok(samples as u64)
    }
}

#[pymethods]
impl PySimulation {
    /// A simulation of `scenario` under `params` (paths or dicts).
    #[new]
    #[pyo3(signature = (scenario, params=None, link_friction=None, governor=None, link_states=None))]
    fn new(
        scenario: &Bound<'_, PyAny>,
        params: Option<&Bound<'_, PyAny>>,
        link_friction: Option<String>,
        governor: Option<String>,
        link_states: Option<String>,
    ) -> PyResult<Self> {
        let (scenario, params) = inputs(scenario, params)?;
        no_panic(|| {
            let sim = (|| {
                let params = load_params(params.as_ref())?;
                let scenario = load_scenario_with(
                    &scenario,
                    &overrides(link_friction.as_deref(), governor.as_deref(), link_states.as_deref()),
                )?;
                Ok::<_, Refused>(Simulation::new(params, &scenario).map_err(|e| e.to_string())?)
            })()?;
            Ok(Self { sim })
        })
    }

    /// Steps `n` controller samples and returns their telemetry as `run` does
    /// (`{column: numpy.ndarray}`). Raises `RunStopped` (with the samples so far) when the
    /// run stops, and again on every later step.
    #[pyo3(signature = (n=1))]
    fn step<'py>(&mut self, py: Python<'py>, n: u64) -> PyResult<Bound<'py, PyDict>> {
        if n > rms_core::sim::MAX_SAMPLES {
            return Err(value_error(format!("n = {n}: at most {:e} samples", rms_core::sim::MAX_SAMPLES)));
        }
        self.collect(py, n)
    }

    /// Steps whole samples for `seconds` of simulated time (rounded to the nearest
    /// sample) and returns their telemetry, as `step`.
    fn run_for<'py>(&mut self, py: Python<'py>, seconds: f64) -> PyResult<Bound<'py, PyDict>> {
        let n = self.samples_in(seconds)?;
        self.collect(py, n)
    }

    /// Simulated time in s (the time of the next sample).
    #[getter]
    fn time(&self) -> f64 {
        self.sim.time()
    }

    /// Index of the next controller sample.
    #[getter]
    fn sample(&self) -> u64 {
        self.sim.state().sample
    }

    /// The latest sample (before any step, the state now) as `{column: float}`, the
    /// columns of `rmsim run`'s CSV.
    #[getter]
    fn telemetry<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        no_panic(|| columns::sample_dict(py, self.sim.telemetry()))
    }

    /// The latest sample with every field of the core's `Telemetry` (also the flags of
    /// the Full model's limits, the spring torques and the held voltages), as a dict.
    #[getter]
    fn telemetry_fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        no_panic(|| from_json(py, &to_json(self.sim.telemetry())?))
    }

    /// Why the run stopped (a dict: `t` in s, `quantity`, `value`, `limit`), or `None`.
    #[getter]
    fn stopped<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        no_panic(|| self.sim.stopped().map(|r| from_json(py, &to_json(r)?)).transpose())
    }

    /// The parameter set as a dict.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        no_panic(|| from_json(py, &to_json(self.sim.params())?))
    }

    /// The settings in force (controller, gains, filter, fidelity, torque limit, payload,
    /// brake, friction compensation, inverse spring, link friction) as a dict; change it
    /// and give it to `set_settings`.
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        no_panic(|| from_json(py, &to_json(self.sim.settings())?))
    }

    /// Changes the settings from the next sample on; `settings` is a dict of every field
    /// of `settings` (as that property gives it). Raises `ValueError` on a bad one.
    fn set_settings(&mut self, settings: &Bound<'_, PyAny>) -> PyResult<()> {
        let text = json_text(settings)?;
        no_panic(|| {
            let settings: ControlSettings =
                rms_core::json::from_str(&text).map_err(|e| value_error(format!("settings: {e}")))?;
            self.sim.set_settings(settings).map_err(|e| value_error(e.to_string()))
        })
    }

    /// Moves the hand controller from the next sample on: `rates` `[θ̇, ẋ, ẏ]` (rad/s,
    /// m/s, m/s) in `mode="cartesian"`, or joint rates (rad/s) in `mode="joint"`;
    /// `profile` how the commanded rate moves to them: `None` for a step, or a dict such as
    /// `{"kind": "ramp", "time": 2.0}` (s), `{"kind": "exponential", "tau": 1.0}`,
    /// `{"kind": "ramped_acceleration", "time": 2.0}`. Raises `ValueError` on a bad one.
    /// The operator takes over: the scenario's own commands still to come after it (fig13's
    /// step end at 10 s, say) are dropped.
    #[pyo3(signature = (rates, mode="cartesian", profile=None))]
    fn set_operator_command(
        &mut self,
        py: Python<'_>,
        rates: [f64; 3],
        mode: &str,
        profile: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let command = operator_command(py, rates, mode, profile)?;
        no_panic(|| self.sim.set_operator_command(command).map_err(|e| value_error(e.to_string())))
    }

    /// Injects a fault from the next sample on: a dict as a task's faults have it, e.g.
    /// `{"kind": "joint_locked", "joint": 1}` (joints 0 to 2) (`docs/TRAINING.md` lists them). Raises
    /// `ValueError` for a bad one.
    fn inject(&mut self, fault: &Bound<'_, PyAny>) -> PyResult<()> {
        let text = json_text(fault)?;
        no_panic(|| {
            let fault: rms_core::Fault =
                rms_core::json::from_str(&text).map_err(|e| value_error(format!("fault: {e}")))?;
            self.sim.inject(fault).map_err(|e| value_error(e.to_string()))
        })
    }

    /// Saves the run as JSON text (parameters and state); `Simulation.restore` continues
    /// it with the same bits as the uninterrupted run.
    fn snapshot(&self) -> PyResult<String> {
        no_panic(|| to_json(&self.sim.snapshot()))
    }

    /// A simulation continuing a snapshot (JSON text from `snapshot`, or its dict),
    /// checked as the core checks one; raises `ValueError` on a bad one.
    #[staticmethod]
    fn restore(snapshot: &Bound<'_, PyAny>) -> PyResult<Self> {
        let text = match snapshot.extract::<String>() {
            Ok(text) => text,
            Err(_) => json_text(snapshot)?,
        };
        no_panic(|| {
            let snapshot: Snapshot =
                rms_core::json::from_str(&text).map_err(|e| value_error(format!("snapshot: {e}")))?;
            let sim = Simulation::from_snapshot(snapshot).map_err(|e| value_error(e.to_string()))?;
            Ok(Self { sim })
        })
    }

    fn __repr__(&self) -> String {
        format!("<rmsim.Simulation at t = {} s, sample {}>", self.sim.time(), self.sim.state().sample)
    }
}

/// The operator command `rates` in `mode`, along `profile` (a step when `None`), read as a
/// scenario's command is; `ValueError` for a bad one.
pub fn operator_command(
    py: Python<'_>,
    rates: [f64; 3],
    mode: &str,
    profile: Option<&Bound<'_, PyAny>>,
) -> PyResult<OperatorCommand> {
    let step = PyDict::new(py);
    step.set_item("kind", "step")?;
    let profile = match profile {
        Some(p) if !p.is_none() => p.clone(),
        _ => step.into_any(),
    };
    let command = PyDict::new(py);
    command.set_item("mode", mode)?;
    command.set_item("rates", rates.to_vec())?;
    command.set_item("profile", profile)?;
    let text = json_text(command.as_any())?;
    no_panic(|| rms_core::json::from_str(&text).map_err(|e| value_error(format!("operator command: {e}"))))
}

/// `json.dumps(value)` (a `TypeError` for a value JSON cannot hold).
fn json_text(value: &Bound<'_, PyAny>) -> PyResult<String> {
    value.py().import("json")?.call_method1("dumps", (value,))?.extract()
}
