//! A gain sweep in the page: the cells of a [`Grid`] handed out in chunks to a pool of
//! workers (each a [`SimLink`] to a runner of its own: Web Workers in the browser, threads
//! natively), two chunks in flight per worker so that none waits for the UI's next frame;
//! the heat map fills as the cells come. The live run is not touched.

use crate::link::SimLink;
use rms_core::Measures;
use rms_core::sweep::{Cell, Grid, MEASURE_COLUMNS, measure_value};
use rms_protocol::{Command, Reply};

/// Makes one pool worker.
pub type Spawner = Box<dyn Fn() -> Box<dyn SimLink>>;

/// Cells per chunk: a chunk of fig13 takes a pool worker a fraction of a second.
const CHUNK: usize = 8;
/// Chunks in flight per worker.
const IN_FLIGHT: usize = 2;
/// Worker failures after which a sweep gives up (a cell that kills its worker would
/// otherwise be retried for ever).
const MAX_FAILURES: usize = 4;

/// The metric name of the weighted cost ([`rms_core::sweep::cost`], as `rmsim tune`
/// minimizes it, against the scenario's own gains, no torque-limit time allowed).
pub const COST: &str = "cost";

/// The metrics a heat map can show: every section-5 measure, then the weighted cost.
pub fn metrics() -> Vec<&'static str> {
    MEASURE_COLUMNS.iter().copied().chain([COST]).collect()
}

/// A pool worker and the chunks it has been given.
struct Worker {
    link: Box<dyn SimLink>,
    chunks: Vec<Vec<u32>>,
}

/// A sweep under way or done.
pub struct SweepJob {
    /// The grid.
    pub grid: Grid,
    /// The metric the map shows (one of [`metrics`]).
    pub metric: String,
    /// The scenario's own gains' measures (the cost's reference).
    pub reference: Measures,
    /// Each cell's result, once it came.
    pub cells: Vec<Option<Cell>>,
    /// Cells not yet handed out (a failed worker's come back here).
    queue: Vec<u32>,
    workers: Vec<Worker>,
    /// Wall time the sweep started and ended, s.
    pub started: f64,
    /// See [`SweepJob::started`].
    pub finished: Option<f64>,
    /// Cancelled by the user.
    pub cancelled: bool,
    /// Pool workers the sweep started with.
    pub pool: usize,
    /// Errors from the workers.
    pub errors: Vec<String>,
    /// Workers that failed so far.
    failures: usize,
}

impl SweepJob {
    /// Starts `grid` on `workers` pool workers made by `spawn`, at wall time `now` s.
    pub fn start(
        grid: Grid,
        metric: &str,
        spawn: &Spawner,
        workers: usize,
        now: f64,
    ) -> Result<Self, String> {
        grid.validate().map_err(|e| e.to_string())?;
        if !metrics().contains(&metric) {
            return Err(format!("metric `{metric}`: one of {}", metrics().join(", ")));
        }
        let (reference, stopped) =
            rms_core::sweep::measured(&grid.params, &grid.scenario).map_err(|e| e.to_string())?;
        if let Some(reason) = stopped {
            return Err(format!("{}: the scenario's own gains stop the run: {reason}", grid.scenario.name));
        }
        let n = grid.len();
        let pool = workers.max(1);
        let workers = (0..pool).map(|_| Worker { link: spawn(), chunks: Vec::new() }).collect();
        let mut job = Self {
            grid,
            metric: metric.to_string(),
            reference,
            cells: vec![None; n],
            queue: (0..n as u32).rev().collect(),
            workers,
            started: now,
            finished: None,
            cancelled: false,
            pool,
            errors: Vec::new(),
            failures: 0,
        };
        job.hand_out();
        Ok(job)
    }

    /// Cells done.
    pub fn done(&self) -> usize {
        self.cells.iter().filter(|c| c.is_some()).count()
    }

    /// Whether every cell came (or the sweep was cancelled).
    pub fn is_over(&self) -> bool {
        self.finished.is_some()
    }

    /// Wall seconds the sweep has taken so far (or took).
    pub fn seconds(&self, now: f64) -> f64 {
        self.finished.unwrap_or(now) - self.started
    }

