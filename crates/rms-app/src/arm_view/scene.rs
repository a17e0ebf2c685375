//! What the arm view draws, as plain data: the camera that maps metres to pixels, and the
//! instanced shapes (grid, boxes, capsules, discs) built from one telemetry sample. No GPU
//! here, so the geometry can be tested and predicted exactly.

use bytemuck::{Pod, Zeroable};
use eframe::egui::Color32;
use rms_core::{Params, Telemetry};

/// Link fill.
pub const LINK: Color32 = Color32::from_rgb(90, 160, 240);
/// Link and joint outline.
pub const OUTLINE: Color32 = Color32::from_rgb(16, 28, 44);
/// Payload fill.
pub const PAYLOAD: Color32 = Color32::from_rgb(205, 160, 95);
/// Payload outline.
pub const PAYLOAD_EDGE: Color32 = Color32::from_rgb(110, 80, 40);
/// The commanded configuration (θℓ,des), drawn translucent.
pub const GHOST: Color32 = Color32::from_rgba_premultiplied(70, 70, 70, 70);
/// Ghost payload outline.
pub const GHOST_EDGE: Color32 = Color32::from_rgba_premultiplied(150, 150, 150, 150);
/// View background.
pub const BACKGROUND: Color32 = Color32::from_rgb(20, 22, 26);
/// Metre grid lines (every fifth brighter, the axes brightest).
pub const GRID: Color32 = Color32::from_rgb(40, 44, 52);
/// The base.
pub const BASE: Color32 = Color32::from_rgb(120, 124, 132);
/// Joint inside the backlash band `|δ| ≤ Δ`.
pub const IN_BAND: Color32 = Color32::from_rgb(240, 200, 40);
/// Joint with the gear engaged `|δ| > Δ`.
pub const ENGAGED: Color32 = Color32::from_rgb(70, 200, 90);
/// Joint whose motor torque is at its limit.
pub const SATURATED: Color32 = Color32::from_rgb(235, 55, 45);
/// End-effector frame, x axis.
pub const EE_X: Color32 = Color32::from_rgb(230, 100, 230);
/// End-effector frame, y axis.
pub const EE_Y: Color32 = Color32::from_rgb(90, 220, 235);
/// End-effector trail (newest end; it fades with age).
pub const TRAIL: Color32 = Color32::from_rgb(225, 225, 255);
/// A training task's goal: its tolerance box, waypoints, target configuration.
pub const GOAL: Color32 = Color32::from_rgb(110, 230, 130);
/// A training task's keep-out zones.
pub const KEEP_OUT: Color32 = Color32::from_rgb(235, 70, 60);
/// The links of a side-by-side comparison's second arm (B).
pub const TWIN: Color32 = Color32::from_rgb(245, 125, 60);
/// Its outline and payload edge.
pub const TWIN_EDGE: Color32 = Color32::from_rgb(120, 50, 20);
/// Scale bar.
pub const SCALE_BAR: Color32 = Color32::from_rgb(230, 230, 230);

/// Half widths of the links, m (about a tenth of link 3, readable at the arm's scale).
pub const LINK_HALF_WIDTH: [f64; 3] = [0.28, 0.28, 0.2];
/// Joint disc radius, m.
pub const JOINT_RADIUS: f64 = 0.42;
/// Smallest half width of a link, and radius of a joint, on screen, px.
pub const MIN_LINK_PX: f32 = 2.5;
/// Smallest joint radius on screen, px.
pub const MIN_JOINT_PX: f32 = 4.5;

/// Maps world metres (x right, y up, origin at the shoulder) to the view's pixels (origin
/// at the view's top-left corner, y down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// World point at the view's centre, m.
    pub centre: [f64; 2],
    /// Scale, pixels per metre.
    pub px_per_m: f64,
}

impl Camera {
    /// The camera that shows the box `[min, max]` (m) in a view of `size` px, with a margin.
    pub fn fit(min: [f64; 2], max: [f64; 2], size: [f32; 2]) -> Self {
        let span = [(max[0] - min[0]).max(1.0), (max[1] - min[1]).max(1.0)];
        let px_per_m = (f64::from(size[0]) / span[0]).min(f64::from(size[1]) / span[1]) * 0.9;
        Self { centre: [0.5 * (min[0] + max[0]), 0.5 * (min[1] + max[1])], px_per_m }
    }

