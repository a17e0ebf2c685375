//! The samples a runner keeps between two batches.

use super::MAX_BATCH;
use rms_core::Telemetry;

/// Samples held for the next batch at most: the buffer thins itself evenly beyond this,
/// so its memory does not grow with the samples stepped between two batches.
const PENDING_CAP: usize = 2 * MAX_BATCH;

/// Samples since the last batch, thinned evenly to at most [`PENDING_CAP`], the latest
/// always kept.
#[derive(Debug, Default)]
pub(crate) struct Pending {
    pub(crate) kept: Vec<Telemetry>,
    /// Every `stride`-th sample since the last batch is kept.
    pub(crate) stride: u64,
    pub(crate) seen: u64,
    pub(crate) latest: Option<Telemetry>,
}

impl Pending {
    pub(crate) fn push(&mut self, s: Telemetry) {
        self.stride = self.stride.max(1);
        if self.seen.is_multiple_of(self.stride) && self.kept.len() == PENDING_CAP {
            let mut i = 0;
            self.kept.retain(|_| {
                i += 1;
                i % 2 == 1
            });
            self.stride *= 2;
        }
        if self.seen.is_multiple_of(self.stride) {
            self.kept.push(s);
        }
        self.seen += 1;
        self.latest = Some(s);
    }

    pub(crate) fn clear(&mut self) {
        *self = Self::default();
    }

    /// The samples kept since the last batch, at most `max`: a uniform grid of them (every
    /// `stride`-th from the first, thinned by two until it fits), then the latest.
    pub(crate) fn take(&mut self, max: usize) -> Vec<Telemetry> {
        let mut kept = std::mem::take(&mut self.kept);
        if let (Some(k), Some(l)) = (kept.last(), self.latest)
            && k.t == l.t
        {
            kept.pop();
        }
        let latest = self.latest;
        let room = max.saturating_sub(usize::from(latest.is_some())).max(1);
        while kept.len() > room {
            let mut i = 0;
            kept.retain(|_| {
                i += 1;
                i % 2 == 1
            });
        }
        kept.extend(latest);
        self.clear();
        kept
    }
}
