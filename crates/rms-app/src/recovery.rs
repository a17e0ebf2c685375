//! Keeps the run alive when its worker dies. The link asks the worker for a checkpoint
//! every second and logs every command the worker acknowledges with the sample at which it
//! applied it. When the worker fails (an error event, a panic it reports) or falls silent
//! (a terminated worker fires no event; a trapped WebAssembly instance may stay alive but
//! mute), a new worker is started and given the checkpoint, the log and the sample of the
//! latest telemetry received: it goes on from there with the bits of the uninterrupted
//! run. Commands that were sent but never acknowledged are sent again, so no operator
//! input is lost. A worker that keeps dying is given up on, with the reason.

use crate::link::{Crash, SimLink};
use rms_protocol::{Checkpoint, Command, Logged, Reply};
use std::collections::VecDeque;

/// Wall seconds between checkpoints.
const CHECKPOINT_EVERY: f64 = 1.0;
/// Wall seconds of silence after which a worker is taken for dead.
const SILENCE: f64 = 5.0;
/// Wall seconds a new worker has to load and answer (its WebAssembly is compiled first).
const STARTUP: f64 = 30.0;
/// The same while a command that may take long is outstanding (an export replays the
/// whole run; a restore or a long step steps many samples).
const SILENCE_BUSY: f64 = 60.0;
/// Recoveries within [`GIVE_UP_WINDOW`] after which the link gives up.
const GIVE_UP_AFTER: usize = 3;
/// Wall seconds, see [`GIVE_UP_AFTER`].
const GIVE_UP_WINDOW: f64 = 60.0;

/// One recovery: why the worker was replaced and what the new one was given.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Recovery {
    /// Why: the worker's error, its panic message, or its silence.
    pub reason: String,
    /// Simulated time of the checkpoint restored, s.
    pub checkpoint_t: f64,
    /// Commands applied again at their samples after the checkpoint.
    pub replayed: usize,
    /// Commands sent again that the dead worker never acknowledged.
    pub resent: usize,
    /// The sample the new worker stepped to (the latest the UI had received), if any.
    pub until: Option<u64>,
}

/// A [`SimLink`] that survives the death of the runner behind it.
pub struct Recovering {
    inner: Box<dyn SimLink>,
    /// The latest checkpoint.
    checkpoint: Option<Box<Checkpoint>>,
    /// The accepted commands since the checkpoint, with their samples.
    log: Vec<Logged>,
    /// The sample of the latest batch received after the last logged command.
    until: Option<u64>,
    /// Commands sent and not yet acknowledged, in order.
    unacked: VecDeque<Command>,
    /// Wall time of the latest tick, s.
    now: f64,
    /// Wall time of the latest tick before this one, if any.
    ticked: Option<f64>,
    /// Wall time of the latest word from the worker, s.
    heard: f64,
    /// Wall time of the latest checkpoint request, s.
    asked: f64,
    /// Until when a worker just started is not taken for dead, s (none: set on the first
    /// tick).
    starting_until: Option<f64>,
    recoveries: Vec<(f64, Recovery)>,
    gave_up: Option<String>,
}

impl Recovering {
    /// Wraps `inner`; asks it for a first checkpoint at once.
    pub fn new(inner: Box<dyn SimLink>) -> Self {
        let mut link = Self {
            inner,
            checkpoint: None,
            log: Vec::new(),
            until: None,
            unacked: VecDeque::new(),
            now: 0.0,
            ticked: None,
            heard: 0.0,
            asked: 0.0,
            starting_until: None,
            recoveries: Vec::new(),
            gave_up: None,
        };
        link.send(&Command::Checkpoint);
        link
    }

    /// Watches the worker at wall time `now` (s, any monotonic clock): recovers a failed or
    /// silent one, and asks for a checkpoint when one is due. Call once per frame, before
    /// [`SimLink::poll`].
    pub fn tick(&mut self, now: f64) {
        // A page in the background is not ticked: its silence is not the worker's.
        if self.ticked.is_none_or(|t| now - t > SILENCE / 2.0) {
            self.heard = now;
        }
        self.ticked = Some(now);
        self.now = now;
        if self.gave_up.is_some() {
            return;
        }
        // A worker that has not said a word yet may still be loading.
        let starting = *self.starting_until.get_or_insert(now + STARTUP);
        let silence = if self.unacked.iter().any(slow) { SILENCE_BUSY } else { SILENCE };
        if let Some(reason) = self.inner.failure() {
            self.recover(reason);
        } else if now - self.heard > silence && now > starting {
            self.recover(format!("the simulation worker did not answer for {:.0} s", now - self.heard));
        } else if now - self.asked >= CHECKPOINT_EVERY && !self.unacked.contains(&Command::Checkpoint) {
            self.send(&Command::Checkpoint);
        }
    }