    /// The pixel (x right, y down from the view's top-left) of world point `p` (m).
    pub fn to_px(&self, p: [f64; 2], size: [f32; 2]) -> [f64; 2] {
        [
            0.5 * f64::from(size[0]) + (p[0] - self.centre[0]) * self.px_per_m,
            0.5 * f64::from(size[1]) - (p[1] - self.centre[1]) * self.px_per_m,
        ]
    }

    /// The world point (m) under pixel `px`.
    pub fn to_world(&self, px: [f64; 2], size: [f32; 2]) -> [f64; 2] {
        [
            self.centre[0] + (px[0] - 0.5 * f64::from(size[0])) / self.px_per_m,
            self.centre[1] - (px[1] - 0.5 * f64::from(size[1])) / self.px_per_m,
        ]
    }

    /// Moves the view by `delta` px (dragging the picture along).
    pub fn pan(&mut self, delta: [f64; 2]) {
        self.centre[0] -= delta[0] / self.px_per_m;
        self.centre[1] += delta[1] / self.px_per_m;
    }

    /// Zooms by `factor` keeping the world point under pixel `anchor` fixed; the scale stays
    /// within 0.5 … 500 px/m.
    pub fn zoom(&mut self, factor: f64, anchor: [f64; 2], size: [f32; 2]) {
        let before = self.to_world(anchor, size);
        self.px_per_m = (self.px_per_m * factor).clamp(0.5, 500.0);
        let after = self.to_world(anchor, size);
        self.centre[0] += before[0] - after[0];
        self.centre[1] += before[1] - after[1];
    }
}

/// One instanced shape, as the shader reads it (16 floats). The meaning of the fields
/// depends on the shape kind; see [`Scene`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Instance {
    /// Capsule: one end, m. Box and disc: the centre, m.
    pub p0: [f32; 2],
    /// Capsule: the other end, m. Box: unit vector of its first axis.
    pub p1: [f32; 2],
    /// Capsule: `[half width m, 0]`. Disc: `[radius m, 0]`. Box: half extents along its
    /// first and second axes, m. Grid: `[spacing m, 0]`.
    pub size: [f32; 2],
    /// `[outline width px, smallest half width or radius px]`.
    pub px: [f32; 2],
    /// Fill, premultiplied sRGB in 0…1.
    pub fill: [f32; 4],
    /// Outline, premultiplied sRGB in 0…1.
    pub stroke: [f32; 4],
}

/// A colour as the shader takes it: premultiplied, gamma-encoded, 0…1.
pub fn rgba(c: Color32) -> [f32; 4] {
    c.to_array().map(|v| f32::from(v) / 255.0)
}

/// `c` with its alpha (and, premultiplied, its colour) scaled by `a` in 0…1.
pub fn faded(c: Color32, a: f32) -> [f32; 4] {
    rgba(c).map(|v| v * a.clamp(0.0, 1.0))
}

fn point(p: [f64; 2]) -> [f32; 2] {
    [p[0] as f32, p[1] as f32]
}

/// The state of one joint's gear, as the view colours it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GearState {
    /// Inside the backlash band, `|δ| ≤ Δ`.
    InBand,
    /// Engaged, `|δ| > Δ`.
    Engaged,
    /// Motor torque at its limit (takes precedence).
    Saturated,
}

impl GearState {
    /// The state from the deflection `delta` and the band `backlash` (both rad, as in the
    /// telemetry) and the torque saturation flag.
    pub fn of(delta: f64, backlash: f64, saturated: bool) -> Self {
        if saturated {
            Self::Saturated
        } else if delta.abs() <= backlash {
            Self::InBand
        } else {
            Self::Engaged
        }
    }

    /// The colour of the state.
    pub fn color(self) -> Color32 {
        match self {
            Self::InBand => IN_BAND,
            Self::Engaged => ENGAGED,
            Self::Saturated => SATURATED,
        }
    }
}

