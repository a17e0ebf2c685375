//! The closed loop linearized over one controller sample, and what follows from it: poles
//! as frequency and damping (issue 25; the report argues its gains from where the poles go).
//!
//! [`crate::Simulation::linearize`] builds the model at the run's present state, frozen in
//! time as the report's appendix A.5 does for slowly varying commands:
//! `x[k+1] = A x[k] + B r[k]`, `y[k] = C x[k] + D r[k]` in deviations from the operating
//! point, `dt` the sample period. The state is the plant's continuous state (link and motor
//! angles and rates, the analog tachometer filter's states in use), the controller's
//! sampled state (the low-passed rate error, and the integral trim of the Full model's RMS
//! controller with its memory) and the integrated desired link angles; the input is the
//! operator's commanded rates; the outputs are the end-effector rates, the link rates and
//! the motor rates.
//!
//! How it is built: the plant's right-hand side with its modes held (each branch smooth) is
//! differentiated by central differences, and the fixed sub-step scheme is applied to the
//! linear system exactly (under the other schemes, at 64 sub-steps: the exact sampled map,
//! which they converge to; classical Runge–Kutta over `n` sub-steps of `h` is the matrix
//! polynomial `R(hA)ⁿ`, the held input entering through `h S(hA) B`); the controller and
//! the command path, algebraic over a sample, are differentiated by central differences
//! and composed with it. The nonsmooth parts follow rules ([`Rules`]), reported with the
//! model ([`OperatingPoint`]): the spring's tangent stiffness where it is (zero at `δ = 0`,
//! inside its `δ²` law) or its engaged branch `K_G` ([`SpringBranch`]); a motor or link held
//! by stiction linearized on its slip branch (friction's slope is zero there, back-EMF the
//! only damping); a torque at its limit stays there (no gain through it); the rate limiter
//! frozen at its present scale.

use nalgebra::{Complex, DMatrix};
use serde::{Deserialize, Serialize};

/// Which branch of the gear spring the linearization takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SpringBranch {
    /// The tangent at the present deflection: `2 T_Δ |δ|/Δ²` inside the backlash band (zero
    /// at `δ = 0`, every start at rest), `K_G` beyond it (default).
    #[default]
    Tangent,
    /// The engaged branch, stiffness `K_G`, whatever the deflection: the arm as if the
    /// backlash were taken up.
    Engaged,
}

/// The rules for the nonsmooth parts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Rules {
    /// The spring's branch.
    pub spring: SpringBranch,
}

/// Where the model was taken, and what the rules made of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OperatingPoint {
    /// Simulated time, s.
    pub t: f64,
    /// Gear deflections `δ` per joint, rad (motor side).
    pub gear_deflection: [f64; 3],
    /// The spring stiffness the model uses per joint, N m/rad (motor side).
    pub stiffness: [f64; 3],
    /// The spring's branch taken.
    pub spring: SpringBranch,
    /// Motors held by stiction at the point, linearized on their slip branch.
    pub motor_stuck: [bool; 3],
    /// Links held by stiction at the point, linearized on their slip branch.
    pub link_stuck: [bool; 3],
    /// Torques at their limit (no gain through them).
    pub torque_saturated: [bool; 3],
    /// The rate limiter's scale, frozen (`r s ≥ 1`: the product of the Cartesian and the
    /// joint scale factors).
    pub rate_scale: f64,
    /// The operator's commanded rates at the point, `[θ̇, ẋ, ẏ]` or joint rates.
    pub command: [f64; 3],
}

/// The linear model of the sampled closed loop (matrices as row lists in JSON).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinearModel {
    /// State matrix, `states × states`.
    #[serde(rename = "A", serialize_with = "rows")]
    pub a: DMatrix<f64>,
    /// Input matrix, `states × inputs`.
    #[serde(rename = "B", serialize_with = "rows")]
    pub b: DMatrix<f64>,
    /// Output matrix, `outputs × states`.
    #[serde(rename = "C", serialize_with = "rows")]
    pub c: DMatrix<f64>,
    /// Feedthrough, `outputs × inputs` (zero: the outputs are read at the sample's start).
    #[serde(rename = "D", serialize_with = "rows")]
    pub d: DMatrix<f64>,
    /// The loop broken at the held digital output: the voltage the controller computes from
    /// the state, `u[k] = K x[k]` (3 × states, V per state unit).
    #[serde(rename = "K", serialize_with = "rows")]
    pub voltage_gain: DMatrix<f64>,
    /// How a voltage held at the plant's input moves the state, `states × 3` (the plant's
    /// rows of `A` are `Φ + Γ K`; these are `Γ`, zero for the controller's and reference's).
    #[serde(rename = "B_u", serialize_with = "rows")]
    pub voltage_input: DMatrix<f64>,
    /// The sample period, s.
    pub dt: f64,
    /// The states' names, e.g. `ql1`, `qmd3`, `filter2_0`, `z1`, `q_des3`.
    pub states: Vec<String>,
    /// The inputs' names.
    pub inputs: Vec<String>,
    /// The outputs' names.
    pub outputs: Vec<String>,
    /// Where it was taken.
    pub operating_point: OperatingPoint,
    /// The plant alone in continuous time, for the passivity of its motor ports.
    pub plant: PlantModel,
}

