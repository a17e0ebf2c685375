//! The errors thrown into JavaScript: an `Error` with the core's message for bad input, and
//! `RunStopped` for a run that stopped, carrying its reason and the samples before it.

use js_sys::{Error, JSON, Object, Reflect};
use rms_core::StopReason;
use wasm_bindgen::JsValue;

/// A JavaScript `Error` with `message`.
pub fn input(message: impl std::fmt::Display) -> JsValue {
    Error::new(&message.to_string()).into()
}

/// A JavaScript `Error` named `RunStopped`: its message is the core's reason (quantity,
/// joint, value, limit and time), `stop` the reason as an object (`t` in s, `quantity`,
/// `value`, `limit`) and `telemetry` the samples stepped in the call before the stop.
pub fn run_stopped(reason: &StopReason, telemetry: Object) -> JsValue {
    let error = Error::new(&reason.to_string());
    error.set_name("RunStopped");
    let stop = serde_json::to_string(reason)
        .map_err(|e| input(format!("stop reason: {e}")))
        .and_then(|text| JSON::parse(&text));
    let set = |key: &str, value: &JsValue| Reflect::set(&error, &JsValue::from_str(key), value);
    let filled = stop.and_then(|stop| set("stop", &stop)).and_then(|_| set("telemetry", &telemetry));
    match filled {
        Ok(_) => error.into(),
        Err(e) => e,
    }
}
