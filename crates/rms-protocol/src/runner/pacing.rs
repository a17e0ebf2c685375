//! Pacing: how many samples a tick steps to keep simulated time at the chosen speed of the
//! wall clock, and the batches of telemetry it sends.

use super::{MAX_BATCH, Runner};
use crate::message::Reply;
use crate::speed::Speed;

/// A paced run that falls this many wall seconds behind drops the backlog instead of
/// trying to catch up (so a slow machine runs slower, never freezes).
const MAX_LAG: f64 = 0.25;

/// Wall seconds over which the achieved speed is measured.
const SPEED_WINDOW: f64 = 1.0;

impl Runner {
    /// Steps as the speed asks for at wall time `now` (s), spending at most `budget`
    /// wall seconds measured by `clock`; returns the batch to send.
    pub fn tick(&mut self, now: f64, budget: f64, clock: &dyn Fn() -> f64) -> Reply {
        let began = clock();
        if self.running {
            let period = self.params.numerics.sample_period;
            let target = match self.speed {
                Speed::Times { multiple } => {
                    let (w0, s0) = *self.anchor.get_or_insert((now, self.sim.time()));
                    let target = s0 + (now - w0) * multiple;
                    if target - self.sim.time() > MAX_LAG * multiple.max(1.0) {
                        self.anchor = Some((now, self.sim.time()));
                        self.sim.time() + period
                    } else {
                        target
                    }
                }
                Speed::AsFastAsPossible => f64::INFINITY,
            };
            let mut stepped = 0u32;
            while self.sim.time() + 0.5 * period <= target {
                if !self.step_one() {
                    self.running = false;
                    break;
                }
                stepped += 1;
                if stepped.is_multiple_of(32) && clock() - began > budget {
                    break;
                }
            }
        }
        self.history.push_back((now, self.sim.time(), self.sim.state().sample));
        while self.history.len() > 2 && now - self.history[1].0 >= SPEED_WINDOW {
            self.history.pop_front();
        }
        self.batch()
    }

    /// The samples since the last batch (decimated to [`MAX_BATCH`]) and the status.
    pub fn batch(&mut self) -> Reply {
        let samples = self.pending.take(MAX_BATCH);
        let twin = self.twin.as_mut().map_or(Vec::new(), |t| t.pending.take(MAX_BATCH));
        Reply::Batch { samples, twin, status: Box::new(self.status()) }
    }
}
