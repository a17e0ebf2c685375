//! The simulator's UI: the [`RunState`] fed by the link, and one view per panel (run,
//! hand controller, controller and gains, readouts, plots, arm). It sends commands over a
//! [`SimLink`] and draws the telemetry it receives; it never steps the simulation itself.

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
use crate::views::run::{RunAction, RunView};
use crate::views::sweep::{SweepAction, SweepView};
use crate::whatif::WhatIf;
use eframe::egui;
use rms_core::{ControlSettings, Telemetry};
use rms_protocol::{Command, Speed, Status};

pub use crate::state::Download;
pub use crate::views::hand::KEYS;

/// Adds DejaVu Sans (bundled, `assets/fonts/`) as a fallback of every family, for the
/// symbols egui's default fonts lack (`ẋ`, `ẏ`, `θ̇`, `ℓ`). Call once per context.
pub fn install_fonts(ctx: &egui::Context) {
    let data = egui::FontData::from_static(include_bytes!("../../../assets/fonts/DejaVuSans.ttf"));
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
    /// A change waiting for the run's recording, `(before, after)`.
    pending: Option<(ControlSettings, ControlSettings)>,
    /// A recording has been asked for.
    awaiting: bool,
    /// Gamepad axes `[θ̇, ẋ, ẏ]` in `[-1, 1]`, polled by the platform layer.
    pub gamepad: Option<[f64; 3]>,
    /// Files the user asked for, to be saved by the platform layer.
    pub downloads: Vec<Download>,
    /// Set when the user asks to load a replay file; the platform layer opens a picker
    /// and hands the text to [`SimApp::load_replay`].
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
}

/// Time between frames while the simulation runs as fast as possible: the platform
/// layer's wake-up on new telemetry also waits this long.
pub const FRAME_WHILE_FAST: std::time::Duration = std::time::Duration::from_millis(100);

/// Length of the end-effector trail in the arm view, s.
const TRAIL_SECONDS: f64 = 20.0;

impl SimApp {
    /// The app over `link`, starting on the first scenario and running at real time. The
    /// link is watched: a runner that dies is replaced and the run restored
    /// ([`crate::recovery`]).
    pub fn new(link: Box<dyn SimLink>) -> Self {
        let mut app = Self {
            link: Recovering::new(link),
            state: RunState::default(),
            hand: HandController::default(),
            controller: ControllerView::default(),
            run: RunView::default(),
            plots: PlotsView::default(),
            view: ArmView::new(None),
            probes: Probes::default(),
            whatif: None,
            pending: None,
            awaiting: false,
            gamepad: None,
            downloads: Vec::new(),
            wants_upload: false,
            fonts_installed: false,
            tab: Tab::Plots,
            sweep_view: SweepView::default(),
            sweep: None,
            tune: None,
            pool: None,
            debrief: Debrief::default(),
            instructor: InstructorView::default(),
            tour: Default::default(),
            faults_sent: Vec::new(),
            wants_link: None,
        };
        app.load_scenario("fig13");
        app
    }

    /// Gives the sweep a pool of `size` workers, each made by `spawn`.
    pub fn with_pool(mut self, spawn: Spawner, size: usize) -> Self {
        self.pool = Some((spawn, size.max(1)));
        self
    }

    /// Shows a centre panel.
    pub fn set_tab(&mut self, tab: Tab) {
        self.tab = tab;
    }

    /// The sweep panel's form (to set its axes from a test or script).
    pub fn sweep_form(&mut self) -> &mut SweepView {
        &mut self.sweep_view
    }

    /// The latest sweep, if any.
    pub fn sweep(&self) -> Option<&SweepJob> {
        self.sweep.as_ref()
    }

    /// The training debrief (its best attempts per task: the platform layer keeps them).
    pub fn debrief(&mut self) -> &mut Debrief {
        &mut self.debrief
    }

    /// The latest tuning, if any.
    pub fn tune(&self) -> Option<&TuneJob> {
        self.tune.as_ref()
    }

    /// Draws the arm view with wgpu on `render_state` (eframe's, from its creation context);
    /// without one the view says that it cannot draw.
    pub fn with_wgpu(mut self, render_state: Option<&eframe::egui_wgpu::RenderState>) -> Self {
        self.view = ArmView::new(render_state);
        self
    }