/// Where the parts of the arm are, in world metres, for link angles `q` (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Shoulder, elbow, wrist and end effector, m.
    pub joints: [[f64; 2]; 4],
    /// Absolute angle of link 3 (= θ), rad.
    pub phi3: f64,
    /// Payload centre, m: on the axis of link 3 at `l3 + d/2` from joint 3 (MODEL.md sec. 2).
    pub payload_centre: [f64; 2],
    /// Payload half extents along link 3's axis (half the diameter) and across it (half
    /// the length), m: the cylinder seen side-on.
    pub payload_half: [f64; 2],
}

impl Pose {
    /// The pose of the arm of `params` at link angles `q`.
    pub fn new(params: &Params, q: [f64; 3]) -> Self {
        let j = rms_core::kinematics::joint_positions(&q.into(), &params.arm.lengths);
        let phi3 = q[0] + q[1] + q[2];
        let d = params.payload.diameter;
        let (c, s) = (phi3.cos(), phi3.sin());
        Self {
            joints: [[0.0, 0.0], j[0], j[1], j[2]],
            phi3,
            payload_centre: [j[2][0] + 0.5 * d * c, j[2][1] + 0.5 * d * s],
            payload_half: [0.5 * d, 0.5 * params.payload.length],
        }
    }

    /// The four corners of the payload, m.
    pub fn payload_corners(&self) -> [[f64; 2]; 4] {
        let (c, s) = (self.phi3.cos(), self.phi3.sin());
        let [a, b] = self.payload_half;
        [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].map(|(i, k)| {
            [self.payload_centre[0] + i * a * c - k * b * s, self.payload_centre[1] + i * a * s + k * b * c]
        })
    }

    /// Smallest box `[min, max]` (m) holding the base, the links and, if `payload`, the payload.
    pub fn bounds(&self, payload: bool) -> ([f64; 2], [f64; 2]) {
        let mut min = [-1.5f64, -1.5];
        let mut max = [1.5f64, 1.5];
        let corners = if payload { self.payload_corners().to_vec() } else { Vec::new() };
        for p in self.joints.iter().chain(&corners) {
            for k in 0..2 {
                min[k] = min[k].min(p[k] - 1.0);
                max[k] = max[k].max(p[k] + 1.0);
            }
        }
        (min, max)
    }
}

/// What one frame of the view shows.
#[derive(Debug, Clone)]
pub struct Input<'a> {
    /// The latest sample.
    pub telemetry: &'a Telemetry,
    /// Whether the payload is held.
    pub payload: bool,
    /// End-effector positions (time s, point m), oldest first.
    pub trail: &'a [(f64, [f64; 2])],
    /// How long the trail is, s (older points are not drawn).
    pub trail_seconds: f64,
    /// A side-by-side comparison's second arm (B), drawn under the first in its own colour.
    pub twin: Option<&'a Telemetry>,
    /// A training task's goal and keep-out zones, and the waypoints passed so far.
    pub task: Option<(&'a rms_tasks::Task, usize)>,
    /// A limited view (a training condition): the half-width in m of the camera window
    /// that follows the end effector.
    pub limited_view: Option<f64>,
}

/// The shapes of one frame, by kind, in drawing order: the grid (with the background),
/// then boxes, capsules and discs, each drawn by one instanced draw call.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Scene {
    /// One instance: the background and the metre grid.
    pub grid: Vec<Instance>,
    /// Oriented rectangles: the base, the payload, the ghost payload.
    pub boxes: Vec<Instance>,
    /// Capsules: trail, ghost links, links, end-effector frame, scale bar.
    pub capsules: Vec<Instance>,
    /// Discs: joints, end effector.
    pub discs: Vec<Instance>,
    /// Length of the scale bar, m, and its left end in the view, px (for its label).
    pub scale_bar: (f64, [f64; 2]),
}

fn capsule(a: [f64; 2], b: [f64; 2], half: f64, min_px: f32, fill: [f32; 4], stroke: [f32; 4]) -> Instance {
    let outline = if stroke[3] > 0.0 { 1.0 } else { 0.0 };
    Instance { p0: point(a), p1: point(b), size: [half as f32, 0.0], px: [outline, min_px], fill, stroke }
}

