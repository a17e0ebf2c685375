#![allow(dead_code, missing_docs)]
//! Helpers shared by the core's tests.

use rms_core::{Params, Scenario};

/// A scenario from `assets/scenarios/`.
pub fn scenario(name: &str) -> Scenario {
    let path = format!("{}/../../assets/scenarios/{name}.json", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    Scenario::from_json(&text).unwrap()
}

/// The report's configuration (53).
pub const CONFIG_53: [f64; 3] = [-0.6242, 1.3002, -0.6260];

/// A coasting scenario: controller off, no command, at (53) with the given gear deflections.
pub fn coasting(payload: bool, deflection: [f64; 3], duration: f64) -> Scenario {
    let mut s = scenario("fig11");
    s.name = "coast".into();
    s.payload = payload;
    s.controller = rms_core::ControllerKind::Off;
    s.command.level = 0.0;
    s.initial_gear_deflection = deflection;
    s.duration = duration;
    s
}

/// Parameters with all friction removed.
pub fn frictionless() -> Params {
    let mut p = Params::default();
    p.servo.t_mf = 0.0;
    p.servo.t_of = 0.0;
    p
}
