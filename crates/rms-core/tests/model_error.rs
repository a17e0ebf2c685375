//! The controller's model of the plant apart from the plant (issue 24 part 3, the report's
//! "Robustness Analysis"): the factors of `params.controller` reach the modified
//! controller's feedforward and nothing else, are validated, and a sweep grid varies them
//! as it varies gains.

#![cfg(not(target_arch = "wasm32"))]

mod common;

use rms_core::params::MODEL_FACTORS;
use rms_core::sweep::{GainAxis, Grid, SweepError, measured};
use rms_core::{Params, Scenario, Simulation, Telemetry};

fn samples(params: &Params, sc: &Scenario) -> Vec<Telemetry> {
    let mut sim = Simulation::new(params.clone(), sc).unwrap();
    let mut out = Vec::new();
    sim.run_until(sc.duration, |s| out.push(*s)).unwrap();
    out
}

fn with_factor(name: &str, v: f64) -> Params {
    let mut p = Params::default();
    assert!(p.controller.set_factor(name, v), "{name}");
    p
}

fn bits(run: &[Telemetry]) -> Vec<u64> {
    run.iter().flat_map(|s| s.ql.iter().chain(s.qm.iter()).chain(s.tau.iter()).map(|v| v.to_bits())).collect()
}

/// The RMS controller uses no model of the arm: a wrong model changes no bit of its run.
#[test]
fn the_rms_controller_uses_no_model_of_the_plant() {
    let mut fig11 = common::scenario("fig11");
    fig11.duration = 10.0;
    let exact = bits(&samples(&Params::default(), &fig11));
    for name in MODEL_FACTORS {
        assert_eq!(bits(&samples(&with_factor(name, 2.0), &fig11)), exact, "{name}");
    }
}

/// Every factor reaches the modified controller (its run changes) and none the plant: the
/// arm coasting with its controller off, gearboxes wound, is the same bits whatever the
/// controller would believe.
#[test]
fn each_factor_changes_the_modified_controllers_run_and_not_the_plant() {
    let mut fig13 = common::scenario("fig13");
    fig13.duration = 10.0;
    let exact = bits(&samples(&Params::default(), &fig13));
    let coast = common::coasting(true, [3.0, -2.5, 2.0], 5.0);
    let coasting = bits(&samples(&Params::default(), &coast));
    for name in MODEL_FACTORS {
        // 1.25: a mass matrix twice the plant's makes this run diverge (REPORT.md).
        let p = with_factor(name, 1.25);
        assert_ne!(bits(&samples(&p, &fig13)), exact, "{name} changed nothing");
        assert_eq!(bits(&samples(&with_factor(name, 4.0), &coast)), coasting, "{name} changed the plant");
    }
}

/// The sweep's axis names are the gains' and then the model factors', in their orders.
#[test]
fn the_axis_names_are_the_gains_then_the_factors() {
    let both: Vec<&str> = rms_core::sweep::GAIN_NAMES.iter().chain(MODEL_FACTORS.iter()).copied().collect();
    assert_eq!(rms_core::sweep::AXIS_NAMES.to_vec(), both);
}

