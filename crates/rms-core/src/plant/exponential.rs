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
//! sub-steps, and that this one follows exactly whatever the step.
//!
//! The links' oscillation on the gear springs (16 Hz for the unloaded wrist, `ωT ≈ 0.9` over a
//! sample) takes one of two forms:
//! - **Split** (where every link's phase over a sample is under [`LINK_PHASE`], the loaded
//!   arm; or where a motor is at its torque limit): the links' linear part is their angle
//!   integrating their rate, the spring in `N`, and the sample takes as many steps as keep
//!   each link's phase under [`LINK_PHASE`] a step.
//! - **Joined** (the unloaded arm otherwise): one step a sample, each joint's motor block and
//!   its link's `(θℓ, θ̇ℓ)` in one block ([`Joined`]), with the spring's tangent between them
//!   in `L` ([`PlantContext::joined_linear_part`]); the tangent and the link's inverse
//!   inertia go by bins ([`BIN_EDGES`]) so that their functions are cached, the
//!   mismatch left to `N`, as are the spring's curvature and the other links' pull through
//!   the mass matrix. A joined step at whose end a spring's tangent is more than a quarter
//!   off its tangent at the start ([`PlantContext::tangents_held`]: a coasting gear swinging
//!   through its backlash band) is taken again as split steps.
//!
//! A step holds the modes of its start, as the other schemes do. Where a guard goes
//! negative within it (at its end or a stage), a rate dips through zero and back, or the
//! amplifier's clamp or the tachometer limiter changes, the step is taken again as the
//! fixed scheme's sub-steps with the switch located in them ([`super::step`], by their dense
//! output: [`PlantContext::locate_dense`]): each located step would need the functions of
//! its own length. (The switches are always located:
//! `numerics.locate_events = false` applies to the fixed scheme only.)
//!
//! The matrix functions `φₖ(hL)` are computed by a Taylor series of the matrix scaled to a
//! norm of at most ½ and the doubling formulas `φₖ(2Z) = 2⁻ᵏ [φ₀(Z) φₖ(Z) + Σⱼ φⱼ(Z)/(k−j)!]`
//! (additions, multiplications and divisions only: the same bits on every target), once per
//! linear part and step length ([`PhiCache`]); `φ₃` by its series, the others from it by
//! `φₖ = Z φₖ₊₁ + I/k!`.

use super::{JointModes, PlantContext, PlantState, ServoOutputs, Sign, Stage};
use crate::filters::TachFilterKind;
use crate::settings::{ControllerKind, LinkFriction};
use nalgebra::{SMatrix, SVector, Vector3};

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

/// A cache key: what the linear part depends on (its class, and for a joined block the
/// bins of its spring and inertia, [`PlantContext::joined_key`]), and the step's bits.
type Key = (u64, u64);

/// The step's operators for one linear part `L` and step `h` (the functions `φₖ` of `hL`
/// combined as the step uses them, with the step's factors of `h` taken in). With
/// `N = f − L v` and the identities `hL φₖ(hL) = φₖ₋₁(hL) − I/(k−1)!`, the scheme's stages
/// need `f` alone: no product with `L` is left for the step to form.
#[derive(Debug, Clone)]
struct StepFunctions<const D: usize> {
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
    // φ₃ by its series, then `φₖ = W φₖ₊₁ + I/k!`.
    let mut p3 = identity * inverse_factorial[TAYLOR_TERMS + 3];
    for i in (0..TAYLOR_TERMS).rev() {
        p3 = p3 * w + identity * inverse_factorial[i + 3];
    }
    let p2 = w * p3 + identity * inverse_factorial[2];
    let p1 = w * p2 + identity;
    let mut phi = [w * p1 + identity, p1, p2, p3];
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
    fn new(l: Block<D>, h: f64) -> Self {
        let (half, whole) = phi_functions(&(l * h));
        let [_, p1, p2, p3] = &whole;
        let identity = Block::<D>::identity();
        let p = half[1] * (0.5 * h);
        Self {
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

    /// The operator `op`.
    #[inline(always)]
    fn get(&self, op: Op) -> &Block<D> {
        match op {
            Op::EHalf => &self.e_half,
            Op::P => &self.p,
            Op::EHalfP => &self.e_half_p,
            Op::Start => &self.start,
            Op::W1 => &self.w1,
            Op::W2 => &self.w2,
            Op::W2L => &self.w2_l,
            Op::W3 => &self.w3,
            Op::W3L => &self.w3_l,
        }
    }
}

/// The step's operators ([`StepFunctions`]' fields).
#[derive(Debug, Clone, Copy)]
enum Op {
    EHalf,
    P,
    EHalfP,
    Start,
    W1,
    W2,
    W2L,
    W3,
    W3L,
}

impl Op {
    /// The operator on the work supplied, whose linear part is zero, for a step of `h`.
    #[inline(always)]
    fn on_work(self, h: f64) -> f64 {
        match self {
            Op::EHalf | Op::Start => 1.0,
            Op::P | Op::EHalfP => 0.5 * h,
            Op::W1 | Op::W3 => h / 6.0,
            Op::W2 => h / 3.0,
            Op::W2L | Op::W3L => 0.0,
        }
    }
}

/// Most step functions of one size a cache holds before it starts afresh (the joined blocks'
/// keys include the spring's and the inertia's bins: a run meets a few hundred).
const CACHE_ENTRIES: usize = 256;

/// Step functions by their keys (what the linear part depends on, and the step's bits).
#[derive(Debug, Default)]
struct Table<const D: usize> {
    entries: Vec<StepFunctions<D>>,
    index: KeyIndex,
}

impl<const D: usize> Table<D> {
    /// The index of the functions for `key`, made by `linear_part` where missing; `None`
    /// where the table was full and has been emptied (indices taken before are stale).
    fn lookup(&mut self, key: Key, linear_part: impl FnOnce() -> Block<D>) -> Option<usize> {
        if let Some(&i) = self.index.get(&key) {
            return Some(i);
        }
        if self.entries.len() == CACHE_ENTRIES {
            self.entries.clear();
            self.index.clear();
            return None;
        }
        self.entries.push(StepFunctions::new(linear_part(), f64::from_bits(key.1)));
        self.index.insert(key, self.entries.len() - 1);
        Some(self.entries.len() - 1)
    }
}

/// The step functions computed so far for motor blocks of `D` by linear part and step
/// length, the links' by step length, and those of joined blocks of `E = D + 2` (the motor's
/// and the link's, [`Joined`]) by their keys.
#[derive(Debug, Default)]
struct Cache<const D: usize, const E: usize> {
    motor: Table<D>,
    links: Table<2>,
    joined: Table<E>,
}

/// A cache's index: a hash map with [`KeyHasher`].
type KeyIndex = std::collections::HashMap<Key, usize, std::hash::BuildHasherDefault<KeyHasher>>;

/// A hasher for the cache's keys (two words, of which the step's bits are nearly always the
/// same): a multiplicative mix, as the default hasher's resistance to chosen keys buys nothing
/// here and was a fifth of the look-up's cost.
#[derive(Debug, Default)]
struct KeyHasher(u64);

impl std::hash::Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }

