//! The simulation: where the command path, the digital controller and the plant meet.
//!
//! One controller sample (8.75 ms by default):
//! 1. events due now are applied (the scenario's and the operator's hand-controller
//!    commands, settings, faults);
//! 2. command path: (operator target, t) => shaped rates => the governor's scale `σ`
//!    ([`crate::governor`], 1 when it is off) => rate limits and resolved rate at `θℓ,des`
//!    => `θ̇ℓ,des`, and `θ̈ℓ,des` as the derivative of that chain with the target held
//!    (zero for a held step, the slope on a ramp and on the governor's rise);
//! 3. controller: (sensors, desired, loop state) => held voltage;
//! 4. plant: sub-stepped integration over the sample with the voltage held;
//! 5. `θℓ,des += T θ̇ℓ,des`; the state is checked for non-finite or runaway values.

pub mod error;
pub mod event;
mod linear;
pub mod state;
pub mod telemetry;

pub use error::{BadEvent, BadSnapshot, SimError, StopReason};
pub use event::{Action, Event};
pub use state::{SimState, Snapshot};
pub use telemetry::Telemetry;

use crate::command::{CommandMode, CommandShaper, OperatorCommand};
use crate::controller::{self, ControlOutput, Desired, LoopState, Sensors};
use crate::dynamics::ArmInertia;
use crate::fault::{Effect, Fault, Faults};
use crate::filters::TachFilter;
use crate::governor::{Governor, GovernorState};
use crate::invalid::Invalid;
use crate::kinematics::forward;
use crate::math::flush_negligible;
use crate::observer::{LinkStates, ObserverState};
use crate::params::Params;
use crate::params::Scheme;
use crate::plant::{PlantContext, PlantState, ServoOutputs};
use crate::rate_limit::{ResolvedRate, resolve};
use crate::scenario::Scenario;
use crate::settings::ControlSettings;
use nalgebra::Vector3;

/// The commanded rates of a sample and of the next one (before the rate limits), as the
/// hand controller's mode has them, and the governor's scale.
#[derive(Debug, Clone, Copy)]
struct Commanded {
    now: Vector3<f64>,
    next: Vector3<f64>,
    scale: f64,
    /// How long the operator's command has been let through saturated after this sample
    /// (s): the governor's [`GovernorState::saturated_for`].
    saturated_for: f64,
}

/// Quantities derived from parameters and settings, rebuilt whenever those change, and the
/// memos of pure functions of them (the exponential scheme's step functions, a rate
/// resolution, an energy): each memo is keyed by the bits of its other inputs, and what it
/// takes from the parameters, the settings or the faults holds because every change of those
/// that a memo reads rebuilds this (a settings change, a fault, faults cleared; a restore
/// makes a new simulation).
#[derive(Debug, Clone)]
struct Derived {
    /// The parameters as the controller knows them ([`Params::controller_view`]).
    controller_params: Params,
    /// The controller's model of the arm.
    inertia: ArmInertia,
    filter: TachFilter,
    /// The plant's parameters: the nominal ones changed by the faults in force (backlash,
    /// payload mass).
    plant_params: Params,
    /// The plant's arm inertia.
    plant_inertia: ArmInertia,
    /// What the faults do.
    faults: Effect,
    /// The controller's model's motor rate one sample after a unit torque step
    /// ([`crate::observer::motor_response`]), rad/s per N m.
    motor_response: f64,
    /// The exponential scheme's step functions computed so far for the plant.
    phi: crate::plant::PhiCache,
    /// Those for the observer's model (the controller's parameters).
    observer_phi: crate::plant::PhiCache,
    /// The last sample's resolution of its next sample's command (a pure function of what
    /// its key holds): the next sample's own, bit for bit, where its command and
    /// desired angles are those.
    next_resolved: Option<Resolved>,
    /// The mechanical energy at the end of the last sample and the state it is of (the
    /// next sample's start, whose telemetry then takes it instead of computing it again).
    energy: Option<Energy>,
}

/// A value of a pure function and the bits of the inputs it was of (those not in a
/// [`Derived`], which comes afresh with the rest).
#[derive(Debug, Clone, Copy)]
struct Memo<K, V> {
    key: K,
    value: V,
}

impl<K: PartialEq, V: Copy> Memo<K, V> {
    /// The value, where it is of `key`.
    fn get(&self, key: &K) -> Option<V> {
        (self.key == *key).then_some(self.value)
    }
}

/// The mechanical energy (J) of a plant state, keyed by its angles and rates: on them alone
/// it depends with the plant's parameters.
type Energy = Memo<[u64; 12], f64>;

fn energy_key(p: &PlantState) -> [u64; 12] {
    std::array::from_fn(|i| [&p.ql, &p.qld, &p.qm, &p.qmd][i / 3][i % 3].to_bits())
}