    /// Chooses the plot window: `Some(10.0)`, `Some(30.0)`, `Some(60.0)` s or `None` (all).
    pub fn set_window(&mut self, seconds: Option<f64>) {
        self.plots.set_window(seconds);
    }

    /// The latest status received.
    pub fn status(&self) -> Option<&Status> {
        self.state.status.as_ref()
    }

    /// The latest telemetry sample received.
    pub fn latest(&self) -> Option<&Telemetry> {
        self.state.latest.as_ref()
    }

    /// Errors reported by the worker (most recent last).
    pub fn errors(&self) -> &[String] {
        &self.state.errors
    }

    /// Samples held for the plots.
    pub fn history_len(&self) -> usize {
        self.state.history.len()
    }

    /// The run's state.
    pub fn state(&self) -> &RunState {
        &self.state
    }

    /// The latest what-if comparison, if any.
    pub fn whatif(&self) -> Option<&WhatIf> {
        self.whatif.as_ref()
    }

    /// The link to the runner (to watch its recoveries).
    pub fn link(&self) -> &Recovering {
        &self.link
    }

    /// Kills the runner, as a test of recovery.
    pub fn crash_runner(&mut self, how: crate::link::Crash) {
        self.link.crash(how);
    }

    /// The latest status and sample as JSON, for tests and scripts.
    pub fn status_json(&self) -> String {
        let whatif = self.whatif.as_ref().map_or("null".to_string(), |w| {
            format!(
                "{{\"change\":{},\"done\":{},\"progress\":{}}}",
                rms_protocol::to_json(&w.describe()),
                w.done,
                w.progress()
            )
        });
        let recoveries = rms_protocol::to_json(&self.link.recoveries().collect::<Vec<_>>());
        let sweep =
            self.sweep.as_ref().map_or("null".into(), |j| j.status_json(crate::recovery::wall_clock()));
        let tune = self.tune.as_ref().map_or("null".into(), |t| t.status_json(crate::recovery::wall_clock()));
        let task = self.state.sheet().map_or("null".to_string(), |s| {
            let reason = match &s.state {
                rms_tasks::State::Failed { reason } => rms_protocol::to_json(reason),
                _ => "null".into(),
            };
            let replayed = match self.debrief.replayed() {
                None => "null".to_string(),
                Some(Ok((score, points))) => format!("{{\"score\":{score},\"points\":{points}}}"),
                Some(Err(e)) => format!("{{\"error\":{}}}", rms_protocol::to_json(&e)),
            };
            format!(
                "{{\"name\":{},\"state\":\"{}\",\"reason\":{reason},\"elapsed_s\":{},\"score\":{},\"grade\":\"{}\",\"debrief\":{},\"replayed\":{replayed},\"tracks\":{},\"slowest_frame_s\":{}}}",
                rms_protocol::to_json(&s.name),
                s.state.name(),
                s.elapsed_s,
                s.score,
                s.grade,
                self.debrief.is_open(),
                rms_protocol::to_json(&self.debrief.tracks(&s.name)),
                self.debrief.slowest_frame_s,
            )
        });
        let (deflection, sent) = self.hand.held();
        let hand = format!(
            "{{\"gamepad\":{},\"deflection\":{},\"sent\":{}}}",
            rms_protocol::to_json(&self.gamepad),
            rms_protocol::to_json(&deflection),
            rms_protocol::to_json(&sent)
        );
        let extra = format!(
            "\"hand\":{hand},\"recoveries\":{recoveries},\"sweep\":{sweep},\"tune\":{tune},\"task\":{task},\"attempts\":{},\"link\":{},\"link_error\":{},\"tour\":{}",
            self.debrief.attempts.len(),
            rms_protocol::to_json(&self.state.shared),
            rms_protocol::to_json(&self.state.link_error),
            self.tour.is_open(),
        );
        self.state.status_json(&self.probes, &whatif, &extra)
    }

    /// Forgets any what-if of the run before.
    fn forget_whatif(&mut self) {
        self.whatif = None;
        self.pending = None;
        self.awaiting = false;
        self.state.recording = None;
    }

