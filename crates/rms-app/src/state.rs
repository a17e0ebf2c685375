//! What the UI knows of the run, fed by the link's replies: the status, the latest sample,
//! the history (plots and the arm view's trail alike), errors, the run's parameters and
//! its scenario. Views read it; only [`RunState::receive`] and the run's loading change it.

use crate::history::History;
use rms_core::{ControlSettings, Params, Telemetry};
use rms_protocol::{Reply, SCENARIOS, Status};

/// Something the UI wants to hand to the user: a file to save.
#[derive(Debug, Clone, PartialEq)]
pub struct Download {
    /// Suggested file name.
    pub name: String,
    /// Contents.
    pub text: String,
}

/// Most errors kept (oldest dropped).
const MAX_ERRORS: usize = 20;

/// The run as the UI sees it.
#[derive(Default)]
pub struct RunState {
    /// The latest status received.
    pub status: Option<Status>,
    /// The latest telemetry sample received.
    pub latest: Option<Telemetry>,
    /// The plotted history, also the arm view's trail.
    pub history: History,
    /// Errors reported (most recent last).
    pub errors: Vec<String>,
    /// The run's parameters (the report's, or a loaded replay's own).
    pub params: Params,
    /// Name of the scenario the run started from.
    pub scenario: String,
    /// Its title, `fig13: Step θ Velocity …` (computed once per scenario, not per frame).
    pub title: String,
    /// The settings the scenario asks for, where the run is a scenario's (not a replay's).
    pub scenario_settings: Option<ControlSettings>,
    /// Files the user asked for, to be saved by the platform layer.
    pub downloads: Vec<Download>,
    /// The run's recording, when asked for (for a what-if re-run).
    pub recording: Option<rms_protocol::Replay>,
    /// The side-by-side second run's history (empty when not comparing).
    pub twin_history: History,
    /// Its latest sample.
    pub twin_latest: Option<Telemetry>,
    /// Why the link the page was opened with could not be followed.
    pub link_error: Option<String>,
    /// The parameters of that link that were ignored, as the page says it.
    pub link_note: Option<String>,
    /// The query of the latest link the user asked for.
    pub shared: Option<String>,
    /// The training task the run is, if it is one.
    pub task: Option<rms_tasks::Task>,
    /// The latest time the runner died and a new one took the run over.
    pub recovered: Option<crate::recovery::Recovery>,
    /// How many attempts the latest logbook imported added.
    pub imported: Option<usize>,
    /// The caution-and-warning lamps of this run: lit now, and when each was.
    pub cautions: crate::caution::CautionLog,
}

/// `fig13: Step θ Velocity with …` for a bundled scenario; the name alone otherwise.
pub fn scenario_title(name: &str) -> String {
    SCENARIOS
        .iter()
        .find(|(n, _)| *n == name)
        .and_then(|(_, t)| rms_core::Scenario::from_json(t).ok())
        .map_or(name.to_string(), |s| format!("{name}: {}", s.title))
}

impl RunState {
    /// A new run from scenario `name` with `settings` (or a replay's, `None`), under `params`.
    pub fn start(&mut self, name: &str, settings: Option<ControlSettings>, params: Params) {
        self.scenario = name.to_string();
        self.title = scenario_title(name);
        self.scenario_settings = settings;
        self.params = params;
        self.history.clear();
        self.twin_history.clear();
        self.cautions.clear();
        self.task = None;
    }

    /// The task's sheet, when the run is a task's (and the status is of it).
    pub fn sheet(&self) -> Option<&rms_tasks::Sheet> {
        let st = self.status.as_ref()?;
        let task = self.task.as_ref()?;
        (st.scenario == task.name).then_some(st.task.as_ref()).flatten()
    }

    /// Forgets the plotted histories (the run restarted).
    pub fn clear_history(&mut self) {
        self.history.clear();
        self.twin_history.clear();
        self.cautions.clear();
    }

    /// Records an error for the user.
    pub fn error(&mut self, message: String) {
        self.errors.push(message);
        if self.errors.len() > MAX_ERRORS {
            self.errors.remove(0);
        }
    }

    /// Whether the settings in force differ from the scenario's own (the run was modified
    /// by the user after it started).
    pub fn modified(&self) -> bool {
        match (&self.status, &self.scenario_settings) {
            // A status of the run before (the new scenario not yet loaded) says nothing.
            (Some(st), Some(own)) => st.scenario == self.scenario && st.settings != *own,
            _ => false,
        }
    }

    /// Takes the link's replies: batches into the history, exports into downloads, errors.
    pub fn receive(&mut self, replies: Vec<Reply>) {
        for reply in replies {
            match reply {
                Reply::Batch { samples, twin, status } => {
                    // A comparison that began (or changed) restarted the run: the plots
                    // start afresh with it.
                    let with = |s: Option<&Status>| s.and_then(|s| s.twin.as_ref()).map(|t| t.with);
                    let now = with(Some(&status));
                    if now != with(self.status.as_ref()) {
                        if now.is_some() {
                            self.history.clear();
                        }
                        self.twin_history.clear();
                        self.twin_latest = None;
                    }
                    self.history.extend(&samples);
                    let zones = self.task.as_ref().map_or(&[][..], |t| &t.keep_out[..]);
                    for s in &samples {
                        // A sample before the run restarted (a time gone back) starts afresh.
                        if self.cautions.log.last().is_some_and(|l| s.t < l.to) {
                            self.cautions.clear();
                        }
                        let lit = crate::caution::lit(s, &self.params, status.settings.payload, zones);
                        self.cautions.observe(s.t, lit);
                    }
                    if let Some(s) = samples.last() {
                        self.latest = Some(*s);
                    }
                    self.twin_history.extend(&twin);
                    if let Some(s) = twin.last() {
                        self.twin_latest = Some(*s);
                    }
                    self.status = Some(*status);
                }
                Reply::Csv { text } => {
                    self.downloads.push(Download { name: format!("{}.csv", self.scenario), text })
                }
                Reply::Replay { text } => {
                    self.downloads.push(Download { name: format!("{}-replay.json", self.scenario), text })
                }
                Reply::Error { message } => self.error(message),
                Reply::Recording { replay } => self.recording = Some(*replay),
                // The link's own business (crate::recovery), not the run's.
                Reply::Checkpoint { .. } | Reply::Applied { .. } => {}
                // A pool worker's (crate::sweep), not the live run's.
                Reply::Cells { .. } | Reply::TuneStep { .. } | Reply::Tuned { .. } => {}
            }
        }
    }
}