/// A rate resolution, keyed by the command's mode and rates and the desired angles (the rate
/// limits and the rest are the parameters' and the settings').
type Resolved = Memo<(CommandMode, [u64; 3], [u64; 3]), ResolvedRate>;

fn resolve_key(
    mode: CommandMode,
    rates: &Vector3<f64>,
    q: &Vector3<f64>,
) -> (CommandMode, [u64; 3], [u64; 3]) {
    (mode, rates.map(f64::to_bits).into(), q.map(f64::to_bits).into())
}

impl Derived {
    fn new(params: &Params, settings: &ControlSettings, faults: &Faults) -> Self {
        let effect = faults.effect();
        let mut plant_params = params.clone();
        plant_params.servo.backlash *= effect.backlash;
        // The same payload, denser: its mass and its inertia scale together.
        plant_params.payload.mass *= effect.payload_mass;
        plant_params.payload.inertia *= effect.payload_mass;
        let controller_params = params.controller_view();
        let filter = TachFilter::new(settings.filter, &params.rms, &params.band_pass);
        let motor_response = match settings.link_states {
            LinkStates::Observed => crate::observer::motor_response(&controller_params, &filter),
            LinkStates::Measured => f64::NAN,
        };
        Self {
            inertia: ArmInertia::new(&controller_params, settings.payload),
            controller_params,
            filter,
            motor_response,
            plant_inertia: ArmInertia::new(&plant_params, settings.payload),
            plant_params,
            faults: effect,
            phi: crate::plant::PhiCache::new(settings.filter),
            observer_phi: crate::plant::PhiCache::new(settings.filter),
            next_resolved: None,
            energy: None,
        }
    }
}

/// A running simulation of the arm.
#[derive(Debug, Clone)]
pub struct Simulation {
    params: Params,
    state: SimState,
    derived: Derived,
    latest: Telemetry,
    log: Vec<Event>,
    /// The plant steps the last sample took (its sub-steps under the fixed scheme).
    plant_steps: u32,
}

/// Most controller samples in a run (a scenario's duration over the sample period, or a
/// snapshot's sample index): 1e8 samples are 10 days at the default 8.75 ms.
pub const MAX_SAMPLES: u64 = 100_000_000;

/// Relative slack when comparing an event time to a sample time, in samples.
const EVENT_SLACK: f64 = 1e-6;

impl Simulation {
    /// A simulation of `scenario` with `params`, at rest at the scenario's initial angles.
    pub fn new(params: Params, scenario: &Scenario) -> Result<Self, SimError> {
        // The scenario first: a bad model of its own is named `model.NAME`.
        scenario.validate()?;
        // A scenario's model of the plant replaces the parameters' for its run.
        let params = match &scenario.model {
            Some(model) => Params { controller: model.clone(), ..params },
            None => params,
        };
        params.validate()?;
        let samples = scenario.duration / params.numerics.sample_period;
        if samples > MAX_SAMPLES as f64 {
            return Err(SimError::TooLong {
                duration: scenario.duration,
                sample_period: params.numerics.sample_period,
            });
        }
        let settings = scenario.settings();
        let ql = Vector3::from(scenario.initial_angles);
        let plant = PlantState::at_rest(ql, Vector3::from(scenario.initial_gear_deflection), params.servo.n);
        let mut pending: Vec<Event> = scenario
            .operator_commands()
            .into_iter()
            .map(|(at, command)| Event { at, action: Action::Scenario { command } })
            .collect();
        pending.sort_by(|a, b| a.at.total_cmp(&b.at));
        let state = SimState {
            sample: 0,
            loop_state: LoopState::at_rest(plant.qm),
            plant,
            q_des: ql,
            settings,
            shaper: CommandShaper::default(),
            pending,
            stopped: None,
            faults: Faults::default(),
            last_command: 0.0,
            governor: GovernorState::default(),
            observer: None,
            passivity_margin: 0.0,
            plant_step: 0.0,
        };
        let mut state = state;
        if settings.link_states == LinkStates::Observed {
            // At rest: where an observer that ran before would be (the scenario's initial
            // deflections included; tests start it wrong on purpose).
            state.observer = Some(ObserverState::at_links(&plant, plant.qm, plant.qmd));
        }
        Self::from_parts(params, state)
    }

