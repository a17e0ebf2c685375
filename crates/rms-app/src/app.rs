//! The simulator's UI: hand controller, controller and gains, scenarios, run controls,
//! readouts and live plots. It sends commands over a [`SimLink`] and draws the telemetry
//! it receives; it never steps the simulation itself.

use crate::arm_view::ArmView;
use crate::history::{History, Quantity};
use crate::link::SimLink;
use eframe::egui;
use egui_plot::{HLine, Legend, Line, Plot, PlotPoints};
use rms_core::{
    CommandMode, ControlSettings, ControllerKind, Fidelity, GainSet, Gains, OperatorCommand, Profile,
    TachFilterKind, Telemetry,
};
use rms_protocol::{Command, Reply, SCENARIOS, Speed, Status};

/// The plot window choices in s (`None`: the whole history).
const WINDOWS: [(Option<f64>, &str); 4] =
    [(Some(10.0), "10 s"), (Some(30.0), "30 s"), (Some(60.0), "60 s"), (None, "all")];

/// The hand controller's profile choice.
#[derive(Debug, Clone, Copy, PartialEq)]
enum ProfileChoice {
    Step,
    Ramp,
    Exponential,
}

/// Keys of the hand controller: `(negative, positive)` per axis `[θ̇, ẋ, ẏ]` (or joints 1–3).
pub const KEYS: [(egui::Key, egui::Key, &str); 3] = [
    (egui::Key::E, egui::Key::Q, "Q / E: +θ̇ / −θ̇ (joint 1)"),
    (egui::Key::A, egui::Key::D, "A / D: −ẋ / +ẋ (joint 2)"),
    (egui::Key::S, egui::Key::W, "S / W: −ẏ / +ẏ (joint 3)"),
];

/// Something the UI wants to hand to the user: a file to save.
#[derive(Debug, Clone, PartialEq)]
pub struct Download {
    /// Suggested file name.
    pub name: String,
    /// Contents.
    pub text: String,
}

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

/// The application state.
pub struct SimApp {
    link: Box<dyn SimLink>,
    history: History,
    status: Option<Status>,
    latest: Option<Telemetry>,
    errors: Vec<String>,
    window: usize,
    mode: CommandMode,
    profile: ProfileChoice,
    ramp_time: f64,
    /// Deflection of each axis in `[-1, 1]`, from keys, on-screen buttons, gamepad.
    deflection: [f64; 3],
    sent_command: Option<OperatorCommand>,
    /// The deflection last acted on: the scenario's own command runs until the operator
    /// moves the hand controller.
    acted_deflection: [f64; 3],
    /// Settings being edited (sent when changed).
    settings: ControlSettings,
    settings_seen: Option<ControlSettings>,
    scenario: String,
    speed: Speed,
    /// Gamepad axes `[θ̇, ẋ, ẏ]` in `[-1, 1]`, polled by the platform layer.
    pub gamepad: Option<[f64; 3]>,
    /// Files the user asked for, to be saved by the platform layer.
    pub downloads: Vec<Download>,
    /// Set when the user asks to load a replay file; the platform layer opens a picker
    /// and hands the text to [`SimApp::load_replay`].
    pub wants_upload: bool,
    /// Path typed for loading a replay natively.
    replay_path: String,
    /// Screen rectangles (points: x, y, width, height) of the main controls this frame,
    /// published in [`SimApp::status_json`] so that browser tests can click them.
    rects: std::collections::BTreeMap<String, [f32; 4]>,
    fonts_installed: bool,
    /// End-effector positions (m) of the last [`TRAIL_SECONDS`], for the arm view.
    trail: std::collections::VecDeque<(f64, [f64; 2])>,
    /// The arm view.
    view: ArmView,
    /// The parameters the view draws the arm with (the report's; a loaded replay's own).
    params: rms_core::Params,
}

/// Time between frames while the simulation runs as fast as possible: the platform
/// layer's wake-up on new telemetry also waits this long.
pub const FRAME_WHILE_FAST: std::time::Duration = std::time::Duration::from_millis(100);

/// Length of the end-effector trail in the arm view, s.
const TRAIL_SECONDS: f64 = 20.0;

