//! One telemetry sample: what a run reports at each controller sample.

use serde::{Deserialize, Serialize};

/// One telemetry sample, taken at a controller sample: the state at `t` and the control
/// computed at `t` (held until the next sample).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Telemetry {
    /// Simulated time in s.
    pub t: f64,
    /// End-effector pose `[θ, x, y]` (rad, m, m).
    pub pose: [f64; 3],
    /// End-effector rates `[θ̇, ẋ, ẏ]` (rad/s, m/s, m/s), `J(θℓ) θ̇ℓ`.
    pub pose_rate: [f64; 3],
    /// Commanded pose, the pose of the integrated desired trajectory `θℓ,des`.
    pub pose_ref: [f64; 3],
    /// Commanded end-effector rates after the rate limits, `J(θℓ,des) θ̇ℓ,des`.
    pub pose_rate_ref: [f64; 3],
    /// Link angles `θℓ` in rad.
    pub ql: [f64; 3],
    /// Link rates `θ̇ℓ` in rad/s.
    pub qld: [f64; 3],
    /// Desired link angles `θℓ,des` in rad.
    pub ql_des: [f64; 3],
    /// Desired link rates `θ̇ℓ,des` in rad/s.
    pub qld_des: [f64; 3],
    /// Motor angles `θm` in rad.
    pub qm: [f64; 3],
    /// Motor rates `θ̇m` in rad/s.
    pub qmd: [f64; 3],
    /// Motor rates divided by the gear ratio, `θ̇m / N` in rad/s (compare with `θ̇ℓ`).
    pub qmd_over_n: [f64; 3],
    /// Desired motor angles `θm,des` in rad.
    pub qm_des: [f64; 3],
    /// Motor torque applied (after the torque limit) in N m.
    pub tau: [f64; 3],
    /// Motor torque demanded (before the torque limit) in N m.
    pub tau_demand: [f64; 3],
    /// Torque limit in force in N m (`T_F` or `T_B`); zero when the torque limit is off.
    pub tau_limit: [f64; 3],
    /// Gear deflections `δ = θm − N θℓ` in rad (the backlash band is `±Δ`).
    pub gear_deflection: [f64; 3],
    /// Spring torque `τ_G` in N m, motor side.
    pub tau_gear: [f64; 3],
    /// Held digital voltage per joint (amplifier-output volts).
    pub u_digital: [f64; 3],
    /// Torque at its limit, per joint.
    pub torque_saturated: [bool; 3],
    /// Amplifier output at `±L_A`, per joint (Full model).
    pub amplifier_saturated: [bool; 3],
    /// Tachometer stage limiter at `±L_I`, per joint (Full model).
    pub tach_limited: [bool; 3],
    /// RMS integral trim at `±L_T K_A`, per joint (Full model).
    pub trim_limited: [bool; 3],
    /// Digital output at the D/A limit, per joint (Full model).
    pub da_limited: [bool; 3],
    /// Motor at rest (held by stiction), per joint.
    pub motor_stuck: [bool; 3],
    /// Link at rest (held by stiction), per joint.
    pub link_stuck: [bool; 3],
    /// Cartesian rate scale factor `r ≥ 1`.
    pub cartesian_scale: f64,
    /// Joint rate scale factor `s ≥ 1`.
    pub joint_scale: f64,
    /// Singularity measure `|sin θ2|` at `θℓ,des`.
    pub singularity: f64,
    /// The resolved-rate inverse was damped (near singular Jacobian).
    pub near_singular: bool,
    /// Total mechanical energy (links, motors, springs) in J.
    pub energy: f64,
    /// The command governor's scale `σ ∈ [0, 1]` on the commanded rates (1 when it is off).
    pub governor_scale: f64,
    /// The link angles the controller read, rad: the observer's estimates `θ̂ℓ` where the
    /// link states are observed, else the link angles.
    pub ql_est: [f64; 3],
    /// The link rates the controller read, rad/s: the observer's `θ̇̂ℓ` or the link rates.
    pub qld_est: [f64; 3],
    /// Energy supplied through each motor since the run began, `∫ τ θ̇m dt` in J.
    pub supplied_energy: [f64; 3],
    /// The passivity monitor's margin in J: the energy supplied through the motors less the
    /// rise in mechanical energy since the run began, the energy the plant has dissipated
    /// (never falling, beyond the integrator's error, for a passive plant; [`crate::passivity`]).
    pub passivity_margin: f64,
}

