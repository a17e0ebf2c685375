//! Exponential Runge–Kutta steps (`numerics.scheme = "exponential"`): the fourth-order
//! scheme of Cox and Matthews (*J. Comput. Phys.* 176, 2002, "ETDRK4"), with each joint's
//! motor and tachometer filter as its linear part.
//!
//! Per joint the block `v = (θm, θ̇m, x₁…x₄)` (motor angle and rate, the filter's states)
//! obeys `v̇ = L v + N`, where `L` is the block's linear part in the modes held through the
//! step ([`PlantContext::linear_part`]: the motor's electrical–mechanical loop through the
//! amplifier and the tachometer filter; for a motor the loop does not drive, the gear spring
//! beyond its backlash band) and `N` is everything else: the held voltage, the gear spring,
//! friction, and the links. The motor's pole (≈ 318 1/s with the analog rate
//! loop, `hλ ≈ −2.8` over one 8.75 ms sample) is in `L` and is integrated exactly: each
//! sample's new held voltage starts a transient that an explicit scheme must resolve in
//! sub-steps, and that this one follows exactly whatever the step. The links' linear part
//! is their angle integrating their rate; their oscillation on the gear springs (16 Hz for
//! the unloaded wrist) is resolved by the number of steps a sample ([`LINK_PHASE`]).
//!
//! A step holds the modes of its start, as the other schemes do. Where a guard goes
//! negative within it (at its end or a stage), a rate dips through zero and back, or the
//! amplifier's clamp or the tachometer limiter changes, the step is taken again as the
//! fixed scheme's sub-steps with the switch located in them ([`super::step`]): each located
//! step would need the functions of its own length. (The switches are always located:
//! `numerics.locate_events = false` applies to the fixed scheme only.)
//!
//! The matrix functions `φₖ(hL)` are computed by a Taylor series of the matrix scaled to a
//! norm of at most ½ and the doubling formulas `φₖ(2Z) = 2⁻ᵏ [φ₀(Z) φₖ(Z) + Σⱼ φⱼ(Z)/(k−j)!]`
//! (additions, multiplications and divisions only: the same bits on every target), once per
//! linear part and step length ([`PhiCache`]).

use super::{JointModes, PlantContext, PlantState, ServoOutputs, Sign, Stage};
use crate::filters::TachFilterKind;
use crate::settings::ControllerKind;
use nalgebra::{SMatrix, SVector};

/// A joint's block of `D` components: motor angle, motor rate and the `D − 2` filter states
/// the filter uses.
type Block<const D: usize> = SMatrix<f64, D, D>;
/// A joint's block vector `(θm, θ̇m, x₁, …)`.
type BlockVector<const D: usize> = SVector<f64, D>;

/// Taylor terms of the scaled matrix: `0.5¹⁶/16!` is below `1e-18`.
const TAYLOR_TERMS: usize = 16;
/// The largest phase (rad) of the links' fastest oscillation on their gear springs over one
/// step: the links are integrated explicitly.
const LINK_PHASE: f64 = 0.5;
/// Most exponential steps in one sample.
const MAX_STEPS: u32 = 64;
/// Most cached step functions before the cache starts afresh.
const CACHE_ENTRIES: usize = 32;

/// Joint `j`'s block of `x`.
#[inline]
fn block_of<const D: usize>(x: &PlantState, j: usize) -> BlockVector<D> {
    let f = &x.filter[j];
    BlockVector::<D>::from_fn(|i, _| match i {
        0 => x.qm[j],
        1 => x.qmd[j],
        _ => f[i - 2],
    })
}

/// Writes joint `j`'s block of `x`.
#[inline]
fn set_block<const D: usize>(x: &mut PlantState, j: usize, v: &BlockVector<D>) {
    x.qm[j] = v[0];
    x.qmd[j] = v[1];
    for i in 2..D {
        x.filter[j][i - 2] = v[i];
    }
}

/// What a joint's linear part depends on beyond the parameters, as bits
/// ([`PlantContext::linear_class`]).
type Class = u16;

