//! The arm view rendered off-screen by its wgpu renderer (lavapipe here, no GPU needed):
//! at a known configuration, the pixels where the camera puts the links, joints and payload
//! have their colours, and the pixels just outside them do not. A geometry test: the
//! predictions come from the kinematics and the camera, not from the picture.

use eframe::egui::Color32;
use eframe::egui_wgpu::wgpu;
use rms_app::arm_view::offscreen::Offscreen;
use rms_app::arm_view::scene::{self, Camera, Input, LINK_HALF_WIDTH, Pose, Scene};
use rms_core::{Params, Telemetry};

const SIZE: [u32; 2] = [640, 480];
const SIZE_F: [f32; 2] = [640.0, 480.0];
/// Largest difference of a channel for "has the colour" (8-bit, gamma).
const SAME: i32 = 6;
/// Smallest largest-channel difference for "has not the colour".
const DIFFERENT: i32 = 40;
/// How far outside an edge the "outside" pixels are, px.
const OUTSIDE_PX: f64 = 3.5;

/// (53), or any configuration: link angles, the commanded angles, gear deflections and
/// saturation flags.
fn sample(ql: [f64; 3], ql_des: [f64; 3], delta: [f64; 3], saturated: [bool; 3]) -> Telemetry {
    Telemetry { ql, ql_des, gear_deflection: delta, torque_saturated: saturated, ..Default::default() }
}

struct Picture {
    pixels: Vec<u8>,
    camera: Camera,
}

impl Picture {
    /// Renders the view of `t` and writes it to `target/arm_render/{name}.png` (an artifact
    /// to look at when a check fails).
    fn render(name: &str, t: &Telemetry, payload: bool, format: wgpu::TextureFormat) -> (Self, Pose) {
        Self::render_with(name, t, None, payload, format)
    }

    /// The same with a compared second arm `twin`.
    fn render_with(
        name: &str,
        t: &Telemetry,
        twin: Option<&Telemetry>,
        payload: bool,
        format: wgpu::TextureFormat,
    ) -> (Self, Pose) {
        let params = Params::default();
        let pose = Pose::new(&params, t.ql);
        let (min, max) = pose.bounds(payload);
        let camera = Camera::fit(min, max, SIZE_F);
        let input = Input {
            telemetry: t,
            payload,
            trail: &[],
            trail_seconds: 20.0,
            twin,
            task: None,
            limited_view: None,
        };
        let scene = Scene::build(&params, &input, &camera, SIZE_F);
        let mut off = Offscreen::new(SIZE, format).expect("an off-screen wgpu device");
        let pixels = off.render(&scene, &camera).expect("rendered");
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/arm_render");
        std::fs::create_dir_all(&dir).unwrap();
        image::RgbaImage::from_raw(SIZE[0], SIZE[1], pixels.clone())
            .unwrap()
            .save(dir.join(format!("{name}.png")))
            .unwrap();
        (Self { pixels, camera }, pose)
    }

    /// The colour at world point `p` (m).
    fn at(&self, p: [f64; 2]) -> [i32; 3] {
        let q = self.camera.to_px(p, SIZE_F);
        let (x, y) = (q[0].floor() as usize, q[1].floor() as usize);
        assert!(x < SIZE[0] as usize && y < SIZE[1] as usize, "{p:?} is outside the view");
        let i = 4 * (y * SIZE[0] as usize + x);
        [0, 1, 2].map(|k| i32::from(self.pixels[i + k]))
    }

    fn distance(&self, p: [f64; 2], c: Color32) -> i32 {
        let got = self.at(p);
        (0..3).map(|k| (got[k] - i32::from(c.to_array()[k])).abs()).max().unwrap()
    }

    fn assert_is(&self, what: &str, p: [f64; 2], c: Color32) {
        let d = self.distance(p, c);
        assert!(d <= SAME, "{what} at {p:?}: {:?}, expected {c:?} (off by {d})", self.at(p));
    }

    fn assert_is_not(&self, what: &str, p: [f64; 2], c: Color32) {
        let d = self.distance(p, c);
        assert!(d >= DIFFERENT, "{what} at {p:?}: {:?} is (nearly) {c:?}", self.at(p));
    }

    /// `n` px in metres.
    fn px(&self, n: f64) -> f64 {
        n / self.camera.px_per_m
    }
}

fn add(a: [f64; 2], b: [f64; 2], k: f64) -> [f64; 2] {
    [a[0] + k * b[0], a[1] + k * b[1]]
}

