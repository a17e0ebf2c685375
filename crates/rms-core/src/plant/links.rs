//! The links' accelerations from the arm's mass matrix, with the links held at rest by
//! stiction constrained to zero acceleration.

use super::{LinkSolve, Modes, Sign};
use crate::friction::Friction;
use nalgebra::{Matrix3, Vector3};

/// Link accelerations from `M θ̈ = drive − F` with the link modes held: sliding friction
/// of the mode's direction on the sliding links, whatever torque holds the held ones.
pub(super) fn held_links(
    m: &Matrix3<f64>,
    drive: &Vector3<f64>,
    rates: &Vector3<f64>,
    friction: &Friction,
    modes: &Modes,
) -> LinkSolve {
    let mut held = [false; 3];
    let mut f = Vector3::zeros();
    for j in 0..3 {
        match modes.joints[j].link {
            Sign::Zero => held[j] = true,
            m => f[j] = friction.level(rates[j].abs()) * m.value(),
        }
    }
    let accel = solve_constrained(m, &(drive - f), &held);
    let hold = drive - f - m * accel;
    LinkSolve { accel, held, hold, release: [Sign::Zero; 3] }
}

/// Link accelerations from `M θ̈ = drive − F`, with link friction `F`: sliding friction on
/// moving links, and on links at rest (rate exactly zero) whatever torque holds them, up to
/// the breakaway level; a link held beyond it breaks away with the breakaway torque.
pub(super) fn link_accelerations(
    m: &Matrix3<f64>,
    drive: &Vector3<f64>,
    rates: &Vector3<f64>,
    friction: &Friction,
) -> LinkSolve {
    let mut held = [false; 3];
    let mut release = [Sign::Zero; 3];
    let mut f = Vector3::zeros();
    for j in 0..3 {
        if rates[j] == 0.0 {
            held[j] = true;
        } else {
            f[j] = friction.torque(rates[j]);
        }
    }
    // Release held links one at a time, the most overloaded first, until the holding torques
    // of the rest are within the breakaway level. At most three rounds.
    for _ in 0..4 {
        let accel = solve_constrained(m, &(drive - f), &held);
        let hold = drive - f - m * accel;
        let mut worst: Option<(usize, f64)> = None;
        for j in (0..3).filter(|&j| held[j]) {
            let excess = hold[j].abs() - friction.breakaway;
            if excess > 0.0 && worst.is_none_or(|(_, e)| excess > e) {
                worst = Some((j, excess));
            }
        }
        match worst {
            None => return LinkSolve { accel, held, hold, release },
            Some((j, _)) => {
                // Breaking away, in the direction of the torque that held it.
                held[j] = false;
                release[j] = Sign::of(hold[j]);
                f[j] = friction.breakaway_torque(hold[j]);
            }
        }
    }
    let accel = solve_constrained(m, &(drive - f), &held);
    let hold = drive - f - m * accel;
    LinkSolve { accel, held, hold, release }
}

/// Solves `M a = rhs` with `a_j = 0` for the held links.
#[inline]
pub(super) fn solve_constrained(m: &Matrix3<f64>, rhs: &Vector3<f64>, held: &[bool; 3]) -> Vector3<f64> {
    let mut a = *m;
    let mut b = *rhs;
    for j in 0..3 {
        if held[j] {
            for k in 0..3 {
                a[(j, k)] = 0.0;
                a[(k, j)] = 0.0;
            }
            a[(j, j)] = 1.0;
            b[j] = 0.0;
        }
    }
    solve_spd3(&a, &b)
}

/// Solves `A x = b` for a symmetric positive definite 3×3 `A` by an unrolled Cholesky
/// factorisation. A matrix that is not positive definite (only with a non-finite state)
/// gives NaN, which the runaway check then reports.
#[inline]
pub(super) fn solve_spd3(a: &Matrix3<f64>, b: &Vector3<f64>) -> Vector3<f64> {
    let l11 = a[(0, 0)].sqrt();
    let l21 = a[(1, 0)] / l11;
    let l31 = a[(2, 0)] / l11;
    let l22 = (a[(1, 1)] - l21 * l21).sqrt();
    let l32 = (a[(2, 1)] - l31 * l21) / l22;
    let l33 = (a[(2, 2)] - l31 * l31 - l32 * l32).sqrt();
    // L y = b, then Lᵀ x = y.
    let y1 = b[0] / l11;
    let y2 = (b[1] - l21 * y1) / l22;
    let y3 = (b[2] - l31 * y1 - l32 * y2) / l33;
    let x3 = y3 / l33;
    let x2 = (y2 - l32 * x3) / l22;
    let x1 = (y1 - l21 * x2 - l31 * x3) / l11;
    Vector3::new(x1, x2, x3)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unrolled_cholesky_solves_like_nalgebra() {
        let m = Matrix3::new(4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0);
        let b = Vector3::new(1.0, -2.0, 0.5);
        let x = solve_spd3(&m, &b);
        assert!((m * x - b).norm() < 1e-14);
        let held = [false, true, false];
        let a = solve_constrained(&m, &b, &held);
        assert_eq!(a[1], 0.0);
        // Rows 0 and 2 hold with a1 = 0.
        assert!((m[(0, 0)] * a[0] + m[(0, 2)] * a[2] - b[0]).abs() < 1e-14);
        assert!((m[(2, 0)] * a[0] + m[(2, 2)] * a[2] - b[2]).abs() < 1e-14);
    }
}
