//! Arm dynamics (1)-(18): the mass matrix and the centrifugal/Coriolis torques.
//!
//! `M(θℓ) θ̈ℓ + C(θℓ, θ̇ℓ) θ̇ℓ = N τ_G − τ_FL(θ̇ℓ)` with `M = U m Uᵀ` and
//! `C θ̇ℓ = U c [φ̇1², φ̇2², φ̇3²]ᵀ`, `U` the upper-triangular ones matrix.

use crate::math::sin_cos;
use crate::params::Params;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// `sin θ2, cos θ2, sin θ3, cos θ3`; the sum angle `θ2 + θ3` follows by the addition
/// formulas (two argument reductions instead of six).
#[inline]
fn trig(q: &Vector3<f64>) -> (f64, f64, f64, f64) {
    let (s2, c2) = sin_cos(q[1]);
    let (s3, c3) = sin_cos(q[2]);
    (s2, c2, s3, c3)
}

/// The configuration-independent coefficients of (4)-(18) for one payload state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ArmInertia {
    /// `m11` of (4) in kg m².
    pub m11: f64,
    /// `m22` of (8) in kg m².
    pub m22: f64,
    /// `m33` of (12) in kg m².
    pub m33: f64,
    /// `l1 (l_c2 m2 + l2 [m3 + m_pl])` of (5), (13) in kg m².
    pub a12: f64,
    /// `l1 [l_c3 m3 + l_cpl m_pl]` of (6), (14) in kg m².
    pub a13: f64,
    /// `l2 [l_c3 m3 + l_cpl m_pl]` of (9), (16) in kg m².
    pub a23: f64,
}

impl ArmInertia {
    /// Coefficients for the arm with (`payload = true`) or without the baseline payload.
    pub fn new(params: &Params, payload: bool) -> Self {
        let a = &params.arm;
        let (l, m, i) = (a.lengths, a.masses, a.inertias);
        let lc = l.map(|li| li * a.com_fraction);
        let (m_pl, i_pl) = if payload { (params.payload.mass, params.payload.inertia) } else { (0.0, 0.0) };
        let l_cpl = l[2] + params.payload.diameter / 2.0;
        let outer3 = lc[2] * m[2] + l_cpl * m_pl;
        Self {
            m11: i[0] + l[0] * l[0] * (m[1] + m[2] + m_pl) + lc[0] * lc[0] * m[0],
            m22: i[1] + lc[1] * lc[1] * m[1] + l[1] * l[1] * (m[2] + m_pl),
            m33: i[2] + i_pl + lc[2] * lc[2] * m[2] + l_cpl * l_cpl * m_pl,
            a12: l[0] * (lc[1] * m[1] + l[1] * (m[2] + m_pl)),
            a13: l[0] * outer3,
            a23: l[1] * outer3,
        }
    }

    /// The mass matrix `M(θℓ) = U m(θℓ) Uᵀ` in kg m², symmetric positive definite.
    pub fn mass_matrix(&self, q: &Vector3<f64>) -> Matrix3<f64> {
        let (s2, c2, s3, c3) = trig(q);
        self.mass_matrix_from(c2, c3, c2 * c3 - s2 * s3)
    }

    fn mass_matrix_from(&self, c2: f64, c3: f64, c23: f64) -> Matrix3<f64> {
        let m12 = self.a12 * c2;
        let m13 = self.a13 * c23;
        let m23 = self.a23 * c3;
        let (m11, m22, m33) = (self.m11, self.m22, self.m33);
        // U m Uᵀ with U upper-triangular ones: entry (i, j) sums m over rows ≥ i, columns ≥ j.
        let r33 = m33;
        let r23 = m23 + m33;
        let r13 = m13 + m23 + m33;
        let r22 = m22 + 2.0 * m23 + m33;
        let r12 = m12 + m13 + m22 + 2.0 * m23 + m33;
        let r11 = m11 + 2.0 * (m12 + m13 + m23) + m22 + m33;
        Matrix3::new(r11, r12, r13, r12, r22, r23, r13, r23, r33)
    }

    /// The arm's natural frequencies in Hz with the motors held and every link swinging on
    /// a gear spring of link-side stiffness `link_stiffness` N m/rad (`N² K_G` engaged),
    /// ascending: the square roots of the eigenvalues of `M(θℓ)⁻¹ k I`, which are `k/μ` for
    /// the eigenvalues `μ` of `M`. The high-frequency measures' cut-off sits between them
    /// ([`crate::metrics::HF_CUTOFF`]).
    pub fn locked_motor_modes(&self, q: &Vector3<f64>, link_stiffness: f64) -> [f64; 3] {
        let mut hz = self
            .mass_matrix(q)
            .symmetric_eigenvalues()
            .map(|mu| (link_stiffness / mu).sqrt() / (2.0 * std::f64::consts::PI));
        hz.as_mut_slice().sort_by(f64::total_cmp);
        [hz[0], hz[1], hz[2]]
    }

    /// The centrifugal/Coriolis torque vector `C(θℓ, θ̇ℓ) θ̇ℓ` in N m.
    ///
    /// The first entry of the velocity vector in (3) is printed `(θℓ1)`; it is `φ̇1²`.
    pub fn coriolis(&self, q: &Vector3<f64>, qd: &Vector3<f64>) -> Vector3<f64> {
        let (s2, c2, s3, c3) = trig(q);
        self.coriolis_from(s2, s3, s2 * c3 + c2 * s3, qd)
    }

    fn coriolis_from(&self, s2: f64, s3: f64, s23: f64, qd: &Vector3<f64>) -> Vector3<f64> {
        let c12 = -self.a12 * s2;
        let c13 = -self.a13 * s23;
        let c23 = -self.a23 * s3;
        let w1 = qd[0];
        let w2 = qd[0] + qd[1];
        let w3 = w2 + qd[2];
        let (p1, p2, p3) = (w1 * w1, w2 * w2, w3 * w3);
        // c = [[0, c12, c13], [-c12, 0, c23], [-c13, -c23, 0]] times [φ̇1², φ̇2², φ̇3²].
        let v1 = c12 * p2 + c13 * p3;
        let v2 = -c12 * p1 + c23 * p3;
        let v3 = -c13 * p1 - c23 * p2;
        Vector3::new(v1 + v2 + v3, v2 + v3, v3)
    }

    /// Mass matrix and Coriolis vector together, sharing the trigonometry.
    pub fn mass_and_coriolis(&self, q: &Vector3<f64>, qd: &Vector3<f64>) -> (Matrix3<f64>, Vector3<f64>) {
        let (s2, c2, s3, c3) = trig(q);
        let (s23, c23) = (s2 * c3 + c2 * s3, c2 * c3 - s2 * s3);
        (self.mass_matrix_from(c2, c3, c23), self.coriolis_from(s2, s3, s23, qd))
    }

    /// Kinetic energy of the links `½ θ̇ℓᵀ M θ̇ℓ` in J.
    pub fn kinetic_energy(&self, q: &Vector3<f64>, qd: &Vector3<f64>) -> f64 {
        0.5 * qd.dot(&(self.mass_matrix(q) * qd))
    }
}
