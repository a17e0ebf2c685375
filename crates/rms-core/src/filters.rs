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

impl TachFilter {
    /// The filter's frequency response `H(jω)` at `omega` rad/s (V per rad/s of motor
    /// rate), from the state-space form [`TachFilter::evaluate`] integrates (no limiter): the
    /// filter as it is simulated.
    pub fn frequency_response(&self, omega: f64) -> nalgebra::Complex<f64> {
        use nalgebra::{Complex, Matrix4, Vector4};
        // evaluate is linear in (state, rate) without the limiter: its columns by unit inputs.
        let mut a = Matrix4::<f64>::zeros();
        let mut c = Vector4::<f64>::zeros();
        for k in 0..4 {
            let mut x = [0.0; 4];
            x[k] = 1.0;
            let (y, dx, _) = self.evaluate(&x, 0.0, None);
            for i in 0..4 {
                a[(i, k)] = dx[i];
            }
            c[k] = y;
        }
        let (d, b, _) = self.evaluate(&[0.0; 4], 1.0, None);
        let m =
            Matrix4::<Complex<f64>>::identity() * Complex::new(0.0, omega) - a.map(|v| Complex::new(v, 0.0));
        let b = Vector4::from(b).map(|v| Complex::new(v, 0.0));
        // States the filter does not use are all-zero rows: regularize them out.
        let used: Vec<usize> = (0..4)
            .filter(|&k| a.row(k).iter().any(|v| *v != 0.0) || b[k] != Complex::new(0.0, 0.0))
            .collect();
        let n = used.len();
        let sub = nalgebra::DMatrix::from_fn(n, n, |i, j| m[(used[i], used[j])]);
        let rhs = nalgebra::DVector::from_fn(n, |i, _| b[used[i]]);
        let x = sub
            .lu()
            .solve(&rhs)
            .unwrap_or_else(|| nalgebra::DVector::from_element(n, Complex::new(f64::NAN, 0.0)));
        let y: Complex<f64> = used.iter().enumerate().map(|(i, &k)| x[i] * c[k]).sum();
        y + Complex::new(d, 0.0)
    }
}

/// Where a filter fails to be positive real: `Re H(jω) < 0`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PositiveReal {
    /// The least `Re H(jω)` found, V per rad/s.
    pub min_real: f64,
    /// Where, rad/s.
    pub at: f64,
    /// The bands of `ω` (rad/s) where `Re H(jω) < 0`, as `[from, to]` on the grid.
    pub negative: Vec<[f64; 2]>,
}

/// Checks `Re H(jω) ≥ 0` on 2000 log-spaced `ω` from 1e-3 to 1e4 rad/s.
pub fn positive_real(filter: &TachFilter) -> PositiveReal {
    let grid: Vec<f64> = (0..2000).map(|i| 10f64.powf(-3.0 + 7.0 * i as f64 / 1999.0)).collect();
    let re: Vec<f64> = grid.iter().map(|w| filter.frequency_response(*w).re).collect();
    let (k, min_real) =
        re.iter().copied().enumerate().fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
    let mut negative: Vec<[f64; 2]> = Vec::new();
    for i in (0..grid.len()).filter(|&i| re[i] < 0.0) {
        match negative.last_mut() {
            Some(band) if i > 0 && re[i - 1] < 0.0 => band[1] = grid[i],
            _ => negative.push([grid[i], grid[i]]),
        }
    }
    PositiveReal { min_real, at: grid[k], negative }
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

    /// The simulated filters' responses are their transfer functions: `H1 = K_I s/(τ s + 1)`
    /// and `H = K_I τ1 s²/((τ1 s + 1)(τ2 s + 1))`.
    #[test]
    fn frequency_responses_are_the_transfer_functions() {
        use nalgebra::Complex;
        let p = crate::params::Params::default();
        let (k, t1, t2) = (p.rms.k_i, p.rms.tau_1, p.rms.tau_2);
        for w in [0.1, 3.0, 50.0] {
            let s = Complex::new(0.0, w);
            let h1 = TachFilter::new(TachFilterKind::H1, &p.rms, &p.band_pass).frequency_response(w);
            assert!((h1 - s * k / (s * t1 + 1.0)).norm() < 1e-12 * h1.norm().max(1.0), "{h1}");
            let h = TachFilter::new(TachFilterKind::H, &p.rms, &p.band_pass).frequency_response(w);
            let want = s * s * k * t1 / ((s * t1 + 1.0) * (s * t2 + 1.0));
            assert!((h - want).norm() < 1e-12 * want.norm().max(1.0), "{h} against {want}");
        }
    }

    /// The report's filters against positive realness: `H` fails at low frequency (its
    /// `s²` numerator turns the phase by 180° there), `H1` and `H2` pass.
    #[test]
    fn h_is_not_positive_real_and_h1_is() {
        let p = crate::params::Params::default();
        let h = positive_real(&TachFilter::new(TachFilterKind::H, &p.rms, &p.band_pass));
        assert!(h.min_real < 0.0 && !h.negative.is_empty(), "{h:?}");
        // Below 1/τ = 10 rad/s: Re H = −K_I τ ω² (1 − ω²τ²)/(1 + ω²τ²)².
        assert_eq!(h.negative.len(), 1);
        assert!(h.negative[0][0] < 1e-2 && (h.negative[0][1] - 10.0).abs() < 0.1, "{h:?}");
        let h1 = positive_real(&TachFilter::new(TachFilterKind::H1, &p.rms, &p.band_pass));
        assert!(h1.min_real >= 0.0 && h1.negative.is_empty(), "{h1:?}");
        // H2 with MODEL.md's roots (every zero and pole in the left half plane) passes too.
        let h2 = positive_real(&TachFilter::new(TachFilterKind::H2, &p.rms, &p.band_pass));
        assert!(h2.min_real > 0.0 && h2.negative.is_empty(), "{h2:?}");
    }
}