/// The triples of numbers a sample's finite check covers, by name.
type Triples<'a> = [(&'static str, &'a [f64; 3]); 21];
/// Its single numbers, by name.
type Singles = [(&'static str, f64); 7];

impl Telemetry {
    /// Every number of the sample, derived ones included (energy, demanded torque, scale
    /// factors), by name, in the order of the fields: the one list of the finite checks.
    fn numbers(&self) -> (Triples<'_>, Singles) {
        (
            [
                ("end-effector pose", &self.pose),
                ("end-effector rate", &self.pose_rate),
                ("commanded pose", &self.pose_ref),
                ("commanded end-effector rate", &self.pose_rate_ref),
                ("link angle", &self.ql),
                ("link rate", &self.qld),
                ("desired link angle", &self.ql_des),
                ("desired link rate", &self.qld_des),
                ("motor angle", &self.qm),
                ("motor rate", &self.qmd),
                ("motor rate over N", &self.qmd_over_n),
                ("desired motor angle", &self.qm_des),
                ("motor torque", &self.tau),
                ("demanded motor torque", &self.tau_demand),
                ("torque limit", &self.tau_limit),
                ("gear deflection", &self.gear_deflection),
                ("spring torque", &self.tau_gear),
                ("digital voltage", &self.u_digital),
                ("link angle estimate", &self.ql_est),
                ("link rate estimate", &self.qld_est),
                ("supplied energy", &self.supplied_energy),
            ],
            [
                ("time", self.t),
                ("Cartesian rate scale factor", self.cartesian_scale),
                ("joint rate scale factor", self.joint_scale),
                ("singularity measure", self.singularity),
                ("mechanical energy", self.energy),
                ("governor scale", self.governor_scale),
                ("passivity margin", self.passivity_margin),
            ],
        )
    }

    /// The first quantity of the sample that is not finite, with its value: every number
    /// of the sample is checked, derived ones included (energy, demanded torque, scale
    /// factors), in the order of the fields. First by their sum, which a NaN or an
    /// infinity makes non-finite (opposite infinities give NaN); one by one where it is
    /// not (a sum of finite numbers that overflows then finds none).
    pub fn first_non_finite(&self) -> Option<(String, f64)> {
        let (triples, singles) = self.numbers();
        let sum = triples.iter().map(|(_, v)| v[0] + v[1] + v[2]).sum::<f64>()
            + singles.iter().map(|(_, v)| v).sum::<f64>();
        if sum.is_finite() {
            return None;
        }
        const POSE: [&str; 3] = ["θ", "x", "y"];
        for (k, (name, values)) in triples.iter().enumerate() {
            for (j, v) in values.iter().enumerate() {
                if !v.is_finite() {
                    let which = if k < 4 { POSE[j].to_string() } else { format!("joint {}", j + 1) };
                    return Some((format!("{name} of {which}"), *v));
                }
            }
        }
        singles.into_iter().find(|(_, v)| !v.is_finite()).map(|(name, v)| (name.to_string(), v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The `n`-th number of a sample in the order of [`Telemetry::numbers`].
    fn number_mut(t: &mut Telemetry, n: usize) -> &mut f64 {
        let triples: [&mut [f64; 3]; 21] = [
            &mut t.pose,
            &mut t.pose_rate,
            &mut t.pose_ref,
            &mut t.pose_rate_ref,
            &mut t.ql,
            &mut t.qld,
            &mut t.ql_des,
            &mut t.qld_des,
            &mut t.qm,
            &mut t.qmd,
            &mut t.qmd_over_n,
            &mut t.qm_des,
            &mut t.tau,
            &mut t.tau_demand,
            &mut t.tau_limit,
            &mut t.gear_deflection,
            &mut t.tau_gear,
            &mut t.u_digital,
            &mut t.ql_est,
            &mut t.qld_est,
            &mut t.supplied_energy,
        ];
        if n < 63 {
            return &mut triples.into_iter().nth(n / 3).expect("21 triples")[n % 3];
        }
        let singles: [&mut f64; 7] = [
            &mut t.t,
            &mut t.cartesian_scale,
            &mut t.joint_scale,
            &mut t.singularity,
            &mut t.energy,
            &mut t.governor_scale,
            &mut t.passivity_margin,
        ];
        singles.into_iter().nth(n - 63).expect("7 singles")
    }

    /// A non-finite number anywhere is found and named, through the sum's fast path; finite
    /// numbers whose sum overflows are not taken for one.
    #[test]
    fn a_non_finite_number_is_named_and_an_overflowing_sum_is_not_one() {
        let fine = Telemetry::default();
        assert_eq!(fine.first_non_finite(), None);
        type Case = (fn(&mut Telemetry), &'static str, f64);
        let cases: [Case; 5] = [
            (|t| t.pose[1] = f64::NAN, "end-effector pose of x", f64::NAN),
            (|t| t.qmd[2] = f64::INFINITY, "motor rate of joint 3", f64::INFINITY),
            (|t| t.supplied_energy[0] = f64::NEG_INFINITY, "supplied energy of joint 1", f64::NEG_INFINITY),
            (|t| t.energy = f64::NAN, "mechanical energy", f64::NAN),
            (|t| t.passivity_margin = f64::INFINITY, "passivity margin", f64::INFINITY),
        ];
        for (set, name, value) in cases {
            let mut t = fine;
            set(&mut t);
            let (found, v) = t.first_non_finite().expect(name);
            assert_eq!(found, name);
            assert_eq!(v.to_bits(), value.to_bits(), "{name}");
        }
        // Every number in turn, each named by the list both the sum and the search read.
        let (triples, singles) = fine.numbers();
        let names: Vec<&str> = triples
            .iter()
            .flat_map(|(name, _)| [*name; 3])
            .chain(singles.iter().map(|(name, _)| *name))
            .collect();
        assert_eq!(names.len(), 70);
        for (n, name) in names.into_iter().enumerate() {
            let mut t = fine;
            *number_mut(&mut t, n) = f64::NAN;
            let (found, _) = t.first_non_finite().unwrap_or_else(|| panic!("number {n}, {name}"));
            assert!(found.starts_with(name), "number {n}: {found} for {name}");
        }
        // Opposite infinities (their sum NaN) and large finite numbers (their sum infinite).
        let mut both = fine;
        (both.tau[0], both.tau[1]) = (f64::INFINITY, f64::NEG_INFINITY);
        assert_eq!(both.first_non_finite().map(|(n, _)| n).as_deref(), Some("motor torque of joint 1"));
        let mut large = fine;
        (large.qm, large.tau_gear, large.energy) = ([f64::MAX; 3], [f64::MAX; 3], f64::MAX);
        assert_eq!(large.first_non_finite(), None);
    }
}
