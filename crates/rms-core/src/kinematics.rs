//! Forward kinematics and the resolved-rate Jacobian (28) of the planar arm.
//!
//! The base frame sits at the shoulder joint; the point of resolution is the end effector,
//! the tip of link 3. Poses are `p = [θ, x, y]` (rad, m, m), rates `[θ̇, ẋ, ẏ]`.

use crate::math::{sin, sin_cos};
use nalgebra::{Matrix3, Vector3};

/// Absolute link angles `φ = L θℓ` in rad: `φ1 = θ1, φ2 = θ1 + θ2, φ3 = θ1 + θ2 + θ3`.
pub fn absolute_angles(q: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(q[0], q[0] + q[1], q[0] + q[1] + q[2])
}

/// The absolute link angles of `q` (rad) with their cosines and sines (one argument
/// reduction each: `sin_cos` gives the bits of `sin` and `cos` apart).
fn absolute_trig(q: &Vector3<f64>) -> (Vector3<f64>, Vec3, Vec3) {
    let phi = absolute_angles(q);
    let cs: [(f64, f64); 3] = std::array::from_fn(|i| sin_cos(phi[i]));
    (phi, cs.map(|(_, c)| c), cs.map(|(s, _)| s))
}

/// End-effector pose `[θ, x, y]` (rad, m, m) for relative link angles `q` (rad) and
/// link lengths `l` (m).
pub fn forward(q: &Vector3<f64>, l: &[f64; 3]) -> Vector3<f64> {
    let (phi, c, s) = absolute_trig(q);
    pose_from(&phi, &c, &s, l)
}

fn pose_from(phi: &Vector3<f64>, c: &Vec3, s: &Vec3, l: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(phi[2], l[0] * c[0] + l[1] * c[1] + l[2] * c[2], l[0] * s[0] + l[1] * s[1] + l[2] * s[2])
}

/// [`forward`] and [`jacobian`] at the same relative link angles `q` (rad) for link lengths
/// `l` (m), sharing the trigonometry: the pose `[θ, x, y]` (rad, m, m) and the Jacobian
/// (rad/s, m/s per rad/s).
pub fn pose_and_jacobian(q: &Vector3<f64>, l: &[f64; 3]) -> (Vector3<f64>, Matrix3<f64>) {
    let (phi, c, s) = absolute_trig(q);
    (pose_from(&phi, &c, &s, l), jacobian_from(&c, &s, l))
}

/// Positions (m) of joint 2, joint 3 and the end effector, in the base frame.
pub fn joint_positions(q: &Vector3<f64>, l: &[f64; 3]) -> [[f64; 2]; 3] {
    let (_, c, s) = absolute_trig(q);
    let mut p = [0.0f64; 2];
    let mut out = [[0.0; 2]; 3];
    for i in 0..3 {
        p[0] += l[i] * c[i];
        p[1] += l[i] * s[i];
        out[i] = p;
    }
    out
}

/// The Jacobian (28) mapping joint rates (rad/s) to `[θ̇, ẋ, ẏ]` (rad/s, m/s, m/s).
///
/// The print has `S12 = sin(θ1 + θ2 + θ3)`; it is `sin(θ1 + θ2)` (MODEL.md sec. 6).
pub fn jacobian(q: &Vector3<f64>, l: &[f64; 3]) -> Matrix3<f64> {
    let (_, c, s) = absolute_trig(q);
    jacobian_from(&c, &s, l)
}

fn jacobian_from(c: &Vec3, s: &Vec3, l: &[f64; 3]) -> Matrix3<f64> {
    let (s3, s2, s1) = (l[2] * s[2], l[1] * s[1] + l[2] * s[2], l[0] * s[0] + l[1] * s[1] + l[2] * s[2]);
    let (c3, c2, c1) = (l[2] * c[2], l[1] * c[1] + l[2] * c[2], l[0] * c[0] + l[1] * c[1] + l[2] * c[2]);
    Matrix3::new(1.0, 1.0, 1.0, -s1, -s2, -s3, c1, c2, c3)
}

/// Time derivative of the Jacobian along the joint rates `qd` (rad/s), in 1/s and m/s per rad.
pub fn jacobian_rate(q: &Vector3<f64>, qd: &Vector3<f64>, l: &[f64; 3]) -> Matrix3<f64> {
    let (_, c, s) = absolute_trig(q);
    let phid = absolute_angles(qd);
    // d/dt(l_i cos φ_i) = -l_i sin φ_i φ̇_i, d/dt(l_i sin φ_i) = l_i cos φ_i φ̇_i.
    let dc: Vec3 = [-l[0] * s[0] * phid[0], -l[1] * s[1] * phid[1], -l[2] * s[2] * phid[2]];
    let ds: Vec3 = [l[0] * c[0] * phid[0], l[1] * c[1] * phid[1], l[2] * c[2] * phid[2]];
    let (s3, s2, s1) = (ds[2], ds[1] + ds[2], ds[0] + ds[1] + ds[2]);
    let (c3, c2, c1) = (dc[2], dc[1] + dc[2], dc[0] + dc[1] + dc[2]);
    Matrix3::new(0.0, 0.0, 0.0, -s1, -s2, -s3, c1, c2, c3)
}

type Vec3 = [f64; 3];

/// The singularity measure `|det J| / (l1 l2) = |sin θ2|`: zero with the arm straight
/// or folded on itself, one at a right elbow.
pub fn singularity_measure(q: &Vector3<f64>) -> f64 {
    sin(q[1]).abs()
}
