//! Simulation core of a three-link planar flexible-joint arm: the simplified Space Shuttle
//! Remote Manipulator System arm of NASA-CR-188176 ("A Passivity Based Control Methodology
//! for Flexible Joint Robots with Application to a Simplified Shuttle RMS Arm").
//!
//! The arm carries a massive payload through nonlinear backlash gearboxes with stiction,
//! torque limits and rate limits; it is flown by hand-controller rate commands through
//! resolved rate under the existing RMS joint controller or the report's passivity-based
//! modified controller. Equation numbers `(n)` in the docs are the report's.
//!
//! The core knows nothing of threads, the web or pixels. The web worker, the UI, the
//! command-line tool and the tests all drive [`Simulation`]:
//!
//! ```
//! use rms_core::{Params, Scenario, Simulation};
//! let scenario = Scenario::from_json(include_str!("../../../assets/scenarios/fig13.json")).unwrap();
//! let mut sim = Simulation::new(Params::default(), &scenario).unwrap();
//! sim.run_for(1.0, |_| {}).unwrap();
//! assert!((sim.time() - 1.0).abs() < 0.01);
//! ```
//!
//! All quantities are SI; angles are in radians. A run is deterministic: the same
//! parameters and the same inputs give the same bits, natively and in WebAssembly.

pub mod command;
pub mod controller;
pub mod csv;
pub mod digest;
pub mod dynamics;
pub mod fault;
pub mod filters;
pub mod friction;
pub mod governor;
pub mod inputs;
pub mod invalid;
pub mod json;
pub mod kinematics;
pub mod linear;
pub mod math;
pub mod measures;
pub mod metrics;
pub mod observer;
pub mod params;
pub mod passivity;
pub mod plant;
pub mod range;
pub mod rate_limit;
pub mod scenario;
pub mod settings;
pub mod sim;
pub mod spring;
pub mod sweep;
pub mod tune;
pub mod zone;

pub use command::{CommandMode, OperatorCommand, Profile};
pub use controller::gains::{GainSet, Gains};
pub use fault::Fault;
pub use governor::Governor;
pub use invalid::{Invalid, JsonError};
pub use metrics::{Measurer, Measures, measure};
pub use observer::gains::LinkStates;
pub use params::{ParamError, Params, Scheme};
pub use range::{OutOfRange, Range};
pub use scenario::{Axis, Scenario};
pub use settings::{ControlSettings, ControllerKind, Fidelity, LinkFriction, TachFilterKind};
pub use sim::{Action, Event, SimError, SimState, Simulation, Snapshot, StopReason, Telemetry};