/// The unit vector across the segment from `a` to `b`.
fn unit_normal(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
    [-(b[1] - a[1]) / len, (b[0] - a[0]) / len]
}

/// Each link's midpoint has the link colour; beside it, on both sides, just past its half
/// width (and outline), it has not.
fn check_links(pic: &Picture, pose: &Pose) {
    for (i, link_half) in LINK_HALF_WIDTH.into_iter().enumerate() {
        let (a, b) = (pose.joints[i], pose.joints[i + 1]);
        let mid = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
        let normal = unit_normal(a, b);
        let half = link_half.max(pic.px(f64::from(scene::MIN_LINK_PX)));
        pic.assert_is(&format!("link {} middle", i + 1), mid, scene::LINK);
        pic.assert_is(
            &format!("link {} inside its edge", i + 1),
            add(mid, normal, half - pic.px(2.5)),
            scene::LINK,
        );
        for side in [-1.0, 1.0] {
            let outside = add(mid, normal, side * (half + pic.px(1.0 + OUTSIDE_PX)));
            pic.assert_is_not(&format!("beside link {}", i + 1), outside, scene::LINK);
        }
    }
}

/// Each joint's centre has its gear-state colour; just past its radius, across the link
/// it ends, it has not.
fn check_joints(pic: &Picture, pose: &Pose, colors: [Color32; 3]) {
    for (i, color) in colors.into_iter().enumerate() {
        let c = pose.joints[i];
        pic.assert_is(&format!("joint {}", i + 1), c, color);
        let (a, b) = (pose.joints[i], pose.joints[i + 1]);
        let normal = unit_normal(a, b);
        let r = scene::JOINT_RADIUS.max(pic.px(f64::from(scene::MIN_JOINT_PX)));
        for side in [-1.0, 1.0] {
            let outside = add(c, normal, side * (r + pic.px(1.5 + OUTSIDE_PX)));
            pic.assert_is_not(&format!("beside joint {}", i + 1), outside, color);
        }
    }
}

fn loaded_53(name: &str, format: wgpu::TextureFormat) {
    let q = [-0.6242, 1.3002, -0.6260];
    let backlash = Params::default().servo.backlash;
    // Joint 1 inside the band, joint 2 engaged, joint 3 at its torque limit.
    let t = sample(q, q, [0.0, 2.0 * backlash, 0.0], [false, false, true]);
    let (pic, pose) = Picture::render(name, &t, true, format);
    // The pose is the report's (54): the end effector at (13.469, 0.39) m, to its digits.
    assert!((pose.joints[3][0] - 13.469).abs() < 5e-4 && (pose.joints[3][1] - 0.39).abs() < 5e-3);
    check_links(&pic, &pose);
    check_joints(&pic, &pose, [scene::IN_BAND, scene::ENGAGED, scene::SATURATED]);
    // The payload: held at its centre on link 3's axis, d/2 past the end effector, the
    // cylinder side-on (its length across link 3).
    let (c, s) = (pose.phi3.cos(), pose.phi3.sin());
    let along = [c, s];
    let across = [-s, c];
    let [half_d, half_len] = pose.payload_half;
    let centre = pose.payload_centre;
    for k in [-0.75, -0.4, 0.4, 0.75] {
        pic.assert_is("payload body", add(centre, across, k * half_len), scene::PAYLOAD);
    }
    pic.assert_is("payload far side, inside", add(centre, along, half_d - pic.px(4.0)), scene::PAYLOAD);
    pic.assert_is_not(
        "payload far side, outside",
        add(centre, along, half_d + pic.px(2.5 + OUTSIDE_PX)),
        scene::PAYLOAD,
    );
    let top = add(centre, across, half_len);
    pic.assert_is("payload end, inside", add(top, across, -pic.px(4.0)), scene::PAYLOAD);
    pic.assert_is_not("payload end, outside", add(top, across, pic.px(2.5 + OUTSIDE_PX)), scene::PAYLOAD);
    let near = add(add(centre, along, -half_d), across, 0.5 * half_len);
    pic.assert_is("payload near side, inside", add(near, along, pic.px(4.0)), scene::PAYLOAD);
    pic.assert_is_not(
        "payload near side, outside",
        add(near, along, -pic.px(2.5 + OUTSIDE_PX)),
        scene::PAYLOAD,
    );
    // Far from the arm: the background (between grid lines).
    let corner = pic.camera.to_world([20.0, 460.0], SIZE_F);
    let between_lines = [corner[0].floor() + 0.5, corner[1].floor() + 0.5];
    pic.assert_is("background", between_lines, scene::BACKGROUND);
}

