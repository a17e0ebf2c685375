//! The UI's link to the simulation: the same JSON protocol to a Web Worker in the browser,
//! or to a thread natively. The UI sends commands and polls replies; it never steps.

use rms_protocol::{Command, Reply, to_json};

/// A connection to a runner.
pub trait SimLink {
    /// Sends a command (queued until the other side is ready).
    fn send(&mut self, command: &Command);
    /// Replies received since the last poll.
    fn poll(&mut self) -> Vec<Reply>;
    /// Why the other side is gone, if it is.
    fn failure(&self) -> Option<String>;
    /// Starts a fresh runner (after a failure).
    fn restart(&mut self);
    /// Kills the runner, as a test of recovery (see [`crate::recovery`]); a link that
    /// cannot be killed ignores it.
    fn crash(&mut self, _how: Crash) {}
}

/// How [`SimLink::crash`] kills the runner.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Crash {
    /// Stops it without a word (a terminated worker fires no event).
    Terminate,
    /// Makes it panic (in the browser, a trapped WebAssembly instance).
    Panic,
}

impl Crash {
    /// `"terminate"` or `"panic"`.
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "terminate" => Some(Crash::Terminate),
            "panic" => Some(Crash::Panic),
            _ => None,
        }
    }
}

/// Parses a batch of reply texts; malformed ones become error replies.
fn parse_all(texts: Vec<String>) -> Vec<Reply> {
    texts
        .into_iter()
        .map(|t| rms_protocol::parse_reply(&t).unwrap_or_else(|e| Reply::Error { message: e.to_string() }))
        .collect()
}

/// The runner in the UI's own thread, clocked by the polls instead of the wall clock:
/// each poll advances its clock by a fixed frame time and ticks the runner once. The same
/// frames then give the same pictures, bit for bit: for snapshot tests and benchmarks.
pub struct LockstepLink {
    runner: rms_protocol::Runner,
    /// Simulated wall clock, s.
    now: f64,
    /// Wall time per poll, s.
    frame: f64,
    replies: Vec<Reply>,
    /// Killed by [`SimLink::crash`]: silent, or failed with a panic's message.
    dead: Option<Crash>,
}

impl LockstepLink {
    /// A runner on the bundled Fig. 13 scenario whose clock advances `frame` s per poll.
    pub fn new(frame: f64) -> Self {
        let scenario = rms_protocol::scenario("fig13").expect("bundled scenario");
        let runner =
            rms_protocol::Runner::new(rms_core::Params::default(), scenario).expect("fig13 is valid");
        Self { runner, now: 0.0, frame, replies: Vec::new(), dead: None }
    }
}

impl SimLink for LockstepLink {
    fn send(&mut self, command: &Command) {
        if self.dead.is_some() {
            return;
        }
        let progress = std::cell::RefCell::new(Vec::new());
        let replies = self.runner.serve_text_streaming(&to_json(command), &|r| progress.borrow_mut().push(r));
        self.replies.extend(progress.into_inner());
        self.replies.extend(replies);
    }

    fn poll(&mut self) -> Vec<Reply> {
        if self.dead.is_some() {
            return Vec::new();
        }
        self.now += self.frame;
        // The budget clock advances a millisecond per reading, so that "as fast as
        // possible" also ends each tick after a fixed amount of work.
        let ticks = std::cell::Cell::new(0.0);
        let clock = || {
            ticks.set(ticks.get() + 1e-3);
            self.now + ticks.get()
        };
        let batch = self.runner.tick(self.now, self.frame, &clock);
        self.replies.push(batch);
        std::mem::take(&mut self.replies)
    }

    fn failure(&self) -> Option<String> {
        (self.dead == Some(Crash::Panic)).then(|| "the runner panicked (a crash for a test)".to_string())
    }

    fn restart(&mut self) {
        *self = Self::new(self.frame);
    }

    fn crash(&mut self, how: Crash) {
        self.dead = Some(how);
    }
}

#[cfg(not(target_arch = "wasm32"))]
pub use native::{ThreadLink, Waker};

