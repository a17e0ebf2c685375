//! The report's findings (sec. 5), judged on our runs of its cases by the checks of
//! `assets/report_claims.json`, the one source of them (`rmsim claims`; `docs/REPORT.md`
//! prints the same verdicts). The test fails when any verdict differs from the one the
//! claims file expects, so a change of verdict is always seen and recorded there.
//!
//! Beside them, one interpretation that MODEL.md pins and the report's ramps depend on.

use rms_core::controller::InverseSpringForm;
use rms_core::{Params, Scenario, Simulation, measure};
use std::process::Command;

#[test]
fn every_claim_has_the_verdict_the_claims_file_expects() {
    let o = Command::new(env!("CARGO_BIN_EXE_rmsim"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["claims", "--json"])
        .output()
        .unwrap();
    let judged: serde_json::Value = serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&o.stderr)));
    let judged = judged.as_array().unwrap();
    assert!(judged.len() >= 17, "{} claims", judged.len());
    let differing: Vec<String> = judged
        .iter()
        .filter(|j| j["verdict"] != j["expected"])
        .map(|j| {
            format!("{} (now {}, expected {}): {}", j["report"], j["verdict"], j["expected"], j["checks"])
        })
        .collect();
    assert!(
        differing.is_empty(),
        "verdicts changed; record them in assets/report_claims.json:\n{}",
        differing.join("\n")
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The three verdicts are all in use: the file is not a list of passes.
    for v in ["reproduced", "partly", "not_reproduced"] {
        assert!(judged.iter().any(|j| j["verdict"] == v), "no claim is {v}");
    }
}

fn scenario(name: &str) -> Scenario {
    let path = format!("{}/assets/scenarios/{name}.json", env!("CARGO_MANIFEST_DIR"));
    Scenario::from_json(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

/// The interpretation of (49) that MODEL.md pins: the exact inverse `k⁻¹(τℓ/N)` keeps the
/// ramps in and out of saturation; the printed `k⁻¹(τℓ)/N` takes them (nearly) out.
#[test]
fn printed_inverse_spring_is_the_one_that_leaves_saturation() {
    let params = Params::default();
    let mut exact_total = 0.0;
    let mut printed_total = 0.0;
    for name in ["fig25", "fig27", "fig29"] {
        let sc = scenario(name);
        for form in [InverseSpringForm::Printed, InverseSpringForm::Exact] {
            let mut sim = Simulation::new(params.clone(), &sc).unwrap();
            let mut settings = *sim.settings();
            settings.inverse_spring = form;
            sim.set_settings(settings).unwrap();
            let mut samples = Vec::new();
            sim.run_until(sc.duration, |s| samples.push(*s)).unwrap();
            let t = measure(&sc, &params, &samples).time_at_torque_limit;
            match form {
                InverseSpringForm::Printed => printed_total += t,
                InverseSpringForm::Exact => exact_total += t,
            }
        }
    }
    assert!(
        exact_total > 10.0 * printed_total.max(0.1),
        "exact {exact_total} s vs printed {printed_total} s"
    );
}
