//! The section-5 measures by name: one table, [`MEASURES`], that says each measure's
//! name, unit, where its number comes from and the resolution below which two runs tie.
//! Sweeps, the report's claims, the UI's gain maps and the bindings all look measures up
//! here.

use crate::metrics::{Deviation, Measures};

/// One measure of a run ([`Measures`]).
#[derive(Debug, Clone, Copy)]
pub struct Measure {
    /// Its name, e.g. `peak_uncommanded` (a field of [`Measures`]).
    pub name: &'static str,
    /// The unit of its numbers; `rad or m` (and rates alike) where it follows the axis.
    pub unit: &'static str,
    /// Its number in a run's measures; `None` for a run that never settles (or, for a
    /// steady-state measure, stopped before the command's last second).
    pub value: fn(&Measures) -> Option<f64>,
    /// Differences below this are no difference when the report compares two runs, in the
    /// measure's unit.
    pub resolution: f64,
    /// For the uncommanded-motion measures, the same number of one uncommanded coordinate
    /// ([`Deviation`], in that coordinate's unit: rad for θ, m for x and y): the measure
    /// itself is the largest over the coordinates, across units for a Cartesian command.
    pub per_coordinate: Option<fn(&Deviation) -> Option<f64>>,
}

/// Every measure: first the ten a sweep writes ([`MEASURE_COLUMNS`], in its columns'
/// order), then those only the report reads.
pub const MEASURES: [Measure; 20] = [
    Measure {
        name: "peak_uncommanded",
        unit: "rad or m",
        value: |m| Some(m.peak_uncommanded),
        resolution: 1e-5,
        per_coordinate: Some(|d| Some(d.peak)),
    },
    Measure {
        name: "final_uncommanded",
        unit: "rad or m",
        value: |m| Some(m.final_uncommanded),
        resolution: 1e-5,
        per_coordinate: Some(|d| Some(d.last)),
    },
    Measure {
        name: "peak_uncommanded_rate",
        unit: "rad/s or m/s",
        value: |m| Some(m.peak_uncommanded_rate),
        resolution: 1e-6,
        per_coordinate: Some(|d| Some(d.peak_rate)),
    },
    Measure {
        name: "overshoot",
        unit: "1",
        value: |m| Some(m.overshoot),
        resolution: 1e-3,
        per_coordinate: None,
    },
    Measure {
        name: "settling_time",
        unit: "s",
        value: |m| m.settling_time,
        resolution: 0.00875,
        per_coordinate: None,
    },
    Measure {
        name: "final_rate_error",
        unit: "rad/s or m/s",
        value: |m| Some(m.final_rate_error),
        resolution: 1e-6,
        per_coordinate: None,
    },
    Measure {
        name: "final_position_error",
        unit: "rad or m",
        value: |m| Some(m.final_position_error),
        resolution: 1e-5,
        per_coordinate: None,
    },
    Measure {
        name: "peak_torque",
        unit: "N m",
        value: |m| Some(m.peak_torque),
        resolution: 1e-3,
        per_coordinate: None,
    },
    Measure {
        name: "peak_torque_demand",
        unit: "N m",
        value: |m| Some(m.peak_torque_demand),
        resolution: 1e-3,
        per_coordinate: None,
    },
    Measure {
        name: "time_at_torque_limit",
        unit: "s",
        value: |m| Some(m.time_at_torque_limit),
        resolution: 0.0,
        per_coordinate: None,
    },
    Measure {
        name: "final_uncommanded_rate",
        unit: "rad/s or m/s",
        value: |m| Some(m.final_uncommanded_rate),
        resolution: 1e-6,
        per_coordinate: Some(|d| Some(d.last_rate)),
    },
    Measure {
        name: "time_demand_above_t_f",
        unit: "s",
        value: |m| Some(m.time_demand_above_t_f),
        resolution: 0.0,
        per_coordinate: None,
    },
    Measure {
        name: "hf_theta_rate_rms",
        unit: "rad/s",
        value: |m| Some(m.hf_theta_rate_rms),
        resolution: 1e-7,
        per_coordinate: None,
    },
    Measure {
        name: "hf_theta_rms",
        unit: "rad",
        value: |m| Some(m.hf_theta_rms),
        resolution: 1e-8,
        per_coordinate: None,
    },
    Measure {
        name: "hf_theta_rate_relative",
        unit: "1",
        value: |m| Some(m.hf_theta_rate_relative),
        resolution: 1e-4,
        per_coordinate: None,
    },
    Measure {
        name: "steady_uncommanded",
        unit: "rad or m",
        value: |m| m.steady_uncommanded,
        resolution: 1e-5,
        per_coordinate: Some(|d| d.steady),
    },
    Measure {
        name: "steady_uncommanded_rate",
        unit: "rad/s or m/s",
        value: |m| m.steady_uncommanded_rate,
        resolution: 1e-6,
        per_coordinate: Some(|d| d.steady_rate),
    },
    Measure {
        name: "steady_rate_error",
        unit: "rad/s or m/s",
        value: |m| m.steady_rate_error,
        resolution: 1e-6,
        per_coordinate: None,
    },
    Measure {
        name: "commanded_rate",
        unit: "rad/s or m/s",
        value: |m| Some(m.commanded_rate.abs()),
        resolution: 1e-6,
        per_coordinate: None,
    },
    Measure {
        name: "steady_position_error",
        unit: "rad or m",
        value: |m| m.steady_position_error,
        resolution: 1e-5,
        per_coordinate: None,
    },
];

/// The measures a sweep writes, in its CSV's columns' order: the first ten of [`MEASURES`].
pub const MEASURE_COLUMNS: [&str; 10] = {
    let mut names = [""; 10];
    let mut i = 0;
    while i < names.len() {
        names[i] = MEASURES[i].name;
        i += 1;
    }
    names
};

impl Measure {
    /// The measure called `name`.
    pub fn named(name: &str) -> Option<&'static Measure> {
        MEASURES.iter().find(|m| m.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_the_sweeps_columns_keep_their_order() {
        let mut names: Vec<&str> = MEASURES.iter().map(|m| m.name).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), MEASURES.len());
        assert_eq!(
            MEASURE_COLUMNS.join(","),
            "peak_uncommanded,final_uncommanded,peak_uncommanded_rate,overshoot,settling_time,\
             final_rate_error,final_position_error,peak_torque,peak_torque_demand,time_at_torque_limit"
        );
        assert!(Measure::named("hf_theta_rms").is_some());
        assert!(Measure::named("no_such").is_none());
        let per: Vec<&str> = MEASURES.iter().filter(|m| m.per_coordinate.is_some()).map(|m| m.name).collect();
        assert_eq!(per.len(), 6, "{per:?}");
        assert!(per.iter().all(|n| n.contains("uncommanded")));
    }
}