    fn write_u64(&mut self, word: u64) {
        self.0 = (self.0.rotate_left(26) ^ word).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }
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
    H(Cache<4, 6>),
    /// For `H1` (one state).
    H1(Cache<3, 5>),
    /// For `H2` (four states).
    H2(Cache<6, 8>),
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

/// A state or rate of the plant split into the blocks of a step's linear part, with what the
/// stages do with it ([`PlantContext::stages`]): sums, multiples, and the step's operators.
trait Space: Copy {
    /// The step functions of each block, with the step `h` in s.
    type Functions<'a>: Copy;
    fn of(x: &PlantState) -> Self;
    /// `template` with the blocks' components written in.
    fn state(&self, template: &PlantState) -> PlantState;
    /// `self + other` (the bits of `self.plus(other, 1.0)`).
    fn add(&self, other: &Self) -> Self;
    /// `self − other` (the bits of `self.plus(other, -1.0)`).
    fn sub(&self, other: &Self) -> Self;
    /// `self + a other`.
    fn plus(&self, other: &Self, a: f64) -> Self;
    /// `op self`, the operator `op` of the functions `f`.
    fn times(&self, f: Self::Functions<'_>, op: Op) -> Self;
    /// `self + op other`.
    #[inline(always)]
    fn plus_op(&self, f: Self::Functions<'_>, op: Op, other: &Self) -> Self {
        self.add(&other.times(f, op))
    }
    /// `self − op other`.
    #[inline(always)]
    fn minus_op(&self, f: Self::Functions<'_>, op: Op, other: &Self) -> Self {
        self.sub(&other.times(f, op))
    }
}

/// The blocks of the split linear part: each joint's motor block, each link's `(θℓ, θ̇ℓ)`,
/// and the work supplied (whose linear part is zero).
#[derive(Debug, Clone, Copy)]
struct Blocks<const D: usize> {
    motor: [BlockVector<D>; 3],
    link: [nalgebra::Vector2<f64>; 3],
    work: nalgebra::Vector3<f64>,
}

/// `[f(0), f(1), f(2)]`, one for each joint: `std::array::from_fn`, whose closure the
/// compiler did not inline here (3 % of the instructions of an unloaded run).
#[inline(always)]
fn joints<T>(mut f: impl FnMut(usize) -> T) -> [T; 3] {
    [f(0), f(1), f(2)]
}

/// A link's linear part: its angle integrating its rate, on `(θℓ, θ̇ℓ)`.
fn link_linear_part() -> Block<2> {
    Block::<2>::new(0.0, 1.0, 0.0, 0.0)
}

/// The functions of a split step: each motor block's, the links', and the step.
#[derive(Clone, Copy)]
struct SplitFunctions<'a, const D: usize> {
    motor: [&'a StepFunctions<D>; 3],
    link: &'a StepFunctions<2>,
    h: f64,
}

impl<const D: usize> Space for Blocks<D> {
    type Functions<'a> = SplitFunctions<'a, D>;

