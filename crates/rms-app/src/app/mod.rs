//! The simulator's UI: the [`RunState`] fed by the link, and one view per panel (run,
//! hand controller, controller and gains, readouts, plots, arm). It sends commands over a
//! [`SimLink`] and draws the telemetry it receives; it never steps the simulation itself.

mod access;
mod analysis;
mod arm;
mod session;
mod status;
mod whatif;
mod workbench;

use crate::arm_view::ArmView;
use crate::link::SimLink;
use crate::probes::Probes;
use crate::recovery::Recovering;
use crate::state::RunState;
use crate::sweep::{Spawner, SweepJob, TuneJob};
use crate::views::controller::ControllerView;
use crate::views::debrief::{Debrief, DebriefAction};
use crate::views::hand::HandController;
use crate::views::instructor::{InstructorAction, InstructorView};
use crate::views::plots::PlotsView;
use crate::views::run::RunView;
use crate::views::sweep::SweepView;
use crate::whatif::WhatIf;
use eframe::egui;
use rms_core::ControlSettings;
use rms_protocol::{Command, Speed};

pub use crate::state::Download;
pub use crate::views::hand::KEYS;

/// Adds DejaVu Sans (bundled, `assets/fonts/`) as a fallback of every family, for the
/// symbols egui's default fonts lack (`ẋ`, `ẏ`, `θ̇`, `ℓ`). Call once per context.
pub fn install_fonts(ctx: &egui::Context) {
    let data = egui::FontData::from_static(include_bytes!("../../../../assets/fonts/DejaVuSans.ttf"));
    let families = [egui::FontFamily::Proportional, egui::FontFamily::Monospace]
        .map(|family| egui::epaint::text::InsertFontFamily {
            family,
            priority: egui::epaint::text::FontPriority::Lowest,
        })
        .to_vec();
    ctx.add_font(egui::epaint::text::FontInsert { name: "DejaVuSans".into(), data, families });
}

/// The application: the run's state, the views, the link.
pub struct SimApp {
    link: Recovering,
    state: RunState,
    hand: HandController,
    controller: ControllerView,
    run: RunView,
    plots: PlotsView,
    view: ArmView,
    probes: Probes,
    /// The latest what-if comparison, once the user changed a setting.
    whatif: Option<WhatIf>,
    /// The Analysis tab's operating point and linear models.
    analysis: crate::analysis::Analysis,
    /// A change waiting for the run's recording, `(before, after)`.
    pending: Option<(ControlSettings, ControlSettings)>,
    /// A recording has been asked for.
    awaiting: bool,
    /// Gamepad axes `[θ̇, ẋ, ẏ]` in `[-1, 1]`, polled by the platform layer.
    pub gamepad: Option<[f64; 3]>,
    /// Files the user asked for, to be saved by the platform layer.
    pub downloads: Vec<Download>,
    /// Set when the user asks to load a replay or a logbook file; the platform layer opens
    /// a picker and hands the text to [`SimApp::load_file`].
    pub wants_upload: bool,
    fonts_installed: bool,
    /// Which panel the centre shows.
    tab: Tab,
    sweep_view: SweepView,
    /// The latest sweep.
    sweep: Option<SweepJob>,
    /// The latest tuning.
    tune: Option<TuneJob>,
    /// Makes the sweep's pool workers, and how many; none: the sweep panel says so.
    pool: Option<(Spawner, usize)>,
    /// The training task's heads-up line and debrief.
    debrief: Debrief,
    instructor: InstructorView,
    /// The first visit's tour (the platform layer opens it and remembers it was seen).
    pub tour: crate::views::tour::Tour,
    /// Every fault sent to this run (by its link or the instructor), with its time: what a
    /// shared link carries.
    faults_sent: Vec<rms_core::fault::Scheduled>,
    /// The parameter set last sent to the worker (the report's until a sweep cell of a
    /// model error is loaded).
    params_sent: rms_core::Params,
    /// The numerical scheme scenarios and tasks are run under: the default, or the one a
    /// link opened (a link made before links carried it: the fixed scheme).
    scheme: rms_core::Scheme,
    /// How many worker recoveries the readouts have been told of.
    recoveries_seen: usize,
    /// Set when the user asked for a link to this setup: its query, for the platform layer
    /// (the page copies the URL).
    pub wants_link: Option<String>,
}

/// The centre's panels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tab {
    /// The live plots.
    Plots,
    /// The gain sweep's heat map.
    Sweep,
    /// The closed loop linearized at the run's state: poles, Bode, margins, passivity.
    Analysis,
    /// The instructor's panel, over the live plots.
    Instructor,
}

/// Time between frames while the simulation runs as fast as possible: the platform
/// layer's wake-up on new telemetry also waits this long.
pub const FRAME_WHILE_FAST: std::time::Duration = std::time::Duration::from_millis(100);

/// Length of the end-effector trail in the arm view, s.
const TRAIL_SECONDS: f64 = 20.0;

