//! The section-5 measures computed sample by sample (`Measurer`) equal their definition
//! computed over the whole stored run, on the report's ramps and steps and on the same
//! runs commanded the other way (a negative level chooses the other sign of the peak
//! rate; a ramp's level grows during the phase, which moves the settling band).

#![cfg(not(target_arch = "wasm32"))]

mod common;

use rms_core::metrics::SETTLING_BAND;
use rms_core::{Params, Scenario, Simulation, Telemetry, measure};

/// `(overshoot, settling time)` by the definition, from the stored run.
fn by_definition(sc: &Scenario, samples: &[Telemetry]) -> (f64, Option<f64>) {
    let (mode, i) = sc.command.axis.mode_and_index();
    let joint = mode == rms_core::CommandMode::Joint;
    let rate =
        |s: &Telemetry| if joint { (s.qld[i], s.qld_des[i]) } else { (s.pose_rate[i], s.pose_rate_ref[i]) };
    let start = sc.command.start;
    let end = sc.command.hold.map_or(f64::INFINITY, |h| start + h);
    let phase: Vec<&Telemetry> = samples.iter().filter(|s| s.t >= start && s.t < end).collect();
    let level_signed =
        phase.iter().map(|s| rate(s).1).fold(0.0, |m: f64, r| if r.abs() > m.abs() { r } else { m });
    let level = level_signed.abs().max(f64::MIN_POSITIVE);
    let sign = if level_signed < 0.0 { -1.0 } else { 1.0 };
    let peak = phase.iter().map(|s| sign * rate(s).0).fold(f64::NEG_INFINITY, f64::max);
    let overshoot = ((peak - level) / level).max(0.0);
    let outside = |s: &&&Telemetry| (rate(s).0 - rate(s).1).abs() > SETTLING_BAND * level;
    let settling = match phase.iter().rposition(|s| outside(&s)) {
        None => Some(0.0),
        Some(k) if k + 1 < phase.len() => Some(phase[k + 1].t - start),
        Some(_) => None,
    };
    (overshoot, settling)
}

#[test]
fn streamed_measures_equal_the_definition_on_ramps_steps_and_negated_commands() {
    for name in ["fig11", "fig13", "fig21", "fig24", "fig25", "fig29", "fig30", "fig36", "fig37", "fig40"] {
        for negate in [false, true] {
            let mut sc: Scenario = common::scenario(name);
            if negate {
                sc.command.level = -sc.command.level;
            }
            sc.duration = sc.duration.min(20.0);
            let mut sim = Simulation::new(Params::default(), &sc).unwrap();
            let mut samples = Vec::new();
            sim.run_until(sc.duration, |s| samples.push(*s)).unwrap();
            let m = measure(&sc, &Params::default(), &samples);
            let (overshoot, settling) = by_definition(&sc, &samples);
            assert_eq!(m.overshoot, overshoot, "{name} negated {negate}");
            assert_eq!(m.settling_time, settling, "{name} negated {negate}");
            assert!(negate == (m.commanded_rate < 0.0), "{name}: the level's sign");
        }
    }
}
