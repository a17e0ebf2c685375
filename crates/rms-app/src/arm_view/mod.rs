//! The arm view: the planar arm to scale, drawn by wgpu inside the egui UI (a custom
//! `egui_wgpu` paint callback), with the commanded configuration as a ghost, the payload,
//! the end-effector trail, a metre grid and scale bar, and each joint's gear state. Pan by
//! dragging, zoom with the wheel or a pinch, double-click or "Fit arm" to frame the arm.
//! It draws the latest telemetry; it never steps the simulation.

pub mod gpu;
#[cfg(not(target_arch = "wasm32"))]
pub mod offscreen;
pub mod scene;

use eframe::egui;
use eframe::egui_wgpu;
use rms_core::Params;
use scene::{Camera, Input, Pose, Scene};

/// The view's state: camera and whether a wgpu renderer is installed.
pub struct ArmView {
    camera: Option<Camera>,
    /// What the camera was last fitted to: (payload, scenario).
    fitted: Option<(bool, String)>,
    gpu: bool,
    /// While dragging: the camera centre (m) and the pointer (points) when it began.
    drag: Option<([f64; 2], egui::Pos2)>,
}

/// Where things were drawn in the last frame, in screen points, for tests.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Probes {
    /// The view's rectangle `[x, y, width, height]`.
    pub rect: Option<[f32; 4]>,
    /// Named points `[x, y]`: link midpoints, joints, a point inside the payload.
    pub points: Vec<(String, [f32; 2])>,
}

/// What the view says where it cannot draw.
pub const NO_WGPU: &str =
    "The arm view needs wgpu (WebGPU or WebGL2), and no wgpu render state is available here.";

/// Height of the view as a fraction of its width: at least, and at most.
const MIN_ASPECT: f32 = 0.75;
const MAX_ASPECT: f32 = 2.2;
/// Room under the view for the legend, points.
const LEGEND_HEIGHT: f32 = 90.0;
/// The least size of a task's goal marker on screen, points.
pub const GOAL_MIN_PX: f32 = 16.0;

impl ArmView {
    /// A view; `render_state` is eframe's wgpu state, where the renderer's resources are
    /// installed. Without one the view says so instead of drawing.
    pub fn new(render_state: Option<&egui_wgpu::RenderState>) -> Self {
        if let Some(rs) = render_state {
            gpu::install(rs);
        }
        Self { camera: None, fitted: None, gpu: render_state.is_some(), drag: None }
    }

    /// Frames the arm again on the next frame.
    pub fn fit(&mut self) {
        self.fitted = None;
    }

