//! The UI's CPU time per frame natively, with every plot showing 60 s of history (the
//! 60 s window over a full-rate run of Fig. 13): layout, plots and tessellation, no GPU.

#![allow(missing_docs)] // criterion_group! generates undocumented items.

use criterion::{Criterion, criterion_group, criterion_main};
use egui_kittest::Harness;
use rms_app::SimApp;
use rms_app::link::SimLink;
use rms_protocol::{Command, Reply, Runner};

/// A link that delivers one recorded run once, then nothing.
struct Recorded(Vec<Reply>);

impl SimLink for Recorded {
    fn send(&mut self, _: &Command) {}
    fn poll(&mut self) -> Vec<Reply> {
        std::mem::take(&mut self.0)
    }
    fn failure(&self) -> Option<String> {
        None
    }
    fn restart(&mut self) {}
}

fn recorded_run(seconds: f64) -> Vec<Reply> {
    let mut runner =
        Runner::new(rms_core::Params::default(), rms_protocol::scenario("fig13").unwrap()).unwrap();
    let mut replies = Vec::new();
    let samples = (seconds / 0.00875) as u32;
    for _ in 0..samples / 40 {
        runner.handle(Command::Step { samples: 40 });
        // One batch per 40 samples keeps every sample (below the batch limit).
        replies.push(runner.batch());
    }
    replies
}

fn frame(c: &mut Criterion) {
    let mut app = SimApp::new(Box::new(Recorded(recorded_run(70.0))));
    app.set_window(Some(60.0));
    let mut h = Harness::builder()
        .with_size([1600.0, 1000.0])
        .build_ui_state(|ui, app: &mut SimApp| app.show(ui), app);
    h.run_steps(5);
    assert!(h.state().status().is_some_and(|s| s.t > 60.0));
    c.bench_function("ui_frame_60s_history", |b| b.iter(|| h.step()));
}

criterion_group!(benches, frame);
criterion_main!(benches);