impl SimApp {
    /// The app over `link`, starting on the first scenario and running at real time.
    pub fn new(link: Box<dyn SimLink>) -> Self {
        let mut app = Self {
            link,
            history: History::default(),
            status: None,
            latest: None,
            errors: Vec::new(),
            window: 1,
            mode: CommandMode::Cartesian,
            profile: ProfileChoice::Step,
            ramp_time: 2.0,
            deflection: [0.0; 3],
            sent_command: None,
            acted_deflection: [0.0; 3],
            settings: ControlSettings::default(),
            settings_seen: None,
            scenario: "fig13".into(),
            speed: Speed::default(),
            gamepad: None,
            downloads: Vec::new(),
            wants_upload: false,
            replay_path: String::new(),
            rects: Default::default(),
            fonts_installed: false,
            trail: Default::default(),
            view: ArmView::new(None),
            params: rms_core::Params::default(),
        };
        app.load_scenario("fig13");
        app.link.send(&Command::Run);
        app
    }

    /// Draws the arm view with wgpu on `render_state` (eframe's, from its creation context);
    /// without one the view says that it cannot draw.
    pub fn with_wgpu(mut self, render_state: Option<&eframe::egui_wgpu::RenderState>) -> Self {
        self.view = ArmView::new(render_state);
        self
    }

    /// Chooses the plot window: `Some(10.0)`, `Some(30.0)`, `Some(60.0)` s or `None` (all).
    pub fn set_window(&mut self, seconds: Option<f64>) {
        if let Some(i) = WINDOWS.iter().position(|(w, _)| *w == seconds) {
            self.window = i;
        }
    }

    /// The latest status received.
    pub fn status(&self) -> Option<&Status> {
        self.status.as_ref()
    }

    /// The latest telemetry sample received.
    pub fn latest(&self) -> Option<&Telemetry> {
        self.latest.as_ref()
    }

    /// Errors reported by the worker (most recent last).
    pub fn errors(&self) -> &[String] {
        &self.errors
    }

    /// Samples held for the plots.
    pub fn history_len(&self) -> usize {
        self.history.len()
    }

    /// The latest status and sample as JSON, for tests and scripts.
    pub fn status_json(&self) -> String {
        format!(
            "{{\"status\":{},\"telemetry\":{},\"errors\":{},\"history\":{},\"rects\":{}}}",
            self.status.as_ref().map_or("null".into(), rms_protocol::to_json),
            self.latest.as_ref().map_or("null".into(), rms_protocol::to_json),
            rms_protocol::to_json(&self.errors),
            self.history.len(),
            rms_protocol::to_json(&self.rects)
        )
    }

    /// Records where a control is on screen.
    fn mark(&mut self, name: &str, response: &egui::Response) {
        let r = response.rect;
        self.rects.insert(name.to_string(), [r.min.x, r.min.y, r.width(), r.height()]);
    }

    fn load_scenario(&mut self, name: &str) {
        if let Some(sc) = rms_protocol::scenario(name) {
            self.scenario = name.to_string();
            self.settings = sc.settings();
            self.settings_seen = None;
            self.acted_deflection = [0.0; 3];
            self.sent_command = None;
            self.history.clear();
            self.link.send(&Command::Scenario { scenario: Box::new(sc) });
            self.link.send(&Command::Run);
        }
    }

    /// Loads a replay file's text and runs it from its start; a bad file is reported and
    /// changes nothing.
    pub fn load_replay(&mut self, text: &str) {
        let parsed = rms_core::json::from_str::<rms_protocol::Replay>(text)
            .and_then(|replay| replay.validate().map(|()| replay));
        match parsed {
            Ok(replay) => {
                // The arm view draws the replayed arm (its link lengths and payload).
                self.params = replay.start.params.clone();
                self.scenario = replay.scenario.clone();
                self.history.clear();
                self.trail.clear();
                self.acted_deflection = [0.0; 3];
                self.sent_command = None;
                self.link.send(&Command::Replay { replay: Box::new(replay) });
                self.link.send(&Command::Run);
            }
            Err(e) => self.errors.push(format!("not a replay file: {e}")),
        }
    }