    /// Shows the view of `input` (none before the first sample) of the arm of `params`;
    /// a change of `scenario` or of the payload refits the camera.
    pub fn show(
        &mut self,
        ui: &mut egui::Ui,
        params: &Params,
        scenario: &str,
        input: Option<Input<'_>>,
    ) -> Probes {
        ui.horizontal(|ui| {
            ui.heading("Arm");
            if ui
                .button("Fit arm")
                .on_hover_text("Frame the arm and payload (or double-click the view)")
                .clicked()
            {
                self.fit();
            }
        });
        // As tall as the panel allows, leaving room for the legend.
        let width = ui.available_width();
        let height = (ui.available_height() - LEGEND_HEIGHT).clamp(MIN_ASPECT * width, MAX_ASPECT * width);
        let (rect, response) =
            ui.allocate_exact_size(egui::vec2(width, height), egui::Sense::click_and_drag());
        let size = [rect.width(), rect.height()];
        let mut probes =
            Probes { rect: Some([rect.min.x, rect.min.y, rect.width(), rect.height()]), points: vec![] };
        if !self.gpu {
            ui.painter().rect_filled(rect, 4.0, scene::BACKGROUND);
            ui.put(
                rect.shrink(12.0),
                egui::Label::new(egui::RichText::new(NO_WGPU).color(egui::Color32::LIGHT_RED)),
            );
            return probes;
        }
        let Some(input) = input else {
            ui.painter().rect_filled(rect, 4.0, scene::BACKGROUND);
            return probes;
        };
        let (t, payload) = (input.telemetry, input.payload);
        let pose = Pose::new(params, t.ql);
        let key = (payload, scenario.to_string());
        if let Some(r) = input.limited_view {
            // A training condition: only a window around the end effector, following it.
            let ee = pose.joints[3];
            self.camera = Some(Camera::fit([ee[0] - r, ee[1] - r], [ee[0] + r, ee[1] + r], size));
            self.fitted = None;
        } else if response.double_clicked() || self.fitted.as_ref() != Some(&key) {
            // `fitted` is set together with the camera: none yet means no camera yet.
            // The arm, and the task's goal and zones: the trainee sees where to fly.
            let (mut min, mut max) = pose.bounds(payload);
            if let Some((task, _)) = input.task {
                for p in scene::task_points(task) {
                    for k in 0..2 {
                        min[k] = min[k].min(p[k] - 1.0);
                        max[k] = max[k].max(p[k] + 1.0);
                    }
                }
            }
            self.camera = Some(Camera::fit(min, max, size));
            self.fitted = Some(key);
        }
        let camera = self.camera.as_mut().expect("set above");
        // A drag moves the picture with the pointer from where the button went down (the
        // movement before egui calls it a drag included).
        if input.limited_view.is_none() && response.drag_started() {
            let origin = ui.input(|i| i.pointer.press_origin());
            self.drag = origin.map(|o| (camera.centre, o));
        }
        if response.dragged()
            && let (Some((centre, origin)), Some(now)) = (self.drag, response.interact_pointer_pos())
        {
            camera.centre = centre;
            let d = now - origin;
            camera.pan([f64::from(d.x), f64::from(d.y)]);
        }
        if response.drag_stopped() {
            self.drag = None;
        }
        if input.limited_view.is_none() && response.hovered() {
            let (scroll, zoom, pointer) =
                ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta(), i.pointer.hover_pos()));
            let factor = f64::from(zoom) * (f64::from(scroll) * 0.003).exp();
            if factor != 1.0 {
                let anchor = pointer.unwrap_or(rect.center()) - rect.min;
                camera.zoom(factor, [f64::from(anchor.x), f64::from(anchor.y)], size);
            }
        }
        let camera = *camera;
        let scene = Scene::build(params, &input, &camera, size);
        let (bar, left) = scene.scale_bar;
        ui.painter()
            .add(egui_wgpu::Callback::new_paint_callback(rect, gpu::ArmCallback { scene, camera, size }));
        let at = |p: [f64; 2]| {
            let q = camera.to_px(p, size);
            rect.min + egui::vec2(q[0] as f32, q[1] as f32)
        };
        let painter = ui.painter_at(rect);
        painter.text(
            rect.min + egui::vec2(left[0] as f32, left[1] as f32 - 4.0),
            egui::Align2::LEFT_BOTTOM,
            format!("{bar} m"),
            egui::FontId::proportional(12.0),
            scene::SCALE_BAR,
        );
        painter.text(
            rect.min + egui::vec2(8.0, 6.0),
            egui::Align2::LEFT_TOP,
            format!("1 m grid · {:.1} px/m", camera.px_per_m),
            egui::FontId::proportional(11.0),
            egui::Color32::GRAY,
        );
        for i in 0..3 {
            let (a, b) = (pose.joints[i], pose.joints[i + 1]);
            let mid = at([0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])]);
            probes.points.push((format!("link{}", i + 1), [mid.x, mid.y]));
        }
        for (i, j) in pose.joints.iter().enumerate() {
            let p = at(*j);
            probes.points.push((format!("joint{}", i + 1), [p.x, p.y]));
        }
        if payload {
            // Halfway from the payload's centre to its far end, clear of link 3.
            let (c, s) = (pose.phi3.cos(), pose.phi3.sin());
            let h = 0.5 * pose.payload_half[1];
            let p = at([pose.payload_centre[0] - h * s, pose.payload_centre[1] + h * c]);
            probes.points.push(("payload".into(), [p.x, p.y]));
        }
        if let Some(b) = input.twin {
            let twin = Pose::new(params, b.ql);
            for i in 0..3 {
                let (a, b) = (twin.joints[i], twin.joints[i + 1]);
                let mid = at([0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])]);
                probes.points.push((format!("twin_link{}", i + 1), [mid.x, mid.y]));
            }
        }
        if let Some((task, _)) = input.task {
            match &task.goal {
                rms_tasks::Goal::Waypoints { points, radius } => {
                    for (i, p) in points.iter().enumerate() {
                        let at = at([p[0], p[1] + radius + 0.2]);
                        painter.text(
                            at,
                            egui::Align2::CENTER_BOTTOM,
                            format!("{}", i + 1),
                            egui::FontId::proportional(13.0),
                            scene::GOAL,
                        );
                        probes.points.push((format!("task_waypoint{}", i + 1), [at.x, at.y]));
                    }
                }
                rms_tasks::Goal::Pose { target, tolerance, .. } => {
                    let p = at([target[1], target[2]]);
                    probes.points.push(("task_target".into(), [p.x, p.y]));
                    // The tolerance box at least GOAL_MIN_PX across: a ring and a cross
                    // around it at any zoom, the label beside the ring.
                    let half = camera.px_per_m as f32 * tolerance[1].max(tolerance[2]) as f32;
                    let r = half.max(0.5 * GOAL_MIN_PX);
                    let stroke = egui::Stroke::new(2.0, scene::GOAL);
                    painter.circle_stroke(p, r, stroke);
                    for d in [egui::vec2(1.0, 0.0), egui::vec2(0.0, 1.0)] {
                        painter.line_segment([p - d * (r + 5.0), p - d * (r - 3.0)], stroke);
                        painter.line_segment([p + d * (r - 3.0), p + d * (r + 5.0)], stroke);
                    }
                    painter.text(
                        p + egui::vec2(r + 7.0, -r - 2.0),
                        egui::Align2::LEFT_BOTTOM,
                        "goal",
                        egui::FontId::proportional(12.0),
                        scene::GOAL,
                    );
                    probes.points.push(("task_goal_ring".into(), [p.x + r, p.y]));
                }
                rms_tasks::Goal::Joints { .. } => {}
            }
            for (i, z) in task.keep_out.iter().enumerate() {
                let p = at([0.5 * (z.min[0] + z.max[0]), 0.5 * (z.min[1] + z.max[1])]);
                probes.points.push((format!("task_zone{}", i + 1), [p.x, p.y]));
                // Above the zone, not over it.
                let top = at([0.5 * (z.min[0] + z.max[0]), z.max[1]]);
                painter.text(
                    top - egui::vec2(0.0, 3.0),
                    egui::Align2::CENTER_BOTTOM,
                    format!("keep-out zone {}", i + 1),
                    egui::FontId::proportional(11.0),
                    scene::KEEP_OUT,
                );
            }
        }
        legend(ui, input.twin.is_some());
        probes
    }
}