impl SimApp {
    /// One frame of the whole UI.
    pub fn show(&mut self, ui: &mut egui::Ui) {
        if !self.fonts_installed {
            // Before any text is laid out, so that it applies from this frame on.
            install_fonts(ui.ctx());
            self.fonts_installed = true;
        }
        self.link.tick(crate::recovery::wall_clock());
        self.receive();
        self.probes.clear();
        if let Some(failure) = self.link.failure() {
            egui::CentralPanel::default().show(ui, |ui| {
                ui.colored_label(egui::Color32::RED, failure);
                if ui.button("Restart the simulation").clicked() {
                    self.link.restart();
                    let name = self.state.scenario.clone();
                    self.load_scenario(&name);
                }
            });
            return;
        }
        let keys = HandController::keys(ui.ctx());
        let mut actions = Vec::new();
        let mut change = None;
        let mut instructed = None;
        let strip = egui::Panel::top("caution")
            .show(ui, |ui| crate::views::brief::caution_strip(ui, &self.state, &mut self.probes));
        self.probes.mark("panel_caution", &strip.response);
        let left = egui::Panel::left("controls").resizable(false).default_size(300.0).show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                actions = self.run.show(ui, &self.state, &mut self.link, &mut self.probes);
                ui.separator();
                self.hand.show(ui, keys, self.gamepad, &self.state, &mut self.link);
                ui.separator();
                change =
                    self.controller.show(ui, self.state.status.as_ref(), &mut self.link, &mut self.probes);
            });
        });
        self.probes.mark("panel_controls", &left.response);
        self.act(actions);
        if std::mem::take(&mut self.controller.compared) {
            // The run restarts beside B: a what-if of the run before no longer holds.
            self.forget_whatif();
        }
        if let Some(change) = change {
            self.what_if(change);
        }
        let top = egui::Panel::top("readouts").show(ui, |ui| {
            if let Some(action) = crate::views::readouts::show(ui, &self.state) {
                self.readout(action);
            }
            if let Some(w) = &self.whatif
                && crate::views::readouts::whatif(ui, w)
            {
                self.whatif = None;
            }
        });
        self.probes.mark("readouts", &top.response);
        // The arm view takes the room there is: a third of the width on a wide screen.
        let width = (0.3 * ui.available_width()).clamp(360.0, 640.0);
        let right = egui::Panel::right("arm").resizable(false).exact_size(width).show(ui, |ui| {
            crate::views::brief::task_brief(ui, &self.state, &mut self.probes);
            self.state.history.prepare();
            self.arm_view(ui)
        });
        self.probes.mark("panel_arm", &right.response);
        let mut sweep_action = None;
        let mut analysis_action = None;
        let central = egui::CentralPanel::default().show(ui, |ui| {
            ui.horizontal(|ui| {
                for (tab, label, probe) in [
                    (Tab::Plots, "Plots", "tab_plots"),
                    (Tab::Sweep, "Gain sweep", "tab_sweep"),
                    (Tab::Analysis, "Analysis", "tab_analysis"),
                    (Tab::Instructor, "Instructor: faults", "instructor"),
                ] {
                    let r = ui.selectable_value(&mut self.tab, tab, label);
                    self.probes.mark(probe, &r);
                }
            });
            ui.separator();
            if self.tab == Tab::Instructor {
                instructed = self.instructor.show(ui, self.state.status.as_ref(), &mut self.probes);
            }
            match self.tab {
                Tab::Plots | Tab::Instructor => {
                    self.state.history.prepare();
                    self.state.twin_history.prepare();
                    if let Some(w) = &mut self.whatif {
                        w.before.history.prepare();
                        w.after.history.prepare();
                    }
                    let ghosts = self.whatif.as_ref().map(|w| (&w.before.history, &w.after.history));
                    self.plots.show(ui, &self.state, ghosts, &mut self.probes)
                }
                Tab::Analysis => {
                    self.state.history.prepare();
                    analysis_action = crate::views::analysis::show(
                        ui,
                        &self.analysis,
                        &self.state.history,
                        &mut self.probes,
                    );
                }
                Tab::Sweep => {
                    sweep_action = self.sweep_view.show(
                        ui,
                        self.sweep.as_ref(),
                        self.tune.as_ref(),
                        &self.state.scenario,
                        crate::recovery::wall_clock(),
                        &mut self.probes,
                    );
                }
            }
        });
        self.probes.mark("panel_tabs", &central.response);
        match instructed {
            Some(InstructorAction::Schedule(f)) => self.send_fault(f),
            Some(InstructorAction::Clear) => {
                self.link.send(&Command::Fault { fault: None, at: None });
                self.faults_sent.clear();
            }
            None => {}
        }
        if let Some(a) = sweep_action {
            self.sweep_action(a);
        }
        self.analysis_frame(analysis_action);
        if self.tab == Tab::Analysis && self.analysis.busy() {
            ui.ctx().request_repaint();
        }
        self.debrief.update(&self.state, &mut self.link);
        self.debrief.tick();
        if self.debrief.busy() {
            ui.ctx().request_repaint();
        }
        self.tour.show(ui.ctx(), &mut self.probes);
        let (action, download) = self.debrief.show(ui.ctx(), &self.state, &mut self.probes);
        self.downloads.extend(download);
        match action {
            Some(DebriefAction::FlyAgain(name)) => self.load_task(&name),
            Some(DebriefAction::Import) => self.wants_upload = true,
            None => {}
        }
        if self.whatif.as_ref().is_some_and(|w| !w.done) {
            ui.ctx().request_repaint();
        }
        if self.sweep.as_ref().is_some_and(|j| !j.is_over())
            || self.tune.as_ref().is_some_and(|t| !t.is_over())
        {
            // The pool needs the cores more than the page needs frames: the progress and
            // the map are redrawn four times a second (and on input).
            ui.ctx().request_repaint_after(std::time::Duration::from_millis(250));
        } else if self.run.speed() == Speed::AsFastAsPossible {
            // Fast forward: fewer frames leave the CPU to the simulation (input still
            // repaints at once).
            ui.ctx().request_repaint_after(FRAME_WHILE_FAST);
        } else {
            ui.ctx().request_repaint();
        }
    }
}

impl eframe::App for SimApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.show(ui);
    }
}