/// The step's operators for one linear part `L` and step `h` (the functions `φₖ` of `hL`
/// combined as the step uses them, with the step's factors of `h` taken in). With
/// `N = f − L v` and the identities `hL φₖ(hL) = φₖ₋₁(hL) − I/(k−1)!`, the scheme's stages
/// need `f` alone: no product with `L` is left for the step to form.
#[derive(Debug, Clone)]
struct StepFunctions<const D: usize> {
    /// The key: the linear part's class and `h`'s bits.
    key: (Class, u64),
    /// `e^{hL/2}`.
    e_half: Block<D>,
    /// `P = (h/2) φ₁(hL/2)`.
    p: Block<D>,
    /// `e^{hL/2} P`.
    e_half_p: Block<D>,
    /// `e^{hL} − W₁ L = 3φ₁ − 4φ₂` (of `hL`), the weight of the step's start.
    start: Block<D>,
    /// `W₁ = h (φ₁ − 3φ₂ + 4φ₃)`, the weight of the first stage's rate.
    w1: Block<D>,
    /// `W₂ = h (2φ₂ − 4φ₃)`, the weight of the second and third.
    w2: Block<D>,
    /// `W₂ L = 2φ₁ − 4φ₂`.
    w2_l: Block<D>,
    /// `W₃ = h (4φ₃ − φ₂)`, the weight of the fourth.
    w3: Block<D>,
    /// `W₃ L = 4φ₂ − φ₁ − I`.
    w3_l: Block<D>,
}

/// `φ₀ … φ₃` of `z/2` and of `z`.
fn phi_functions<const D: usize>(z: &Block<D>) -> ([Block<D>; 4], [Block<D>; 4]) {
    // Of the balanced matrix `B = S⁻¹ Z S`, then `φ(Z) = S φ(B) S⁻¹` (the filter `H2`'s
    // controllable form has entries from 1 to 1e12).
    let (scale, balanced) = balance(z);
    let unscale = |m: Block<D>| Block::<D>::from_fn(|i, j| m[(i, j)] * scale[i] / scale[j]);
    let (half, whole) = balanced_phi_functions(&balanced);
    (half.map(unscale), whole.map(unscale))
}

/// Diagonal scales `S` (powers of two, so exactly) that bring each row's and column's
/// off-diagonal sums within a factor of two of each other (Parlett and Reinsch), and
/// `S⁻¹ Z S`.
fn balance<const D: usize>(z: &Block<D>) -> ([f64; D], Block<D>) {
    let mut scale = [1.0; D];
    let mut b = *z;
    for _ in 0..64 {
        let mut changed = false;
        for i in 0..D {
            let column: f64 = (0..D).filter(|&k| k != i).map(|k| b[(k, i)].abs()).sum();
            let row: f64 = (0..D).filter(|&k| k != i).map(|k| b[(i, k)].abs()).sum();
            if column == 0.0 || row == 0.0 {
                continue;
            }
            let (mut c, mut r, mut f) = (column, row, 1.0);
            while c < 0.5 * r {
                (c, r, f) = (c * 2.0, r * 0.5, f * 2.0);
            }
            while c >= 2.0 * r {
                (c, r, f) = (c * 0.5, r * 2.0, f * 0.5);
            }
            if c + r < 0.95 * (column + row) {
                changed = true;
                scale[i] *= f;
                for k in 0..D {
                    b[(i, k)] /= f;
                    b[(k, i)] *= f;
                }
            }
        }
        if !changed {
            break;
        }
    }
    (scale, b)
}

