//! A training task flown from Python: `rmsim._core.Flight`, the loop the page's runner and
//! the reference pilot fly (`rms_tasks::step_flight`): the task's start, its faults as they
//! fall due, its monitor scoring every sample. `rmsim.task` and `rmsim.gym.TaskEnv` stand
//! on it.

use crate::input::{Input, load_params, value_error};
use crate::{from_json, internal, no_panic, to_json};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rms_core::{Params, Simulation};
use rms_protocol::TASKS;
use rms_tasks::{Monitor, State, Task};

/// A flight of a training task: `Flight(task, params=None)` with a bundled task's name
/// (`berth`, `joints`, …) or a task as a dict or JSON text; at the task's start, nothing
/// flown. Raises `KeyError` for an unknown name and `ValueError` for a bad task or
/// parameters.
#[pyclass(module = "rmsim._core", name = "Flight")]
pub struct PyFlight {
    task: Task,
    sim: Simulation,
    monitor: Monitor,
    /// Why the simulation stopped, once it has.
    stopped: Option<String>,
}

/// The JSON text of a bundled task or of a task given as a dict or text.
fn task_text(task: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(name) = task.extract::<String>() {
        if name.trim_start().starts_with('{') {
            return Ok(name);
        }
        return TASKS.iter().find(|(n, _, _)| *n == name).map(|(_, text, _)| text.to_string()).ok_or_else(
            || {
                let names: Vec<&str> = TASKS.iter().map(|(n, _, _)| *n).collect();
                pyo3::exceptions::PyKeyError::new_err(format!(
                    "no bundled task {name:?}: the bundled ones are {}",
                    names.join(", ")
                ))
            },
        );
    }
    let json = task.py().import("json")?;
    json.call_method1("dumps", (task,))?.extract()
}

#[pymethods]
impl PyFlight {
    /// A flight of `task` under `params` (a path or a dict; the defaults when `None`).
    #[new]
    #[pyo3(signature = (task, params=None))]
    fn new(task: &Bound<'_, PyAny>, params: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let text = task_text(task)?;
        let params = params.filter(|p| !p.is_none()).map(|p| Input::from_py(p, "params")).transpose()?;
        no_panic(|| {
            let task = Task::from_json(&text).map_err(|e| value_error(format!("task: {e}")))?;
            let params: Params = load_params(params.as_ref()).map_err(PyErr::from)?;
            let sim = task.start(&params).map_err(|e| value_error(format!("task: {e}")))?;
            let monitor = Monitor::new(&task, &params);
            Ok(Self { task, sim, monitor, stopped: None })
        })
    }

    /// The hand controller from the next sample on: `rates` (rad/s, m/s, m/s for
    /// `cartesian`; joint rates in rad/s for `joint`), reached along `profile` (a dict as
    /// in a scenario; default a step). Raises `ValueError` for a bad command.
    #[pyo3(signature = (rates, mode="cartesian", profile=None))]
    fn command(
        &mut self,
        py: Python<'_>,
        rates: [f64; 3],
        mode: &str,
        profile: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let command = crate::simulation::operator_command(py, rates, mode, profile)?;
        no_panic(|| self.sim.set_operator_command(command).map_err(|e| value_error(e.to_string())))
    }

    /// Flies up to `n` samples of 8.75 ms, fewer once the task has ended (passed, failed,
    /// timed out) or the run has stopped; returns the number flown.
    #[pyo3(signature = (n=1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<u64> {
        if n > rms_core::sim::MAX_SAMPLES {
            return Err(value_error(format!("n = {n}: at most {:e} samples", rms_core::sim::MAX_SAMPLES)));
        }
        let Self { sim, monitor, stopped, .. } = self;
        py.detach(|| {
            no_panic(|| {
                let mut flown = 0;
                while flown < n && stopped.is_none() && monitor.sheet().state == State::Flying {
                    let sampled = rms_tasks::step_flight(sim, Some(monitor), &mut Vec::new(), true);
                    if let Err(reason) = sampled.sample {
                        *stopped = Some(reason.to_string());
                    }
                    if let Some(e) = sampled.error {
                        return Err(internal(format!("a task's fault could not be injected: {e}")));
                    }
                    flown += 1;
                }
                Ok(flown)
            })
        })
    }

    /// The latest sample's telemetry, `{column: float}` as `Simulation.telemetry`.
    #[getter]
    fn telemetry<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        crate::columns::sample_dict(py, self.sim.telemetry())
    }

    /// The score sheet so far (a dict: `state`, `elapsed_s`, `path_m`, …).
    #[getter]
    fn sheet<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        from_json(py, &to_json(self.monitor.sheet())?)
    }

    /// The score so far, 0 to 100, by the task's rule (`docs/TRAINING.md`).
    #[getter]
    fn score(&self) -> f64 {
        rms_tasks::grading::score(&self.task, self.monitor.sheet())
    }

    /// `flying`, `passed`, `failed` or `timed_out`.
    #[getter]
    fn state(&self) -> &'static str {
        self.monitor.sheet().state.name()
    }

    /// Why the simulation stopped (a failed flight), or `None`.
    #[getter]
    fn stopped(&self) -> Option<String> {
        self.stopped.clone()
    }

    /// Simulated time in s.
    #[getter]
    fn time(&self) -> f64 {
        self.sim.time()
    }

    /// The task's time limit in s.
    #[getter]
    fn time_limit(&self) -> f64 {
        self.task.time_limit()
    }

    /// The parameter set the flight runs under, as a dict.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        from_json(py, &to_json(self.sim.params())?)
    }

    /// The task as a dict (name, title, brief, goal, scoring, …).
    #[getter]
    fn task<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        from_json(py, &to_json(&self.task)?)
    }
}

/// The bundled tasks' names.
#[pyfunction]
pub fn task_names() -> Vec<&'static str> {
    TASKS.iter().map(|(n, _, _)| *n).collect()
}

/// A bundled task's reference flight flown again, as `rmsim task NAME --replay` scores it:
/// `{"score": float, "state": str, "events": [...]}` (the events as the replay file has
/// them). Raises `KeyError` for an unknown name.
#[pyfunction]
pub fn task_reference<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
    let task = rms_protocol::task(name)
        .ok_or_else(|| pyo3::exceptions::PyKeyError::new_err(format!("no bundled task {name:?}")))?;
    let traced = py
        .detach(|| rms_protocol::reference(name))
        .ok_or_else(|| internal(format!("the reference flight of {name} does not fly")))?;
    let value = serde_json::json!({
        "score": rms_tasks::grading::score(&task, &traced.sheet),
        "state": traced.sheet.state.name(),
        "events": traced.events,
    });
    from_json(py, &value.to_string())
}
