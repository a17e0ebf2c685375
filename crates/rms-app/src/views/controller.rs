//! The controller and plant settings: controller, gains (for the modified controller,
//! which alone uses them), filter, fidelity, link friction, torque limit, payload.

use crate::link::SimLink;
use crate::probes::Probes;
use eframe::egui;
use rms_core::{
    ControlSettings, ControllerKind, Fidelity, GainSet, Gains, Governor, LinkFriction, LinkStates,
    TachFilterKind,
};
use rms_protocol::{Command, Status};

/// The settings being edited: they follow the run's until the user changes one.
#[derive(Default)]
pub struct ControllerView {
    editing: ControlSettings,
    seen: Option<ControlSettings>,
    /// Set when the user chose a comparison (the run restarts: a what-if of the run before
    /// is stale); the app takes it.
    pub compared: bool,
}

impl ControllerView {
    /// A new run: take its settings as they come.
    pub fn restart(&mut self, settings: ControlSettings) {
        self.editing = settings;
        self.seen = None;
    }

    /// The panel; sends the settings when the user changed one, and returns the change
    /// (before, after).
    pub fn show(
        &mut self,
        ui: &mut egui::Ui,
        status: Option<&Status>,
        link: &mut dyn SimLink,
        probes: &mut Probes,
    ) -> Option<(ControlSettings, ControlSettings)> {
        if let Some(st) = status
            && self.seen != Some(st.settings)
        {
            self.editing = st.settings;
            self.seen = Some(st.settings);
        }
        ui.heading("Controller");
        let mut s = self.editing;
        let (rms, modified) = ui
            .horizontal(|ui| {
                (
                    ui.selectable_value(&mut s.controller, ControllerKind::Rms, "RMS"),
                    ui.selectable_value(&mut s.controller, ControllerKind::Modified, "Modified"),
                )
            })
            .inner;
        probes.mark("controller_rms", &rms);
        probes.mark("controller_modified", &modified);
        if s.controller == ControllerKind::Modified {
            gains_editor(ui, &mut s, probes);
        } else {
            ui.small("The RMS controller has no gains to set here (Table 5 parameters).");
        }
        self.compared |= compare_with(ui, status, link, probes);
        egui::ComboBox::from_label("filter").selected_text(format!("{:?}", s.filter)).show_ui(ui, |ui| {
            ui.selectable_value(&mut s.filter, TachFilterKind::H, "H (RMS)");
            ui.selectable_value(&mut s.filter, TachFilterKind::H1, "H1 (high-pass)");
            ui.selectable_value(&mut s.filter, TachFilterKind::H2, "H2 (band-pass)");
        });
        ui.horizontal(|ui| {
            ui.selectable_value(&mut s.fidelity, Fidelity::Simplified, "Simplified");
            ui.selectable_value(&mut s.fidelity, Fidelity::Full, "Full");
        });
        ui.horizontal(|ui| {
            ui.label("link friction");
            ui.selectable_value(&mut s.link_friction, LinkFriction::Sticking, "sticking").on_hover_text(
                "Links stick at rest until the torque on them exceeds the breakaway level (default).",
            );
            let r = ui
                .selectable_value(&mut s.link_friction, LinkFriction::Discontinuous, "discontinuous")
                .on_hover_text(
                    "As the report has it: T_of sgn(rate), no stick logic (chatters about zero rate).",
                );
            probes.mark("link_friction_discontinuous", &r);
        });
        ui.horizontal(|ui| {
            let r = ui.checkbox(&mut s.torque_limit, "torque limit");
            probes.mark("torque_limit", &r);
            let mut on = s.governor == Governor::On;
            let r = ui.checkbox(&mut on, "governor").on_hover_text(
                "Saturation avoidance (the report's future work): the commanded rates are slowed \
                 ahead of torque saturation, predicted from the control law each sample, instead \
                 of the torque being clamped. Its scale σ shows in the torque plot.",
            );
            s.governor = if on { Governor::On } else { Governor::Off };
            probes.mark("governor", &r);
        });
        let mut observed = s.link_states == LinkStates::Observed;
        let r = ui.checkbox(&mut observed, "observed link states").on_hover_text(
            "The report's future work: the modified controller reads link angles and rates \
             estimated from the motor measurements alone (the RMS sensors) by a nonlinear \
             observer, instead of measuring them. Its estimate error replaces the gear \
             deflection plot.",
        );
        s.link_states = if observed { LinkStates::Observed } else { LinkStates::Measured };
        probes.mark("link_states", &r);
        let r = ui.checkbox(&mut s.payload, "payload");
        probes.mark("payload", &r);
        if let Some(st) = status {
            let l = st.limits;
            crate::views::text::small(
                ui,
                &format!(
                    "Rate limits in force: ẋ {} m/s, ẏ {} m/s, V {} m/s, θ̇ {} rad/s, joints {} rad/s",
                    l.x_dot, l.y_dot, l.v, l.theta_dot, l.joint
                ),
            );
        }
        if s != self.editing {
            let before = self.editing;
            self.editing = s;
            link.send(&Command::Settings { settings: s });
            return Some((before, s));
        }
        None
    }
}