/// The plant alone, continuous in time, linearized by the same rules as the loop: its states
/// are the model's first ones (links, motors, the analog filter's), the motor rates `qmd1..3`
/// at rows 9 to 11.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlantModel {
    /// `ẋ = A x + B u` from the held digital voltage `u`, the analog rate loop (tachometer
    /// filter, back-EMF) closed: plant states × plant states (each entry in its row's unit
    /// per second per its column's: rad, rad/s, the filter's states).
    #[serde(rename = "A", serialize_with = "rows")]
    pub a: DMatrix<f64>,
    /// The held voltage's input, plant states × 3, per V.
    #[serde(rename = "B", serialize_with = "rows")]
    pub b: DMatrix<f64>,
    /// The mechanical plant (links, motors and springs: the first 12 states) with the motor
    /// torque as its input and no electrical loop, 12 × 12 (units as `A`'s).
    #[serde(rename = "A_torque", serialize_with = "rows")]
    pub torque_a: DMatrix<f64>,
    /// The motor torque's input to it, 12 × 3, per N m (`1/J_m` on each free motor's rate).
    #[serde(rename = "B_torque", serialize_with = "rows")]
    pub torque_b: DMatrix<f64>,
    /// The Runge–Kutta sub-steps per sample of the sampled plant: the fixed scheme's, or 64
    /// under the schemes that converge to the exact sampled map.
    pub substeps: u32,
}

/// The row of `qmd1` in the plant's state.
const MOTOR_RATES: usize = 9;

/// A square port's passivity at one frequency: `ν = λ_min(G + Gᴴ) / (2 σ_max(G))` (for one
/// port, `cos arg G`: negative where the phase is beyond ±90°); 1 where `G` is zero.
fn passivity_index(g: &DMatrix<Complex<f64>>) -> f64 {
    // A failed solve: not passive, and no eigenvalue iteration on NaN.
    if g.iter().any(|x| !x.re.is_finite() || !x.im.is_finite()) {
        return f64::NAN;
    }
    let hermitian = g + g.adjoint();
    let least = hermitian.symmetric_eigenvalues().iter().copied().fold(f64::INFINITY, f64::min);
    let largest = (g.adjoint() * g).symmetric_eigenvalues().iter().copied().fold(0.0, f64::max).sqrt();
    if largest > 0.0 { least / (2.0 * largest) } else { 1.0 }
}

/// `C (λI − A)⁻¹ B` with `C` the motor-rate rows.
fn motor_port(a: &DMatrix<f64>, b: &DMatrix<f64>, lambda: Complex<f64>) -> DMatrix<Complex<f64>> {
    let n = a.nrows();
    let m = DMatrix::<Complex<f64>>::identity(n, n) * lambda - a.map(|x| Complex::new(x, 0.0));
    let b = b.map(|x| Complex::new(x, 0.0));
    let x = m.lu().solve(&b).unwrap_or_else(|| b.map(|_| Complex::new(f64::NAN, f64::NAN)));
    x.rows(MOTOR_RATES, 3).into_owned()
}

/// How the plant's motor ports fare against passivity over frequency: the index
/// `ν(ω) = λ_min(G + Gᴴ) / (2 σ_max(G))` of each port's 3 × 3 transfer matrix `G` (the plant
/// is MIMO, coupled through the mass matrix: there is no test per joint), `ν ≥ 0` where the
/// port is passive at that frequency.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlantPassivity {
    /// The frequencies, Hz.
    pub hz: Vec<f64>,
    /// Motor torque to motor rate, the report's passive pair: the mechanical plant alone.
    pub torque: Vec<f64>,
    /// Held voltage to motor rate, with the analog loop (back-EMF, tachometer filter) closed.
    pub voltage: Vec<f64>,
    /// The same port sampled: the held voltage over a sample (the zero-order hold and the
    /// fixed sub-steps) to the motor rate at the samples, `G(e^{jωT})`, up to the Nyquist
    /// frequency.
    pub sampled: Vec<f64>,
    /// How many modes of each port's model (torque, voltage, sampled) are unstable: where
    /// any is, the index on the imaginary axis (unit circle) is not a passivity test of a
    /// stable system, and says less.
    pub unstable_modes: [usize; 3],
}

