//! The training task's heads-up line while flying, and its debrief once the task ends
//! (passed, failed, timed out): the score sheet against the trainee's best attempt (kept
//! by the platform layer: the browser's local storage, with its flight) and the task's
//! reference flight; the three flights' end-effector tracks over the task's goal and
//! zones, this flight's inputs and faults marked on its track; and every attempt of the
//! session as a replay to download. Each track comes from flying the recording again
//! (the same bits as the live run), so the debrief also shows that the replay scores
//! what the page scored. Flights are flown again on the UI thread a few milliseconds per
//! frame ([`Debrief::tick`]), so that a long one does not hold a frame up.

use super::logbook::{Logbook, Logged};
use crate::caution::Caution;
use crate::link::SimLink;
use crate::probes::Probes;
use crate::state::{Download, RunState};
use eframe::egui;
use egui_plot::{Legend, Line, LineStyle, MarkerShape, Plot, PlotPoints, Points, Polygon};
use rms_core::{Action, Params};
use rms_protocol::{Command, Replay};
use rms_tasks::{Goal, Mark, Marked, Sheet, State, Task, Traced, Tracer};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The sheet's rows as the debrief shows them: `(measure, value)`.
fn rows(x: &Sheet) -> [(&'static str, String); 11] {
    [
        ("score (grade)", format!("{:.1} ({})", x.score, x.grade)),
        ("time", format!("{:.1} s", x.elapsed_s)),
        ("path / straight line", format!("{:.2} / {:.2} m", x.path_m, x.straight_m)),
        ("peak uncommanded motion", format!("{:.1} mm", 1e3 * x.peak_uncommanded_m)),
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
    /// The recording flown again: its sheet, track and events (or why it could not be).
    pub traced: Option<Result<Traced, String>>,
    /// The caution-and-warning lamps of the flight: each lit how many times, for how long
    /// in all (s).
    pub cautions: Vec<(Caution, usize, f64)>,
}

/// The debrief's pages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
enum Page {
    /// The score's deductions and the sheet against the best and the reference.
    #[default]
    Score,
    /// The three categories, measure by measure.
    Skills,
    /// The tracks over the goal and the zones.
    Tracks,
    /// Every attempt at the task, across sessions.
    Progress,
}

/// The best attempt at a task, as the browser keeps it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Best {
    /// Its sheet.
    pub sheet: Sheet,
    /// Its flight (a replay file's JSON text), once recorded.
    #[serde(default)]
    pub flight: Option<String>,
}

/// Reads the best attempts as kept: `{task: Best}`, or the older `{task: Sheet}`.
pub fn read_best(text: &str) -> Option<BTreeMap<String, Best>> {
    serde_json::from_str(text).ok().or_else(|| {
        let sheets: BTreeMap<String, Sheet> = serde_json::from_str(text).ok()?;
        Some(sheets.into_iter().map(|(k, sheet)| (k, Best { sheet, flight: None })).collect())
    })
}

/// A recorded flight of the bundled task `name`, to fly again.
fn tracer(name: &str, flight: &Replay) -> Result<Tracer, String> {
    let task = rms_protocol::task(name).ok_or_else(|| format!("no task `{name}`"))?;
    rms_protocol::replay_tracer(&task, &Params::default(), flight).map_err(|e| e.to_string())
}

/// How long a frame flies flights again at most, s (then the slice under way ends it).
const FRAME_BUDGET_S: f64 = 0.008;
/// Samples flown between two readings of the clock.
const SLICE: u64 = 50;

/// Which flight a tracer flies again.
#[derive(Debug, Clone, PartialEq)]
enum Which {
    /// A task's reference flight.
    Reference(String),
    /// The best attempt's flight at a task.
    Best(String),
    /// The session's attempt of this index.
    Attempt(usize),
}

/// What the debrief asks the app to do.
#[derive(Debug, Clone, PartialEq)]
pub enum DebriefAction {
    /// Fly the task again from its start.
    FlyAgain(String),
    /// Open a logbook file to import.
    Import,
}

/// The debrief's state.
#[derive(Default)]
pub struct Debrief {
    /// The task of the flight under way.
    current: Option<String>,
    /// The reference flight, flown again, per task.
    reference: BTreeMap<String, Option<Traced>>,
    /// The best passed attempt per task.
    pub best: BTreeMap<String, Best>,
    /// The best attempts' flights, flown again (per task, as far as asked for).
    best_traced: BTreeMap<String, Option<Traced>>,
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
    /// Flights being flown again, first come first flown.
    queue: Vec<(Which, Result<Tracer, String>)>,
    /// The longest a frame spent flying flights again, s.
    pub slowest_frame_s: f64,
    /// Every attempt across sessions (the platform layer keeps it).
    pub logbook: Logbook,
    /// Set when the logbook changed (the platform layer saves it and clears this).
    pub logbook_changed: bool,
    page: Page,
}

impl Debrief {
    /// A new flight of `task` begins.
    pub fn start(&mut self, task: &str) {
        self.current = Some(task.to_string());
        self.ended = false;
        self.flying = false;
        self.open = false;
        let which = Which::Reference(task.to_string());
        if !self.reference.contains_key(task) && !self.queued(&which) {
            match rms_protocol::reference_tracer(task) {
                Some(t) => self.queue.push((which, Ok(t))),
                None => {
                    self.reference.insert(task.to_string(), None);
                }
            }
        }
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

    /// Whether `which` is being flown again.
    fn queued(&self, which: &Which) -> bool {
        self.queue.iter().any(|(w, _)| w == which)
    }

    /// Whether flights are being flown again (the app then keeps the frames coming).
    pub fn busy(&self) -> bool {
        !self.queue.is_empty()
    }

    /// Flies the queued flights again for at most [`FRAME_BUDGET_S`] of this frame, and
    /// keeps what finished.
    pub fn tick(&mut self) {
        let t0 = crate::recovery::wall_clock();
        while let Some((_, tracer)) = self.queue.first_mut() {
            let done = match tracer {
                Ok(t) => t.advance(SLICE).map(|r| r.map_err(|e| e.to_string())),
                Err(e) => Some(Err(e.clone())),
            };
            if let Some(traced) = done {
                let (which, _) = self.queue.remove(0);
                self.keep(which, traced);
            }
            if crate::recovery::wall_clock() - t0 > FRAME_BUDGET_S {
                break;
            }
        }
        self.slowest_frame_s = self.slowest_frame_s.max(crate::recovery::wall_clock() - t0);
    }

    fn keep(&mut self, which: Which, traced: Result<Traced, String>) {
        match which {
            Which::Reference(task) => {
                let reference = traced.ok();
                if let Some(r) = &reference {
                    // Attempts that ended before the reference was flown get their marks now.
                    for a in self.logbook.attempts.iter_mut().filter(|a| a.task == task && a.marks.is_none())
                    {
                        a.marks = Some(marks(&a.sheet, &r.sheet));
                        self.logbook_changed = true;
                    }
                }
                self.reference.insert(task, reference);
            }
            Which::Best(task) => {
                self.best_traced.insert(task, traced.ok());
            }
            Which::Attempt(i) => {
                let Some(a) = self.attempts.get_mut(i) else { return };
                // The best attempt's flight, flown here: the best's track too.
                if self.best.get(&a.task).is_some_and(|b| b.flight.is_some() && b.flight == a.replay) {
                    self.best_traced.insert(a.task.clone(), traced.as_ref().ok().cloned());
                }
                a.traced = Some(traced);
            }
        }
    }

    /// The latest attempt's recording came: it is flown again for its track, and kept
    /// with the best attempt when it is the best.
    pub fn recorded(&mut self, replay: &rms_protocol::Replay) {
        self.awaiting = false;
        let Some(index) = self.attempts.len().checked_sub(1) else { return };
        let a = &mut self.attempts[index];
        let text = rms_protocol::to_json(replay);
        if let Some(best) = self.best.get_mut(&a.task)
            && best.sheet == a.sheet
            && best.flight.is_none()
        {
            best.flight = Some(text.clone());
            self.best_changed = true;
        }
        self.queue.push((Which::Attempt(index), tracer(&a.task, replay)));
        a.replay = Some(text);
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
        self.page = Page::Score;
        let cautions = state.cautions.summary();
        self.attempts.push(Attempt {
            task: task.clone(),
            sheet: sheet.clone(),
            replay: None,
            traced: None,
            cautions,
        });
        let marks = self.reference_sheet(task).map(|r| marks(sheet, r));
        self.logbook.attempts.push(Logged { task: task.clone(), sheet: sheet.clone(), marks });
        self.logbook_changed = true;
        link.send(&Command::Recording);
        self.awaiting = true;
        let better = self.best.get(task).is_none_or(|b| sheet.score > b.sheet.score);
        if sheet.state == State::Passed && better {
            self.best.insert(task.clone(), Best { sheet: sheet.clone(), flight: None });
            self.best_traced.remove(task);
            self.queue.retain(|(w, _)| *w != Which::Best(task.clone()));
            self.best_changed = true;
        }
    }

    /// The reference flight's sheet of `task`, once it has been flown again.
    pub fn reference_sheet(&self, task: &str) -> Option<&Sheet> {
        self.reference.get(task)?.as_ref().map(|r| &r.sheet)
    }

    /// The latest attempt at `task` of this session, marked against the reference flight
    /// (once it has been flown again).
    pub fn marked(&self, task: &str) -> Option<[Marked; 3]> {
        let a = self.attempts.iter().rev().find(|a| a.task == task)?;
        Some(rms_tasks::categories(&a.sheet, self.reference_sheet(task)?))
    }

    /// Adds a logbook's attempts (an instructor's file, another browser's): how many were new.
    pub fn import(&mut self, book: Logbook) -> usize {
        let n = self.logbook.merge(book);
        self.logbook_changed |= n > 0;
        n
    }

    /// The latest attempt's recording flown again: its score and the number of points of
    /// its track (`None` until it came; an error where it could not be flown).
    pub fn replayed(&self) -> Option<Result<(f64, usize), String>> {
        let traced = self.attempts.last()?.traced.as_ref()?;
        Some(traced.as_ref().map(|t| (t.sheet.score, t.track.len())).map_err(Clone::clone))
    }

    /// The tracks the debrief drew for `task`: this flight's, the best's and the
    /// reference's point counts (0 where there is none, or not yet).
    pub fn tracks(&self, task: &str) -> [usize; 3] {
        let len = |t: Option<&Traced>| t.map_or(0, |t| t.track.len());
        let this =
            self.attempts.last().filter(|a| a.task == task).and_then(|a| a.traced.as_ref()?.as_ref().ok());
        let best = self.best_traced.get(task).and_then(Option::as_ref);
        [len(this), len(best), len(self.reference.get(task).and_then(Option::as_ref))]
    }

    /// The best attempt's flight at `task`, flown again (once; `None` until it has been).
    fn best_flight(&mut self, task: &str) -> Option<Traced> {
        let which = Which::Best(task.to_string());
        let flight = self.best.get(task)?.flight.clone()?;
        let attempt = self.attempts.iter().position(|a| a.task == task && a.replay.as_ref() == Some(&flight));
        let flying = attempt.is_some_and(|i| self.queued(&Which::Attempt(i)));
        if !self.best_traced.contains_key(task) && !self.queued(&which) && !flying {
            let traced =
                rms_core::json::from_str(&flight).map_err(|e| e.to_string()).and_then(|f| tracer(task, &f));
            self.queue.push((which, traced));
        }
        self.best_traced.get(task).cloned().flatten()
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
        let Some(task) = &state.task else { return (None, None) };
        if !self.open || self.attempts.last().is_none_or(|a| a.task != task.name) {
            return (None, None);
        }
        let best_flight = self.best_flight(&task.name);
        let Some(attempt) = self.attempts.last() else { return (None, None) };
        let best = self.best.get(&task.name).map(|b| b.sheet.clone());
        let reference_flight = self.reference.get(&task.name).cloned().flatten();
        let reference = reference_flight.as_ref().map(|r| r.sheet.clone());
        let mut open = self.open;
        let marked = reference.as_ref().map(|r| rms_tasks::categories(&attempt.sheet, r));
        let evaluations = self.logbook.evaluations(&task.name);
        let page = &mut self.page;
        let logbook = &self.logbook;
        let attempts = &self.attempts;
        // At most the screen's height, less the strip above: the pages scroll inside.
        let max_height = (ctx.content_rect().height() - 90.0).max(200.0);
        let response = egui::Window::new(format!("Debrief: {}", task.title))
            .open(&mut open)
            .collapsible(false)
            .default_width(560.0)
            .max_height(max_height)
            .show(ctx, |ui| {
                let s = &attempt.sheet;
                let verdict = match &s.state {
                    State::Passed => "Passed".to_string(),
                    State::Failed { reason } => format!("Failed: {reason}"),
                    State::TimedOut => "Timed out".to_string(),
                    State::Flying => "Flying".to_string(),
                };
                ui.heading(format!("{verdict} — score {:.0}, grade {}", s.score, s.grade));
                categories_line(ui, marked.as_ref(), evaluations);
                ui.horizontal(|ui| {
                    for (p, label, probe) in [
                        (Page::Score, "Score", "debrief_page_score"),
                        (Page::Skills, "Skills", "debrief_page_skills"),
                        (Page::Tracks, "Tracks", "debrief_page_tracks"),
                        (Page::Progress, "Progress", "debrief_page_progress"),
                    ] {
                        let r = ui.selectable_value(page, p, label);
                        probes.mark(probe, &r);
                    }
                });
                ui.separator();
                egui::ScrollArea::vertical().max_height(max_height - 200.0).show(ui, |ui| match *page {
                    Page::Score => {
                        deductions(ui, task, s);
                        sheets(ui, s, best.as_ref(), reference.as_ref());
                        cautions(ui, &attempt.cautions);
                        if !s.faults.is_empty() {
                            let f: Vec<String> =
                                s.faults.iter().map(|(t, f)| format!("{} at {t:.1} s", f.label())).collect();
                            ui.label(format!("Faults: {} (marked in the plots)", f.join(", ")));
                        }
                    }
                    Page::Skills => skills(ui, marked.as_ref()),
                    Page::Tracks => {
                        let this = attempt.traced.as_ref().and_then(|t| t.as_ref().ok());
                        tracks(ui, task, this, best_flight.as_ref(), reference_flight.as_ref());
                        match &attempt.traced {
                            None => ui.small("This flight's track comes once its recording is in and flown again."),
                            Some(Err(e)) => ui.small(format!("This flight could not be flown again: {e}")),
                            Some(Ok(t)) if t.sheet.score.to_bits() != s.score.to_bits() => ui.colored_label(
                                egui::Color32::from_rgb(235, 110, 90),
                                format!("Flown again, this flight scores {:.1}, not {:.1}", t.sheet.score, s.score),
                            ),
                            Some(Ok(_)) => ui.small("Flown again from its recording, this flight scores the same."),
                        };
                    }
                    Page::Progress => {
                        let plot = logbook.plot(ui, &task.name);
                        probes.mark("debrief_progress", &plot);
                        ui.horizontal(|ui| {
                            let export = ui.button("Export the logbook");
                            probes.mark("logbook_export", &export);
                            if export.clicked() {
                                download = Some(Download {
                                    name: "rms-logbook.json".into(),
                                    text: rms_protocol::to_json(logbook),
                                });
                            }
                            let import = ui.button("Import a logbook…");
                            probes.mark("logbook_import", &import);
                            if import.clicked() {
                                action = Some(DebriefAction::Import);
                            }
                        });
                        ui.small(
                            "Every attempt at every task is kept in this browser; the logbook file holds them all, for an instructor to collect.",
                        );
                    }
                });
                ui.separator();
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
                        let n = attempts.iter().filter(|a| a.task == task.name).count();
                        download = Some(Download {
                            name: format!("{}-attempt-{n}.flight.json", task.name),
                            text: text.clone(),
                        });
                    }
                    let n = logbook.of(&task.name).count();
                    ui.small(format!("attempt {n} at this task (all sessions)"));
                });
            });
        if let Some(r) = response {
            probes.mark("debrief", &r.response);
        }
        self.open = open && !matches!(action, Some(DebriefAction::FlyAgain(_)));
        (action, download)
    }
}

