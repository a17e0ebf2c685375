//! The telemetry as CSV, the format of `rmsim run` and of the UI's export.
//!
//! The first columns are fixed:
//! `t,theta,x,y,theta_dot,x_dot,y_dot,theta_ref,x_ref,y_ref,ql1,ql2,ql3,qld1,qld2,qld3,qmdn1,qmdn2,qmdn3,tau1,tau2,tau3`
//! (`*_ref`: the commanded pose of the integrated desired trajectory; `qmdn`: motor rates
//! divided by N; `tau`: applied motor torques). More columns follow. Numbers are written
//! in the shortest form that reads back to the same bits.

use crate::sim::Telemetry;
use std::fmt::Write;

/// The header line (without newline).
pub const HEADER: &str = "t,theta,x,y,theta_dot,x_dot,y_dot,theta_ref,x_ref,y_ref,\
ql1,ql2,ql3,qld1,qld2,qld3,qmdn1,qmdn2,qmdn3,tau1,tau2,tau3,\
theta_dot_ref,x_dot_ref,y_dot_ref,qm1,qm2,qm3,qmd1,qmd2,qmd3,tau_demand1,tau_demand2,tau_demand3,\
delta1,delta2,delta3,torque_sat1,torque_sat2,torque_sat3,cartesian_scale,joint_scale,singularity,near_singular,energy";

/// The numbers of one sample, in the order of [`HEADER`] (flags as 0 or 1): what a row
/// of the CSV holds, for bindings that hand out arrays.
pub fn values(s: &Telemetry) -> Vec<f64> {
    let mut out = Vec::with_capacity(45);
    out.push(s.t);
    for group in [
        &s.pose,
        &s.pose_rate,
        &s.pose_ref,
        &s.ql,
        &s.qld,
        &s.qmd_over_n,
        &s.tau,
        &s.pose_rate_ref,
        &s.qm,
        &s.qmd,
        &s.tau_demand,
        &s.gear_deflection,
    ] {
        out.extend_from_slice(group);
    }
    out.extend(s.torque_saturated.iter().map(|b| f64::from(u8::from(*b))));
    out.extend([
        s.cartesian_scale,
        s.joint_scale,
        s.singularity,
        f64::from(u8::from(s.near_singular)),
        s.energy,
    ]);
    out
}

/// One row (without newline) for a telemetry sample, in the order of [`HEADER`]: each
/// number in the shortest form that reads back to the same bits.
pub fn row(s: &Telemetry) -> String {
    let mut out = String::with_capacity(512);
    for (i, v) in values(s).into_iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        let _ = write!(out, "{v}");
    }
    out
}