/// The eigenvalues of `a` with `Re λ > 1e-6 (1 + max |λ|)` (continuous) or
/// `|z| > 1 + UNIT_CIRCLE` (sampled).
fn unstable_modes(a: &DMatrix<f64>, sampled: bool) -> usize {
    let eig = a.complex_eigenvalues();
    let radius = eig.iter().map(|z| z.norm()).fold(0.0, f64::max);
    eig.iter()
        .filter(|z| if sampled { z.norm() > 1.0 + UNIT_CIRCLE } else { z.re > 1e-6 * (1.0 + radius) })
        .count()
}

/// The least of a port's indices and its frequency (Hz); NaN (a failed solve) is the least.
pub fn least(hz: &[f64], index: &[f64]) -> (f64, f64) {
    hz.iter().zip(index).fold((f64::INFINITY, f64::NAN), |a, (&f, &v)| {
        if v < a.0 || (v.is_nan() && !a.0.is_nan()) { (v, f) } else { a }
    })
}

/// The bands of frequency (Hz, `[from, to]` on the grid) where a port's index is below
/// `−PASSIVE_SLACK` or NaN (a failed solve): where it is not shown passive.
pub fn active_bands(hz: &[f64], index: &[f64]) -> Vec<[f64; 2]> {
    let active = |i: usize| index[i].is_nan() || index[i] < -PASSIVE_SLACK;
    let mut bands: Vec<[f64; 2]> = Vec::new();
    for i in (0..hz.len()).filter(|&i| active(i)) {
        match bands.last_mut() {
            Some(band) if i > 0 && active(i - 1) => band[1] = hz[i],
            _ => bands.push([hz[i], hz[i]]),
        }
    }
    bands
}

/// Where an index counts as passive: `ν ≥ −PASSIVE_SLACK`. A lossless port has `ν = 0`, met
/// to the solve's rounding, which grows at the lowest frequencies where the arm's free
/// rotation makes `jωI − A` nearly singular (1e-9 there at 1e-3 Hz, 1e-13 from 0.01 Hz).
pub const PASSIVE_SLACK: f64 = 1e-6;

impl LinearModel {
    /// The plant's motor ports against passivity ([`PlantPassivity`]) at `hz` (below the
    /// Nyquist frequency for the sampled port).
    pub fn plant_passivity(&self, hz: &[f64]) -> PlantPassivity {
        let p = &self.plant;
        let h = self.dt / f64::from(p.substeps);
        let (phi, gamma) = sampled(&p.a, &p.b, h, p.substeps);
        let tau = std::f64::consts::TAU;
        let each = |a: &DMatrix<f64>, b: &DMatrix<f64>, lambda: &dyn Fn(f64) -> Complex<f64>| -> Vec<f64> {
            hz.iter().map(|&f| passivity_index(&motor_port(a, b, lambda(f)))).collect()
        };
        PlantPassivity {
            hz: hz.to_vec(),
            torque: each(&p.torque_a, &p.torque_b, &|f| Complex::new(0.0, tau * f)),
            voltage: each(&p.a, &p.b, &|f| Complex::new(0.0, tau * f)),
            sampled: each(&phi, &gamma, &|f| Complex::from_polar(1.0, tau * f * self.dt)),
            unstable_modes: [
                unstable_modes(&p.torque_a, false),
                unstable_modes(&p.a, false),
                unstable_modes(&phi, true),
            ],
        }
    }

    /// [`LinearModel::plant_passivity`] on 600 log-spaced frequencies from 1e-3 Hz to 0.999
    /// of the Nyquist frequency.
    pub fn plant_passivity_grid(&self) -> PlantPassivity {
        let (lo, hi) = (1e-3f64, 0.999 / (2.0 * self.dt));
        let hz: Vec<f64> =
            (0..600).map(|i| (lo.ln() + (hi.ln() - lo.ln()) * i as f64 / 599.0).exp()).collect();
        self.plant_passivity(&hz)
    }
}

