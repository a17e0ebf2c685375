//! The instructor's panel: inject a fault or training condition now, at a set time, or
//! when a condition is met (a joint angle passed, the end effector entering a region);
//! the faults in force and those armed; clear them all.

use crate::probes::Probes;
use eframe::egui;
use rms_core::Fault;
use rms_core::fault::{KINDS, Scheduled};
use rms_protocol::{Status, Trigger};

/// What the instructor asked for.
#[derive(Debug, Clone, PartialEq)]
pub enum InstructorAction {
    /// Inject now, at a time, or arm a fault for when a condition is met.
    Schedule(Scheduled),
    /// Clear every fault.
    Clear,
}

/// When the fault comes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum When {
    Now,
    At,
    JointAbove,
    JointBelow,
    Region,
}

/// The panel's own state: the fault being set up.
pub struct InstructorView {
    kind: usize,
    index: usize,
    value: f64,
    when: When,
    at: f64,
    joint: usize,
    angle: f64,
    zone: [f64; 4],
}

impl Default for InstructorView {
    fn default() -> Self {
        Self {
            kind: 0,
            index: 2,
            value: 0.5,
            when: When::Now,
            at: 10.0,
            joint: 1,
            angle: 1.35,
            zone: [12.0, 0.0, 13.0, 1.0],
        }
    }
}

impl InstructorView {
    fn fault(&self) -> Fault {
        (KINDS[self.kind].make)(self.index.min(2), self.value)
    }

    /// The panel.
    pub fn show(
        &mut self,
        ui: &mut egui::Ui,
        status: Option<&Status>,
        probes: &mut Probes,
    ) -> Option<InstructorAction> {
        let mut action = None;
        let panel = egui::Frame::group(ui.style()).show(ui, |ui| {
            ui.set_width(ui.available_width());
            ui.strong("The instructor's panel: faults and training conditions, now, at a time or when a condition is met");
            let kind =
                egui::ComboBox::from_label("fault").selected_text(KINDS[self.kind].label).show_ui(ui, |ui| {
                    for (i, kind) in KINDS.iter().enumerate() {
                        ui.selectable_value(&mut self.kind, i, kind.label);
                    }
                });
            probes.mark("fault_kind", &kind.response);
            let rms_core::fault::Kind { index, value, .. } = KINDS[self.kind];
            ui.horizontal(|ui| {
                if !index.is_empty() {
                    ui.label(index);
                    for i in 0..3 {
                        ui.selectable_value(&mut self.index, i, format!("{}", i + 1));
                    }
                }
                if !value.is_empty() {
                    ui.add(egui::DragValue::new(&mut self.value).speed(0.01).prefix(format!("{value} ")));
                }
            });
            ui.horizontal_wrapped(|ui| {
                ui.label("when");
                for (w, label) in [
                    (When::Now, "now"),
                    (When::At, "at t ="),
                    (When::JointAbove, "joint above"),
                    (When::JointBelow, "joint below"),
                    (When::Region, "end effector in box"),
                ] {
                    ui.selectable_value(&mut self.when, w, label);
                }
            });
            ui.horizontal(|ui| match self.when {
                When::Now => {}
                When::At => {
                    ui.add(egui::DragValue::new(&mut self.at).speed(0.1).range(0.0..=1e5).suffix(" s"));
                }
                When::JointAbove | When::JointBelow => {
                    ui.label("joint");
                    for i in 0..3 {
                        ui.selectable_value(&mut self.joint, i, format!("{}", i + 1));
                    }
                    ui.add(
                        egui::DragValue::new(&mut self.angle).speed(0.005).range(-10.0..=10.0).suffix(" rad"),
                    );
                }
                When::Region => {
                    for (v, p) in self.zone.iter_mut().zip(["x ", "y ", "to x ", "y "]) {
                        ui.add(egui::DragValue::new(v).speed(0.05).prefix(p));
                    }
                }
            });
            ui.horizontal(|ui| {
                let go = ui.button(if self.when == When::Now { "Inject" } else { "Arm the fault" });
                probes.mark("fault_inject", &go);
                if go.clicked() {
                    let fault = self.fault();
                    let zone = rms_tasks::Zone {
                        min: [self.zone[0], self.zone[1]],
                        max: [self.zone[2], self.zone[3]],
                    };
                    let (at, when) = match self.when {
                        When::Now => (None, None),
                        When::At => (Some(self.at), None),
                        When::JointAbove => {
                            (None, Some(Trigger::JointAbove { joint: self.joint, angle: self.angle }))
                        }
                        When::JointBelow => {
                            (None, Some(Trigger::JointBelow { joint: self.joint, angle: self.angle }))
                        }
                        When::Region => (None, Some(Trigger::EndEffectorIn { zone })),
                    };
                    action = Some(InstructorAction::Schedule(Scheduled { at, when, fault }));
                }
                let clear = ui.button("Clear all faults");
                probes.mark("fault_clear", &clear);
                if clear.clicked() {
                    action = Some(InstructorAction::Clear);
                }
            });
            if let Some(st) = status {
                for f in &st.faults {
                    ui.colored_label(
                        egui::Color32::from_rgb(235, 110, 90),
                        format!("in force: {}", f.label()),
                    );
                }
                for a in &st.armed {
                    ui.colored_label(egui::Color32::GOLD, format!("armed: {a}"));
                }
            }
        });
        probes.mark("instructor_panel", &panel.response);
        action
    }
}
