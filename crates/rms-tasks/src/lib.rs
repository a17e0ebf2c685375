//! Operator-training tasks (the training side of the simulator, on the core): a setup (a scenario with no command of its own: the trainee
//! flies), a goal with tolerances, keep-out zones, faults scheduled by the task, a time
//! limit and scoring. A [`Monitor`] watches a run sample by sample and keeps the score
//! sheet; the same monitor scores a flight headlessly (`rmsim task`) and, in the worker,
//! live. `docs/TRAINING.md` says how a score and a grade are computed.
//!
//! - [`spec`]: the task file ([`Task`], [`Goal`], [`Scoring`]);
//! - [`sheet`]: where a flight stands and its score sheet ([`State`], [`Sheet`]);
//! - [`grading`]: the score's deductions, the instructors' three categories marked against
//!   the reference flight, and the evaluation over attempts ([`deductions`], [`categories`]);
//! - [`monitor`]: the [`Monitor`] that scores a run sample by sample;
//! - [`flight`]: one sample of a flight ([`step_flight`]) and a flight flown again
//!   ([`trace_flight`], [`Tracer`]);
//! - [`pilot`]: the reference pilot ([`pilot()`]).

pub mod flight;
pub mod grading;
pub mod monitor;
pub mod pilot;
pub mod sheet;
pub mod spec;

pub use flight::{Sampled, Traced, Tracer, score_flight, step_flight, trace_flight};
pub use grading::{Category, Deduction, Mark, Marked, categories, deductions, evaluation};
pub use monitor::Monitor;
pub use pilot::pilot;
pub use rms_core::zone::Zone;
pub use sheet::{Sheet, State};
pub use spec::{Goal, Scoring, Task, TaskError, Weights};