fn rows<S: serde::Serializer>(m: &DMatrix<f64>, s: S) -> Result<S::Ok, S::Error> {
    let rows: Vec<Vec<f64>> = (0..m.nrows()).map(|i| m.row(i).iter().copied().collect()).collect();
    rows.serialize(s)
}

/// How near `|z| = 1` a pole counts as on the unit circle.
pub const UNIT_CIRCLE: f64 = 1e-7;

/// One closed-loop pole: in the z-plane, and as the continuous pole `s = ln(z)/dt` it
/// samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pole {
    /// Real part of `z`.
    pub re: f64,
    /// Imaginary part of `z`.
    pub im: f64,
    /// `|z|` (inside the unit circle: stable).
    pub magnitude: f64,
    /// Natural frequency `|s|/(2π)`, Hz.
    pub frequency: f64,
    /// Damping ratio `−Re(s)/|s|` (1 for a real pole, negative for an unstable one; NaN at
    /// `z = 0`, where no continuous pole samples to it).
    pub damping: f64,
}

impl LinearModel {
    /// Every eigenvalue of `A` as a pole, by frequency (then magnitude): the loop's
    /// ([`LinearModel::loop_poles`]) and the reference's ([`LinearModel::reference_poles`]).
    pub fn poles(&self) -> Vec<Pole> {
        self.poles_of(&self.a)
    }

    /// The states of the reference: the desired link angles `q_des*`, the model's last
    /// states. Their rows of `A` read only themselves (the command path integrates the
    /// resolved commanded rates), so `A` is block upper triangular and its eigenvalues are
    /// the loop's and the reference's.
    fn reference_states(&self) -> usize {
        self.states.iter().rev().take_while(|s| s.starts_with("q_des")).count()
    }

    /// The closed loop's poles: the eigenvalues of `A` without the reference's states.
    pub fn loop_poles(&self) -> Vec<Pole> {
        let n = self.a.nrows() - self.reference_states();
        self.poles_of(&self.a.view((0, 0), (n, n)).into_owned())
    }

    /// The reference's poles: `θℓ,des[k+1] = θℓ,des[k] + T θ̇ℓ,des(θℓ,des)`, at `z = 1` for a
    /// joint command or at rest, off it by the resolved rate's change with the
    /// configuration for a Cartesian command (the path's geometry, not the loop).
    pub fn reference_poles(&self) -> Vec<Pole> {
        let r = self.reference_states();
        let n = self.a.nrows() - r;
        self.poles_of(&self.a.view((n, n), (r, r)).into_owned())
    }

    fn poles_of(&self, a: &DMatrix<f64>) -> Vec<Pole> {
        let mut out: Vec<Pole> = a
            .complex_eigenvalues()
            .iter()
            .map(|z| {
                let magnitude = z.norm();
                let (sr, si) = (magnitude.ln() / self.dt, z.im.atan2(z.re) / self.dt);
                let w = (sr * sr + si * si).sqrt();
                Pole {
                    re: z.re,
                    im: z.im,
                    magnitude,
                    frequency: w / (2.0 * std::f64::consts::PI),
                    damping: if magnitude > 0.0 { -sr / w } else { f64::NAN },
                }
            })
            .collect();
        out.sort_by(|a, b| a.frequency.total_cmp(&b.frequency).then(a.magnitude.total_cmp(&b.magnitude)));
        out
    }

    /// Whether no pole of the loop lies outside the unit circle (beyond [`UNIT_CIRCLE`]).
    pub fn stable(&self) -> bool {
        self.loop_poles().iter().all(|p| p.magnitude <= 1.0 + UNIT_CIRCLE)
    }
}

/// A joint loop's stability margins, broken at its held digital output with the other two
/// closed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Margins {
    /// The joint, 1 to 3.
    pub joint: usize,
    /// Gain margin in dB at the phase crossover (`arg L = −180°`) whose margin is nearest
    /// 0 dB (the least either way; python-control's choice); `None` where the phase never
    /// crosses up to the Nyquist frequency.
    pub gain_margin_db: Option<f64>,
    /// Its frequency, Hz.
    pub phase_crossover_hz: Option<f64>,
    /// Phase margin in degrees at the gain crossover (`|L| = 1`) of least margin; `None`
    /// where the loop gain never crosses 1.
    pub phase_margin_deg: Option<f64>,
    /// Its frequency, Hz.
    pub gain_crossover_hz: Option<f64>,
}

