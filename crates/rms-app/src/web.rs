//! The browser side: starts eframe on the page's canvas with the core in a Web Worker,
//! polls the gamepad, saves downloads, reports failures on the page, and exposes a
//! read-only status for tests and scripts (`window.rmsStatus()`, JSON text), and a test
//! hook that kills the worker (`window.rmsCrashWorker("terminate" | "panic")`) to show
//! that the run survives it, and one that panics the page itself (`window.rmsCrashPage()`)
//! to show the crash banner.

use crate::SimApp;
use crate::link::{Crash, WorkerLink};
use eframe::egui;
use std::cell::RefCell;
use std::rc::Rc;
use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;

thread_local! {
    static STATUS: RefCell<String> = RefCell::new("null".to_string());
    /// Replay files read by the page's file input, waiting for the app.
    static UPLOADS: RefCell<Vec<String>> = const { RefCell::new(Vec::new()) };
    /// A crash of the worker asked for by `rmsCrashWorker`, waiting for the app.
    static CRASH: RefCell<Option<Crash>> = const { RefCell::new(None) };
    /// A panic of the page's own frame asked for by `rmsCrashPage`.
    static PAGE_CRASH: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Opens the page's hidden file input; the chosen file's text lands in `UPLOADS`.
fn pick_replay_file() {
    let Some(input) = web_sys::window()
        .and_then(|w| w.document())
        .and_then(|d| d.get_element_by_id("replay-file"))
        .and_then(|e| e.dyn_into::<web_sys::HtmlInputElement>().ok())
    else {
        return;
    };
    let target = input.clone();
    let on_change = Closure::<dyn FnMut()>::new(move || {
        let Some(file) = target.files().and_then(|f| f.get(0)) else { return };
        let Ok(reader) = web_sys::FileReader::new() else { return };
        let r = reader.clone();
        let on_load = Closure::<dyn FnMut()>::new(move || {
            if let Some(text) = r.result().ok().and_then(|v| v.as_string()) {
                UPLOADS.with(|u| u.borrow_mut().push(text));
            }
        });
        reader.set_onload(Some(on_load.as_ref().unchecked_ref()));
        on_load.forget();
        let _ = reader.read_as_text(&file);
        target.set_value("");
    });
    input.set_onchange(Some(on_change.as_ref().unchecked_ref()));
    on_change.forget();
    input.click();
}

/// Shows `message` in the page's error box, with a restart and a dismiss button.
fn show_error(message: &str) {
    web_sys::console::error_1(&message.into());
    let Some(doc) = web_sys::window().and_then(|w| w.document()) else { return };
    if let Some(el) = doc.get_element_by_id("error") {
        el.set_inner_html(&format!(
            "<p>{}</p><button onclick=\"location.reload()\">Restart</button> <button onclick=\"this.parentElement.style.display='none'\">Dismiss</button>",
            message.replace('&', "&amp;").replace('<', "&lt;")
        ));
        let _ = el.set_attribute("style", "display:block");
    }
    if let Some(el) = doc.get_element_by_id("loading") {
        el.remove();
    }
}

/// Gamepad axes `[θ̇, ẋ, ẏ]` from the first connected pad, with a dead zone.
fn gamepad() -> Option<[f64; 3]> {
    let pads = web_sys::window()?.navigator().get_gamepads().ok()?;
    for pad in pads.iter() {
        let Ok(pad) = pad.dyn_into::<web_sys::Gamepad>() else { continue };
        if !pad.connected() {
            continue;
        }
        let axes = pad.axes();
        let axis = |i: u32| {
            let v = axes.get(i).as_f64().unwrap_or(0.0);
            if v.abs() < 0.15 { 0.0 } else { v }
        };
        return Some([-axis(2), axis(0), -axis(1)]);
    }
    None
}

/// Saves a text file through a temporary link.
fn download(name: &str, text: &str) {
    let Some(doc) = web_sys::window().and_then(|w| w.document()) else { return };
    let parts = js_sys::Array::new();
    parts.push(&JsValue::from_str(text));
    let Ok(blob) = web_sys::Blob::new_with_str_sequence(&parts) else { return };
    let Ok(url) = web_sys::Url::create_object_url_with_blob(&blob) else { return };
    if let Ok(a) =
        doc.create_element("a").and_then(|e| e.dyn_into::<web_sys::HtmlAnchorElement>().map_err(|e| e.into()))
    {
        a.set_href(&url);
        a.set_download(name);
        a.click();
    }
    let _ = web_sys::Url::revoke_object_url(&url);
}

/// Where the best attempt per task is kept in the browser's local storage.
const BEST_KEY: &str = "rms-training-best";
/// Where every attempt (the trainee's logbook) is kept in the browser's local storage.
const LOGBOOK_KEY: &str = "rms-training-logbook";
/// Set in the browser's local storage once the tour was seen.
const TOUR_KEY: &str = "rms-tour-done";

fn local_storage() -> Option<web_sys::Storage> {
    web_sys::window()?.local_storage().ok().flatten()
}

/// Writes `query`'s link into the address bar and the clipboard.
fn share(query: &str) {
    let Some(window) = web_sys::window() else { return };
    let location = window.location();
    let url = format!(
        "{}{}?{query}",
        location.origin().unwrap_or_default(),
        location.pathname().unwrap_or_default()
    );
    if let Ok(history) = window.history() {
        let _ = history.replace_state_with_url(&JsValue::NULL, "", Some(&url));
    }
    // The clipboard may be refused (no permission, no focus): the address bar has it.
    let _ = window.navigator().clipboard().write_text(&url);
}

/// The app as the page runs it.
struct WebApp {
    app: SimApp,
}

impl eframe::App for WebApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.app.gamepad = gamepad();
        if let Some(how) = CRASH.with(|c| c.borrow_mut().take()) {
            self.app.crash_runner(how);
        }
        if PAGE_CRASH.with(|c| c.take()) {
            panic!("a crash of the page for a test");
        }
        for text in UPLOADS.with(|u| std::mem::take(&mut *u.borrow_mut())) {
            self.app.load_file(&text);
        }
        self.app.show(ui);
        if std::mem::take(&mut self.app.wants_upload) {
            pick_replay_file();
        }
        for d in self.app.downloads.drain(..) {
            download(&d.name, &d.text);
        }
        if let Some(q) = self.app.wants_link.take() {
            share(&q);
        }
        if std::mem::take(&mut self.app.tour.done_changed)
            && let Some(storage) = local_storage()
        {
            let _ = storage.set_item(TOUR_KEY, "1");
        }
        let debrief = self.app.debrief();
        if std::mem::take(&mut debrief.best_changed)
            && let Some(storage) = local_storage()
        {
            let _ = storage.set_item(BEST_KEY, &rms_protocol::to_json(&debrief.best));
        }
        if std::mem::take(&mut debrief.logbook_changed)
            && let Some(storage) = local_storage()
        {
            let _ = storage.set_item(LOGBOOK_KEY, &rms_protocol::to_json(&debrief.logbook));
        }
        let json = self.app.status_json();
        STATUS.with(|s| *s.borrow_mut() = json);
    }
}