#[cfg(not(target_arch = "wasm32"))]
mod native {
    use super::*;
    use rms_protocol::Runner;
    use std::sync::Arc;
    use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, TryRecvError, channel};
    use std::time::{Duration, Instant};

    /// The runner on its own thread, behind channels of JSON text.
    pub struct ThreadLink {
        to: Sender<String>,
        from: Receiver<String>,
        wake: Option<Waker>,
        failed: Option<String>,
        /// The far ends of the channels of a runner killed by [`Crash::Terminate`].
        parked: Option<(Receiver<String>, Sender<String>)>,
    }

    /// Called by the simulation thread after each batch (to request a repaint).
    pub type Waker = Arc<dyn Fn() + Send + Sync>;

    /// Wall time between ticks of the simulation thread.
    const TICK: Duration = Duration::from_millis(8);

    impl ThreadLink {
        /// Spawns the thread; `wake` is called after each batch.
        pub fn spawn(wake: Option<Waker>) -> Self {
            let (to, _) = channel();
            let (_, from) = channel();
            let mut link = Self { to, from, wake, failed: None, parked: None };
            link.respawn();
            link
        }

        fn respawn(&mut self) {
            let (to_thread, commands) = channel::<String>();
            let (replies, from_thread) = channel::<String>();
            let wake = self.wake.clone();
            std::thread::spawn(move || serve(commands, replies, wake));
            self.to = to_thread;
            self.from = from_thread;
            self.failed = None;
            self.parked = None;
        }
    }

    fn serve(commands: Receiver<String>, replies: Sender<String>, wake: Option<Waker>) {
        let scenario = rms_protocol::scenario("fig13").expect("bundled scenario");
        let Ok(mut runner) = Runner::new(rms_core::Params::default(), scenario) else { return };
        let epoch = Instant::now();
        let clock = move || epoch.elapsed().as_secs_f64();
        loop {
            match commands.recv_timeout(TICK) {
                Ok(text) => {
                    if text == rms_protocol::PANIC_FOR_TEST {
                        panic!("a crash for a test");
                    }
                    // A tuning's evaluations go out as they come, before its result.
                    let progress = |r: rms_protocol::Reply| {
                        let _ = replies.send(to_json(&r));
                    };
                    for reply in runner.serve_text_streaming(&text, &progress) {
                        if replies.send(to_json(&reply)).is_err() {
                            return;
                        }
                    }
                    continue;
                }
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => return,
            }
            let batch = runner.tick(clock(), 0.006, &clock);
            if replies.send(to_json(&batch)).is_err() {
                return;
            }
            if let Some(w) = &wake {
                w();
            }
        }
    }

    impl SimLink for ThreadLink {
        fn send(&mut self, command: &Command) {
            if self.to.send(to_json(command)).is_err() {
                self.failed = Some("the simulation thread has stopped".into());
            }
        }

        fn poll(&mut self) -> Vec<Reply> {
            let mut texts = Vec::new();
            loop {
                match self.from.try_recv() {
                    Ok(text) => texts.push(text),
                    Err(TryRecvError::Empty) => break,
                    Err(TryRecvError::Disconnected) => {
                        self.failed = Some("the simulation thread has stopped".into());
                        break;
                    }
                }
            }
            parse_all(texts)
        }

        fn failure(&self) -> Option<String> {
            self.failed.clone()
        }

        fn restart(&mut self) {
            self.respawn();
        }

        fn crash(&mut self, how: Crash) {
            match how {
                // The thread ends when its channels close: a new pair leaves it mute.
                // The thread ends when its command channel closes; the link is left with a
                // pair of channels that stay open and carry nothing: a mute runner.
                Crash::Terminate => {
                    let (to, commands) = channel();
                    let (replies, from) = channel();
                    self.to = to;
                    self.from = from;
                    self.parked = Some((commands, replies));
                }
                Crash::Panic => {
                    let _ = self.to.send(rms_protocol::PANIC_FOR_TEST.to_string());
                }
            }
        }
    }
}

#[cfg(target_arch = "wasm32")]
pub use web::WorkerLink;

#[cfg(target_arch = "wasm32")]
mod web {
    use super::*;
    use std::cell::RefCell;
    use std::rc::Rc;
    use wasm_bindgen::JsCast;
    use wasm_bindgen::prelude::*;

    #[derive(Default)]
    struct Shared {
        ready: bool,
        inbox: Vec<String>,
        failure: Option<String>,
    }

    /// The runner in a Web Worker built by Trunk (`rms-worker.js`), over `postMessage`.
    pub struct WorkerLink {
        worker: Option<web_sys::Worker>,
        shared: Rc<RefCell<Shared>>,
        outbox: Vec<String>,
        wake: Rc<dyn Fn()>,
        /// A pool worker (sweep cells only, no run of its own ticking).
        pool: bool,
    }

    impl Drop for WorkerLink {
        fn drop(&mut self) {
            if let Some(w) = self.worker.take() {
                w.terminate();
            }
        }
    }