    /// A setting changed: compare before and after on this run's input, once its
    /// recording comes.
    fn what_if(&mut self, (before, after): (ControlSettings, ControlSettings)) {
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
    fn start_whatif(&mut self) {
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

    fn load_scenario(&mut self, name: &str) {
        if let Some(sc) = rms_protocol::scenario(name) {
            self.run_scenario(sc);
        }
    }

    /// The run becomes no task's.
    fn leave_task(&mut self) {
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
    /// controller, the gains and the faults sent.
    pub fn share_query(&self) -> String {
        let settings = self.state.status.as_ref().map(|s| s.settings);
        let link = crate::share::Link {
            task: self.state.task.as_ref().map(|t| t.name.clone()),
            scenario: (self.state.task.is_none() && rms_protocol::scenario(&self.state.scenario).is_some())
                .then(|| self.state.scenario.clone()),
            controller: settings.map(|s| s.controller),
            gains: settings.map(|s| s.gains),
            faults: self.faults_sent.clone(),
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
        self.state.start(&task.name, Some(task.setup.settings()), rms_core::Params::default());
        self.state.title = task.title.clone();
        self.controller.restart(task.setup.settings());
        self.hand.restart();
        self.link.send(&Command::Task { task: Box::new(task.clone()) });
        self.link.send(&Command::Run);
        self.state.task = Some(task);
        self.debrief.start(name);
        self.faults_sent.clear();
    }

    /// Runs `sc` from its start (a bundled scenario, or one with a sweep cell's gains).
    fn run_scenario(&mut self, sc: rms_core::Scenario) {
        self.forget_whatif();
        self.leave_task();
        self.state.start(&sc.name, Some(sc.settings()), rms_core::Params::default());
        self.controller.restart(sc.settings());
        self.hand.restart();
        self.link.send(&Command::Scenario { scenario: Box::new(sc) });
        self.link.send(&Command::Run);
    }

    fn sweep_action(&mut self, action: SweepAction) {
        let now = crate::recovery::wall_clock();
        match action {
            SweepAction::Start(grid, metric) => {
                let Some((spawn, size)) = &self.pool else {
                    self.state.error("sweep: this build has no pool of workers".into());
                    return;
                };
                if let Some(j) = &mut self.sweep {
                    j.cancel(now);
                }
                match SweepJob::start(*grid, &metric, spawn, *size, now) {
                    Ok(job) => self.sweep = Some(job),
                    Err(e) => self.state.error(format!("sweep: {e}")),
                }
            }
            SweepAction::Cancel => {
                if let Some(j) = &mut self.sweep {
                    j.cancel(now);
                }
            }
            SweepAction::Load(sc) => self.run_scenario(*sc),
            SweepAction::Tune(spec) => {
                let Some((spawn, _)) = &self.pool else {
                    self.state.error("tune: this build has no pool of workers".into());
                    return;
                };
                if let Some(t) = &mut self.tune {
                    t.cancel(now);
                }
                match TuneJob::start(*spec, spawn, now) {
                    Ok(t) => self.tune = Some(t),
                    Err(e) => self.state.error(format!("tune: {e}")),
                }
            }
            SweepAction::CancelTune => {
                if let Some(t) = &mut self.tune {
                    t.cancel(now);
                }
            }
            SweepAction::Error(e) => self.state.error(e),
        }
    }

    /// Loads a replay file's text and runs it from its start; a bad file is reported and
    /// changes nothing.
    pub fn load_replay(&mut self, text: &str) {
        let parsed = rms_core::json::from_str::<rms_protocol::Replay>(text)
            .and_then(|replay| replay.validate().map(|()| replay));
        match parsed {
            Ok(replay) => {
                self.forget_whatif();
                self.leave_task();
                // The arm view draws the replayed arm (its link lengths and payload).
                self.state.start(&replay.scenario, None, replay.start.params.clone());
                self.controller.restart(replay.start.state.settings);
                self.hand.restart();
                self.link.send(&Command::Replay { replay: Box::new(replay) });
                self.link.send(&Command::Run);
            }
            Err(e) => self.state.error(format!("not a replay file: {e}")),
        }
    }

    /// Receives replies: batches into the history, exports into downloads.
    pub fn receive(&mut self) {
        self.state.receive(self.link.poll());
        if let Some(r) = self.link.recoveries().last() {
            self.state.recovered = Some(r.clone());
        }
        self.downloads.append(&mut self.state.downloads);
        self.start_whatif();
        if self.debrief.wants_recording()
            && let Some(r) = self.state.recording.take()
        {
            self.debrief.recorded(&r);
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

    fn act(&mut self, actions: Vec<RunAction>) {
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

    /// The wgpu arm view with the latest sample; its probe points go into the probes.
    fn arm_view(&mut self, ui: &mut egui::Ui) {
        let state = &self.state;
        let payload = state.status.as_ref().is_none_or(|s| s.settings.payload);
        let now = state.history.last_time().unwrap_or(0.0);
        let trail = state.history.trail(now - TRAIL_SECONDS);
        let input = state.latest.as_ref().map(|telemetry| crate::arm_view::scene::Input {
            telemetry,
            payload,
            trail: &trail,
            trail_seconds: TRAIL_SECONDS,
            twin: state
                .twin_latest
                .as_ref()
                .filter(|_| state.status.as_ref().is_some_and(|s| s.twin.is_some())),
            task: state.task.as_ref().map(|t| (t, state.sheet().map_or(0, |s| s.waypoints))),
            limited_view: state.status.as_ref().and_then(|s| {
                s.faults.iter().rev().find_map(|f| match f {
                    rms_core::Fault::LimitedView { radius } => Some(*radius),
                    _ => None,
                })
            }),
        });
        let probes = self.view.show(ui, &state.params, &state.scenario, input);
        if let Some(r) = probes.rect {
            self.probes.insert("arm_view".into(), r);
        }
        for (name, [x, y]) in probes.points {
            self.probes.insert(format!("arm_{name}"), [x, y, 0.0, 0.0]);
        }
    }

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
        egui::Panel::left("controls").resizable(false).default_size(300.0).show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                actions = self.run.show(ui, &self.state, &mut self.link, &mut self.probes);
                ui.separator();
                self.hand.show(ui, keys, self.gamepad, self.state.status.as_ref(), &mut self.link);
                ui.separator();
                change =
                    self.controller.show(ui, self.state.status.as_ref(), &mut self.link, &mut self.probes);
                ui.separator();
                instructed = self.instructor.show(ui, self.state.status.as_ref(), &mut self.probes);
            });
        });
        self.act(actions);
        if let Some(change) = change {
            self.what_if(change);
        }
        match instructed {
            Some(InstructorAction::Schedule(f)) => self.send_fault(f),
            Some(InstructorAction::Clear) => {
                self.link.send(&Command::Fault { fault: None, at: None });
                self.faults_sent.clear();
            }
            None => {}
        }
        egui::Panel::top("readouts").show(ui, |ui| {
            if crate::views::readouts::show(ui, &self.state, &mut self.link) {
                self.state.clear_history();
            }
            if let Some(w) = &self.whatif
                && crate::views::readouts::whatif(ui, w)
            {
                self.whatif = None;
            }
            Debrief::heads_up(ui, &self.state);
        });
        egui::Panel::right("arm").resizable(false).default_size(380.0).show(ui, |ui| {
            self.state.history.prepare();
            self.arm_view(ui)
        });
        let mut sweep_action = None;
        egui::CentralPanel::default().show(ui, |ui| {
            ui.horizontal(|ui| {
                for (tab, label, probe) in
                    [(Tab::Plots, "Plots", "tab_plots"), (Tab::Sweep, "Gain sweep", "tab_sweep")]
                {
                    let r = ui.selectable_value(&mut self.tab, tab, label);
                    self.probes.mark(probe, &r);
                }
            });
            ui.separator();
            match self.tab {
                Tab::Plots => {
                    self.state.history.prepare();
                    self.state.twin_history.prepare();
                    if let Some(w) = &mut self.whatif {
                        w.before.history.prepare();
                        w.after.history.prepare();
                    }
                    let ghosts = self.whatif.as_ref().map(|w| (&w.before.history, &w.after.history));
                    self.plots.show(ui, &self.state, ghosts)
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
        if let Some(a) = sweep_action {
            self.sweep_action(a);
        }
        self.debrief.update(&self.state, &mut self.link);
        self.debrief.tick();
        if self.debrief.busy() {
            ui.ctx().request_repaint();
        }
        self.tour.show(ui.ctx(), &mut self.probes);
        let (action, download) = self.debrief.show(ui.ctx(), &self.state, &mut self.probes);
        self.downloads.extend(download);
        if let Some(DebriefAction::FlyAgain(name)) = action {
            self.load_task(&name);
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
