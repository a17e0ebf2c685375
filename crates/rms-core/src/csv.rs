//! The telemetry as CSV, the format of `rmsim run` and of the UI's export.
//!
//! One table, [`COLUMNS`], says each column's name, unit and where its number comes from;
//! the header ([`HEADER`]), a row ([`row`]), the numbers of a row ([`values`]) and the
//! bindings' columns (Python's arrays, JavaScript's `Float64Array`s and their TypeScript
//! type) are all made from it. The first columns are fixed:
//! `t,theta,x,y,theta_dot,x_dot,y_dot,theta_ref,x_ref,y_ref,ql1,ql2,ql3,qld1,qld2,qld3,qmdn1,qmdn2,qmdn3,tau1,tau2,tau3`
//! (`*_ref`: the commanded pose of the integrated desired trajectory; `qmdn`: motor rates
//! divided by N; `tau`: applied motor torques). More columns follow. Numbers are written
//! in the shortest form that reads back to the same bits.

use crate::sim::Simulation;
use crate::sim::telemetry::Telemetry;
use std::fmt::Write;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// One column of the CSV.
#[derive(Debug, Clone, Copy)]
pub struct Column {
    /// The header's name, e.g. `qld2`.
    pub name: &'static str,
    /// The unit of its numbers (`1` for a flag, 0 or 1, and for a ratio).
    pub unit: &'static str,
    /// What it is, in a few words.
    pub what: &'static str,
    /// Its number in a sample.
    pub value: fn(&Telemetry) -> f64,
}

/// A flag as a number: 1 when set, 0 otherwise.
fn flag(b: bool) -> f64 {
    f64::from(u8::from(b))
}

/// Declares [`COLUMNS`] and [`HEADER`] from one list: `name, unit, what => value`.
macro_rules! columns {
    ($first:literal, $first_unit:literal, $first_what:literal => $first_value:expr;
     $($name:literal, $unit:literal, $what:literal => $value:expr;)*) => {
        /// Every column, in the CSV's order.
        pub const COLUMNS: [Column; 1 + [$($name),*].len()] = [
            Column { name: $first, unit: $first_unit, what: $first_what, value: $first_value },
            $(Column { name: $name, unit: $unit, what: $what, value: $value },)*
        ];
        /// The header line (without newline): the columns' names, comma-separated.
        pub const HEADER: &str = concat!($first $(, ",", $name)*);
    };
}

