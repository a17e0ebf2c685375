//! A snapshot of the whole UI with the wgpu arm view, rendered by egui_kittest on wgpu
//! (lavapipe here). The simulation runs in lockstep with the frames, so the same frames
//! give the same picture; `UPDATE_SNAPSHOTS=1` rewrites `tests/snapshots/*.png` after an
//! intended change of the UI.

use egui_kittest::Harness;
use rms_app::SimApp;
use rms_app::link::LockstepLink;

/// The app on a lockstep link in a 1400 × 900 px harness that renders on wgpu, its arm
/// view drawing with the harness's render state (as eframe gives an app its own).
fn harness() -> Harness<'static, SimApp> {
    let render_state = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        eframe::egui_wgpu::RendererOptions::PREDICTABLE,
    );
    let app = SimApp::new(Box::new(LockstepLink::new(1.0 / 60.0))).with_wgpu(Some(&render_state));
    Harness::builder()
        .with_size([1400.0, 900.0])
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(render_state))
        .build_ui_state(|ui, app: &mut SimApp| app.show(ui), app)
}

#[test]
fn the_whole_ui_with_the_arm_view() {
    let mut h = harness();
    // Six simulated seconds of Fig. 13 at real time, 60 frames a second.
    h.run_steps(360);
    let t = h.state().status().expect("a status").t;
    assert!((5.9..6.3).contains(&t), "sim time {t}");
    assert!(h.state().status_json().contains("\"arm_payload\""), "the view drew the payload");
    h.snapshot("ui_with_arm_view");
}

#[test]
fn a_limited_view_shows_only_a_window_that_follows_the_end_effector() {
    let mut h = harness();
    h.run_steps(30);
    let rect = |h: &Harness<'_, SimApp>, name: &str| -> Option<Vec<f32>> {
        let v: serde_json::Value = serde_json::from_str(&h.state().status_json()).unwrap();
        serde_json::from_value(v["rects"][name].clone()).ok()
    };
    let view = rect(&h, "arm_view").unwrap();
    let inside = |p: &[f32]| {
        p[0] >= view[0] && p[0] <= view[0] + view[2] && p[1] >= view[1] && p[1] <= view[1] + view[3]
    };
    assert!(inside(&rect(&h, "arm_joint1").unwrap()), "the whole arm is in view");
    h.state_mut().send_fault(rms_core::fault::Scheduled {
        at: None,
        when: None,
        fault: rms_core::Fault::LimitedView { radius: 2.0 },
    });
    h.run_steps(30);
    assert!(!inside(&rect(&h, "arm_joint1").unwrap()), "the shoulder, 13 m away, is out of the window");
    let ee = rect(&h, "arm_joint4").unwrap();
    let centre = [view[0] + view[2] / 2.0, view[1] + view[3] / 2.0];
    assert!(
        (ee[0] - centre[0]).abs() < 2.0 && (ee[1] - centre[1]).abs() < 2.0,
        "the window follows the end effector: {ee:?} {centre:?}"
    );
}