    /// Stops: the pool workers are dropped (a Web Worker is terminated at once).
    pub fn cancel(&mut self, now: f64) {
        if self.finished.is_none() {
            self.cancelled = true;
            self.finished = Some(now);
        }
        self.workers.clear();
        self.queue.clear();
    }

    /// The value cell `k` shows, `None` for a cell not done, stopped, or without a value
    /// (a run that never settles).
    pub fn value(&self, k: usize) -> Option<f64> {
        let c = self.cells.get(k)?.as_ref()?;
        if c.stopped.is_some() {
            return None;
        }
        if self.metric == COST {
            return Some(rms_core::sweep::cost(&c.measures, false, &self.reference, 0.0));
        }
        measure_value(&c.measures, &self.metric)
    }

    fn hand_out(&mut self) {
        let grid = &self.grid;
        for w in &mut self.workers {
            while w.chunks.len() < IN_FLIGHT && !self.queue.is_empty() {
                let take = self.queue.len().min(CHUNK);
                let chunk: Vec<u32> =
                    self.queue.split_off(self.queue.len() - take).into_iter().rev().collect();
                w.link.send(&Command::Sweep { grid: Box::new(grid.clone()), cells: chunk.clone() });
                w.chunks.push(chunk);
            }
        }
    }

    /// Takes in what the workers sent and hands out more; at wall time `now` s.
    pub fn advance(&mut self, now: f64) {
        if self.finished.is_some() {
            return;
        }
        for w in &mut self.workers {
            if let Some(failure) = w.link.failure() {
                self.failures += 1;
                if self.failures > MAX_FAILURES {
                    self.errors.push(format!(
                        "the sweep's workers failed {} times; the last: {failure}",
                        self.failures
                    ));
                    w.chunks.clear();
                    self.queue.clear();
                    continue;
                }
                self.errors.push(format!("a sweep worker failed: {failure}; its cells go to another"));
                for chunk in w.chunks.drain(..) {
                    self.queue.extend(chunk.into_iter().rev());
                }
                w.link.restart();
                continue;
            }
            for reply in w.link.poll() {
                match reply {
                    Reply::Cells { cells } => {
                        // The chunk these cells are of (replies come in order; this holds
                        // whatever the order).
                        let first = cells.first().map(|(k, _)| *k);
                        if let Some(i) = w.chunks.iter().position(|c| first.is_some_and(|k| c.contains(&k))) {
                            w.chunks.remove(i);
                        }
                        for (k, cell) in cells {
                            if let Some(slot) = self.cells.get_mut(k as usize) {
                                *slot = Some(cell);
                            }
                        }
                    }
                    Reply::Error { message } => {
                        // A chunk the worker refused will not come: the sweep ends short.
                        if !w.chunks.is_empty() {
                            w.chunks.remove(0);
                        }
                        self.errors.push(message);
                    }
                    _ => {}
                }
            }
        }
        self.hand_out();
        let pending = self.queue.is_empty() && self.workers.iter().all(|w| w.chunks.is_empty());
        if pending {
            self.finished = Some(now);
            // The pool idles until the next sweep: drop it (Web Workers are terminated).
            self.workers.clear();
        }
    }

    /// Its status now (for `rmsStatus()`).
    pub fn status(&self, now: f64) -> SweepStatus {
        SweepStatus {
            done: self.done(),
            total: self.cells.len(),
            workers: self.pool,
            over: self.is_over(),
            cancelled: self.cancelled,
            seconds: self.seconds(now),
            metric: self.metric.clone(),
            x: self.grid.x.gain.clone(),
            y: self.grid.y.gain.clone(),
            errors: self.errors.clone(),
        }
    }
}

/// A tuning under way or done, in a pool worker of its own.
pub struct TuneJob {
    link: Option<Box<dyn SimLink>>,
    /// What it tunes on.
    pub spec: rms_core::tune::Spec,
    /// Its evaluations so far, in order, as the worker sends them.
    pub progress: Vec<rms_core::tune::Step>,
    /// What it found.
    pub result: Option<rms_core::tune::Tuned>,
    /// Why it failed, if it did.
    pub error: Option<String>,
    /// Wall time it started and ended, s.
    pub started: f64,
    /// See [`TuneJob::started`].
    pub finished: Option<f64>,
}