    /// Receives replies: batches into the history, exports into downloads.
    pub fn receive(&mut self) {
        for reply in self.link.poll() {
            match reply {
                Reply::Batch { samples, status } => {
                    self.history.extend(&samples);
                    for s in &samples {
                        if self.trail.back().is_some_and(|(t, _)| s.t < *t) {
                            self.trail.clear();
                        }
                        self.trail.push_back((s.t, [s.pose[1], s.pose[2]]));
                    }
                    while let (Some(front), Some(back)) = (self.trail.front(), self.trail.back()) {
                        if back.0 - front.0 <= TRAIL_SECONDS {
                            break;
                        }
                        self.trail.pop_front();
                    }
                    if let Some(s) = samples.last() {
                        self.latest = Some(*s);
                    }
                    if self.settings_seen != Some(status.settings) {
                        self.settings = status.settings;
                        self.settings_seen = Some(status.settings);
                    }
                    self.status = Some(*status);
                }
                Reply::Csv { text } => {
                    self.downloads.push(Download { name: format!("{}.csv", self.scenario), text })
                }
                Reply::Replay { text } => {
                    self.downloads.push(Download { name: format!("{}-replay.json", self.scenario), text })
                }
                Reply::Error { message } => {
                    self.errors.push(message);
                    if self.errors.len() > 20 {
                        self.errors.remove(0);
                    }
                }
            }
        }
    }

    fn limits(&self) -> [f64; 3] {
        let l = self.status.as_ref().map(|s| s.limits);
        match (self.mode, l) {
            (_, None) => [0.0; 3],
            (CommandMode::Cartesian, Some(l)) => [l.theta_dot, l.x_dot, l.y_dot],
            (CommandMode::Joint, Some(l)) => [l.joint; 3],
        }
    }

    /// Sends the hand-controller command if the operator moved it.
    fn send_operator(&mut self) {
        if self.deflection == self.acted_deflection && self.sent_command.is_none() {
            return;
        }
        self.acted_deflection = self.deflection;
        let limits = self.limits();
        let rates = std::array::from_fn(|i| self.deflection[i].clamp(-1.0, 1.0) * limits[i]);
        let profile = match self.profile {
            ProfileChoice::Step => Profile::Step,
            ProfileChoice::Ramp => Profile::Ramp { time: self.ramp_time },
            ProfileChoice::Exponential => Profile::Exponential { tau: self.ramp_time / 3.0 },
        };
        let command = OperatorCommand { mode: self.mode, rates, profile };
        if self.sent_command != Some(command) {
            self.link.send(&Command::Operator { command });
            self.sent_command = Some(command);
        }
    }