    #[inline(always)]
    fn of(x: &PlantState) -> Self {
        Self {
            motor: joints(|j| block_of(x, j)),
            link: joints(|j| nalgebra::Vector2::new(x.ql[j], x.qld[j])),
            work: x.work,
        }
    }

    #[inline(always)]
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

    #[inline(always)]
    fn add(&self, other: &Self) -> Self {
        Self {
            motor: joints(|j| self.motor[j] + other.motor[j]),
            link: joints(|j| self.link[j] + other.link[j]),
            work: self.work + other.work,
        }
    }

    #[inline(always)]
    fn sub(&self, other: &Self) -> Self {
        Self {
            motor: joints(|j| self.motor[j] - other.motor[j]),
            link: joints(|j| self.link[j] - other.link[j]),
            work: self.work - other.work,
        }
    }

    #[inline(always)]
    fn plus(&self, other: &Self, a: f64) -> Self {
        Self {
            motor: joints(|j| self.motor[j] + other.motor[j] * a),
            link: joints(|j| self.link[j] + other.link[j] * a),
            work: self.work + other.work * a,
        }
    }

    #[inline(always)]
    fn times(&self, f: SplitFunctions<'_, D>, op: Op) -> Self {
        let link = f.link.get(op);
        Self {
            motor: joints(|j| f.motor[j].get(op) * self.motor[j]),
            link: joints(|j| link * self.link[j]),
            work: self.work * op.on_work(f.h),
        }
    }
}

/// The blocks of the joined linear part: each joint's motor block and its link's
/// `(θℓ, θ̇ℓ)` in one, `(θm, θ̇m, x₁, …, θℓ, θ̇ℓ)`, and the work supplied.
#[derive(Debug, Clone, Copy)]
struct Joined<const E: usize> {
    joint: [BlockVector<E>; 3],
    work: nalgebra::Vector3<f64>,
}

/// The functions of a joined step: each joint's block's, and the step.
#[derive(Clone, Copy)]
struct JoinedFunctions<'a, const E: usize> {
    joint: [&'a StepFunctions<E>; 3],
    h: f64,
}

impl<const E: usize> Space for Joined<E> {
    type Functions<'a> = JoinedFunctions<'a, E>;

    #[inline(always)]
    fn of(x: &PlantState) -> Self {
        Self {
            joint: joints(|j| {
                BlockVector::<E>::from_fn(|i, _| match i {
                    0 => x.qm[j],
                    1 => x.qmd[j],
                    i if i == E - 2 => x.ql[j],
                    i if i == E - 1 => x.qld[j],
                    i => x.filter[j][i - 2],
                })
            }),
            work: x.work,
        }
    }

    #[inline(always)]
    fn state(&self, template: &PlantState) -> PlantState {
        let mut x = *template;
        for j in 0..3 {
            let v = &self.joint[j];
            x.qm[j] = v[0];
            x.qmd[j] = v[1];
            for i in 2..E - 2 {
                x.filter[j][i - 2] = v[i];
            }
            x.ql[j] = v[E - 2];
            x.qld[j] = v[E - 1];
        }
        x.work = self.work;
        x
    }

    #[inline(always)]
    fn add(&self, other: &Self) -> Self {
        Self { joint: joints(|j| self.joint[j] + other.joint[j]), work: self.work + other.work }
    }

    #[inline(always)]
    fn sub(&self, other: &Self) -> Self {
        Self { joint: joints(|j| self.joint[j] - other.joint[j]), work: self.work - other.work }
    }

    #[inline(always)]
    fn plus(&self, other: &Self, a: f64) -> Self {
        Self { joint: joints(|j| self.joint[j] + other.joint[j] * a), work: self.work + other.work * a }
    }

    #[inline(always)]
    fn times(&self, f: JoinedFunctions<'_, E>, op: Op) -> Self {
        Self { joint: joints(|j| f.joint[j].get(op) * self.joint[j]), work: self.work * op.on_work(f.h) }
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
        let coasting = self.settings.controller == ControllerKind::Off;
        let driven = moving && modes.saturation == Sign::Zero && !self.faults.drive_lost[j] && !coasting;
        let full = self.settings.full();
        u16::from(self.faults.locked[j])
            | u16::from(coasting) << 1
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
            // A motor not driven by its loop (its torque saturated, its drive lost, the
            // controller off) swings on its spring, which beyond the backlash band is linear, `K_G δ` and an offset,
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

    /// Each link on its gear spring at the sample's start `x` (right-hand side `start`):
    /// its stiffness `κ = N² K [M⁻¹]ⱼⱼ` in 1/s², `K` the spring's tangent in the region held
    /// (inside the backlash band at least half the secant at its edge, as the quadratic
    /// law's tangent vanishes at zero deflection where the link still oscillates), `M` the
    /// mass matrix. `√κ` is the link's oscillation against its motor (16 Hz for the
    /// unloaded wrist), which the steps must resolve.
    fn link_springs(&self, x: &PlantState, start: &Stage) -> [LinkSpring; 3] {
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
            let (tangent, floored) = if joint.beyond_backlash {
                (s.k_g, s.k_g)
            } else {
                let t = 2.0 * s.t_delta * delta.abs() / (s.backlash * s.backlash);
                (t, t.max(0.5 * s.t_delta / s.backlash))
            };
            let kappa = s.n * s.n * floored * cofactor[j] / det;
            LinkSpring {
                kappa: if kappa.is_finite() { kappa.max(0.0) } else { 0.0 },
                tangent,
                inverse_inertia: cofactor[j] / det,
            }
        })
    }

