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

/// The harness at a laptop's 1366 × 768, `frames` frames into Fig. 13, switched to `tab`.
fn on_tab_at_a_laptops_size(frames: usize, tab: rms_app::app::Tab) -> Harness<'static, SimApp> {
    let mut h = harness();
    h.set_size(eframe::egui::vec2(1366.0, 768.0));
    h.run_steps(frames);
    h.state_mut().set_tab(tab);
    h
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

/// The Analysis tab at a laptop's 1366 × 768, two seconds into Fig. 13: the poles, the Bode
/// plot, the margins and passivity table, the energy monitor.
#[test]
fn the_analysis_tab_at_a_laptops_size() {
    let mut h = on_tab_at_a_laptops_size(120, rms_app::app::Tab::Analysis);
    for _ in 0..200 {
        h.run_steps(1);
        if h.state().status_json().contains("\"poles\":[{") {
            break;
        }
    }
    h.run_steps(5);
    assert!(h.state().status_json().contains("\"poles\":[{"), "the model is made");
    h.snapshot("ui_analysis_tab");
}

/// The Sweep tab's form at a laptop's 1366 × 768, before a sweep: the scenario and metric,
/// the observed-link-states and governor choices, both axes, the buttons and the tuner.
#[test]
fn the_sweep_tab_at_a_laptops_size() {
    let mut h = on_tab_at_a_laptops_size(30, rms_app::app::Tab::Sweep);
    h.run_steps(5);
    h.snapshot("ui_sweep_tab");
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

/// θ̇ as the page draws it: egui alone lays the combining dot out as a glyph of its own
/// beside the θ; the app's text widgets draw it over the θ. Rendered on wgpu, "θ̇" and a
/// plain "θ" side by side: above the plain θ's top nothing is lit, and above the other's a
/// dot is, whole, within the θ's width.
#[test]
fn the_dot_of_theta_dot_is_drawn_over_the_theta() {
    use eframe::egui;
    let render_state = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        eframe::egui_wgpu::RendererOptions::PREDICTABLE,
    );
    let mut h = Harness::builder()
        .with_size([240.0, 100.0])
        .with_pixels_per_point(1.0)
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(render_state))
        .build_ui_state(
            |ui, rects: &mut Vec<egui::Rect>| {
                rms_app::app::install_fonts(ui.ctx());
                ui.style_mut().text_styles.insert(egui::TextStyle::Body, egui::FontId::proportional(48.0));
                rects.clear();
                ui.horizontal(|ui| {
                    rects.push(rms_app::views::text::label(ui, "θ̇").rect);
                    ui.add_space(40.0);
                    rects.push(rms_app::views::text::label(ui, "θ").rect);
                });
            },
            Vec::new(),
        );
    h.run_steps(3);
    let image = h.render().expect("rendered");
    let rects = h.state().clone();
    assert_eq!(rects.len(), 2);
    assert!((rects[0].width() - rects[1].width()).abs() < 0.5, "θ̇ is as wide as θ: {rects:?}");
    let lit =
        |r: egui::Rect, x: u32, y: u32| image.get_pixel(r.min.x as u32 + x, r.min.y as u32 + y).0[1] > 128;
    let (w, h) = (rects[1].width() as u32, rects[1].height() as u32);
    // The plain θ's lit rows and columns.
    let theta: Vec<(u32, u32)> =
        (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).filter(|&(x, y)| lit(rects[1], x, y)).collect();
    let top = theta.iter().map(|p| p.1).min().expect("θ drawn");
    let (left, right) = (theta.iter().map(|p| p.0).min().unwrap(), theta.iter().map(|p| p.0).max().unwrap());
    // What "θ̇" lights above that top (a row apart: the two θs' edges are smoothed apart).
    let dot: Vec<(u32, u32)> = (0..top.saturating_sub(1))
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .filter(|&(x, y)| lit(rects[0], x, y))
        .collect();
    assert!(dot.len() >= 6, "a dot above the θ's top row {top}: {} px", dot.len());
    assert!(dot.iter().all(|p| p.0 >= left && p.0 <= right), "over the θ, columns {left}–{right}: {dot:?}");
    assert!(dot.iter().all(|p| p.1 > 0), "the dot whole, not cut by the row's top: {dot:?}");
}
