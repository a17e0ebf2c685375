//! What-if: when the user changes a setting (a gain, the filter, the fidelity, the torque
//! limit, …), the current case is run again from t = 0 twice, with the settings before
//! and after the change, on the same operator input: a scenario as written, a hand-flown
//! run from its recorded operator input. The live run is not disturbed: the two runs are
//! stepped here, a slice per frame, and their traces overlay the plots (before faint,
//! after dashed) beside a table of measures before → after.

use crate::history::History;
use rms_core::{Action, ControlSettings, Measurer, Measures, Scenario, Simulation, StopReason, Telemetry};
use rms_protocol::Replay;

/// Samples each run steps per frame at most (a few milliseconds natively, some more in
/// WebAssembly; the UI stays responsive).
const SLICE: u64 = 2_000;

/// Largest deviation of the pose from the commanded pose on each axis `[θ, x, y]`, peak
/// and final: the measures of a hand-flown run, which has no single commanded axis.
#[derive(Debug, Clone, Copy, Default)]
pub struct PoseDeviation {
    /// Peak `|pose − commanded|` per axis (rad, m, m).
    pub peak: [f64; 3],
    /// Final `|pose − commanded|` per axis.
    pub last: [f64; 3],
}

impl PoseDeviation {
    fn push(&mut self, s: &Telemetry) {
        for i in 0..3 {
            let d = (s.pose[i] - s.pose_ref[i]).abs();
            self.peak[i] = self.peak[i].max(d);
            self.last[i] = d;
        }
    }
}

/// One of the two re-runs.
pub struct Rerun {
    sim: Simulation,
    /// Its traces.
    pub history: History,
    measurer: Option<Measurer>,
    deviation: PoseDeviation,
    /// Why it stopped before the end, if it did.
    pub stopped: Option<StopReason>,
}

impl Rerun {
    fn new(replay: &Replay, settings: ControlSettings, scenario: Option<&Scenario>) -> Result<Self, String> {
        let mut start = replay.start.clone();
        start.state.settings = settings;
        let mut sim = Simulation::from_snapshot(start).map_err(|e| e.to_string())?;
        // The hand-controller commands only (the operator's, and the scenario's own, those
        // still to come included): the recorded settings changes are the edits compared.
        for e in &replay.events {
            if matches!(e.action, Action::Operator { .. } | Action::Scenario { .. }) {
                sim.schedule(*e).map_err(|e| e.to_string())?;
            }
        }
        let measurer = scenario.map(|sc| Measurer::new(sc, sim.params()));
        Ok(Self {
            sim,
            history: History::default(),
            measurer,
            deviation: PoseDeviation::default(),
            stopped: None,
        })
    }

    /// Steps up to `SLICE` samples towards `end` (s); whether it is done.
    fn advance(&mut self, end: f64) -> bool {
        if self.stopped.is_some() {
            return true;
        }
        let mut batch = Vec::new();
        for _ in 0..SLICE {
            if self.sim.time() > end {
                break;
            }
            match self.sim.step_sample() {
                Ok(s) => batch.push(*s),
                Err(reason) => {
                    self.stopped = Some(reason);
                    break;
                }
            }
        }
        for s in &batch {
            if let Some(m) = &mut self.measurer {
                m.push(s);
            }
            self.deviation.push(s);
        }
        self.history.extend(&batch);
        self.stopped.is_some() || self.sim.time() > end
    }

    /// The simulated time reached, s.
    pub fn time(&self) -> f64 {
        self.sim.time()
    }
}

/// The comparison: the change, the two re-runs, and how far they are.
pub struct WhatIf {
    /// The settings before and after the change.
    pub change: (ControlSettings, ControlSettings),
    /// The run with the settings before.
    pub before: Rerun,
    /// The run with the settings after.
    pub after: Rerun,
    /// Where both runs end, s.
    pub end: f64,
    /// Both have reached the end (or stopped).
    pub done: bool,
    /// The commanded axis is linear (x, y: m) rather than angular (θ, a joint: rad).
    linear: bool,
}

