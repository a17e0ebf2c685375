//! The run: the scenario menu, run, pause, step and reset, the speed, export and replay.

use crate::link::SimLink;
use crate::probes::Probes;
use crate::state::{RunState, scenario_title};
use eframe::egui;
use rms_protocol::{Command, SCENARIOS, Speed};
use std::sync::OnceLock;

/// What the user asked of the run that the app itself carries out.
#[derive(Debug, Clone, PartialEq)]
pub enum RunAction {
    /// Load a bundled scenario by name.
    LoadScenario(&'static str),
    /// Load a bundled training task by name.
    LoadTask(&'static str),
    /// Make a link to this setup (the page copies it).
    CopyLink,
    /// Show the tour again.
    Help,
    /// Load this replay file's text.
    LoadReplay(String),
    /// Open the platform's file picker for a replay (the page).
    PickReplay,
    /// The run restarts: forget its plots.
    Restarted,
    /// Something the user asked for failed.
    Error(String),
}

/// Every bundled scenario's menu entry, computed once.
fn titles() -> &'static [(&'static str, String)] {
    static TITLES: OnceLock<Vec<(&'static str, String)>> = OnceLock::new();
    TITLES.get_or_init(|| SCENARIOS.iter().map(|(name, _)| (*name, scenario_title(name))).collect())
}

/// Every bundled task's menu entry, computed once.
fn task_titles() -> &'static [(&'static str, String)] {
    static TITLES: OnceLock<Vec<(&'static str, String)>> = OnceLock::new();
    TITLES.get_or_init(|| {
        rms_protocol::TASKS
            .iter()
            .filter_map(|(name, _, _)| {
                rms_protocol::task(name).map(|t| (*name, format!("task: {}", t.title)))
            })
            .collect()
    })
}

/// The run panel's own state.
#[derive(Default)]
pub struct RunView {
    speed: Speed,
    /// Path typed for loading a replay natively.
    replay_path: String,
}

impl RunView {
    /// The speed chosen.
    pub fn speed(&self) -> Speed {
        self.speed
    }

    /// The panel; returns what the app must do.
    pub fn show(
        &mut self,
        ui: &mut egui::Ui,
        state: &RunState,
        link: &mut dyn SimLink,
        probes: &mut Probes,
    ) -> Vec<RunAction> {
        let mut actions = Vec::new();
        ui.horizontal(|ui| {
            ui.heading("Run");
            let help = ui.button("Help").on_hover_text("The short tour of the page");
            probes.mark("help", &help);
            if help.clicked() {
                actions.push(RunAction::Help);
            }
        });
        // The run's own title; once the user changed its settings it no longer is the
        // scenario's case, and says so.
        let title = if state.modified() {
            format!("{} (settings changed)", state.title)
        } else {
            state.title.clone()
        };
        let mut items = Vec::new();
        let label = format!("scenario: {title}");
        let combo = egui::ComboBox::from_id_salt("scenario")
            .width(260.0)
            .height(900.0)
            .selected_text(title)
            .show_ui(ui, |ui| {
                for (name, title) in titles() {
                    let r = ui.selectable_label(state.scenario == *name, title);
                    if r.clicked() {
                        actions.push(RunAction::LoadScenario(name));
                    }
                    items.push((format!("scenario_{name}"), r));
                }
            });
        combo.response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::ComboBox, true, &label));
        probes.mark("scenario", &combo.response);
        for (name, r) in items {
            probes.mark(&name, &r);
        }
        // The training tasks, beside the scenarios.
        let mut items = Vec::new();
        let current = state.task.as_ref().map_or("training task: none".to_string(), |t| t.title.clone());
        let combo =
            egui::ComboBox::from_id_salt("task").width(260.0).selected_text(current).show_ui(ui, |ui| {
                for (name, title) in task_titles() {
                    let r = ui.selectable_label(state.task.as_ref().is_some_and(|t| t.name == *name), title);
                    if r.clicked() {
                        actions.push(RunAction::LoadTask(name));
                    }
                    items.push((format!("task_{name}"), r));
                }
            });
        combo.response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::ComboBox, true, "training task"));
        probes.mark("task", &combo.response);
        for (name, r) in items {
            probes.mark(&name, &r);
        }
        ui.horizontal(|ui| {
            let running = state.status.as_ref().is_some_and(|s| s.running);
            let run_pause = ui.button(if running { "Pause" } else { "Run" });
            probes.mark("run_pause", &run_pause);
            if run_pause.clicked() {
                link.send(if running { &Command::Pause } else { &Command::Run });
            }
            if ui.button("Step").clicked() {
                link.send(&Command::Step { samples: 1 });
            }
            if ui.button("Reset").clicked() {
                actions.push(RunAction::Restarted);
                link.send(&Command::Reset);
            }
        });
        let mut speed = self.speed;
        let buttons = ui
            .horizontal_wrapped(|ui| {
                ui.label("Speed");
                Speed::CHOICES
                    .map(|choice| (choice.label(), ui.selectable_value(&mut speed, choice, choice.label())))
            })
            .inner;
        for (label, r) in buttons {
            probes.mark(&format!("speed_{label}"), &r);
        }
        if speed != self.speed {
            self.speed = speed;
            link.send(&Command::Speed { speed });
        }
        let (csv, replay, share) = ui
            .horizontal(|ui| {
                let share = ui.button("Copy link").on_hover_text(
                    "A link that opens this setup: the scenario or task, the controller, the gains and the faults",
                );
                (ui.button("Export CSV"), ui.button("Export replay"), share)
            })
            .inner;
        probes.mark("copy_link", &share);
        if share.clicked() {
            actions.push(RunAction::CopyLink);
        }
        if let Some(q) = &state.shared {
            ui.small(format!("Link: ?{q}"));
        }
        if csv.clicked() {
            link.send(&Command::ExportCsv);
        }
        if replay.clicked() {
            link.send(&Command::ExportReplay);
        }
        probes.mark("export_csv", &csv);
        probes.mark("export_replay", &replay);
        if cfg!(target_arch = "wasm32") {
            let load = ui.button("Load replay…");
            if load.clicked() {
                actions.push(RunAction::PickReplay);
            }
            probes.mark("load_replay", &load);
        } else {
            ui.horizontal(|ui| {
                ui.add(
                    egui::TextEdit::singleline(&mut self.replay_path)
                        .hint_text("replay.json")
                        .desired_width(150.0),
                );
                if ui.button("Load replay").clicked() {
                    match std::fs::read_to_string(&self.replay_path) {
                        Ok(text) => actions.push(RunAction::LoadReplay(text)),
                        Err(e) => {
                            actions.push(RunAction::Error(format!("cannot read {}: {e}", self.replay_path)))
                        }
                    }
                }
            });
        }
        actions
    }
}