    /// Restores a saved run. Its parameters, settings, hand-controller command and pending
    /// events get the checks a scenario's get; its state must be finite, inside the runaway
    /// limits, and give finite telemetry.
    pub fn from_snapshot(snapshot: Snapshot) -> Result<Self, SimError> {
        snapshot.params.validate()?;
        let bad = |e: BadSnapshot| SimError::Snapshot(e);
        let invalid = |e: Invalid| bad(BadSnapshot::Input(e));
        let state = &snapshot.state;
        state.settings.validate().map_err(invalid)?;
        if state.sample > MAX_SAMPLES {
            return Err(bad(BadSnapshot::Sample(state.sample)));
        }
        if !state.plant.is_finite() {
            return Err(bad(BadSnapshot::Plant));
        }
        let l = &state.loop_state;
        let loop_finite = [l.z, l.trim, l.prev_qm, l.prev_qmd_des, state.q_des]
            .iter()
            .all(|v| v.iter().all(|x| x.is_finite()));
        if !loop_finite {
            return Err(bad(BadSnapshot::Loop));
        }
        if state.observer.is_some_and(|o| !o.is_finite()) {
            return Err(bad(BadSnapshot::Observer));
        }
        state.faults.validate().map_err(invalid)?;
        state.governor.validate().map_err(invalid)?;
        let now = state.sample as f64 * snapshot.params.numerics.sample_period;
        crate::range::Range::new(0.0, now + 10.0, "s")
            .check("last_command", state.last_command)
            .map_err(|e| bad(BadSnapshot::LastCommand(e)))?;
        crate::range::Range::new(0.0, snapshot.params.numerics.sample_period, "s")
            .check("plant_step", state.plant_step)
            .map_err(Invalid::range("snapshot"))
            .map_err(invalid)?;
        let shaper = &state.shaper;
        shaper.command.validate().map_err(invalid)?;
        let rate = crate::range::Range::new(-OperatorCommand::MAX_RATE, OperatorCommand::MAX_RATE, "");
        for (i, r) in shaper.from.iter().enumerate() {
            rate.check(format!("shaper.from[{i}]"), *r).map_err(|e| bad(BadSnapshot::ShaperFrom(e)))?;
        }
        crate::range::Range::new(0.0, now, "s")
            .check("shaper.since", shaper.since)
            .map_err(|e| bad(BadSnapshot::ShaperSince(e)))?;
        let mut pending = state.pending.clone();
        let mut restored = snapshot.state.clone();
        restored.pending.clear();
        // The observer follows the settings, as a settings change makes it: started at the
        // links where they say observed and none is saved (a what-if's re-run changes the
        // settings of a snapshot), dropped where they say measured.
        let observed = restored.settings.link_states == LinkStates::Observed;
        if !observed {
            restored.observer = None;
        } else if restored.observer.is_none() {
            let p = &restored.plant;
            restored.observer = Some(ObserverState::at_links(p, p.qm, p.qmd));
        }
        let mut sim = Self::from_parts(snapshot.params, restored)?;
        if let Some(reason) = sim.check() {
            return Err(bad(BadSnapshot::Bounds(reason)));
        }
        if let Some((quantity, value)) = sim.latest.first_non_finite() {
            return Err(bad(BadSnapshot::NonFinite { quantity, value }));
        }
        for e in pending.drain(..) {
            sim.schedule(e).map_err(|e| bad(BadSnapshot::Pending(Box::new(e))))?;
        }
        Ok(sim)
    }

    fn from_parts(params: Params, state: SimState) -> Result<Self, SimError> {
        let derived = Derived::new(&params, &state.settings, &state.faults);
        let mut sim =
            Self { params, state, derived, latest: Telemetry::default(), log: Vec::new(), plant_steps: 0 };
        sim.latest = sim.preview();
        Ok(sim)
    }

