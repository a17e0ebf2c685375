//! Faults an instructor injects into a run, and training conditions: each changes the
//! plant, the sensors the controller reads, or the operator's input, from the sample it is
//! applied on (an [`crate::Action::Fault`] event, so it is part of the snapshot and the
//! replay) until the faults are cleared.
//!
//! - the plant: a joint's drive lost (no motor torque), a motor's torque limit reduced,
//!   a larger gearbox backlash, a payload heavier or lighter than the controller's model
//!   (the controller keeps the nominal one);
//! - the sensors: a tachometer reading zero, an encoder reading with a bias;
//! - the input: a hand-controller axis stuck, or noisy; a command latency (as from a
//!   ground station);
//! - the view: only a camera window that follows the end effector (the page's).

use crate::range::Range;
use serde::{Deserialize, Serialize};

/// One fault or training condition. Joints and hand-controller axes are numbered from 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Fault {
    /// The joint's motor produces no torque (its amplifier or motor is dead).
    DriveLost {
        /// Joint, 0 to 2.
        joint: usize,
    },
    /// The joint's motor torque limit is `fraction` of its own (`T_F` forward, `T_B`
    /// backdriven), in force whether or not the run's torque limit is switched on (then of
    /// `T_F`).
    TorqueLimit {
        /// Joint, 0 to 2.
        joint: usize,
        /// Fraction of the nominal limit, in `[0, 1]`.
        fraction: f64,
    },
    /// The joint's tachometer reads zero (the rate loop loses its feedback).
    TachFailed {
        /// Joint, 0 to 2.
        joint: usize,
    },
    /// The joint's encoder reads the motor angle plus `bias` rad (motor side).
    EncoderBias {
        /// Joint, 0 to 2.
        joint: usize,
        /// Bias in rad, motor side, in `[-100, 100]`.
        bias: f64,
    },
    /// Every gearbox's backlash `Δ` is `factor` times the nominal (a worn gearbox); the
    /// controller's compensation keeps the nominal one.
    Backlash {
        /// In `[0.1, 10]`.
        factor: f64,
    },
    /// The payload's mass is `factor` times what the controller's model assumes (its
    /// inertia scales with it).
    PayloadMass {
        /// In `[0.1, 10]`.
        factor: f64,
    },
    /// A hand-controller axis stuck at `rate` (rad/s or m/s), whatever the operator does.
    AxisStuck {
        /// Axis, 0 to 2: `θ̇`, `ẋ`, `ẏ` (or joints 1–3 in single-joint mode).
        axis: usize,
        /// The stuck rate, within the operator's range.
        rate: f64,
    },
    /// Noise on a hand-controller axis: each sample adds a rate drawn evenly from
    /// `[-amplitude, amplitude]` (deterministic: the sample index seeds it).
    AxisNoise {
        /// Axis, 0 to 2.
        axis: usize,
        /// Amplitude in rad/s or m/s, in `[0, 1]`.
        amplitude: f64,
    },
    /// Operator commands take effect `seconds` after they are given.
    Latency {
        /// Delay in s, in `[0, 10]`.
        seconds: f64,
    },
    /// A training condition of the view, not of the arm: the page shows only a camera
    /// window `radius` m around the end effector, following it.
    LimitedView {
        /// Half-width of the window, m, in `[0.5, 20]`.
        radius: f64,
    },
}

impl Fault {
    /// Checks the fault's numbers; the error names the field, its value, unit and range.
    pub fn validate(&self) -> Result<(), String> {
        let index = |name: &str, i: usize| {
            if i < 3 { Ok(()) } else { Err(format!("fault `{name}` = {i}: must be 0, 1 or 2")) }
        };
        let check =
            |r: Range, name: &str, v: f64| r.check(name.to_string(), v).map_err(|e| format!("fault {e}"));
        match *self {
            Fault::DriveLost { joint } | Fault::TachFailed { joint } => index("joint", joint),
            Fault::TorqueLimit { joint, fraction } => {
                index("joint", joint)?;
                check(Range::new(0.0, 1.0, ""), "fraction", fraction)
            }
            Fault::EncoderBias { joint, bias } => {
                index("joint", joint)?;
                check(Range::new(-100.0, 100.0, "rad"), "bias", bias)
            }
            Fault::Backlash { factor } | Fault::PayloadMass { factor } => {
                check(Range::new(0.1, 10.0, ""), "factor", factor)
            }
            Fault::AxisStuck { axis, rate } => {
                index("axis", axis)?;
                let max = crate::OperatorCommand::MAX_RATE;
                check(Range::new(-max, max, ""), "rate", rate)
            }
            Fault::AxisNoise { axis, amplitude } => {
                index("axis", axis)?;
                check(Range::new(0.0, 1.0, ""), "amplitude", amplitude)
            }
            Fault::Latency { seconds } => check(Range::new(0.0, 10.0, "s"), "seconds", seconds),
            Fault::LimitedView { radius } => check(Range::new(0.5, 20.0, "m"), "radius", radius),
        }
    }

