//! A runner made again from a checkpoint, and from the commands logged after it: how a new
//! worker goes on with the run a dead one served.

use super::checkpoint::{Checkpoint, Origin};
use super::twin::{Twin, TwinCheckpoint};
use super::{MAX_RESTORE, Runner, too_many};
use crate::message::{Command, Logged, Reply};
use rms_core::Simulation;

impl Runner {
    /// The run as a new runner would need it to go on (see [`Checkpoint`]).
    pub fn checkpoint(&self) -> Checkpoint {
        Checkpoint {
            origin: self.origin.clone(),
            start: self.start.clone(),
            now: self.sim.snapshot(),
            applied: self.sim.applied_events().to_vec(),
            running: self.running,
            speed: self.speed,
            twin: self.twin.as_ref().map(|t| TwinCheckpoint { with: t.with, now: t.sim.snapshot() }),
            monitor: self.monitor.clone(),
            armed: self.armed.clone(),
        }
    }

    /// A runner at `checkpoint`, every part of it checked as a scenario or replay is.
    pub(super) fn from_checkpoint(c: &Checkpoint) -> Result<Self, String> {
        let start = Simulation::from_snapshot(c.start.clone()).map_err(|e| format!("start: {e}"))?;
        let params = start.params().clone();
        match &c.origin {
            Origin::Scenario(sc) => {
                Simulation::new(params.clone(), sc).map(|_| ()).map_err(|e| e.to_string())
            }
            Origin::Replay(r) => r.simulation().map(|_| ()).map_err(|e| e.to_string()),
            Origin::Task(t) => t.validate().map_err(|e| e.to_string()),
        }
        .map_err(|e| format!("origin: {e}"))?;
        if c.now.params != params {
            return Err("the state's parameters are not the start's".into());
        }
        let mut sim = Simulation::from_snapshot(c.now.clone()).map_err(|e| format!("now: {e}"))?;
        sim.set_applied_events(c.applied.clone()).map_err(|e| e.to_string())?;
        c.speed.validate().map_err(|e| e.to_string())?;
        let running = c.running && sim.stopped().is_none();
        let mut runner =
            Self { running, speed: c.speed, ..Self::at(params, c.origin.clone(), start.snapshot(), sim) };
        runner.restart();
        if let Some(m) = &c.monitor {
            match &c.origin {
                Origin::Task(t) if m.fits(t, &runner.params) => {}
                _ => return Err("the task monitor is not the origin task's".into()),
            }
        }
        runner.monitor = c.monitor.clone();
        for (when, fault) in &c.armed {
            when.validate().and_then(|()| fault.validate()).map_err(|e| format!("armed: {e}"))?;
        }
        runner.armed = c.armed.clone();
        if let Some(t) = &c.twin {
            if t.now.state.sample != c.now.state.sample {
                return Err("the twin's sample is not the run's".into());
            }
            runner.twin = Some(Twin::at(&t.now, t.with).map_err(|e| format!("twin: {e}"))?);
        }
        Ok(runner)
    }

    /// The run restored from `checkpoint`, the `log` applied at its samples, stepped to
    /// `until` (see [`Command::Restore`]).
    pub(super) fn restored(
        checkpoint: &Checkpoint,
        log: &[Logged],
        until: Option<u64>,
    ) -> Result<Self, String> {
        let mut r = Self::from_checkpoint(checkpoint)?;
        let mut budget = MAX_RESTORE;
        for (i, entry) in log.iter().enumerate() {
            let at = |e: String| format!("log entry {i}: {e}");
            if !entry.command.changes_run() || matches!(entry.command, Command::Restore { .. }) {
                return Err(at("only commands that change the run are logged".into()));
            }
            r.advance_to(entry.sample, &mut budget).map_err(at)?;
            if let Command::Step { samples } = entry.command {
                budget = budget.checked_sub(u64::from(samples)).ok_or_else(|| at(too_many()))?;
            }
            if let Some(Reply::Error { message }) =
                r.handle(entry.command.clone()).into_iter().find(|r| matches!(r, Reply::Error { .. }))
            {
                return Err(at(message));
            }
        }
        if let Some(until) = until {
            r.advance_to(until, &mut budget).map_err(|e| format!("until: {e}"))?;
        }
        // The UI has the samples up to here: the next batch starts after them.
        r.pending.clear();
        if let Some(t) = &mut r.twin {
            t.pending.clear();
        }
        r.anchor = None;
        r.history.clear();
        Ok(r)
    }

    /// Steps the run (paused or not) to sample `target`, or until it stops, spending at
    /// most `budget` samples.
    pub(super) fn advance_to(&mut self, target: u64, budget: &mut u64) -> Result<(), String> {
        let now = self.sim.state().sample;
        if target < now {
            return Err(format!("sample {target} is before the run's sample {now}"));
        }
        if target - now > *budget {
            return Err(too_many());
        }
        *budget -= target - now;
        while self.sim.state().sample < target {
            if !self.step_one() {
                self.running = false;
                break;
            }
        }
        Ok(())
    }
}