#[test]
fn loaded_53_pixels_are_where_the_geometry_puts_them() {
    loaded_53("loaded_53", wgpu::TextureFormat::Rgba8Unorm);
}

#[test]
fn loaded_53_on_an_srgb_target_has_the_same_colours() {
    loaded_53("loaded_53_srgb", wgpu::TextureFormat::Rgba8UnormSrgb);
}

#[test]
fn unloaded_57_pixels_are_where_the_geometry_puts_them() {
    let q = [0.0, 0.05, 0.0];
    let backlash = Params::default().servo.backlash;
    let t = sample(q, q, [-2.0 * backlash, 0.5 * backlash, 1.5 * backlash], [false; 3]);
    let (pic, pose) = Picture::render("unloaded_57", &t, false, wgpu::TextureFormat::Rgba8Unorm);
    check_links(&pic, &pose);
    check_joints(&pic, &pose, [scene::ENGAGED, scene::IN_BAND, scene::ENGAGED]);
    // No payload: where it would be is background or grid, not payload.
    let centre = pose.payload_centre;
    let across = [-pose.phi3.sin(), pose.phi3.cos()];
    for k in [-0.5, 0.5] {
        let p = add(centre, across, k * pose.payload_half[1]);
        if pic.camera.to_px(p, SIZE_F).iter().all(|v| *v > 0.0 && *v < 470.0) {
            pic.assert_is_not("no payload", p, scene::PAYLOAD);
        }
    }
}

#[test]
fn the_ghost_shows_the_commanded_configuration_apart_from_the_actual() {
    let q = [0.0, 0.05, 0.0];
    let des = [0.35, 0.05, 0.0];
    let (pic, pose) = Picture::render(
        "ghost",
        &sample(q, des, [0.0; 3], [false; 3]),
        false,
        wgpu::TextureFormat::Rgba8Unorm,
    );
    let ghost = Pose::new(&Params::default(), des);
    let (a, b) = (ghost.joints[1], ghost.joints[2]);
    let mid = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
    // Translucent white over the background: brighter than it, grey, not the link colour.
    let got = pic.at(mid);
    let bg = scene::BACKGROUND.to_array();
    assert!((0..3).all(|k| got[k] > i32::from(bg[k]) + 30), "ghost link 2 at {mid:?}: {got:?}");
    assert!((got[0] - got[2]).abs() < 12, "ghost is grey: {got:?}");
    pic.assert_is(
        "actual link 2",
        [0.5 * (pose.joints[1][0] + pose.joints[2][0]), 0.5 * (pose.joints[1][1] + pose.joints[2][1])],
        scene::LINK,
    );
}

#[test]
fn a_compared_second_arm_is_drawn_in_its_own_colour_its_centre_lines_over_the_first() {
    let params = Params::default();
    let a = sample(common53(), common53(), [0.0; 3], [false; 3]);
    // B: the elbow bent 0.15 rad more, so that its links lie apart from A's.
    let q = common53();
    let b = sample([q[0], q[1] + 0.15, q[2]], q, [0.0; 3], [false; 3]);
    let (pic, pose) = Picture::render_with("compared", &a, Some(&b), false, wgpu::TextureFormat::Rgba8Unorm);
    let twin = Pose::new(&params, b.ql);
    let (j2, j3) = (twin.joints[2], twin.joints[3]);
    pic.assert_is("B's link 3 middle", [0.5 * (j2[0] + j3[0]), 0.5 * (j2[1] + j3[1])], scene::TWIN);
    // A's link 3, apart from B's, is A's; link 1, where the two coincide, has B's centre
    // line over A's body, A's colour beside it: both arms show.
    let (a2, a3) = (pose.joints[2], pose.joints[3]);
    pic.assert_is("A's link 3 middle", [0.5 * (a2[0] + a3[0]), 0.5 * (a2[1] + a3[1])], scene::LINK);
    let (a0, a1) = (pose.joints[0], pose.joints[1]);
    let mid = [0.5 * (a0[0] + a1[0]), 0.5 * (a0[1] + a1[1])];
    pic.assert_is("link 1 middle: B's centre line over A", mid, scene::TWIN);
    let half = LINK_HALF_WIDTH[0].max(pic.px(f64::from(scene::MIN_LINK_PX)));
    pic.assert_is(
        "link 1 inside its edge: A's",
        add(mid, unit_normal(a0, a1), half - pic.px(2.5)),
        scene::LINK,
    );
}

fn common53() -> [f64; 3] {
    [-0.6242, 1.3002, -0.6260]
}