/// The key to the view's colours (with the second arm's when comparing).
fn legend(ui: &mut egui::Ui, twin: bool) {
    let swatch = |ui: &mut egui::Ui, color: egui::Color32, text: &str| {
        ui.label(egui::RichText::new("●").color(color));
        ui.small(text);
    };
    ui.horizontal_wrapped(|ui| {
        ui.spacing_mut().item_spacing.x = 3.0;
        ui.small("Joints:");
        swatch(ui, scene::IN_BAND, "in backlash band |δ| ≤ Δ");
        swatch(ui, scene::ENGAGED, "gear engaged");
        swatch(ui, scene::SATURATED, "torque at limit");
    });
    ui.horizontal_wrapped(|ui| {
        ui.spacing_mut().item_spacing.x = 3.0;
        swatch(ui, scene::LINK, if twin { "links (A: this run)" } else { "links" });
        if twin {
            swatch(ui, scene::TWIN, "links (B: compared with)");
        }
        swatch(ui, egui::Color32::from_gray(150), "commanded (ghost)");
        swatch(ui, scene::PAYLOAD, "payload");
        swatch(ui, scene::TRAIL, "end-effector trail");
        if twin {
            swatch(ui, scene::TWIN, "B's centre lines, over A");
        }
        swatch(ui, scene::EE_X, "EE x");
        swatch(ui, scene::EE_Y, "EE y");
    });
    ui.small("Drag to pan, wheel to zoom, double-click to fit.");
}