    /// The recoveries so far, oldest first.
    pub fn recoveries(&self) -> impl Iterator<Item = &Recovery> {
        self.recoveries.iter().map(|(_, r)| r)
    }

    /// The latest checkpoint's simulated time, s, if one has come.
    pub fn checkpoint_time(&self) -> Option<f64> {
        self.checkpoint.as_ref().map(|c| c.time())
    }

    fn recover(&mut self, reason: String) {
        let recent = self.recoveries.iter().filter(|(at, _)| self.now - at < GIVE_UP_WINDOW).count();
        if recent >= GIVE_UP_AFTER {
            self.gave_up = Some(format!(
                "The simulation worker failed {} times within a minute; the last time: {reason}",
                recent + 1
            ));
            return;
        }
        self.inner.restart();
        self.heard = self.now;
        self.starting_until = Some(self.now + STARTUP);
        let unacked = std::mem::take(&mut self.unacked);
        let resend: Vec<Command> = unacked
            .into_iter()
            .filter(|c| !matches!(c, Command::Checkpoint | Command::Restore { .. }))
            .collect();
        let recovery = Recovery {
            reason,
            checkpoint_t: self.checkpoint_time().unwrap_or(0.0),
            replayed: self.log.len(),
            resent: resend.len(),
            until: self.until,
        };
        if let Some(checkpoint) = self.checkpoint.clone() {
            self.send(&Command::Restore { checkpoint, log: self.log.clone(), until: self.until });
        }
        // Without a checkpoint nothing was acknowledged: the new worker starts where the
        // old one did, and every command goes again.
        for c in &resend {
            self.send(c);
        }
        self.send(&Command::Checkpoint);
        self.recoveries.push((self.now, recovery));
    }

    /// Takes in the replies: acknowledgements into the log, checkpoints kept, the rest
    /// passed on.
    fn take(&mut self, replies: Vec<Reply>) -> Vec<Reply> {
        if !replies.is_empty() {
            self.heard = self.now;
            // It has started.
            self.starting_until = Some(f64::NEG_INFINITY);
        }
        let mut out = Vec::with_capacity(replies.len());
        let mut last_error = None;
        for reply in replies {
            match reply {
                Reply::Applied { sample, accepted } => {
                    let Some(command) = self.unacked.pop_front() else { continue };
                    if let Command::Restore { .. } = command {
                        if !accepted {
                            self.gave_up = Some(format!(
                                "The simulation worker failed and its run could not be restored: {}",
                                last_error.clone().unwrap_or_default()
                            ));
                        }
                    } else if accepted && command.changes_run() {
                        self.log.push(Logged { sample, command });
                        self.until = None;
                    }
                }
                Reply::Checkpoint { checkpoint } => {
                    self.checkpoint = Some(checkpoint);
                    self.log.clear();
                    self.until = None;
                }
                Reply::Batch { samples, twin, status } => {
                    self.until = Some(status.sample);
                    out.push(Reply::Batch { samples, twin, status });
                }
                Reply::Error { message } => {
                    last_error = Some(message.clone());
                    out.push(Reply::Error { message });
                }
                other => out.push(other),
            }
        }
        out
    }
}

/// Wall-clock seconds since an arbitrary start (monotonic): what the app ticks the link
/// with. Not egui's frame time, which test harnesses advance by a fixed step per frame.
pub fn wall_clock() -> f64 {
    #[cfg(target_arch = "wasm32")]
    {
        web_sys::window().and_then(|w| w.performance()).map_or(0.0, |p| p.now() / 1000.0)
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        static EPOCH: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
        EPOCH.get_or_init(std::time::Instant::now).elapsed().as_secs_f64()
    }
}

/// Whether a command may keep the worker busy for long.
fn slow(c: &Command) -> bool {
    matches!(c, Command::ExportCsv | Command::ExportReplay | Command::Restore { .. } | Command::Step { .. })
}

impl SimLink for Recovering {
    fn send(&mut self, command: &Command) {
        if self.gave_up.is_some() {
            return;
        }
        if *command == Command::Checkpoint {
            self.asked = self.now;
        }
        self.unacked.push_back(command.clone());
        self.inner.send(command);
    }

    fn poll(&mut self) -> Vec<Reply> {
        let replies = self.inner.poll();
        self.take(replies)
    }

    fn failure(&self) -> Option<String> {
        self.gave_up.clone()
    }

    /// Starts afresh (after giving up): a new worker, nothing to restore.
    fn restart(&mut self) {
        self.inner.restart();
        self.checkpoint = None;
        self.log.clear();
        self.until = None;
        self.unacked.clear();
        self.recoveries.clear();
        self.gave_up = None;
        self.heard = self.now;
        self.starting_until = Some(self.now + STARTUP);
        self.send(&Command::Checkpoint);
    }

    fn crash(&mut self, how: Crash) {
        self.inner.crash(how);
    }
}