columns! {
    "t", "s", "simulated time" => |s| s.t;
    "theta", "rad", "end-effector angle θ" => |s| s.pose[0];
    "x", "m", "end-effector x" => |s| s.pose[1];
    "y", "m", "end-effector y" => |s| s.pose[2];
    "theta_dot", "rad/s", "end-effector rate θ̇" => |s| s.pose_rate[0];
    "x_dot", "m/s", "end-effector rate ẋ" => |s| s.pose_rate[1];
    "y_dot", "m/s", "end-effector rate ẏ" => |s| s.pose_rate[2];
    "theta_ref", "rad", "commanded θ" => |s| s.pose_ref[0];
    "x_ref", "m", "commanded x" => |s| s.pose_ref[1];
    "y_ref", "m", "commanded y" => |s| s.pose_ref[2];
    "ql1", "rad", "link angle θℓ of joint 1" => |s| s.ql[0];
    "ql2", "rad", "link angle θℓ of joint 2" => |s| s.ql[1];
    "ql3", "rad", "link angle θℓ of joint 3" => |s| s.ql[2];
    "qld1", "rad/s", "link rate θ̇ℓ of joint 1" => |s| s.qld[0];
    "qld2", "rad/s", "link rate θ̇ℓ of joint 2" => |s| s.qld[1];
    "qld3", "rad/s", "link rate θ̇ℓ of joint 3" => |s| s.qld[2];
    "qmdn1", "rad/s", "motor rate over N, θ̇m/N, of joint 1" => |s| s.qmd_over_n[0];
    "qmdn2", "rad/s", "motor rate over N, θ̇m/N, of joint 2" => |s| s.qmd_over_n[1];
    "qmdn3", "rad/s", "motor rate over N, θ̇m/N, of joint 3" => |s| s.qmd_over_n[2];
    "tau1", "N m", "applied motor torque of joint 1" => |s| s.tau[0];
    "tau2", "N m", "applied motor torque of joint 2" => |s| s.tau[1];
    "tau3", "N m", "applied motor torque of joint 3" => |s| s.tau[2];
    "theta_dot_ref", "rad/s", "commanded θ̇ after the rate limits" => |s| s.pose_rate_ref[0];
    "x_dot_ref", "m/s", "commanded ẋ after the rate limits" => |s| s.pose_rate_ref[1];
    "y_dot_ref", "m/s", "commanded ẏ after the rate limits" => |s| s.pose_rate_ref[2];
    "qm1", "rad", "motor angle θm of joint 1" => |s| s.qm[0];
    "qm2", "rad", "motor angle θm of joint 2" => |s| s.qm[1];
    "qm3", "rad", "motor angle θm of joint 3" => |s| s.qm[2];
    "qmd1", "rad/s", "motor rate θ̇m of joint 1" => |s| s.qmd[0];
    "qmd2", "rad/s", "motor rate θ̇m of joint 2" => |s| s.qmd[1];
    "qmd3", "rad/s", "motor rate θ̇m of joint 3" => |s| s.qmd[2];
    "tau_demand1", "N m", "demanded motor torque of joint 1" => |s| s.tau_demand[0];
    "tau_demand2", "N m", "demanded motor torque of joint 2" => |s| s.tau_demand[1];
    "tau_demand3", "N m", "demanded motor torque of joint 3" => |s| s.tau_demand[2];
    "delta1", "rad", "gear deflection δ = θm − N θℓ of joint 1 (motor side)" => |s| s.gear_deflection[0];
    "delta2", "rad", "gear deflection δ = θm − N θℓ of joint 2 (motor side)" => |s| s.gear_deflection[1];
    "delta3", "rad", "gear deflection δ = θm − N θℓ of joint 3 (motor side)" => |s| s.gear_deflection[2];
    "torque_sat1", "1", "torque at its limit, joint 1 (0 or 1)" => |s| flag(s.torque_saturated[0]);
    "torque_sat2", "1", "torque at its limit, joint 2 (0 or 1)" => |s| flag(s.torque_saturated[1]);
    "torque_sat3", "1", "torque at its limit, joint 3 (0 or 1)" => |s| flag(s.torque_saturated[2]);
    "cartesian_scale", "1", "Cartesian rate scale factor r ≥ 1" => |s| s.cartesian_scale;
    "joint_scale", "1", "joint rate scale factor s ≥ 1" => |s| s.joint_scale;
    "singularity", "1", "singularity measure |sin θ2| at θℓ,des" => |s| s.singularity;
    "near_singular", "1", "resolved rate damped near a singularity (0 or 1)" => |s| flag(s.near_singular);
    "energy", "J", "total mechanical energy" => |s| s.energy;
    "governor_scale", "1", "command governor's scale σ on the commanded rates (1 when off)" => |s| s.governor_scale;
    "ql_est1", "rad", "link angle the controller read, joint 1 (the observer's estimate where observed)" => |s| s.ql_est[0];
    "ql_est2", "rad", "link angle the controller read, joint 2 (the observer's estimate where observed)" => |s| s.ql_est[1];
    "ql_est3", "rad", "link angle the controller read, joint 3 (the observer's estimate where observed)" => |s| s.ql_est[2];
    "qld_est1", "rad/s", "link rate the controller read, joint 1 (the observer's estimate where observed)" => |s| s.qld_est[0];
    "qld_est2", "rad/s", "link rate the controller read, joint 2 (the observer's estimate where observed)" => |s| s.qld_est[1];
    "qld_est3", "rad/s", "link rate the controller read, joint 3 (the observer's estimate where observed)" => |s| s.qld_est[2];
    "ql_est_err1", "rad", "link angle estimate error θ̂ℓ − θℓ, joint 1 (0 where measured)" => |s| s.ql_est[0] - s.ql[0];
    "ql_est_err2", "rad", "link angle estimate error θ̂ℓ − θℓ, joint 2 (0 where measured)" => |s| s.ql_est[1] - s.ql[1];
    "ql_est_err3", "rad", "link angle estimate error θ̂ℓ − θℓ, joint 3 (0 where measured)" => |s| s.ql_est[2] - s.ql[2];
    "qld_est_err1", "rad/s", "link rate estimate error θ̇̂ℓ − θ̇ℓ, joint 1 (0 where measured)" => |s| s.qld_est[0] - s.qld[0];
    "qld_est_err2", "rad/s", "link rate estimate error θ̇̂ℓ − θ̇ℓ, joint 2 (0 where measured)" => |s| s.qld_est[1] - s.qld[1];
    "qld_est_err3", "rad/s", "link rate estimate error θ̇̂ℓ − θ̇ℓ, joint 3 (0 where measured)" => |s| s.qld_est[2] - s.qld[2];
    "passivity_margin", "J", "energy supplied through the motors less the rise in mechanical energy since the start (what the plant dissipated)" => |s| s.passivity_margin;
    "supplied_energy1", "J", "energy supplied through motor 1 since the start, ∫ τ θ̇m dt" => |s| s.supplied_energy[0];
    "supplied_energy2", "J", "energy supplied through motor 2 since the start, ∫ τ θ̇m dt" => |s| s.supplied_energy[1];
    "supplied_energy3", "J", "energy supplied through motor 3 since the start, ∫ τ θ̇m dt" => |s| s.supplied_energy[2];
}

/// The columns a run's digest covers ([`crate::digest`]): the first 45, the format before
/// the governor's and the observer's columns, so that the digests of the report's runs stay what they were.
pub const DIGEST_COLUMNS: usize = 45;

/// The numbers of one sample, in the order of [`HEADER`] (flags as 0 or 1): what a row
/// of the CSV holds, for bindings that hand out arrays.
pub fn values(s: &Telemetry) -> Vec<f64> {
    COLUMNS.iter().map(|c| (c.value)(s)).collect()
}

