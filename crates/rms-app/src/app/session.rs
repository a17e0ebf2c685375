//! What the run is: loading scenarios, tasks and replays, opening links, sending faults,
//! and the replies received.

use super::SimApp;
use crate::link::SimLink;
use crate::views::readouts::{Notice, ReadoutAction};
use crate::views::run::RunAction;
use rms_protocol::Command;

impl SimApp {
    pub(super) fn load_scenario(&mut self, name: &str) {
        if let Some(sc) = rms_protocol::scenario(name) {
            self.run_scenario(sc);
        }
    }

    /// The run becomes no task's.
    pub(super) fn leave_task(&mut self) {
        self.debrief.stop();
        self.faults_sent.clear();
    }

    /// Opens the setup a link's query names (see [`crate::share`]); a bad link is
    /// reported in the page and changes nothing.
    pub fn open_link(&mut self, query: &str) {
        let link = match crate::share::parse(query) {
            Ok(l) => l,
            Err(e) => {
                self.state.link_error = Some(e);
                return;
            }
        };
        self.state.link_note = link.unknown_note();
        if let Some(scheme) = link.opened_scheme()
            && scheme != self.scheme
        {
            self.scheme = scheme;
            // A link that names no run opens the run in hand again, under its scheme.
            if link.task.is_none() && link.scenario.is_none() {
                match self.state.task.as_ref().map(|t| t.name.clone()) {
                    Some(task) => self.load_task(&task),
                    None => {
                        let current = self.state.scenario.clone();
                        self.load_scenario(&current);
                    }
                }
            }
        }
        let settings = if let Some(t) = &link.task {
            self.load_task(t);
            self.state.task.as_ref().map(|t| t.setup.settings())
        } else if let Some(name) = &link.scenario {
            self.load_scenario(name);
            rms_protocol::scenario(name).map(|s| s.settings())
        } else {
            rms_protocol::scenario(&self.state.scenario).map(|s| s.settings())
        };
        if let Some(base) = settings {
            let mut s = base;
            s.controller = link.controller.unwrap_or(s.controller);
            s.gains = link.gains.unwrap_or(s.gains);
            s.governor = link.governor.unwrap_or(s.governor);
            s.link_states = link.link_states.unwrap_or(s.link_states);
            if s != base {
                self.link.send(&Command::Settings { settings: s });
                self.controller.restart(s);
            }
        }
        // A link's fault with neither a time nor a condition is there from the start.
        for f in link.faults {
            let at = f.at.or(f.when.is_none().then_some(0.0));
            self.send_fault(rms_core::fault::Scheduled { at, ..f });
        }
    }

    /// Sends a fault to the run (now, at its time, or armed for its condition) and notes
    /// it for shared links.
    pub fn send_fault(&mut self, f: rms_core::fault::Scheduled) {
        // Refused here as the worker would refuse it, so that a copied link stays good.
        let mut sent = self.faults_sent.clone();
        sent.push(f);
        if let Err(e) = crate::share::check(&sent) {
            self.state.error(format!("fault: {e}"));
            return;
        }
        if let Some(when) = f.when {
            self.link.send(&Command::FaultWhen { when, fault: f.fault });
            self.faults_sent.push(f);
            return;
        }
        let now = self.state.status.as_ref().map_or(0.0, |s| s.t);
        self.link.send(&Command::Fault { fault: Some(f.fault), at: f.at });
        self.faults_sent.push(rms_core::fault::Scheduled { at: Some(f.at.unwrap_or(now)), ..f });
    }

    /// The query of a link that opens this setup: the task or the scenario, the
    /// controller, the gains, the governor and the observed link states where they are on,
    /// the faults sent, and the numerical scheme the run is under.
    pub fn share_query(&self) -> String {
        let settings = self.state.status.as_ref().map(|s| s.settings);
        let link = crate::share::Link {
            task: self.state.task.as_ref().map(|t| t.name.clone()),
            scenario: (self.state.task.is_none() && rms_protocol::scenario(&self.state.scenario).is_some())
                .then(|| self.state.scenario.clone()),
            controller: settings.map(|s| s.controller),
            gains: settings.map(|s| s.gains),
            // The future work's settings where they are on: a link of a plain run stays as it was.
            governor: settings.map(|s| s.governor).filter(|g| *g == rms_core::Governor::On),
            link_states: settings.map(|s| s.link_states).filter(|l| *l == rms_core::LinkStates::Observed),
            faults: self.faults_sent.clone(),
            scheme: Some(self.params_sent.numerics.scheme),
            unknown: Vec::new(),
        };
        crate::share::query(&link)
    }

    /// Loads a bundled training task and flies it from its start.
    pub fn load_task(&mut self, name: &str) {
        let Some(task) = rms_protocol::task(name) else {
            self.state.error(format!("no task `{name}`"));
            return;
        };
        self.forget_whatif();
        self.send_params(self.run_params());
        self.state.start(&task.name, Some(task.setup.settings()), self.run_params());
        self.state.title = task.title.clone();
        self.controller.restart(task.setup.settings());
        self.hand.restart();
        self.link.send(&Command::Task { task: Box::new(task.clone()) });
        self.link.send(&Command::Run);
        self.state.task = Some(task);
        self.debrief.start(name);
        self.faults_sent.clear();
    }

