//! The hand controller: keys, on-screen buttons (they spring back) and a gamepad give a
//! deflection in `[-1, 1]` per axis; full deflection commands the rate limit in force.

use super::text;
use crate::link::SimLink;
use crate::state::RunState;
use eframe::egui;
use rms_core::{CommandMode, OperatorCommand, Profile};
use rms_protocol::{Command, Status};

/// Keys of the hand controller: `(negative, positive)` per axis `[θ̇, ẋ, ẏ]` (or joints 1–3).
pub const KEYS: [(egui::Key, egui::Key, &str); 3] = [
    (egui::Key::E, egui::Key::Q, "Q / E: +θ̇ / −θ̇ (joint 1)"),
    (egui::Key::A, egui::Key::D, "A / D: −ẋ / +ẋ (joint 2)"),
    (egui::Key::S, egui::Key::W, "S / W: −ẏ / +ẏ (joint 3)"),
];

/// The profile choice.
#[derive(Debug, Clone, Copy, PartialEq)]
enum ProfileChoice {
    Step,
    Ramp,
    Exponential,
}

/// The hand controller's state.
pub struct HandController {
    mode: CommandMode,
    profile: ProfileChoice,
    ramp_time: f64,
    /// Deflection of each axis in `[-1, 1]`, from keys, on-screen buttons, gamepad.
    deflection: [f64; 3],
    sent: Option<OperatorCommand>,
    /// The deflection last acted on: a scenario's own command runs until the operator moves
    /// the hand controller.
    acted: [f64; 3],
}

impl Default for HandController {
    fn default() -> Self {
        Self {
            mode: CommandMode::Cartesian,
            profile: ProfileChoice::Step,
            ramp_time: 2.0,
            deflection: [0.0; 3],
            sent: None,
            acted: [0.0; 3],
        }
    }
}

impl HandController {
    /// The deflection of each axis this frame, `[-1, 1]`, and the command last sent.
    pub fn held(&self) -> ([f64; 3], Option<OperatorCommand>) {
        (self.deflection, self.sent)
    }

    /// Whether the operator has moved the controller in this run (it is then hand-flown).
    pub fn moved(&self) -> bool {
        self.sent.is_some()
    }

    /// A new run: the scenario's own command runs until the operator moves the controller.
    pub fn restart(&mut self) {
        self.acted = [0.0; 3];
        self.sent = None;
    }

    /// Keyboard deflections `[θ̇, ẋ, ẏ]` held this frame.
    pub fn keys(ctx: &egui::Context) -> [f64; 3] {
        ctx.input(|i| {
            let axis =
                |neg: egui::Key, pos: egui::Key| f64::from(i.key_down(pos) as i8 - i.key_down(neg) as i8);
            [
                axis(KEYS[0].0, KEYS[0].1),
                axis(KEYS[1].0, KEYS[1].1) + axis(egui::Key::ArrowLeft, egui::Key::ArrowRight),
                axis(KEYS[2].0, KEYS[2].1) + axis(egui::Key::ArrowDown, egui::Key::ArrowUp),
            ]
        })
    }

    fn limits(&self, status: Option<&Status>) -> [f64; 3] {
        match (self.mode, status.map(|s| s.limits)) {
            (_, None) => [0.0; 3],
            (CommandMode::Cartesian, Some(l)) => [l.theta_dot, l.x_dot, l.y_dot],
            (CommandMode::Joint, Some(l)) => [l.joint; 3],
        }
    }

    /// Sends the command if the operator moved the controller.
    fn send(&mut self, status: Option<&Status>, link: &mut dyn SimLink) {
        if self.deflection == self.acted && self.sent.is_none() {
            return;
        }
        self.acted = self.deflection;
        let limits = self.limits(status);
        let rates = std::array::from_fn(|i| rms_core::math::clamp(self.deflection[i], -1.0, 1.0) * limits[i]);
        let profile = match self.profile {
            ProfileChoice::Step => Profile::Step,
            ProfileChoice::Ramp => Profile::Ramp { time: self.ramp_time },
            ProfileChoice::Exponential => Profile::Exponential { tau: self.ramp_time / 3.0 },
        };
        let command = OperatorCommand { mode: self.mode, rates, profile };
        if self.sent != Some(command) {
            link.send(&Command::Operator { command });
            self.sent = Some(command);
        }
    }

