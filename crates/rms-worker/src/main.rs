//! The Web Worker that steps the simulation: it receives `rms-protocol` commands as JSON
//! text, ticks the runner every few milliseconds against `performance.now()`, and posts
//! the batches back. It says `"ready"` once it listens (messages sent before are lost).
//! Every command is acknowledged with the sample at which it was applied
//! ([`rms_protocol::Runner::serve_text`]). Should it panic, it first posts
//! `"panicked:"` and the message, so that the page can say why it starts a new one.
//! Told [`rms_protocol::POOL_MODE`], it stops ticking and only serves commands: a pool
//! worker of the page's gain sweeps.

#[cfg(target_arch = "wasm32")]
mod worker {
    use rms_protocol::{Runner, to_json};
    use std::cell::RefCell;
    use std::rc::Rc;
    use wasm_bindgen::JsCast;
    use wasm_bindgen::prelude::*;
    use web_sys::{DedicatedWorkerGlobalScope, MessageEvent};

    /// Wall milliseconds between ticks.
    const TICK_MS: i32 = 8;
    /// Wall seconds of stepping per tick at most (as fast as possible).
    const BUDGET: f64 = 0.012;

    pub fn start() {
        std::panic::set_hook(Box::new(|info| {
            let scope: DedicatedWorkerGlobalScope = js_sys::global().unchecked_into();
            let _ = scope.post_message(&JsValue::from_str(&format!("panicked:{info}")));
        }));
        let scope: DedicatedWorkerGlobalScope = js_sys::global().unchecked_into();
        let performance = scope.performance();
        let clock = Rc::new(move || performance.as_ref().map_or(0.0, |p| p.now() / 1000.0));
        let Some(scenario) = rms_protocol::scenario("fig13") else { return };
        let Ok(runner) = Runner::new(rms_core::Params::default(), scenario) else { return };
        let runner = Rc::new(RefCell::new(runner));
        let post = {
            let scope = scope.clone();
            move |text: String| {
                let _ = scope.post_message(&JsValue::from_str(&text));
            }
        };
        // The ticking interval's handle, cleared for a pool worker (it runs sweep cells only).
        let interval = Rc::new(std::cell::Cell::new(None::<i32>));
        let on_message = {
            let runner = runner.clone();
            let post = post.clone();
            let scope = scope.clone();
            let interval = interval.clone();
            Closure::<dyn FnMut(MessageEvent)>::new(move |e: MessageEvent| {
                let replies = match e.data().as_string() {
                    Some(text) if text == rms_protocol::PANIC_FOR_TEST => panic!("a crash for a test"),
                    Some(text) if text == rms_protocol::POOL_MODE => {
                        if let Some(handle) = interval.take() {
                            scope.clear_interval_with_handle(handle);
                        }
                        return;
                    }
                    // A tuning's evaluations are posted as they come, before its result.
                    Some(text) => runner.borrow_mut().serve_text_streaming(&text, &|r| post(to_json(&r))),
                    None => {
                        vec![rms_protocol::Reply::Error { message: "a command must be JSON text".into() }]
                    }
                };
                for r in replies {
                    post(to_json(&r));
                }
            })
        };
        scope.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
        on_message.forget();
        let tick = {
            let clock = clock.clone();
            Closure::<dyn FnMut()>::new(move || {
                let now = clock();
                let batch = runner.borrow_mut().tick(now, BUDGET, &*clock);
                post(to_json(&batch));
            })
        };
        interval.set(
            scope
                .set_interval_with_callback_and_timeout_and_arguments_0(
                    tick.as_ref().unchecked_ref(),
                    TICK_MS,
                )
                .ok(),
        );
        tick.forget();
        let _ = scope.post_message(&JsValue::from_str("ready"));
    }
}

fn main() {
    #[cfg(target_arch = "wasm32")]
    worker::start();
    #[cfg(not(target_arch = "wasm32"))]
    eprintln!("rms-worker runs in the browser; natively the app runs the simulation on a thread.");
}