impl TuneJob {
    /// Starts tuning `spec` in a worker made by `spawn` at wall time `now` s.
    pub fn start(spec: rms_core::tune::Spec, spawn: &Spawner, now: f64) -> Result<Self, String> {
        spec.validate().map_err(|e| e.to_string())?;
        let mut link = spawn();
        link.send(&Command::Tune { spec: Box::new(spec.clone()) });
        Ok(Self {
            link: Some(link),
            spec,
            progress: Vec::new(),
            result: None,
            error: None,
            started: now,
            finished: None,
        })
    }

    /// Takes in the worker's answer, at wall time `now` s.
    pub fn advance(&mut self, now: f64) {
        let Some(link) = &mut self.link else { return };
        if let Some(failure) = link.failure() {
            self.error = Some(format!("the tuning worker failed: {failure}"));
        }
        for reply in link.poll() {
            match reply {
                Reply::TuneStep { step } => self.progress.push(step),
                Reply::Tuned { tuned } => self.result = Some(*tuned),
                Reply::Error { message } => self.error = Some(message),
                _ => {}
            }
        }
        if self.result.is_some() || self.error.is_some() {
            self.finished = Some(now);
            self.link = None;
        }
    }

    /// Whether it is over (found, failed or cancelled).
    pub fn is_over(&self) -> bool {
        self.finished.is_some()
    }

    /// Stops the worker.
    pub fn cancel(&mut self, now: f64) {
        if self.finished.is_none() {
            self.error = Some("cancelled".into());
            self.finished = Some(now);
        }
        self.link = None;
    }

    /// The evaluations made: the result's path once it is over, those streamed so far
    /// while it runs.
    pub fn path(&self) -> &[rms_core::tune::Step] {
        self.result.as_ref().map_or(&self.progress, |t| &t.path)
    }

    /// The best evaluation so far (the first of equal costs), if any.
    pub fn best_so_far(&self) -> Option<&rms_core::tune::Step> {
        self.path().iter().fold(None, |best: Option<&rms_core::tune::Step>, s| match best {
            Some(b) if b.cost <= s.cost => Some(b),
            _ => Some(s),
        })
    }

    /// The best gains so far along the path, each where the cost improved: what the heat
    /// map draws, as it goes.
    pub fn best_path(&self) -> Vec<rms_core::Gains> {
        let mut best = f64::INFINITY;
        let mut out = vec![self.spec.start];
        for s in self.path() {
            if s.cost < best {
                best = s.cost;
                out.push(s.gains);
            }
        }
        out
    }

    /// Its status now (for `rmsStatus()`).
    pub fn status(&self, now: f64) -> TuneStatus {
        TuneStatus {
            over: self.is_over(),
            seconds: self.finished.unwrap_or(now) - self.started,
            evaluations: self.path().len(),
            start_cost: self.result.as_ref().map(|t| t.start.cost),
            best_cost: self.result.as_ref().map(|t| t.best.cost).or(self.best_so_far().map(|s| s.cost)),
            best: self.result.as_ref().map(|t| t.best.gains).or(self.best_so_far().map(|s| s.gains)),
            error: self.error.clone(),
        }
    }
}

/// A sweep's status, as `rmsStatus().sweep` has it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SweepStatus {
    /// Cells done.
    pub done: usize,
    /// Cells in all.
    pub total: usize,
    /// Pool workers it runs on.
    pub workers: usize,
    /// Whether it is over (done or cancelled).
    pub over: bool,
    /// Whether it was cancelled.
    pub cancelled: bool,
    /// Wall-clock time it has taken, s.
    pub seconds: f64,
    /// The measure the map shows.
    pub metric: String,
    /// The gain on the x axis.
    pub x: String,
    /// The gain on the y axis.
    pub y: String,
    /// The errors of cells that failed.
    pub errors: Vec<String>,
}

/// A tuning's status, as `rmsStatus().tune` has it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TuneStatus {
    /// Whether it is over.
    pub over: bool,
    /// Wall-clock time it has taken, s.
    pub seconds: f64,
    /// Cost evaluations made.
    pub evaluations: usize,
    /// The cost at the start (once it is over).
    pub start_cost: Option<f64>,
    /// The best cost found, so far while it runs.
    pub best_cost: Option<f64>,
    /// The best gains found, so far while it runs.
    pub best: Option<rms_core::Gains>,
    /// Why it failed, if it did.
    pub error: Option<String>,
}