    fn hand_controller(&mut self, ui: &mut egui::Ui, keys: [f64; 3]) {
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
                let minus = ui.button(format!("− {name}"));
                ui.label(format!("{:+.2}", self.deflection[i]));
                let plus = ui.button(format!("+ {name}"));
                if minus.is_pointer_button_down_on() {
                    buttons[i] -= 1.0;
                }
                if plus.is_pointer_button_down_on() {
                    buttons[i] += 1.0;
                }
                ui.end_row();
            }
        });
        let pad = self.gamepad.unwrap_or([0.0; 3]);
        for i in 0..3 {
            // Springs back to zero: the deflection is whatever is held this frame.
            self.deflection[i] = (keys[i] + buttons[i] + pad[i]).clamp(-1.0, 1.0);
        }
        for (_, _, text) in KEYS {
            ui.small(text);
        }
        ui.small("Arrow keys: ẋ and ẏ. Full deflection = the rate limit in force.");
        if self.gamepad.is_some() {
            ui.small("Gamepad: left stick ẋ/ẏ, right stick θ̇.");
        }
        self.send_operator();
    }

    fn controller_panel(&mut self, ui: &mut egui::Ui) {
        ui.heading("Controller");
        let mut s = self.settings;
        let (rms, modified) = ui
            .horizontal(|ui| {
                (
                    ui.selectable_value(&mut s.controller, ControllerKind::Rms, "RMS"),
                    ui.selectable_value(&mut s.controller, ControllerKind::Modified, "Modified"),
                )
            })
            .inner;
        self.mark("controller_rms", &rms);
        self.mark("controller_modified", &modified);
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
            for (label, value, unit) in [
                ("K_pℓ", &mut gains.kp_link, "1/s²"),
                ("K_vℓ", &mut gains.kv_link, "1/s"),
                ("k_p", &mut gains.kp_motor, "V/rad"),
                ("k_v", &mut gains.kv_motor, "V s/rad"),
            ] {
                ui.label(label);
                ui.add(
                    egui::DragValue::new(value)
                        .speed(0.01)
                        .range(0.0..=Gains::MAX)
                        .suffix(format!(" {unit}")),
                );
                ui.end_row();
            }
        });
        if gains.validate().is_ok() {
            s.gains = gains;
        }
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
            ui.selectable_value(&mut s.link_friction, rms_core::LinkFriction::Sticking, "sticking")
                .on_hover_text(
                    "Links stick at rest until the torque on them exceeds the breakaway level (default).",
                );
            let r = ui
                .selectable_value(
                    &mut s.link_friction,
                    rms_core::LinkFriction::Discontinuous,
                    "discontinuous",
                )
                .on_hover_text(
                    "As the report has it: T_of sgn(rate), no stick logic (chatters about zero rate).",
                );
            self.mark("link_friction_discontinuous", &r);
        });
        let r = ui.checkbox(&mut s.torque_limit, "torque limit");
        self.mark("torque_limit", &r);
        let r = ui.checkbox(&mut s.payload, "payload");
        self.mark("payload", &r);
        if let Some(st) = &self.status {
            let l = st.limits;
            ui.small(format!(
                "Rate limits in force: ẋ {} m/s, ẏ {} m/s, V {} m/s, θ̇ {} rad/s, joints {} rad/s",
                l.x_dot, l.y_dot, l.v, l.theta_dot, l.joint
            ));
        }
        if s != self.settings {
            self.settings = s;
            self.link.send(&Command::Settings { settings: s });
        }
    }

    fn run_panel(&mut self, ui: &mut egui::Ui) {
        ui.heading("Run");
        let title = |name: &str| {
            SCENARIOS
                .iter()
                .find(|(n, _)| *n == name)
                .and_then(|(_, t)| rms_core::Scenario::from_json(t).ok())
                .map_or(name.to_string(), |s| format!("{name}: {}", s.title))
        };
        let mut chosen = None;
        let mut items = Vec::new();
        let combo = egui::ComboBox::from_id_salt("scenario")
            .width(260.0)
            .height(900.0)
            .selected_text(title(&self.scenario))
            .show_ui(ui, |ui| {
                for (name, _) in SCENARIOS {
                    let r = ui.selectable_label(self.scenario == name, title(name));
                    if r.clicked() {
                        chosen = Some(name);
                    }
                    items.push((format!("scenario_{name}"), r));
                }
            });
        combo.response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::ComboBox, true, "scenario"));
        self.mark("scenario", &combo.response);
        for (name, r) in items {
            self.mark(&name, &r);
        }
        if let Some(name) = chosen {
            self.load_scenario(name);
        }
        ui.horizontal(|ui| {
            let running = self.status.as_ref().is_some_and(|s| s.running);
            if ui.button(if running { "Pause" } else { "Run" }).clicked() {
                self.link.send(if running { &Command::Pause } else { &Command::Run });
            }
            if ui.button("Step").clicked() {
                self.link.send(&Command::Step { samples: 1 });
            }
            if ui.button("Reset").clicked() {
                self.history.clear();
                self.link.send(&Command::Reset);
            }
        });
        let mut speed = self.speed;
        let buttons = ui
            .horizontal_wrapped(|ui| {
                ui.label("Speed");
                Speed::CHOICES
                    .map(|choice| (choice.label(), ui.selectable_value(&mut speed, choice, choice.label())))
            })
            .inner;
        for (label, r) in buttons {
            self.mark(&format!("speed_{label}"), &r);
        }
        if speed != self.speed {
            self.speed = speed;
            self.link.send(&Command::Speed { speed });
        }
        let (csv, replay) = ui.horizontal(|ui| (ui.button("Export CSV"), ui.button("Export replay"))).inner;
        if csv.clicked() {
            self.link.send(&Command::ExportCsv);
        }
        if replay.clicked() {
            self.link.send(&Command::ExportReplay);
        }
        self.mark("export_csv", &csv);
        self.mark("export_replay", &replay);
        if cfg!(target_arch = "wasm32") {
            let load = ui.button("Load replay…");
            if load.clicked() {
                self.wants_upload = true;
            }
            self.mark("load_replay", &load);
        } else {
            ui.horizontal(|ui| {
                ui.add(
                    egui::TextEdit::singleline(&mut self.replay_path)
                        .hint_text("replay.json")
                        .desired_width(150.0),
                );
                if ui.button("Load replay").clicked() {
                    match std::fs::read_to_string(&self.replay_path) {
                        Ok(text) => self.load_replay(&text),
                        Err(e) => self.errors.push(format!("cannot read {}: {e}", self.replay_path)),
                    }
                }
            });
        }
    }

    fn readouts(&mut self, ui: &mut egui::Ui) {
        let Some(st) = self.status.clone() else {
            ui.label("Waiting for the simulation…");
            return;
        };
        ui.horizontal_wrapped(|ui| {
            ui.label(format!("t = {:.2} s", st.t));
            ui.separator();
            ui.label(format!("{:.2}× real time", st.achieved));
            ui.separator();
            if let Some(s) = &self.latest {
                ui.label(format!("θ = {:.4} rad  x = {:.3} m  y = {:.3} m", s.pose[0], s.pose[1], s.pose[2]));
                ui.separator();
                let mut active = Vec::new();
                if s.cartesian_scale > 1.0 || s.joint_scale > 1.0 {
                    active.push(format!("rate scaling (r {:.2}, s {:.2})", s.cartesian_scale, s.joint_scale));
                }
                if s.torque_saturated.iter().any(|&b| b) {
                    active.push("torque saturation".into());
                }
                if s.trim_limited.iter().any(|&b| b) {
                    active.push("integrator trim limit".into());
                }
                if s.near_singular {
                    active.push(format!("near singular (|sin θ2| = {:.3})", s.singularity));
                }
                let text = if active.is_empty() { "no limit active".to_string() } else { active.join(", ") };
                ui.colored_label(
                    if active.is_empty() { ui.visuals().text_color() } else { egui::Color32::ORANGE },
                    text,
                );
            }
        });
        if let Some(reason) = &st.stopped {
            ui.horizontal(|ui| {
                ui.colored_label(egui::Color32::RED, reason.to_string());
                if ui.button("Reset").clicked() {
                    self.history.clear();
                    self.link.send(&Command::Reset);
                }
            });
        }
        if let Some(e) = self.errors.last() {
            ui.colored_label(egui::Color32::LIGHT_RED, format!("Rejected: {e}"));
        }
    }

    fn plots(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.label("Window");
            for (i, (_, label)) in WINDOWS.iter().enumerate() {
                ui.selectable_value(&mut self.window, i, *label);
            }
        });
        self.history.prepare();
        let now = self.history.last_time().unwrap_or(0.0);
        let span = WINDOWS[self.window].0;
        let from = span.map_or(f64::NEG_INFINITY, |w| now - w);
        // A fixed-width window that fills from the left, then scrolls.
        let x0 = span.map_or(0.0, |w| (now - w).max(0.0));
        let x_end = span.map_or(now, |w| x0 + w);
        let h = &self.history;
        let line = |name: &str, q: Quantity, color: egui::Color32| {
            Line::new(name.to_string(), PlotPoints::Borrowed(h.points(q, from))).color(color)
        };
        let blue = egui::Color32::from_rgb(90, 160, 240);
        let orange = egui::Color32::from_rgb(240, 150, 60);
        let gray = egui::Color32::GRAY;
        let plot_height = ((ui.available_height() - 20.0) / 3.0).max(80.0);
        let width = (ui.available_width() / 3.0 - 8.0).max(120.0);
        let tau_limit = self.latest.map_or(0.0, |s| s.tau_limit[0]);
        let backlash = rms_core::Params::default().servo.backlash;
        egui::Grid::new("plots").num_columns(3).show(ui, |ui| {
            let names = ["θ̇ (rad/s)", "ẋ (m/s)", "ẏ (m/s)"];
            for (c, title) in names.iter().enumerate() {
                plot(ui, &format!("rate{c}"), title, x0, x_end, plot_height, width, |p| {
                    p.line(line("commanded", Quantity::RateRef(c), gray));
                    p.line(line("actual", Quantity::Rate(c), blue));
                });
            }
            ui.end_row();
            for j in 0..3 {
                plot(
                    ui,
                    &format!("joint{j}"),
                    &format!("joint {} rates (rad/s)", j + 1),
                    x0,
                    x_end,
                    plot_height,
                    width,
                    |p| {
                        p.line(line("motor / N", Quantity::MotorRateOverN(j), orange));
                        p.line(line("link", Quantity::LinkRate(j), blue));
                    },
                );
            }
            ui.end_row();
            plot(ui, "dev", "actual − commanded (rad, m)", x0, x_end, plot_height, width, |p| {
                for (c, (name, color)) in [("θ", gray), ("x", blue), ("y", orange)].into_iter().enumerate() {
                    p.line(line(name, Quantity::Deviation(c), color));
                }
            });
            plot(ui, "tau", "motor torques (N m)", x0, x_end, plot_height, width, |p| {
                for (j, color) in [gray, blue, orange].into_iter().enumerate() {
                    p.line(line(&format!("joint {}", j + 1), Quantity::Torque(j), color));
                }
                if tau_limit > 0.0 {
                    p.hline(HLine::new("limit", tau_limit).color(egui::Color32::RED));
                    p.hline(HLine::new("limit", -tau_limit).color(egui::Color32::RED));
                }
            });
            plot(ui, "delta", "gear deflection (rad), band ±Δ", x0, x_end, plot_height, width, |p| {
                for (j, color) in [gray, blue, orange].into_iter().enumerate() {
                    p.line(line(&format!("joint {}", j + 1), Quantity::Deflection(j), color));
                }
                p.hline(HLine::new("±Δ", backlash).color(egui::Color32::DARK_GREEN));
                p.hline(HLine::new("±Δ", -backlash).color(egui::Color32::DARK_GREEN));
            });
            ui.end_row();
        });
    }

    /// The wgpu arm view with the latest sample; its probe points go into the rects.
    fn arm_view(&mut self, ui: &mut egui::Ui) {
        let payload = self.status.as_ref().map_or(self.settings.payload, |s| s.settings.payload);
        let trail = self.trail.make_contiguous();
        let input = self.latest.as_ref().map(|telemetry| crate::arm_view::scene::Input {
            telemetry,
            payload,
            trail,
            trail_seconds: TRAIL_SECONDS,
        });
        let probes = self.view.show(ui, &self.params, &self.scenario, input);
        if let Some(r) = probes.rect {
            self.rects.insert("arm_view".into(), r);
        }
        for (name, [x, y]) in probes.points {
            self.rects.insert(format!("arm_{name}"), [x, y, 0.0, 0.0]);
        }
    }

    /// Keyboard deflections `[θ̇, ẋ, ẏ]` held this frame.
    fn keys(ctx: &egui::Context) -> [f64; 3] {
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

    /// One frame of the whole UI.
    pub fn show(&mut self, ui: &mut egui::Ui) {
        if !self.fonts_installed {
            // Before any text is laid out, so that it applies from this frame on.
            install_fonts(ui.ctx());
            self.fonts_installed = true;
        }
        self.receive();
        self.rects.clear();
        if let Some(failure) = self.link.failure() {
            egui::CentralPanel::default().show(ui, |ui| {
                ui.colored_label(egui::Color32::RED, failure);
                if ui.button("Restart the simulation").clicked() {
                    self.link.restart();
                    let name = self.scenario.clone();
                    self.sent_command = None;
                    self.load_scenario(&name);
                }
            });
            return;
        }
        let keys = Self::keys(ui.ctx());
        egui::Panel::left("controls").resizable(false).default_size(300.0).show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                self.run_panel(ui);
                ui.separator();
                self.hand_controller(ui, keys);
                ui.separator();
                self.controller_panel(ui);
            });
        });
        egui::Panel::top("readouts").show(ui, |ui| self.readouts(ui));
        egui::Panel::right("arm").resizable(false).default_size(380.0).show(ui, |ui| self.arm_view(ui));
        egui::CentralPanel::default().show(ui, |ui| self.plots(ui));
        if self.speed == Speed::AsFastAsPossible {
            // Fast forward: fewer frames leave the CPU to the simulation (input still
            // repaints at once).
            ui.ctx().request_repaint_after(FRAME_WHILE_FAST);
        } else {
            ui.ctx().request_repaint();
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn plot<'a>(
    ui: &mut egui::Ui,
    id: &str,
    title: &str,
    x0: f64,
    x1: f64,
    height: f32,
    width: f32,
    build: impl FnOnce(&mut egui_plot::PlotUi<'a>) + 'a,
) {
    ui.vertical(|ui| {
        ui.small(title);
        Plot::new(id)
            .height(height - 14.0)
            .width(width)
            .legend(Legend::default())
            .allow_drag(false)
            .allow_zoom(false)
            .allow_scroll(false)
            .show(ui, move |p| {
                p.set_auto_bounds([false, true]);
                p.set_plot_bounds_x(x0..=x1.max(x0 + 1.0));
                build(p);
            });
    });
}

impl eframe::App for SimApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.show(ui);
    }
}