/// [`phi_functions`] of a balanced matrix.
fn balanced_phi_functions<const D: usize>(z: &Block<D>) -> ([Block<D>; 4], [Block<D>; 4]) {
    let mut inverse_factorial = [1.0; TAYLOR_TERMS + 4];
    for i in 1..inverse_factorial.len() {
        inverse_factorial[i] = inverse_factorial[i - 1] / i as f64;
    }
    // Scaled by 2^-s, s ≥ 1 (so that the halved step's functions come on the way).
    let norm =
        |m: &Block<D>| (0..D).map(|r| m.row(r).iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max);
    let mut w = z * 0.5;
    let mut doublings = 1;
    while norm(&w) > 0.5 && doublings < 1100 {
        w *= 0.5;
        doublings += 1;
    }
    let identity = Block::<D>::identity();
    let mut phi: [Block<D>; 4] = std::array::from_fn(|k| {
        let mut p = identity * inverse_factorial[TAYLOR_TERMS + k];
        for i in (0..TAYLOR_TERMS).rev() {
            p = p * w + identity * inverse_factorial[i + k];
        }
        p
    });
    let mut half = phi;
    for d in 0..doublings {
        if d + 1 == doublings {
            half = phi;
        }
        let [p0, p1, p2, p3] = &phi;
        phi = [
            p0 * p0,
            (p0 * p1 + p1) * 0.5,
            (p0 * p2 + p1 + p2) * 0.25,
            (p0 * p3 + p1 * 0.5 + p2 + p3) * 0.125,
        ];
    }
    (half, phi)
}

impl<const D: usize> StepFunctions<D> {
    fn new(key: (Class, u64), l: Block<D>, h: f64) -> Self {
        let (half, whole) = phi_functions(&(l * h));
        let [_, p1, p2, p3] = &whole;
        let identity = Block::<D>::identity();
        let p = half[1] * (0.5 * h);
        Self {
            key,
            e_half: half[0],
            p,
            e_half_p: half[0] * p,
            start: p1 * 3.0 - p2 * 4.0,
            w1: (p1 - p2 * 3.0 + p3 * 4.0) * h,
            w2: (p2 * 2.0 - p3 * 4.0) * h,
            w2_l: p1 * 2.0 - p2 * 4.0,
            w3: (p3 * 4.0 - p2) * h,
            w3_l: p2 * 4.0 - p1 - identity,
        }
    }
}

/// The step functions computed so far for blocks of `D`, by linear part and step length,
/// and the links' by step length.
#[derive(Debug, Default)]
struct Cache<const D: usize> {
    entries: Vec<StepFunctions<D>>,
    links: Vec<StepFunctions<2>>,
}

/// The index in `entries` of the functions for `key`, made by `linear_part` where missing;
/// `None` where the cache was full and has been emptied (indices taken before are stale).
fn lookup<const E: usize>(
    entries: &mut Vec<StepFunctions<E>>,
    key: (Class, u64),
    linear_part: impl FnOnce() -> Block<E>,
) -> Option<usize> {
    if let Some(i) = entries.iter().position(|e| e.key == key) {
        return Some(i);
    }
    if entries.len() == CACHE_ENTRIES {
        entries.clear();
        return None;
    }
    entries.push(StepFunctions::new(key, linear_part(), f64::from_bits(key.1)));
    Some(entries.len() - 1)
}

/// The exponential scheme's step functions computed so far: a cache of a pure function of
/// the parameters (what it holds changes no result), made afresh with them.
/// A clone starts empty (a copy of a simulation, as the command governor's look-ahead flies,
/// has nothing to gain from copying it).
#[derive(Debug)]
pub struct PhiCache(Caches);

impl Default for PhiCache {
    /// An empty cache for the RMS filter `H`.
    fn default() -> Self {
        Self::new(TachFilterKind::H)
    }
}

impl Clone for PhiCache {
    fn clone(&self) -> Self {
        Self(match self.0 {
            Caches::H(_) => Caches::H(Cache::default()),
            Caches::H1(_) => Caches::H1(Cache::default()),
            Caches::H2(_) => Caches::H2(Cache::default()),
        })
    }
}

/// The cache by the filter's number of states.
#[derive(Debug)]
enum Caches {
    /// For the RMS filter `H` (two states).
    H(Cache<4>),
    /// For `H1` (one state).
    H1(Cache<3>),
    /// For `H2` (four states).
    H2(Cache<6>),
}

impl PhiCache {
    /// An empty cache for `filter`.
    pub fn new(filter: TachFilterKind) -> Self {
        Self(match filter {
            TachFilterKind::H => Caches::H(Cache::default()),
            TachFilterKind::H1 => Caches::H1(Cache::default()),
            TachFilterKind::H2 => Caches::H2(Cache::default()),
        })
    }
}