fn disc(c: [f64; 2], radius: f64, min_px: f32, fill: [f32; 4], stroke: [f32; 4]) -> Instance {
    Instance { p0: point(c), p1: [1.0, 0.0], size: [radius as f32, 0.0], px: [1.5, min_px], fill, stroke }
}

fn rect(c: [f64; 2], axis: f64, half: [f64; 2], fill: [f32; 4], stroke: [f32; 4], outline: f32) -> Instance {
    Instance {
        p0: point(c),
        p1: [axis.cos() as f32, axis.sin() as f32],
        size: point(half),
        px: [outline, 0.0],
        fill,
        stroke,
    }
}

/// The points of `task` the view frames at the start: its goal's, and its keep-out zones'
/// corners, m.
pub fn task_points(task: &rms_tasks::Task) -> Vec<[f64; 2]> {
    let mut points: Vec<[f64; 2]> = task.keep_out.iter().flat_map(|z| [z.min, z.max]).collect();
    match &task.goal {
        rms_tasks::Goal::Pose { target, .. } => points.push([target[1], target[2]]),
        rms_tasks::Goal::Waypoints { points: p, .. } => points.extend(p),
        rms_tasks::Goal::Joints { .. } => {}
    }
    points
}

/// The longest of 1, 2, 5 × 10ⁿ m not over `limit` m.
pub fn nice_length(limit: f64) -> f64 {
    let decade = 10f64.powf(limit.max(1e-3).log10().floor());
    [5.0, 2.0, 1.0].into_iter().map(|k| k * decade).find(|&l| l <= limit).unwrap_or(decade)
}