/// The marks of `this` flight's three categories against the `reference` flight's.
fn marks(this: &Sheet, reference: &Sheet) -> [Mark; 3] {
    rms_tasks::categories(this, reference).map(|m| m.mark)
}

/// The three categories' marks on one line, with the 1 to 5 evaluation over the task's
/// attempts.
fn categories_line(ui: &mut egui::Ui, marked: Option<&[Marked; 3]>, evaluations: [Option<u8>; 3]) {
    let Some(marked) = marked else {
        ui.small("The categories come once the reference flight has been flown again.");
        return;
    };
    ui.horizontal_wrapped(|ui| {
        for (m, e) in marked.iter().zip(evaluations) {
            let color = match m.mark {
                Mark::Plus => egui::Color32::from_rgb(120, 220, 140),
                Mark::Check => ui.visuals().text_color(),
                Mark::Minus => egui::Color32::from_rgb(235, 110, 90),
            };
            ui.colored_label(
                color,
                egui::RichText::new(format!("{} {}", m.mark.symbol(), m.category.title())).strong(),
            );
            if let Some(e) = e {
                ui.small(format!("evaluation {e}/5"));
            }
        }
    });
}

/// Every deduction: the measure, its value against its allowance, the weight, the points.
fn deductions(ui: &mut egui::Ui, task: &Task, s: &Sheet) {
    ui.strong("Deductions from 100 points");
    egui::Grid::new("deductions").striped(true).num_columns(4).show(ui, |ui| {
        for h in ["measure", "this flight (allowed)", "weight", "points lost"] {
            ui.strong(h);
        }
        ui.end_row();
        let all = rms_tasks::deductions(task, s);
        for d in &all {
            ui.label(d.measure);
            ui.label(format!("{} ({})", value(d.value, d.unit), value(d.allowed, d.unit)));
            let per = match d.unit {
                "inputs" => "input",
                "tolerances" => "tolerance",
                unit => unit,
            };
            ui.label(format!("{} / {per}", d.weight));
            ui.label(format!("−{:.1}", d.points));
            ui.end_row();
        }
        let lost: f64 = all.iter().map(|d| d.points).sum();
        ui.strong("score");
        ui.label("");
        ui.label("");
        ui.strong(format!(
            "{:.1} = 100 − {:.1}{}",
            s.score,
            lost,
            if lost > 100.0 { " (at least 0)" } else { "" }
        ));
        ui.end_row();
    });
    if !matches!(s.state, State::Passed) {
        ui.small("A flight that failed or timed out is graded F whatever its score.");
    }
}

