//! Faults an instructor injects into a run, and training conditions: each changes the
//! plant, the sensors the controller reads, or the operator's input, from the sample it is
//! applied on (an [`crate::Action::Fault`] event, so it is part of the snapshot and the
//! replay) until the faults are cleared.
//!
//! - the plant: a joint locked (its motor held by a brake strong enough for any torque), a
//!   joint's drive lost (no motor torque), a motor's torque limit reduced,
//!   a larger gearbox backlash, a payload heavier or lighter than the controller's model
//!   (the controller keeps the nominal one);
//! - the sensors: a tachometer reading zero, an encoder reading with a bias;
//! - the input: a hand-controller axis stuck, or noisy; a command latency (as from a
//!   ground station);
//! - the view: only a camera window that follows the end effector (the page's).
//!
//! A [`Scheduled`] fault comes now, at a time, or when a [`Trigger`]'s condition is first
//! met: a task file, a link and the instructor's panel schedule them alike.

use crate::invalid::Invalid;
use crate::range::Range;
use crate::sim::telemetry::Telemetry;
use crate::zone::Zone;
use serde::{Deserialize, Serialize};

/// One fault or training condition. Joints and hand-controller axes are numbered from 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Fault {
    /// The joint is locked where it is: its motor stops and is held by a brake strong
    /// enough for any torque (the modelled brake, `T_mf + T_BR` = 0.47 N m, does not hold
    /// a driven joint against the 0.91 N m torque limit). The link stays on the gear's
    /// spring, so it still deflects by the spring's compliance and backlash.
    JointLocked {
        /// Joint, 0 to 2.
        joint: usize,
    },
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

/// One kind of fault as the instructor's panel offers it.
#[derive(Debug, Clone, Copy)]
pub struct Kind {
    /// What the panel calls it.
    pub label: &'static str,
    /// What its index is: `joint`, `axis`, or empty for none.
    pub index: &'static str,
    /// What its value is, with the unit; empty for none.
    pub value: &'static str,
    /// The fault of this kind for an index (0 to 2) and a value.
    pub make: fn(usize, f64) -> Fault,
}

/// Every kind of fault, in the order the instructor's panel lists them: a new kind of
/// [`Fault`] gets its row here.
pub const KINDS: [Kind; 11] = [
    Kind { label: "drive lost", index: "joint", value: "", make: |joint, _| Fault::DriveLost { joint } },
    Kind {
        label: "torque limit reduced",
        index: "joint",
        value: "fraction",
        make: |joint, fraction| Fault::TorqueLimit { joint, fraction },
    },
    Kind {
        label: "tachometer failed",
        index: "joint",
        value: "",
        make: |joint, _| Fault::TachFailed { joint },
    },
    Kind {
        label: "encoder bias",
        index: "joint",
        value: "bias, rad (motor)",
        make: |joint, bias| Fault::EncoderBias { joint, bias },
    },
    Kind {
        label: "larger backlash",
        index: "",
        value: "factor",
        make: |_, factor| Fault::Backlash { factor },
    },
    Kind {
        label: "payload mass (controller unaware)",
        index: "",
        value: "factor",
        make: |_, factor| Fault::PayloadMass { factor },
    },
    Kind {
        label: "hand-controller axis stuck",
        index: "axis",
        value: "rate",
        make: |axis, rate| Fault::AxisStuck { axis, rate },
    },
    Kind {
        label: "hand-controller axis noisy",
        index: "axis",
        value: "amplitude",
        make: |axis, amplitude| Fault::AxisNoise { axis, amplitude },
    },
    Kind {
        label: "command latency",
        index: "",
        value: "seconds",
        make: |_, seconds| Fault::Latency { seconds },
    },
    Kind {
        label: "limited view",
        index: "",
        value: "radius, m",
        make: |_, radius| Fault::LimitedView { radius },
    },
    Kind {
        label: "joint locked (brake holds)",
        index: "joint",
        value: "",
        make: |joint, _| Fault::JointLocked { joint },
    },
];

