//! Plot history: one ring buffer per plotted series, so that memory stays bounded and the
//! plots borrow their points instead of copying them every frame.

use egui_plot::PlotPoint;
use rms_core::Telemetry;
use std::collections::VecDeque;

/// Samples kept per series: 10 minutes at the full 8.75 ms rate.
pub const CAPACITY: usize = 68_572;

/// What a series plots.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// End-effector rate `[θ̇, ẋ, ẏ]` index.
    Rate(usize),
    /// Commanded end-effector rate.
    RateRef(usize),
    /// Actual minus commanded pose.
    Deviation(usize),
    /// Link rate of a joint.
    LinkRate(usize),
    /// Motor rate over N of a joint.
    MotorRateOverN(usize),
    /// Applied motor torque of a joint.
    Torque(usize),
    /// Gear deflection of a joint.
    Deflection(usize),
    /// End-effector pose `[θ, x, y]` index (the arm view's trail uses `x`, `y`).
    Pose(usize),
    /// The command governor's scale `σ`, 0 to 1.
    GovernorScale,
    /// The link angle the controller read minus the link's, rad (the observer's error).
    EstimateError(usize),
    /// Energy supplied through a joint's motor since the start, J.
    SuppliedEnergy(usize),
    /// The passivity monitor's margin (supplied less stored), J.
    PassivityMargin,
}

impl Quantity {
    /// Every series kept.
    pub fn all() -> Vec<Quantity> {
        let mut v = Vec::new();
        for i in 0..3 {
            v.extend([
                Quantity::Rate(i),
                Quantity::RateRef(i),
                Quantity::Deviation(i),
                Quantity::LinkRate(i),
                Quantity::MotorRateOverN(i),
                Quantity::Torque(i),
                Quantity::Deflection(i),
                Quantity::Pose(i),
                Quantity::EstimateError(i),
                Quantity::SuppliedEnergy(i),
            ]);
        }
        v.push(Quantity::GovernorScale);
        v.push(Quantity::PassivityMargin);
        v
    }

    fn value(self, s: &Telemetry) -> f64 {
        match self {
            Quantity::Rate(i) => s.pose_rate[i],
            Quantity::RateRef(i) => s.pose_rate_ref[i],
            Quantity::Deviation(i) => s.pose[i] - s.pose_ref[i],
            Quantity::LinkRate(j) => s.qld[j],
            Quantity::MotorRateOverN(j) => s.qmd_over_n[j],
            Quantity::Torque(j) => s.tau[j],
            Quantity::Deflection(j) => s.gear_deflection[j],
            Quantity::Pose(i) => s.pose[i],
            Quantity::GovernorScale => s.governor_scale,
            Quantity::EstimateError(j) => s.ql_est[j] - s.ql[j],
            Quantity::SuppliedEnergy(j) => s.supplied_energy[j],
            Quantity::PassivityMargin => s.passivity_margin,
        }
    }
}

/// The plotted history.
#[derive(Clone)]
pub struct History {
    quantities: Vec<Quantity>,
    series: Vec<VecDeque<PlotPoint>>,
    capacity: usize,
}

impl Default for History {
    fn default() -> Self {
        Self::with_capacity(CAPACITY)
    }
}

impl History {
    /// A history keeping at most `capacity` samples per series.
    pub fn with_capacity(capacity: usize) -> Self {
        let quantities = Quantity::all();
        let series = quantities.iter().map(|_| VecDeque::with_capacity(capacity.min(4096))).collect();
        Self { quantities, series, capacity }
    }

    /// Appends samples; a sample earlier than the last (a reset) clears the history first.
    pub fn extend(&mut self, samples: &[Telemetry]) {
        for s in samples {
            if self.last_time().is_some_and(|t| s.t < t) {
                self.clear();
            }
            for (q, series) in self.quantities.iter().zip(&mut self.series) {
                if series.len() == self.capacity {
                    series.pop_front();
                }
                series.push_back(PlotPoint::new(s.t, q.value(s)));
            }
        }
    }

    /// Forgets everything.
    pub fn clear(&mut self) {
        self.series.iter_mut().for_each(VecDeque::clear);
    }

    /// Samples held per series.
    pub fn len(&self) -> usize {
        self.series.first().map_or(0, VecDeque::len)
    }

    /// Whether nothing is held.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Time of the newest sample.
    pub fn last_time(&self) -> Option<f64> {
        self.series.first().and_then(|s| s.back()).map(|p| p.x)
    }

    /// Makes every series contiguous, so that [`Self::points`] can borrow them.
    pub fn prepare(&mut self) {
        self.series.iter_mut().for_each(|s| {
            s.make_contiguous();
        });
    }

    /// The end-effector path `(t, [x, y])` from time `from` on, oldest first (after
    /// [`Self::prepare`]): the arm view's trail, from the same samples as the plots.
    pub fn trail(&self, from: f64) -> Vec<(f64, [f64; 2])> {
        let (x, y) = (self.points(Quantity::Pose(1), from), self.points(Quantity::Pose(2), from));
        x.iter().zip(y).map(|(a, b)| (a.x, [a.y, b.y])).collect()
    }

    /// The points of `q` from time `from` on (after [`Self::prepare`]).
    pub fn points(&self, q: Quantity, from: f64) -> &[PlotPoint] {
        let Some(i) = self.quantities.iter().position(|x| *x == q) else { return &[] };
        let (slice, _) = self.series[i].as_slices();
        let start = slice.partition_point(|p| p.x < from);
        &slice[start..]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn history_is_a_bounded_ring_and_resets_on_time_going_back() {
        let mut h = History::with_capacity(10);
        let samples: Vec<Telemetry> =
            (0..25).map(|k| Telemetry { t: k as f64, ..Default::default() }).collect();
        h.extend(&samples);
        assert_eq!(h.len(), 10);
        h.prepare();
        assert_eq!(h.points(Quantity::Rate(0), 0.0).first().unwrap().x, 15.0);
        assert_eq!(h.points(Quantity::Rate(0), 20.0).len(), 5);
        h.extend(&[Telemetry { t: 0.0, ..Default::default() }]);
        assert_eq!(h.len(), 1);
    }
}