    /// The parameters a scenario or task is run under: the report's, in the scheme the page
    /// runs ([`SimApp::scheme`]: the default, or a link's).
    fn run_params(&self) -> rms_core::Params {
        let mut params = rms_core::Params::default();
        params.numerics.scheme = self.scheme;
        params
    }

    /// Runs `sc` from its start under the report's parameters (a bundled scenario, or one
    /// with a sweep cell's or the tuner's gains).
    pub(super) fn run_scenario(&mut self, sc: rms_core::Scenario) {
        self.run_scenario_with(sc, self.run_params());
    }

    /// Runs `sc` from its start under `params` (a sweep cell's, with its model errors).
    pub(super) fn run_scenario_with(&mut self, sc: rms_core::Scenario, params: rms_core::Params) {
        self.forget_whatif();
        self.leave_task();
        self.send_params(params.clone());
        self.state.start(&sc.name, Some(sc.settings()), params);
        self.controller.restart(sc.settings());
        self.hand.restart();
        self.link.send(&Command::Scenario { scenario: Box::new(sc) });
        self.link.send(&Command::Run);
    }

    /// Gives the worker `params` where it holds others (it restarts its run with them; the
    /// scenario or task sent next starts under them).
    fn send_params(&mut self, params: rms_core::Params) {
        if params != self.params_sent {
            self.link.send(&Command::Params { params: Box::new(params.clone()) });
            self.params_sent = params;
        }
    }

    /// Opens a file the user picked: a trainee's logbook is imported (its new attempts
    /// added), anything else is read as a replay ([`SimApp::load_replay`]).
    pub fn load_file(&mut self, text: &str) {
        match crate::views::logbook::Logbook::read(text) {
            Some(Ok(book)) => {
                let n = self.debrief.import(book);
                self.state.imported = Some(n);
            }
            Some(Err(e)) => self.state.error(e),
            None => self.load_replay(text),
        }
    }

    /// Loads a replay file's text and runs it from its start; a bad file is reported and
    /// changes nothing.
    pub fn load_replay(&mut self, text: &str) {
        let parsed = rms_core::json::from_str::<rms_protocol::Replay>(text)
            .map_err(|e| e.to_string())
            .and_then(|replay| replay.validate().map(|()| replay).map_err(|e| e.to_string()));
        match parsed {
            Ok(replay) => {
                self.forget_whatif();
                self.leave_task();
                // The arm view draws the replayed arm (its link lengths and payload); the
                // worker takes the replay's parameters in place of those it held.
                self.params_sent = replay.start.params.clone();
                self.state.start(&replay.scenario, None, replay.start.params.clone());
                self.controller.restart(replay.start.state.settings);
                self.hand.restart();
                self.link.send(&Command::Replay { replay: Box::new(replay) });
                self.link.send(&Command::Run);
            }
            Err(e) => self.state.error(format!("not a replay file: {e}")),
        }
    }

    /// Does what the user asked for in the readouts.
    pub(super) fn readout(&mut self, action: ReadoutAction) {
        match action {
            ReadoutAction::Reset => {
                self.link.send(&Command::Reset);
                self.state.clear_history();
            }
            ReadoutAction::Dismiss(Notice::LinkError) => self.state.link_error = None,
            ReadoutAction::Dismiss(Notice::LinkNote) => self.state.link_note = None,
            ReadoutAction::Dismiss(Notice::Recovered) => self.state.recovered = None,
        }
    }

    /// Receives replies: batches into the history, exports into downloads.
    pub fn receive(&mut self) {
        self.state.receive(self.link.poll());
        let recoveries = self.link.recoveries().count();
        if recoveries > self.recoveries_seen {
            self.recoveries_seen = recoveries;
            self.state.recovered = self.link.recoveries().last().cloned();
        }
        self.downloads.append(&mut self.state.downloads);
        // A recording is the run up to now, whoever asked for it: the Analysis tab takes a
        // copy of the first that comes after it asked, then the what-if and the debrief
        // theirs; one nobody waits for is dropped (it would be stale by the next request).
        if self.analysis.awaiting
            && let Some(r) = &self.state.recording
        {
            let r = r.clone();
            self.analysis.start(&r);
        }
        self.start_whatif();
        if self.debrief.wants_recording()
            && let Some(r) = self.state.recording.take()
        {
            self.debrief.recorded(&r);
        }
        if !self.awaiting && !self.debrief.wants_recording() {
            self.state.recording = None;
        }
        if let Some(w) = &mut self.whatif {
            w.advance();
        }
        if let Some(j) = &mut self.sweep {
            j.advance(crate::recovery::wall_clock());
        }
        if let Some(t) = &mut self.tune {
            t.advance(crate::recovery::wall_clock());
        }
    }

    pub(super) fn act(&mut self, actions: Vec<RunAction>) {
        for a in actions {
            match a {
                RunAction::LoadScenario(name) => self.load_scenario(name),
                RunAction::LoadTask(name) => self.load_task(name),
                RunAction::Help => self.tour.open(),
                RunAction::CopyLink => {
                    let q = self.share_query();
                    self.state.shared = Some(q.clone());
                    self.wants_link = Some(q);
                }
                RunAction::LoadReplay(text) => self.load_replay(&text),
                RunAction::PickReplay => self.wants_upload = true,
                RunAction::Restarted => self.state.clear_history(),
                RunAction::Error(e) => self.state.error(e),
            }
        }
    }
}