impl LinearModel {
    /// The loop transfer `L_j(e^{jωT}) = −K_j (zI − A_j)⁻¹ Γ_j` of joint `j` (0 to 2) broken
    /// at its held digital output, the other joints' loops closed (`A_j = A − Γ_j K_j`):
    /// the closed loop's characteristic is `1 + L_j`, so `L_j = −1` is the stability limit.
    pub fn loop_transfer(&self, j: usize, hz: &[f64]) -> Vec<Complex<f64>> {
        // The reference's states are not driven by the voltage (their rows read only
        // themselves): they drop out of `L`, and with them its poles at `z = 1`.
        let n = self.a.nrows() - self.reference_states();
        let gamma = self.voltage_input.view((0, j), (n, 1));
        let k = self.voltage_gain.view((j, 0), (1, n));
        let open = self.a.view((0, 0), (n, n)) - gamma * k;
        let a = open.map(|x| Complex::new(x, 0.0));
        let b = gamma.map(|x| Complex::new(x, 0.0));
        let c = k.map(|x| Complex::new(-x, 0.0));
        hz.iter()
            .map(|f| {
                let z = Complex::from_polar(1.0, 2.0 * std::f64::consts::PI * f * self.dt);
                let m = DMatrix::<Complex<f64>>::identity(n, n) * z - &a;
                let x = m.lu().solve(&b).unwrap_or_else(|| b.map(|_| Complex::new(f64::NAN, f64::NAN)));
                (c.clone() * x)[(0, 0)]
            })
            .collect()
    }

    /// Joint `j`'s margins (0 to 2) on 4000 log-spaced frequencies from 1e-3 Hz to the
    /// Nyquist frequency (where `z = −1` and `L` is real: a negative `L` there is a phase
    /// crossover), the crossings found between neighbours by linear interpolation (in log
    /// frequency and dB or degrees).
    pub fn margins(&self, j: usize) -> Margins {
        let (lo, hi) = (1e-3f64, 1.0 / (2.0 * self.dt));
        let mut hz: Vec<f64> =
            (0..4000).map(|i| (lo.ln() + (hi.ln() - lo.ln()) * i as f64 / 3999.0).exp()).collect();
        hz[3999] = hi;
        let l = self.loop_transfer(j, &hz);
        let db: Vec<f64> = l.iter().map(|g| 20.0 * g.norm().log10()).collect();
        let mut phase: Vec<f64> = Vec::with_capacity(l.len());
        for g in &l {
            let mut p = g.arg().to_degrees();
            if let Some(last) = phase.last() {
                p += 360.0 * ((last - p) / 360.0).round();
            }
            phase.push(p);
        }
        let cross = |v: &[f64], level: f64, i: usize| -> Option<f64> {
            let (a, b) = (v[i] - level, v[i + 1] - level);
            (a.is_finite() && b.is_finite() && a * b <= 0.0 && a != b).then(|| a / (a - b))
        };
        let at = |i: usize, s: f64| (hz[i].ln() + s * (hz[i + 1].ln() - hz[i].ln())).exp();
        let mut pm: Option<(f64, f64)> = None;
        let mut gm: Option<(f64, f64)> = None;
        for i in 0..hz.len() - 1 {
            if let Some(s) = cross(&db, 0.0, i) {
                let p = phase[i] + s * (phase[i + 1] - phase[i]);
                // The margin to the nearest odd multiple of −180°.
                let margin = (p + 180.0).rem_euclid(360.0);
                let margin = if margin > 180.0 { margin - 360.0 } else { margin };
                if pm.is_none_or(|(m, _)| margin.abs() < m.abs()) {
                    pm = Some((margin, at(i, s)));
                }
            }
            // A crossing of −180° (mod 360°); at the Nyquist frequency `L` is real, and
            // negative it is one.
            let k = ((phase[i] + 180.0) / 360.0).floor();
            let level = -180.0 + 360.0 * k;
            let hit = cross(&phase, level, i).or_else(|| cross(&phase, level + 360.0, i));
            let found = hit.map(|s| (-(db[i] + s * (db[i + 1] - db[i])), at(i, s))).or_else(|| {
                (i + 2 == hz.len() && l[i + 1].re < 0.0 && hit.is_none()).then(|| (-db[i + 1], hz[i + 1]))
            });
            if let Some((g, f)) = found
                && gm.is_none_or(|(m, _): (f64, f64)| g.abs() < m.abs())
            {
                gm = Some((g, f));
            }
        }
        Margins {
            joint: j + 1,
            gain_margin_db: gm.map(|g| g.0),
            phase_crossover_hz: gm.map(|g| g.1),
            phase_margin_deg: pm.map(|p| p.0),
            gain_crossover_hz: pm.map(|p| p.1),
        }
    }

