//! The Web Worker that steps the simulation: it receives `rms-protocol` commands as JSON
//! text, ticks the runner every few milliseconds against `performance.now()`, and posts
//! the batches back. It says `"ready"` once it listens (messages sent before are lost).

#[cfg(target_arch = "wasm32")]
mod worker {
    use rms_protocol::{Runner, to_json};
    use std::cell::{Cell, RefCell};
    use std::rc::Rc;
    use wasm_bindgen::JsCast;
    use wasm_bindgen::prelude::*;
    use web_sys::{DedicatedWorkerGlobalScope, MessageEvent};

    /// Wall milliseconds between ticks.
    const TICK_MS: i32 = 8;
    /// Wall seconds of stepping per tick at most (as fast as possible): between ticks the
    /// worker takes commands and posts the batch.
    const BUDGET: f64 = 0.012;

    pub fn start() {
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
        let on_message = {
            let runner = runner.clone();
            let post = post.clone();
            Closure::<dyn FnMut(MessageEvent)>::new(move |e: MessageEvent| {
                let replies = match e.data().as_string() {
                    Some(text) => runner.borrow_mut().handle_text(&text),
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
        // Paced runs tick on an interval. Flat out, the interval would leave the worker idle
        // for its delay after every tick; instead each tick schedules the next at once
        // through a message channel, which still lets commands in between ticks.
        let Ok(channel) = web_sys::MessageChannel::new() else { return };
        let again = channel.port2();
        // Whether a chained tick is already on its way (then the interval skips its turn).
        let chained = Rc::new(Cell::new(false));
        let step = {
            let chained = chained.clone();
            Rc::new(move || {
                let now = clock();
                let mut runner = runner.borrow_mut();
                let batch = runner.tick(now, BUDGET, &*clock);
                post(to_json(&batch));
                if runner.flat_out() && again.post_message(&JsValue::NULL).is_ok() {
                    chained.set(true);
                }
            })
        };
        let on_chain = {
            let (step, chained) = (step.clone(), chained.clone());
            Closure::<dyn FnMut()>::new(move || {
                chained.set(false);
                step();
            })
        };
        channel.port1().set_onmessage(Some(on_chain.as_ref().unchecked_ref()));
        on_chain.forget();
        let on_interval = Closure::<dyn FnMut()>::new(move || {
            if !chained.get() {
                step();
            }
        });
        let _ = scope.set_interval_with_callback_and_timeout_and_arguments_0(
            on_interval.as_ref().unchecked_ref(),
            TICK_MS,
        );
        on_interval.forget();
        let _ = scope.post_message(&JsValue::from_str("ready"));
    }
}

fn main() {
    #[cfg(target_arch = "wasm32")]
    worker::start();
    #[cfg(not(target_arch = "wasm32"))]
    eprintln!("rms-worker runs in the browser; natively the app runs the simulation on a thread.");
}
