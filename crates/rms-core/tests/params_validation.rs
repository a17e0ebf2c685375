//! Bad parameter files, scenarios and settings are rejected with the field named.

mod common;
use common::scenario;
use rms_core::{ControlSettings, Gains, ParamError, Params, SimError, Simulation};

#[test]
fn defaults_are_the_reports_tables_and_valid() {
    let p = Params::default();
    p.validate().unwrap();
    assert_eq!(p.servo.n, 1841.95);
    assert_eq!(p.servo.k_g, 0.47153);
    assert_eq!(p.rms.k1, 11.378);
    assert_eq!(p.rate_limits.loaded.theta_dot, 0.003);
    // The default round-trips through JSON, and a partial file keeps the defaults.
    let text = serde_json::to_string(&p).unwrap();
    assert_eq!(Params::from_json(&text).unwrap(), p);
    let partial = Params::from_json(r#"{"servo": {"n": 1000}}"#).unwrap();
    assert_eq!(partial.servo.n, 1000.0);
    assert_eq!(partial.servo.jm, p.servo.jm);
}

#[test]
fn out_of_range_fields_are_named() {
    for (text, field) in [
        (r#"{"servo": {"n": -3}}"#, "servo.n"),
        (r#"{"servo": {"eta_f": 1.5}}"#, "servo.eta_f"),
        (r#"{"arm": {"lengths": [7.3, 0, 1.8]}}"#, "arm.lengths[1]"),
        (r#"{"numerics": {"substeps": 0}}"#, "numerics.substeps"),
        (
            r#"{"rate_limits": {"loaded": {"x_dot": -1, "y_dot": 1, "v": 1, "theta_dot": 1, "joint": 1}}}"#,
            "rate_limits.loaded.x_dot",
        ),
    ] {
        match Params::from_json(text) {
            Err(e @ ParamError::OutOfRange { .. }) => {
                let msg = e.to_string();
                assert!(msg.contains(field) && msg.contains("must be"), "{text}: {msg}");
            }
            other => panic!("{text}: expected out of range, got {other:?}"),
        }
    }
}

#[test]
fn malformed_files_say_what_is_wrong() {
    for (text, needle) in [
        (r#"{"servo": {"gear_ratio": 3}}"#, "gear_ratio"),
        (r#"{"servo": {"n": "big"}}"#, "invalid type"),
        ("{", "EOF"),
        // serde would read these as the defaults, or fields in order.
        ("[]", "the whole set is an array"),
        (r#"{"servo": []}"#, "`servo` is an array"),
        (r#"{"arm": [[1, 2, 3]]}"#, "`arm` is an array"),
    ] {
        let e = Params::from_json(text).unwrap_err();
        assert!(e.to_string().contains(needle), "{text}: {e}");
    }
}

#[test]
fn bad_scenarios_and_gains_are_rejected_and_change_nothing() {
    let mut sc = scenario("fig13");
    sc.duration = f64::NAN;
    assert!(matches!(Simulation::new(Params::default(), &sc),
            Err(SimError::Input(rms_core::Invalid::Range { what: "scenario", error })) if error.field == "duration"));

    let sc = scenario("fig13");
    let mut sim = Simulation::new(Params::default(), &sc).unwrap();
    sim.run_for(0.5, |_| {}).unwrap();
    let before = sim.snapshot();
    let bad = ControlSettings { gains: Gains { kp_link: -1.0, ..Gains::default() }, ..*sim.settings() };
    let err = sim.set_settings(bad).unwrap_err();
    assert!(err.to_string().contains("kp_link"), "{err}");
    assert_eq!(sim.snapshot(), before, "a rejected setting changes nothing");
    let bad_cmd = rms_core::OperatorCommand { rates: [f64::INFINITY, 0.0, 0.0], ..Default::default() };
    assert!(sim.set_operator_command(bad_cmd).is_err());
    assert_eq!(sim.snapshot(), before);
    let text = r#"{"name":"x","title":"x","payload":true,"initial_angles":[0,0.1,0],
        "command":{"axis":"roll","level":1},"controller":"rms","fidelity":"full","duration":1}"#;
    let e = rms_core::Scenario::from_json(text).unwrap_err();
    assert!(
        matches!(&e, rms_core::Invalid::Json { what: "scenario", error } if error.path.as_deref() == Some("command.axis")),
        "{e:?}"
    );
    assert!(e.to_string().contains("roll"), "{e}");
}