    /// The frequency response `G(e^{jωT}) = C (zI − A)⁻¹ B + D` from input `input` to
    /// output `output` at each frequency of `hz` (Hz, below the Nyquist frequency `1/(2T)`):
    /// complex gains in the outputs' units per the inputs'.
    pub fn frequency_response(&self, input: usize, output: usize, hz: &[f64]) -> Vec<Complex<f64>> {
        let n = self.a.nrows();
        let a = self.a.map(|x| Complex::new(x, 0.0));
        let b = self.b.column(input).map(|x| Complex::new(x, 0.0));
        let c = self.c.row(output).map(|x| Complex::new(x, 0.0));
        hz.iter()
            .map(|f| {
                let z = Complex::from_polar(1.0, 2.0 * std::f64::consts::PI * f * self.dt);
                let m = DMatrix::<Complex<f64>>::identity(n, n) * z - &a;
                let x = m.lu().solve(&b).unwrap_or_else(|| b.map(|_| Complex::new(f64::NAN, f64::NAN)));
                (c.clone() * x)[(0, 0)] + Complex::new(self.d[(output, input)], 0.0)
            })
            .collect()
    }
}

/// `R(Z) = I + Z + Z²/2 + Z³/6 + Z⁴/24` and `S(Z) = I + Z/2 + Z²/6 + Z³/24`: one classical
/// Runge–Kutta step of `ẋ = A x + B u`, `u` held, is `x⁺ = R(hA) x + h S(hA) B u`.
pub fn rk4_step_matrices(z: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = z.nrows();
    let i = DMatrix::<f64>::identity(n, n);
    let z2 = z * z;
    let z3 = &z2 * z;
    let z4 = &z3 * z;
    let r = &i + z + &z2 / 2.0 + &z3 / 6.0 + &z4 / 24.0;
    let s = &i + z / 2.0 + &z2 / 6.0 + &z3 / 24.0;
    (r, s)
}

