//! Where the main controls are on screen this frame: published by `window.rmsStatus()` so
//! that browser tests can click them (the egui canvas has no DOM). The views report their
//! controls here by name; nothing in the UI reads it.

use eframe::egui;
use std::collections::BTreeMap;

/// Screen rectangles (points: x, y, width, height) by control name.
#[derive(Debug, Default)]
pub struct Probes {
    rects: BTreeMap<String, [f32; 4]>,
}

impl Probes {
    /// Forgets last frame's rectangles.
    pub fn clear(&mut self) {
        self.rects.clear();
    }

    /// Records where the control `name` is.
    pub fn mark(&mut self, name: &str, response: &egui::Response) {
        let r = response.rect;
        self.rects.insert(name.to_string(), [r.min.x, r.min.y, r.width(), r.height()]);
    }

    /// Records a rectangle or a point (width and height zero) directly.
    pub fn insert(&mut self, name: String, rect: [f32; 4]) {
        self.rects.insert(name, rect);
    }

    /// The rectangles recorded this frame.
    pub fn rects(&self) -> &BTreeMap<String, [f32; 4]> {
        &self.rects
    }
}
