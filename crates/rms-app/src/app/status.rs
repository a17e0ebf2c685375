//! `window.rmsStatus()` (and the native tests' view): the app's state as one serde-derived
//! JSON object, the run's status and latest samples first, the page's own state after.

use super::SimApp;
use crate::recovery::Recovery;
use crate::sweep::{SweepStatus, TuneStatus};
use rms_core::{OperatorCommand, Telemetry};
use rms_protocol::Status;
use serde::Serialize;
use std::collections::BTreeMap;

/// The whole status.
#[derive(Serialize)]
struct AppStatus<'a> {
    status: Option<&'a Status>,
    telemetry: Option<&'a Telemetry>,
    twin_telemetry: Option<&'a Telemetry>,
    errors: &'a [String],
    /// Samples in the live plots' history.
    history: usize,
    /// Whether the settings differ from the scenario's own.
    modified: bool,
    whatif: Option<WhatIfStatus>,
    hand: HandStatus,
    recoveries: Vec<&'a Recovery>,
    sweep: Option<SweepStatus>,
    tune: Option<TuneStatus>,
    task: Option<TaskStatus<'a>>,
    /// The session's attempts at tasks.
    attempts: usize,
    /// The query of the latest link the user asked for.
    link: &'a Option<String>,
    /// Why the link the page was opened with could not be opened.
    link_error: &'a Option<String>,
    /// The parameters of that link that were not the page's, and were ignored.
    link_note: &'a Option<String>,
    tour: bool,
    /// The caution-and-warning lamps lit.
    caution: Vec<&'static str>,
    /// How many attempts the latest logbook import added.
    imported: Option<usize>,
    /// The Analysis tab's point and models.
    analysis: AnalysisStatus<'a>,
    /// Where each control is, `[x, y, w, h]` in points.
    rects: &'a BTreeMap<String, [f32; 4]>,
}

/// The Analysis tab.
#[derive(Serialize)]
struct AnalysisStatus<'a> {
    /// The operating point's time, s, once taken.
    t: Option<f64>,
    /// Replaying the run to its point.
    busy: bool,
    error: &'a Option<String>,
    /// The springs taken on their engaged branch.
    engaged: bool,
    /// The model for the settings in force, and arm B's.
    current: Option<&'a crate::analysis::Computed>,
    compared: Option<&'a crate::analysis::Computed>,
}

/// The what-if under way.
#[derive(Serialize)]
struct WhatIfStatus {
    change: String,
    done: bool,
    /// Share of the re-runs done, 0 to 1.
    progress: f64,
}

/// The hand controller.
#[derive(Serialize)]
struct HandStatus {
    /// Gamepad axes `[θ̇, ẋ, ẏ]` in `[-1, 1]`.
    gamepad: Option<[f64; 3]>,
    /// The deflection held, `[-1, 1]` per axis.
    deflection: [f64; 3],
    /// The command last sent.
    sent: Option<OperatorCommand>,
}

/// The training task flown.
#[derive(Serialize)]
struct TaskStatus<'a> {
    name: &'a str,
    state: &'static str,
    /// Why it failed, if it did.
    reason: Option<&'a str>,
    elapsed_s: f64,
    score: f64,
    /// None while the flight is flying: the grade comes with the debrief.
    grade: Option<&'a str>,
    /// While flying: `on track` or `at risk`.
    outlook: Option<&'static str>,
    /// Points lost per measure so far.
    deductions: Vec<(&'static str, f64)>,
    /// The latest attempt's three categories and marks, once the reference was flown.
    categories: Option<Vec<(&'static str, rms_tasks::Mark)>>,
    /// The 1 to 5 evaluation per category over the task's attempts.
    evaluations: [Option<u8>; 3],
    /// Attempts at this task in the logbook (all sessions).
    logbook: usize,
    debrief: bool,
    /// The recording flown again: its score and track points, or why it could not be.
    replayed: Option<Replayed>,
    /// Points of this flight's, the best's and the reference's tracks.
    tracks: [usize; 3],
    /// The longest frame the debrief's re-flights took, s.
    slowest_frame_s: f64,
}

/// A recording flown again.
#[derive(Serialize)]
#[serde(untagged)]
enum Replayed {
    Scored { score: f64, points: usize },
    Failed { error: String },
}

impl SimApp {
    /// The latest status and sample as JSON, for tests and scripts.
    pub fn status_json(&self) -> String {
        let now = crate::recovery::wall_clock();
        let state = &self.state;
        let task = state.sheet().map(|s| TaskStatus {
            name: &s.name,
            state: s.state.name(),
            reason: match &s.state {
                rms_tasks::State::Failed { reason } => Some(reason),
                _ => None,
            },
            elapsed_s: s.elapsed_s,
            score: s.score,
            grade: (s.state != rms_tasks::State::Flying).then_some(s.grade.as_str()),
            outlook: state
                .task
                .as_ref()
                .filter(|_| s.state == rms_tasks::State::Flying)
                .map(|t| rms_tasks::grading::outlook(t, s)),
            deductions: state
                .task
                .as_ref()
                .map(|t| rms_tasks::deductions(t, s).iter().map(|d| (d.measure, d.points)).collect())
                .unwrap_or_default(),
            categories: self
                .debrief
                .marked(&s.name)
                .map(|m| m.iter().map(|m| (m.category.title(), m.mark)).collect()),
            evaluations: self.debrief.logbook.evaluations(&s.name),
            logbook: self.debrief.logbook.of(&s.name).count(),
            debrief: self.debrief.is_open(),
            replayed: self.debrief.replayed().map(|r| match r {
                Ok((score, points)) => Replayed::Scored { score, points },
                Err(error) => Replayed::Failed { error },
            }),
            tracks: self.debrief.tracks(&s.name),
            slowest_frame_s: self.debrief.slowest_frame_s,
        });
        let (deflection, sent) = self.hand.held();
        let status = AppStatus {
            status: state.status.as_ref(),
            telemetry: state.latest.as_ref(),
            twin_telemetry: state.twin_latest.as_ref(),
            errors: &state.errors,
            history: state.history.len(),
            modified: state.modified(),
            whatif: self.whatif.as_ref().map(|w| WhatIfStatus {
                change: w.describe(),
                done: w.done,
                progress: w.progress(),
            }),
            hand: HandStatus { gamepad: self.gamepad, deflection, sent },
            recoveries: self.link.recoveries().collect(),
            sweep: self.sweep.as_ref().map(|j| j.status(now)),
            tune: self.tune.as_ref().map(|t| t.status(now)),
            task,
            attempts: self.debrief.attempts.len(),
            link: &state.shared,
            link_error: &state.link_error,
            link_note: &state.link_note,
            tour: self.tour.is_open(),
            caution: state.cautions.lit_names(),
            imported: state.imported,
            analysis: AnalysisStatus {
                t: self.analysis.point_time(),
                busy: self.analysis.busy(),
                error: &self.analysis.error,
                engaged: self.analysis.engaged,
                current: self.analysis.current.as_ref(),
                compared: self.analysis.compared.as_ref(),
            },
            rects: self.probes.rects(),
        };
        rms_protocol::to_json(&status)
    }
}