/// The choices of a side-by-side second controller: off, the RMS controller, the
/// modified one with each of the report's gain sets.
fn compare_choices() -> Vec<(String, &'static str, Option<rms_protocol::ControllerChoice>)> {
    use rms_protocol::ControllerChoice;
    let mut out = vec![
        ("off".to_string(), "compare_off", None),
        (
            "RMS controller".to_string(),
            "compare_rms",
            Some(ControllerChoice { controller: ControllerKind::Rms, gains: GainSet::Gain2.gains() }),
        ),
    ];
    for (set, probe) in GainSet::ALL.into_iter().zip(["compare_gain1", "compare_gain2", "compare_gain3"]) {
        out.push((
            format!("modified, {}", set.label()),
            probe,
            Some(ControllerChoice { controller: ControllerKind::Modified, gains: set.gains() }),
        ));
    }
    out
}

/// "Compare with": a second controller run side by side (it restarts the run, both from
/// its start, on the same operator input, the run keeping its settings); whether one was
/// chosen.
fn compare_with(
    ui: &mut egui::Ui,
    status: Option<&Status>,
    link: &mut dyn SimLink,
    probes: &mut Probes,
) -> bool {
    let current = status.and_then(|s| s.twin.as_ref()).map(|t| t.with);
    let label = current.map_or("off".to_string(), |w| w.label());
    let mut sent = false;
    ui.horizontal(|ui| {
        let combo = egui::ComboBox::from_label("compare with").selected_text(label).show_ui(ui, |ui| {
            for (name, probe, with) in compare_choices() {
                let r = ui.selectable_label(current == with, name);
                probes.mark(probe, &r);
                if r.clicked() && current != with {
                    link.send(&Command::Compare { with });
                    sent = true;
                }
            }
        });
        probes.mark("compare", &combo.response);
    })
    .response
    .on_hover_text(
        "Runs a second controller beside this one, from the same start, on the same hand-controller input: \
         the arm view draws both, every plot shows both (B dotted). Choosing one restarts the run with its settings.",
    );
    sent
}

/// The gain set and the four gains (a typed gain outside its range is not taken).
fn gains_editor(ui: &mut egui::Ui, s: &mut ControlSettings, probes: &mut Probes) {
    let preset = s.gains.preset();
    egui::ComboBox::from_label("gains").selected_text(preset.map_or("custom", |g| g.label())).show_ui(
        ui,
        |ui| {
            for g in GainSet::ALL {
                if ui.selectable_label(preset == Some(g), g.label()).clicked() {
                    s.gains = g.gains();
                }
            }
        },
    );
    let mut gains = s.gains;
    egui::Grid::new("gains").num_columns(2).show(ui, |ui| {
        for (label, value, unit, probe) in [
            ("K_pℓ", &mut gains.kp_link, "1/s²", "gain_kp_link"),
            ("K_vℓ", &mut gains.kv_link, "1/s", "gain_kv_link"),
            ("k_p", &mut gains.kp_motor, "V/rad", "gain_kp_motor"),
            ("k_v", &mut gains.kv_motor, "V s/rad", "gain_kv_motor"),
        ] {
            ui.label(label);
            let r = ui.add(
                egui::DragValue::new(value).speed(0.01).range(0.0..=Gains::MAX).suffix(format!(" {unit}")),
            );
            probes.mark(probe, &r);
            ui.end_row();
        }
    });
    if gains.validate().is_ok() {
        s.gains = gains;
    }
}
