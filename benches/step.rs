//! Criterion benchmark: the 40 s loaded θ̇ step, RMS controller (Fig. 11) and Gain 2 with
//! the torque limit (Fig. 14), Simplified and Full. Throughput is in controller samples.

#![allow(missing_docs)] // criterion_group! generates undocumented items.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rms_core::{Fidelity, Params, Scenario, Simulation};

fn scenario(text: &str, fidelity: Fidelity) -> Scenario {
    let mut sc = Scenario::from_json(text).unwrap();
    sc.fidelity = fidelity;
    sc
}

fn loaded_theta_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("loaded_theta_step_40s");
    group.sample_size(20);
    let samples = (40.0f64 / 0.00875).floor() as u64 + 1;
    group.throughput(Throughput::Elements(samples));
    for (name, text) in [
        ("rms", include_str!("../assets/scenarios/fig11.json")),
        ("gain2_limited", include_str!("../assets/scenarios/fig14.json")),
    ] {
        for fidelity in [Fidelity::Simplified, Fidelity::Full] {
            let sc = scenario(text, fidelity);
            group.bench_function(format!("{name}_{fidelity:?}"), |b| {
                b.iter(|| {
                    let mut sim = Simulation::new(Params::default(), &sc).unwrap();
                    sim.run_until(sc.duration, |_| {}).unwrap();
                    sim.telemetry().ql
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, loaded_theta_step);
criterion_main!(benches);