/// One row of the measures table: name, unit, before, after.
pub type Row = (String, &'static str, f64, f64);

impl WhatIf {
    /// The comparison of `change` on the run `replay` records; `scenario` is the case as
    /// written where the run is a scenario's (its measures then are the report's), `None`
    /// for a hand-flown run (measured against the commanded pose on all three axes).
    pub fn new(
        replay: &Replay,
        change: (ControlSettings, ControlSettings),
        scenario: Option<&Scenario>,
    ) -> Result<Self, String> {
        let end = scenario.map_or(replay.end, |sc| sc.duration.max(replay.end));
        Ok(Self {
            before: Rerun::new(replay, change.0, scenario)?,
            after: Rerun::new(replay, change.1, scenario)?,
            change,
            end,
            done: false,
            linear: scenario
                .is_some_and(|sc| matches!(sc.command.axis, rms_core::Axis::X | rms_core::Axis::Y)),
        })
    }

    /// Steps both runs by a slice; call once per frame until [`WhatIf::done`].
    pub fn advance(&mut self) {
        if !self.done {
            let a = self.before.advance(self.end);
            let b = self.after.advance(self.end);
            self.done = a && b;
        }
    }

    /// How far the runs are, in `[0, 1]`.
    pub fn progress(&self) -> f64 {
        if self.end <= 0.0 { 1.0 } else { (self.before.time().min(self.after.time()) / self.end).min(1.0) }
    }

    /// What changed, e.g. `k_p 4 → 3, torque limit on → off`.
    pub fn describe(&self) -> String {
        describe(&self.change.0, &self.change.1)
    }

    /// The measures before and after (once done).
    pub fn rows(&self) -> Vec<Row> {
        match (&self.before.measurer, &self.after.measurer) {
            (Some(a), Some(b)) => measure_rows(&a.clone().finish(), &b.clone().finish(), self.linear),
            _ => {
                let (a, b) = (self.before.deviation, self.after.deviation);
                let mut rows = Vec::new();
                for (i, (axis, unit)) in [("θ", "rad"), ("x", "m"), ("y", "m")].into_iter().enumerate() {
                    rows.push((format!("peak |{axis} − commanded|"), unit, a.peak[i], b.peak[i]));
                    rows.push((format!("final |{axis} − commanded|"), unit, a.last[i], b.last[i]));
                }
                rows
            }
        }
    }

    /// Whether the measures are the report's (a scenario) or against the commanded pose on
    /// all three axes (a hand-flown run).
    pub fn hand_flown(&self) -> bool {
        self.before.measurer.is_none()
    }
}

/// The report's measures of a scenario's two re-runs, in the commanded axis's units (m and
/// m/s for x and y, rad and rad/s for θ and the joints).
fn measure_rows(a: &Measures, b: &Measures, linear: bool) -> Vec<Row> {
    let settle = |m: &Measures| m.settling_time.unwrap_or(f64::INFINITY);
    let (unit, rate) = if linear { ("m", "m/s") } else { ("rad", "rad/s") };
    vec![
        ("peak uncommanded".into(), unit, a.peak_uncommanded, b.peak_uncommanded),
        ("final uncommanded".into(), unit, a.final_uncommanded, b.final_uncommanded),
        ("peak uncommanded rate".into(), rate, a.peak_uncommanded_rate, b.peak_uncommanded_rate),
        ("overshoot".into(), "", a.overshoot, b.overshoot),
        ("settling time".into(), "s", settle(a), settle(b)),
        ("final position error".into(), unit, a.final_position_error, b.final_position_error),
        ("peak torque demand".into(), "N m", a.peak_torque_demand, b.peak_torque_demand),
        ("time at torque limit".into(), "s", a.time_at_torque_limit, b.time_at_torque_limit),
    ]
}

/// The settings that differ, `name before → after`.
pub fn describe(a: &ControlSettings, b: &ControlSettings) -> String {
    let mut out = Vec::new();
    let mut diff = |name: &str, x: String, y: String| {
        if x != y {
            out.push(format!("{name} {x} → {y}"));
        }
    };
    diff("controller", format!("{:?}", a.controller), format!("{:?}", b.controller));
    for (name, x, y) in [
        ("K_pℓ", a.gains.kp_link, b.gains.kp_link),
        ("K_vℓ", a.gains.kv_link, b.gains.kv_link),
        ("k_p", a.gains.kp_motor, b.gains.kp_motor),
        ("k_v", a.gains.kv_motor, b.gains.kv_motor),
    ] {
        diff(name, format!("{x}"), format!("{y}"));
    }
    diff("filter", format!("{:?}", a.filter), format!("{:?}", b.filter));
    diff("fidelity", format!("{:?}", a.fidelity), format!("{:?}", b.fidelity));
    diff("torque limit", format!("{}", a.torque_limit), format!("{}", b.torque_limit));
    diff("payload", format!("{}", a.payload), format!("{}", b.payload));
    diff("link friction", format!("{:?}", a.link_friction), format!("{:?}", b.link_friction));
    diff("governor", format!("{:?}", a.governor), format!("{:?}", b.governor));
    diff("link states", format!("{:?}", a.link_states), format!("{:?}", b.link_states));
    if out.is_empty() { "no change".into() } else { out.join(", ") }
}
