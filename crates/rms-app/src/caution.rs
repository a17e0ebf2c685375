//! The caution-and-warning strip's logic, as on a real arm's display and control panel:
//! five lamps lit from each sample of telemetry, each with its threshold named, and the
//! flight's log of when each came on and for how long (the debrief lists it).

use rms_core::{Params, Telemetry};

/// A lamp of the strip.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Caution {
    /// A motor at its torque limit.
    TorqueLimit,
    /// The commanded rates scaled down by the rate limits.
    RateLimit,
    /// The end effector far from where it was commanded to be.
    Uncommanded,
    /// The arm near a singular configuration.
    Singularity,
    /// The end effector or the payload close to a keep-out zone.
    KeepOut,
}

/// Actual from commanded end-effector position that lights "uncommanded motion", m.
pub const UNCOMMANDED_M: f64 = 0.10;
/// Distance of the end effector or a payload corner from a keep-out zone that lights
/// "keep-out approach", m.
pub const KEEP_OUT_M: f64 = 1.0;

impl Caution {
    /// The five, in the strip's order.
    pub const ALL: [Caution; 5] = [
        Caution::TorqueLimit,
        Caution::RateLimit,
        Caution::Uncommanded,
        Caution::Singularity,
        Caution::KeepOut,
    ];

    /// The lamp's name, as `rmsStatus().caution` lists it.
    pub fn name(self) -> &'static str {
        match self {
            Caution::TorqueLimit => "torque limit",
            Caution::RateLimit => "rate limit",
            Caution::Uncommanded => "uncommanded motion",
            Caution::Singularity => "singularity",
            Caution::KeepOut => "keep-out approach",
        }
    }

    /// What lights it.
    pub fn threshold(self) -> String {
        match self {
            Caution::TorqueLimit => "a motor's torque at its limit (T_F or T_B)".into(),
            Caution::RateLimit => {
                "the commanded rates scaled down by the rate limits (Cartesian r > 1 or joint s > 1)".into()
            }
            Caution::Uncommanded => format!(
                "the end effector more than {:.0} cm from its commanded position",
                100.0 * UNCOMMANDED_M
            ),
            Caution::Singularity => "|sin θ2| small enough that resolved rate damps its inverse".into(),
            Caution::KeepOut => {
                format!("the end effector or a payload corner within {KEEP_OUT_M:.1} m of a keep-out zone")
            }
        }
    }

    /// Whether a warning (red) rather than a caution (amber).
    pub fn is_warning(self) -> bool {
        matches!(self, Caution::Uncommanded | Caution::KeepOut)
    }
}

/// Distance from `p` to the box `zone` (0 inside), m.
fn distance(p: [f64; 2], zone: &rms_core::zone::Zone) -> f64 {
    let dx = (zone.min[0] - p[0]).max(p[0] - zone.max[0]).max(0.0);
    let dy = (zone.min[1] - p[1]).max(p[1] - zone.max[1]).max(0.0);
    rms_core::math::hypot(dx, dy)
}

/// The lamps lit by the sample `s` of a run under `params` (loaded when `payload`), with
/// the keep-out zones of its task.
pub fn lit(s: &Telemetry, params: &Params, payload: bool, zones: &[rms_core::zone::Zone]) -> [bool; 5] {
    let uncommanded = rms_core::math::hypot(s.pose[1] - s.pose_ref[1], s.pose[2] - s.pose_ref[2]);
    let near_zone = !zones.is_empty() && {
        let pose = crate::arm_view::scene::Pose::new(params, s.ql);
        let mut points = vec![[s.pose[1], s.pose[2]]];
        if payload {
            points.extend(pose.payload_corners());
        }
        zones.iter().any(|z| points.iter().any(|p| distance(*p, z) < KEEP_OUT_M))
    };
    [
        s.torque_saturated.iter().any(|&b| b),
        s.cartesian_scale > 1.0 || s.joint_scale > 1.0,
        uncommanded > UNCOMMANDED_M,
        s.near_singular,
        near_zone,
    ]
}

/// One time a lamp was lit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lit {
    /// The lamp.
    pub caution: Caution,
    /// When it came on, s.
    pub from: f64,
    /// When it went off (the latest sample while still lit), s.
    pub to: f64,
}

/// A flight's lamps: which are lit now and every time one was.
#[derive(Debug, Clone, Default)]
pub struct CautionLog {
    /// Lit at the latest sample.
    pub now: [bool; 5],
    /// Every time a lamp was lit, in the order they came on.
    pub log: Vec<Lit>,
    /// Where in `log` each lamp lit now is.
    open: [Option<usize>; 5],
}

impl CautionLog {
    /// Takes the lamps of the sample at `t` s.
    pub fn observe(&mut self, t: f64, lit: [bool; 5]) {
        for (k, caution) in Caution::ALL.into_iter().enumerate() {
            match (lit[k], self.open[k]) {
                (true, Some(i)) => self.log[i].to = t,
                (true, None) => {
                    self.open[k] = Some(self.log.len());
                    self.log.push(Lit { caution, from: t, to: t });
                }
                (false, _) => self.open[k] = None,
            }
        }
        self.now = lit;
    }

    /// The names of the lamps lit now.
    pub fn lit_names(&self) -> Vec<&'static str> {
        Caution::ALL.into_iter().zip(self.now).filter(|(_, on)| *on).map(|(c, _)| c.name()).collect()
    }

    /// Per lamp: how many times it came on, and for how long in all, s.
    pub fn summary(&self) -> Vec<(Caution, usize, f64)> {
        Caution::ALL
            .into_iter()
            .filter_map(|c| {
                let times: Vec<&Lit> = self.log.iter().filter(|l| l.caution == c).collect();
                (!times.is_empty()).then(|| (c, times.len(), times.iter().map(|l| l.to - l.from).sum()))
            })
            .collect()
    }

    /// Forgets everything (a new run).
    pub fn clear(&mut self) {
        *self = Self::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lamp_is_logged_from_when_it_came_on_to_when_it_went_off() {
        let mut log = CautionLog::default();
        let torque = [true, false, false, false, false];
        log.observe(1.0, torque);
        log.observe(1.5, [true, true, false, false, false]);
        log.observe(2.0, [false; 5]);
        log.observe(3.0, torque);
        assert_eq!(log.lit_names(), ["torque limit"]);
        assert_eq!(log.log.len(), 3);
        assert_eq!(log.log[0], Lit { caution: Caution::TorqueLimit, from: 1.0, to: 1.5 });
        let summary = log.summary();
        assert_eq!(summary[0], (Caution::TorqueLimit, 2, 0.5));
        assert_eq!(summary[1], (Caution::RateLimit, 1, 0.0));
    }

    #[test]
    fn the_distance_to_a_zone_is_zero_inside_and_euclidean_off_a_corner() {
        let z = rms_core::zone::Zone { min: [0.0, 0.0], max: [1.0, 1.0] };
        assert_eq!(distance([0.5, 0.5], &z), 0.0);
        assert_eq!(distance([0.5, 1.5], &z), 0.5);
        assert!((distance([4.0, 5.0], &z) - 5.0).abs() < 1e-12);
    }
}
