//! The training task's heads-up line while flying, and its debrief once the task ends
//! (passed, failed, timed out): the score sheet against the trainee's best attempt (kept
//! by the platform layer: the browser's local storage) and the task's reference flight,
//! and every attempt of the session as a replay to download.

use crate::link::SimLink;
use crate::probes::Probes;
use crate::state::{Download, RunState};
use eframe::egui;
use rms_core::task::{Sheet, State};
use rms_protocol::Command;
use std::collections::BTreeMap;

/// The sheet's rows as the debrief shows them: `(measure, value)`.
fn rows(x: &Sheet) -> [(&'static str, String); 11] {
    [
        ("score (grade)", format!("{:.1} ({})", x.score, x.grade)),
        ("time", format!("{:.1} s", x.elapsed_s)),
        ("path / straight line", format!("{:.2} / {:.2} m", x.path_m, x.straight_m)),
        ("peak uncommanded motion", format!("{:.3} m", x.peak_uncommanded_m)),
        ("at the torque limit", format!("{:.1} s", x.torque_limit_s)),
        ("rate-limit saturation", format!("{:.1} s", x.rate_limit_s)),
        ("in keep-out zones", format!("{:.2} s", x.keep_out_s)),
        ("final error", format!("{:.2} tolerances", x.final_error)),
        ("hand-controller inputs", format!("{}", x.inputs)),
        ("multi-axis inputs", format!("{:.0} %", 100.0 * x.multi_axis)),
        ("roughness (lower is smoother)", format!("{:.2}", x.roughness)),
    ]
}

/// One attempt at a task: its sheet and, once it came, its recording.
#[derive(Debug, Clone)]
pub struct Attempt {
    /// The task's name.
    pub task: String,
    /// How it went.
    pub sheet: Sheet,
    /// The flight as a replay file (JSON text), once recorded.
    pub replay: Option<String>,
}

/// What the debrief asks the app to do.
#[derive(Debug, Clone, PartialEq)]
pub enum DebriefAction {
    /// Fly the task again from its start.
    FlyAgain(String),
}

/// The debrief's state.
#[derive(Default)]
pub struct Debrief {
    /// The task of the flight under way.
    current: Option<String>,
    /// The reference flight's sheet, per task.
    reference: BTreeMap<String, Option<Sheet>>,
    /// The best passed attempt per task.
    pub best: BTreeMap<String, Sheet>,
    /// Set when `best` changed (the platform layer saves it and clears this).
    pub best_changed: bool,
    /// The session's attempts, oldest first.
    pub attempts: Vec<Attempt>,
    /// The current flight's end was recorded (its attempt kept).
    ended: bool,
    /// A recording has been asked for the latest attempt.
    awaiting: bool,
    /// The new flight's sheet has been seen flying (until then a sheet is the flight
    /// before's, still in the status).
    flying: bool,
    open: bool,
}

impl Debrief {
    /// A new flight of `task` begins.
    pub fn start(&mut self, task: &str) {
        self.current = Some(task.to_string());
        self.ended = false;
        self.flying = false;
        self.open = false;
        self.reference.entry(task.to_string()).or_insert_with(|| rms_protocol::reference_sheet(task));
    }

    /// The run is no task's.
    pub fn stop(&mut self) {
        self.current = None;
        self.open = false;
    }

    /// Whether the debrief is showing.
    pub fn is_open(&self) -> bool {
        self.open
    }

    /// Whether the app should hand over the run's recording (asked for by the debrief).
    pub fn wants_recording(&self) -> bool {
        self.awaiting
    }

    /// The latest attempt's recording came.
    pub fn recorded(&mut self, replay: &rms_protocol::Replay) {
        self.awaiting = false;
        if let Some(a) = self.attempts.last_mut() {
            a.replay = Some(rms_protocol::to_json(replay));
        }
    }

    /// Watches the run: when its task ends, keeps the attempt, asks for its recording,
    /// updates the best, and opens the debrief.
    pub fn update(&mut self, state: &RunState, link: &mut dyn SimLink) {
        let (Some(task), Some(sheet)) = (&self.current, state.sheet()) else { return };
        if sheet.state == State::Flying {
            self.flying = true;
            return;
        }
        if self.ended || !self.flying {
            return;
        }
        self.ended = true;
        self.open = true;
        self.attempts.push(Attempt { task: task.clone(), sheet: sheet.clone(), replay: None });
        link.send(&Command::Recording);
        self.awaiting = true;
        let better = self.best.get(task).is_none_or(|b| sheet.score > b.score);
        if sheet.state == State::Passed && better {
            self.best.insert(task.clone(), sheet.clone());
            self.best_changed = true;
        }
    }

    /// The heads-up line: the task's state, time, score so far and hint.
    pub fn heads_up(ui: &mut egui::Ui, state: &RunState) {
        let (Some(task), Some(sheet)) = (&state.task, state.sheet()) else { return };
        let progress = match &task.goal {
            rms_core::task::Goal::Waypoints { points, .. } => {
                format!(" · waypoint {} of {}", (sheet.waypoints + 1).min(points.len()), points.len())
            }
            _ => String::new(),
        };
        ui.horizontal_wrapped(|ui| {
            ui.colored_label(
                egui::Color32::from_rgb(120, 220, 140),
                format!(
                    "Task: {} · {} · {:.1} of {:.0} s · score {:.0} ({}){progress}",
                    task.title,
                    sheet.state.name().replace('_', " "),
                    sheet.elapsed_s,
                    task.time_limit(),
                    sheet.score,
                    sheet.grade
                ),
            );
            ui.label(format!("Hint: {}", task.hint));
        });
    }

    /// The debrief window; returns what the user asked for, and a download when they
    /// saved the flight.
    pub fn show(
        &mut self,
        ctx: &egui::Context,
        state: &RunState,
        probes: &mut Probes,
    ) -> (Option<DebriefAction>, Option<Download>) {
        let mut action = None;
        let mut download = None;
        let (Some(task), Some(attempt)) = (&state.task, self.attempts.last()) else { return (None, None) };
        if !self.open || attempt.task != task.name {
            return (None, None);
        }
        let best = self.best.get(&task.name).cloned();
        let reference = self.reference.get(&task.name).cloned().flatten();
        let mut open = self.open;
        let response = egui::Window::new(format!("Debrief: {}", task.title))
            .open(&mut open)
            .collapsible(false)
            .default_width(520.0)
            .show(ctx, |ui| {
                let s = &attempt.sheet;
                let verdict = match &s.state {
                    State::Passed => "Passed".to_string(),
                    State::Failed { reason } => format!("Failed: {reason}"),
                    State::TimedOut => "Timed out".to_string(),
                    State::Flying => "Flying".to_string(),
                };
                ui.heading(format!("{verdict} — score {:.0}, grade {}", s.score, s.grade));
                let (this, best, reference) =
                    (rows(s), best.as_ref().map(rows), reference.as_ref().map(rows));
                egui::Grid::new("debrief").striped(true).num_columns(4).show(ui, |ui| {
                    for h in ["", "this flight", "your best", "reference flight"] {
                        ui.strong(h);
                    }
                    ui.end_row();
                    for (i, (name, value)) in this.iter().enumerate() {
                        ui.label(*name);
                        ui.label(value);
                        for other in [&best, &reference] {
                            ui.label(other.as_ref().map_or("—", |r| r[i].1.as_str()));
                        }
                        ui.end_row();
                    }
                });
                if !s.faults.is_empty() {
                    let f: Vec<String> =
                        s.faults.iter().map(|(t, f)| format!("{} at {t:.1} s", f.label())).collect();
                    ui.label(format!("Faults: {} (marked in the plots)", f.join(", ")));
                }
                ui.small(
                    "The plots behind this window show the flight; the best attempt is kept in this browser.",
                );
                ui.horizontal(|ui| {
                    let again = ui.button("Fly again");
                    probes.mark("debrief_again", &again);
                    if again.clicked() {
                        action = Some(DebriefAction::FlyAgain(task.name.clone()));
                    }
                    let save =
                        ui.add_enabled(attempt.replay.is_some(), egui::Button::new("Download this flight"));
                    probes.mark("debrief_download", &save);
                    if save.clicked()
                        && let Some(text) = &attempt.replay
                    {
                        let n = self.attempts.iter().filter(|a| a.task == task.name).count();
                        download = Some(Download {
                            name: format!("{}-attempt-{n}.flight.json", task.name),
                            text: text.clone(),
                        });
                    }
                });
                let earlier: Vec<&Attempt> = self.attempts.iter().filter(|a| a.task == task.name).collect();
                if earlier.len() > 1 {
                    ui.collapsing(format!("This session's {} attempts", earlier.len()), |ui| {
                        for (i, a) in earlier.iter().enumerate() {
                            ui.label(format!(
                                "{}: {} — {:.0} ({}) in {:.1} s",
                                i + 1,
                                a.sheet.state.name(),
                                a.sheet.score,
                                a.sheet.grade,
                                a.sheet.elapsed_s
                            ));
                        }
                    });
                }
            });
        if let Some(r) = response {
            probes.mark("debrief", &r.response);
        }
        self.open = open && action.is_none();
        (action, download)
    }
}