/// A state or rate of the plant by the step's blocks: each joint's motor block, each link's
/// `(θℓ, θ̇ℓ)`, and the work supplied (whose linear part is zero).
#[derive(Debug, Clone, Copy)]
struct Blocks<const D: usize> {
    motor: [BlockVector<D>; 3],
    link: [nalgebra::Vector2<f64>; 3],
    work: nalgebra::Vector3<f64>,
}

/// A link's linear part: its angle integrating its rate, on `(θℓ, θ̇ℓ)`.
fn link_linear_part() -> Block<2> {
    Block::<2>::new(0.0, 1.0, 0.0, 0.0)
}

/// One of a step's operators: per joint, a matrix on the motor's block; a matrix on each
/// link's pair; a number on the work.
struct Operator<'a, const D: usize> {
    motor: [&'a Block<D>; 3],
    link: &'a Block<2>,
    work: f64,
}

impl<const D: usize> Blocks<D> {
    #[inline]
    fn of(x: &PlantState) -> Self {
        Self {
            motor: std::array::from_fn(|j| block_of(x, j)),
            link: std::array::from_fn(|j| nalgebra::Vector2::new(x.ql[j], x.qld[j])),
            work: x.work,
        }
    }

    /// `template` with the blocks' components written in.
    #[inline]
    fn state(&self, template: &PlantState) -> PlantState {
        let mut x = *template;
        for j in 0..3 {
            set_block(&mut x, j, &self.motor[j]);
            x.ql[j] = self.link[j][0];
            x.qld[j] = self.link[j][1];
        }
        x.work = self.work;
        x
    }

    /// `self + a other`.
    #[inline]
    fn plus(&self, other: &Self, a: f64) -> Self {
        Self {
            motor: std::array::from_fn(|j| self.motor[j] + other.motor[j] * a),
            link: std::array::from_fn(|j| self.link[j] + other.link[j] * a),
            work: self.work + other.work * a,
        }
    }

    /// `self + op other`.
    #[inline]
    fn plus_op(&self, op: &Operator<D>, other: &Self) -> Self {
        Self {
            motor: std::array::from_fn(|j| self.motor[j] + op.motor[j] * other.motor[j]),
            link: std::array::from_fn(|j| self.link[j] + op.link * other.link[j]),
            work: self.work + other.work * op.work,
        }
    }

    /// `self − op other`.
    #[inline]
    fn minus_op(&self, op: &Operator<D>, other: &Self) -> Self {
        Self {
            motor: std::array::from_fn(|j| self.motor[j] - op.motor[j] * other.motor[j]),
            link: std::array::from_fn(|j| self.link[j] - op.link * other.link[j]),
            work: self.work - other.work * op.work,
        }
    }

    /// `op self`.
    #[inline]
    fn times(&self, op: &Operator<D>) -> Self {
        Self {
            motor: std::array::from_fn(|j| op.motor[j] * self.motor[j]),
            link: std::array::from_fn(|j| op.link * self.link[j]),
            work: self.work * op.work,
        }
    }
}

/// Whether the amplifier's clamp or the tachometer limiter differs between `start` and
/// `end`: kinks of the right-hand side, not modes, where the linear part changes.
#[inline]
fn kinked(start: &Stage, end: &Stage) -> bool {
    start.out.amplifier_saturated != end.out.amplifier_saturated
        || start.out.tach_limited != end.out.tach_limited
}