/// The sampled map of `ẋ = A x + B u` with `u` held over `substeps` Runge–Kutta sub-steps of
/// `h`: `(Φ, Γ)` with `x[k+1] = Φ x[k] + Γ u[k]`.
pub fn sampled(a: &DMatrix<f64>, b: &DMatrix<f64>, h: f64, substeps: u32) -> (DMatrix<f64>, DMatrix<f64>) {
    let (r, s) = rk4_step_matrices(&(a * h));
    let step_input = s * b * h;
    if substeps > 4 && substeps.is_power_of_two() {
        // One sub-step's map doubled (`Φ₂ = Φ Φ`, `Γ₂ = Φ Γ + Γ`): the same map to rounding,
        // at log₂ n products instead of n (the 64 sub-steps of the exact map had made the
        // report's passivity analyses, and `rmsim figures`, several times slower).
        let (mut phi, mut gamma) = (r, step_input);
        for _ in 0..substeps.trailing_zeros() {
            gamma = &phi * &gamma + &gamma;
            phi = &phi * &phi;
        }
        return (phi, gamma);
    }
    let mut phi = DMatrix::<f64>::identity(a.nrows(), a.ncols());
    let mut gamma = DMatrix::<f64>::zeros(b.nrows(), b.ncols());
    for _ in 0..substeps {
        gamma = &r * gamma + &step_input;
        phi = &r * phi;
    }
    (phi, gamma)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The doubled map of a power of two of sub-steps is the sub-steps' in turn, to rounding.
    #[test]
    fn a_doubled_map_is_the_sub_steps_in_turn() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -40.0, -3.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 2.0]);
        let (phi, gamma) = sampled(&a, &b, 0.001, 64);
        let (r, _) = sampled(&a, &b, 0.001, 1);
        let mut turn = DMatrix::<f64>::identity(2, 2);
        for _ in 0..64 {
            turn = &r * turn;
        }
        let (four, _) = sampled(&a, &b, 0.016, 4);
        assert!((&phi - &turn).norm() < 1e-13, "{phi} {turn}");
        assert!((&phi - &four).norm() < 1e-3 && gamma.norm() > 0.0);
    }

    /// The sampled map of a scalar `ẋ = −x + u` over one sub-step is Runge–Kutta's: the
    /// Taylor polynomial of `e^{−h}`, and `(1 − e^{−h})` to the same order.
    #[test]
    fn one_sub_step_is_classical_runge_kutta() {
        let a = DMatrix::from_element(1, 1, -1.0);
        let b = DMatrix::from_element(1, 1, 1.0);
        let h = 0.1;
        let (phi, gamma) = sampled(&a, &b, h, 1);
        let taylor = 1.0 - h + h * h / 2.0 - h * h * h / 6.0 + h.powi(4) / 24.0;
        assert!((phi[(0, 0)] - taylor).abs() < 1e-15);
        assert!((gamma[(0, 0)] - (1.0 - taylor)).abs() < 1e-15);
        // Two sub-steps are the square.
        let (phi2, _) = sampled(&a, &b, h, 2);
        assert!((phi2[(0, 0)] - taylor * taylor).abs() < 1e-15);
    }

    /// A sampled integrator's response at low frequency is `T/(z − 1)`'s, about `1/(jω)`.
    #[test]
    fn the_frequency_response_of_a_sampled_integrator() {
        let dt = 0.01;
        let model = LinearModel {
            a: DMatrix::from_element(1, 1, 1.0),
            b: DMatrix::from_element(1, 1, dt),
            voltage_gain: DMatrix::zeros(3, 1),
            voltage_input: DMatrix::zeros(1, 3),
            c: DMatrix::from_element(1, 1, 1.0),
            d: DMatrix::zeros(1, 1),
            dt,
            states: vec!["x".into()],
            inputs: vec!["u".into()],
            outputs: vec!["x".into()],
            operating_point: at_rest(),
            plant: no_plant(),
        };
        let g = model.frequency_response(0, 0, &[0.1])[0];
        let w = 2.0 * std::f64::consts::PI * 0.1;
        assert!((g.norm() * w - 1.0).abs() < 1e-3, "{g}");
        assert!((g.arg() + std::f64::consts::FRAC_PI_2).abs() < 1e-2, "{g}");
    }

    /// A sampled integrator under proportional feedback `u = −k x`: `L = k T/(z − 1)`, whose
    /// gain crosses 1 at `ω = (2/T) asin(kT/2)` with phase `−90° − ωT/2`.
    #[test]
    fn margins_of_a_sampled_integrator_loop() {
        let (k, dt) = (2.0, 0.01);
        let mut model = one_state(1.0 - dt * k, dt);
        model.voltage_gain[(0, 0)] = -k;
        model.voltage_input[(0, 0)] = dt;
        let m = model.margins(0);
        let w = 2.0 / dt * (k * dt / 2.0).asin();
        let pm = 90.0 - (w * dt / 2.0).to_degrees();
        assert!((m.phase_margin_deg.unwrap() - pm).abs() < 1e-2, "{m:?} against {pm}");
        assert!((m.gain_crossover_hz.unwrap() - w / (2.0 * std::f64::consts::PI)).abs() < 1e-3, "{m:?}");
        // The phase reaches −180° only at the Nyquist frequency, where L = −kT/2.
        let gm = 20.0 * (2.0 / (k * dt)).log10();
        assert!((m.gain_margin_db.unwrap() - gm).abs() < 1e-9, "{m:?} against {gm}");
        assert!((m.phase_crossover_hz.unwrap() - 1.0 / (2.0 * dt)).abs() < 1e-9, "{m:?}");
    }

    fn at_rest() -> OperatingPoint {
        OperatingPoint {
            t: 0.0,
            gear_deflection: [0.0; 3],
            stiffness: [0.0; 3],
            spring: SpringBranch::Tangent,
            motor_stuck: [false; 3],
            link_stuck: [false; 3],
            torque_saturated: [false; 3],
            rate_scale: 1.0,
            command: [0.0; 3],
        }
    }

    fn no_plant() -> PlantModel {
        PlantModel {
            a: DMatrix::zeros(12, 12),
            b: DMatrix::zeros(12, 3),
            torque_a: DMatrix::zeros(12, 12),
            torque_b: DMatrix::zeros(12, 3),
            substeps: 4,
        }
    }

    /// Three motors `J θ̈m = τ − c θ̇m` (the link states idle): from torque, `1/(J s + c)`, a
    /// passive port (`ν = cos arg G ≥ 0`, → 0 at high frequency); from a voltage through a
    /// first-order lag `1/(T s + 1)`, `ν` turns negative where the two lags' phases sum
    /// beyond 90°; sampled, the hold's lag adds to them, worst near the Nyquist frequency.
    #[test]
    fn a_motor_port_is_passive_and_a_lagged_one_is_not() {
        let (j, c, lag, dt) = (0.5, 2.0, 0.05, 0.01);
        let mut a = DMatrix::zeros(12, 12);
        let mut b = DMatrix::zeros(12, 3);
        for k in 0..3 {
            a[(6 + k, 9 + k)] = 1.0;
            a[(9 + k, 9 + k)] = -c / j;
            b[(9 + k, k)] = 1.0 / j;
        }
        // The lagged port: the voltage drives the torque through `1/(lag s + 1)`.
        let mut al = DMatrix::zeros(15, 15);
        al.view_mut((0, 0), (12, 12)).copy_from(&a);
        let mut bl = DMatrix::zeros(15, 3);
        for k in 0..3 {
            al[(9 + k, 12 + k)] = 1.0 / j;
            al[(12 + k, 12 + k)] = -1.0 / lag;
            bl[(12 + k, k)] = 1.0 / lag;
        }
        let mut model = one_state(0.0, dt);
        model.plant = PlantModel { a: al, b: bl, torque_a: a, torque_b: b, substeps: 64 };
        let hz = [0.01, 0.3, 3.0, 30.0, 49.0];
        let p = model.plant_passivity(&hz);
        for (k, f) in hz.iter().enumerate() {
            let w = std::f64::consts::TAU * f;
            let want = (-(j * w / c).atan()).cos();
            assert!((p.torque[k] - want).abs() < 1e-9, "{f} Hz: {} against {want}", p.torque[k]);
            let lagged = (-(j * w / c).atan() - (lag * w).atan()).cos();
            assert!((p.voltage[k] - lagged).abs() < 1e-9, "{f} Hz: {} against {lagged}", p.voltage[k]);
        }
        assert!(p.voltage[0] > 0.99 && p.voltage[4] < -0.9, "{:?}", p.voltage);
        let (low, at) = least(&p.hz, &p.sampled);
        assert!(low < 0.0 && at == 49.0, "the sampled port: least {low} at {at} Hz");
    }

    /// A failed solve is NaN, and NaN is never passive: the least, and inside a band.
    #[test]
    fn a_failed_solve_is_not_passive() {
        let g = DMatrix::from_element(3, 3, Complex::new(f64::NAN, 0.0));
        assert!(passivity_index(&g).is_nan());
        let (hz, index) = ([1.0, 2.0, 3.0], [0.5, f64::NAN, 0.2]);
        assert!(least(&hz, &index).0.is_nan() && least(&hz, &index).1 == 2.0);
        assert_eq!(active_bands(&hz, &index), vec![[2.0, 2.0]]);
    }

    fn one_state(a: f64, dt: f64) -> LinearModel {
        LinearModel {
            a: DMatrix::from_element(1, 1, a),
            b: DMatrix::zeros(1, 3),
            voltage_gain: DMatrix::zeros(3, 1),
            voltage_input: DMatrix::zeros(1, 3),
            c: DMatrix::zeros(0, 1),
            d: DMatrix::zeros(0, 3),
            dt,
            states: vec!["x".into()],
            inputs: vec!["u1".into(), "u2".into(), "u3".into()],
            outputs: vec![],
            operating_point: at_rest(),
            plant: no_plant(),
        }
    }

    /// A sampled oscillator's poles give back its frequency and damping.
    #[test]
    fn poles_give_frequency_and_damping() {
        let (w, zeta, dt) = (2.0 * std::f64::consts::PI * 3.0, 0.1, 0.01);
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * zeta * w]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let (phi, gamma) = sampled(&a, &b, dt / 64.0, 64);
        let model = LinearModel {
            a: phi,
            b: gamma,
            voltage_gain: DMatrix::zeros(3, 2),
            voltage_input: DMatrix::zeros(2, 3),
            c: DMatrix::zeros(0, 2),
            d: DMatrix::zeros(0, 1),
            dt,
            states: vec!["x".into(), "v".into()],
            inputs: vec!["u".into()],
            outputs: vec![],
            operating_point: at_rest(),
            plant: no_plant(),
        };
        let poles = model.poles();
        assert_eq!(poles.len(), 2);
        for p in &poles {
            assert!((p.frequency - 3.0).abs() < 1e-6, "{p:?}");
            assert!((p.damping - zeta).abs() < 1e-6, "{p:?}");
        }
        assert!(model.stable());
    }
}
