//! The Analysis tab's numbers: the closed loop linearized at the run's operating point for
//! the settings in force and for the compared ones ([`rms_core::linear`]).
//!
//! The operating point is the run's state when the user took it: the run's recording
//! (asked of the worker, as a what-if asks) replayed here to its end, a slice per frame. From
//! that state each settings (the live run's, arm B's) is linearized as the core's
//! `Simulation::linearize_under` does; an edited gain only re-linearizes at the same point,
//! so the poles move as the gain does.

use rms_core::linear::{Margins, Pole, Rules, SpringBranch, active_bands, least};
use rms_core::{ControlSettings, Simulation};
use rms_protocol::Replay;
use serde::Serialize;

/// Samples replayed per frame at most (as a what-if's slice).
const SLICE: u64 = 2_000;

/// The Bode plot's frequencies: this many, log-spaced from [`BODE_FROM`] Hz to 0.98 of the
/// Nyquist frequency.
const BODE_POINTS: usize = 120;
/// The Bode plot's lowest frequency, Hz.
const BODE_FROM: f64 = 0.01;

/// What one settings' model gives, for the view and `rmsStatus()`.
#[derive(Debug, Clone, Serialize)]
pub struct Linearized {
    /// The closed loop's poles (the reference's left out).
    pub poles: Vec<Pole>,
    /// No pole outside the unit circle.
    pub stable: bool,
    /// Each joint's loop broken at its held digital output.
    pub margins: Vec<Margins>,
    /// The Bode plot: frequency (Hz), then per axis the gain from its command to its rate
    /// (dB) and the phase (degrees): θ̇, ẋ, ẏ for a Cartesian command, joints 1 to 3 (link
    /// rates) for a joint command.
    pub bode: Vec<[f64; 7]>,
    /// The Bode plot's axes: `["θ̇", "ẋ", "ẏ"]` or `["joint 1", "joint 2", "joint 3"]`.
    pub bode_axes: [&'static str; 3],
    /// Each motor port's least passivity index `ν` and its frequency (Hz): torque, held
    /// voltage, sampled.
    pub passivity: Vec<PortCheck>,
    /// The springs' stiffness the model used, N m/rad (motor side).
    pub stiffness: [f64; 3],
}

/// One motor port against passivity.
#[derive(Debug, Clone, Serialize)]
pub struct PortCheck {
    /// `torque`, `voltage` or `sampled`.
    pub port: &'static str,
    /// The least index `ν` (≥ 0: passive).
    pub least: f64,
    /// Where, Hz.
    pub at_hz: f64,
    /// The unstable modes of the port's model (its index then says less).
    pub unstable_modes: usize,
    /// The bands where `ν < 0`, Hz.
    pub active_hz: Vec<[f64; 2]>,
}

/// A model for some settings, or why there is none.
#[derive(Debug, Clone, Serialize)]
pub struct Computed {
    /// The settings it was made for.
    #[serde(skip)]
    pub settings: ControlSettings,
    /// Its numbers, or the core's refusal (observed link states, the governor on, a run
    /// that stopped).
    pub result: Result<Linearized, String>,
}

/// The Analysis tab's state.
#[derive(Default)]
pub struct Analysis {
    /// The recording has been asked for.
    pub awaiting: bool,
    /// The recording stepped towards its end: the simulation and the end, s.
    replaying: Option<(Simulation, f64)>,
    /// The operating point: the run's state there.
    point: Option<Simulation>,
    /// Take the springs on their engaged branch (`K_G`) instead of their tangent.
    pub engaged: bool,
    /// The live run's settings' model.
    pub current: Option<Computed>,
    /// Arm B's settings' model, when a run is compared.
    pub compared: Option<Computed>,
    /// Why the point could not be taken.
    pub error: Option<String>,
}

impl Analysis {
    /// The operating point's time, s, once it is taken.
    pub fn point_time(&self) -> Option<f64> {
        self.point.as_ref().map(Simulation::time)
    }

    /// Whether the recording is still being replayed to the point.
    pub fn busy(&self) -> bool {
        self.awaiting || self.replaying.is_some()
    }

    /// Starts replaying `recording` to its end: the new operating point.
    pub fn start(&mut self, recording: &Replay) {
        self.awaiting = false;
        self.error = None;
        match recording.simulation() {
            Ok(sim) => self.replaying = Some((sim, recording.end)),
            Err(e) => self.error = Some(format!("the run's recording cannot be replayed: {e}")),
        }
    }

    /// Steps the replay one slice; at its end the point is taken and the models dropped
    /// (they are made again for it).
    pub fn advance(&mut self) {
        let Some((sim, end)) = &mut self.replaying else { return };
        let period = sim.params().numerics.sample_period;
        let last = (*end / period - 1e-9).round().max(0.0) as u64;
        for _ in 0..SLICE {
            if sim.state().sample >= last {
                break;
            }
            if let Err(stop) = sim.step_sample() {
                self.error = Some(format!("the run stopped before its point: {stop}"));
                self.replaying = None;
                return;
            }
        }
        if sim.state().sample >= last {
            self.point = self.replaying.take().map(|(sim, _)| sim);
            self.current = None;
            self.compared = None;
        }
    }