impl Fault {
    /// Checks the fault's numbers; the error names the field, its value, unit and range.
    pub fn validate(&self) -> Result<(), Invalid> {
        let index = |field: &'static str, value: usize| {
            if value < 3 { Ok(()) } else { Err(Invalid::Joint { what: "fault", field, value }) }
        };
        let check =
            |r: Range, name: &str, v: f64| r.check(name.to_string(), v).map_err(Invalid::range("fault"));
        match *self {
            Fault::JointLocked { joint } | Fault::DriveLost { joint } | Fault::TachFailed { joint } => {
                index("joint", joint)
            }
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
            Fault::JointLocked { joint }
            | Fault::DriveLost { joint }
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
            Fault::JointLocked { joint } => format!("joint {} locked", joint + 1),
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
    /// Joint locked (motor held) per joint.
    pub locked: [bool; 3],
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
        locked: [false; 3],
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
                Fault::JointLocked { joint } => e.locked[joint] = true,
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
    pub fn validate(&self) -> Result<(), Invalid> {
        self.active.iter().try_for_each(Fault::validate)
    }
}

/// When a scheduled fault comes: a condition on the run, first met.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Trigger {
    /// The end effector enters a box.
    EndEffectorIn {
        /// The box.
        zone: Zone,
    },
    /// A joint's link angle rises above `angle` rad.
    JointAbove {
        /// Joint, 0 to 2.
        joint: usize,
        /// Angle in rad.
        angle: f64,
    },
    /// A joint's link angle falls below `angle` rad.
    JointBelow {
        /// Joint, 0 to 2.
        joint: usize,
        /// Angle in rad.
        angle: f64,
    },
}

impl Trigger {
    /// Whether the condition holds for sample `s`.
    pub fn holds(&self, s: &Telemetry) -> bool {
        match *self {
            Trigger::EndEffectorIn { zone } => zone.contains([s.pose[1], s.pose[2]]),
            Trigger::JointAbove { joint, angle } => s.ql[joint] > angle,
            Trigger::JointBelow { joint, angle } => s.ql[joint] < angle,
        }
    }

    /// Checks the numbers: a box's corners in `[-100, 100]` m, min ≤ max; a joint 0 to 2
    /// and an angle in `[-10, 10]` rad.
    pub fn validate(&self) -> Result<(), Invalid> {
        match *self {
            Trigger::EndEffectorIn { zone } => zone.validate("zone").map_err(Invalid::range("trigger")),
            Trigger::JointAbove { joint, angle } | Trigger::JointBelow { joint, angle } => {
                if joint > 2 {
                    return Err(Invalid::Joint { what: "trigger", field: "joint", value: joint });
                }
                Range::new(-10.0, 10.0, "rad").check("angle", angle).map_err(Invalid::range("trigger"))
            }
        }
    }

    /// A short description, e.g. `when joint 2 passes above 1.4 rad`.
    pub fn label(&self) -> String {
        match *self {
            Trigger::EndEffectorIn { zone } => format!(
                "when the end effector enters x {}–{} m, y {}–{} m",
                zone.min[0], zone.max[0], zone.min[1], zone.max[1]
            ),
            Trigger::JointAbove { joint, angle } => {
                format!("when joint {} passes above {angle} rad", joint + 1)
            }
            Trigger::JointBelow { joint, angle } => {
                format!("when joint {} passes below {angle} rad", joint + 1)
            }
        }
    }
}

/// A fault to come: at a time, when a condition is first met, or (neither given) now, or
/// from the start in a link.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scheduled {
    /// When, s of simulated time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at: Option<f64>,
    /// The condition it comes on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub when: Option<Trigger>,
    /// The fault.
    pub fault: Fault,
}

impl Scheduled {
    /// Checks the fault, the trigger and the time (in `[0, limit]` s); `at` and `when`
    /// exclude each other.
    pub fn validate(&self, limit: f64) -> Result<(), Invalid> {
        self.fault.validate()?;
        match (self.at, &self.when) {
            (Some(_), Some(_)) => Err(Invalid::AtAndWhen),
            (Some(at), None) => Range::new(0.0, limit, "s").check("at", at).map_err(Invalid::range("fault")),
            (None, Some(w)) => w.validate(),
            (None, None) => Ok(()),
        }
    }

    /// A short description, e.g. `joint 2 locked when joint 2 passes above 1.4 rad`.
    pub fn label(&self) -> String {
        match (self.at, &self.when) {
            (Some(at), _) => format!("{} at {at} s", self.fault.label()),
            (None, Some(w)) => format!("{} {}", self.fault.label(), w.label()),
            (None, None) => self.fault.label(),
        }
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