impl Scene {
    /// The shapes for `frame` of the arm of `params`, seen by `camera` in a view of `size` px.
    pub fn build(params: &Params, frame: &Input<'_>, camera: &Camera, size: [f32; 2]) -> Self {
        let t = frame.telemetry;
        let actual = Pose::new(params, t.ql);
        let ghost = Pose::new(params, t.ql_des);
        let mut scene = Scene {
            grid: vec![Instance {
                p0: [0.0; 2],
                p1: [0.0; 2],
                size: [1.0, 0.0],
                px: [1.0, 0.0],
                fill: rgba(BACKGROUND),
                stroke: rgba(GRID),
            }],
            ..Default::default()
        };
        if let Some((task, passed)) = frame.task {
            for z in &task.keep_out {
                let c = [0.5 * (z.min[0] + z.max[0]), 0.5 * (z.min[1] + z.max[1])];
                let half = [0.5 * (z.max[0] - z.min[0]), 0.5 * (z.max[1] - z.min[1])];
                scene.boxes.push(rect(c, 0.0, half, faded(KEEP_OUT, 0.35), rgba(KEEP_OUT), 1.5));
            }
            match &task.goal {
                rms_tasks::Goal::Pose { target, tolerance, .. } => {
                    let half = [tolerance[1].max(0.05), tolerance[2].max(0.05)];
                    scene.boxes.push(rect(
                        [target[1], target[2]],
                        0.0,
                        half,
                        faded(GOAL, 0.2),
                        rgba(GOAL),
                        2.0,
                    ));
                }
                rms_tasks::Goal::Waypoints { points, radius } => {
                    for (i, p) in points.iter().enumerate() {
                        let fill = if i < passed { faded(GOAL, 0.6) } else { faded(GOAL, 0.15) };
                        scene.discs.push(disc(*p, *radius, 4.0, fill, rgba(GOAL)));
                    }
                }
                rms_tasks::Goal::Joints { target, .. } => {
                    let q = std::array::from_fn(|j| target[j].unwrap_or(t.ql[j]));
                    scene.links(&Pose::new(params, q), faded(GOAL, 0.25), rgba(GOAL));
                }
            }
        }
        // The base: a plate under the shoulder.
        scene.boxes.push(rect([0.0, -0.9], 0.0, [1.2, 0.35], rgba(BASE), rgba(OUTLINE), 1.0));
        if frame.payload {
            scene.boxes.push(rect(
                actual.payload_centre,
                actual.phi3,
                actual.payload_half,
                rgba(PAYLOAD),
                rgba(PAYLOAD_EDGE),
                1.5,
            ));
            scene.boxes.push(rect(
                ghost.payload_centre,
                ghost.phi3,
                ghost.payload_half,
                [0.0; 4],
                rgba(GHOST_EDGE),
                1.0,
            ));
        }
        // The trail, fading with age.
        let newest = frame.trail.last().map_or(t.t, |p| p.0);
        for w in frame.trail.windows(2) {
            let age = newest - w[1].0;
            if age <= frame.trail_seconds {
                let a = (1.0 - age / frame.trail_seconds) as f32;
                scene.capsules.push(capsule(
                    w[0].1,
                    w[1].1,
                    0.0,
                    0.8,
                    faded(TRAIL, 0.15 + 0.7 * a),
                    [0.0; 4],
                ));
            }
        }
        if let Some(b) = frame.twin {
            let twin = Pose::new(params, b.ql);
            if frame.payload {
                scene.boxes.push(rect(
                    twin.payload_centre,
                    twin.phi3,
                    twin.payload_half,
                    faded(TWIN, 0.25),
                    rgba(TWIN),
                    1.5,
                ));
            }
            scene.links(&twin, rgba(TWIN), rgba(TWIN_EDGE));
            for j in &twin.joints[1..] {
                scene.discs.push(disc(*j, 0.5 * JOINT_RADIUS, 2.0, rgba(TWIN), rgba(TWIN_EDGE)));
            }
        }
        scene.links(&ghost, rgba(GHOST), [0.0; 4]);
        scene.links(&actual, rgba(LINK), rgba(OUTLINE));
        if let Some(b) = frame.twin {
            // B's centre lines over A, so that B shows where the two arms coincide.
            let twin = Pose::new(params, b.ql);
            for ends in twin.joints.windows(2) {
                scene.capsules.push(capsule(ends[0], ends[1], 0.0, 2.5, rgba(TWIN), [0.0; 4]));
            }
        }
        // End-effector frame: x along link 3 (θ), y across it.
        let ee = actual.joints[3];
        let arrow = 1.6;
        let (c, s) = (actual.phi3.cos(), actual.phi3.sin());
        for (dir, color) in [([c, s], EE_X), ([-s, c], EE_Y)] {
            let tip = [ee[0] + arrow * dir[0], ee[1] + arrow * dir[1]];
            scene.capsules.push(capsule(ee, tip, 0.07, 1.2, rgba(color), [0.0; 4]));
        }
        // Scale bar: a round length of at most a quarter of the view, at its bottom left.
        let length = nice_length(0.25 * f64::from(size[0]) / camera.px_per_m);
        let left_px = [16.0, f64::from(size[1]) - 14.0];
        let a = camera.to_world(left_px, size);
        let b = [a[0] + length, a[1]];
        scene.capsules.push(capsule(a, b, 0.0, 1.5, rgba(SCALE_BAR), [0.0; 4]));
        scene.scale_bar = (length, left_px);
        let backlash = params.servo.backlash;
        for i in 0..3 {
            let state = GearState::of(t.gear_deflection[i], backlash, t.torque_saturated[i]);
            // The shoulder, on the base, has a white rim.
            let rim = if i == 0 { Color32::WHITE } else { OUTLINE };
            scene.discs.push(disc(
                actual.joints[i],
                JOINT_RADIUS,
                MIN_JOINT_PX,
                rgba(state.color()),
                rgba(rim),
            ));
        }
        scene.discs.push(disc(ee, 0.2, 3.0, rgba(Color32::WHITE), rgba(OUTLINE)));
        scene
    }

    /// The three links of `pose`, as capsules.
    fn links(&mut self, pose: &Pose, fill: [f32; 4], stroke: [f32; 4]) {
        for (ends, half) in pose.joints.windows(2).zip(LINK_HALF_WIDTH) {
            self.capsules.push(capsule(ends[0], ends[1], half, MIN_LINK_PX, fill, stroke));
        }
    }

    /// The instances of each kind, in drawing order.
    pub fn kinds(&self) -> [&[Instance]; 4] {
        [&self.grid, &self.boxes, &self.capsules, &self.discs]
    }
}