/// A measure's value in its unit.
fn value(v: f64, unit: &str) -> String {
    match unit {
        "×" => format!("{v:.2}×"),
        "inputs" => format!("{v:.0}"),
        "m" => format!("{:.1} mm", 1e3 * v),
        "tolerances" => format!("{v:.2} tol."),
        _ => format!("{v:.1} {unit}"),
    }
}

/// The sheet against the best attempt and the reference flight.
fn sheets(ui: &mut egui::Ui, s: &Sheet, best: Option<&Sheet>, reference: Option<&Sheet>) {
    ui.strong("The sheet");
    let (this, best, reference) = (rows(s), best.map(rows), reference.map(rows));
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
}

/// The caution-and-warning lamps lit during the flight.
fn cautions(ui: &mut egui::Ui, lit: &[(Caution, usize, f64)]) {
    if lit.is_empty() {
        ui.small("No caution or warning lamp was lit.");
        return;
    }
    let text: Vec<String> =
        lit.iter().map(|(c, n, s)| format!("{} ×{n} ({s:.1} s in all)", c.name())).collect();
    ui.label(format!("Cautions and warnings lit: {}", text.join(" · ")));
}

/// Each category's measures against the reference flight's, and why it is marked so.
fn skills(ui: &mut egui::Ui, marked: Option<&[Marked; 3]>) {
    let Some(marked) = marked else {
        ui.small("The categories come once the reference flight has been flown again.");
        return;
    };
    ui.small(format!(
        "Each measure against the reference flight: within {:.0} % of it (and a small slack) is at it; a category is plus with more measures ahead than behind, minus with more behind (docs/TRAINING.md).",
        100.0 * rms_tasks::grading::MARGIN
    ));
    for m in marked {
        ui.strong(format!("{} {}", m.mark.symbol(), m.category.title()));
        if let Some(why) = m.overruled {
            ui.colored_label(egui::Color32::from_rgb(235, 110, 90), format!("minus: {why}"));
        }
        egui::Grid::new(("skills", m.category.title())).striped(true).num_columns(4).show(ui, |ui| {
            for c in &m.measures {
                ui.label(c.measure);
                ui.label(value(c.value, c.unit));
                ui.label(format!("reference {}", value(c.reference, c.unit)));
                ui.label(match c.standing {
                    rms_tasks::grading::Standing::Ahead => "ahead",
                    rms_tasks::grading::Standing::At => "at",
                    rms_tasks::grading::Standing::Behind => "behind",
                });
                ui.end_row();
            }
        });
    }
}