    /// Whether each spring's tangent at the joined step's end `next` is within
    /// [`TANGENT_CHANGE`] of its tangent at the start (`springs`), relative to the larger of
    /// the two and of half the secant at the band's edge: the joined `L` holds the start's.
    /// (A coasting gear swinging through its band goes from no stiffness to its largest
    /// within a sample; accepted, such steps were 4.7e-5 rad off in one sample. A swing
    /// through zero deflection whose ends' tangents agree passes; taking those as split
    /// steps too made the coasting unloaded arm's energy drift 4.5e-2 instead of 3.4e-2: not
    /// kept.)
    fn tangents_held(&self, start: &Stage, next: &PlantState, springs: &[LinkSpring; 3]) -> bool {
        let s = &self.params.servo;
        let floor = 0.5 * s.t_delta / s.backlash;
        (0..3).all(|j| {
            let before = springs[j].tangent;
            let after = if start.modes.joints[j].beyond_backlash {
                s.k_g
            } else {
                let delta = crate::spring::gear_deflection(next.qm[j], next.ql[j], s.n);
                2.0 * s.t_delta * delta.abs() / (s.backlash * s.backlash)
            };
            (after - before).abs() <= TANGENT_CHANGE * before.max(after).max(floor)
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
    fn exponential_step<const D: usize, const E: usize>(
        &self,
        x: &PlantState,
        start: &Stage,
        h: f64,
        cache: &mut Cache<D, E>,
    ) -> Option<PlantState> {
        let h_bits = h.to_bits();
        let mut index = [0; 3];
        for (j, i) in index.iter_mut().enumerate() {
            let class = self.linear_class(j, &start.modes.joints[j], &start.out);
            match cache.motor.lookup((u64::from(class), h_bits), || self.linear_part::<D>(class)) {
                Some(found) => *i = found,
                // The joints before this one need theirs again.
                None => return self.exponential_step(x, start, h, cache),
            }
        }
        let link = match cache.links.lookup((0, h_bits), link_linear_part) {
            Some(found) => &cache.links.entries[found],
            None => return self.exponential_step(x, start, h, cache),
        };
        let motor = index.map(|i| &cache.motor.entries[i]);
        self.stages::<Blocks<D>>(x, start, SplitFunctions { motor, link, h }, h)
    }

    /// As [`PlantContext::exponential_step`] with each joint's link in its block
    /// ([`Joined`]: the link's oscillation on its spring against its motor in the linear
    /// part, [`PlantContext::joined_linear_part`]) for the sample's one step of `period`.
    fn joined_step<const D: usize, const E: usize>(
        &self,
        x: &PlantState,
        start: &Stage,
        period: f64,
        springs: &[LinkSpring; 3],
        cache: &mut Cache<D, E>,
    ) -> Option<PlantState> {
        let h_bits = period.to_bits();
        let mut index = [0; 3];
        for (j, i) in index.iter_mut().enumerate() {
            let (key, k, inverse_inertia) = self.joined_key(j, start, &springs[j]);
            let found = cache
                .joined
                .lookup((key, h_bits), || self.joined_linear_part::<D, E>(key, k, inverse_inertia));
            match found {
                Some(found) => *i = found,
                None => return self.joined_step(x, start, period, springs, cache),
            }
        }
        let joint = index.map(|i| &cache.joined.entries[i]);
        self.stages::<Joined<E>>(x, start, JoinedFunctions { joint, h: period }, period)
    }

    /// The stages of one exponential step from `x` (right-hand side `start`) in the blocks
    /// `S` with their step functions `f`: see [`PlantContext::exponential_step`].
    #[inline(always)]
    fn stages<S: Space>(
        &self,
        x: &PlantState,
        start: &Stage,
        f: S::Functions<'_>,
        h: f64,
    ) -> Option<PlantState> {
        let held = Some(&start.modes);
        let friction = self.motor_friction();
        let coefficient = self.power_coefficients(start);
        // Set at the first stage with a switch (the stage's rate is then not used).
        let switched = std::cell::Cell::new(false);
        let rate = |v: &S| {
            let state = v.state(x);
            let stage = self.evaluate(&state, held);
            switched.set(super::step::any_crossed(start, &stage) || kinked(start, &stage));
            (S::of(&stage.rate), Self::smooth_power(&state, &stage, &coefficient, &friction))
        };
        let xs = S::of(x);
        let fx = S::of(&start.rate);
        let px = Self::smooth_power(x, start, &coefficient, &friction);
        let a = xs.plus_op(f, Op::P, &fx);
        let (fa, pa) = rate(&a);
        if switched.get() {
            return None;
        }
        let b = a.plus_op(f, Op::P, &fa).minus_op(f, Op::EHalfP, &fx);
        let (fb, pb) = rate(&b);
        if switched.get() {
            return None;
        }
        let two_b_minus_x = b.add(&b).sub(&xs);
        let c = xs.add(&a).plus(&b, -2.0).times(f, Op::EHalf).add(&two_b_minus_x).plus_op(
            f,
            Op::P,
            &fb.add(&fb).sub(&fx),
        );
        let (fc, pc) = rate(&c);
        if switched.get() {
            return None;
        }
        let end = xs
            .times(f, Op::Start)
            .plus_op(f, Op::W1, &fx)
            .plus_op(f, Op::W2, &fa.add(&fb))
            .minus_op(f, Op::W2L, &a.add(&b))
            .plus_op(f, Op::W3, &fc)
            .minus_op(f, Op::W3L, &c);
        let mut end = end.state(x);
        let smooth = (px + (pa + pb) * 2.0 + pc) * (h / 6.0);
        end.work = self.work_over_step(x, &end, start, &friction, &smooth);
        Some(end)
    }

    /// The part of each sliding motor's power that varies slowly through a step, in W: the
    /// gear's pull on it at the rate its link turns, `c N τ_G θ̇ℓ` (`coefficient` `c N`, `c`
    /// the gear's efficiency factor on the motor side, one in the Simplified model; zero for
    /// a motor held or locked: [`PlantContext::power_coefficients`]), and, where the friction
    /// has a stiction excess, its friction above the sliding level, `(T(|θ̇m|) − T_C) |θ̇m|`.
    /// ([`PlantContext::work_over_step`] adds the rest exactly.)
    #[inline(always)]
    fn smooth_power(
        v: &PlantState,
        stage: &Stage,
        coefficient: &Vector3<f64>,
        friction: &crate::friction::Friction,
    ) -> Vector3<f64> {
        let pull = coefficient.component_mul(&stage.out.tau_gear.component_mul(&v.qld));
        if friction.breakaway <= friction.sliding {
            return pull;
        }
        Vector3::from_fn(|j, _| {
            let speed = v.qmd[j].abs();
            let excess =
                if coefficient[j] == 0.0 { 0.0 } else { (friction.level(speed) - friction.sliding) * speed };
            pull[j] + excess
        })
    }

    /// Each motor's `c N` of [`PlantContext::smooth_power`] in the modes `start` holds.
    fn power_coefficients(&self, start: &Stage) -> Vector3<f64> {
        let s = &self.params.servo;
        Vector3::from_fn(|j, _| {
            let joint = &start.modes.joints[j];
            if joint.motor == Sign::Zero || self.faults.locked[j] {
                0.0
            } else {
                crate::spring::gear_torque_on_motor(1.0, joint.forward_drive, s, self.settings.full()) * s.n
            }
        })
    }

    /// The work supplied through each motor over an accepted step from `x` to `end` (right-
    /// hand side `start`, modes held), in J, added to `x`'s: `∫ τ θ̇m dt` by the motor's own
    /// balance `τ θ̇m = J_m θ̈m θ̇m + c τ_G θ̇m + T(|θ̇m|) |θ̇m|` with `θ̇m = δ̇ + N θ̇ℓ`: the
    /// change of the rotor's kinetic energy, `c` times the change of the spring's energy, and
    /// the sliding level times the angle turned, each exact in the step's states, and the
    /// `smooth` rest ([`PlantContext::smooth_power`]) by Runge–Kutta's quadrature. A torque
    /// constant through the step (at its limit, or none: the controller off, the drive lost)
    /// gives `τ Δθm`; a motor held or locked, none. (Runge–Kutta's quadrature of `τ θ̇m`
    /// itself, whose every sample starts with the motor's transient at `hλ ≈ −2.8` squared,
    /// put Fig. 13's supplied energy 20 % low.)
    fn work_over_step(
        &self,
        x: &PlantState,
        end: &PlantState,
        start: &Stage,
        friction: &crate::friction::Friction,
        smooth: &Vector3<f64>,
    ) -> Vector3<f64> {
        let s = &self.params.servo;
        Vector3::from_fn(|j, _| {
            let joint = &start.modes.joints[j];
            let turned = end.qm[j] - x.qm[j];
            let increment = if joint.motor == Sign::Zero || self.faults.locked[j] {
                0.0
            } else if joint.saturation != Sign::Zero
                || self.settings.controller == ControllerKind::Off
                || self.faults.drive_lost[j]
            {
                start.out.tau[j] * turned
            } else {
                let c =
                    crate::spring::gear_torque_on_motor(1.0, joint.forward_drive, s, self.settings.full());
                let spring = |v: &PlantState| {
                    crate::spring::spring_energy(crate::spring::gear_deflection(v.qm[j], v.ql[j], s.n), s)
                };
                0.5 * s.jm * (end.qmd[j] * end.qmd[j] - x.qmd[j] * x.qmd[j])
                    + c * (spring(end) - spring(x))
                    + friction.sliding * joint.motor.value() * turned
                    + smooth[j]
            };
            x.work[j] + increment
        })
    }

    /// What joint `j`'s joined linear part depends on at the sample's start (right-hand side
    /// `start`, its link on its spring `spring`): its motor block's class, whether the spring
    /// acts on a moving motor, whether the link slides, whether beyond the backlash band, and
    /// the bins of the spring's tangent and the link's inverse inertia ([`bin`]); with the
    /// bins' values, the tangent `K` in N m/rad and `[M⁻¹]ⱼⱼ` in 1/(kg m²).
    fn joined_key(&self, j: usize, start: &Stage, spring: &LinkSpring) -> (u64, f64, f64) {
        let joint = &start.modes.joints[j];
        let class = self.linear_class(j, joint, &start.out);
        let on_motor = joint.motor != Sign::Zero && !self.faults.locked[j];
        // Without stick logic (discontinuous link friction) no link is held.
        let sliding = joint.link != Sign::Zero || self.settings.link_friction == LinkFriction::Discontinuous;
        // Bins the linear part does not read stay out of the key (fewer cache entries).
        let (k_bin, k) = match (on_motor || sliding, joint.beyond_backlash) {
            (false, _) => (0, 0.0),
            (true, true) => (0, self.params.servo.k_g),
            (true, false) => bin(spring.tangent),
        };
        let (m_bin, inverse_inertia) = if sliding { bin(spring.inverse_inertia) } else { (0, 0.0) };
        let key = u64::from(class)
            | u64::from(on_motor) << 16
            | u64::from(sliding) << 17
            | u64::from(joint.beyond_backlash) << 18
            | u64::from(k_bin as u16) << 32
            | u64::from(m_bin as u16) << 48;
        (key, k, inverse_inertia)
    }

    /// The joined linear part of a joint's block `(θm, θ̇m, x₁, …, θℓ, θ̇ℓ)` for `key`
    /// ([`PlantContext::joined_key`]): the motor block's ([`PlantContext::linear_part`]),
    /// the link's angle integrating its rate, and the gear spring's tangent `k` (N m/rad,
    /// motor side) between them: on the motor through the gear's efficiency where it moves,
    /// and on the link, `θ̈ℓ = [M⁻¹]ⱼⱼ N K (θm − N θℓ)`, where it slides (`inverse_inertia`
    /// `= [M⁻¹]ⱼⱼ`, the other links held).
    fn joined_linear_part<const D: usize, const E: usize>(
        &self,
        key: u64,
        k: f64,
        inverse_inertia: f64,
    ) -> Block<E> {
        let s = &self.params.servo;
        let bit = |b: u32| key & (1 << b) != 0;
        let motor = self.linear_part::<D>((key & 0xffff) as Class);
        let mut l = Block::<E>::zeros();
        l.fixed_view_mut::<D, D>(0, 0).copy_from(&motor);
        let (angle, rate) = (E - 2, E - 1);
        l[(angle, rate)] = 1.0;
        if bit(16) {
            // As the motor feels it (23): bit 8 is forward drive, bit 7 the Full model.
            let k_m = crate::spring::gear_torque_on_motor(k, bit(8), s, bit(7));
            l[(1, 0)] = -k_m / s.jm;
            l[(1, angle)] = s.n * k_m / s.jm;
        }
        if bit(17) {
            let kappa = s.n * s.n * k * inverse_inertia;
            l[(rate, angle)] = -kappa;
            l[(rate, 0)] = kappa / s.n;
        }
        l
    }

    /// Advances `x` by one controller sample of `period` seconds in exponential steps: one
    /// joined step where a link's oscillation on its spring is faster than [`LINK_PHASE`] a
    /// sample and no motor is at its torque limit, else as many split steps as keep that
    /// phase under [`LINK_PHASE`] a step (see the module's doc); a step within which a mode
    /// switches is taken again as fixed sub-steps, at least `substeps` a sample, with the
    /// switch located.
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

    /// One exponential step of `h` from `x` (right-hand side `stage`), `step`, leaving in
    /// `stage` the right-hand side at the new `x`; returns the plant steps taken. A step within
    /// which a mode switches (a guard negative at its end or at one of its stages, a rate
    /// dipping through zero and back), or the amplifier's clamp or the tachometer limiter
    /// changes (kinks of the right-hand side, not modes: the linear part changes with them),
    /// is taken again as `fallback` fixed sub-steps with the switch located.
    fn advance(
        &self,
        x: &mut PlantState,
        stage: &mut Stage,
        h: f64,
        fallback: u32,
        step: impl FnOnce(&PlantState, &Stage) -> Option<PlantState>,
    ) -> u32 {
        if let Some(next) = step(x, stage) {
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
            self.step_located_by(x, stage, h / f64::from(fallback), true);
        }
        fallback
    }

    fn integrate_blocks<const D: usize, const E: usize>(
        &self,
        x: &mut PlantState,
        period: f64,
        substeps: u32,
        cache: &mut Cache<D, E>,
    ) -> (ServoOutputs, u32) {
        let mut stage = self.evaluate(x, None);
        let out = stage.out;
        let springs = self.link_springs(x, &stage);
        let omega = springs.iter().map(|s| s.kappa).fold(0.0, f64::max).sqrt();
        let steps = ((omega * period / LINK_PHASE).ceil() as u32).clamp(1, MAX_STEPS);
        if steps > 1 && stage.modes.joints.iter().all(|m| m.saturation == Sign::Zero) {
            // The links' oscillation in the linear part: one step. (With a motor at its torque
            // limit the split steps are taken: Fig. 35 Simplified, whose shoulder is at the
            // limit through its first second, was 3.6e-6 rad off in joined steps.)
            // A step whose springs' tangents changed too much for the start's in `L` is taken
            // again as split steps.
            let next = self.joined_step(x, &stage, period, &springs, cache);
            if next.as_ref().is_none_or(|next| self.tangents_held(&stage, next, &springs)) {
                let taken = self.advance(x, &mut stage, period, substeps, |_, _| next);
                return (out, taken);
            }
        }
        let h = period / f64::from(steps);
        let fallback = substeps.div_ceil(steps);
        let mut taken = 0;
        for _ in 0..steps {
            taken += self
                .advance(x, &mut stage, h, fallback, |x, stage| self.exponential_step(x, stage, h, cache));
        }
        (out, taken)
    }
}

/// The largest relative change of a spring's tangent over a joined step
/// ([`PlantContext::tangents_held`]). (At a quarter the report's unloaded runs take at most
/// 3.4 % more instructions, every run within 1e-6 rad as before; the coasting unloaded
/// arm's energy drifts as under the fixed scheme.)
const TANGENT_CHANGE: f64 = 0.25;

/// A link on its gear spring at a sample's start ([`PlantContext::link_springs`]).
#[derive(Debug, Clone, Copy)]
struct LinkSpring {
    /// The stiffness `κ` in 1/s² whose square root the split steps resolve.
    kappa: f64,
    /// The spring's tangent in the region held, in N m/rad, motor side.
    tangent: f64,
    /// `[M⁻¹]ⱼⱼ` in 1/(kg m²).
    inverse_inertia: f64,
}

/// Bins per octave of the spring's tangent and of a link's inverse inertia in the joined
/// blocks' keys, four: their functions are those of each bin's middle (within 9 %), the rest
/// of the spring's pull left to `N`. (At eight a run met about twice as many keys, each a
/// cache miss of some 25 000 instructions, for no better accuracy; at two Fig. 32 was 1.8e-6
/// rad off.)
const BIN_EDGES: [f64; 3] = [1.189_207_115_002_721, std::f64::consts::SQRT_2, 1.681_792_830_507_429];
/// The bins' middles within an octave, `2^((k + ½)/4)`.
const BIN_MIDDLES: [f64; 4] =
    [1.090_507_732_665_257_7, 1.296_839_554_651_009_6, 1.542_210_825_407_940_7, 1.834_008_086_409_342_4];

/// `v`'s bin of a quarter octave and the bin's middle, from `v`'s exponent and mantissa (bit
/// operations and comparisons: the same on every target, and a tenth of `log2` and `exp2`'s
/// cost); for `v` not above `1e-300`, a bin of its own with the value zero.
fn bin(v: f64) -> (i16, f64) {
    if v.is_nan() || v <= 1e-300 || v.is_infinite() {
        return (i16::MIN, 0.0);
    }
    let bits = v.to_bits();
    // A normal number (above 1e-300): `v = 2^e m`, `1 ≤ m < 2`.
    let e = ((bits >> 52) & 0x7ff) as i64 - 1023;
    let m = f64::from_bits((bits & ((1 << 52) - 1)) | (1023 << 52));
    let k = BIN_EDGES.iter().filter(|&&edge| m >= edge).count();
    let octave = f64::from_bits(((e + 1023) as u64) << 52);
    ((4 * e + k as i64) as i16, octave * BIN_MIDDLES[k])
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

    /// The joined block's coupling is the right-hand side's derivative: on the unloaded arm
    /// with each motor driven and each link sliding, the gear spring inside its backlash
    /// band, the columns of `θm` (the spring alone reads it) and, for the shoulder (whose
    /// angle the mass matrix does not depend on), of `θℓ` are those of central differences,
    /// with the spring's tangent and `[M⁻¹]ⱼⱼ` as [`PlantContext::link_springs`] gives them
    /// (not binned); the motor block is the split one's.
    #[test]
    fn the_joined_coupling_is_the_derivative_of_the_right_hand_side() {
        use crate::dynamics::ArmInertia;
        use crate::filters::TachFilter;
        use crate::settings::{ControlSettings, Fidelity};
        use nalgebra::Vector3;
        let params = crate::Params::default();
        let s = &params.servo;
        for fidelity in [Fidelity::Simplified, Fidelity::Full] {
            let settings = ControlSettings { payload: false, fidelity, ..ControlSettings::default() };
            let inertia = ArmInertia::new(&params, false);
            let filter = TachFilter::new(TachFilterKind::H, &params.rms, &params.band_pass);
            let ctx = PlantContext {
                params: &params,
                settings: &settings,
                inertia: &inertia,
                filter: &filter,
                u_digital: Vector3::new(0.3, -0.2, 0.1),
                faults: crate::fault::Effect::NOMINAL,
                coriolis: false,
            };
            let ql = Vector3::new(0.4, -1.1, 0.7);
            // Deflections inside the band (Δ = 1.69 rad), the motors turning the way they
            // deflect (forward drive in the Full model) and the links sliding.
            let delta = Vector3::new(0.8, -0.6, 0.5);
            let x = PlantState {
                ql,
                qld: Vector3::new(0.01, -0.02, 0.015),
                qm: ql * s.n + delta,
                qmd: Vector3::new(20.0, -30.0, 25.0),
                filter: [[0.0; 4]; 3],
                work: Vector3::zeros(),
            };
            let start = ctx.evaluate(&x, None);
            let springs = ctx.link_springs(&x, &start);
            for (j, spring) in springs.iter().enumerate() {
                let joint = &start.modes.joints[j];
                assert!(joint.motor != Sign::Zero && joint.link != Sign::Zero && !joint.beyond_backlash);
                let (key, _, _) = ctx.joined_key(j, &start, spring);
                let l = ctx.joined_linear_part::<4, 6>(key, spring.tangent, spring.inverse_inertia);
                let split = ctx.linear_part::<4>((key & 0xffff) as Class);
                for r in 0..4 {
                    for c in 0..4 {
                        if (r, c) != (1, 0) {
                            assert_eq!(l[(r, c)], split[(r, c)], "joint {j}: the motor block at ({r}, {c})");
                        }
                    }
                }
                // Central differences of (θ̈m, θ̈ℓ) in θm and θℓ, with the modes held.
                let derivative = |bump: &dyn Fn(&mut PlantState, f64)| {
                    let step = 1e-6;
                    let (mut up, mut down) = (x, x);
                    bump(&mut up, step);
                    bump(&mut down, -step);
                    let (ru, rd) = (
                        ctx.evaluate(&up, Some(&start.modes)).rate,
                        ctx.evaluate(&down, Some(&start.modes)).rate,
                    );
                    ((ru.qmd[j] - rd.qmd[j]) / (2.0 * step), (ru.qld[j] - rd.qld[j]) / (2.0 * step))
                };
                let close = |got: f64, want: f64, what: &str| {
                    assert!(
                        (got - want).abs() <= 1e-5 * want.abs().max(1e-3),
                        "{fidelity:?} joint {j}, {what}: {got} against {want}"
                    );
                };
                let (motor, link) = derivative(&|x, e| x.qm[j] += e);
                close(l[(1, 0)], motor, "∂θ̈m/∂θm");
                close(l[(5, 0)], link, "∂θ̈ℓ/∂θm");
                let (motor, link) = derivative(&|x, e| x.ql[j] += e);
                close(l[(1, 4)], motor, "∂θ̈m/∂θℓ");
                if j == 0 {
                    close(l[(5, 4)], link, "∂θ̈ℓ/∂θℓ");
                }
                assert_eq!((l[(0, 1)], l[(4, 5)]), (1.0, 1.0));
            }
        }
    }

    /// A value's bin is its quarter octave, `⌊4 log₂ v⌋`, and the bin's value its middle,
    /// `2^((b + ½)/4)`, for values from 1e-12 to 1e12; zero, negative and non-finite values
    /// share a bin of their own with the value zero.
    #[test]
    fn a_bin_is_a_quarter_octave_and_its_middle() {
        let mut v = 1e-12;
        while v < 1e12 {
            let (b, middle) = bin(v);
            let want = (4.0 * v.log2()).floor();
            // On an edge itself `log2` may round either way.
            let edge = (4.0 * v.log2() - (4.0 * v.log2()).round()).abs() < 1e-12;
            assert!(edge || f64::from(b) == want, "{v}: bin {b} against {want}");
            let exact = 2f64.powf((f64::from(b) + 0.5) / 4.0);
            assert!(
                (middle - exact).abs() <= 4.0 * f64::EPSILON * exact,
                "{v}: middle {middle} against {exact}"
            );
            assert!(middle / v <= 1.0906 && v / middle < 1.0906, "{v}: middle {middle} outside its bin");
            v *= 1.0137;
        }
        for v in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e-301] {
            assert_eq!(bin(v), (i16::MIN, 0.0), "{v}");
        }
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
            let f = StepFunctions::new(l, h);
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
