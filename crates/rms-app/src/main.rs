//! Starts the simulator: natively in a window, or in the browser page built by Trunk.

#[cfg(not(target_arch = "wasm32"))]
fn main() -> eframe::Result {
    use std::sync::Arc;
    let options = eframe::NativeOptions {
        viewport: eframe::egui::ViewportBuilder::default().with_inner_size([1400.0, 900.0]),
        ..Default::default()
    };
    eframe::run_native(
        "RMS flexible-joint arm simulator",
        options,
        Box::new(|cc| {
            let ctx = cc.egui_ctx.clone();
            let link = rms_app::link::ThreadLink::spawn(Some(Arc::new(move || {
                ctx.request_repaint_after(rms_app::app::FRAME_WHILE_FAST)
            })));
            // The sweep's pool: a thread per core but one (for the live run), at least two.
            let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
            let app =
                rms_app::SimApp::new(Box::new(link)).with_wgpu(cc.wgpu_render_state.as_ref()).with_pool(
                    Box::new(|| Box::new(rms_app::link::ThreadLink::spawn(None))),
                    cores.saturating_sub(1).max(2),
                );
            Ok(Box::new(rms_app::NativeApp::new(app)))
        }),
    )
}

#[cfg(target_arch = "wasm32")]
fn main() {
    rms_app::web::start();
}