/// The three flights' end-effector tracks in the plane, over the task's goal (its
/// tolerance box, waypoints or the joints' target point) and keep-out zones; this flight's
/// hand-controller inputs are white dots on its track and its faults red diamonds.
fn tracks(
    ui: &mut egui::Ui,
    task: &Task,
    this: Option<&Traced>,
    best: Option<&Traced>,
    reference: Option<&Traced>,
) {
    let blue = egui::Color32::from_rgb(90, 160, 240);
    let green = egui::Color32::from_rgb(120, 220, 140);
    let red = egui::Color32::from_rgb(235, 70, 60);
    let gold = egui::Color32::GOLD;
    let xy = |t: &Traced| -> Vec<[f64; 2]> { t.track.iter().map(|p| [p[1], p[2]]).collect() };
    // Where the track was at time `at` (the nearest point at or after it).
    let at = |t: &Traced, at: f64| -> Option<[f64; 2]> {
        let i = t.track.partition_point(|p| p[0] < at).min(t.track.len().checked_sub(1)?);
        Some([t.track[i][1], t.track[i][2]])
    };
    let square = |c: [f64; 2], h: [f64; 2]| -> Vec<[f64; 2]> {
        vec![
            [c[0] - h[0], c[1] - h[1]],
            [c[0] + h[0], c[1] - h[1]],
            [c[0] + h[0], c[1] + h[1]],
            [c[0] - h[0], c[1] + h[1]],
        ]
    };
    let circle = |c: [f64; 2], r: f64| -> Vec<[f64; 2]> {
        (0..24)
            .map(|k| f64::from(k) * std::f64::consts::TAU / 24.0)
            .map(|a| [c[0] + r * a.cos(), c[1] + r * a.sin()])
            .collect()
    };
    ui.small(
        "End-effector tracks (x, y in m): this flight's inputs are white dots, its faults red diamonds.",
    );
    // Framed on the flights and the goal, with a margin; the zones clipped to the frame.
    let mut points: Vec<[f64; 2]> = [this, best, reference].into_iter().flatten().flat_map(xy).collect();
    if let Goal::Pose { target, .. } = &task.goal {
        points.push([target[1], target[2]]);
    }
    if let Goal::Waypoints { points: w, .. } = &task.goal {
        points.extend(w);
    }
    let frame = points.iter().fold(None, |b: Option<([f64; 2], [f64; 2])>, p| {
        let (lo, hi) = b.unwrap_or((*p, *p));
        Some(([lo[0].min(p[0]), lo[1].min(p[1])], [hi[0].max(p[0]), hi[1].max(p[1])]))
    });
    let frame = frame.map(|(lo, hi)| {
        let margin = 0.15 * (hi[0] - lo[0]).max(hi[1] - lo[1]).max(0.2);
        ([lo[0] - margin, lo[1] - margin], [hi[0] + margin, hi[1] + margin])
    });
    Plot::new("debrief_tracks")
        .height(220.0)
        .data_aspect(1.0)
        .legend(Legend::default())
        .allow_scroll(false)
        .show(ui, |p| {
            if let Some((lo, hi)) = frame {
                p.set_plot_bounds(egui_plot::PlotBounds::from_min_max(lo, hi));
            }
            for (i, z) in task.keep_out.iter().enumerate() {
                // The part of the zone inside the frame.
                let (min, max) = match frame {
                    Some((lo, hi)) => (
                        [z.min[0].max(lo[0]), z.min[1].max(lo[1])],
                        [z.max[0].min(hi[0]), z.max[1].min(hi[1])],
                    ),
                    None => (z.min, z.max),
                };
                if min[0] >= max[0] || min[1] >= max[1] {
                    continue;
                }
                p.polygon(
                    Polygon::new(
                        format!("keep-out {}", i + 1),
                        square(
                            [0.5 * (min[0] + max[0]), 0.5 * (min[1] + max[1])],
                            [0.5 * (max[0] - min[0]), 0.5 * (max[1] - min[1])],
                        ),
                    )
                    .fill_color(red.gamma_multiply(0.25))
                    .stroke(egui::Stroke::new(1.0, red)),
                );
            }
            match &task.goal {
                Goal::Pose { target, tolerance, .. } => p.polygon(
                    Polygon::new("goal", square([target[1], target[2]], [tolerance[1], tolerance[2]]))
                        .fill_color(gold.gamma_multiply(0.2))
                        .stroke(egui::Stroke::new(1.0, gold)),
                ),
                Goal::Waypoints { points, radius } => {
                    for (i, c) in points.iter().enumerate() {
                        p.polygon(
                            Polygon::new(format!("waypoint {}", i + 1), circle(*c, *radius))
                                .fill_color(gold.gamma_multiply(0.2))
                                .stroke(egui::Stroke::new(1.0, gold)),
                        );
                    }
                }
                Goal::Joints { target, .. } => {
                    if let [Some(a), Some(b), Some(c)] = *target {
                        let lengths = Params::default().arm.lengths;
                        let ee = rms_core::kinematics::joint_positions(&[a, b, c].into(), &lengths)[2];
                        p.points(
                            Points::new("goal", vec![[ee[0], ee[1]]])
                                .color(gold)
                                .radius(5.0)
                                .shape(MarkerShape::Cross),
                        );
                    }
                }
            }
            if let Some(r) = reference {
                p.line(
                    Line::new("reference flight", PlotPoints::from(xy(r)))
                        .color(egui::Color32::GRAY)
                        .style(LineStyle::dashed_loose()),
                );
            }
            if let Some(b) = best {
                p.line(
                    Line::new("your best", PlotPoints::from(xy(b)))
                        .color(green)
                        .style(LineStyle::dotted_dense())
                        .width(2.0),
                );
            }
            if let Some(t) = this {
                p.line(Line::new("this flight", PlotPoints::from(xy(t))).color(blue).width(2.0));
                let (mut inputs, mut faults) = (Vec::new(), Vec::new());
                for e in &t.events {
                    match e.action {
                        Action::Operator { .. } => inputs.extend(at(t, e.at)),
                        Action::Fault { .. } => faults.extend(at(t, e.at)),
                        _ => {}
                    }
                }
                p.points(Points::new("inputs", inputs).color(egui::Color32::WHITE).radius(2.5).filled(true));
                p.points(
                    Points::new("faults", faults)
                        .color(red)
                        .radius(5.0)
                        .shape(MarkerShape::Diamond)
                        .filled(true),
                );
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A best attempt read from the browser's storage is flown again once, by frames.
    #[test]
    fn a_kept_best_is_flown_again_by_frames_once() {
        let (_, _, flight) = rms_protocol::TASKS.iter().find(|(n, _, _)| *n == "fast").unwrap();
        let reference = rms_protocol::reference("fast").unwrap();
        let mut d = Debrief::default();
        d.best
            .insert("fast".into(), Best { sheet: reference.sheet.clone(), flight: Some(flight.to_string()) });
        assert!(d.best_flight("fast").is_none() && d.busy(), "queued, not flown in this frame");
        assert!(d.best_flight("fast").is_none() && d.queue.len() == 1, "queued once");
        while d.busy() {
            d.tick();
        }
        assert_eq!(d.best_flight("fast"), Some(reference), "the same bits as in one go");
        assert!(!d.busy(), "not flown twice");
        assert!(d.slowest_frame_s > 0.0);
    }
}
