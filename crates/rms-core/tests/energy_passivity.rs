//! Energy: with friction and control off the mechanical energy (kinetic + spring) is
//! conserved; with friction on and no input it never increases (passivity).

mod common;
use common::{coasting, frictionless};
use rms_core::{Params, Simulation};

fn energies(params: Params, payload: bool, deflection: [f64; 3], duration: f64) -> Vec<f64> {
    let scenario = coasting(payload, deflection, duration);
    let mut sim = Simulation::new(params, &scenario).unwrap();
    let mut e = Vec::new();
    sim.run_until(duration, |s| e.push(s.energy)).unwrap();
    e
}

fn drift(substeps: u32, payload: bool) -> f64 {
    let mut p = frictionless();
    p.numerics.scheme = rms_core::Scheme::Fixed;
    p.numerics.substeps = substeps;
    drift_under(p, payload)
}

/// The largest relative departure of the energy from its start over 60 s of the coasting
/// arm, wound beyond the backlash, under `p`.
fn drift_under(p: Params, payload: bool) -> f64 {
    let e = energies(p, payload, [3.0, -2.5, 2.0], 60.0);
    let e0 = e[0];
    assert!(e0 > 1.0, "the test needs energy in the system: {e0} J");
    e.iter().map(|x| (x - e0).abs() / e0).fold(0.0, f64::max)
}

/// Loaded arm, gearboxes wound beyond the backlash, 60 s at the fixed scheme's four
/// sub-steps: the energy stays within 2e-3 of its value (measured 4.9e-5; the spring's kink
/// at `Δ` and its `δ|δ|` law near zero keep Runge–Kutta below its fourth order there).
#[test]
fn energy_is_conserved_without_friction_and_control() {
    let worst = drift(4, true);
    assert!(worst < 2e-3, "relative energy drift {worst:e}");
}

/// The default (exponential) scheme holds the energy as the fixed one does: the loaded arm
/// within the same 2e-3 (measured 1.2e-3; 2.5e-3 before a coasting motor's spring beyond the
/// band was put in the linear part), the stiffer unloaded one within 1.5 times the fixed
/// scheme's drift (measured 3.4e-2 against 3.1e-2; 0.63 before a joined step whose springs'
/// tangents changed by more than a quarter was taken again as split steps).
#[test]
fn the_exponential_scheme_conserves_the_energy_as_the_fixed_one_does() {
    let exponential = || {
        let mut p = frictionless();
        p.numerics.scheme = rms_core::Scheme::Exponential;
        p
    };
    let loaded = drift_under(exponential(), true);
    assert!(loaded < 2e-3, "loaded: drift {loaded:e}");
    let (fixed, unloaded) = (drift(4, false), drift_under(exponential(), false));
    assert!(unloaded < 1.5 * fixed, "unloaded: drift {unloaded:e} against {fixed:e} at 4 fixed sub-steps");
}

/// The drift is the integrator's, not the model's: it shrinks as the sub-step does, for the
/// loaded arm and for the stiffer unloaded one (link 3 against its motor near 185 rad/s).
#[test]
fn energy_drift_converges_with_the_substep() {
    for payload in [true, false] {
        let (coarse, fine) = (drift(4, payload), drift(32, payload));
        assert!(fine < coarse / 20.0, "payload {payload}: drift {coarse:e} at 4 sub-steps, {fine:e} at 32");
        assert!(fine < 1e-3, "payload {payload}: drift {fine:e} at 32 sub-steps");
    }
}

/// With friction (and no input) energy only leaves: every sample's energy is at most the
/// previous one's (to rounding, 1e-12 relative), and the arm comes to rest.
#[test]
fn energy_never_increases_with_friction() {
    for payload in [true, false] {
        let e = energies(Params::default(), payload, [4.0, -3.0, 2.5], 30.0);
        for w in e.windows(2) {
            assert!(
                w[1] <= w[0] * (1.0 + 1e-12) + 1e-12,
                "energy rose from {} to {} J (payload {payload})",
                w[0],
                w[1]
            );
        }
        assert!(e.last().unwrap() < &(0.5 * e[0]), "friction dissipates: {} -> {}", e[0], e.last().unwrap());
    }
}