/// One row (without newline) for a telemetry sample, in the order of [`HEADER`]: each
/// number in the shortest form that reads back to the same bits.
pub fn row(s: &Telemetry) -> String {
    row_of(s, &COLUMNS)
}

/// The row of `columns` only (the digest's [`DIGEST_COLUMNS`]).
pub fn row_of(s: &Telemetry, columns: &[Column]) -> String {
    let mut out = String::with_capacity(512);
    for (i, column) in columns.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        let _ = write!(out, "{}", (column.value)(s));
    }
    out
}

/// Whether `a` and `b` name the same file (`b` may not exist yet).
fn same_file(a: &Path, b: &Path) -> bool {
    let canonical = |p: &Path| {
        p.canonicalize().ok().or_else(|| {
            let parent = p.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
            Some(parent.canonicalize().ok()?.join(p.file_name()?))
        })
    };
    matches!((canonical(a), canonical(b)), (Some(x), Some(y)) if x == y)
}

/// `OUT.partial` beside `OUT`: where a run writes until it completes.
pub fn partial_path(out: &Path) -> PathBuf {
    let mut name = out.file_name().map(|n| n.to_os_string()).unwrap_or_default();
    name.push(".partial");
    out.with_file_name(name)
}

/// Runs `sim` to `duration` (s, simulated) into the CSV file `out`, [`HEADER`] then one
/// [`row`] per sample: the rows go to [`partial_path`]`(out)`, renamed to `out` only when
/// the run completes; a run that stops or cannot be written leaves its rows there and the
/// error names that file. `inputs` are the files the run was read from, which `out` must
/// not overwrite. What `rmsim run --csv` and Python's `python -m rmsim run` write.
pub fn write_run(sim: &mut Simulation, duration: f64, out: &Path, inputs: &[&Path]) -> Result<(), String> {
    let partial = partial_path(out);
    for input in inputs {
        if same_file(input, out) || same_file(input, &partial) {
            return Err(format!(
                "--csv {} is the input file {}: refusing to overwrite it",
                out.display(),
                input.display()
            ));
        }
    }
    let file =
        std::fs::File::create(&partial).map_err(|e| format!("cannot create {}: {e}", partial.display()))?;
    let mut w = std::io::BufWriter::new(file);
    let io = |e: std::io::Error| format!("cannot write {}: {e}", partial.display());
    writeln!(w, "{HEADER}").map_err(io)?;
    let mut written = Ok(());
    let stopped = sim.run_until(duration, |s| {
        if written.is_ok() {
            written = writeln!(w, "{}", row(s)).map_err(io);
        }
    });
    let flushed = written.and_then(|()| w.flush().map_err(io));
    let kept = |e: String| format!("{e}; the rows so far are in {}", partial.display());
    flushed.map_err(kept)?;
    stopped.map_err(|e| kept(e.to_string()))?;
    std::fs::rename(&partial, out)
        .map_err(|e| format!("cannot rename {} to {}: {e}", partial.display(), out.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_is_the_columns_names_and_every_name_is_unique() {
        let names: Vec<&str> = COLUMNS.iter().map(|c| c.name).collect();
        assert_eq!(HEADER, names.join(","));
        let mut sorted = names.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), names.len());
        assert_eq!(COLUMNS.len(), 62);
        // The format `rmsim run` has always written, the governor's scale, the link states
        // the controller read with their errors, and the passivity monitor's energies.
        assert_eq!(
            HEADER,
            "t,theta,x,y,theta_dot,x_dot,y_dot,theta_ref,x_ref,y_ref,ql1,ql2,ql3,qld1,qld2,qld3,\
             qmdn1,qmdn2,qmdn3,tau1,tau2,tau3,theta_dot_ref,x_dot_ref,y_dot_ref,qm1,qm2,qm3,qmd1,qmd2,qmd3,\
             tau_demand1,tau_demand2,tau_demand3,delta1,delta2,delta3,torque_sat1,torque_sat2,torque_sat3,\
             cartesian_scale,joint_scale,singularity,near_singular,energy,governor_scale,\
             ql_est1,ql_est2,ql_est3,qld_est1,qld_est2,qld_est3,ql_est_err1,ql_est_err2,ql_est_err3,\
             qld_est_err1,qld_est_err2,qld_est_err3,passivity_margin,supplied_energy1,supplied_energy2,\
             supplied_energy3"
        );
    }

    #[test]
    fn a_row_holds_the_values_in_order() {
        let s = Telemetry {
            t: 0.25,
            pose: [1.0, 2.0, 3.0],
            energy: -4.5,
            near_singular: true,
            ..Default::default()
        };
        let row = row(&s);
        let fields: Vec<f64> = row.split(',').map(|f| f.parse().unwrap()).collect();
        assert_eq!(fields, values(&s));
        assert_eq!(&fields[..4], &[0.25, 1.0, 2.0, 3.0]);
        assert_eq!(fields[43], 1.0);
        assert_eq!(fields[44], -4.5);
    }
}