/// Factors outside 0.05–20, or not numbers, are refused by name; unknown ones too.
#[test]
fn factors_are_validated_by_name() {
    for (json, needle) in [
        (r#"{"controller": {"mass": 0}}"#, "controller.mass"),
        (r#"{"controller": {"spring": 25}}"#, "controller.spring"),
        (r#"{"controller": {"backlash": -1}}"#, "controller.backlash"),
        (r#"{"controller": {"stiffness": 1}}"#, "stiffness"),
    ] {
        let e = Params::from_json(json).unwrap_err().to_string();
        assert!(e.contains(needle), "{json}: {e}");
    }
    let p = Params::from_json(r#"{"controller": {"mass": 1.5}}"#).unwrap();
    assert_eq!((p.controller.mass, p.controller.spring), (1.5, 1.0), "the others default to exact");
}

/// A grid over two model factors: each cell is the run of the scenario's gains under the
/// parameters with the cell's factors, the same numbers as that run on its own.
#[test]
fn a_grid_varies_model_factors_as_it_varies_gains() {
    let mut fig13 = common::scenario("fig13");
    fig13.duration = 8.0;
    let x = GainAxis::new("mass", 0.5, 2.0, 2, true).unwrap();
    let y = GainAxis::new("spring", 0.5, 2.0, 2, false).unwrap();
    let grid = Grid::new(fig13.clone(), Params::default(), x, y).unwrap();
    assert_eq!(grid.csv_header().split(',').take(2).collect::<Vec<_>>(), ["mass", "spring"]);
    let p = grid.params(3);
    assert_eq!((p.controller.mass, p.controller.spring), (2.0, 2.0));
    assert_eq!(grid.gains(3), fig13.gains.gains(), "a factor axis leaves the gains the scenario's");
    let cell = grid.run(1).unwrap();
    let mut alone = Params::default();
    alone.controller.mass = 2.0;
    alone.controller.spring = 0.5;
    let (m, _) = measured(&alone, &fig13).unwrap();
    assert_eq!(cell.measures, m);
    // A gain with a factor on the other axis.
    let mixed = Grid::new(
        fig13.clone(),
        Params::default(),
        GainAxis::new("kp_link", 2.0, 8.0, 2, false).unwrap(),
        GainAxis::new("backlash", 0.5, 2.0, 2, false).unwrap(),
    )
    .unwrap();
    assert_eq!(mixed.gains(3).kp_link, 8.0);
    assert_eq!(mixed.params(3).controller.backlash, 2.0);
    // Factors out of their range, and unknown names, are refused.
    assert!(matches!(GainAxis::new("mass", 0.01, 2.0, 4, true), Err(SweepError::End(_))));
    assert!(matches!(GainAxis::new("inertia", 0.5, 2.0, 4, true), Err(SweepError::UnknownGain { .. })));
    let e = GainAxis::parse("mas=0.5:2:4", false).unwrap_err().to_string();
    assert!(e.contains("NAME=LO:HI:N") && e.contains("mass"), "{e}");
}

/// A scenario's `model` replaces the parameters' factors for its run (the same bits as the
/// parameters carrying them), is validated by name, and a grid's factor axes start from it.
#[test]
fn a_scenario_carries_its_own_model_of_the_plant() {
    let mut fig13 = common::scenario("fig13");
    fig13.duration = 6.0;
    let mut p = Params::default();
    p.controller.mass = 1.25;
    let by_params = bits(&samples(&p, &fig13));
    let text =
        serde_json::to_string(&fig13).unwrap().replace("\"duration\"", r#""model":{"mass":1.25},"duration""#);
    let own = Scenario::from_json(&text).unwrap();
    assert_eq!(own.model.as_ref().map(|m| (m.mass, m.spring)), Some((1.25, 1.0)));
    assert_eq!(
        bits(&samples(&Params::default(), &own)),
        by_params,
        "the scenario's model as the parameters'"
    );
    assert_eq!(bits(&samples(&with_factor("mass", 3.0), &own)), by_params, "the scenario's model wins");
    let bad = text.replace(r#""mass":1.25"#, r#""mass":30"#);
    let e = Scenario::from_json(&bad).unwrap_err().to_string();
    assert!(e.contains("model.mass"), "{e}");
    // A grid over `spring` keeps the scenario's mass error in every cell.
    let x = GainAxis::new("spring", 0.5, 2.0, 2, false).unwrap();
    let y = GainAxis::new("kp_link", 4.0, 5.0, 2, false).unwrap();
    let grid = Grid::new(own, Params::default(), x, y).unwrap();
    let cell = grid.params(1);
    assert_eq!((cell.controller.mass, cell.controller.spring), (1.25, 2.0));
    assert_eq!(grid.scenario(1).model, None, "the cell's parameters hold the model");
}
