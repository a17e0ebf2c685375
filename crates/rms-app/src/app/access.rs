//! Making the app, and what the platform layer and the tests read of it.

use super::{SimApp, Tab};
use crate::arm_view::ArmView;
use crate::link::SimLink;
use crate::probes::Probes;
use crate::recovery::Recovering;
use crate::state::RunState;
use crate::sweep::{SweepJob, TuneJob};
use crate::views::controller::ControllerView;
use crate::views::debrief::Debrief;
use crate::views::hand::HandController;
use crate::views::instructor::InstructorView;
use crate::views::plots::PlotsView;
use crate::views::run::RunView;
use crate::views::sweep::SweepView;
use crate::whatif::WhatIf;
use rms_core::Telemetry;
use rms_protocol::Status;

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
            analysis: crate::analysis::Analysis::default(),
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
            params_sent: rms_core::Params::default(),
            scheme: rms_core::Params::default().numerics.scheme,
            recoveries_seen: 0,
            wants_link: None,
        };
        app.load_scenario("fig13");
        app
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
}
