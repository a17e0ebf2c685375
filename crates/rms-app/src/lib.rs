//! The simulator's UI, for the browser (core in a Web Worker) and natively (core on a
//! thread), both behind the `rms-protocol` messages.

pub mod analysis;
pub mod app;
pub mod arm_view;
pub mod caution;
pub mod history;
pub mod link;
pub mod probes;
pub mod recovery;
pub mod share;
pub mod state;
pub mod sweep;
pub mod views;
#[cfg(target_arch = "wasm32")]
pub mod web;
pub mod whatif;

pub use app::SimApp;

/// The app as the native window runs it: saves downloads into the working directory.
#[cfg(not(target_arch = "wasm32"))]
pub struct NativeApp {
    app: SimApp,
}

#[cfg(not(target_arch = "wasm32"))]
impl NativeApp {
    /// Wraps the app.
    pub fn new(app: SimApp) -> Self {
        Self { app }
    }
}

#[cfg(not(target_arch = "wasm32"))]
impl eframe::App for NativeApp {
    fn ui(&mut self, ui: &mut eframe::egui::Ui, _frame: &mut eframe::Frame) {
        self.app.show(ui);
        for d in self.app.downloads.drain(..) {
            if let Err(e) = std::fs::write(&d.name, &d.text) {
                eprintln!("cannot save {}: {e}", d.name);
            } else {
                eprintln!("saved {}", d.name);
            }
        }
    }
}
