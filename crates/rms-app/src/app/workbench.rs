//! The workbench's jobs: gain sweeps and tunings on the pool of workers.

use super::SimApp;
use crate::sweep::{Spawner, SweepJob, TuneJob};
use crate::views::sweep::SweepAction;

impl SimApp {
    /// Gives the sweep a pool of `size` workers, each made by `spawn`.
    pub fn with_pool(mut self, spawn: Spawner, size: usize) -> Self {
        self.pool = Some((spawn, size.max(1)));
        self
    }

    pub(super) fn sweep_action(&mut self, action: SweepAction) {
        let now = crate::recovery::wall_clock();
        match action {
            SweepAction::Start(grid, metric) => {
                let Some((spawn, size)) = &self.pool else {
                    self.state.error("sweep: this build has no pool of workers".into());
                    return;
                };
                if let Some(j) = &mut self.sweep {
                    j.cancel(now);
                }
                match SweepJob::start(*grid, &metric, spawn, *size, now) {
                    Ok(job) => self.sweep = Some(job),
                    Err(e) => self.state.error(format!("sweep: {e}")),
                }
            }
            SweepAction::Cancel => {
                if let Some(j) = &mut self.sweep {
                    j.cancel(now);
                }
            }
            SweepAction::Load(sc, params) => self.run_scenario_with(*sc, *params),
            SweepAction::Tune(spec) => {
                let Some((spawn, _)) = &self.pool else {
                    self.state.error("tune: this build has no pool of workers".into());
                    return;
                };
                if let Some(t) = &mut self.tune {
                    t.cancel(now);
                }
                match TuneJob::start(*spec, spawn, now) {
                    Ok(t) => self.tune = Some(t),
                    Err(e) => self.state.error(format!("tune: {e}")),
                }
            }
            SweepAction::CancelTune => {
                if let Some(t) = &mut self.tune {
                    t.cancel(now);
                }
            }
            SweepAction::Error(e) => self.state.error(e),
        }
    }
}
