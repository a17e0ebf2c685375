//! The errors thrown into JavaScript: an `Error` with the core's message for bad input, and
//! `RunStopped` for a run that stopped, carrying its reason and the samples before it.
//!
//! `RunStopped` is the package's own class (`js/run_stopped.js`, a subclass of `Error`), so
//! that `e instanceof RunStopped` holds: the package's entry points hand it to the module
//! once it is instantiated ([`register_run_stopped`]). Loaded without them (the bare
//! wasm-pack module), a stop throws an `Error` named `RunStopped` with the same fields.

use js_sys::{Array, Error, Function, Object, Reflect};
use rms_core::StopReason;
use std::cell::RefCell;
use wasm_bindgen::JsValue;
use wasm_bindgen::prelude::wasm_bindgen;

thread_local! {
    /// The `RunStopped` class the entry points registered, if any.
    static RUN_STOPPED: RefCell<Option<Function>> = const { RefCell::new(None) };
}

/// Registers the class a stopped run throws: constructed as `new RunStopped(message,
/// stop, telemetry)`. Called by the package's entry points (`js/index.js`, `js/node.js`)
/// once the module is instantiated; not part of the package's API.
#[wasm_bindgen(js_name = __registerRunStopped, skip_typescript)]
pub fn register_run_stopped(class: Function) {
    RUN_STOPPED.with(|c| *c.borrow_mut() = Some(class));
}

/// A JavaScript `Error` with `message`.
pub fn input(message: impl std::fmt::Display) -> JsValue {
    Error::new(&message.to_string()).into()
}

/// The stop reason as a `StopReason` object: `t` in s, `quantity`, `value` (a number, which
/// may be `NaN` or infinite) and `limit` (`null` for a non-finite value).
pub fn stop_reason(reason: &StopReason) -> Result<Object, JsValue> {
    let stop = Object::new();
    let limit = reason.limit.map_or(JsValue::NULL, JsValue::from_f64);
    for (key, value) in [
        ("t", JsValue::from_f64(reason.t)),
        ("quantity", JsValue::from_str(&reason.quantity)),
        ("value", JsValue::from_f64(reason.value)),
        ("limit", limit),
    ] {
        Reflect::set(&stop, &JsValue::from_str(key), &value)?;
    }
    Ok(stop)
}

/// The error of a run that stopped: a `RunStopped` whose message is the core's reason
/// (quantity, joint, value, limit and time), `stop` the reason as an object and `telemetry`
/// the samples stepped in the call before the stop.
pub fn run_stopped(reason: &StopReason, telemetry: Object) -> JsValue {
    let built = stop_reason(reason).and_then(|stop| {
        let message = JsValue::from_str(&reason.to_string());
        match RUN_STOPPED.with(|c| c.borrow().clone()) {
            Some(class) => Reflect::construct(&class, &Array::of3(&message, &stop, &telemetry)),
            None => {
                let error = Error::new(&reason.to_string());
                error.set_name("RunStopped");
                Reflect::set(&error, &JsValue::from_str("stop"), &stop)?;
                Reflect::set(&error, &JsValue::from_str("telemetry"), &telemetry)?;
                Ok(error.into())
            }
        }
    });
    built.unwrap_or_else(|e| e)
}