    /// What the fault acts on: its kind and its joint or axis (a second fault of the same
    /// slot replaces the first).
    pub fn slot(&self) -> (std::mem::Discriminant<Fault>, usize) {
        let index = match *self {
            Fault::DriveLost { joint }
            | Fault::TorqueLimit { joint, .. }
            | Fault::TachFailed { joint }
            | Fault::EncoderBias { joint, .. } => joint,
            Fault::AxisStuck { axis, .. } | Fault::AxisNoise { axis, .. } => axis,
            _ => 0,
        };
        (std::mem::discriminant(self), index)
    }

    /// A short description, e.g. `joint 2 drive lost`.
    pub fn label(&self) -> String {
        match *self {
            Fault::DriveLost { joint } => format!("joint {} drive lost", joint + 1),
            Fault::TorqueLimit { joint, fraction } => {
                format!("joint {} torque limit at {:.0} %", joint + 1, 100.0 * fraction)
            }
            Fault::TachFailed { joint } => format!("joint {} tachometer failed", joint + 1),
            Fault::EncoderBias { joint, bias } => format!("joint {} encoder bias {bias} rad", joint + 1),
            Fault::Backlash { factor } => format!("backlash × {factor}"),
            Fault::PayloadMass { factor } => format!("payload mass × {factor} (controller unaware)"),
            Fault::AxisStuck { axis, rate } => format!("hand-controller axis {} stuck at {rate}", axis + 1),
            Fault::AxisNoise { axis, amplitude } => {
                format!("hand-controller axis {} noisy (±{amplitude})", axis + 1)
            }
            Fault::Latency { seconds } => format!("command latency {seconds} s"),
            Fault::LimitedView { radius } => format!("limited view (±{radius} m around the end effector)"),
        }
    }
}

/// The faults in force: part of the run's state.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Faults {
    /// The faults applied, in order (a later one of the same kind and joint replaces an
    /// earlier one's effect).
    pub active: Vec<Fault>,
}

/// The faults' effect, joint by joint and axis by axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Effect {
    /// Drive lost per joint.
    pub drive_lost: [bool; 3],
    /// Torque limit fraction per joint (1: nominal).
    pub torque_fraction: [f64; 3],
    /// Tachometer reads zero per joint.
    pub tach_failed: [bool; 3],
    /// Encoder bias per joint, rad (motor side).
    pub encoder_bias: [f64; 3],
    /// Backlash factor.
    pub backlash: f64,
    /// Payload mass factor.
    pub payload_mass: f64,
    /// Stuck rate per axis.
    pub stuck: [Option<f64>; 3],
    /// Noise amplitude per axis.
    pub noise: [f64; 3],
    /// Command latency, s.
    pub latency: f64,
}

impl Effect {
    /// No fault.
    pub const NOMINAL: Effect = Effect {
        drive_lost: [false; 3],
        torque_fraction: [1.0; 3],
        tach_failed: [false; 3],
        encoder_bias: [0.0; 3],
        backlash: 1.0,
        payload_mass: 1.0,
        stuck: [None; 3],
        noise: [0.0; 3],
        latency: 0.0,
    };
}

impl Faults {
    /// What the active faults do together.
    pub fn effect(&self) -> Effect {
        let mut e = Effect::NOMINAL;
        for f in &self.active {
            match *f {
                Fault::DriveLost { joint } => e.drive_lost[joint] = true,
                Fault::TorqueLimit { joint, fraction } => e.torque_fraction[joint] = fraction,
                Fault::TachFailed { joint } => e.tach_failed[joint] = true,
                Fault::EncoderBias { joint, bias } => e.encoder_bias[joint] = bias,
                Fault::Backlash { factor } => e.backlash = factor,
                Fault::PayloadMass { factor } => e.payload_mass = factor,
                Fault::AxisStuck { axis, rate } => e.stuck[axis] = Some(rate),
                Fault::AxisNoise { axis, amplitude } => e.noise[axis] = amplitude,
                Fault::Latency { seconds } => e.latency = seconds,
                // The page's business: the arm is not touched.
                Fault::LimitedView { .. } => {}
            }
        }
        e
    }

    /// Adds a fault; one of the same kind on the same joint or axis is replaced.
    pub fn add(&mut self, fault: Fault) {
        self.active.retain(|f| f.slot() != fault.slot());
        self.active.push(fault);
    }

    /// Checks every fault (for a restored snapshot).
    pub fn validate(&self) -> Result<(), String> {
        self.active.iter().try_for_each(Fault::validate)
    }
}

/// An even pseudo-random number in `[-1, 1]` from a sample index and an axis (SplitMix64):
/// the hand-controller noise, the same bits on every target.
pub fn noise(sample: u64, axis: usize) -> f64 {
    let mut z = sample.wrapping_mul(3).wrapping_add(axis as u64).wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
}