impl PlantContext<'_> {
    /// What joint `j`'s linear part depends on in the modes `modes`, with the amplifier's
    /// clamp and the tachometer limiter as `out` has them at the step's start.
    fn linear_class(&self, j: usize, modes: &JointModes, out: &ServoOutputs) -> Class {
        let moving = modes.motor != Sign::Zero;
        let driven = moving && modes.saturation == Sign::Zero && !self.faults.drive_lost[j];
        let full = self.settings.full();
        u16::from(self.faults.locked[j])
            | u16::from(self.settings.controller == ControllerKind::Off) << 1
            | u16::from(out.tach_limited[j]) << 2
            | u16::from(self.faults.tach_failed[j]) << 3
            | u16::from(driven) << 4
            | u16::from(out.amplifier_saturated[j]) << 5
            | u16::from(moving && !driven && modes.beyond_backlash) << 6
            | u16::from(full) << 7
            | u16::from(full && modes.forward_drive) << 8
    }

    /// The linear part `L` of a joint's block in `class`: the part of `∂v̇/∂v` of the branch
    /// the step holds that is kept in `L` (the motor's loop and the filter, from the filter's
    /// own equations, [`crate::filters::TachFilter::evaluate`]; the spring only for a motor
    /// its loop does not drive; no friction), the rest left to `N`.
    fn linear_part<const D: usize>(&self, class: Class) -> Block<D> {
        let bit = |b: u16| class & (1 << b) != 0;
        let s = &self.params.servo;
        let mut l = Block::<D>::zeros();
        // θm' = θ̇m, but for a locked joint's motor, held whatever its rate (its filter
        // still runs).
        if !bit(0) {
            l[(0, 1)] = 1.0;
        }
        if bit(6) {
            // A motor not driven by its loop (its torque saturated, its drive lost) swings on
            // its spring, which beyond the backlash band is linear, `K_G δ` and an offset,
            // as the motor feels it through the gear's efficiency (23). (Where the loop
            // drives the motor, its damping governs; the spring in `L` there made the Full
            // model's runs worse: Fig. 23 5.9e-6 rad against 2.2e-7.)
            let k_g = crate::spring::gear_torque_on_motor(s.k_g, bit(8), s, bit(7));
            l[(1, 0)] = -k_g / s.jm;
        }
        if bit(1) {
            return l;
        }
        // The filter is linear in its state and input (with its stage limiter engaged, the
        // limited stage is a constant: a zero limit gives its linear part).
        let limit = bit(2).then_some(0.0);
        let input = if bit(3) { 0.0 } else { 1.0 };
        let (dy_rate, d_rate, _) = self.filter.evaluate(&[0.0; 4], input, limit);
        for k in 2..D {
            l[(k, 1)] = d_rate[k - 2];
        }
        let mut dy_state = [0.0; 4];
        for (c, dy) in dy_state.iter_mut().enumerate().take(D - 2) {
            let mut unit = [0.0; 4];
            unit[c] = 1.0;
            let (y, d, _) = self.filter.evaluate(&unit, 0.0, limit);
            *dy = y;
            for k in 2..D {
                l[(k, 2 + c)] = d[k - 2];
            }
        }
        if bit(4) {
            // θ̈m = (K_T/R_L (u − y − K_B θ̇m) − …)/J_m; a clamped amplifier passes no y.
            let k = s.kt_over_rl / s.jm;
            if bit(5) {
                l[(1, 1)] = -k * s.kb;
            } else {
                l[(1, 1)] = -k * (s.kb + dy_rate);
                for c in 2..D {
                    l[(1, c)] = -k * dy_state[c - 2];
                }
            }
        }
        l
    }

    /// Each link's stiffness on its gear spring at the sample's start `x` (right-hand side
    /// `start`), `κ = N² K [M⁻¹]ⱼⱼ` in 1/s²: `K` the spring's tangent in the region held
    /// (inside the backlash band at least half the secant at its edge, as the quadratic
    /// law's tangent vanishes at zero deflection where the link still oscillates), `M` the
    /// mass matrix. `√κ` is the link's oscillation against its motor (16 Hz for the
    /// unloaded wrist), which the steps must resolve.
    fn link_stiffness(&self, x: &PlantState, start: &Stage) -> [f64; 3] {
        let s = &self.params.servo;
        let m = &self.inertia.mass_matrix(&x.ql);
        let cofactor = [
            m[(1, 1)] * m[(2, 2)] - m[(1, 2)] * m[(2, 1)],
            m[(0, 0)] * m[(2, 2)] - m[(0, 2)] * m[(2, 0)],
            m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)],
        ];
        let det = m[(0, 0)] * cofactor[0] - m[(0, 1)] * (m[(1, 0)] * m[(2, 2)] - m[(1, 2)] * m[(2, 0)])
            + m[(0, 2)] * (m[(1, 0)] * m[(2, 1)] - m[(1, 1)] * m[(2, 0)]);
        std::array::from_fn(|j| {
            let joint = &start.modes.joints[j];
            let delta = crate::spring::gear_deflection(x.qm[j], x.ql[j], s.n);
            let tangent = if joint.beyond_backlash {
                s.k_g
            } else {
                (2.0 * s.t_delta * delta.abs() / (s.backlash * s.backlash)).max(0.5 * s.t_delta / s.backlash)
            };
            let kappa = s.n * s.n * tangent * cofactor[j] / det;
            if kappa.is_finite() { kappa.max(0.0) } else { 0.0 }
        })
    }

    /// One exponential Runge–Kutta step of `h` from `x`, whose right-hand side in its
    /// modes is `start`; `None` as soon as a guard goes negative or a kink changes at one of
    /// its stages (a switch within the step, which is then taken again as located
    /// sub-steps whether or not the switch is over by its end: the stages after it are not
    /// evaluated).
    ///
    /// Cox and Matthews' stages `a = e^{hL/2} x + P N(x)`, `b = e^{hL/2} x + P N(a)`,
    /// `c = e^{hL/2} a + P (2N(b) − N(x))` and the step's end
    /// `e^{hL} x + W₁ N(x) + W₂ (N(a) + N(b)) + W₃ N(c)`, with `N(v) = f(v) − L v` and
    /// `P L = e^{hL/2} − I` put in: `a = x + P f(x)`, `b = a + P f(a) − e^{hL/2} P f(x)`,
    /// `c = e^{hL/2} (x + a − 2b) + 2b − x + P (2f(b) − f(x))`.
    fn exponential_step<const D: usize>(
        &self,
        x: &PlantState,
        start: &Stage,
        h: f64,
        cache: &mut Cache<D>,
    ) -> Option<PlantState> {
        let h_bits = h.to_bits();
        let mut index = [0; 3];
        for (j, i) in index.iter_mut().enumerate() {
            let class = self.linear_class(j, &start.modes.joints[j], &start.out);
            match lookup(&mut cache.entries, (class, h_bits), || self.linear_part::<D>(class)) {
                Some(found) => *i = found,
                // The joints before this one need theirs again.
                None => return self.exponential_step(x, start, h, cache),
            }
        }
        let link = match lookup(&mut cache.links, (0, h_bits), link_linear_part) {
            Some(found) => &cache.links[found],
            None => return self.exponential_step(x, start, h, cache),
        };
        let f: [&StepFunctions<D>; 3] = index.map(|i| &cache.entries[i]);
        let half = 0.5 * h;
        let e_half = Operator { motor: f.map(|f| &f.e_half), link: &link.e_half, work: 1.0 };
        let p = Operator { motor: f.map(|f| &f.p), link: &link.p, work: half };
        let e_half_p = Operator { motor: f.map(|f| &f.e_half_p), link: &link.e_half_p, work: half };
        let weight_start = Operator { motor: f.map(|f| &f.start), link: &link.start, work: 1.0 };
        let w1 = Operator { motor: f.map(|f| &f.w1), link: &link.w1, work: h / 6.0 };
        let w2 = Operator { motor: f.map(|f| &f.w2), link: &link.w2, work: h / 3.0 };
        let w2_l = Operator { motor: f.map(|f| &f.w2_l), link: &link.w2_l, work: 0.0 };
        let w3 = Operator { motor: f.map(|f| &f.w3), link: &link.w3, work: h / 6.0 };
        let w3_l = Operator { motor: f.map(|f| &f.w3_l), link: &link.w3_l, work: 0.0 };
        let held = Some(&start.modes);
        // Set at the first stage with a switch (the stage's rate is then not used).
        let switched = std::cell::Cell::new(false);
        let rate = |v: &Blocks<D>| {
            let stage = self.evaluate(&v.state(x), held);
            switched.set(super::step::any_crossed(start, &stage) || kinked(start, &stage));
            Blocks::<D>::of(&stage.rate)
        };
        let xs = Blocks::<D>::of(x);
        let fx = Blocks::<D>::of(&start.rate);
        let a = xs.plus_op(&p, &fx);
        let fa = rate(&a);
        if switched.get() {
            return None;
        }
        let b = a.plus_op(&p, &fa).minus_op(&e_half_p, &fx);
        let fb = rate(&b);
        if switched.get() {
            return None;
        }
        let two_b_minus_x = b.plus(&b, 1.0).plus(&xs, -1.0);
        let c = xs
            .plus(&a, 1.0)
            .plus(&b, -2.0)
            .times(&e_half)
            .plus(&two_b_minus_x, 1.0)
            .plus_op(&p, &fb.plus(&fb, 1.0).plus(&fx, -1.0));
        let fc = rate(&c);
        if switched.get() {
            return None;
        }
        let end = xs
            .times(&weight_start)
            .plus_op(&w1, &fx)
            .plus_op(&w2, &fa.plus(&fb, 1.0))
            .minus_op(&w2_l, &a.plus(&b, 1.0))
            .plus_op(&w3, &fc)
            .minus_op(&w3_l, &c);
        Some(end.state(x))
    }

    /// Advances `x` by one controller sample of `period` seconds in exponential steps, as
    /// many as resolve the links' fastest oscillation on their springs (at most
    /// [`LINK_PHASE`] of its phase a step); a step within which a mode switches is taken
    /// again as fixed sub-steps, at least `substeps` a sample, with the switch located.
    /// Returns the servo outputs at the start of the sample and the plant steps taken.
    pub fn integrate_exponential(
        &self,
        x: &mut PlantState,
        period: f64,
        substeps: u32,
        cache: &mut PhiCache,
    ) -> (ServoOutputs, u32) {
        match &mut cache.0 {
            Caches::H(c) => self.integrate_blocks(x, period, substeps, c),
            Caches::H1(c) => self.integrate_blocks(x, period, substeps, c),
            Caches::H2(c) => self.integrate_blocks(x, period, substeps, c),
        }
    }

    /// One exponential step of `h` from `x` (right-hand side `stage`), leaving in `stage` the
    /// right-hand side at the new `x`; returns the plant steps taken. A step within which a
    /// mode switches (a guard negative at its end or at one of its stages, a rate dipping
    /// through zero and back), or the amplifier's clamp or the tachometer limiter changes
    /// (kinks of the right-hand side, not modes: the linear part changes with them), is
    /// taken again as `fallback` fixed sub-steps with the switch located.
    fn advance<const D: usize>(
        &self,
        x: &mut PlantState,
        stage: &mut Stage,
        h: f64,
        fallback: u32,
        cache: &mut Cache<D>,
    ) -> u32 {
        if let Some(next) = self.exponential_step(x, stage, h, cache) {
            let end = self.evaluate(&next, Some(&stage.modes));
            let switched = super::step::any_crossed(stage, &end)
                || kinked(stage, &end)
                || self.rate_dip(stage, &end, h).is_some();
            if !switched {
                *x = next;
                *stage = end;
                return 1;
            }
        }
        for _ in 0..fallback {
            self.step_located(x, stage, h / f64::from(fallback));
        }
        fallback
    }

    fn integrate_blocks<const D: usize>(
        &self,
        x: &mut PlantState,
        period: f64,
        substeps: u32,
        cache: &mut Cache<D>,
    ) -> (ServoOutputs, u32) {
        let mut stage = self.evaluate(x, None);
        let out = stage.out;
        let omega = self.link_stiffness(x, &stage).into_iter().fold(0.0, f64::max).sqrt();
        let steps = ((omega * period / LINK_PHASE).ceil() as u32).clamp(1, MAX_STEPS);
        let h = period / f64::from(steps);
        let fallback = substeps.div_ceil(steps);
        let mut taken = 0;
        for _ in 0..steps {
            taken += self.advance(x, &mut stage, h, fallback, cache);
        }
        (out, taken)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The series and doublings give `e^Z` of a matrix with a known exponential, and
    /// `φ₁(Z) = Z⁻¹(e^Z − I)`.
    #[test]
    fn phi_functions_of_a_known_matrix() {
        let mut z = Block::<6>::zeros();
        // A rotation block (e^Z = [[cos, sin], [−sin, cos]] for [[0, a], [−a, 0]]) and a decay.
        z[(0, 1)] = 2.0;
        z[(1, 0)] = -2.0;
        z[(2, 2)] = -3.0;
        let (half, whole) = phi_functions(&z);
        let (c, s) = (2.0f64.cos(), 2.0f64.sin());
        for (got, want) in [(whole[0][(0, 0)], c), (whole[0][(0, 1)], s), (whole[0][(2, 2)], (-3.0f64).exp())]
        {
            assert!((got - want).abs() < 1e-14, "{got} against {want}");
        }
        assert!((half[0][(2, 2)] - (-1.5f64).exp()).abs() < 1e-15);
        // φ₁, φ₂, φ₃ of the scalar −3 on the diagonal.
        let e = (-3.0f64).exp();
        let want = [(e - 1.0) / -3.0, (e - 1.0 + 3.0) / 9.0, (e - 1.0 + 3.0 - 4.5) / -27.0];
        for k in 1..4 {
            assert!((whole[k][(2, 2)] - want[k - 1]).abs() < 1e-15, "φ{k}");
        }
        // A badly scaled matrix (as the filter `H2`'s form is) through the balancing:
        // `Z = S B S⁻¹` with `B = [[−1, 1], [−1, −1]]`, `S = diag(1, 1e9)`, and
        // `e^B = e⁻¹ [[cos 1, sin 1], [−sin 1, cos 1]]`.
        let mut y = Block::<6>::zeros();
        y[(0, 0)] = -1.0;
        y[(0, 1)] = 1e-9;
        y[(1, 0)] = -1e9;
        y[(1, 1)] = -1.0;
        let (_, whole_y) = phi_functions(&y);
        let e = (-1.0f64).exp();
        let want = -1e9 * e * 1.0f64.sin();
        assert!(
            (whole_y[0][(1, 0)] - want).abs() < 1e-13 * want.abs(),
            "{} against {want}",
            whole_y[0][(1, 0)]
        );
        assert!((whole_y[0][(1, 1)] - e * 1.0f64.cos()).abs() < 1e-15);
        // Zero rows: φₖ(0) = 1/k!.
        assert!((whole[3][(4, 4)] - 1.0 / 6.0).abs() < 1e-16);
    }

    /// The step's cached operators are what the stages written in `f` alone take them for:
    /// `P L = e^{hL/2} − I`, `e^{hL} − W₁ L`, `W₂ L` and `W₃ L` as products of the functions
    /// with `L`, on a motor block of the RMS filter's shape (a fast pole, a loop through the
    /// filter, an integrating angle) at the steps of a loaded and an unloaded sample.
    #[test]
    fn the_cached_operators_are_the_products_they_stand_for() {
        let mut l = Block::<4>::zeros();
        l[(0, 1)] = 1.0;
        l[(1, 1)] = -318.0;
        l[(1, 2)] = -40.0;
        l[(1, 3)] = 25.0;
        l[(2, 1)] = 1.0;
        l[(2, 3)] = -900.0;
        l[(3, 2)] = 1.0;
        l[(3, 3)] = -60.0;
        for h in [0.00875, 0.004375] {
            let f = StepFunctions::new((0, 0), l, h);
            let (half, whole) = phi_functions(&(l * h));
            let w1 = (whole[1] - whole[2] * 3.0 + whole[3] * 4.0) * h;
            let identity = Block::<4>::identity();
            let close = |a: Block<4>, b: Block<4>, what: &str| {
                let scale = b.abs().max().max(1.0);
                assert!((a - b).abs().max() < 1e-12 * scale, "{what} at h = {h}: {a} against {b}");
            };
            close(f.p * l, f.e_half - identity, "P L");
            close(f.e_half, half[0], "e^{hL/2}");
            close(f.e_half_p, half[0] * f.p, "e^{hL/2} P");
            close(f.start, whole[0] - w1 * l, "e^{hL} − W₁ L");
            close(f.w1, w1, "W₁");
            close(f.w2_l, f.w2 * l, "W₂ L");
            close(f.w3_l, f.w3 * l, "W₃ L");
        }
    }
}