    fn spawn_worker(shared: &Rc<RefCell<Shared>>, wake: &Rc<dyn Fn()>) -> Result<web_sys::Worker, String> {
        let window = web_sys::window().ok_or("no window")?;
        let origin = window.location().origin().map_err(|_| "no origin")?;
        let path = window.location().pathname().unwrap_or_default();
        let base = format!("{origin}{}", path.rsplit_once('/').map_or("", |(b, _)| b));
        let script = js_sys::Array::new();
        script.push(
            &format!("importScripts('{base}/rms-worker.js');wasm_bindgen('{base}/rms-worker_bg.wasm');")
                .into(),
        );
        let options = web_sys::BlobPropertyBag::new();
        options.set_type("text/javascript");
        let blob = web_sys::Blob::new_with_str_sequence_and_options(&script, &options).map_err(|_| "blob")?;
        let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(|_| "object url")?;
        let worker = web_sys::Worker::new(&url).map_err(|e| format!("cannot start the worker: {e:?}"))?;
        let s = shared.clone();
        let w = wake.clone();
        let on_message = Closure::<dyn FnMut(web_sys::MessageEvent)>::new(move |e: web_sys::MessageEvent| {
            let mut s = s.borrow_mut();
            match e.data().as_string() {
                Some(text) if text == "ready" => s.ready = true,
                Some(text) if text.starts_with("panicked:") => {
                    // The panic's own words: `panicked at FILE:LINE:COL:\nMESSAGE`.
                    let info = text.trim_start_matches("panicked:").replace('\n', " ");
                    s.failure = Some(format!("the simulation worker {info}"));
                }
                Some(text) => s.inbox.push(text),
                None => s.failure = Some("the worker sent a message that is not text".into()),
            }
            w();
        });
        worker.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
        on_message.forget();
        let s = shared.clone();
        let w = wake.clone();
        let on_error = Closure::<dyn FnMut(web_sys::ErrorEvent)>::new(move |e: web_sys::ErrorEvent| {
            // Handled here (the run is restored): not an uncaught error of the page.
            e.prevent_default();
            let mut s = s.borrow_mut();
            if s.failure.is_none() {
                s.failure = Some(format!("the simulation worker failed: {}", e.message()));
            }
            w();
        });
        worker.set_onerror(Some(on_error.as_ref().unchecked_ref()));
        on_error.forget();
        Ok(worker)
    }

    impl WorkerLink {
        /// Starts the worker; `wake` requests a repaint when a message arrives.
        pub fn spawn(wake: Rc<dyn Fn()>) -> Self {
            let mut link =
                Self { worker: None, shared: Rc::default(), outbox: Vec::new(), wake, pool: false };
            link.restart();
            link
        }

        /// Starts a pool worker for the sweep: it runs no live run of its own.
        pub fn spawn_pool(wake: Rc<dyn Fn()>) -> Self {
            let mut link = Self { worker: None, shared: Rc::default(), outbox: Vec::new(), wake, pool: true };
            link.restart();
            link
        }

        fn flush(&mut self) {
            if !self.shared.borrow().ready {
                return;
            }
            if let Some(worker) = &self.worker {
                for text in self.outbox.drain(..) {
                    if worker.post_message(&JsValue::from_str(&text)).is_err() {
                        self.shared.borrow_mut().failure = Some("cannot post to the worker".into());
                    }
                }
            }
        }
    }

    impl SimLink for WorkerLink {
        fn send(&mut self, command: &Command) {
            self.outbox.push(to_json(command));
            self.flush();
        }

        fn poll(&mut self) -> Vec<Reply> {
            self.flush();
            let texts = std::mem::take(&mut self.shared.borrow_mut().inbox);
            parse_all(texts)
        }

        fn failure(&self) -> Option<String> {
            self.shared.borrow().failure.clone()
        }

        fn crash(&mut self, how: Crash) {
            let Some(worker) = &self.worker else { return };
            match how {
                // No error event follows: only the silence tells.
                Crash::Terminate => worker.terminate(),
                Crash::Panic => {
                    let _ = worker.post_message(&JsValue::from_str(rms_protocol::PANIC_FOR_TEST));
                }
            }
        }

        fn restart(&mut self) {
            if let Some(w) = self.worker.take() {
                w.terminate();
            }
            self.shared = Rc::default();
            // What the old worker never took is the caller's to send again (the recovery
            // resends what was not acknowledged): a new worker starts with nothing queued.
            self.outbox.clear();
            if self.pool {
                self.outbox.push(rms_protocol::POOL_MODE.to_string());
            }
            match spawn_worker(&self.shared, &self.wake) {
                Ok(w) => self.worker = Some(w),
                Err(e) => self.shared.borrow_mut().failure = Some(e),
            }
        }
    }
}
