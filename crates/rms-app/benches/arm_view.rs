//! The arm view's CPU cost per frame natively: building the scene from a sample (loaded
//! arm, 20 s trail at the full sample rate) and uploading, encoding and submitting it with
//! the wgpu renderer. The GPU's own work (on lavapipe, also on the CPU) is waited for
//! outside the timed part, as it runs on the GPU in a real frame.

#![allow(missing_docs)] // criterion_group! generates undocumented items.

use criterion::{Criterion, criterion_group, criterion_main};
use eframe::egui_wgpu::wgpu;
use rms_app::arm_view::offscreen::Offscreen;
use rms_app::arm_view::scene::{Camera, Input, Pose, Scene};
use rms_core::{Params, Simulation};
use std::time::{Duration, Instant};

fn arm_view(c: &mut Criterion) {
    let params = Params::default();
    let scenario = rms_protocol::scenario("fig13").unwrap();
    let mut sim = Simulation::new(params.clone(), &scenario).unwrap();
    let mut trail = Vec::new();
    let mut last = None;
    while sim.time() < 20.0 {
        let s = *sim.step_sample().unwrap();
        trail.push((s.t, [s.pose[1], s.pose[2]]));
        last = Some(s);
    }
    let t = last.unwrap();
    let size = [480.0f32, 360.0];
    let (min, max) = Pose::new(&params, t.ql).bounds(true);
    let camera = Camera::fit(min, max, size);
    let input = Input {
        telemetry: &t,
        payload: true,
        trail: &trail,
        trail_seconds: 20.0,
        twin: None,
        task: None,
        limited_view: None,
    };
    let mut offscreen = Offscreen::new([480, 360], wgpu::TextureFormat::Rgba8Unorm).unwrap();
    eprintln!("adapter: {}", offscreen.adapter);
    c.bench_function("arm_view_scene_build", |b| b.iter(|| Scene::build(&params, &input, &camera, size)));
    c.bench_function("arm_view_frame_cpu", |b| {
        b.iter_custom(|n| {
            let mut spent = Duration::ZERO;
            for _ in 0..n {
                let start = Instant::now();
                let scene = Scene::build(&params, &input, &camera, size);
                offscreen.submit(&scene, &camera);
                spent += start.elapsed();
                offscreen.wait().unwrap();
            }
            spent
        })
    });
}

criterion_group!(benches, arm_view);
criterion_main!(benches);