    /// Saves the run; [`Simulation::from_snapshot`] continues it with the same bits.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot { params: self.params.clone(), state: self.state.clone() }
    }

    /// The parameter set.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The state.
    pub fn state(&self) -> &SimState {
        &self.state
    }

    /// The settings in force.
    pub fn settings(&self) -> &ControlSettings {
        &self.state.settings
    }

    /// Simulated time in s.
    pub fn time(&self) -> f64 {
        self.time_of(self.state.sample)
    }

    fn time_of(&self, sample: u64) -> f64 {
        sample as f64 * self.params.numerics.sample_period
    }

    /// Why the run stopped, if it has.
    pub fn stopped(&self) -> Option<&StopReason> {
        self.state.stopped.as_ref()
    }

    /// The latest telemetry sample: the last one stepped, or before any step the state now.
    pub fn telemetry(&self) -> &Telemetry {
        &self.latest
    }

    /// The events applied so far, with the time they took effect: with the initial
    /// snapshot, a replay of the run.
    pub fn applied_events(&self) -> &[Event] {
        &self.log
    }

    /// Gives a run restored from a snapshot taken mid-run the record of the events applied
    /// before it (a snapshot holds the state, not its history), so that its recording is
    /// the whole run's again. The events are checked: valid, finite, in time order, and
    /// none after the snapshot's time.
    pub fn set_applied_events(&mut self, events: Vec<Event>) -> Result<(), SimError> {
        let now = self.time();
        let mut last = 0.0;
        for (i, e) in events.iter().enumerate() {
            let bad = |problem: BadEvent| SimError::AppliedEvent { index: i, problem };
            if !(e.at.is_finite() && e.at >= last && e.at <= now) {
                return Err(bad(BadEvent::Time { at: e.at, last, now }));
            }
            e.action.validate().map_err(|e| bad(e.into()))?;
            last = e.at;
        }
        self.log = events;
        Ok(())
    }

    /// Schedules an event; it takes effect at the first sample at or after its time (at the
    /// next sample if that time has passed). Bad commands or settings are rejected.
    pub fn schedule(&mut self, event: Event) -> Result<(), SimError> {
        if !event.at.is_finite() {
            return Err(SimError::EventTime(event.at));
        }
        event.action.validate()?;
        let at = event.at.max(self.time());
        let pos = self.state.pending.partition_point(|e| e.at <= at);
        self.state.pending.insert(pos, Event { at, ..event });
        Ok(())
    }

    /// Sets the hand-controller command from the next sample on (or, under a command
    /// latency, that much later). The operator takes over from the scenario: its own
    /// commands due after this one takes effect are dropped.
    pub fn set_operator_command(&mut self, command: OperatorCommand) -> Result<(), SimError> {
        // Under a latency, never before a command still on its way: a command given later
        // takes effect later (a latency cleared meanwhile does not reorder them).
        let at = (self.time() + self.derived.faults.latency).max(self.state.last_command);
        self.schedule(Event { at, action: Action::Operator { command } })?;
        self.state.last_command = at;
        self.state.pending.retain(|e| !(matches!(e.action, Action::Scenario { .. }) && e.at > at));
        Ok(())
    }

    /// Drops the scenario's own commands still to come (a recording that holds the run's
    /// commands is scheduled in their place).
    pub fn cancel_scenario_commands(&mut self) {
        self.state.pending.retain(|e| !matches!(e.action, Action::Scenario { .. }));
    }

    /// Drops the faults still to come (scheduled for a later time).
    pub fn cancel_pending_faults(&mut self) {
        self.state.pending.retain(|e| !matches!(e.action, Action::Fault { .. }));
    }

    /// Starts a fault from the next sample on.
    pub fn inject(&mut self, fault: Fault) -> Result<(), SimError> {
        self.schedule(Event { at: self.time(), action: Action::Fault { fault } })
    }

    /// The faults in force.
    pub fn faults(&self) -> &Faults {
        &self.state.faults
    }

    /// Changes the settings from the next sample on.
    pub fn set_settings(&mut self, settings: ControlSettings) -> Result<(), SimError> {
        self.schedule(Event { at: self.time(), action: Action::Settings { settings } })
    }

    fn apply(&mut self, action: &Action, t: f64) {
        match action {
            Action::Operator { command } | Action::Scenario { command } => {
                if command.mode != self.state.shaper.command.mode {
                    // The profile starts from zero in a new mode; so does the governor.
                    self.state.governor = GovernorState::default();
                }
                self.state.shaper.set(*command, t);
            }
            Action::Settings { settings } => {
                let old = self.state.settings;
                self.state.settings = *settings;
                if old.filter != settings.filter {
                    // The filter states mean different things per filter: restart the new
                    // filter in steady state at the present motor rates.
                    let filter = TachFilter::new(settings.filter, &self.params.rms, &self.params.band_pass);
                    for j in 0..3 {
                        self.state.plant.filter[j] = filter.steady_state(self.state.plant.qmd[j]);
                    }
                }
                if old.link_states != settings.link_states {
                    // Switched on mid-run, the observer starts where one running since the
                    // start would be on the exact model (a quarter of the ambiguity after
                    // 5 s in every loaded scenario, tests/observer.rs): at the link states and
                    // the filter's state. The motor side alone cannot start it there in a
                    // transient: an unloaded or a quasi-static spring is off by up to δ/N and
                    // a rate off by the spring's winding, which the modified controller's
                    // link gains through the payload's inertia turn into a runaway torque
                    // (Fig. 13 at 0.1 s). Measured link states need none.
                    self.state.observer = (settings.link_states == LinkStates::Observed).then(|| {
                        let s = self.sensors();
                        ObserverState::at_links(&self.state.plant, s.qm, s.qmd)
                    });
                } else if old.filter != settings.filter && self.state.observer.is_some() {
                    // A new filter: its copy restarts in steady state at the measured rates,
                    // as the plant's does; the estimates are kept.
                    let filter = TachFilter::new(settings.filter, &self.params.rms, &self.params.band_pass);
                    let qmd = self.sensors().qmd;
                    let o = self.state.observer.as_mut().expect("checked above");
                    for j in 0..3 {
                        o.model.filter[j] = filter.steady_state(qmd[j]);
                    }
                }
                if old.controller != settings.controller {
                    // From what the controller reads (an encoder bias included).
                    let qm = self.sensors().qm;
                    self.state.loop_state = LoopState::at_rest(qm);
                    self.state.loop_state.trim = qm - self.state.q_des * self.params.servo.n;
                }
                self.derived = Derived::new(&self.params, &self.state.settings, &self.state.faults);
            }
            Action::Fault { fault } => {
                if let Fault::JointLocked { joint } = *fault {
                    // The brake stops the motor at once (its tiny kinetic energy is lost).
                    self.state.plant.qmd[joint] = 0.0;
                }
                self.state.faults.add(*fault);
                self.derived = Derived::new(&self.params, &self.state.settings, &self.state.faults);
            }
            Action::ClearFaults => {
                self.state.faults.active.clear();
                self.derived = Derived::new(&self.params, &self.state.settings, &self.state.faults);
            }
        }
    }

    fn apply_due_events(&mut self) {
        let t = self.time();
        let slack = EVENT_SLACK * self.params.numerics.sample_period;
        let due = self.state.pending.partition_point(|e| e.at <= t + slack);
        if due == 0 {
            return;
        }
        let events: Vec<Event> = self.state.pending.drain(..due).collect();
        for e in events {
            self.apply(&e.action, t);
            let action = match e.action {
                Action::Scenario { command } => Action::Operator { command },
                other => other,
            };
            self.log.push(Event { at: t, action });
        }
    }

    /// The operator's commanded rates at time `t`: the hand controller's profile, with a
    /// stuck or noisy axis where a fault has one (the noise drawn per sample).
    fn commanded(&self, t: f64) -> Vector3<f64> {
        let mut rates = self.state.shaper.rates(t);
        let f = &self.derived.faults;
        let sample = (t / self.params.numerics.sample_period).round() as u64;
        for (i, rate) in rates.iter_mut().enumerate() {
            if let Some(stuck) = f.stuck[i] {
                *rate = stuck;
            }
            if f.noise[i] > 0.0 {
                *rate += f.noise[i] * crate::fault::noise(sample, i);
            }
        }
        Vector3::from(rates)
    }

    /// The command path from desired angles `q_des` for the commanded `rates`.
    fn resolved(&self, rates: &Vector3<f64>, q_des: &Vector3<f64>) -> ResolvedRate {
        let limits = self.params.rate_limits_for(self.state.settings.payload);
        resolve(
            self.state.shaper.command.mode,
            rates,
            q_des,
            &self.params.arm.lengths,
            &limits,
            &self.params.numerics,
        )
    }

    /// The desired trajectory at the current sample for the commanded rates of this
    /// sample and the next (`θ̈ℓ,des` is the difference of their resolved rates), and the
    /// resolved rate.
    ///
    /// The resolution of this sample's command is the last sample's of its next where they
    /// are of the same command and angles; the next one's is returned for the next sample.
    fn desired(&self, command: &Commanded) -> (Desired, ResolvedRate, Resolved) {
        let period = self.params.numerics.sample_period;
        let mode = self.state.shaper.command.mode;
        let q_des = &self.state.q_des;
        let cached = self.derived.next_resolved.and_then(|r| r.get(&resolve_key(mode, &command.now, q_des)));
        let now = cached.unwrap_or_else(|| self.resolved(&command.now, q_des));
        let q_next = self.state.q_des + now.joint_rates * period;
        let next = self.resolved(&command.next, &q_next);
        let desired = Desired {
            q: self.state.q_des,
            qd: now.joint_rates,
            qdd: (next.joint_rates - now.joint_rates) / period,
        };
        (desired, now, Resolved { key: resolve_key(mode, &command.next, &q_next), value: next })
    }

    /// The commanded rates of this sample after the governor ([`crate::governor`]): the
    /// operator's where it is off or no torque limit is in force, bit for bit.
    fn governed(&self) -> Commanded {
        let t = self.time();
        let period = self.params.numerics.sample_period;
        let (r, r_next) = (self.commanded(t), self.commanded(t + period));
        let operator = Commanded { now: r, next: r_next, scale: 1.0, saturated_for: 0.0 };
        let limited =
            self.state.settings.torque_limit || self.derived.faults.torque_fraction.iter().any(|f| *f < 1.0);
        if self.state.settings.governor == Governor::Off || !limited {
            return operator;
        }
        let rate_limits = self.params.rate_limits_for(self.state.settings.payload);
        let limits = match self.state.shaper.command.mode {
            crate::command::CommandMode::Cartesian => {
                [rate_limits.theta_dot, rate_limits.x_dot, rate_limits.y_dot]
            }
            crate::command::CommandMode::Joint => [rate_limits.joint; 3],
        };
        let v = Vector3::from(self.state.governor.command);
        let g = &self.params.governor;
        let cap = crate::governor::step_cap(&v.into(), &r.into(), &limits, period, g);
        // Shrinking towards rest is capped as a change towards rest would be.
        let lo = -crate::governor::step_cap(&v.into(), &[0.0; 3], &limits, period, g);
        // The command after a step `k` (towards the operator's for `k ≥ 0`, shrunk for
        // `k < 0`), and the next sample's after the same step.
        let at = |k: f64| {
            if k == 1.0 {
                return operator;
            }
            if k < 0.0 {
                let now = v * (1.0 + k);
                return Commanded { now, next: now * (1.0 + k), ..operator };
            }
            let now = v + (r - v) * k;
            Commanded { now, next: now + (r_next - now) * k, ..operator }
        };
        let worst = |k: f64| self.demand_ratio(&at(k));
        // The operator's command where it would not saturate, or where its saturation passes
        // within the horizon from its onset; else a capped step, and the horizon is spent
        // until the operator's command is admissible again.
        let horizon = g.horizon;
        let so_far = self.state.governor.saturated_for;
        let (k, saturated_for) = if worst(1.0) <= 1.0 {
            (1.0, (so_far - period * crate::governor::RECOVERY).max(0.0))
        } else if self.saturation_passes(horizon - so_far) {
            (1.0, so_far + period)
        } else {
            (crate::governor::step(lo, cap, g.demand_fraction, worst), horizon)
        };
        let command = at(k);
        Commanded {
            scale: crate::governor::scale_of(&command.now.into(), &r.into(), &limits),
            saturated_for,
            ..command
        }
    }

    /// The worst motor torque demand over the torque-limited joints, as a fraction of each
    /// joint's limit, that `command` would give at the present state (the sample's start).
    fn demand_ratio(&self, command: &Commanded) -> f64 {
        let mut loop_state = self.state.loop_state;
        let (_, _, out, _) = self.control(&mut loop_state, command);
        let (_, servo) = self.context(out.u_digital).derivative(&self.state.plant);
        (0..3)
            .filter(|&j| servo.tau_limit[j].is_finite() && servo.tau_limit[j] > 0.0)
            .map(|j| servo.tau_demand[j].abs() / servo.tau_limit[j])
            .fold(0.0, f64::max)
    }

    /// Whether the operator's command, flown clamped, saturates for at most `remaining`
    /// seconds' worth of samples, this one included, over the next
    /// [`crate::governor::LOOKAHEAD`] horizons: a passing spike (the RMS controller's rate
    /// loop at a step's onset, which the motor follows within a few samples) rather than a
    /// lasting or recurring demand. The samples are flown on a copy with the governor off and
    /// no event pending; with nothing of the horizon remaining, no spike passes.
    fn saturation_passes(&self, remaining: f64) -> bool {
        let period = self.params.numerics.sample_period;
        let samples = |seconds: f64| (seconds / period - EVENT_SLACK).ceil().max(0.0) as u32;
        let allowed = samples(remaining);
        if allowed == 0 {
            return false;
        }
        let mut ahead = Simulation {
            params: self.params.clone(),
            state: self.state.clone(),
            derived: self.derived.clone(),
            latest: self.latest,
            log: Vec::new(),
            plant_steps: 0,
        };
        ahead.state.settings.governor = Governor::Off;
        // The operator's command as it stands: no event scheduled later (a replay schedules
        // the operator's inputs ahead, a live flight as they come; the copy must not see
        // them, or the replay would decide otherwise than the flight did).
        ahead.state.pending.clear();
        let mut saturated = 1;
        for _ in 1..samples(crate::governor::LOOKAHEAD * self.params.governor.horizon) {
            if ahead.step_sample().is_err() {
                return false;
            }
            let t = ahead.time();
            let (now, next) = (ahead.commanded(t), ahead.commanded(t + period));
            if ahead.demand_ratio(&Commanded { now, next, scale: 1.0, saturated_for: 0.0 }) > 1.0 {
                saturated += 1;
                if saturated > allowed {
                    return false;
                }
            }
        }
        true
    }

    /// What the controller reads: the state, through a biased encoder or a failed
    /// tachometer where a fault has them.
    fn sensors(&self) -> Sensors {
        self.sensors_of(&self.state.plant)
    }

    /// What the controller reads of plant state `p`.
    fn sensors_of(&self, p: &PlantState) -> Sensors {
        let f = &self.derived.faults;
        let qm = p.qm + Vector3::from(f.encoder_bias);
        let qmd = Vector3::from(std::array::from_fn(|j| if f.tach_failed[j] { 0.0 } else { p.qmd[j] }));
        Sensors { ql: p.ql, qld: p.qld, qm, qmd }
    }

    fn context(&self, u_digital: Vector3<f64>) -> PlantContext<'_> {
        PlantContext {
            params: &self.derived.plant_params,
            settings: &self.state.settings,
            inertia: &self.derived.plant_inertia,
            filter: &self.derived.filter,
            u_digital,
            faults: self.derived.faults,
            coriolis: true,
        }
    }

    /// The link-state observer's model of the plant for the held voltage `u_digital`: the
    /// controller's parameters and arm, no Coriolis or centrifugal torque, no fault known.
    fn observer_context(&self, u_digital: Vector3<f64>) -> PlantContext<'_> {
        PlantContext {
            params: &self.derived.controller_params,
            settings: &self.state.settings,
            inertia: &self.derived.inertia,
            filter: &self.derived.filter,
            u_digital,
            faults: Effect::NOMINAL,
            coriolis: false,
        }
    }

    /// What the controller reads: [`Simulation::sensors`], with the observer's link
    /// estimates where the link states are observed.
    fn controller_sensors(&self) -> Sensors {
        let mut sensors = self.sensors();
        if let Some(o) =
            self.state.observer.as_ref().filter(|_| self.state.settings.link_states == LinkStates::Observed)
        {
            sensors.ql = o.ql();
            sensors.qld = o.qld();
        }
        sensors
    }

    /// The plant steps the last sample took: its sub-steps under the fixed scheme, the
    /// error-controlled steps (an event splits one in two) under the adaptive one, the
    /// exponential steps (a step taken again as sub-steps counting those) under the
    /// exponential one; zero before the first sample.
    pub fn plant_steps(&self) -> u32 {
        self.plant_steps
    }

    /// Telemetry of the present state without stepping (for a run not yet stepped).
    fn preview(&self) -> Telemetry {
        let mut loop_state = self.state.loop_state;
        let command = self.governed();
        let (desired, resolved, out, _) = self.control(&mut loop_state, &command);
        let (_, servo) = self.context(out.u_digital).derivative(&self.state.plant);
        self.telemetry_of(&desired, &resolved, &out, &servo, command.scale)
    }

    /// The command path for `command` and the controller at the current sample, on
    /// `loop_state`.
    fn control(
        &self,
        loop_state: &mut LoopState,
        command: &Commanded,
    ) -> (Desired, ResolvedRate, ControlOutput, Resolved) {
        let (desired, resolved, next) = self.desired(command);
        let out = controller::sample(
            &self.derived.controller_params,
            &self.state.settings,
            &self.derived.inertia,
            &self.controller_sensors(),
            &desired,
            loop_state,
        );
        (desired, resolved, out, next)
    }

    /// Advances one controller sample; returns the telemetry of the sample.
    pub fn step_sample(&mut self) -> Result<&Telemetry, StopReason> {
        if let Some(reason) = &self.state.stopped {
            return Err(reason.clone());
        }
        self.apply_due_events();
        let command = self.governed();
        let mut loop_state = self.state.loop_state;
        let (desired, resolved, out, next) = self.control(&mut loop_state, &command);
        self.derived.next_resolved = Some(next);
        // Decayed filter states go to zero before they become slow subnormal numbers.
        loop_state.z = loop_state.z.map(flush_negligible);
        self.state.loop_state = loop_state;
        let n = self.params.numerics.substeps_for(self.state.settings.fidelity);
        let h = self.params.numerics.sample_period / f64::from(n);
        let mut plant = self.state.plant;
        for f in plant.filter.iter_mut().flatten() {
            *f = flush_negligible(*f);
        }
        // Taken out for the sample (the context borrows the rest of the derived quantities).
        let mut phi = std::mem::take(&mut self.derived.phi);
        let ctx = self.context(out.u_digital);
        let work_before = plant.work.sum();
        let mut step = self.state.plant_step;
        let (servo, steps) = match self.params.numerics.scheme {
            Scheme::Fixed => (ctx.integrate(&mut plant, h, n), n),
            Scheme::Adaptive => {
                ctx.integrate_adaptive(&mut plant, self.params.numerics.sample_period, &mut step)
            }
            Scheme::Exponential => {
                ctx.integrate_exponential(&mut plant, self.params.numerics.sample_period, n, &mut phi)
            }
        };
        let (work, energy_after) = (plant.work.sum() - work_before, ctx.mechanical_energy(&plant));
        self.derived.phi = phi;
        self.latest = self.telemetry_of(&desired, &resolved, &out, &servo, command.scale);
        self.derived.energy = Some(Energy { key: energy_key(&plant), value: energy_after });
        // The telemetry's energy is the sample's start's (the flushed filter stores none).
        self.state.passivity_margin += work - (energy_after - self.latest.energy);
        (self.state.plant_step, self.plant_steps) = (step, steps);
        self.state.governor.command = command.now.into();
        self.state.governor.saturated_for = command.saturated_for;
        self.state.plant = plant;
        if let Some(mut observer) = self.state.observer {
            let mut phi = std::mem::take(&mut self.derived.observer_phi);
            let ctx = self.observer_context(out.u_digital);
            crate::observer::predict(&ctx, &mut observer, self.params.numerics.scheme, n, &mut phi);
            self.derived.observer_phi = phi;
            let s = self.sensors();
            let d = &self.derived;
            let gains = &self.params.observer;
            crate::observer::correct(
                &d.controller_params,
                &self.state.settings,
                gains,
                d.motor_response,
                &s.qm,
                &s.qmd,
                &mut observer,
            );
            self.state.observer = Some(observer);
        }
        self.state.q_des += resolved.joint_rates * self.params.numerics.sample_period;
        self.state.sample += 1;
        if let Some(reason) = self.check() {
            self.state.stopped = Some(reason.clone());
            return Err(reason);
        }
        if let Some((quantity, value)) = self.latest.first_non_finite() {
            let reason = StopReason { t: self.latest.t, quantity, value, limit: None };
            self.state.stopped = Some(reason.clone());
            return Err(reason);
        }
        Ok(&self.latest)
    }

    /// Steps whole samples for `duration` seconds (rounded to the nearest sample), calling
    /// `each` with every sample's telemetry.
    pub fn run_for(&mut self, duration: f64, mut each: impl FnMut(&Telemetry)) -> Result<(), StopReason> {
        let samples = (duration / self.params.numerics.sample_period).round().max(0.0) as u64;
        for _ in 0..samples {
            each(self.step_sample()?);
        }
        Ok(())
    }

    /// Steps until the simulated time reaches `t_end` (s), calling `each` per sample.
    pub fn run_until(&mut self, t_end: f64, mut each: impl FnMut(&Telemetry)) -> Result<(), StopReason> {
        let last = (t_end / self.params.numerics.sample_period + EVENT_SLACK).floor().max(0.0) as u64;
        while self.state.sample <= last {
            each(self.step_sample()?);
        }
        Ok(())
    }

    /// A non-finite or runaway value in the state, if any.
    fn check(&self) -> Option<StopReason> {
        let t = self.time();
        let p = &self.state.plant;
        let nm = &self.params.numerics;
        let delta = p.gear_deflection(self.params.servo.n);
        let groups: [(&str, &Vector3<f64>, Option<f64>); 5] = [
            ("link angle", &p.ql, None),
            ("link rate", &p.qld, Some(nm.max_link_rate)),
            ("motor angle", &p.qm, None),
            ("motor rate", &p.qmd, Some(nm.max_motor_rate)),
            ("gear deflection", &delta, Some(nm.max_gear_deflection)),
        ];
        for (name, values, limit) in groups {
            for j in 0..3 {
                let v = values[j];
                let bad = !v.is_finite() || limit.is_some_and(|l| v.abs() > l);
                if bad {
                    let limit = if v.is_finite() { limit } else { None };
                    return Some(StopReason {
                        t,
                        quantity: format!("{name} of joint {}", j + 1),
                        value: v,
                        limit,
                    });
                }
            }
        }
        if !p.is_finite() {
            return Some(StopReason {
                t,
                quantity: "tachometer filter state".into(),
                value: f64::NAN,
                limit: None,
            });
        }
        None
    }

    fn telemetry_of(
        &self,
        desired: &Desired,
        resolved: &ResolvedRate,
        out: &ControlOutput,
        servo: &ServoOutputs,
        governor_scale: f64,
    ) -> Telemetry {
        let p = &self.state.plant;
        let l = &self.params.arm.lengths;
        let n = self.params.servo.n;
        let (pose, jac) = crate::kinematics::pose_and_jacobian(&p.ql, l);
        let arr = |v: Vector3<f64>| [v[0], v[1], v[2]];
        Telemetry {
            t: self.time(),
            pose: arr(pose),
            pose_rate: arr(jac * p.qld),
            pose_ref: arr(forward(&desired.q, l)),
            pose_rate_ref: arr(resolved.cartesian_rates),
            ql: arr(p.ql),
            qld: arr(p.qld),
            ql_des: arr(desired.q),
            qld_des: arr(desired.qd),
            qm: arr(p.qm),
            qmd: arr(p.qmd),
            qmd_over_n: arr(p.qmd / n),
            qm_des: arr(out.qm_des),
            tau: arr(servo.tau),
            tau_demand: arr(servo.tau_demand),
            tau_limit: arr(servo.tau_limit.map(|l| if l.is_finite() { l } else { 0.0 })),
            gear_deflection: arr(p.gear_deflection(n)),
            tau_gear: arr(servo.tau_gear),
            u_digital: arr(out.u_digital),
            torque_saturated: servo.torque_saturated,
            amplifier_saturated: servo.amplifier_saturated,
            tach_limited: servo.tach_limited,
            trim_limited: out.trim_limited,
            da_limited: out.da_limited,
            motor_stuck: std::array::from_fn(|j| p.qmd[j] == 0.0),
            link_stuck: std::array::from_fn(|j| p.qld[j] == 0.0),
            cartesian_scale: resolved.cartesian_scale,
            joint_scale: resolved.joint_scale,
            singularity: resolved.singularity,
            near_singular: resolved.near_singular,
            energy: self
                .derived
                .energy
                .and_then(|e| e.get(&energy_key(p)))
                .unwrap_or_else(|| self.context(out.u_digital).mechanical_energy(p)),
            governor_scale,
            ql_est: arr(self.state.observer.map_or(p.ql, |o| o.ql())),
            qld_est: arr(self.state.observer.map_or(p.qld, |o| o.qld())),
            supplied_energy: arr(p.work),
            passivity_margin: self.state.passivity_margin,
        }
    }
}
