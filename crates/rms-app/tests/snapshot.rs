//! A snapshot of the whole UI with the wgpu arm view, rendered by egui_kittest on wgpu
//! (lavapipe here). The simulation runs in lockstep with the frames, so the same frames
//! give the same picture; `UPDATE_SNAPSHOTS=1` rewrites `tests/snapshots/*.png` after an
//! intended change of the UI.

use egui_kittest::Harness;
use rms_app::SimApp;
use rms_app::link::LockstepLink;

#[test]
fn the_whole_ui_with_the_arm_view() {
    let mut h = Harness::builder().with_size([1400.0, 900.0]).wgpu().build_eframe(|cc| {
        SimApp::new(Box::new(LockstepLink::new(1.0 / 60.0))).with_wgpu(cc.wgpu_render_state.as_ref())
    });
    // Six simulated seconds of Fig. 13 at real time, 60 frames a second.
    h.run_steps(360);
    let t = h.state().status().expect("a status").t;
    assert!((5.9..6.3).contains(&t), "sim time {t}");
    assert!(h.state().status_json().contains("\"arm_payload\""), "the view drew the payload");
    h.snapshot("ui_with_arm_view");
}
