//! The Analysis tab's workflow: the run's recording asked for and replayed to its state (the
//! operating point), the models made again whenever the settings change.

use super::{SimApp, Tab};
use crate::link::SimLink;
use crate::views::analysis::AnalysisAction;
use rms_protocol::Command;

impl SimApp {
    /// Asks the worker for the run's recording: its end is the new operating point.
    pub(super) fn take_point(&mut self) {
        if !self.analysis.busy() {
            self.analysis.awaiting = true;
            self.link.send(&Command::Recording);
        }
    }

    /// One frame of the tab's work: what the user asked, a slice of the replay of the
    /// recording (handed over as it comes, [`SimApp::receive`]), the models for the settings
    /// in force and arm B's. Only while the tab is shown (a first visit takes the point).
    pub(super) fn analysis_frame(&mut self, action: Option<AnalysisAction>) {
        match action {
            Some(AnalysisAction::TakePoint) => self.take_point(),
            Some(AnalysisAction::Engaged(engaged)) => self.analysis.set_engaged(engaged),
            None => {}
        }
        if self.tab != Tab::Analysis {
            return;
        }
        if self.analysis.point_time().is_none() && !self.analysis.busy() && self.analysis.error.is_none() {
            self.take_point();
        }
        self.analysis.advance();
        let status = self.state.status.as_ref();
        let current = status.map(|s| s.settings);
        let compared = status.and_then(|s| s.twin.as_ref()).map(|t| t.settings);
        self.analysis.update(current, compared);
    }
}
