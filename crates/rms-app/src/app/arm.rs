//! The arm view's panel: the latest sample, the trail, the twin, the task's goal.

use super::{SimApp, TRAIL_SECONDS};
use eframe::egui;

impl SimApp {
    /// The wgpu arm view with the latest sample; its probe points go into the probes.
    pub(super) fn arm_view(&mut self, ui: &mut egui::Ui) {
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
}
