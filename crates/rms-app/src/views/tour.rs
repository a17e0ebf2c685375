//! The first visit's short tour: what the arm and its payload are, how to fly it, what the
//! plots and the gear colours say, and where the tasks and the workbench are. Skippable,
//! and replayed from the Help button.

use crate::probes::Probes;
use eframe::egui;

/// The tour's pages: title and text.
const PAGES: [(&str, &str); 5] = [
    (
        "The arm",
        "A simplified Space Shuttle Remote Manipulator System arm: three links in a plane (shoulder, elbow, wrist), each driven by a motor through a gearbox with backlash, holding a massive payload (21 t, drawn side-on in brown). The grey ghost is where the controller is taking the arm.",
    ),
    (
        "Flying it",
        "The hand controller commands end-effector rates: Q/E turn it (θ̇), A/D or ←/→ move it in x, S/W or ↓/↑ in y; in single-joint mode the same keys drive joints 1 to 3. The on-screen buttons spring back, and a gamepad's sticks work too. Full deflection is the rate limit in force: 3 cm/s with the payload, 37 cm/s without.",
    ),
    (
        "The plots",
        "Commanded against actual end-effector rates, link against motor rate (over the gear ratio N) per joint, the uncommanded motion (actual minus commanded), motor torques against their limits, and gear deflections against the backlash band ±Δ.",
    ),
    (
        "The gear colours",
        "Each joint's dot says its gearbox's state: yellow inside the backlash band (the gears are apart), green engaged, red with the motor at its torque limit.",
    ),
    (
        "Tasks and the workbench",
        "The task menu (under the scenarios) has training tasks with a goal, a score and a debrief; the instructor's panel injects faults; 'Copy link' shares a setup. The Gain sweep tab maps two of the modified controller's gains and tunes them; 'compare with' flies a second controller side by side.",
    ),
];

/// The tour's state.
#[derive(Default)]
pub struct Tour {
    page: Option<usize>,
    /// Set when the tour was finished or skipped (the platform layer remembers it).
    pub done_changed: bool,
}

impl Tour {
    /// Opens the tour at its first page.
    pub fn open(&mut self) {
        self.page = Some(0);
    }

    /// Whether it is showing.
    pub fn is_open(&self) -> bool {
        self.page.is_some()
    }

    /// The tour window, when open.
    pub fn show(&mut self, ctx: &egui::Context, probes: &mut Probes) {
        let Some(page) = self.page else { return };
        let (title, text) = PAGES[page];
        let mut next = Some(page);
        let r = egui::Window::new(format!("Welcome ({} of {}): {title}", page + 1, PAGES.len()))
            .collapsible(false)
            .resizable(false)
            .default_width(420.0)
            .anchor(egui::Align2::CENTER_CENTER, egui::vec2(0.0, 0.0))
            .show(ctx, |ui| {
                ui.label(text);
                ui.add_space(8.0);
                ui.horizontal(|ui| {
                    if page > 0 && ui.button("Back").clicked() {
                        next = Some(page - 1);
                    }
                    let last = page + 1 == PAGES.len();
                    let forward = ui.button(if last { "Start flying" } else { "Next" });
                    probes.mark("tour_next", &forward);
                    if forward.clicked() {
                        next = if last { None } else { Some(page + 1) };
                    }
                    let skip = ui.button("Skip the tour");
                    probes.mark("tour_skip", &skip);
                    if skip.clicked() {
                        next = None;
                    }
                });
            });
        if let Some(r) = r {
            probes.mark("tour", &r.response);
        }
        if next.is_none() {
            self.done_changed = true;
        }
        self.page = next;
    }
}
