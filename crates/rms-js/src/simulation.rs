//! A run stepped from JavaScript: the `Simulation` class, over the core's [`Simulation`].
//! It steps whole 8.75 ms controller samples, takes hand-controller commands and settings
//! between them (each from the next sample on, as in the core), and saves and restores
//! itself as the core's JSON snapshot, which continues with the same bits.

use crate::columns::Columns;
use crate::error;
use js_sys::JSON;
use rms_core::sim::MAX_SAMPLES;
use rms_core::{ControlSettings, OperatorCommand, Params, Scenario, Snapshot};
use wasm_bindgen::prelude::{JsValue, wasm_bindgen};

/// A running simulation of the arm, at rest at its scenario's initial angles with the
/// scenario's commands scheduled. Each call that steps returns the `Telemetry` of the
/// samples it stepped; a run that stops (a non-finite or runaway value) throws
/// `RunStopped`, again on every later step.
#[wasm_bindgen]
pub struct Simulation {
    sim: rms_core::Simulation,
    /// The scenario's duration in s (`undefined` for a restored run given none).
    duration: Option<f64>,
}

#[wasm_bindgen]
impl Simulation {
    /// A simulation of `scenario` under `params` (the report's values when left out). Each
    /// is an object or its JSON text, as in `assets/scenarios/` (or `scenario(name)`, a
    /// bundled one) and `rmsim run --params`; missing parameter fields keep the report's
    /// values. Throws an `Error`
    /// with the core's message on a bad one, as `rmsim run` prints it after the file name.
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(unchecked_param_type = "Scenario | string")] scenario: JsValue,
        #[wasm_bindgen(unchecked_optional_param_type = "ParamsInput | string | null")] params: JsValue,
    ) -> Result<Simulation, JsValue> {
        let scenario = Scenario::from_json(&json_text(&scenario, "scenario")?).map_err(error::input)?;
        let params = if params.is_undefined() || params.is_null() {
            Params::default()
        } else {
            Params::from_json(&json_text(&params, "params")?).map_err(error::input)?
        };
        let sim = rms_core::Simulation::new(params, &scenario).map_err(error::input)?;
        Ok(Simulation { sim, duration: Some(scenario.duration) })
    }

    /// A simulation continuing a snapshot (the JSON text `snapshot()` gave, here or in
    /// another process, or the Python package's), checked as the core checks one: stepped
    /// on, it gives the bits of the uninterrupted run. `duration` (s) is where `run()`
    /// ends, the scenario's duration; a snapshot does not hold it. Throws an `Error` on a
    /// bad snapshot.
    pub fn restore(
        #[wasm_bindgen(unchecked_param_type = "string | object")] snapshot: JsValue,
        duration: Option<f64>,
    ) -> Result<Simulation, JsValue> {
        let snapshot: Snapshot = rms_core::json::from_str(&json_text(&snapshot, "snapshot")?)
            .map_err(|e| error::input(format!("snapshot: {e}")))?;
        let sim = rms_core::Simulation::from_snapshot(snapshot).map_err(error::input)?;
        Ok(Simulation { sim, duration })
    }

    /// Steps `n` controller samples (default 1, a whole number up to 1e8) and returns
    /// their telemetry.
    #[wasm_bindgen(unchecked_return_type = "Telemetry")]
    pub fn step(&mut self, n: Option<f64>) -> Result<JsValue, JsValue> {
        let n = n.unwrap_or(1.0);
        if !(n.fract() == 0.0 && (0.0..=MAX_SAMPLES as f64).contains(&n)) {
            return Err(error::input(format!(
                "step({n}): a whole number of samples from 0 to {MAX_SAMPLES:e}"
            )));
        }
        let mut columns = Columns::with_capacity(n as usize).map_err(error::input)?;
        for _ in 0..n as u64 {
            match self.sim.step_sample() {
                Ok(sample) => columns.push(sample).map_err(error::input)?,
                Err(reason) => return Err(error::run_stopped(&reason, columns.into_object()?)),
            }
        }
        Ok(columns.into_object()?.into())
    }

    /// Steps to the end of the scenario, `duration` s, as `rmsim run` does, and returns
    /// the telemetry of the samples stepped: on a new simulation, the rows of `rmsim
    /// run`'s CSV. Throws when the duration is unknown (a restored run given none).
    #[wasm_bindgen(unchecked_return_type = "Telemetry")]
    pub fn run(&mut self) -> Result<JsValue, JsValue> {
        let duration = self.duration.ok_or_else(|| {
            error::input("run(): this restored run has no duration: give one to restore() or use runUntil(t)")
        })?;
        self.run_until(duration)
    }

    /// Steps every sample up to simulated time `t` (s), the core's `run_until`, and
    /// returns their telemetry.
    #[wasm_bindgen(js_name = runUntil, unchecked_return_type = "Telemetry")]
    pub fn run_until(&mut self, t: f64) -> Result<JsValue, JsValue> {
        let period = self.sim.params().numerics.sample_period;
        let last = t / period;
        if !(last.is_finite() && (0.0..=MAX_SAMPLES as f64).contains(&last)) {
            return Err(error::input(format!(
                "runUntil({t}): a time from 0 to {} s",
                MAX_SAMPLES as f64 * period
            )));
        }
        // Room for the samples to come (one spare for the core's rounding of `t`).
        let rows = (last.floor() + 2.0 - self.sim.state().sample as f64).max(0.0) as usize;
        let mut columns = Columns::with_capacity(rows).map_err(error::input)?;
        let mut pushed = Ok(());
        let ran = self.sim.run_until(t, |sample| {
            if pushed.is_ok() {
                pushed = columns.push(sample);
            }
        });
        pushed.map_err(error::input)?;
        match ran {
            Ok(()) => Ok(columns.into_object()?.into()),
            Err(reason) => Err(error::run_stopped(&reason, columns.into_object()?)),
        }
    }

    /// Moves the hand controller from the next sample on: the core's `OperatorCommand` as
    /// JSON text or an object, e.g. `{ mode: "cartesian", rates: [0, 0.01, 0], profile: {
    /// kind: "ramp", time: 2 } }` (rates in rad/s and m/s). Throws an `Error` with the
    /// core's message on a bad one. The operator takes over: the scenario's own commands
    /// still to come after it (fig13's step end at 10 s, say) are dropped.
    #[wasm_bindgen(js_name = setOperatorCommand)]
    pub fn set_operator_command(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "string | OperatorCommand")] command: JsValue,
    ) -> Result<(), JsValue> {
        let command: OperatorCommand = rms_core::json::from_str(&json_text(&command, "operator command")?)
            .map_err(|e| error::input(format!("operator command: {e}")))?;
        self.sim.set_operator_command(command).map_err(error::input)
    }

    /// The settings in force (controller, gains, filter, fidelity, torque limit, payload,
    /// brake, friction compensation, inverse spring, link friction) as a fresh object:
    /// change a field and give it to `setSettings`.
    #[wasm_bindgen(getter, unchecked_return_type = "Settings")]
    pub fn settings(&self) -> Result<JsValue, JsValue> {
        let text =
            serde_json::to_string(self.sim.settings()).map_err(|e| error::input(format!("settings: {e}")))?;
        JSON::parse(&text)
    }

    /// Changes the settings from the next sample on: every field of `settings` (as that
    /// property gives them), as JSON text or an object. Throws an `Error` on a bad one.
    #[wasm_bindgen(js_name = setSettings)]
    pub fn set_settings(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "Settings | string")] settings: JsValue,
    ) -> Result<(), JsValue> {
        let settings: ControlSettings = rms_core::json::from_str(&json_text(&settings, "settings")?)
            .map_err(|e| error::input(format!("settings: {e}")))?;
        self.sim.set_settings(settings).map_err(error::input)
    }

    /// Saves the run (parameters and state) as JSON text; `Simulation.restore` continues
    /// it with the same bits as the uninterrupted run.
    pub fn snapshot(&self) -> Result<String, JsValue> {
        serde_json::to_string(&self.sim.snapshot()).map_err(|e| error::input(format!("snapshot: {e}")))
    }

    /// Simulated time in s: the time of the next sample.
    #[wasm_bindgen(getter)]
    pub fn time(&self) -> f64 {
        self.sim.time()
    }

    /// Index of the next controller sample (samples stepped since t = 0).
    #[wasm_bindgen(getter)]
    pub fn sample(&self) -> f64 {
        self.sim.state().sample as f64
    }

    /// Where `run()` ends, in s: the scenario's duration (`undefined` for a restored run
    /// given none).
    #[wasm_bindgen(getter)]
    pub fn duration(&self) -> Option<f64> {
        self.duration
    }

    /// Why the run stopped (`t` in s, `quantity` with its joint, `value`, `limit`), or
    /// `undefined` while it runs; `stoppedMessage` says it in the core's words.
    #[wasm_bindgen(getter, unchecked_return_type = "StopReason | undefined")]
    pub fn stopped(&self) -> Result<JsValue, JsValue> {
        match self.sim.stopped() {
            Some(reason) => Ok(error::stop_reason(reason)?.into()),
            None => Ok(JsValue::UNDEFINED),
        }
    }

    /// Why the run stopped as the core and `rmsim` say it (the `RunStopped` error's
    /// message), or `undefined` while it runs.
    #[wasm_bindgen(getter, js_name = stoppedMessage)]
    pub fn stopped_message(&self) -> Option<String> {
        self.sim.stopped().map(ToString::to_string)
    }
}

/// The JSON text of `value`: a string as it is, an object through `JSON.stringify`; `what`
/// names the argument in the error for anything else.
fn json_text(value: &JsValue, what: &str) -> Result<String, JsValue> {
    if let Some(text) = value.as_string() {
        return Ok(text);
    }
    if !value.is_object() {
        return Err(error::input(format!("{what}: expected JSON text or an object")));
    }
    let text: JsValue = JSON::stringify(value)
        .map_err(|_| error::input(format!("{what}: JSON.stringify cannot write this object")))?
        .into();
    text.as_string().ok_or_else(|| error::input(format!("{what}: JSON.stringify cannot write this object")))
}