    /// Makes the models for `current` and `compared` settings where they are not made yet
    /// for them (a gain edited: made again at the same point).
    pub fn update(&mut self, current: Option<ControlSettings>, compared: Option<ControlSettings>) {
        let Some(point) = &self.point else { return };
        let rules =
            Rules { spring: if self.engaged { SpringBranch::Engaged } else { SpringBranch::Tangent } };
        let make = |slot: &mut Option<Computed>, settings: Option<ControlSettings>| match settings {
            None => *slot = None,
            Some(s) if slot.as_ref().is_some_and(|c| c.settings == s) => {}
            Some(s) => *slot = Some(Computed { settings: s, result: linearized(point, s, rules) }),
        };
        make(&mut self.current, current);
        make(&mut self.compared, compared);
    }

    /// Forgets the point and its models (the run restarted); the spring rule stays.
    pub fn reset(&mut self) {
        *self = Self { engaged: self.engaged, ..Self::default() };
    }

    /// The spring rule changed: the models are made again.
    pub fn set_engaged(&mut self, engaged: bool) {
        if engaged != self.engaged {
            self.engaged = engaged;
            self.current = None;
            self.compared = None;
        }
    }
}

/// The numbers of `settings`' model at `point`.
fn linearized(point: &Simulation, settings: ControlSettings, rules: Rules) -> Result<Linearized, String> {
    let m = point.linearize_under(settings, rules).map_err(|e| e.to_string())?;
    let nyquist = 0.5 / m.dt;
    let hz: Vec<f64> = (0..BODE_POINTS)
        .map(|i| {
            let (lo, hi) = (BODE_FROM.ln(), (0.98 * nyquist).ln());
            (lo + (hi - lo) * i as f64 / (BODE_POINTS - 1) as f64).exp()
        })
        .collect();
    // From each axis' command to the same axis' rate: the end effector's for a Cartesian
    // command, the link's for a joint command (outputs 3 to 5).
    let joint = m.inputs.first().is_some_and(|i| i.starts_with("joint"));
    let (offset, bode_axes) =
        if joint { (3, ["joint 1", "joint 2", "joint 3"]) } else { (0, ["θ̇", "ẋ", "ẏ"]) };
    let responses: Vec<Vec<_>> = (0..3).map(|a| m.frequency_response(a, offset + a, &hz)).collect();
    let bode = hz
        .iter()
        .enumerate()
        .map(|(k, f)| {
            let mut row = [*f, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
            for a in 0..3 {
                let g = responses[a][k];
                row[1 + a] = 20.0 * g.norm().log10();
                row[4 + a] = g.arg().to_degrees();
            }
            row
        })
        .collect();
    let check = m.plant_passivity_grid();
    let port = |k: usize, port: &'static str, index: &[f64]| {
        let (least, at_hz) = least(&check.hz, index);
        let unstable_modes = check.unstable_modes[k];
        PortCheck { port, least, at_hz, unstable_modes, active_hz: active_bands(&check.hz, index) }
    };
    Ok(Linearized {
        poles: m.loop_poles(),
        stable: m.stable(),
        margins: (0..3).map(|j| m.margins(j)).collect(),
        bode,
        bode_axes,
        passivity: vec![
            port(0, "torque", &check.torque),
            port(1, "voltage", &check.voltage),
            port(2, "sampled", &check.sampled),
        ],
        stiffness: m.operating_point.stiffness,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A recording of Fig. 13 at 2 s replayed to its point; Gain 2 and a stiffer `K_pℓ`
    /// give different poles at the same point, and the observed link states are refused
    /// with the core's reason.
    #[test]
    fn an_edited_gain_moves_the_poles_at_the_same_point() {
        let scenario = rms_protocol::scenario("fig13").unwrap();
        let mut sim = Simulation::new(rms_core::Params::default(), &scenario).unwrap();
        let start = sim.snapshot();
        sim.run_until(2.0, |_| {}).unwrap();
        let recording = Replay {
            format: Replay::FORMAT.into(),
            scenario: "fig13".into(),
            start: Snapshot { state: SimState { pending: Vec::new(), ..start.state }, ..start },
            events: sim.applied_events().to_vec(),
            end: sim.time(),
        };
        let mut a = Analysis::default();
        a.start(&recording);
        while a.replaying.is_some() {
            a.advance();
        }
        assert_eq!(a.point_time(), Some(sim.time()));
        let gain2 = *sim.settings();
        let mut stiffer = gain2;
        stiffer.gains.kp_link = 8.0;
        a.update(Some(gain2), Some(stiffer));
        let (Ok(one), Ok(two)) = (&a.current.as_ref().unwrap().result, &a.compared.as_ref().unwrap().result)
        else {
            panic!("both models");
        };
        assert_eq!(one.poles.len(), two.poles.len());
        assert!(
            one.poles.iter().zip(&two.poles).any(|(p, q)| (p.re - q.re).abs() + (p.im - q.im).abs() > 1e-6)
        );
        assert_eq!(one.bode.len(), BODE_POINTS);
        assert_eq!(one.passivity.len(), 3);
        let mut observed = gain2;
        observed.link_states = rms_core::LinkStates::Observed;
        a.update(Some(observed), None);
        let Err(why) = &a.current.as_ref().unwrap().result else { panic!("observed is refused") };
        assert!(why.contains("observ"), "{why}");
        assert!(a.compared.is_none());
    }

    use rms_core::{SimState, Snapshot};
}