/// Starts the app on the canvas `#sim`.
pub fn start() {
    std::panic::set_hook(Box::new(|info| show_error(&format!("The simulator crashed: {info}"))));
    let Some(window) = web_sys::window() else { return };
    let status = Closure::<dyn Fn() -> String>::new(|| STATUS.with(|s| s.borrow().clone()));
    let _ = js_sys::Reflect::set(&window, &"rmsStatus".into(), status.as_ref());
    status.forget();
    let crash = Closure::<dyn Fn(String) -> String>::new(|how: String| match Crash::parse(&how) {
        Some(c) => {
            CRASH.with(|slot| *slot.borrow_mut() = Some(c));
            "ok".to_string()
        }
        None => format!("unknown crash `{how}`: `terminate` or `panic`"),
    });
    let _ = js_sys::Reflect::set(&window, &"rmsCrashWorker".into(), crash.as_ref());
    crash.forget();
    let crash_page = Closure::<dyn Fn() -> String>::new(|| {
        PAGE_CRASH.with(|c| c.set(true));
        "ok".to_string()
    });
    let _ = js_sys::Reflect::set(&window, &"rmsCrashPage".into(), crash_page.as_ref());
    crash_page.forget();
    let Some(canvas) = window
        .document()
        .and_then(|d| d.get_element_by_id("sim"))
        .and_then(|c| c.dyn_into::<web_sys::HtmlCanvasElement>().ok())
    else {
        show_error("The page has no canvas #sim.");
        return;
    };
    wasm_bindgen_futures::spawn_local(async move {
        let result = eframe::WebRunner::new()
            .start(
                canvas,
                eframe::WebOptions::default(),
                Box::new(|cc| {
                    let ctx = cc.egui_ctx.clone();
                    let wake: Rc<dyn Fn()> =
                        Rc::new(move || ctx.request_repaint_after(crate::app::FRAME_WHILE_FAST));
                    let link = WorkerLink::spawn(wake.clone());
                    // The sweep's pool: the browser's hardware concurrency minus one (the live
                    // run's worker), at least two.
                    let cores = web_sys::window().map_or(2.0, |w| w.navigator().hardware_concurrency());
                    let size = (cores as usize).saturating_sub(1).max(2);
                    let spawn: crate::sweep::Spawner =
                        Box::new(move || Box::new(WorkerLink::spawn_pool(wake.clone())));
                    let mut app = SimApp::new(Box::new(link))
                        .with_wgpu(cc.wgpu_render_state.as_ref())
                        .with_pool(spawn, size);
                    // The trainee's best attempts, kept in this browser.
                    if let Some(text) = local_storage().and_then(|s| s.get_item(BEST_KEY).ok().flatten())
                        && let Some(best) = crate::views::debrief::read_best(&text)
                    {
                        app.debrief().best = best;
                    }
                    // The trainee's logbook: every attempt, across sessions.
                    if let Some(Some(Ok(book))) = local_storage()
                        .and_then(|s| s.get_item(LOGBOOK_KEY).ok().flatten())
                        .map(|text| crate::views::logbook::Logbook::read(&text))
                    {
                        app.debrief().logbook = book;
                    }
                    // The first visit: the tour.
                    if local_storage().is_none_or(|s| s.get_item(TOUR_KEY).ok().flatten().is_none()) {
                        app.tour.open();
                    }
                    // A link opens its setup (`?task=berth`, `?scenario=fig13&controller=rms`, …).
                    let query =
                        web_sys::window().and_then(|w| w.location().search().ok()).unwrap_or_default();
                    if !query.trim_start_matches('?').is_empty() {
                        app.open_link(&query);
                    }
                    Ok(Box::new(WebApp { app }))
                }),
            )
            .await;
        match result {
            Ok(()) => {
                if let Some(el) =
                    web_sys::window().and_then(|w| w.document()).and_then(|d| d.get_element_by_id("loading"))
                {
                    el.remove();
                }
            }
            Err(e) => show_error(&format!(
                "The simulator could not start: {e:?}. It needs WebGL2 or WebGPU; check that hardware acceleration or WebGL is enabled."
            )),
        }
    });
}