    /// What the operator commands against what the arm is given after the rate limits
    /// (resolved rate scales every axis down together when a joint would exceed its limit),
    /// per moved axis, in cm/s or mrad/s.
    fn delivered(&self, ui: &mut egui::Ui, state: &RunState) {
        if self.mode != CommandMode::Cartesian {
            return;
        }
        // Always the same rows, so that the panel does not move under the pointer.
        let (command, sample) = match (&state.status, &state.latest) {
            (Some(st), Some(s)) if st.command.mode == CommandMode::Cartesian => (st.command.rates, Some(s)),
            _ => ([0.0; 3], None),
        };
        let delivered = sample.map_or([0.0; 3], |s| s.pose_rate_ref);
        let scaled = sample.is_some_and(|s| s.cartesian_scale > 1.0 || s.joint_scale > 1.0);
        let color = if scaled { crate::views::brief::AMBER } else { ui.visuals().text_color() };
        egui::Grid::new("delivered").num_columns(3).spacing([10.0, 0.0]).show(ui, |ui| {
            ui.small("");
            ui.small("commanded");
            ui.small("delivered");
            ui.end_row();
            for (i, (name, unit, k)) in
                [("θ̇", "mrad/s", 1e3), ("ẋ", "cm/s", 1e2), ("ẏ", "cm/s", 1e2)].into_iter().enumerate()
            {
                text::small(ui, &format!("{name} ({unit})"));
                ui.small(format!("{:+.2}", k * command[i]));
                ui.label(egui::RichText::new(format!("{:+.2}", k * delivered[i])).small().color(color));
                ui.end_row();
            }
        });
        let note = match sample {
            Some(s) if scaled => format!(
                "Rate limit: scaled down, Cartesian r {:.2}, joints s {:.2} (a joint would pass its rate limit)",
                s.cartesian_scale, s.joint_scale
            ),
            _ => "Rate limit: not scaling the command".to_string(),
        };
        ui.label(egui::RichText::new(note).small().color(color));
    }

    /// The panel: mode, profile, the on-screen buttons and the key help; sends the command.
    pub fn show(
        &mut self,
        ui: &mut egui::Ui,
        keys: [f64; 3],
        gamepad: Option<[f64; 3]>,
        state: &RunState,
        link: &mut dyn SimLink,
    ) {
        let status = state.status.as_ref();
        ui.heading("Hand controller");
        ui.horizontal(|ui| {
            ui.selectable_value(&mut self.mode, CommandMode::Cartesian, "End effector");
            ui.selectable_value(&mut self.mode, CommandMode::Joint, "Single joint");
        });
        ui.horizontal(|ui| {
            ui.label("Profile");
            ui.selectable_value(&mut self.profile, ProfileChoice::Step, "step");
            ui.selectable_value(&mut self.profile, ProfileChoice::Ramp, "ramp");
            ui.selectable_value(&mut self.profile, ProfileChoice::Exponential, "exp");
        });
        if self.profile != ProfileChoice::Step {
            ui.add(egui::Slider::new(&mut self.ramp_time, 0.5..=20.0).text("ramp time (s)"));
        }
        let names = match self.mode {
            CommandMode::Cartesian => ["θ̇", "ẋ", "ẏ"],
            CommandMode::Joint => ["joint 1", "joint 2", "joint 3"],
        };
        let mut buttons = [0.0; 3];
        egui::Grid::new("hc").num_columns(3).show(ui, |ui| {
            for (i, name) in names.iter().enumerate() {
                let minus = text::button(ui, &format!("− {name}"));
                ui.label(format!("{:+.2}", self.deflection[i]));
                let plus = text::button(ui, &format!("+ {name}"));
                if minus.is_pointer_button_down_on() {
                    buttons[i] -= 1.0;
                }
                if plus.is_pointer_button_down_on() {
                    buttons[i] += 1.0;
                }
                ui.end_row();
            }
        });
        let pad = gamepad.unwrap_or([0.0; 3]);
        for i in 0..3 {
            // Springs back to zero: the deflection is whatever is held this frame.
            let held = keys[i] + buttons[i] + pad[i];
            self.deflection[i] = if held.is_nan() { 0.0 } else { rms_core::math::clamp(held, -1.0, 1.0) };
        }
        self.delivered(ui, state);
        text::small(
            ui,
            "Keys: Q/E θ̇ · A/D or ←/→ ẋ · S/W or ↓/↑ ẏ (joints 1–3 in single-joint mode); full deflection is the rate limit in force.",
        );
        if gamepad.is_some() {
            text::small(ui, "Gamepad: left stick ẋ/ẏ, right stick θ̇.");
        }
        self.send(status, link);
    }
}