#[cfg(test)]
mod tests {
    use super::scene::Camera;

    const SIZE: [f32; 2] = [400.0, 300.0];

    #[test]
    fn fit_shows_the_whole_box_with_a_margin() {
        let c = Camera::fit([-2.0, -8.0], [22.0, 9.0], SIZE);
        for p in [[-2.0, -8.0], [22.0, 9.0], [-2.0, 9.0], [22.0, -8.0]] {
            let q = c.to_px(p, SIZE);
            assert!(q[0] > 0.0 && q[0] < 400.0 && q[1] > 0.0 && q[1] < 300.0, "{p:?} at {q:?}");
        }
        // Equal scale on both axes, filling 90 % of the tighter one (x: 24 m in 400 px).
        assert!((c.px_per_m - 0.9 * 400.0 / 24.0).abs() < 1e-12);
    }

    #[test]
    fn pixels_and_world_points_are_inverse_and_y_points_up() {
        let c = Camera { centre: [5.0, 1.0], px_per_m: 12.5 };
        let p = [7.25, -3.5];
        let back = c.to_world(c.to_px(p, SIZE), SIZE);
        assert!((back[0] - p[0]).abs() < 1e-12 && (back[1] - p[1]).abs() < 1e-12);
        assert!(c.to_px([5.0, 2.0], SIZE)[1] < c.to_px([5.0, 1.0], SIZE)[1]);
    }

    #[test]
    fn pan_moves_the_picture_with_the_pointer() {
        let mut c = Camera { centre: [0.0, 0.0], px_per_m: 10.0 };
        let p = [3.0, 4.0];
        let before = c.to_px(p, SIZE);
        c.pan([15.0, -5.0]);
        let after = c.to_px(p, SIZE);
        assert!((after[0] - before[0] - 15.0).abs() < 1e-9 && (after[1] - before[1] + 5.0).abs() < 1e-9);
    }

    #[test]
    fn zoom_keeps_the_point_under_the_pointer_and_stays_in_range() {
        let mut c = Camera { centre: [1.0, 2.0], px_per_m: 10.0 };
        let anchor = [300.0, 50.0];
        let under = c.to_world(anchor, SIZE);
        c.zoom(2.5, anchor, SIZE);
        assert_eq!(c.px_per_m, 25.0);
        let still = c.to_world(anchor, SIZE);
        assert!((still[0] - under[0]).abs() < 1e-9 && (still[1] - under[1]).abs() < 1e-9);
        c.zoom(1e6, anchor, SIZE);
        assert_eq!(c.px_per_m, 500.0);
        c.zoom(1e-9, anchor, SIZE);
        assert_eq!(c.px_per_m, 0.5);
    }

    #[test]
    fn the_scale_bar_is_a_round_length() {
        use super::scene::nice_length;
        assert_eq!(nice_length(7.3), 5.0);
        assert_eq!(nice_length(19.9), 10.0);
        assert_eq!(nice_length(2.0), 2.0);
        assert_eq!(nice_length(0.34), 0.2);
    }
}
