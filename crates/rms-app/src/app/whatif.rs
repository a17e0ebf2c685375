//! The what-if workflow: a setting changed, the run's recording asked for, the runs
//! before and after the change started beside the live run.

use super::SimApp;
use crate::link::SimLink;
use crate::whatif::WhatIf;
use rms_core::ControlSettings;
use rms_protocol::Command;

impl SimApp {
    /// Forgets any what-if of the run before.
    pub(super) fn forget_whatif(&mut self) {
        // The run restarts: the Analysis tab's point was a state of the run before.
        self.analysis.reset();
        self.whatif = None;
        self.pending = None;
        self.awaiting = false;
        self.state.recording = None;
    }

    /// A setting changed: compare before and after on this run's input, once its
    /// recording comes.
    pub(super) fn what_if(&mut self, (before, after): (ControlSettings, ControlSettings)) {
        self.pending = Some(match self.pending {
            Some((first, _)) => (first, after),
            None => (before, after),
        });
        if !self.awaiting {
            self.link.send(&Command::Recording);
            self.awaiting = true;
        }
    }

    /// Builds the what-if when the recording it waits for has come.
    pub(super) fn start_whatif(&mut self) {
        if !self.awaiting {
            return;
        }
        let Some(recording) = self.state.recording.take() else { return };
        self.awaiting = false;
        let Some(change) = self.pending.take() else { return };
        // A scenario's run re-runs as written and gets the report's measures; a run the
        // operator flew replays its input, measured against the commanded pose.
        let scenario = if self.state.scenario_settings.is_some() && !self.hand.moved() {
            rms_protocol::scenario(&self.state.scenario)
        } else {
            None
        };
        match WhatIf::new(&recording, change, scenario.as_ref()) {
            Ok(w) => self.whatif = Some(w),
            Err(e) => self.state.error(format!("what-if: {e}")),
        }
    }
}
