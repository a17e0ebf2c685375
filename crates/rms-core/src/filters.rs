//! The analog high-frequency (tachometer) filters of sections 3–4, acting on the motor rate.
//!
//! Each filter is continuous and integrated with the plant. Its output is subtracted from
//! the amplifier-output voltage (`u_m2 = −H(s) θ̇m`): the print has `+H(s)θ̇m`, but the
//! tachometer damps (MODEL.md sec. 8).

use crate::params::{BandPassParams, RmsParams};

pub use crate::settings::TachFilterKind;

/// Filter coefficients derived from the parameters once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TachFilter {
    kind: TachFilterKind,
    k_i: f64,
    tau_1: f64,
    tau_2: f64,
    /// `a(s) = s⁴ + a[3] s³ + a[2] s² + a[1] s + a[0]`.
    a: [f64; 4],
    /// `b(s) = s³ + b[2] s² + b[1] s + b[0]`.
    b: [f64; 3],
    gain: f64,
}

/// Coefficients of the monic polynomial with the given roots, lowest power first.
fn monic_from_roots<const N: usize>(roots: &[f64; N]) -> [f64; N] {
    // Start from p(s) = 1 and multiply by (s − r) for each root.
    let mut p = vec![1.0f64];
    for &r in roots {
        let mut next = vec![0.0; p.len() + 1];
        for (i, &c) in p.iter().enumerate() {
            next[i + 1] += c;
            next[i] -= r * c;
        }
        p = next;
    }
    let mut out = [0.0; N];
    out.copy_from_slice(&p[..N]);
    out
}

impl TachFilter {
    /// Coefficients of `kind` from the RMS table and the band-pass parameters.
    pub fn new(kind: TachFilterKind, rms: &RmsParams, bp: &BandPassParams) -> Self {
        Self {
            kind,
            k_i: rms.k_i,
            tau_1: rms.tau_1,
            tau_2: rms.tau_2,
            a: monic_from_roots(&bp.poles),
            b: monic_from_roots(&bp.zeros),
            gain: bp.gain,
        }
    }

    /// The filter in use.
    pub fn kind(&self) -> TachFilterKind {
        self.kind
    }

    /// Output `y = H(s) θ̇m` in V and the state derivative, for filter state `x` and motor
    /// rate `rate` in rad/s. `stage_limit` is `L_I` in V when the limiter between the RMS
    /// filter's stages is active. Returns `(y, ẋ, limited)`.
    #[inline]
    pub fn evaluate(&self, x: &[f64; 4], rate: f64, stage_limit: Option<f64>) -> (f64, [f64; 4], bool) {
        match self.kind {
            TachFilterKind::H => {
                // x[0]: rate low-passed by τ1; w1 = K_I τ1 s/(τ1 s + 1) θ̇m = K_I (θ̇m − x0).
                let mut w1 = self.k_i * (rate - x[0]);
                let mut limited = false;
                if let Some(l) = stage_limit
                    && w1.abs() > l
                {
                    w1 = crate::math::sat(w1, l);
                    limited = true;
                }
                // x[1]: w1 low-passed by τ2; y = s/(τ2 s + 1) w1 = (w1 − x1)/τ2.
                let y = (w1 - x[1]) / self.tau_2;
                (y, [(rate - x[0]) / self.tau_1, y, 0.0, 0.0], limited)
            }
            TachFilterKind::H1 => {
                let y = self.k_i * (rate - x[0]) / self.tau_1;
                (y, [(rate - x[0]) / self.tau_1, 0.0, 0.0, 0.0], false)
            }
            TachFilterKind::H2 => {
                // Controllable canonical form of k b(s)/a(s).
                let (a, b) = (&self.a, &self.b);
                let x4d = -a[0] * x[0] - a[1] * x[1] - a[2] * x[2] - a[3] * x[3] + rate;
                let y = self.gain * (b[0] * x[0] + b[1] * x[1] + b[2] * x[2] + x[3]);
                (y, [x[1], x[2], x[3], x4d], false)
            }
        }
    }

    /// The filter state of a motor that has turned at the constant rate `rate` (rad/s) for
    /// ever: the steady state, so that a run starting at rest or at speed has no transient.
    pub fn steady_state(&self, rate: f64) -> [f64; 4] {
        match self.kind {
            TachFilterKind::H => [rate, 0.0, 0.0, 0.0],
            TachFilterKind::H1 => [rate, 0.0, 0.0, 0.0],
            TachFilterKind::H2 => [rate / self.a[0], 0.0, 0.0, 0.0],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn monic_polynomial_from_roots() {
        let p = monic_from_roots(&[-1.0, -2.0]);
        // (s + 1)(s + 2) = s² + 3 s + 2
        assert_eq!(p, [2.0, 3.0]);
        let q = monic_from_roots(&[-50.0, -100.0, -200.0, -300.0]);
        assert_eq!(q[0], 50.0 * 100.0 * 200.0 * 300.0);
    }
}
