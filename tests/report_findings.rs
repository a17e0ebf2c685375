//! The report's findings (sec. 5), asserted on the measures of our runs of its cases.
//!
//! Each test names the figures it stands for. The measures are those of `rmsim compare`;
//! `docs/MODEL_NOTES.md` discusses each finding and the interpretations behind it.

use rms_core::controller::InverseSpringForm;
use rms_core::{Measures, Params, Scenario, Simulation, Telemetry, measure};

fn scenario(name: &str) -> Scenario {
    let path = format!("{}/assets/scenarios/{name}.json", env!("CARGO_MANIFEST_DIR"));
    Scenario::from_json(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

fn run(sc: &Scenario) -> (Measures, Vec<Telemetry>) {
    let mut sim = Simulation::new(Params::default(), sc).unwrap();
    let mut samples = Vec::new();
    sim.run_until(sc.duration, |s| samples.push(*s)).unwrap_or_else(|e| panic!("{}: {e}", sc.name));
    (measure(sc, &samples), samples)
}

fn measures(name: &str) -> Measures {
    run(&scenario(name)).0
}

const T_F: f64 = 0.9057755;

/// Figs. 11–13: the modified controller, Gain 1 and Gain 2, cuts the peak uncommanded
/// deviation of the loaded θ̇ step to less than half of the RMS controller's, and Gain 2
/// cuts it further than Gain 1.
#[test]
fn modified_controller_cuts_uncommanded_motion_of_the_loaded_theta_step() {
    let (rms, g1, g2) = (measures("fig11"), measures("fig12"), measures("fig13"));
    assert!(
        g1.peak_uncommanded < 0.5 * rms.peak_uncommanded,
        "Gain 1 {:e} vs RMS {:e}",
        g1.peak_uncommanded,
        rms.peak_uncommanded
    );
    assert!(
        g2.peak_uncommanded < 0.5 * rms.peak_uncommanded,
        "Gain 2 {:e} vs RMS {:e}",
        g2.peak_uncommanded,
        rms.peak_uncommanded
    );
    assert!(
        g2.peak_uncommanded < g1.peak_uncommanded,
        "Gain 2 {:e} vs Gain 1 {:e}",
        g2.peak_uncommanded,
        g1.peak_uncommanded
    );
    // And the steady-state error of the commanded coordinate.
    assert!(g2.final_position_error.abs() < 0.1 * rms.final_position_error.abs());
}

/// Fig. 13: "the modified controller demands much more command torque", far above T_F,
/// but only briefly.
#[test]
fn gain_2_without_torque_limit_demands_torque_far_above_the_limit() {
    let (m, samples) = run(&scenario("fig13"));
    assert!(m.peak_torque_demand > 5.0 * T_F, "peak demand {} N m", m.peak_torque_demand);
    let above = samples.iter().filter(|s| s.tau_demand.iter().any(|t| t.abs() > T_F)).count() as f64;
    assert!(
        above / (samples.len() as f64) < 0.1,
        "above T_F for {:.1} % of the run",
        100.0 * above / samples.len() as f64
    );
    assert!(measures("fig11").peak_torque_demand < T_F, "the RMS controller stays under the limit");
}

/// Fig. 14: with the torque limit, Gain 2 still beats the RMS controller on uncommanded
/// motion and steady-state error.
#[test]
fn gain_2_with_torque_limit_still_beats_rms() {
    let (rms, g2) = (measures("fig11"), measures("fig14"));
    assert!(g2.time_at_torque_limit > 0.0, "the limit must be reached for the case to mean anything");
    assert!(
        g2.peak_uncommanded < rms.peak_uncommanded,
        "{:e} vs {:e}",
        g2.peak_uncommanded,
        rms.peak_uncommanded
    );
    assert!(g2.final_position_error.abs() < rms.final_position_error.abs());
}

/// Figs. 16–17: at configuration (57), Gain 3 with the torque limit beats the RMS controller.
#[test]
fn gain_3_beats_rms_at_configuration_57() {
    let (rms, g3) = (measures("fig16"), measures("fig17"));
    assert!(
        g3.peak_uncommanded < 0.5 * rms.peak_uncommanded,
        "{:e} vs {:e}",
        g3.peak_uncommanded,
        rms.peak_uncommanded
    );
}

/// Figs. 18–20: x steps; uncommanded motion "virtually eliminated", with or without the limit.
#[test]
fn gain_2_nearly_eliminates_uncommanded_motion_of_the_x_step() {
    let rms = measures("fig18");
    for name in ["fig19", "fig20"] {
        let g2 = measures(name);
        assert!(
            g2.peak_uncommanded < 0.1 * rms.peak_uncommanded,
            "{name}: {:e} vs {:e}",
            g2.peak_uncommanded,
            rms.peak_uncommanded
        );
    }
}

/// Figs. 21–23: the loaded ẏ step with Gain 2 is stable and nearly free of uncommanded
/// motion without the torque limit, and degrades badly with it.
#[test]
fn y_step_with_gain_2_is_clean_unlimited_and_degrades_with_the_limit() {
    let (rms, free, limited) = (measures("fig21"), measures("fig22"), measures("fig23"));
    assert!(
        free.peak_uncommanded < 0.05 * rms.peak_uncommanded,
        "{:e} vs {:e}",
        free.peak_uncommanded,
        rms.peak_uncommanded
    );
    assert!(free.final_rate_error.abs() < 1e-6 && free.settling_time.is_some(), "stable and settled");
    assert!(free.peak_torque_demand > 10.0 * T_F, "'the saturation level is exceeded by a large amount'");
    assert!(
        limited.peak_uncommanded > 3.0 * rms.peak_uncommanded,
        "badly degraded: {:e} vs RMS {:e}",
        limited.peak_uncommanded,
        rms.peak_uncommanded
    );
    assert!(limited.time_at_torque_limit > 10.0, "saturated for {} s", limited.time_at_torque_limit);
}

/// Figs. 24–29: ramps improve both controllers and take Gain 2 out of torque saturation
/// ("the input is no longer saturated"), while the modified controller still wins.
#[test]
fn ramps_take_gain_2_out_of_saturation() {
    for (rms_name, ramp, step) in
        [("fig24", "fig25", "fig14"), ("fig26", "fig27", "fig20"), ("fig28", "fig29", "fig23")]
    {
        let (rms, g2, g2_step) = (measures(rms_name), measures(ramp), measures(step));
        // At most a few samples at the limit, at the ramp's first instants: under 0.5 % of the run.
        assert!(g2.time_at_torque_limit < 0.005 * 40.0, "{ramp}: {} s at the limit", g2.time_at_torque_limit);
        assert!(g2.time_at_torque_limit < 0.1 * g2_step.time_at_torque_limit, "{ramp} vs {step}");
        assert!(
            g2.peak_uncommanded < 0.1 * rms.peak_uncommanded,
            "{ramp}: {:e} vs {:e}",
            g2.peak_uncommanded,
            rms.peak_uncommanded
        );
        assert!(g2.peak_uncommanded < g2_step.peak_uncommanded, "{ramp} vs {step}: ramps improve");
    }
    // "Much less uncommanded motion and oscillation" for the RMS controller too: the peak
    // uncommanded rate (the oscillation) is lower on the ramp. (Peak positions are not
    // comparable: the ramps run at their level for 30 s, the steps for 10 s.)
    let peak_rate = |m: &Measures| m.uncommanded.iter().map(|d| d.peak_rate).fold(0.0, f64::max);
    for (ramp, step) in [("fig24", "fig11"), ("fig26", "fig18"), ("fig28", "fig21")] {
        let (r, st) = (measures(ramp), measures(step));
        assert!(
            peak_rate(&r) < 0.6 * peak_rate(&st),
            "{ramp} {:e} vs {step} {:e}",
            peak_rate(&r),
            peak_rate(&st)
        );
    }
}

/// The interpretation of (49) that MODEL.md pins: the exact inverse `k⁻¹(τℓ/N)` keeps the
/// ramps in and out of saturation; the printed `k⁻¹(τℓ)/N` takes them out.
#[test]
fn printed_inverse_spring_is_the_one_that_leaves_saturation() {
    let mut exact_total = 0.0;
    let mut printed_total = 0.0;
    for name in ["fig25", "fig27", "fig29"] {
        let sc = scenario(name);
        printed_total += run(&sc).0.time_at_torque_limit;
        let mut sim = Simulation::new(Params::default(), &sc).unwrap();
        let mut settings = *sim.settings();
        settings.inverse_spring = InverseSpringForm::Exact;
        sim.set_settings(settings).unwrap();
        let mut samples = Vec::new();
        sim.run_until(sc.duration, |s| samples.push(*s)).unwrap();
        exact_total += measure(&sc, &samples).time_at_torque_limit;
    }
    assert!(
        exact_total > 10.0 * printed_total.max(0.1),
        "exact {exact_total} s vs printed {printed_total} s"
    );
}

/// Figs. 30–35: unloaded steps, torque limit on; the modified controller cuts the
/// steady-state error, and the unloaded θ̇ response is more oscillatory than the loaded one.
#[test]
fn unloaded_steps_modified_beats_rms_and_theta_is_oscillatory() {
    for (rms, g2) in [("fig30", "fig31"), ("fig32", "fig33"), ("fig34", "fig35")] {
        let (r, g) = (measures(rms), measures(g2));
        let final_r = r.uncommanded.iter().map(|d| d.last).fold(0.0, f64::max);
        let final_g = g.uncommanded.iter().map(|d| d.last).fold(0.0, f64::max);
        assert!(final_g < 0.5 * final_r, "{g2}: final uncommanded {final_g:e} vs {final_r:e}");
        assert!(g.final_position_error.abs() < r.final_position_error.abs(), "{g2} vs {rms}");
    }
    assert!(measures("fig31").overshoot > 2.0 * measures("fig13").overshoot, "unloaded θ̇ more oscillatory");
}
